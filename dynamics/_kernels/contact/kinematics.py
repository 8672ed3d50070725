"""Contact kinematics and normal loads at the wheel/rail contact points (numba kernels).

Frames and signs: ``docs/conventions.md``. The wheelset moves along the track at speed
``V``; its pose relative to the frame moving with it is the lateral shift ``y``, axle height
``z`` (track z of the axle centre), yaw ``psi`` and roll ``phi`` (axle frame turned by
``Rz(psi) Rx(phi)``), and it spins at ``Omega`` about its axle (``V / r0`` when rolling).

Contact frame of a contact point with contact angle ``delta`` (the normal lies in the track
y-z plane): normal ``n`` from the rail into the wheel, ``(0, -sin delta, cos delta)`` on the
left and ``(0, sin delta, cos delta)`` on the right; longitudinal ``t_x = e_x``; lateral
``t_y = n x t_x`` rotated into the plane, ``(0, cos delta, sin delta)`` on the left and
``(0, cos delta, -sin delta)`` on the right (both pointing to +y along the contact plane).

Creepages: the slip velocity of the wheel's material point at the contact (the rail is at
rest), divided by ``V``: ``xi_x = v . t_x / V``, ``xi_y = v . t_y / V`` [1]; spin
``omega . n / V`` [m-1], with ``omega = psi_dot e_z + phi_dot Rz(psi) e_x + Omega e_axle``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._jit import jit_borrowing

#: Sign of the lateral normal component by side (0 left, 1 right).
_NORMAL_Y = (-1.0, 1.0)


class WheelMotion(NamedTuple):
    """A wheel's reference point on the axle, the axle's attitude, and how they move (track axes).

    The reference point is at track lateral position ``y_ref`` [m] and height ``axle_height``
    [m]; the axle is yawed by psi (``cos_psi``, ``sin_psi``) and points along ``(ax, ay, az)``
    (:func:`axle_direction`). The point moves at ``speed`` forward, ``y_dot`` across and
    ``z_dot`` up [m s-1]; the axle turns at ``yaw_rate`` about track z and ``roll_rate`` about
    track x, and the wheel spins at ``spin_rate`` about the axle, positive rolling forward
    [rad s-1].
    """

    y_ref: float
    axle_height: float
    cos_psi: float
    sin_psi: float
    ax: float
    ay: float
    az: float
    speed: float
    y_dot: float
    z_dot: float
    yaw_rate: float
    roll_rate: float
    spin_rate: float


@jit_borrowing
def axle_direction(cos_psi, sin_psi, phi):
    """Unit vector along the axle (towards the left wheel), track axes, at yaw psi and roll ``phi`` [rad]."""
    cos_phi = math.cos(phi)
    return -sin_psi * cos_phi, cos_psi * cos_phi, math.sin(phi)


@jit_borrowing
def lever_arm(side, sin_delta, cos_delta, py, pz, ax, ay, az):
    """Track-x lever arm ``px`` [m] of a contact point from a point on the axle.

    ``py, pz`` [m]: the contact point's track y and z from that point; ``sin_delta,
    cos_delta`` of its contact angle; ``(ax, ay, az)`` the axle direction
    (:func:`axle_direction`). The wheel is a surface of revolution, so at every point its
    normal lies in the plane through the axle and the point; the contact normal ``n`` lies in
    the track y-z plane (the contact is on the locus of contact points). ``p = (px, py, pz)``
    is the one point over ``(py, pz)`` in the plane of ``n`` and the axle, ``p . (n x e) =
    0``: then the wheel's spin about its axle moves it along the contact plane, with no
    velocity along ``n``, at every pose the table interpolates, not only at its nodes. At a
    node it is the table's ``contact_x`` plus the track-x offset of its wheel circle's
    centre, ``-sin(psi) cos(phi) (b + s_wheel)`` for the left wheel (docs/contact_tables.md).
    """
    ny, nz = _NORMAL_Y[side] * sin_delta, cos_delta
    return ax * (py * nz - pz * ny) / (nz * ay - ny * az)


@jit_borrowing
def creepages(side, delta, point, speed, y_dot, z_dot, psi, psi_dot, phi, phi_dot, spin):
    """Longitudinal, lateral and spin creepage at a contact point.

    Parameters
    ----------
    side : int
        0 left, 1 right.
    delta : float
        Contact angle. [rad]
    point : tuple of float
        Contact point ``(x, y, z)`` relative to the axle centre, track axes. [m]
    speed : float
        Forward speed ``V``. [m s-1]
    y_dot, z_dot : float
        Lateral and vertical velocity of the axle centre. [m s-1]
    psi, psi_dot, phi, phi_dot : float
        Yaw, roll and their rates. [rad], [rad s-1]
    spin : float
        Spin rate of the wheelset about its axle, positive rolling forward. [rad s-1]

    Returns
    -------
    xi_x, xi_y : float
        Longitudinal and lateral creepage. [1]
    spin_creepage : float
        Spin creepage. [m-1]

    Notes
    -----
    Creepages are relative to ``speed``, which must be positive (at 0 they are inf or NaN).
    """
    cos_psi, sin_psi = math.cos(psi), math.sin(psi)
    ax, ay, az = axle_direction(cos_psi, sin_psi, phi)
    motion = WheelMotion(0.0, 0.0, cos_psi, sin_psi, ax, ay, az, speed, y_dot, z_dot, psi_dot, phi_dot, spin)
    px, py, pz = point
    return creepages_of(side, math.sin(delta), math.cos(delta), px, py, pz, motion)


@jit_borrowing
def creepages_of(side, sin_delta, cos_delta, px, py, pz, motion):
    """:func:`creepages` of a wheel moving as ``motion`` (:class:`WheelMotion`), its trigonometry computed once.

    ``sin_delta, cos_delta`` of the contact angle; ``(px, py, pz)`` the contact point from the
    reference point [m].
    """
    m = motion
    wx = m.roll_rate * m.cos_psi + m.spin_rate * m.ax
    wy = m.roll_rate * m.sin_psi + m.spin_rate * m.ay
    wz = m.yaw_rate + m.spin_rate * m.az
    speed = m.speed
    vx = speed + wy * pz - wz * py
    vy = m.y_dot + wz * px - wx * pz
    vz = m.z_dot + wx * py - wy * px
    ny, nz = _NORMAL_Y[side] * sin_delta, cos_delta
    ty, tz = cos_delta, -_NORMAL_Y[side] * sin_delta
    return vx / speed, (vy * ty + vz * tz) / speed, (wy * ny + wz * nz) / speed


@jit_borrowing
def share_normal_load(load, gaps, cosines, stiffness, vertical_per_normal, active, normal):
    """Normal forces of a wheel's candidates carrying the vertical load ``load`` together.

    All candidates share one vertical approach ``Delta`` of the wheel; candidate ``k``
    penetrates ``(Delta - gap_k) cos(delta_k)`` along its normal and carries
    ``N_k = K_k ((Delta - gap_k) cos(delta_k))^1.5`` (0 when apart). ``Delta`` is solved so
    that ``sum N_k * vertical_per_normal_k = load``, where ``vertical_per_normal_k`` is the
    vertical force per unit normal force of contact k (``cos(delta_k)`` plus the vertical
    component of its creep force over ``N_k``); a candidate whose ``vertical_per_normal`` is
    not positive cannot carry load and gets no normal force here. Where the lowest candidate
    alone reaches no other, it carries ``load / vertical_per_normal`` and ``Delta`` is not
    needed: the test compares cubes, with no cube root.

    Parameters
    ----------
    load : float
        Vertical load the rail carries on this wheel (> 0). [N]
    gaps, cosines, stiffness, vertical_per_normal : float64 (K,)
        Per candidate: vertical gap [m], cosine of the contact angle [1], Hertz constant
        [N m-1.5], and vertical force per normal force [1].
    active : float64 (K,)
        1.0 for candidates that exist.
    normal : float64 (K,)
        Output: normal forces (all 0 if no candidate can carry the load). [N]
    """
    k_max = gaps.size
    lowest = 1e300
    for k in range(k_max):
        normal[k] = 0.0
        if _carries(active, vertical_per_normal, k):
            lowest = min(lowest, gaps[k])
    if lowest == 1e300 or not load > 0.0:
        return
    alone = -1
    for k in range(k_max):
        if _carries(active, vertical_per_normal, k) and gaps[k] == lowest and stiffness[k] > 0.0:
            alone = k
    if alone < 0 or not cosines[alone] > 0.0:
        return
    # The lowest candidate alone penetrates p = (load / (v K))^(2/3) along its normal; another
    # candidate k touches at that approach if (gap_k - gap) cos(delta) < p, i.e. if the cube of
    # the left side is below (load / (v K))^2.
    alone_force = load / vertical_per_normal[alone]
    squared = (alone_force / stiffness[alone]) ** 2
    reaches_another = False
    for k in range(k_max):
        if k != alone and _carries(active, vertical_per_normal, k):
            distance = (gaps[k] - lowest) * cosines[alone]
            reaches_another = reaches_another or distance * distance * distance < squared
    if not reaches_another:
        normal[alone] = alone_force
        return
    # The lowest candidate alone needs the largest approach; the others only help. The
    # carried load is convex and increasing in Delta, so Newton steps from there approach
    # the root from above, without overshoot.
    alone_penetration = np.cbrt(squared)
    approach = gaps[alone] + alone_penetration / cosines[alone]
    for _ in range(60):
        carried, slope = 0.0, 0.0
        for k in range(k_max):
            if _carries(active, vertical_per_normal, k):
                c = cosines[k]
                penetration = (approach - gaps[k]) * c
                if penetration > 0.0:
                    root = math.sqrt(penetration)
                    carried += stiffness[k] * penetration * root * vertical_per_normal[k]
                    slope += 1.5 * stiffness[k] * root * c * vertical_per_normal[k]
        excess = carried - load
        if excess <= 1e-10 * load or not slope > 0.0:
            break
        step = excess / slope
        approach -= step
        if step < 1e-16:
            break
    for k in range(k_max):
        if _carries(active, vertical_per_normal, k):
            normal[k] = _hertz_force(approach, gaps[k], cosines[k], stiffness[k])


@jit_borrowing
def _carries(active, vertical_per_normal, k):
    """Candidate k exists and its normal force has an upward component (it can carry load)."""
    return active[k] > 0.0 and vertical_per_normal[k] > 0.0


@jit_borrowing
def _hertz_force(approach, gap, cosine, stiffness):
    penetration = (approach - gap) * cosine
    return stiffness * penetration * math.sqrt(penetration) if penetration > 0.0 else 0.0


@jit_borrowing
def wear_number(fx, fy, mz, xi_x, xi_y, spin, with_spin):
    """Wear number ``T gamma = |fx xi_x + fy xi_y| (+ |mz spin|)``. [N]

    Forces [N], moment [N m] and creepages [1, 1, m-1] as a creep law returns them;
    ``with_spin`` adds the spin term.
    """
    value = abs(fx * xi_x + fy * xi_y)
    if with_spin:
        value += abs(mz * spin)
    return value


@jit_borrowing
def dissipated_power(speed, fx, fy, mz, xi_x, xi_y, spin):
    """Power dissipated in the contact, ``-V (fx xi_x + fy xi_y + mz spin)``. [W]

    Non-negative for creep forces that oppose the creepages (Kalker's signs).
    """
    return -speed * (fx * xi_x + fy * xi_y + mz * spin)
