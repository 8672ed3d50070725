"""Wheel/rail forces on one wheelset from the packed contact table (numba kernel).

One call interpolates the table (or searches the contact) at the wheelset's pose relative
to the rails, shares each wheel's vertical load among its candidates
(:func:`share_normal_load`), evaluates the creepages and the creep law at every loaded
candidate and sums the forces into the lateral force, the yaw moment and each wheel's moment
about the axle (track axes, wheelset centre). :func:`wheel_forces` does this for one wheel
about a given reference point (the articulated bogie's wheels, which share no axle).
Frames and signs: ``docs/conventions.md`` and :mod:`dynamics._kernels.contact.kinematics`.

The wheelset's roll and height follow the table (quasi-static vertical equilibrium); their
rates, from the table's slopes and the lateral and yaw rates, enter the creepages (the
``r0 phi_dot`` of the textbook lateral creepage). Lever arms are taken from the reference point on the axle
(:func:`contact_point`), so that a wheel spinning at a held pose has no velocity along its
contact normals.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._jit import jit, jit_borrowing
from ..contact import interp
from ..contact.kinematics import (
    _NORMAL_Y,
    WheelMotion,
    axle_direction,
    creepages_of,
    dissipated_power,
    lever_arm,
    share_normal_load,
    wear_number,
)
from ..contact.online import contact_at
from ..creep.laws import CreepContact, creep_forces

#: Per-candidate results, last axis of the candidate record (``CF_*``, candidate forces; not the
#: search's per-candidate geometry ``contact_tables._kernels.search.C_*``, nor the table's
#: ``interp.FIELDS``).
CANDIDATE_FIELDS = (
    "normal_force",
    "creep_force_x",
    "creep_force_y",
    "spin_moment",
    "creepage_x",
    "creepage_y",
    "spin_creepage",
    "rolling_radius",
    "s_wheel",
    "contact_angle",
)
N_CANDIDATE_FIELDS = len(CANDIDATE_FIELDS)
CF_NORMAL, CF_FX, CF_FY, CF_MZ, CF_XI_X, CF_XI_Y, CF_SPIN, CF_RADIUS, CF_S_WHEEL, CF_ANGLE = range(N_CANDIDATE_FIELDS)

#: Per-wheel results, last axis of the wheel record (``W_*``).
WHEEL_FIELDS = ("lateral_force", "vertical_force", "flange_angle", "wear_number", "dissipated_power", "angle_of_attack")
N_WHEEL_FIELDS = len(WHEEL_FIELDS)
W_LATERAL, W_VERTICAL, W_FLANGE_ANGLE, W_WEAR, W_POWER, W_ATTACK = range(N_WHEEL_FIELDS)

_F_CONTACT_Y = interp.FIELDS.index("contact_y")
_F_CONTACT_Z = interp.FIELDS.index("contact_z")
_F_RADIUS = interp.FIELDS.index("rolling_radius")
_F_ANGLE = interp.FIELDS.index("contact_angle")
_F_S_WHEEL = interp.FIELDS.index("s_wheel")
_F_A = interp.FIELDS.index("semi_axis_a")
_F_B = interp.FIELDS.index("semi_axis_b")
_F_K = interp.FIELDS.index("hertz_stiffness")
_F_C11 = interp.FIELDS.index("kalker_c11")
_F_WEIGHT = interp.FIELDS.index("sharing_weight")

#: A candidate counts as loaded, for the wheel's flange angle, above this share of the wheel load.
LOADED_SHARE = 0.01


class ContactModel(NamedTuple):
    """What a contact's forces depend on besides its geometry and motion: the law, the material, the switches."""

    law: object  # creep law (dynamics.creep.creep_law of its spec)
    shear_modulus: float  # G [Pa]
    friction: float  # friction coefficient [1]
    reference_load: float  # normal load of the table's semi-axes, which scale as (N / reference_load)^(1/3) [N]
    #: False turns the contact angle off in the force directions and creepages (no gravitational
    #: stiffness), with the roll and height rates and the gyroscopic moments: the textbook model.
    with_contact_angle: bool
    with_spin: bool  # False turns the spin creepage off


