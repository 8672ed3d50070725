"""Exact 3D wheelset contact search on the locus of contact points (numba kernels).

Frames and signs: ``docs/conventions.md``. Every side is computed in the *left-canonical*
frame: the right side of a pose (y, psi, phi) is the left-side problem of the mirrored pose
(-y, -psi, -phi) on the right-hand profiles (which are given in the canonical left-hand
form), mirrored back (track y negated, x and z kept).

Packed inputs (built by :mod:`contact_tables.packing`):

``wheel`` float64 (2, 8, n_max), per side, at the wheel *stations* (arc length along the
profile from the flange side):
    0 ``T`` arc length [m], 1 ``ETA`` axle coordinate (tape-circle offset + s) [m],
    2 ``R`` circle radius (nominal radius + radius increase) [m], 3-4 unit tangent
    (d eta/dT, d r/dT) at the start of the segment after the station, 5-6 unit tangent at
    the end of the segment before it (they differ only at kinks), 7 transverse curvature
    smoothed over the patch width, convex positive [m-1].
``rail`` float64 (2, 4, m_max), per side, on a uniform track-y grid
(``rail_start + j * rail_step``): 0 height ``h`` [m], 1 slope dh/dy, 2 smoothed transverse
curvature, convex positive [m-1], 3 flag (0 ok, 1 ill-conditioned: undercut or steeper than
:data:`STEEP_SLOPE`, 2 no rail).

The wheel circle at station T, radius r, has its contact-locus point where the surface
normal is perpendicular to the track x axis; with the axle frame turned by
Rz(psi) Rx(phi) the angle theta round the circle (0 at the bottom) solves

    cos(psi) sin(theta) - sin(psi) sin(phi) cos(theta) = -sin(psi) cos(phi) r_T / eta_T,

(``eta_T``, ``r_T`` the profile tangent), a closed form in theta. The vertical gap between
the locus and the rail is minimised along the profile; its local minima are the contact
candidates. The wheelset roll balances the two sides' minimum gaps (monotone in roll),
solved by Brent's method from a warm start.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ._jit import jit, jit_borrowing, jit_vectorising, parallel_jit, prange
from .flags import (
    CANDIDATE_EDGE,
    CANDIDATE_ILL_CONDITIONED,
    JUMP_AFTER_ENDS,
    JUMP_BEFORE_ENDS,
    STATUS_EDGE,
    STATUS_ILL_CONDITIONED,
    STATUS_NO_CONTACT,
    STATUS_OVERFLOW,
    STATUS_SEARCH_FAILED,
)

# Row indices of the packed arrays.
T, ETA, RAD, ET0, RT0, ET1, RT1, WKAPPA = 0, 1, 2, 3, 4, 5, 6, 7
H, HP, RKAPPA, RFLAG = 0, 1, 2, 3
# Per-candidate result fields (last axis of ``cand``).
C_T, C_GAP, C_X, C_Y, C_Z, C_S, C_YRAIL, C_R, C_DELTA, C_KW, C_KR, C_FLAG, C_CLIMB, C_WEIGHT = range(14)
N_FIELDS = 14
#: Candidates kept by one scan before the table keeps the K lowest.
MAX_SCAN = 8
#: The scan for minima looks at every SCAN_STRIDE-th station; each minimum found is then
#: refined continuously on the profile spline.
SCAN_STRIDE = 2
#: A gap standing for "no rail below this station". [m]
BIG = 1.0e3
#: Rail slopes steeper than this (about 84 deg) make the vertical gap ill-conditioned.
STEEP_SLOPE = 10.0
#: Fields of a jump record: y, then before/after pairs of s_wheel, rail track y, contact
#: angle, rolling radius, rail height, candidate label, wheelset roll and the axle height at
#: which this side touches; then which branches end at the jump (bits of
#: schema.JUMP_END_FLAGS).
(J_Y, J_S_BEFORE, J_S_AFTER, J_YRAIL_BEFORE, J_YRAIL_AFTER, J_DELTA_BEFORE, J_DELTA_AFTER, J_R_BEFORE, J_R_AFTER,
 J_Z_BEFORE, J_Z_AFTER, J_LABEL_BEFORE, J_LABEL_AFTER, J_ROLL_BEFORE, J_ROLL_AFTER, J_AXLE_BEFORE,
 J_AXLE_AFTER, J_ENDS) = range(18)  # fmt: skip
N_JUMP_FIELDS = 18
#: Fields of a branch-end record (``out_ends`` of :func:`scan_table`): where in its y-cell a
#: branch that is a candidate at one node of the cell and not at the other begins or ends,
#: and its gap [m] and sharing weight [1] there (on the side where it exists).
E_Y, E_GAP, E_WEIGHT = range(3)
N_END_FIELDS = 3
_UNSOLVED = STATUS_NO_CONTACT | STATUS_SEARCH_FAILED

_GOLDEN = 0.3819660112501051
#: Arc-length tolerance of Brent's minimisation [m]. Its gap values feed the roll balance, where a
#: position error d costs only curvature * d^2 / 2 of gap (5e-11 m with the 573 m-1 of a worn
#: wheel and rail and d = 4 tolerances); the contact itself is placed by :func:`polish_minimum`'s
#: Newton steps, which need a start within their 2 um.
_T_TOL = 1e-7
#: Minima reached from two scanned starts are one when this close in arc length [m] (10 Brent
#: tolerances); a minimum this close to the profile's end lies on its edge (Brent stops 2 tolerances short).
_SAME_MINIMUM = 1e-6
_ROLL_TOL = 1e-13  # roll tolerance [rad]
_MAX_ROLL = 0.5  # the roll balance is bracketed within +-_MAX_ROLL [rad]
#: About how fast the roll balance grows with roll: the lateral distance between the two
#: contacts (1.5 m on standard gauge); a bracket from it that misses the root is widened. [m]
_BALANCE_SLOPE = 1.5
_FIRST_ROLL_BRACKET = 2e-4  # [rad]
#: The minima are scanned again at the solved roll when it differs from the scanned one by
#: more than this (a roll change tilts the gap across a 0.1 m wide wheel by 0.1 * this). [rad]
_RESCAN_ROLL = 1e-5


class PackedAssembly(NamedTuple):
    """A wheelset's two wheels and two rails packed for the search (:func:`contact_tables.pack`).

    Per side (left, right; the right side in its left-canonical form): the wheel stations and
    the rail grid of the module docstring, and how much of each is in use.
    """

    wheel: np.ndarray  # float64 (2, 8, n_max): T, ETA, RAD, ET0, RT0, ET1, RT1, WKAPPA per station
    wheel_count: np.ndarray  # int64 (2,): stations in use
    wheel_offset: np.ndarray  # float64 (2,): the tape circle's axle coordinate, s = eta - offset [m]
    rail: np.ndarray  # float64 (2, 4, m_max): H, HP, RKAPPA, RFLAG per grid point
    rail_start: np.ndarray  # float64 (2,): track y of the first grid point [m]
    rail_step: np.ndarray  # float64 (2,): grid spacing [m]
    rail_count: np.ndarray  # int64 (2,): grid points in use


class Pose(NamedTuple):
    """A wheelset pose as the locus needs it (:func:`make_pose`): y and the axle frame's angles.

    ``gamma`` and ``rho`` combine yaw and roll: ``rho = sqrt(cos^2 psi + sin^2 psi sin^2 phi)``,
    ``cos gamma = cos psi / rho``, ``sin gamma = sin psi sin phi / rho``.
    """

    y: float  # lateral displacement [m]
    cos_yaw: float
    sin_yaw: float
    cos_roll: float
    sin_roll: float
    cos_gamma: float
    sin_gamma: float
    rho: float


class Minima(NamedTuple):
    """Each side's candidate minima while a pose is solved: where they were scanned and where followed to."""

    starts: np.ndarray  # float64 (2, MAX_SCAN): arc length each candidate is followed from [m]
    reached: np.ndarray  # float64 (2, MAX_SCAN): arc length of the minimum it reached [m]
    count: np.ndarray  # int64 (2,): candidates per side


