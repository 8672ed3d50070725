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
a half car body moving laterally. Vertical and roll dynamics of the frame and the body are
left out (the wheel loads are quasi-static).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import interp
from ._jit import jit
from .wheelset_forces import new_scratch, wheelset_forces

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
N_WHEELSET = len(WHEELSET_STATE)
WS_Y, WS_PSI, WS_VY, WS_VPSI, WS_OMEGA_L, WS_OMEGA_R = range(N_WHEELSET)
FRAME = 2 * N_WHEELSET
BODY = FRAME + len(FRAME_STATE)

MODEL_WHEELSET = 0
MODEL_BOGIE = 1

#: Track columns: curvature [m-1], track roll angle [rad] (cant and cross level, Rx sense:
#: positive lifts the left rail), lateral alignment [m].
TRACK_COLUMNS = ("curvature", "roll_angle", "alignment")
T_KAPPA, T_THETA, T_ALIGN = range(len(TRACK_COLUMNS))

#: Events that stop (or flag) a run.
EVENT_NONE = 0
EVENT_LEFT_TABLE = 1
EVENT_DIVERGED = 2
EVENT_NADAL = 3


class ModelParameters(NamedTuple):
    """Model parameters as the kernels take them (SI). Built by ``dynamics.vehicle``."""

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
    frame_mass: float
    frame_yaw_inertia: float
    half_wheelbase: float
    secondary_lateral_stiffness: float  # per bogie side
    secondary_lateral_damping: float
    secondary_longitudinal_stiffness: float
    secondary_longitudinal_damping: float
    secondary_half_spacing: float
    secondary_yaw_stiffness: float  # bending, [N m rad-1]
    bump_clearance: float  # [m]
    body_mass: float  # half car body on this bogie; 0: the body follows the track
    half_bogie_distance: float  # bogie position ahead of the car body centre [m]
    wheel_load: float  # static vertical load per wheel [N]
    carried_mass: float  # mass per axle whose lateral acceleration transfers load [kg]
    load_transfer_height: float  # its centre of gravity above the rails [m]
    contact_half_distance: float  # half the lateral distance of the contact points [m]
    shear_modulus: float
    friction: float
    reference_load: float  # normal load of the table's semi-axes [N]
    radius_l: float  # nominal rolling radii of the table's assembly [m]
    radius_r: float
    rolling_radius: float  # centred wheelset's rolling radius: Omega = V / r0 rolls freely [m]
    free_spin: bool  # False: Omega = V / r0 (no rotation perturbation)
    with_contact_angle: bool  # False: no gravitational stiffness (textbook model)
    with_spin: bool  # False: no spin creepage


@jit
def track_at(track, track_start, track_step, s, column):
    """A track column linearly interpolated at distance ``s`` [m] (held at the ends)."""
    x = (s - track_start) / track_step
    n = track.shape[0]
    if not x > 0.0:
        return track[0, column]
    if x >= n - 1:
        return track[n - 1, column]
    i = int(x)
    f = x - i
    return (1.0 - f) * track[i, column] + f * track[i + 1, column]


@jit
def track_slope(track, track_start, track_step, s, column):
    """d/ds of a track column at ``s`` (central difference over one sample). [unit m-1]"""
    h = track_step
    return (track_at(track, track_start, h, s + h, column) - track_at(track, track_start, h, s - h, column)) / (2 * h)


@jit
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
    else:
        force = np.interp(travel, bump_x, bump_f)
    return -force if displacement > 0.0 else force


@jit
def wheelset_state_relative_to_rails(track, track_start, track_step, s, speed, y, psi, vy):
    """Lateral displacement, yaw and lateral velocity relative to the rails (alignment removed)."""
    alignment = track_at(track, track_start, track_step, s, T_ALIGN)
    slope = track_slope(track, track_start, track_step, s, T_ALIGN)
    return y - alignment, psi - slope, vy - speed * slope