class WheelsetMotion(NamedTuple):
    """A wheelset's pose relative to the rails and its rates (:func:`wheelset_forces`' parameters)."""

    y: float  # lateral displacement relative to the rails [m]
    psi: float  # yaw relative to the rails [rad]
    y_dot: float  # lateral velocity relative to the rails [m s-1]
    psi_dot: float  # yaw rate relative to the track [rad s-1]
    yaw_rate: float  # absolute yaw rate: the wheelset's plus the track's V kappa [rad s-1]
    spin_rate_l: float  # spin of the left wheel about the axle, positive rolling forward [rad s-1]
    spin_rate_r: float  # and of the right wheel (equal on a rigid axle) [rad s-1]
    spin_momentum: float  # H, angular momentum of what spins about the axle [N m s]
    track_roll_rate: float  # roll rate of the track at the wheelset, V dtheta/ds [rad s-1]
    speed: float  # forward speed of the wheelset centre [m s-1]


class WheelsetSupport(NamedTuple):
    """The wheelset's nominal geometry and what carries it (:func:`wheelset_forces`' parameters)."""

    radius_l: float  # nominal rolling radii of the table's assembly [m]
    radius_r: float
    contact_half_distance: float  # b, half the lateral distance of the centred wheelset's contact points [m]
    load_l: float  # vertical load on each wheel with the wheelset level on its primary suspension [N]
    load_r: float
    roll_stiffness: float  # the primary suspension's roll stiffness 2 k_z b1^2 [N m rad-1]; 0: loads as given
    roll_damping: float  # and damping 2 c_z b1^2 [N m s rad-1]
    roll: float  # roll of the support (the bogie frame) relative to the track at the wheelset [rad]
    roll_rate: float  # and its rate [rad s-1]


class Scratch(NamedTuple):
    """Work arrays of one wheelset's contact (:func:`new_scratch`), rewritten at every evaluation."""

    fields: np.ndarray  # (2, K, NF) interpolated fields
    valid: np.ndarray  # (2, K) each candidate's share
    active: np.ndarray  # (2,) touching candidate, int64
    pose: np.ndarray  # (3 N_POSE,) pose values, their slopes by y and by psi
    lookup_work: np.ndarray  # (3, NF) the lookup's work rows
    #: (7, K) gap, cos and sin of the contact angle, stiffness, vertical per normal, N, N of the first share
    per_candidate: np.ndarray
    failed_query: np.ndarray  # (4,) the run's last failed lookup, shared by its wheelsets (record_failed_query)


@jit
def new_scratch(candidates, failed_query):
    """Work arrays for :func:`wheelset_forces` with ``candidates`` per side.

    ``failed_query`` (4,), one array shared by all wheelsets of a run: the models write the
    last lookup that failed into it (:func:`record_failed_query`).
    """
    return Scratch(
        np.zeros((2, candidates, interp.N_FIELDS)),  # fields
        np.zeros((2, candidates)),  # valid
        np.zeros(2, dtype=np.int64),  # active
        np.zeros(3 * interp.N_POSE),  # pose
        np.zeros((3, interp.N_FIELDS)),  # lookup_work
        np.zeros((7, candidates)),  # per_candidate
        failed_query,
    )


@jit_borrowing
def record_failed_query(failed_query, wheelset, y, psi, status):
    """Keep a failed lookup in ``failed_query`` (4,): wheelset index, ``y`` [m], ``psi`` [rad], status.

    Each failure overwrites the one before: a step that fails is tried again shorter, and the
    run ends at the failure that comes last, so the record holds the one that ended it, from
    which Python says which wheelset left its table, by which coordinate and how far.
    """
    failed_query[0], failed_query[1], failed_query[2], failed_query[3] = wheelset, y, psi, status


@jit_borrowing
def contact_point(f, side, sd, cd, motion):
    """The wheel's material point at a candidate, from the reference point on the axle, track axes. [m]

    ``f``: the candidate's fields; ``sd, cd``: sine and cosine of its contact angle;
    ``motion``: the wheel's :class:`WheelMotion` (its reference point and axle direction). The
    wheel's point lies a vertical ``gap`` above the rail's (``contact_y``, ``contact_z``); its
    track-x lever arm is :func:`dynamics._kernels.contact.kinematics.lever_arm`.
    """
    py = f[_F_CONTACT_Y] - motion.y_ref
    pz = f[_F_CONTACT_Z] + f[interp.F_GAP] - motion.axle_height
    return lever_arm(side, sd, cd, py, pz, motion.ax, motion.ay, motion.az), py, pz