class BranchPoint(NamedTuple):
    """Where a branch (a local minimum of the gap) is at one pose of a column."""

    y: float  # lateral displacement [m]
    roll: float  # wheelset roll [rad]
    t: float  # arc length of the minimum along the wheel profile [m]


class Branches(NamedTuple):
    """The branches a column's scan has labelled so far, per side and label."""

    last_t: np.ndarray  # float64 (2, k_max): arc length at the last pose where the branch was a candidate [m]
    present: np.ndarray  # bool (2, k_max): the branch was a candidate at the last pose


class ScanSettings(NamedTuple):
    """What :func:`scan_table` scans: the grid and the options of ``contact_tables.ScanSpec``."""

    y_grid: np.ndarray  # float64 (ny,) increasing lateral displacements [m]
    psi_grid: np.ndarray  # float64 (npsi,) yaw angles [rad]
    y_centred: float  # the centred wheelset's y: each column starts from its nearest node [m]
    solve_roll: bool  # balance the roll (a wheelset), or keep it at fixed_roll
    fixed_roll: float  # the roll when it is not solved [rad]
    sides: int  # 2 for a wheelset, 1 for the left side alone (a single wheel)
    prominence: float  # of a gap minimum to count as a candidate [m]
    candidates: int  # candidate slots (branch labels) per side, k_max
    jump_tolerance: float  # jumps and branch ends are bisected to this in y [m]


class ScanOutputs(NamedTuple):
    """What :func:`scan_table` writes, per node (ny, npsi, ...) or per psi column (npsi, ...)."""

    cand: np.ndarray  # float64 (ny, npsi, 2, k_max, N_FIELDS): the C_* fields per candidate label
    valid: np.ndarray  # bool (ny, npsi, 2, k_max): the label is a candidate at the node
    roll: np.ndarray  # float64 (ny, npsi): wheelset roll [rad]
    axle: np.ndarray  # float64 (ny, npsi, 2): axle-centre height where each side touches [m]
    active: np.ndarray  # int64 (ny, npsi, 2): the touching label (-1: none)
    overflow: np.ndarray  # int64 (ny, npsi): candidates dropped
    status: np.ndarray  # int64 (ny, npsi): STATUS_* bits
    jumps: np.ndarray  # float64 (npsi, 2, j_max, N_JUMP_FIELDS): the J_* fields per jump
    njumps: np.ndarray  # int64 (npsi, 2): jumps found per column and side
    ends: np.ndarray  # float64 (ny, npsi, 2, k_max, N_END_FIELDS): the E_* fields, NaN where none


@jit_borrowing
def make_pose(y, psi, phi):
    """The :class:`Pose` of lateral displacement ``y`` [m], yaw ``psi`` and roll ``phi`` [rad]."""
    cpsi, spsi = math.cos(psi), math.sin(psi)
    cphi, sphi = math.cos(phi), math.sin(phi)
    rho = math.sqrt(cpsi * cpsi + spsi * spsi * sphi * sphi)
    return Pose(y, cpsi, spsi, cphi, sphi, cpsi / rho, spsi * sphi / rho, rho)


@jit_borrowing
def rail_height(packed, side, y):
    """Rail height, slope and flag at track ``y`` (cubic Hermite on the uniform grid).

    The grid cell is found by multiplying by the inverse step, which does not wait for ``y``.
    """
    rail, start, step, count = packed.rail, packed.rail_start[side], packed.rail_step[side], packed.rail_count[side]
    u = (y - start) * (1.0 / step)
    j = int(math.floor(u))
    if j < 0 or j >= count - 1:
        return -BIG, 0.0, 2
    flag = max(int(rail[side, RFLAG, j]), int(rail[side, RFLAG, j + 1]))
    if flag >= 2:
        return -BIG, 0.0, 2
    f = u - j
    f2, f3 = f * f, f * f * f
    h0, h1 = rail[side, H, j], rail[side, H, j + 1]
    d0, d1 = rail[side, HP, j] * step, rail[side, HP, j + 1] * step
    value = (2 * f3 - 3 * f2 + 1) * h0 + (f3 - 2 * f2 + f) * d0 + (-2 * f3 + 3 * f2) * h1 + (f3 - f2) * d1
    slope = ((6 * f2 - 6 * f) * h0 + (3 * f2 - 4 * f + 1) * d0 + (-6 * f2 + 6 * f) * h1 + (3 * f2 - 2 * f) * d1) / step
    return value, slope, flag


@jit_borrowing
def rail_curvature(packed, side, y):
    """Smoothed transverse rail curvature at track ``y`` (linear interpolation). [m-1]"""
    rail, start, step, count = packed.rail, packed.rail_start[side], packed.rail_step[side], packed.rail_count[side]
    u = (y - start) / step
    j = min(max(int(math.floor(u)), 0), count - 2)
    f = min(max(u - j, 0.0), 1.0)
    return (1.0 - f) * rail[side, RKAPPA, j] + f * rail[side, RKAPPA, j + 1]


@jit_borrowing
def station_spacing(packed, side):
    """Mean arc-length spacing of the wheel stations of ``side``. [m]"""
    wheel, count = packed.wheel, packed.wheel_count[side]
    return (wheel[side, T, count - 1] - wheel[side, T, 0]) / (count - 1)


@jit_borrowing
def _segment(wheel, side, count, t):
    """The station after which arc length ``t`` lies (binary search over ``count`` stations)."""
    lo, hi = 0, count - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if wheel[side, T, mid] <= t:
            lo = mid
        else:
            hi = mid
    return lo


@jit_borrowing
def _profile_at(packed, side, t):
    """Axle coordinate, radius and their derivatives by the segment fraction at arc length ``t`` (Hermite).

    Returns ``(eta, r, d eta/df, d r/df, f, k)``: ``f`` the fraction across segment ``k``;
    the derivatives are the tangent times the segment's length (not unit).
    """
    wheel = packed.wheel
    k = _segment(wheel, side, packed.wheel_count[side], t)
    h = wheel[side, T, k + 1] - wheel[side, T, k]
    f = min(max((t - wheel[side, T, k]) / h, 0.0), 1.0)
    f2, f3 = f * f, f * f * f
    a0, a1, b0, b1 = 2 * f3 - 3 * f2 + 1, f3 - 2 * f2 + f, -2 * f3 + 3 * f2, f3 - f2
    da0, da1, db0, db1 = 6 * f2 - 6 * f, 3 * f2 - 4 * f + 1, -6 * f2 + 6 * f, 3 * f2 - 2 * f
    e0, e1 = wheel[side, ETA, k], wheel[side, ETA, k + 1]
    r0, r1 = wheel[side, RAD, k], wheel[side, RAD, k + 1]
    te0, tr0 = wheel[side, ET0, k] * h, wheel[side, RT0, k] * h
    te1, tr1 = wheel[side, ET1, k + 1] * h, wheel[side, RT1, k + 1] * h
    eta = a0 * e0 + a1 * te0 + b0 * e1 + b1 * te1
    r = a0 * r0 + a1 * tr0 + b0 * r1 + b1 * tr1
    eta_f = da0 * e0 + da1 * te0 + db0 * e1 + db1 * te1
    r_f = da0 * r0 + da1 * tr0 + db0 * r1 + db1 * tr1
    return eta, r, eta_f, r_f, f, k


