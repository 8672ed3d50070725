"""Equations of motion of the suspended wheelset and the two-axle bogie (numba kernels).

Every body is described relative to the track at its own position, in the track frame that
moves along the centreline at the speed ``V`` (``docs/conventions.md``): lateral
displacement ``y`` (+ left), yaw ``psi`` (+ nose left). A wheelset also has the spin
perturbation ``omega = Omega - V / r0`` (the rotation perturbation) of each wheel: equal on a
rigid axle; with independent wheels (an independently rotating pair on an axle bridge, as in
the seed paper's BI bogie) each wheel turns on its own bearing, so no longitudinal creep
couples the two sides. The models carry the
track-frame terms: the quasi-static lateral acceleration ``-g sin(theta) - V^2 kappa`` of
every mass (curvature ``kappa``, track roll ``theta`` from cant and cross level), the track's
yaw acceleration ``V^2 dkappa/ds`` and the wheel-load transfer from cant deficiency.

Primary suspension per axlebox: lateral and longitudinal springs and dampers; the
longitudinal ones, a half spacing ``b1`` apart, resist yaw (``2 k_x b1^2``). Secondary per
bogie side: lateral spring and damper with a bump stop, longitudinal springs (yaw, ``2 k_x
b2^2`` plus a bending stiffness) to a car body that either follows the track (no body) or is
a half car body moving laterally.

Roll, where it changes the wheel loads: with primary vertical springs (roll stiffness ``2 k_z
b1^2`` per wheelset) the bogie frame rolls, relative to the track at its centre, on them and
on the secondary's roll stiffness to the body (``2 k_s b2^2`` plus an anti-roll bar; the body
follows the track in roll). Each wheelset rolls with the table's roll on the track at its
axle, so the track's twist between the axles and the wheelsets' own roll in the contact
geometry deflect the primary springs, whose roll moment shifts load from one wheel to the
other. The primary and secondary lateral forces act at their heights, ``primary_lateral_arm``
below and ``secondary_lateral_arm`` above the frame's centre of gravity: they roll the frame,
and its roll moves their points of action sideways (``y + arm * roll`` below the centre,
``y - arm * roll`` above). Their moments count from the steady values the track's lateral
acceleration ``a`` gives them, ``(m_f + m_b) a`` through the primary and ``m_b a`` through
the secondary (``m_b`` the half car body, 0 without it): that steady part of the overturning
moment is in the wheel loads' quasi-static transfer already. With the car body, what is
left is ``d_p m_f y_f'' + (d_p + d_s) m_b y_c''`` (the frame's and the body's lateral
accelerations relative to the track). The vertical and the body's roll dynamics are left
out. The lone wheelset's frame follows the track, roll included.

Gyroscopic moments of the wheelsets' spin: the yaw equation takes ``-H phi_dot`` (``H``
the spinning parts' angular momentum about the axle, ``phi_dot`` the wheelset's absolute
roll rate, from the table's roll slopes and the track's roll rate), and the wheel loads
carry the roll moment ``-H psi_dot`` (``psi_dot`` the absolute yaw rate):
:func:`dynamics._kernels.vehicles.wheelset_forces.wheelset_forces`. The articulated bogie leaves
them out (its wheels do not roll).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import types
from numba.extending import overload

from .._jit import jit, jit_borrowing
from ..contact import interp
from ..contact.kinematics import WheelMotion, axle_direction
from ..contact.online import contact_at
from .linkage import Linkage, wheel_steer
from .wheelset_forces import (
    ContactModel,
    WheelsetMotion,
    WheelsetSupport,
    new_scratch,
    record_failed_query,
    wheel_forces,
    wheelset_forces,
)

GRAVITY = 9.80665  # [m s-2]

#: State of one wheelset, in this order.
WHEELSET_STATE = (
    "lateral_displacement",
    "yaw_angle",
    "lateral_velocity",
    "yaw_rate",
    "spin_perturbation_left",
    "spin_perturbation_right",
)
#: State of the bogie frame and the half car body, after the two wheelsets.
FRAME_STATE = ("frame_lateral_displacement", "frame_yaw_angle", "frame_lateral_velocity", "frame_yaw_rate")
BODY_STATE = ("body_lateral_displacement", "body_lateral_velocity")
#: The bogie frame's roll relative to the track at the bogie centre, last in the bogie's state.
FRAME_ROLL_STATE = ("frame_roll_angle", "frame_roll_rate")
N_WHEELSET = len(WHEELSET_STATE)
WS_Y, WS_PSI, WS_VY, WS_VPSI, WS_OMEGA_L, WS_OMEGA_R = range(N_WHEELSET)
FRAME = 2 * N_WHEELSET
BODY = FRAME + len(FRAME_STATE)
FRAME_ROLL = BODY + len(BODY_STATE)

MODEL_WHEELSET = 0
MODEL_BOGIE = 1
MODEL_ARTICULATED = 2
#: The articulated bogie's block where the bogie model has its frame: the articulation point's
#: lateral displacement, the articulation angle (front half-frame's yaw less the rear's) and
#: their rates, kept consistent with the half-frames' coordinates.
ARTICULATION_STATE = (
    "articulation_lateral_displacement",
    "articulation_angle",
    "articulation_lateral_velocity",
    "articulation_rate",
)

#: Track columns: curvature [m-1], track roll angle [rad] (cant and cross level, Rx sense:
#: positive lifts the left rail), lateral alignment [m].
TRACK_COLUMNS = ("curvature", "roll_angle", "alignment")
T_KAPPA, T_THETA, T_ALIGN = range(len(TRACK_COLUMNS))

#: Events of a run: the right-hand side stops it where a wheelset leaves its table, the
#: integrators where the state diverges; wheel unloading and flange climb are watched at the
#: output rows (:mod:`dynamics._kernels.simulation.events`) and stop it where asked.
EVENT_NONE = 0
EVENT_LEFT_TABLE = 1
EVENT_DIVERGED = 2
EVENT_WHEEL_UNLOADING = 3
EVENT_FLANGE_CLIMB = 4
EVENT_INTERRUPTED = 5  # the caller asked the run to stop (Ctrl-C)


class ModelParameters(NamedTuple):
    """Model parameters as the kernels take them (SI). Built by ``dynamics.vehicles.vehicle``."""

    model: int
    wheelset_mass: float
    wheelset_yaw_inertia: float
    wheelset_spin_inertia: float
    wheel_spin_inertia: float  # one independent wheel about its axle [kg m2]
    independent_wheels: bool  # each wheel spins on its own bearing
    primary_lateral_stiffness: float  # per axlebox [N m-1]
    primary_lateral_damping: float  # [N s m-1]
    primary_longitudinal_stiffness: float
    primary_longitudinal_damping: float
    primary_half_spacing: float  # [m]
    primary_roll_stiffness: float  # per wheelset, 2 k_z b1^2 [N m rad-1]; 0: no roll
    primary_roll_damping: float  # [N m s rad-1]
    frame_mass: float
    frame_yaw_inertia: float
    frame_roll_inertia: float  # [kg m2]
    primary_lateral_arm: float  # primary lateral forces' point below the frame's centre of gravity [m]
    secondary_lateral_arm: float  # secondary lateral forces' point above it [m]
    half_wheelbase: float
    secondary_lateral_stiffness: float  # per bogie side
    secondary_lateral_damping: float
    secondary_longitudinal_stiffness: float
    secondary_longitudinal_damping: float
    secondary_half_spacing: float
    secondary_yaw_stiffness: float  # bending, [N m rad-1]
    secondary_roll_stiffness: float  # frame to body, springs and anti-roll bar [N m rad-1]
    secondary_roll_damping: float  # [N m s rad-1]
    bump_clearance: float  # [m]
    body_mass: float  # half car body on this bogie; 0: the body follows the track
    half_bogie_distance: float  # bogie position ahead of the car body centre [m]
    wheel_load: float  # static vertical load per wheel [N]
    carried_mass: float  # mass per axle whose lateral acceleration transfers load [kg]
    shear_modulus: float
    friction: float
    free_spin: bool  # False: Omega = V / r0 (no rotation perturbation)
    with_contact_angle: bool  # False: no gravitational stiffness (textbook model)
    with_spin: bool  # False: no spin creepage
    articulation_stiffness: float  # articulated: yaw stiffness between the half-frames [N m rad-1]
    articulation_damping: float  # [N m s rad-1]
    steering_gain: float  # articulated: wheel yaw relative to its half-frame per articulation angle [1]
    steering_arm: float  # articulated: the linkage's steering arm; 0: no linkage, steering_gain instead [m]
    rod_anchor_x: float  # the connecting rod's anchor behind the joint on the other half-frame [m]
    rod_anchor_offset: float  # the anchor's lateral offset from the arm's tip, + away from the centre line [m]


class WheelsetGeometry(NamedTuple):
    """What a wheelset's (or wheel pair's) contact table gives its model: wheels' sizes and places (SI)."""

    radius_l: float  # nominal rolling radii of the table's assembly [m]
    radius_r: float
    rolling_radius: float  # the centred wheelset's rolling radius: Omega = V / r0 rolls freely [m]
    reference_load: float  # normal load of the table's semi-axes [N]
    contact_half_distance: float  # half the lateral distance of the centred contact points [m]
    load_transfer_height: float  # the carried mass's centre of gravity above the rails [m]
    wheel_centre_offset: float  # articulated: track y of a centred left wheel's centre [m]