@jit
def wheelset_contact(
    p, contact, source, scratch, law, track, track_start, track_step, x, offset, s, speed, out_candidates, out_wheels
):  # fmt: skip
    """Contact forces of the wheelset whose state starts at ``x[offset]``, at distance ``s``.

    Returns ``(status, lateral force [N], yaw moment [N m], axle moments of the left and
    right wheels [N m], lateral acceleration of the track frame [m s-2])``.
    """
    kappa = track_at(track, track_start, track_step, s, T_KAPPA)
    theta = track_at(track, track_start, track_step, s, T_THETA)
    lateral_acceleration = -GRAVITY * math.sin(theta) - speed * speed * kappa
    transfer = p.carried_mass * lateral_acceleration * p.load_transfer_height / (2.0 * p.contact_half_distance)
    y, psi, vy = wheelset_state_relative_to_rails(
        track, track_start, track_step, s, speed, x[offset + WS_Y], x[offset + WS_PSI], x[offset + WS_VY]
    )
    rolling = speed / p.rolling_radius
    spin_l = rolling + (x[offset + WS_OMEGA_L] if p.free_spin else 0.0)
    spin_r = rolling + (x[offset + WS_OMEGA_R] if p.free_spin else 0.0)
    status, lateral, yaw, axle_l, axle_r = wheelset_forces(
        contact, source, scratch, law, p.shear_modulus, p.friction, p.reference_load, p.radius_l, p.radius_r,
        p.with_contact_angle, p.with_spin, y, psi, vy, x[offset + WS_VPSI], x[offset + WS_VPSI] + speed * kappa,
        spin_l, spin_r, speed * (1.0 - kappa * y), p.wheel_load + transfer, p.wheel_load - transfer, out_candidates,
        out_wheels,
    )  # fmt: skip
    return status, lateral, yaw, axle_l, axle_r, lateral_acceleration


@jit
def _wheelset_accelerations(p, x, dx, offset, lateral, yaw, axle_l, axle_r, support_y, support_vy, support_yaw,
                            support_vyaw, lateral_acceleration, track_yaw_acceleration, acceleration):  # fmt: skip
    """Fill ``dx`` for one wheelset on primary springs to a support moving as given.

    Returns the primary force and moment on the wheelset (the support takes the opposite).
    """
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
        dx[offset + WS_OMEGA_L] = axle_l / p.wheel_spin_inertia - acceleration / p.rolling_radius
        dx[offset + WS_OMEGA_R] = axle_r / p.wheel_spin_inertia - acceleration / p.rolling_radius
    else:
        dx[offset + WS_OMEGA_L] = (axle_l + axle_r) / p.wheelset_spin_inertia - acceleration / p.rolling_radius
        dx[offset + WS_OMEGA_R] = dx[offset + WS_OMEGA_L]
    return spring_y, spring_yaw