@jit_borrowing
def _contact_creep(contact, motion, f, side, normal, sd, cd, out):
    """Creepages and creep forces of one candidate carrying ``normal`` into ``out``.

    ``contact``: the :class:`ContactModel`; ``motion``: the wheel's :class:`WheelMotion`;
    ``f``: the candidate's fields; ``sd, cd``: sine and cosine of its contact angle.
    """
    if normal <= 0.0:
        for n in range(N_CANDIDATE_FIELDS):
            out[n] = 0.0
        return
    px, py, pz = contact_point(f, side, sd, cd, motion)
    xi_x, xi_y, spin = creepages_of(side, sd, cd, px, py, pz, motion)
    if not contact.with_spin:
        spin = 0.0
    size = np.cbrt(normal / contact.reference_load)  # Hertz: the semi-axes grow as N^(1/3)
    patch = CreepContact(f[_F_A] * size, f[_F_B] * size, f[_F_C11], f[_F_C11 + 1], f[_F_C11 + 2], f[_F_C11 + 3],
                         contact.shear_modulus, contact.friction, normal)  # fmt: skip
    fx, fy, mz = creep_forces(contact.law, patch, xi_x, xi_y, spin, motion.speed)
    out[CF_NORMAL], out[CF_FX], out[CF_FY], out[CF_MZ] = normal, fx, fy, mz
    out[CF_XI_X], out[CF_XI_Y], out[CF_SPIN] = xi_x, xi_y, spin
    out[CF_RADIUS], out[CF_S_WHEEL], out[CF_ANGLE] = f[_F_RADIUS], f[_F_S_WHEEL], f[_F_ANGLE]