class ModelInputs(NamedTuple):
    """Everything the model kernels take for a run (``dynamics.simulation.inputs.kernel_inputs``)."""

    parameters: ModelParameters
    sources: tuple  # the contact's input per wheelset: a packed table's arrays, or an online search's
    geometry: tuple  # a WheelsetGeometry per wheelset, from its table
    scratch: tuple  # a wheelset_forces.Scratch per wheelset
    creep_law: object  # dynamics.creep.CreepLaw
    track: np.ndarray  # (n, NT) track samples
    track_start: float  # distance of the first sample [m]
    track_step: float  # spacing of the samples [m]
    bump_travel: np.ndarray  # bump-stop curve: travel [m] ...
    bump_force: np.ndarray  # ... and force [N]
    #: 0: the built-in model ``parameters.model``; else a registered model's numba equations,
    #: ``equations(model, t, x, dx, s, speed, acceleration, out_candidates, out_wheels) -> EVENT_*``
    equations: object


class TrackPoint(NamedTuple):
    """The track at one distance (:func:`track_point`): each column's value and the slopes the models take."""

    curvature: float  # [m-1]
    roll: float  # track roll angle [rad]
    alignment: float  # [m]
    curvature_slope: float  # d/ds [m-2]
    roll_slope: float  # [rad m-1]
    alignment_slope: float  # [1]
    roll_second_derivative: float  # d2/ds2 [rad m-2]