@jit
def right_hand_side(model, t, x, dx, s, speed, acceleration, out_candidates, out_wheels):
    """Time derivative ``dx`` of the state ``x`` at distance ``s`` [m] and speed ``speed`` [m s-1].

    ``model`` is ``(p, contact, sources, scratch, law, track, track_start, track_step,
    bump_x, bump_f)`` (``dynamics.simulate.kernel_inputs``): the parameters, the contact
    provider (:mod:`dynamics._kernels.online`) and its input per wheelset (the packed table),
    a work tuple per wheelset, the creep law, the track samples and the bump-stop curve.
    ``out_candidates`` (W, 2, K, NC) and ``out_wheels`` (W, 2, NW) receive the contact
    details. Returns an ``EVENT_*`` code (``EVENT_LEFT_TABLE`` if a wheelset left its table).
    """
    p, contact, sources, scratch, law, track, track_start, track_step, bump_x, bump_f = model
    if p.model == MODEL_WHEELSET:
        status, lateral, yaw, axle_l, axle_r, lateral_acceleration = wheelset_contact(
            p, contact, sources[0], scratch[0], law, track, track_start, track_step, x, 0, s, speed, out_candidates[0],
            out_wheels[0],
        )  # fmt: skip
        if status != interp.OK:
            return EVENT_LEFT_TABLE
        track_yaw = speed * speed * track_slope(track, track_start, track_step, s, T_KAPPA)
        _wheelset_accelerations(p, x, dx, 0, lateral, yaw, axle_l, axle_r, 0.0, 0.0, 0.0, 0.0, lateral_acceleration,
                                track_yaw, acceleration)  # fmt: skip
        return EVENT_NONE
    # Two-axle bogie: wheelset 0 leads at +a, wheelset 1 trails at -a.
    kappa = track_at(track, track_start, track_step, s, T_KAPPA)
    theta = track_at(track, track_start, track_step, s, T_THETA)
    frame_acceleration = -GRAVITY * math.sin(theta) - speed * speed * kappa
    y_f, psi_f, vy_f, vpsi_f = x[FRAME], x[FRAME + 1], x[FRAME + 2], x[FRAME + 3]
    frame_force = frame_moment = 0.0
    a = p.half_wheelbase
    for w in range(2):
        x_w = a if w == 0 else -a
        s_w = s + x_w
        status, lateral, yaw, axle_l, axle_r, lateral_acceleration = wheelset_contact(
            p, contact, sources[w], scratch[w], law, track, track_start, track_step, x, w * N_WHEELSET, s_w, speed,
            out_candidates[w], out_wheels[w],
        )  # fmt: skip
        if status != interp.OK:
            return EVENT_LEFT_TABLE
        # The frame's point above the axle, relative to the track there: the track bends
        # kappa x^2 / 2 towards the curve's centre and turns by kappa x over the distance x.
        support_y = y_f + x_w * psi_f - 0.5 * kappa * x_w * x_w
        support_yaw = psi_f - kappa * x_w
        track_yaw = speed * speed * track_slope(track, track_start, track_step, s_w, T_KAPPA)
        spring_y, spring_yaw = _wheelset_accelerations(
            p, x, dx, w * N_WHEELSET, lateral, yaw, axle_l, axle_r, support_y, vy_f + x_w * vpsi_f, support_yaw,
            vpsi_f, lateral_acceleration, track_yaw, acceleration,
        )  # fmt: skip
        frame_force -= spring_y
        frame_moment -= spring_yaw + x_w * spring_y
    # Secondary suspension to the car body (at the bogie, the body's axis is the chord to
    # the other bogie: turned by -kappa * half_bogie_distance relative to the track here).
    if p.body_mass > 0.0:
        y_c, vy_c = x[BODY], x[BODY + 1]
    else:
        y_c = vy_c = 0.0
    relative = y_f - y_c
    secondary = -2.0 * (p.secondary_lateral_stiffness * relative + p.secondary_lateral_damping * (vy_f - vy_c))
    secondary += bump_stop_force(relative, p.bump_clearance, bump_x, bump_f)
    body_yaw = -kappa * p.half_bogie_distance
    yaw_stiffness = 2.0 * p.secondary_longitudinal_stiffness * p.secondary_half_spacing**2 + p.secondary_yaw_stiffness
    yaw_damping = 2.0 * p.secondary_longitudinal_damping * p.secondary_half_spacing**2
    secondary_moment = -yaw_stiffness * (psi_f - body_yaw) - yaw_damping * vpsi_f
    track_yaw = speed * speed * track_slope(track, track_start, track_step, s, T_KAPPA)
    dx[FRAME] = vy_f
    dx[FRAME + 1] = vpsi_f
    dx[FRAME + 2] = (frame_force + secondary) / p.frame_mass + frame_acceleration
    dx[FRAME + 3] = (frame_moment + secondary_moment) / p.frame_yaw_inertia - track_yaw
    if p.body_mass > 0.0:
        dx[BODY] = vy_c
        dx[BODY + 1] = -secondary / p.body_mass + frame_acceleration
    else:
        dx[BODY] = dx[BODY + 1] = 0.0
    return EVENT_NONE


def state_names(model: int) -> tuple[str, ...]:
    """Names of the state vector's entries for ``model`` (wheelset entries suffixed by number)."""
    if model == MODEL_WHEELSET:
        return WHEELSET_STATE
    wheelsets = tuple(f"{name}_{w}" for w in range(2) for name in WHEELSET_STATE)
    return wheelsets + FRAME_STATE + BODY_STATE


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
def lateral_force_sweep(model, ys, psi, speed, out, out_candidates, out_wheels):
    """Lateral contact force on the first wheelset at each ``ys`` (yaw ``psi``), into ``out`` [N].

    NaN where the pose is outside the table.
    """
    p, contact, sources, scratch, law, track, track_start, track_step, bump_x, bump_f = model
    x = np.zeros(N_WHEELSET)
    for q in range(ys.size):
        x[WS_Y], x[WS_PSI] = ys[q], psi
        status, lateral, _, _, _, _ = wheelset_contact(
            p, contact, sources[0], scratch[0], law, track, track_start, track_step, x, 0, 50.0, speed,
            out_candidates[0], out_wheels[0],
        )  # fmt: skip
        out[q] = lateral if status == interp.OK else np.nan


__all__ = ["ModelParameters", "right_hand_side", "jacobian", "lateral_force_sweep", "new_scratch", "state_names"]