@jit_borrowing
def wheel_point(packed, side, t):
    """Axle coordinate, radius, unit tangent and curvature at arc length ``t`` (Hermite)."""
    eta, r, eta_f, r_f, f, k = _profile_at(packed, side, t)
    norm = math.sqrt(eta_f * eta_f + r_f * r_f)
    wheel = packed.wheel
    kappa = (1.0 - f) * wheel[side, WKAPPA, k] + f * wheel[side, WKAPPA, k + 1]
    return eta, r, eta_f / norm, r_f / norm, kappa


@jit_borrowing
def locus_point(eta, r, eta_t, r_t, pose):
    """Contact-locus point of one wheel circle, relative to the axle centre, track axes.

    ``(eta_t, r_t)`` is the profile's tangent, of any length. Returns ``(x, y, z, ok)``;
    ``ok`` is False where no point of the circle has a normal perpendicular to x (the profile
    is too steep for this yaw, or runs backwards).
    """
    cpsi, spsi, cphi, sphi = pose.cos_yaw, pose.sin_yaw, pose.cos_roll, pose.sin_roll
    cgam, sgam, rho = pose.cos_gamma, pose.sin_gamma, pose.rho
    if eta_t <= 1e-9 * math.sqrt(eta_t * eta_t + r_t * r_t):
        return 0.0, 0.0, 0.0, False
    arg = -spsi * cphi * r_t / (rho * eta_t)
    if abs(arg) >= 0.999:
        return 0.0, 0.0, 0.0, False
    cb = math.sqrt(1.0 - arg * arg)
    stheta = sgam * cb + cgam * arg
    ctheta = cgam * cb - sgam * arg
    px, py, pz = r * stheta, eta, -r * ctheta
    x = cpsi * px - spsi * cphi * py + spsi * sphi * pz
    y = spsi * px + cpsi * cphi * py - cpsi * sphi * pz
    z = sphi * py + cphi * pz
    return x, y, z, True


@jit_borrowing
def _locus_gap(packed, side, eta, r, eta_t, r_t, pose):
    """Vertical gap between the locus point of one wheel circle and the rail (axle at z = 0)."""
    _, y, z, ok = locus_point(eta, r, eta_t, r_t, pose)
    if not ok:
        return BIG
    h, _, flag = rail_height(packed, side, pose.y + y)
    if flag >= 2:
        return BIG
    return z - h


@jit_borrowing
def gap_at(packed, side, pose, t):
    """Vertical gap at arc length ``t`` along the wheel profile (axle at z = 0).

    The locus takes the profile's tangent unnormalised: a square root and two divisions fewer
    on the path of Brent's sequential evaluations.
    """
    eta, r, eta_f, r_f, _, _ = _profile_at(packed, side, t)
    return _locus_gap(packed, side, eta, r, eta_f, r_f, pose)


@jit
def scan_scratch(packed):
    """Work space for :func:`scan_side` (and :func:`solve_pose`'s ``gaps``) on ``packed``'s profiles."""
    return np.empty(2 * packed.wheel.shape[2])


@jit_vectorising
def _station_loci(wheel, side, count, pose, low, high, y_track, z):
    """Track y and height of the contact-locus point of every ``SCAN_STRIDE``-th wheel station.

    :func:`locus_point` without its branches, so that LLVM vectorises the loop: ``y_track[j]``
    is NaN where the station's circle has no locus point, or where the station's axle
    coordinate lies outside ``[low, high]`` in track y.
    """
    cpsi, spsi, cphi, sphi = pose.cos_yaw, pose.sin_yaw, pose.cos_roll, pose.sin_roll
    cgam, sgam, rho = pose.cos_gamma, pose.sin_gamma, pose.rho
    for j in range(count):
        k = j * SCAN_STRIDE
        eta, r, eta_t, r_t = wheel[side, ETA, k], wheel[side, RAD, k], wheel[side, ET0, k], wheel[side, RT0, k]
        y_guess = pose.y + eta
        arg = -spsi * cphi * r_t / (rho * eta_t)
        ok = (y_guess >= low) & (y_guess <= high) & (eta_t > 1e-9) & (abs(arg) < 0.999)
        cb = math.sqrt(max(1.0 - arg * arg, 0.0))
        stheta = sgam * cb + cgam * arg
        ctheta = cgam * cb - sgam * arg
        px, py, pz = r * stheta, eta, -r * ctheta
        y_track[j] = pose.y + (spsi * px + cpsi * cphi * py - cpsi * sphi * pz) if ok else np.nan
        z[j] = sphi * py + cphi * pz


@jit_borrowing
def scan_side(packed, side, pose, gaps):
    """Vertical gap at every ``SCAN_STRIDE``-th wheel station over the rail; ``BIG`` elsewhere.

    Writes ``gaps[j]`` for station ``j * SCAN_STRIDE`` and returns the number written;
    ``gaps`` is :func:`scan_scratch`'s (the locus points take its second half). The gaps are
    :func:`_locus_gap`'s arithmetic at the stations (whose tangents are unit), in two loops:
    the locus points (vectorised) and the rail heights below them.
    """
    rstart = packed.rail_start[side]
    low = rstart - 0.01
    high = rstart + packed.rail_step[side] * (packed.rail_count[side] - 1) + 0.01
    count = (packed.wheel_count[side] - 1) // SCAN_STRIDE + 1
    y_track = gaps[count : 2 * count]
    _station_loci(packed.wheel, side, count, pose, low, high, y_track, gaps)
    for j in range(count):
        y = y_track[j]
        if math.isnan(y):
            gaps[j] = BIG
            continue
        h, _, flag = rail_height(packed, side, y)
        gaps[j] = BIG if flag >= 2 else gaps[j] - h
    return count


@jit
def find_minima(gaps, count, prominence, found):
    """Stations of the local minima of ``gaps`` that stand out by ``prominence`` [m].

    The prominence of a minimum is the smaller of the climbs to a lower point on either
    side (:func:`_climb`; a side without a lower point counts as infinite). A minimum within ``prominence``
    of the lowest gap is kept however shallow: near a jump the two touching candidates are
    that close, and either may touch once the roll is solved. Writes up to ``MAX_SCAN``
    station indices into ``found``, the lowest gaps kept, ordered from the field side
    (high index) to the flange side. Returns ``(kept, overflow)``.
    """
    index = np.empty(count, dtype=np.int64)
    value = np.empty(count)
    lowest = BIG
    for k in range(count):
        lowest = min(lowest, gaps[k])
    n = 0
    for k in range(count):
        g = gaps[k]
        if g >= BIG:
            continue
        left_ok = k == 0 or gaps[k - 1] > g
        right_ok = k == count - 1 or gaps[k + 1] >= g
        if not (left_ok and right_ok):
            continue
        climb = _climb(gaps, count, k - 1, k + 1, g)
        if climb >= prominence or g - lowest <= prominence:
            index[n] = k
            value[n] = g
            n += 1
    kept = min(n, MAX_SCAN)
    order = np.argsort(value[:n])[:kept]
    chosen = np.sort(index[:n][order])[::-1]
    for i in range(kept):
        found[i] = chosen[i]
    return kept, n - kept