@jit_borrowing
def _sample(track, x, column):
    """A track column linearly interpolated at the fractional sample index ``x`` (held at the ends)."""
    n = track.shape[0]
    if not x > 0.0:
        return track[0, column]
    if x >= n - 1:
        return track[n - 1, column]
    i = int(x)
    f = x - i
    return (1.0 - f) * track[i, column] + f * track[i + 1, column]


@jit_borrowing
def track_point(track, track_start, track_step, s):
    """The :class:`TrackPoint` at distance ``s`` [m], ``track``'s samples ``track_step`` apart from ``track_start``.

    Values linearly interpolated between the samples, held at the ends; slopes by central
    differences over one sample, ``(f(s + h) - f(s - h)) / 2h``, and the roll's second
    derivative by the second difference ``(f(s + h) - 2 f(s) + f(s - h)) / h^2``.
    """
    h = track_step
    x = (s - track_start) / h
    values = (_sample(track, x, T_KAPPA), _sample(track, x, T_THETA), _sample(track, x, T_ALIGN))
    ahead = (_sample(track, x + 1.0, T_KAPPA), _sample(track, x + 1.0, T_THETA), _sample(track, x + 1.0, T_ALIGN))
    behind = (_sample(track, x - 1.0, T_KAPPA), _sample(track, x - 1.0, T_THETA), _sample(track, x - 1.0, T_ALIGN))
    return TrackPoint(
        values[T_KAPPA], values[T_THETA], values[T_ALIGN],
        (ahead[T_KAPPA] - behind[T_KAPPA]) / (2.0 * h), (ahead[T_THETA] - behind[T_THETA]) / (2.0 * h),
        (ahead[T_ALIGN] - behind[T_ALIGN]) / (2.0 * h),
        (ahead[T_THETA] - 2.0 * values[T_THETA] + behind[T_THETA]) / (h * h),
    )  # fmt: skip


@jit_borrowing
def bump_stop_force(displacement, clearance, bump_x, bump_f):
    """Lateral bump-stop force opposing ``displacement``. [N]

    Piecewise linear: ``bump_f`` [N] over ``bump_x`` [m], the travel beyond the clearance,
    extended linearly past the last point.
    """
    travel = abs(displacement) - clearance
    if travel <= 0.0 or bump_x.size < 2:
        return 0.0
    n = bump_x.size
    if travel >= bump_x[n - 1]:
        slope = (bump_f[n - 1] - bump_f[n - 2]) / (bump_x[n - 1] - bump_x[n - 2])
        force = bump_f[n - 1] + slope * (travel - bump_x[n - 1])
    elif travel <= bump_x[0]:
        force = bump_f[0]
    else:  # np.interp, which needs numba's reference counting
        i = 0
        while bump_x[i + 1] < travel:
            i += 1
        force = bump_f[i] + (bump_f[i + 1] - bump_f[i]) * (travel - bump_x[i]) / (bump_x[i + 1] - bump_x[i])
    return -force if displacement > 0.0 else force


@jit_borrowing
def wheelset_state_relative_to_rails(point, speed, y, psi, vy):
    """Lateral displacement, yaw and lateral velocity relative to the rails at the :class:`TrackPoint` ``point``."""
    return y - point.alignment, psi - point.alignment_slope, vy - speed * point.alignment_slope


@jit_borrowing
def wheelset_contact(model, w, x, s, speed, support_roll, support_roll_rate, out_candidates, out_wheels):
    """Contact forces of the model's wheelset ``w`` (its state from ``x[w * N_WHEELSET]``), at distance ``s``.

    :func:`wheelset_contact_at` of the :class:`TrackPoint` at ``s``: the parameters and returns are its.
    """
    point = track_point(model.track, model.track_start, model.track_step, s)
    return wheelset_contact_at(model, w, x, point, speed, support_roll, support_roll_rate, out_candidates, out_wheels)