@jit_borrowing
def wheel_forces(contact, motion, fields, valid, side, per_candidate, load, out_candidates, out_wheel):
    """Contact forces on one wheel from its interpolated candidates.

    ``contact``: the :class:`ContactModel`; ``fields`` (K, NF) and ``valid`` (K,) are the
    wheel's side of a lookup; ``per_candidate`` the work rows of :func:`new_scratch`. The
    wheel's vertical ``load`` [N] is shared among the candidates (twice, the creep forces'
    vertical parts in the second share); creepages are taken at each contact point relative
    to the reference point of ``motion``, the wheel's :class:`WheelMotion`. Fills
    ``out_candidates`` (K, N_CANDIDATE_FIELDS) and ``out_wheel`` (N_WHEEL_FIELDS,) as
    :func:`wheelset_forces` does.

    Returns
    -------
    force_x, force_y, force_z : float
        Resultant of the wheel's contact forces, track axes. [N]
    moment_z : float
        Their moment about track z through the reference point. [N m]
    axle_moment : float
        Their moment about the axle. [N m]
    """
    gaps, cosines, sines, stiffness = per_candidate[0], per_candidate[1], per_candidate[2], per_candidate[3]
    vertical_per_normal, normal, first_normal = per_candidate[4], per_candidate[5], per_candidate[6]
    k_max = valid.shape[0]
    sign = _NORMAL_Y[side]
    with_contact_angle = contact.with_contact_angle
    for k in range(k_max):
        gaps[k] = fields[k, interp.F_GAP]
        if valid[k] > 0.0:
            cosines[k], sines[k] = math.cos(fields[k, _F_ANGLE]), math.sin(fields[k, _F_ANGLE])
        else:  # a branch absent at this pose carries nothing: its angle's trigonometry is not needed
            cosines[k], sines[k] = 1.0, 0.0
        # A branch valid at only some corners of the cell fades in with its weight share w
        # there (interp.lookup's out_valid), smoothly (3 w^2 - 2 w^3: no kink in the forces);
        # a shallow gap minimum carries its sharing weight's share of it
        # (contact_tables._kernels.search.sharing_weights).
        share = valid[k]
        stiffness[k] = fields[k, _F_K] * fields[k, _F_WEIGHT] * share * share * (3.0 - 2.0 * share)
        vertical_per_normal[k] = cosines[k]
    share_normal_load(load, gaps, cosines, stiffness, vertical_per_normal, valid, normal)
    for k in range(k_max):
        # without the contact angle (the textbook model) the forces and creepages take delta = 0
        sd, cd = (sines[k], cosines[k]) if with_contact_angle else (0.0, 1.0)
        _contact_creep(contact, motion, fields[k], side, normal[k], sd, cd, out_candidates[k])
    if with_contact_angle:
        # The creep forces' vertical parts carry load too: share it once more with them,
        # keeping each creep force's ratio to its normal force (the balance uses that ratio).
        for k in range(k_max):
            if normal[k] > 0.0:
                ratio = out_candidates[k, CF_FY] / normal[k]
                vertical_per_normal[k] = cosines[k] - sign * sines[k] * ratio
            first_normal[k] = normal[k]
        share_normal_load(load, gaps, cosines, stiffness, vertical_per_normal, valid, normal)
        for k in range(k_max):
            out = out_candidates[k]
            if first_normal[k] > 0.0 and normal[k] > 0.0:
                scale = normal[k] / first_normal[k]
                out[CF_NORMAL], out[CF_FX], out[CF_FY], out[CF_MZ] = (
                    normal[k],
                    out[CF_FX] * scale,
                    out[CF_FY] * scale,
                    out[CF_MZ] * scale,
                )
            elif first_normal[k] > 0.0 or normal[k] > 0.0:  # out of, or into, contact in the second share
                _contact_creep(contact, motion, fields[k], side, normal[k], sines[k], cosines[k], out)
    wheel_x = wheel_y = wheel_z = moment_z = axle_moment = wear = power = 0.0
    flange_angle = 0.0
    for k in range(k_max):
        if normal[k] <= 0.0:
            continue
        f = fields[k]
        out = out_candidates[k]
        sd, cd = (sines[k], cosines[k]) if with_contact_angle else (0.0, 1.0)
        # normal (0, sign sd, cd), lateral tangent (0, cd, -sign sd): docs of dynamics._kernels.contact.kinematics
        force_x = out[CF_FX]
        force_y = normal[k] * sign * sd + out[CF_FY] * cd
        force_z = normal[k] * cd - out[CF_FY] * sign * sd
        px, py, pz = contact_point(f, side, sd, cd, motion)
        # moment of the force about the reference point plus the spin moment about the normal
        mx = py * force_z - pz * force_y
        my = pz * force_x - px * force_z + out[CF_MZ] * sign * sd
        mz = px * force_y - py * force_x + out[CF_MZ] * cd
        wheel_x += force_x
        wheel_y += force_y
        wheel_z += force_z
        moment_z += mz
        axle_moment += mx * motion.ax + my * motion.ay + mz * motion.az
        wear += wear_number(out[CF_FX], out[CF_FY], out[CF_MZ], out[CF_XI_X], out[CF_XI_Y], out[CF_SPIN], False)
        power += dissipated_power(
            motion.speed, out[CF_FX], out[CF_FY], out[CF_MZ], out[CF_XI_X], out[CF_XI_Y], out[CF_SPIN]
        )
        if normal[k] * cd > LOADED_SHARE * load:
            flange_angle = max(flange_angle, f[_F_ANGLE])
    out_wheel[W_LATERAL] = sign * wheel_y  # on the rail, towards the field side
    out_wheel[W_VERTICAL] = wheel_z
    out_wheel[W_FLANGE_ANGLE] = flange_angle
    out_wheel[W_WEAR] = wear
    out_wheel[W_POWER] = power
    out_wheel[W_ATTACK] = math.atan2(motion.sin_psi, motion.cos_psi)  # the wheel's yaw relative to the rails
    return wheel_x, wheel_y, wheel_z, moment_z, axle_moment