@jit_borrowing
def refine_minimum(packed, side, pose, a, b):
    """Brent's minimisation of the gap over arc length ``[a, b]``; returns ``(t, gap)``."""
    x = w = v = a + _GOLDEN * (b - a)
    fx = fw = fv = gap_at(packed, side, pose, x)
    d = e = 0.0
    for _ in range(200):
        m = 0.5 * (a + b)
        tol1 = _T_TOL
        tol2 = 2.0 * tol1
        if abs(x - m) <= tol2 - 0.5 * (b - a):
            break
        parabolic = False
        if abs(e) > tol1:
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            p = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            else:
                q = -q
            if abs(p) < abs(0.5 * q * e) and p > q * (a - x) and p < q * (b - x):
                e = d
                d = p / q
                parabolic = True
                u = x + d
                if u - a < tol2 or b - u < tol2:
                    d = tol1 if m >= x else -tol1
        if not parabolic:
            e = (a - x) if x >= m else (b - x)
            d = _GOLDEN * e
        u = x + d if abs(d) >= tol1 else x + (tol1 if d >= 0.0 else -tol1)
        fu = gap_at(packed, side, pose, u)
        if fu <= fx:
            if u >= x:
                a = x
            else:
                b = x
            v, fv, w, fw, x, fx = w, fw, x, fx, u, fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v, fv, w, fw = w, fw, u, fu
            elif fu <= fv or v == x or v == w:
                v, fv = u, fu
    return x, fx


@jit_borrowing
def follow_minimum(packed, side, pose, t0, width, max_moves=60):
    """Refine the minimum near ``t0``, moving the window while the minimum sits on its edge.

    The window moves at most ``max_moves`` times (each move about ``width``).
    """
    t_first, t_last = packed.wheel[side, T, 0], packed.wheel[side, T, packed.wheel_count[side] - 1]
    t, g = t0, BIG
    for _ in range(max_moves):
        a, b = max(t - width, t_first), min(t + width, t_last)
        t, g = refine_minimum(packed, side, pose, a, b)
        if t - a < 0.05 * width and a > t_first:
            continue
        if b - t < 0.05 * width and b < t_last:
            continue
        break
    return t, g


@jit_borrowing
def polish_minimum(packed, side, pose, t):
    """Newton steps on the slope of the gap from a refined minimum.

    Brent's minimisation locates a minimum from gap values only, to ``_T_TOL`` in position
    (gap values alone cannot place it much closer than sqrt(machine epsilon)); Newton on the
    central-difference slope (step 1 um) brings it to about 1e-12 m. A step is kept only if
    it stays within 2 um and does not raise the gap (a minimum at a kink is left where Brent
    put it).
    """
    h = 1e-6
    t_first, t_last = packed.wheel[side, T, 0] + h, packed.wheel[side, T, packed.wheel_count[side] - 1] - h
    if t < t_first or t > t_last:
        return t
    g0 = gap_at(packed, side, pose, t)
    start = t
    for _ in range(4):
        g_minus = gap_at(packed, side, pose, t - h)
        g_plus = gap_at(packed, side, pose, t + h)
        curvature = (g_plus - 2.0 * g0 + g_minus) / (h * h)
        if not curvature > 0.0:
            break
        step = 0.5 * (g_plus - g_minus) / h / curvature
        trial = t - step
        if abs(trial - start) > 2.0 * h or trial < t_first or trial > t_last:
            break
        g_trial = gap_at(packed, side, pose, trial)
        if g_trial > g0 + 1e-15:
            break
        t, g0 = trial, g_trial
        if abs(step) < 1e-13:
            break
    return t


@jit_borrowing
def describe_contact(packed, side, side_pose, t, axle, row):
    """Fill ``row`` (fields ``C_*``) for the minimum at arc length ``t``; returns the candidate flag.

    ``side_pose`` is the pose in the side's left-canonical frame and ``axle`` the axle-centre
    height; ``C_Y`` is left canonical here (the caller mirrors the right side). ``C_X`` is the
    yaw shift: the contact's track-x distance from the centre of its wheel circle (which
    itself lies at ``-sin(psi) cos(phi) eta`` from the wheelset centre).
    """
    eta, r, eta_t, r_t, kappa_w = wheel_point(packed, side, t)
    x, yl, z, ok = locus_point(eta, r, eta_t, r_t, side_pose)
    y_track = side_pose.y + yl
    h, slope, flag = rail_height(packed, side, y_track)
    row[C_T] = t
    row[C_GAP] = z - h + axle
    row[C_X] = x + side_pose.sin_yaw * side_pose.cos_roll * eta  # from below the centre of the wheel circle
    row[C_Y] = y_track
    row[C_Z] = h
    row[C_S] = eta - packed.wheel_offset[side]
    row[C_YRAIL] = y_track
    row[C_R] = r
    row[C_DELTA] = math.atan(slope)
    row[C_KW] = kappa_w
    row[C_KR] = rail_curvature(packed, side, y_track)
    candidate_flag = 0
    if flag == 1 or abs(slope) > STEEP_SLOPE or not ok:
        candidate_flag |= CANDIDATE_ILL_CONDITIONED
    wheel = packed.wheel
    if t - wheel[side, T, 0] < _SAME_MINIMUM or wheel[side, T, packed.wheel_count[side] - 1] - t < _SAME_MINIMUM:
        candidate_flag |= CANDIDATE_EDGE
    row[C_FLAG] = candidate_flag
    return candidate_flag


@jit_borrowing
def _mirror(pose):
    """The mirrored pose (-y, -psi, -phi): the right side's problem as a left-side one."""
    return Pose(-pose.y, pose.cos_yaw, -pose.sin_yaw, pose.cos_roll, -pose.sin_roll, pose.cos_gamma, pose.sin_gamma,
                pose.rho)  # fmt: skip


@jit_borrowing
def _side_pose(pose, side):
    """``pose`` in the left-canonical frame of ``side``."""
    return pose if side == 0 else _mirror(pose)


@jit_borrowing
def _side_minimum(packed, pose, side, minima, width):
    """Lowest gap of one side at ``pose``, each candidate followed from its scanned start.

    Following always from the scanned ``minima.starts`` (not from where the last call left a
    candidate) makes the result a function of the pose alone, as the roll solver needs.
    The minima reached are written to ``minima.reached``.
    """
    best = BIG
    side_pose = _side_pose(pose, side)
    for c in range(minima.count[side]):
        t, g = follow_minimum(packed, side, side_pose, minima.starts[side, c], width)
        minima.reached[side, c] = t
        best = min(best, g)
    return best


@jit_borrowing
def _roll_balance(packed, y, psi, phi, minima, width):
    """Left less right lowest gap at roll ``phi`` [m]: 0 where the wheelset rests on both rails."""
    pose = make_pose(y, psi, phi)
    left = _side_minimum(packed, pose, 0, minima, width)
    right = _side_minimum(packed, pose, 1, minima, width)
    return left - right


@jit
def _scan_candidates(packed, pose, side, prominence, gaps, found, minima):
    """Scan one side at ``pose`` for its candidate minima (their stations into ``minima``); returns the overflow."""
    side_pose = _side_pose(pose, side)
    count = scan_side(packed, side, side_pose, gaps)
    kept, overflow = find_minima(gaps, count, prominence, found)
    for c in range(kept):
        minima.reached[side, c] = packed.wheel[side, T, found[c] * SCAN_STRIDE]
    minima.count[side] = kept
    return overflow