@jit_borrowing
def wheelset_contact_at(model, w, x, point, speed, support_roll, support_roll_rate, out_candidates, out_wheels):
    """Contact forces of the model's wheelset ``w`` (its state from ``x[w * N_WHEELSET]``) at the track ``point``.

    ``model``: the :class:`ModelInputs`; ``support_roll`` [rad] and ``support_roll_rate``
    [rad s-1]: the roll of what the primary suspension joins it to, relative to the track at the wheelset (0 for a frame
    that follows the track). Returns ``(status, lateral force [N], yaw moment [N m] (the
    contact forces' and the gyroscopic one), axle moments of the left and right wheels [N
    m], the primary suspension's roll moment on the wheelset [N m], lateral acceleration of
    the track frame [m s-2])``.
    """
    p, source, scratch, law = model.parameters, model.sources[w], model.scratch[w], model.creep_law
    g = model.geometry[w]
    offset = w * N_WHEELSET
    kappa = point.curvature
    lateral_acceleration = -GRAVITY * math.sin(point.roll) - speed * speed * kappa
    transfer = p.carried_mass * lateral_acceleration * g.load_transfer_height / (2.0 * g.contact_half_distance)
    y, psi, vy = wheelset_state_relative_to_rails(point, speed, x[offset + WS_Y], x[offset + WS_PSI], x[offset + WS_VY])
    rolling = speed / g.rolling_radius
    spin_l = rolling + (x[offset + WS_OMEGA_L] if p.free_spin else 0.0)
    spin_r = rolling + (x[offset + WS_OMEGA_R] if p.free_spin else 0.0)
    if p.independent_wheels:
        spin_momentum = p.wheel_spin_inertia * (spin_l + spin_r)
    else:
        spin_momentum = p.wheelset_spin_inertia * spin_l
    track_roll_rate = speed * point.roll_slope
    contact = ContactModel(law, p.shear_modulus, p.friction, g.reference_load, p.with_contact_angle, p.with_spin)
    motion = WheelsetMotion(y, psi, vy, x[offset + WS_VPSI], x[offset + WS_VPSI] + speed * kappa, spin_l, spin_r,
                            spin_momentum, track_roll_rate, speed * (1.0 - kappa * y))  # fmt: skip
    support = WheelsetSupport(g.radius_l, g.radius_r, g.contact_half_distance, p.wheel_load + transfer,
                              p.wheel_load - transfer, p.primary_roll_stiffness, p.primary_roll_damping, support_roll,
                              support_roll_rate)  # fmt: skip
    status, lateral, yaw, axle_l, axle_r, roll_moment = wheelset_forces(
        source, scratch, contact, motion, support, out_candidates, out_wheels
    )
    if status != interp.OK:
        record_failed_query(scratch.failed_query, w, y, psi, status)
    return status, lateral, yaw, axle_l, axle_r, roll_moment, lateral_acceleration


@jit_borrowing
def _wheelset_accelerations(p, rolling_radius, x, dx, offset, forces, support, lateral_acceleration,
                            track_yaw_acceleration, acceleration):  # fmt: skip
    """Fill ``dx`` for one wheelset (nominal rolling radius ``rolling_radius`` [m]) on primary springs to a support.

    ``forces``: the contacts' ``(lateral force, yaw moment, left and right axle moments)``
    (:func:`wheelset_contact`); ``support``: the support's lateral position, velocity, yaw and
    yaw rate at the wheelset, relative to the track there.

    Returns the primary force and moment on the wheelset (the support takes the opposite).
    """
    lateral, yaw, axle_l, axle_r = forces
    support_y, support_vy, support_yaw, support_vyaw = support
    y, psi, vy, vpsi = x[offset + WS_Y], x[offset + WS_PSI], x[offset + WS_VY], x[offset + WS_VPSI]
    spring_y = -2.0 * (p.primary_lateral_stiffness * (y - support_y) + p.primary_lateral_damping * (vy - support_vy))
    yaw_arm = 2.0 * p.primary_half_spacing**2
    spring_yaw = -yaw_arm * (
        p.primary_longitudinal_stiffness * (psi - support_yaw) + p.primary_longitudinal_damping * (vpsi - support_vyaw)
    )
    dx[offset + WS_Y] = vy
    dx[offset + WS_PSI] = vpsi
    dx[offset + WS_VY] = (lateral + spring_y) / p.wheelset_mass + lateral_acceleration
    dx[offset + WS_VPSI] = (yaw + spring_yaw) / p.wheelset_yaw_inertia - track_yaw_acceleration
    # the spins: d(Omega - V / r0)/dt = M / I - a / r0 (a: the forward acceleration)
    if not p.free_spin:
        dx[offset + WS_OMEGA_L] = dx[offset + WS_OMEGA_R] = 0.0
    elif p.independent_wheels:
        dx[offset + WS_OMEGA_L] = axle_l / p.wheel_spin_inertia - acceleration / rolling_radius
        dx[offset + WS_OMEGA_R] = axle_r / p.wheel_spin_inertia - acceleration / rolling_radius
    else:
        dx[offset + WS_OMEGA_L] = (axle_l + axle_r) / p.wheelset_spin_inertia - acceleration / rolling_radius
        dx[offset + WS_OMEGA_R] = dx[offset + WS_OMEGA_L]
    return spring_y, spring_yaw


@jit_borrowing
def _secondary(p, bump_x, bump_f, kappa, y, vy, x):
    """Secondary lateral force on the bogie, its attachment at lateral ``y``, velocity ``vy``; the body's yaw.

    Returns ``(force [N], body_yaw [rad])``: the half car body (state ``x[BODY:]``; without
    one it follows the track) pulls through springs, dampers and the bump stop; at the bogie
    its axis is the chord to the other bogie, turned by ``-kappa * half_bogie_distance``.
    """
    if p.body_mass > 0.0:
        y_c, vy_c = x[BODY], x[BODY + 1]
    else:
        y_c = vy_c = 0.0
    relative = y - y_c
    force = -2.0 * (p.secondary_lateral_stiffness * relative + p.secondary_lateral_damping * (vy - vy_c))
    force += bump_stop_force(relative, p.bump_clearance, bump_x, bump_f)
    return force, -kappa * p.half_bogie_distance