@jit_borrowing
def wheelset_forces(source, scratch, contact, motion, support, out_candidates, out_wheels):
    """Contact forces, and the gyroscopic moments, on a wheelset at pose ``(y, psi)`` relative to the rails.

    Parameters
    ----------
    source : tuple
        The packed table (``ContactTable.packed``), or the packed assembly of an
        online search (:func:`dynamics._kernels.contact.online.contact_at` picks by its type).
    scratch : Scratch
        :func:`new_scratch`.
    contact : ContactModel
        The creep law, G, the friction coefficient, the table's reference load and the
        model switches.
    motion : WheelsetMotion
        The pose relative to the rails and its rates; ``psi_dot`` with ``y_dot`` gives the
        roll and height rates from the table's slopes.
    support : WheelsetSupport
        Nominal radii and contact half-distance, the static wheel loads, and the primary
        suspension's roll stiffness and damping to a support at roll ``support.roll``. The
        wheelset rolls with the table's roll; the suspension's roll moment ``M =
        roll_stiffness (support.roll - roll) + roll_damping (...)`` and the gyroscopic roll
        moment are carried by the wheel loads (Notes).
    out_candidates : ndarray (2, K, N_CANDIDATE_FIELDS)
        Output per wheel and candidate (:data:`CANDIDATE_FIELDS`).
    out_wheels : ndarray (2, N_WHEEL_FIELDS)
        Output per wheel (:data:`WHEEL_FIELDS`): lateral force the wheel puts on the rail,
        positive towards the field side [N]; vertical force [N]; contact angle of the loaded
        candidate with the largest angle [rad]; wear number [N]; dissipated power [W].

    Returns
    -------
    status : int
        ``interp.OK`` or the lookup's status.
    lateral_force, yaw_moment : float
        Sum over both wheels on the wheelset: track-y force [N] and moment about track z
        [N m], the latter with the gyroscopic yaw moment ``-H phi_dot``.
    axle_moment_l, axle_moment_r : float
        Moment of each wheel's contact forces about the axle [N m] (their sum turns a rigid
        wheelset; an independent wheel turns with its own).
    roll_moment : float
        The primary suspension's roll moment ``M`` on the wheelset (the support takes
        ``-M``). [N m]

    Notes
    -----
    Gyroscopic moments: the spinning parts' angular momentum ``H e_axle`` turns with the axle,
    ``e_axle ~ (-psi, 1, phi)``, so its rate is ``H (-psi_dot, 0, phi_dot)`` (absolute yaw and
    roll rates; ``H`` changes along the axle with the spin, which the spin equations take).
    Yaw is integrated: its equation gains ``-H phi_dot``. Roll follows the table
    (quasi-statically), so the wheel loads supply the roll moment ``-H psi_dot`` with the
    suspension's ``M``: ``load_l - (M + H psi_dot) / (2 b)`` and ``load_r + (M + H psi_dot) /
    (2 b)``. In a left-hand curve (``psi_dot = V kappa > 0``) the outer, right wheel gains.
    """
    fields, valid, active, pose = scratch.fields, scratch.valid, scratch.active, scratch.pose
    per_candidate = scratch.per_candidate
    m, w = motion, support
    with_contact_angle = contact.with_contact_angle
    status = contact_at(source, m.y, m.psi, fields, valid, active, pose, scratch.lookup_work)
    if status != interp.OK:
        return status, 0.0, 0.0, 0.0, 0.0, 0.0
    roll = pose[0]
    n_pose = interp.N_POSE
    roll_rate = (pose[n_pose] * m.y_dot + pose[2 * n_pose] * m.psi_dot) if with_contact_angle else 0.0
    roll_moment = w.roll_stiffness * (w.roll - roll) + w.roll_damping * (w.roll_rate - roll_rate)
    gyroscopic_roll = m.spin_momentum * m.yaw_rate if with_contact_angle else 0.0
    load_shift = (roll_moment + gyroscopic_roll) / (2.0 * w.contact_half_distance)
    load_l, load_r = w.load_l - load_shift, w.load_r + load_shift
    cos_psi, sin_psi = math.cos(m.psi), math.sin(m.psi)
    ax, ay, az = axle_direction(cos_psi, sin_psi, roll)
    lateral = yaw = axle_l = axle_r = 0.0
    for side in range(2):
        rise_rate = (
            (pose[n_pose + 1 + side] * m.y_dot + pose[2 * n_pose + 1 + side] * m.psi_dot) if with_contact_angle else 0.0
        )
        axle_height = (w.radius_l if side == 0 else w.radius_r) + pose[1 + side]
        spin_rate = m.spin_rate_l if side == 0 else m.spin_rate_r
        wheel = WheelMotion(m.y, axle_height, cos_psi, sin_psi, ax, ay, az, m.speed, m.y_dot, rise_rate, m.yaw_rate,
                            roll_rate, spin_rate)  # fmt: skip
        _, force_y, _, moment_z, axle_moment = wheel_forces(
            contact, wheel, fields[side], valid[side], side, per_candidate, load_l if side == 0 else load_r,
            out_candidates[side], out_wheels[side],
        )  # fmt: skip
        lateral += force_y
        yaw += moment_z
        if side == 0:
            axle_l = axle_moment
        else:
            axle_r = axle_moment
    if with_contact_angle:
        yaw -= m.spin_momentum * (roll_rate + m.track_roll_rate)
    return interp.OK, lateral, yaw, axle_l, axle_r, roll_moment