@jit_borrowing
def _merge_duplicates(minima, side):
    """Drop candidates that following has brought onto the same minimum (within ``_SAME_MINIMUM``)."""
    cand_t, ncand = minima.reached, minima.count
    kept = 0
    for c in range(ncand[side]):
        duplicate = False
        for k in range(kept):
            if abs(cand_t[side, c] - cand_t[side, k]) < _SAME_MINIMUM:
                duplicate = True
                break
        if not duplicate:
            cand_t[side, kept] = cand_t[side, c]
            kept += 1
    ncand[side] = kept


@jit_borrowing
def _solve_roll(packed, y, psi, phi0, minima, width):
    """Bracket and solve the roll balance from ``phi0``; returns ``(phi, ok)``."""
    fa = _roll_balance(packed, y, psi, phi0, minima, width)
    a = phi0
    if fa == 0.0:
        return phi0, True
    direction = 1.0 if fa < 0.0 else -1.0  # the balance increases with roll
    # The first bracket reaches a quarter beyond the root that the balance's usual slope
    # predicts; if that misses, the brackets widen from 0.2 mrad by fourfold steps (where a
    # pose has two rigid solutions, these find the same one whatever the first step).
    step = min(max(1.25 * abs(fa) / _BALANCE_SLOPE, 1e-12), _FIRST_ROLL_BRACKET)
    b = a + direction * step
    fb = _roll_balance(packed, y, psi, b, minima, width)
    while fa * fb > 0.0:
        if abs(b) >= _MAX_ROLL:
            return phi0, False
        a, fa = b, fb
        step = _FIRST_ROLL_BRACKET if step < _FIRST_ROLL_BRACKET else 4.0 * step
        b = min(max(phi0 + direction * step, -_MAX_ROLL), _MAX_ROLL)
        fb = _roll_balance(packed, y, psi, b, minima, width)
    # Brent's root finder on [a, b].
    c, fc = a, fa
    d = e = b - a
    for _ in range(200):
        if fb * fc > 0.0:
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol1 = 2.0 * 2.2e-16 * abs(b) + 0.5 * _ROLL_TOL
        xm = 0.5 * (c - b)
        if abs(xm) <= tol1 or fb == 0.0:
            return b, True
        if abs(e) >= tol1 and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:
                p = 2.0 * xm * s
                q = 1.0 - s
            else:
                q = fa / fc
                r = fb / fc
                p = s * (2.0 * xm * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            p = abs(p)
            if 2.0 * p < min(3.0 * xm * q - abs(tol1 * q), abs(e * q)):
                e = d
                d = p / q
            else:
                d = xm
                e = d
        else:
            d = xm
            e = d
        a, fa = b, fb
        b += d if abs(d) > tol1 else (tol1 if xm > 0.0 else -tol1)
        fb = _roll_balance(packed, y, psi, b, minima, width)
    return b, False


@jit
def solve_pose(packed, y, psi, phi_guess, solve_roll, prominence, gaps, cand, n_sides=2):
    """Contact of one wheelset pose: roll, axle heights and every candidate.

    Parameters
    ----------
    packed : PackedAssembly
        The profiles.
    y, psi : float
        Lateral displacement [m] and yaw [rad] of the wheelset.
    phi_guess : float
        Warm start of the roll, or the roll itself when it is not solved. [rad]
    solve_roll : bool
        False keeps the roll at ``phi_guess`` and solves each side's height on its own
        (EN 15302 with 0; a single wheel at its roll).
    prominence : float
        Candidate prominence threshold. [m]
    gaps : float64 (2 n_max,)
        Scratch space (:func:`scan_scratch`).
    n_sides : int
        2 for a wheelset; 1 solves the left side alone (a single wheel, roll not solved).
    cand : float64 (2, MAX_SCAN, N_FIELDS)
        Output: per side, candidates from the field side to the flange side (fields
        ``C_*``; ``C_GAP`` with the wheelset resting on the rails, ``C_Y`` in track y).

    Returns
    -------
    phi : float
        Roll. [rad]
    axle_left, axle_right : float
        Axle-centre height at which each side touches (equal when roll is solved). [m]
    ncand : int64 (2,)
        Candidates per side.
    overflow : int
        Prominent minima beyond ``MAX_SCAN`` (dropped).
    status : int
        ``STATUS_*`` bits.
    """
    found = np.empty(MAX_SCAN, dtype=np.int64)
    minima = Minima(np.empty((2, MAX_SCAN)), np.empty((2, MAX_SCAN)), np.zeros(2, dtype=np.int64))
    ncand = minima.count
    width = 2.0 * SCAN_STRIDE * max(station_spacing(packed, 0), station_spacing(packed, 1))
    status = 0
    phi = phi_guess
    overflow = 0
    scanned_at = np.nan
    for _ in range(4):
        pose = make_pose(y, psi, phi)
        overflow = 0
        for side in range(n_sides):
            overflow += _scan_candidates(packed, pose, side, prominence, gaps, found, minima)
        minima.starts[:, :] = minima.reached
        scanned_at = phi
        if ncand[0] == 0 or (n_sides == 2 and ncand[1] == 0):
            status |= STATUS_NO_CONTACT
            break
        if not solve_roll:
            break
        phi, ok = _solve_roll(packed, y, psi, phi, minima, width)
        if not ok:
            status |= STATUS_SEARCH_FAILED
            break
        if abs(phi - scanned_at) < _RESCAN_ROLL:
            break  # the landscape scanned is that of the solution to about 1 um
    if overflow > 0:
        status |= STATUS_OVERFLOW
    pose = make_pose(y, psi, phi)
    axle = np.zeros(2)
    for side in range(n_sides):
        if ncand[side] > 0:
            axle[side] = -_side_minimum(packed, pose, side, minima, width)
    if solve_roll and ncand[0] > 0 and ncand[1] > 0:
        if abs(axle[0] - axle[1]) > 1e-12:
            status |= STATUS_SEARCH_FAILED  # the balance did not settle on one set of minima
        axle[0] = axle[1] = 0.5 * (axle[0] + axle[1])
    for side in range(n_sides):
        _merge_duplicates(minima, side)
    for side in range(n_sides):
        side_pose = _side_pose(pose, side)
        for c in range(ncand[side]):
            t = polish_minimum(packed, side, side_pose, minima.reached[side, c])
            row = cand[side, c]
            describe_contact(packed, side, side_pose, t, axle[side], row)
            if side == 1:
                row[C_Y] = -row[C_Y]
        if ncand[side] == 1:  # the lowest, alone
            cand[side, 0, C_CLIMB], cand[side, 0, C_WEIGHT] = math.inf, 1.0
        elif ncand[side] > 1:
            count = scan_side(packed, side, side_pose, gaps)
            sharing_weights(packed, side, gaps, count, axle[side], prominence, cand[side], ncand[side])
        best = _active(cand, side, ncand[side])
        if best >= 0:
            active_flag = int(cand[side, best, C_FLAG])
            if active_flag & CANDIDATE_ILL_CONDITIONED:
                status |= STATUS_ILL_CONDITIONED
            if active_flag & CANDIDATE_EDGE:
                status |= STATUS_EDGE
    return phi, axle[0], axle[1], ncand, overflow, status


@jit_borrowing
def _climb(gaps, count, left, right, g):
    """Climb [m] from gap ``g`` to a lower one over ``gaps``, walking down from ``left`` and up from ``right``.

    The smaller, over the two directions, of the highest gap passed before a gap lower than
    ``g``, less ``g``; a direction that reaches the end (or no rail) without one counts as
    ``inf``.
    """
    climb = math.inf
    for step, start in ((-1, left), (1, right)):
        top = g
        j = start
        while 0 <= j < count and gaps[j] < BIG:
            if gaps[j] < g:
                climb = min(climb, top - g)
                break
            top = max(top, gaps[j])
            j += step
    return climb


@jit_borrowing
def climb_of(packed, side, gaps, count, t, g):
    """Climb [m] from a minimum of gap ``g`` at arc length ``t`` to a lower gap, over ``gaps``.

    ``gaps`` are :func:`scan_side`'s station gaps (in the frame of ``g``); the climb is
    measured as :func:`find_minima` measures prominence (:func:`_climb`), from the scanned
    stations on either side of ``t``: ``inf`` for the lowest minimum.
    """
    right = 0  # the first scanned station beyond t
    while right < count and packed.wheel[side, T, right * SCAN_STRIDE] <= t:
        right += 1
    return _climb(gaps, count, right - 1, right, g)


@jit_borrowing
def sharing_weights(packed, side, gaps, count, axle, prominence, rows, n):
    """Fill ``C_CLIMB`` [m] and ``C_WEIGHT`` [1] of one side's ``n`` candidate ``rows``.

    The search keeps a shallow minimum (climb below ``prominence`` P) only within P of the
    lowest gap. So that the normal load does not step where a minimum crosses that boundary,
    the dynamics multiply a candidate's Hertz constant by the weight ``w = s(max(ramp(climb
    / P - 1), ramp(1 - excess / P)))``, ``excess`` its gap above the side's lowest, ``ramp``
    clipped to [0, 1] and ``s(u) = 3 u^2 - 2 u^3``: 1 for a distinct minimum (climb >= 2 P)
    and for the lowest, 0 on the boundary. ``gaps`` are the side's station gaps at the pose
    (:func:`scan_side`, axle at z = 0) and ``axle`` [m] this side's axle height.
    """
    lowest = math.inf
    for c in range(n):
        lowest = min(lowest, rows[c, C_GAP])
    for c in range(n):
        climb = climb_of(packed, side, gaps, count, rows[c, C_T], rows[c, C_GAP] - axle)
        rows[c, C_CLIMB] = climb
        if prominence > 0.0:
            distinct = min(max(climb / prominence - 1.0, 0.0), 1.0)
            near_lowest = min(max(1.0 - (rows[c, C_GAP] - lowest) / prominence, 0.0), 1.0)
            u = max(distinct, near_lowest)
            rows[c, C_WEIGHT] = u * u * (3.0 - 2.0 * u)
        else:
            rows[c, C_WEIGHT] = 1.0


@jit_borrowing
def _active(cand, side, n):
    """The touching candidate of ``side``: the lowest gap of its ``n`` candidates (-1: none)."""
    best = -1
    for c in range(n):
        if best < 0 or cand[side, c, C_GAP] < cand[side, best, C_GAP]:
            best = c
    return best


#: A branch followed from one pose to the next may move this far along the wheel in one
#: step; a larger move is checked by following it in smaller steps of y. [m]
_BRANCH_STEP = 5e-4


@jit_borrowing
def _follow_branch(packed, side, psi, start, y_b, phi_b, jump_tol):
    """Follow one branch (local minimum of the gap) from ``start`` (a :class:`BranchPoint`) to pose ``y_b``.

    Steps in y are halved until the minimum moves at most ``_BRANCH_STEP`` per step; if that
    needs a step below ``jump_tol`` or below 1/64 of the way (a branch moving 0.5 mm along the
    wheel in so little of y has jumped), the branch ends there (it vanished or jumped). The
    roll is interpolated linearly between the two poses. Returns ``(t_b, ok)``.
    """
    y_a, phi_a = start.y, start.roll
    width = 2.0 * station_spacing(packed, side)
    y, t = y_a, start.t
    step = y_b - y_a
    smallest = max(jump_tol, abs(step) / 64.0)
    for _ in range(400):
        if y == y_b:
            return t, True
        target = y + step
        if (step > 0 and target > y_b) or (step < 0 and target < y_b):
            target = y_b
        fraction = (target - y_a) / (y_b - y_a)
        pose = _side_pose(make_pose(target, psi, phi_a + fraction * (phi_b - phi_a)), side)
        # A branch may move at most _BRANCH_STEP, so the descent need not go further than that.
        t_new, _ = follow_minimum(packed, side, pose, t, width, int(_BRANCH_STEP / width) + 3)
        if abs(t_new - t) <= _BRANCH_STEP:
            y, t = target, t_new
            step *= 2.0
        elif abs(target - y) <= smallest:
            return t, False
        else:
            step = 0.5 * (target - y)
    return t, False


@jit
def _assign_labels(packed, settings, psi, y_prev, phi_prev, y, phi, side, cand, n, branches, labels):
    """Give each candidate of a new pose a branch label 0..k_max-1 (-1: dropped).

    Branches are followed by continuation: from where each branch was at the previous
    pose, the gap is descended at the new pose; the candidate it reaches carries that
    branch's label (if two branches reach one candidate, the one that moved less keeps
    it). A candidate reached by no branch starts a new branch, with a label that was not
    in use at the previous pose where possible, so that the switch from a branch that ends
    to one that starts elsewhere is seen as a jump. With more candidates than labels, the
    larger gaps are dropped, never the touching one. At the first pose (nothing present)
    the labels follow the position from the field side. ``branches`` (a :class:`Branches`)
    is updated for the next pose.
    """
    last_t, present = branches.last_t, branches.present
    k_max = settings.candidates
    width = 2.0 * station_spacing(packed, side)
    for c in range(n):
        labels[c] = -1
    travel = np.full(n, 1e300)
    for label in range(k_max):
        if not present[side, label]:
            continue
        start = BranchPoint(y_prev, phi_prev, last_t[side, label])
        t_new, ok = _follow_branch(packed, side, psi, start, y, phi, settings.jump_tolerance)
        if not ok:
            continue
        for c in range(n):
            if abs(cand[side, c, C_T] - t_new) < 0.5 * width:
                moved = abs(t_new - last_t[side, label])
                if moved < travel[c]:
                    travel[c] = moved
                    labels[c] = label
                break
    taken = np.zeros(k_max, dtype=np.bool_)  # a label reaches at most one candidate
    for c in range(n):
        if labels[c] >= 0:
            taken[labels[c]] = True
    order = np.argsort(cand[side, :n, C_GAP])
    for i in range(n):
        c = order[i]
        if labels[c] >= 0:
            continue
        choice = -1
        for label in range(k_max):
            if not taken[label] and not present[side, label]:
                choice = label
                break
        if choice < 0:
            for label in range(k_max):
                if not taken[label]:
                    choice = label
                    break
        if choice >= 0:
            labels[c] = choice
            taken[choice] = True
    active = _active(cand, side, n)
    if active >= 0 and labels[active] < 0:  # never drop the touching candidate
        worst, worst_gap = -1, -1.0
        for c in range(n):
            if labels[c] >= 0 and cand[side, c, C_GAP] > worst_gap:
                worst, worst_gap = c, cand[side, c, C_GAP]
        labels[active] = labels[worst]
        labels[worst] = -1
    for label in range(k_max):
        present[side, label] = False
    for c in range(n):
        if labels[c] >= 0:
            present[side, labels[c]] = True
            last_t[side, labels[c]] = cand[side, c, C_T]


@jit
def _before_is_active(packed, settings, psi, side, y, phi_guess, lo, hi, other_lo, other_hi):
    """At pose ``y``: does the branch from before a jump still touch (rather than the one after)?

    ``lo`` and ``hi`` (:class:`BranchPoint`) are where the branches touching before and
    after the jump are at the poses bracketing it. The roll at ``y`` (``phi_guess``, or the
    roll itself when it is not solved) is balanced on the two branches of this side and the
    touching points of the other side at the bracketing poses (arc lengths ``other_lo``,
    ``other_hi``: no scan is needed inside a jump interval). Both branches are then followed
    by continuation to ``y``; the lower gap touches, and a branch that ended cannot. Returns
    ``(before_active, phi, t_before, t_after)``.
    """
    width = 2.0 * SCAN_STRIDE * max(station_spacing(packed, 0), station_spacing(packed, 1))
    minima = Minima(np.empty((2, MAX_SCAN)), np.empty((2, MAX_SCAN)), np.full(2, 2, dtype=np.int64))
    starts = minima.starts
    other = 1 - side
    starts[side, 0], starts[side, 1] = lo.t, hi.t
    starts[other, 0], starts[other, 1] = other_lo, other_hi
    phi = phi_guess
    if settings.solve_roll:
        # One descent from the given positions, then the roll balance starts at the minima found
        # (a branch that is gone at y would otherwise be slid down again at every roll tried).
        guess_pose = make_pose(y, psi, phi_guess)
        for k in range(2):
            _side_minimum(packed, guess_pose, k, minima, width)
        starts[:, :2] = minima.reached[:, :2]
        phi, ok = _solve_roll(packed, y, psi, phi_guess, minima, width)
        if not ok:
            phi = phi_guess
    t_before, ok_before = _follow_branch(packed, side, psi, lo, y, phi, settings.jump_tolerance)
    t_after, ok_after = _follow_branch(packed, side, psi, hi, y, phi, settings.jump_tolerance)
    side_pose = _side_pose(make_pose(y, psi, phi), side)
    gap_before = gap_at(packed, side, side_pose, t_before) if ok_before else BIG
    gap_after = gap_at(packed, side, side_pose, t_after) if ok_after else BIG
    return gap_before <= gap_after and ok_before, phi, t_before, t_after


@jit
def _branch_end(packed, settings, psi, side, gaps, cand, present, gap_present, weight_present, y_absent, phi_absent):
    """Where a branch, a candidate at ``present`` (a :class:`BranchPoint`) and not at ``y_absent``, begins or ends.

    Bisection to the jump tolerance, as for a jump: at each midpoint the pose is solved and
    the branch followed by continuation from where it is a candidate; it is a candidate
    there if the minimum it reaches is one of the pose's candidates (as
    :func:`_assign_labels` matches them). ``phi_absent`` is the roll at ``y_absent``.
    Returns ``(y, gap, weight)``: the last y at which it is a candidate, with its gap [m] and
    sharing weight [1] there (``gap_present`` and ``weight_present``, those at ``present``,
    if no midpoint has it). ``gaps`` and ``cand`` are scratch space.
    """
    jump_tol = settings.jump_tolerance
    width = 2.0 * station_spacing(packed, side)
    gap_end, weight_end = gap_present, weight_present
    while abs(y_absent - present.y) > jump_tol:
        y_mid = 0.5 * (present.y + y_absent)
        guess = 0.5 * (present.roll + phi_absent) if settings.solve_roll else settings.fixed_roll
        phi, _, _, ncand, _, status = solve_pose(
            packed, y_mid, psi, guess, settings.solve_roll, settings.prominence, gaps, cand, settings.sides
        )
        found = -1
        t_mid = present.t
        if (status & _UNSOLVED) == 0:
            t_mid, ok = _follow_branch(packed, side, psi, present, y_mid, phi, jump_tol)
            if ok:
                for c in range(ncand[side]):
                    if abs(cand[side, c, C_T] - t_mid) < 0.5 * width:
                        found = c
                        break
        if found >= 0:
            present = BranchPoint(y_mid, phi, t_mid)
            gap_end, weight_end = cand[side, found, C_GAP], cand[side, found, C_WEIGHT]
        else:
            y_absent, phi_absent = y_mid, phi
    return present.y, gap_end, weight_end


@jit_borrowing
def _in_jump(jumps, njumps, label, y_lo, y_hi):
    """Whether branch ``label`` is one of the two branches of a jump of this column side in ``(y_lo, y_hi)``."""
    for k in range(njumps):
        if y_lo < jumps[k, J_Y] < y_hi and (jumps[k, J_LABEL_BEFORE] == label or jumps[k, J_LABEL_AFTER] == label):
            return True
    return False


@parallel_jit
def scan_table(packed, settings, out):
    """Solve every pose of a (y, psi) grid; detect and refine the jumps and the branch ends along y.

    ``settings`` (:class:`ScanSettings`) gives the grid and options, ``out``
    (:class:`ScanOutputs`) receives the results. Each column is solved outwards from its node
    nearest ``y_centred``, towards +y and, from the centred pose's state, towards -y
    (:func:`_solve_column_half`); the two halves run as separate tasks, and then each column
    side's jumps and branch ends are found (:func:`_jumps_and_ends`). ``prange`` runs over
    these tasks, so the result does not depend on the number of threads. With ``sides`` 1 the
    right side's outputs are left as they are.
    """
    npsi, n_sides = settings.psi_grid.size, settings.sides
    # Local names first: inside prange numba drops writes made through a NamedTuple attribute
    # (numba issues 5872, 7135, 10338; still in 0.68). Called kernels may write through them.
    out_cand, out_valid, out_roll, out_axle, out_active = out.cand, out.valid, out.roll, out.axle, out.active
    out_overflow, out_status, out_jumps, out_njumps, out_ends = (
        out.overflow,
        out.status,
        out.jumps,
        out.njumps,
        out.ends,
    )
    for task in prange(2 * npsi):
        _solve_column_half(
            packed, settings, task // 2, task % 2 == 1, out_cand, out_valid, out_roll, out_axle, out_active,
            out_overflow, out_status,
        )  # fmt: skip
    for task in prange(n_sides * npsi):
        _jumps_and_ends(
            packed, settings, task // n_sides, task % n_sides, out_cand, out_valid, out_roll, out_active, out_jumps,
            out_njumps, out_ends,
        )  # fmt: skip


@jit
def _solve_column_half(packed, settings, ip, downward, out_cand, out_valid, out_roll, out_axle, out_active,
                       out_overflow, out_status):  # fmt: skip
    """Solve psi column ``ip`` from its node nearest ``y_centred`` towards +y, or (``downward``) towards -y.

    Each pose is warm-started from the last two solved ones and its candidates labelled by
    continuation from the pose before (:func:`_assign_labels`): where a pose has two rigid
    solutions (roll and height) the column keeps the one reached from the centred wheelset,
    and on a grid symmetric about a node at the centre a symmetric pair gives a symmetric
    table. The downward half solves the centred pose again first, as the upward half does
    (the same numbers), and continues from its state without writing it.
    """
    y_grid, psi = settings.y_grid, settings.psi_grid[ip]
    solve_roll, fixed_roll, n_sides = settings.solve_roll, settings.fixed_roll, settings.sides
    prominence, k_max = settings.prominence, settings.candidates
    ny = y_grid.size
    gaps = scan_scratch(packed)
    cand = np.zeros((2, MAX_SCAN, N_FIELDS))
    labels = np.empty(MAX_SCAN, dtype=np.int64)
    branches = Branches(np.zeros((2, k_max)), np.zeros((2, k_max), dtype=np.bool_))
    phi_prev = phi_prev2 = 0.0
    solved = 0  # poses solved so far on this half: the warm start extrapolates from the last two
    centre = int(np.argmin(np.abs(y_grid - settings.y_centred)))
    if downward and centre == 0:
        return
    count = ny - centre if not downward else centre + 1
    iy_from, roll_from = centre, 0.0
    for m in range(count):
        iy = centre + m if not downward else centre - m
        guess = phi_prev if solved < 2 else 2.0 * phi_prev - phi_prev2
        if not solve_roll:
            guess = fixed_roll
        phi, axle_l, axle_r, ncand, overflow, status = solve_pose(
            packed, y_grid[iy], psi, guess, solve_roll, prominence, gaps, cand, n_sides
        )
        # Where the roll itself jumps the extrapolated guess can be far off: then start again
        # from the last solved roll, and from a level wheelset.
        for attempt in range(2):
            retry = phi_prev if attempt == 0 else 0.0
            if not solve_roll or (status & _UNSOLVED) == 0 or retry == guess or (attempt == 1 and phi_prev == 0.0):
                continue
            phi, axle_l, axle_r, ncand, overflow, status = solve_pose(
                packed, y_grid[iy], psi, retry, solve_roll, prominence, gaps, cand, n_sides
            )
        if (status & _UNSOLVED) == 0:
            phi_prev2, phi_prev = phi_prev, phi
            solved += 1
        if m == 0:
            roll_from = phi
        writes = not (downward and m == 0)  # the upward half writes the centred pose
        if writes:
            out_roll[iy, ip] = phi
            out_axle[iy, ip, 0] = axle_l
            out_axle[iy, ip, 1] = axle_r
            out_status[iy, ip] = status
        dropped = overflow
        for side in range(n_sides):
            n = ncand[side]
            _assign_labels(
                packed, settings, psi, y_grid[iy_from], roll_from, y_grid[iy], phi, side, cand, n, branches, labels
            )
            if not writes:
                continue
            out_active[iy, ip, side] = -1
            best = _active(cand, side, n)
            for c in range(n):
                label = labels[c]
                if label < 0:
                    dropped += 1
                    continue
                out_valid[iy, ip, side, label] = True
                out_cand[iy, ip, side, label, :] = cand[side, c, :]
                if c == best:
                    out_active[iy, ip, side] = label
        if writes:
            out_overflow[iy, ip] = dropped
            if dropped > 0:
                out_status[iy, ip] |= STATUS_OVERFLOW
        iy_from, roll_from = iy, phi


@jit
def _jumps_and_ends(packed, settings, ip, side, out_cand, out_valid, out_roll, out_active, out_jumps, out_njumps,
                    out_ends):  # fmt: skip
    """Find the jumps and the branch ends of one side of solved psi column ``ip`` along y.

    At most one jump per y-cell is found (``j_max = ny - 1`` holds them all; more than
    ``j_max`` would be counted but not stored). ``out_ends`` is NaN on entry: at node
    ``iy``, for each branch that is a candidate at only one of the nodes ``iy`` and
    ``iy + 1``, where between them it begins or ends (:func:`_branch_end`; the ``E_*``
    fields). The two branches of a jump in the cell are left out: the jump record describes
    them.
    """
    y_grid, psi = settings.y_grid, settings.psi_grid[ip]
    k_max, jump_tol = settings.candidates, settings.jump_tolerance
    ny = y_grid.size
    j_max = out_jumps.shape[2]
    gaps = scan_scratch(packed)
    cand = np.zeros((2, MAX_SCAN, N_FIELDS))
    count = 0
    for iy in range(1, ny):
        a, b = out_active[iy - 1, ip, side], out_active[iy, ip, side]
        if a < 0 or b < 0 or a == b:
            continue
        if count >= j_max:
            count += 1  # counted, not stored (the caller gives room for one per y-cell)
            continue
        lo = BranchPoint(y_grid[iy - 1], out_roll[iy - 1, ip], out_cand[iy - 1, ip, side, a, C_T])
        hi = BranchPoint(y_grid[iy], out_roll[iy, ip], out_cand[iy, ip, side, b, C_T])
        other = 1 - side
        other_lo = out_cand[iy - 1, ip, other, max(out_active[iy - 1, ip, other], 0), C_T]
        other_hi = out_cand[iy, ip, other, max(out_active[iy, ip, other], 0), C_T]
        while hi.y - lo.y > jump_tol:
            y_mid = 0.5 * (lo.y + hi.y)
            before, phi_mid, t_before, t_after = _before_is_active(
                packed, settings, psi, side, y_mid, 0.5 * (lo.roll + hi.roll), lo, hi, other_lo, other_hi
            )
            if before:
                lo = BranchPoint(y_mid, phi_mid, t_before)
            else:
                hi = BranchPoint(y_mid, phi_mid, t_after)
        ends = 0
        _, before_continues = _follow_branch(packed, side, psi, lo, hi.y, hi.roll, jump_tol)
        if not before_continues:
            ends |= JUMP_BEFORE_ENDS
        _, after_reaches_back = _follow_branch(packed, side, psi, hi, lo.y, lo.roll, jump_tol)
        if not after_reaches_back:
            ends |= JUMP_AFTER_ENDS
        row_lo = np.zeros(N_FIELDS)
        row_hi = np.zeros(N_FIELDS)
        for row, end in ((row_lo, lo), (row_hi, hi)):
            describe_contact(packed, side, _side_pose(make_pose(end.y, psi, end.roll), side), end.t, 0.0, row)
        jump = out_jumps[ip, side, count]
        jump[J_Y] = 0.5 * (lo.y + hi.y)
        jump[J_S_BEFORE], jump[J_S_AFTER] = row_lo[C_S], row_hi[C_S]
        jump[J_YRAIL_BEFORE], jump[J_YRAIL_AFTER] = row_lo[C_YRAIL], row_hi[C_YRAIL]
        jump[J_DELTA_BEFORE], jump[J_DELTA_AFTER] = row_lo[C_DELTA], row_hi[C_DELTA]
        jump[J_R_BEFORE], jump[J_R_AFTER] = row_lo[C_R], row_hi[C_R]
        jump[J_Z_BEFORE], jump[J_Z_AFTER] = row_lo[C_Z], row_hi[C_Z]
        jump[J_LABEL_BEFORE], jump[J_LABEL_AFTER] = a, b
        jump[J_ROLL_BEFORE], jump[J_ROLL_AFTER] = lo.roll, hi.roll
        jump[J_AXLE_BEFORE], jump[J_AXLE_AFTER] = -row_lo[C_GAP], -row_hi[C_GAP]  # the touching branch
        jump[J_ENDS] = ends
        count += 1
    out_njumps[ip, side] = count
    for iy in range(1, ny):
        y_lo, y_hi = y_grid[iy - 1], y_grid[iy]
        for label in range(k_max):
            here, there = out_valid[iy - 1, ip, side, label], out_valid[iy, ip, side, label]
            if here == there or _in_jump(out_jumps[ip, side], min(count, j_max), label, y_lo, y_hi):
                continue
            has, lacks = (iy - 1, iy) if here else (iy, iy - 1)  # the node with the branch, without
            row = out_cand[has, ip, side, label]
            y_end, gap_end, weight_end = _branch_end(
                packed, settings, psi, side, gaps, cand, BranchPoint(y_grid[has], out_roll[has, ip], row[C_T]),
                row[C_GAP], row[C_WEIGHT], y_grid[lacks], out_roll[lacks, ip],
            )  # fmt: skip
            out_ends[iy - 1, ip, side, label, E_Y] = y_end
            out_ends[iy - 1, ip, side, label, E_GAP] = gap_end
            out_ends[iy - 1, ip, side, label, E_WEIGHT] = weight_end