@jit_borrowing
def _body_motion(p, x, dx, secondary, lateral_acceleration):
    """The half car body's derivatives under the secondary force ``secondary`` on the bogie (none: at rest)."""
    if p.body_mass > 0.0:
        dx[BODY] = x[BODY + 1]
        dx[BODY + 1] = -secondary / p.body_mass + lateral_acceleration
    else:
        dx[BODY] = dx[BODY + 1] = 0.0


@jit_borrowing
def _articulated(model, x, dx, s, speed, acceleration, out_candidates, out_wheels):
    """The articulated bogie (the seed paper's BA, reduced): two half-frames with a yaw joint.

    Each half-frame carries one pair of independent wheels rigidly (no primary suspension)
    and turns about the articulation point P at the bogie centre; the front pair sits at
    ``+a``, the rear at ``-a`` (``a`` the half wheelbase). The linkage steers each wheel about
    its own centre (its kingpin) relative to its half-frame from the articulation angle
    ``alpha = psi_F - psi_R``: with a ``steering_arm``, as the connecting rods of
    :mod:`dynamics._kernels.vehicles.linkage` close their loops; without, by ``steering_gain``
    times ``alpha`` (the front pair further into the turn, the rear pair out of it). A spring
    and damper act on ``alpha``. Every wheel has its own
    contact from a packed single-wheel table (``dynamics.ContactTable``) at its own pose:
    the left and right wheels of a pair share no axle. Coordinates ``q = (y_P, psi_F, psi_R)``
    with the mass matrix of the two half-frames (mass and yaw inertia each: half the frame's
    plus a wheelset's), generalized forces by virtual work; the secondary suspension acts at
    P (lateral, bump stop) and on each half-frame's yaw (half the bogie's yaw stiffness and
    damping each) towards the half car body.
    """
    p, sources, scratch, law = model.parameters, model.sources, model.scratch, model.creep_law
    track, track_start, track_step = model.track, model.track_start, model.track_step
    bump_x, bump_f = model.bump_travel, model.bump_force
    a, gain = p.half_wheelbase, p.steering_gain
    centre = track_point(track, track_start, track_step, s)
    kappa = centre.curvature
    lateral_acceleration = -GRAVITY * math.sin(centre.roll) - speed * speed * kappa
    y_p, v_p = x[FRAME], x[FRAME + 2]
    alpha = x[WS_PSI] - x[N_WHEELSET + WS_PSI]
    alpha_rate = x[WS_VPSI] - x[N_WHEELSET + WS_VPSI]
    q_y = q_front = q_rear = 0.0
    for w in range(2):
        g = model.geometry[w]  # the pair's wheels
        contact = ContactModel(law, p.shear_modulus, p.friction, g.reference_load, p.with_contact_angle, p.with_spin)
        e = g.wheel_centre_offset
        transfer = p.carried_mass * lateral_acceleration * g.load_transfer_height / (2.0 * g.contact_half_distance)
        rolling = speed / g.rolling_radius
        offset = w * N_WHEELSET
        x_w = a if w == 0 else -a
        steer_sign = 1.0 if w == 0 else -1.0
        psi_f, rate_f = x[offset + WS_PSI], x[offset + WS_VPSI]
        at_pair = track_point(track, track_start, track_step, s + x_w)
        kappa_w = at_pair.curvature
        relative_yaw = psi_f - kappa_w * x_w  # the half-frame's yaw relative to the track at the pair
        linkage = Linkage(a, e, p.steering_arm, p.rod_anchor_x, e - p.steering_arm + p.rod_anchor_offset)
        frame_moment = 0.0
        for side in range(2):
            if p.steering_arm > 0.0:
                steer, steer_slope = wheel_steer(linkage, alpha, w == 0, side == 0)
            else:
                steer, steer_slope = steer_sign * gain * alpha, steer_sign * gain
            steer_rate = steer_slope * alpha_rate
            e_w = e if side == 0 else -e
            # the wheel centre relative to its nominal place (the half-frame turns it about P,
            # and inwards by e (1 - cos) about the pair's centre), then relative to the rails
            y_centre = y_p + x_w * psi_f - 0.5 * kappa_w * x_w * x_w + e_w * (math.cos(relative_yaw) - 1.0)
            vy_centre = v_p + x_w * rate_f - e_w * math.sin(relative_yaw) * rate_f
            y_w, psi_w, vy_w = wheelset_state_relative_to_rails(
                at_pair, speed, y_centre, relative_yaw + steer, vy_centre
            )
            work = scratch[w]
            fields, valid, active, pose, lookup_work, per_candidate, failed_query = work
            status = contact_at(sources[w], y_w, psi_w, fields, valid, active, pose, lookup_work)
            if status != interp.OK:
                record_failed_query(failed_query, w, y_w, psi_w, status)
                return EVENT_LEFT_TABLE
            n_pose = interp.N_POSE
            psi_rate = rate_f + steer_rate
            rise_rate = (
                (pose[n_pose + 1 + side] * vy_w + pose[2 * n_pose + 1 + side] * psi_rate) if p.with_contact_angle
                else 0.0
            )  # fmt: skip
            cos_psi, sin_psi = math.cos(psi_w), math.sin(psi_w)
            ax, ay, az = axle_direction(cos_psi, sin_psi, 0.0)
            spin = rolling + (x[offset + (WS_OMEGA_L if side == 0 else WS_OMEGA_R)] if p.free_spin else 0.0)
            centre_speed = speed * (1.0 - kappa_w * (y_centre + e_w)) - e_w * rate_f
            radius = g.radius_l if side == 0 else g.radius_r
            wheel = WheelMotion(e_w + y_w, radius + pose[1 + side], cos_psi, sin_psi, ax, ay, az, centre_speed, vy_w,
                                rise_rate, psi_rate + speed * kappa_w, 0.0, spin)  # fmt: skip
            load = p.wheel_load + (transfer if side == 0 else -transfer)
            force_x, force_y, _, moment_z, axle_moment = wheel_forces(
                contact, wheel, fields[side], valid[side], side, per_candidate, load, out_candidates[w, side],
                out_wheels[w, side],
            )  # fmt: skip
            q_y += force_y
            frame_moment += x_w * force_y - e_w * force_x + moment_z
            # the linkage turns the wheel by steer(psi_F - psi_R)
            q_front += steer_slope * moment_z
            q_rear -= steer_slope * moment_z
            spin_rate = axle_moment / p.wheel_spin_inertia - acceleration / g.rolling_radius
            dx[offset + (WS_OMEGA_L if side == 0 else WS_OMEGA_R)] = spin_rate if p.free_spin else 0.0
        if w == 0:
            q_front += frame_moment
        else:
            q_rear += frame_moment
    # the articulation's spring and damper, the secondary suspension, the track frame's inertia
    joint = -(p.articulation_stiffness * alpha + p.articulation_damping * alpha_rate)
    q_front += joint
    q_rear -= joint
    secondary, body_yaw = _secondary(p, bump_x, bump_f, kappa, y_p, v_p, x)
    q_y += secondary
    half_mass = 0.5 * p.frame_mass + p.wheelset_mass
    half_inertia = 0.5 * p.frame_yaw_inertia + p.wheelset_yaw_inertia
    yaw_stiffness = p.secondary_longitudinal_stiffness * p.secondary_half_spacing**2 + 0.5 * p.secondary_yaw_stiffness
    yaw_damping = p.secondary_longitudinal_damping * p.secondary_half_spacing**2
    q_front += -yaw_stiffness * (x[WS_PSI] - body_yaw) - yaw_damping * x[WS_VPSI]
    q_rear += -yaw_stiffness * (x[N_WHEELSET + WS_PSI] - body_yaw) - yaw_damping * x[N_WHEELSET + WS_VPSI]
    q_y += 2.0 * half_mass * lateral_acceleration
    q_front += half_mass * a * lateral_acceleration
    q_rear -= half_mass * a * lateral_acceleration
    # M q'' = Q with M = [[2m, m a, -m a], [m a, J, 0], [-m a, 0, J]], J = m a^2 + I (solved in closed form)
    m, j = half_mass, half_mass * a * a + half_inertia
    determinant = j * (2.0 * m * j - 2.0 * m * m * a * a)
    acc_y = (j * j * q_y - m * a * j * q_front + m * a * j * q_rear) / determinant
    acc_front = (q_front - m * a * acc_y) / j
    acc_rear = (q_rear + m * a * acc_y) / j
    track_yaw = speed * speed * centre.curvature_slope
    acc_front -= track_yaw
    acc_rear -= track_yaw
    front, rear = 0, N_WHEELSET
    dx[front + WS_Y], dx[rear + WS_Y] = x[front + WS_VY], x[rear + WS_VY]
    dx[front + WS_PSI], dx[rear + WS_PSI] = x[front + WS_VPSI], x[rear + WS_VPSI]
    dx[front + WS_VY] = acc_y + a * acc_front
    dx[rear + WS_VY] = acc_y - a * acc_rear
    dx[front + WS_VPSI], dx[rear + WS_VPSI] = acc_front, acc_rear
    dx[FRAME], dx[FRAME + 1] = x[FRAME + 2], x[FRAME + 3]
    dx[FRAME + 2], dx[FRAME + 3] = acc_y, acc_front - acc_rear
    _body_motion(p, x, dx, secondary, lateral_acceleration)
    return EVENT_NONE


@jit_borrowing
def right_hand_side(model, t, x, dx, s, speed, acceleration, out_candidates, out_wheels):
    """Time derivative ``dx`` of the state ``x`` at distance ``s`` [m] and speed ``speed`` [m s-1].

    ``model`` is a :class:`ModelInputs` (``dynamics.simulation.inputs.kernel_inputs``): the
    parameters, the contact's input per wheelset (the packed table, or an online search's:
    :func:`dynamics._kernels.contact.online.contact_at`), the work arrays per wheelset, the creep law,
    the track samples and the bump-stop curve.
    ``out_candidates`` (W, 2, K, NC) and ``out_wheels`` (W, 2, NW) receive the contact
    details. Returns an ``EVENT_*`` code (``EVENT_LEFT_TABLE`` if a wheelset left its table).
    """
    return _equations(model.equations, model, t, x, dx, s, speed, acceleration, out_candidates, out_wheels)


def _equations(equations, model, t, x, dx, s, speed, acceleration, out_candidates, out_wheels):
    """A registered model's ``equations``, or the built-in ones: chosen by its type. Jitted code only."""
    raise NotImplementedError("_equations is called from jitted code only")


@overload(_equations, inline="always")
def _equations_by_type(equations, model, t, x, dx, s, speed, acceleration, out_candidates, out_wheels):
    if isinstance(equations, types.Dispatcher):

        def registered(equations, model, t, x, dx, s, speed, acceleration, out_candidates, out_wheels):
            return equations(model, t, x, dx, s, speed, acceleration, out_candidates, out_wheels)

        return registered

    def built_in(equations, model, t, x, dx, s, speed, acceleration, out_candidates, out_wheels):
        return _built_in_equations(model, t, x, dx, s, speed, acceleration, out_candidates, out_wheels)

    return built_in


@jit_borrowing
def _built_in_equations(model, t, x, dx, s, speed, acceleration, out_candidates, out_wheels):
    """:func:`right_hand_side` of the built-in models, chosen by ``model.parameters.model``."""
    p, track, track_start, track_step = model.parameters, model.track, model.track_start, model.track_step
    if p.model == MODEL_ARTICULATED:
        return _articulated(model, x, dx, s, speed, acceleration, out_candidates, out_wheels)
    centre = track_point(track, track_start, track_step, s)
    if p.model == MODEL_WHEELSET:
        status, lateral, yaw, axle_l, axle_r, _, lateral_acceleration = wheelset_contact_at(
            model, 0, x, centre, speed, 0.0, 0.0, out_candidates[0], out_wheels[0]
        )
        if status != interp.OK:
            return EVENT_LEFT_TABLE
        track_yaw = speed * speed * centre.curvature_slope
        _wheelset_accelerations(p, model.geometry[0].rolling_radius, x, dx, 0, (lateral, yaw, axle_l, axle_r),
                                (0.0, 0.0, 0.0, 0.0), lateral_acceleration, track_yaw, acceleration)  # fmt: skip
        return EVENT_NONE
    # Two-axle bogie: wheelset 0 leads at +a, wheelset 1 trails at -a.
    kappa, theta = centre.curvature, centre.roll
    frame_acceleration = -GRAVITY * math.sin(theta) - speed * speed * kappa
    y_f, psi_f, vy_f, vpsi_f = x[FRAME], x[FRAME + 1], x[FRAME + 2], x[FRAME + 3]
    rolls = p.primary_roll_stiffness > 0.0
    phi_f, vphi_f = (x[FRAME_ROLL], x[FRAME_ROLL + 1]) if rolls else (0.0, 0.0)
    theta_slope = centre.roll_slope if rolls else 0.0
    frame_force = frame_moment = frame_roll_moment = 0.0
    a = p.half_wheelbase
    for w in range(2):
        x_w = a if w == 0 else -a
        axle = track_point(track, track_start, track_step, s + x_w)
        support_roll = support_roll_rate = 0.0
        if rolls:  # the frame's roll relative to the track at this axle: less the track's twist from the centre
            support_roll = phi_f + theta - axle.roll
            twist_slope = theta_slope - axle.roll_slope
            support_roll_rate = vphi_f + speed * twist_slope
        status, lateral, yaw, axle_l, axle_r, roll_moment, lateral_acceleration = wheelset_contact_at(
            model, w, x, axle, speed, support_roll, support_roll_rate, out_candidates[w], out_wheels[w]
        )
        if status != interp.OK:
            return EVENT_LEFT_TABLE
        frame_roll_moment -= roll_moment
        # The frame's point above the axle, relative to the track there: the track bends
        # kappa x^2 / 2 towards the curve's centre and turns by kappa x over the distance x.
        # The frame's roll moves its primary attachments, below its centre, sideways.
        support_y = y_f + x_w * psi_f - 0.5 * kappa * x_w * x_w + p.primary_lateral_arm * phi_f
        support_vy = vy_f + x_w * vpsi_f + p.primary_lateral_arm * vphi_f
        support_yaw = psi_f - kappa * x_w
        track_yaw = speed * speed * axle.curvature_slope
        spring_y, spring_yaw = _wheelset_accelerations(
            p, model.geometry[w].rolling_radius, x, dx, w * N_WHEELSET, (lateral, yaw, axle_l, axle_r),
            (support_y, support_vy, support_yaw, vpsi_f), lateral_acceleration, track_yaw, acceleration,
        )  # fmt: skip
        frame_force -= spring_y
        frame_moment -= spring_yaw + x_w * spring_y
        frame_roll_moment -= p.primary_lateral_arm * spring_y
    # Secondary suspension to the car body (at the bogie, the body's axis is the chord to
    # the other bogie: turned by -kappa * half_bogie_distance relative to the track here).
    arm = p.secondary_lateral_arm
    bump_x, bump_f = model.bump_travel, model.bump_force
    secondary, body_yaw = _secondary(p, bump_x, bump_f, kappa, y_f - arm * phi_f, vy_f - arm * vphi_f, x)
    yaw_stiffness = 2.0 * p.secondary_longitudinal_stiffness * p.secondary_half_spacing**2 + p.secondary_yaw_stiffness
    yaw_damping = 2.0 * p.secondary_longitudinal_damping * p.secondary_half_spacing**2
    secondary_moment = -yaw_stiffness * (psi_f - body_yaw) - yaw_damping * vpsi_f
    track_yaw = speed * speed * centre.curvature_slope
    dx[FRAME] = vy_f
    dx[FRAME + 1] = vpsi_f
    dx[FRAME + 2] = (frame_force + secondary) / p.frame_mass + frame_acceleration
    dx[FRAME + 3] = (frame_moment + secondary_moment) / p.frame_yaw_inertia - track_yaw
    _body_motion(p, x, dx, secondary, frame_acceleration)
    if rolls:  # on the primary springs and the secondary's roll stiffness to the body (which follows the track)
        frame_roll_moment -= p.secondary_roll_stiffness * phi_f + p.secondary_roll_damping * vphi_f + arm * secondary
        # The lateral forces' moments count from their steady values on the curve, which the
        # wheel loads' quasi-static transfer already carries: (m_f + m_b) a through the
        # primary, m_b a through the secondary (a: the track's lateral acceleration).
        steady = p.primary_lateral_arm * (p.frame_mass + p.body_mass) + arm * p.body_mass
        frame_roll_moment += steady * frame_acceleration
        track_roll_acceleration = speed * speed * centre.roll_second_derivative
        dx[FRAME_ROLL] = vphi_f
        dx[FRAME_ROLL + 1] = frame_roll_moment / p.frame_roll_inertia - track_roll_acceleration
    else:
        dx[FRAME_ROLL] = dx[FRAME_ROLL + 1] = 0.0
    return EVENT_NONE


def state_names(model: int) -> tuple[str, ...]:
    """Names of the state vector's entries for ``model`` (wheelset entries suffixed by number)."""
    if model == MODEL_WHEELSET:
        return WHEELSET_STATE
    wheelsets = tuple(f"{name}_{w}" for w in range(2) for name in WHEELSET_STATE)
    if model == MODEL_ARTICULATED:
        return wheelsets + ARTICULATION_STATE + BODY_STATE
    return wheelsets + FRAME_STATE + BODY_STATE + FRAME_ROLL_STATE


def consistent_articulated_state(x: np.ndarray, half_wheelbase: float) -> np.ndarray:
    """An articulated bogie's state with its dependent entries set from the independent ones.

    Independent: the articulation point (``FRAME``, ``FRAME + 2``) and the half-frames'
    yaws and rates; dependent: each wheel pair's lateral displacement and velocity (the
    point at ``+-half_wheelbase``) and the articulation angle and rate. The integrator keeps
    these linear relations exactly once they hold.
    """
    x = x.copy()
    a = half_wheelbase
    front, rear = 0, N_WHEELSET
    x[front + WS_Y] = x[FRAME] + a * x[front + WS_PSI]
    x[rear + WS_Y] = x[FRAME] - a * x[rear + WS_PSI]
    x[front + WS_VY] = x[FRAME + 2] + a * x[front + WS_VPSI]
    x[rear + WS_VY] = x[FRAME + 2] - a * x[rear + WS_VPSI]
    x[FRAME + 1] = x[front + WS_PSI] - x[rear + WS_PSI]
    x[FRAME + 3] = x[front + WS_VPSI] - x[rear + WS_VPSI]
    return x


@jit
def jacobian(model, x0, speed, step, out, out_candidates, out_wheels):
    """Central-difference Jacobian ``out`` (n, n) of :func:`right_hand_side` at ``x0`` on the track at s = 50 m.

    ``step`` is the perturbation of every state entry. Returns ``(EVENT_* code, index of
    the entry whose perturbation failed or -1)``.
    """
    n = x0.size
    x = x0.copy()
    plus, minus = np.empty(n), np.empty(n)
    for j in range(n):
        for sign, derivative in ((1.0, plus), (-1.0, minus)):
            x[j] = x0[j] + sign * step
            code = right_hand_side(model, 0.0, x, derivative, 50.0, speed, 0.0, out_candidates, out_wheels)
            if code != EVENT_NONE:
                return code, j
        x[j] = x0[j]
        for i in range(n):
            out[i, j] = (plus[i] - minus[i]) / (2.0 * step)
    return EVENT_NONE, -1


@jit
def quasi_static_sweep(model, ys, psi, speed, out_status, out_lateral, out_candidates, out_wheels):
    """The first wheelset's contact at each lateral displacement ``ys`` [m], yaw ``psi`` [rad].

    The wheelset at rest relative to the frame moving at ``speed`` [m s-1] on straight track,
    its wheels spinning at rolling speed. Row ``q`` of ``out_status`` (the lookup's status),
    ``out_lateral`` (the lateral contact force [N]), ``out_candidates`` (n, 2, K, NC) and
    ``out_wheels`` (n, 2, NW), as a simulation records them; NaN where the status is not OK.
    """
    x = np.zeros(N_WHEELSET)
    for q in range(ys.size):
        x[WS_Y], x[WS_PSI] = ys[q], psi
        status, lateral, _, _, _, _, _ = wheelset_contact(
            model, 0, x, 50.0, speed, 0.0, 0.0, out_candidates[q], out_wheels[q]
        )
        out_status[q] = status
        out_lateral[q] = lateral if status == interp.OK else np.nan
        if status != interp.OK:
            out_candidates[q] = np.nan
            out_wheels[q] = np.nan


__all__ = ["ModelParameters", "right_hand_side", "jacobian", "quasi_static_sweep", "new_scratch", "state_names"]
