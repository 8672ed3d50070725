"""Contact by online search instead of a table: the same outputs as ``interp.lookup`` (numba).

For comparisons only (``tools/bench_dynamics.py``): every call runs the contact_tables
search kernel (:func:`contact_tables._kernels.search.solve_pose`) at the pose, then Hertz
semi-axes, stiffness and Kalker coefficients from a fine 1-D table over the curvature
ratio ``A / (A + B)`` (at ``A + B = 1 m-1``; semi-axes scale as ``(A + B)^(-1/3)``, the
stiffness as ``(A + B)^(-1/2)``), built by ``dynamics.contact.online`` with the contact_tables
Hertz functions. Candidates come in the search's order (field side first), not renamed.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba.core import types
from numba.extending import overload

from contact_tables._kernels import search

from .._jit import jit, jit_borrowing
from . import interp

_GAP, _NORMAL_GAP, _X, _Y, _Z, _S_WHEEL, _S_RAIL, _RADIUS, _ANGLE, _KW, _KR, _A, _B, _K, _C11, _WEIGHT = (
    interp.FIELDS.index(name)
    for name in ("gap", "normal_gap", "contact_x", "contact_y", "contact_z", "s_wheel", "s_rail", "rolling_radius",
                 "contact_angle", "wheel_curvature", "rail_curvature", "semi_axis_a", "semi_axis_b",
                 "hertz_stiffness", "kalker_c11", "sharing_weight")
)  # fmt: skip
#: Columns of the Hertz table: semi-axes a, b [m], stiffness [N m-1.5], C11, C22, C23, C33.
N_HERTZ = 7
#: Forward-difference step of the online pose slopes: in y [m] and in psi [rad].
SLOPE_STEP = 1e-6


class OnlineSource(NamedTuple):
    """What :func:`online_contact` searches with (``dynamics.contact.online.online_source``)."""

    assembly: search.PackedAssembly  # the profiles (contact_tables.pack)
    prominence: float  # of a gap minimum to count as a candidate [m]
    hertz: np.ndarray  # (n, N_HERTZ) Hertz and Kalker values against A / (A + B)
    mean_radius: float  # of the two wheels [m]
    gaps: np.ndarray  # work array of the search
    candidates: np.ndarray  # (2, MAX_SCAN, N_FIELDS) work array of the search
    roll: np.ndarray  # (1,) the roll's warm start, updated at each search [rad]
    pose_slopes: bool  # also the pose's slopes by y and psi (two more searches)


@jit_borrowing
def _hertz_row(hertz, ratio, column):
    """Column of the Hertz table linearly interpolated at ``ratio`` = A / (A + B) in [0, 1]."""
    x = min(max(ratio, 0.0), 1.0) * (hertz.shape[0] - 1)
    i = min(int(x), hertz.shape[0] - 2)
    f = x - i
    return (1.0 - f) * hertz[i, column] + f * hertz[i + 1, column]


@jit_borrowing
def table_contact(source, y, psi, fields, valid, active, pose, work):
    """``interp.lookup`` of a packed table ``source`` (an ``interp.PackedTable``: ``ContactTable.packed``).

    ``pose`` (3 N_POSE,): the pose values, then their slopes by y and by psi
    (:func:`interp.lookup_with_slopes`).
    """
    return interp.lookup_with_slopes(source, y, psi, fields, valid, active, pose, work)


@jit
def online_contact(source, y, psi, fields, valid, active, pose, work):
    """Search the contact at pose ``(y, psi)`` and fill the arrays as ``interp.lookup`` does.

    ``source``: an :class:`OnlineSource` (``dynamics.contact.online.online_source``); its ``roll``
    (1,) is the warm start of the roll, updated. With ``pose_slopes`` the pose's
    slopes by y and psi (``pose[3:]``) are forward differences over :data:`SLOPE_STEP`
    (two more searches, warm-started like the first); without, they are 0.
    """
    packed = source.assembly
    prominence, hertz, mean_radius = source.prominence, source.hertz, source.mean_radius
    gaps, cand, roll, pose_slopes = source.gaps, source.candidates, source.roll, source.pose_slopes
    if not (math.isfinite(y) and math.isfinite(psi)):
        return interp.NOT_FINITE
    moved_y = moved_psi = (0.0, 0.0, 0.0)  # roll and axle heights at y + SLOPE_STEP, at psi + SLOPE_STEP
    if pose_slopes:  # before the search at the pose itself, whose candidates stay in cand
        phi_y, left_y, right_y, _, _, _ = search.solve_pose(
            packed, y + SLOPE_STEP, psi, roll[0], True, prominence, gaps, cand
        )
        phi_psi, left_psi, right_psi, _, _, _ = search.solve_pose(
            packed, y, psi + SLOPE_STEP, roll[0], True, prominence, gaps, cand
        )
        moved_y, moved_psi = (phi_y, left_y, right_y), (phi_psi, left_psi, right_psi)
    phi, axle_l, axle_r, ncand, _, status = search.solve_pose(packed, y, psi, roll[0], True, prominence, gaps, cand)
    if status & (search.STATUS_NO_CONTACT | search.STATUS_SEARCH_FAILED):
        return interp.NO_BRANCH
    roll[0] = phi
    pose[0], pose[1], pose[2] = phi, axle_l - mean_radius, axle_r - mean_radius
    at_pose = (phi, axle_l, axle_r)
    for n in range(3):  # 0 without pose_slopes: the roll and height rates are left out
        pose[3 + n] = (moved_y[n] - at_pose[n]) / SLOPE_STEP if pose_slopes else 0.0
        pose[6 + n] = (moved_psi[n] - at_pose[n]) / SLOPE_STEP if pose_slopes else 0.0
    k_max = valid.shape[1]
    for side in range(2):
        best, best_gap = -1, 1e300
        for k in range(k_max):
            out = fields[side, k]
            if k >= ncand[side]:
                valid[side, k] = 0.0
                for n in range(interp.N_FIELDS):
                    out[n] = 0.0
                continue
            row = cand[side, k]
            valid[side, k] = 1.0
            radius, angle = row[search.C_R], row[search.C_DELTA]
            out[_GAP] = row[search.C_GAP]
            out[_NORMAL_GAP] = row[search.C_GAP] * math.cos(angle)
            out[_X], out[_Y], out[_Z] = (
                row[search.C_X],
                row[search.C_Y],
                row[search.C_Z],
            )
            out[_S_WHEEL], out[_S_RAIL] = row[search.C_S], row[search.C_YRAIL]
            out[_RADIUS], out[_ANGLE] = radius, angle
            out[_KW], out[_KR] = row[search.C_KW], row[search.C_KR]
            out[_WEIGHT] = row[search.C_WEIGHT]
            wheel_angle = angle - (phi if side == 0 else -phi)
            a_sum = 0.5 * math.cos(wheel_angle) / radius
            b_sum = 0.5 * (row[search.C_KW] + row[search.C_KR])
            total = a_sum + b_sum
            ratio = a_sum / total
            out[_A] = _hertz_row(hertz, ratio, 0) * total ** (-1.0 / 3.0)
            out[_B] = _hertz_row(hertz, ratio, 1) * total ** (-1.0 / 3.0)
            out[_K] = _hertz_row(hertz, ratio, 2) / math.sqrt(total)
            for c in range(4):
                out[_C11 + c] = _hertz_row(hertz, ratio, 3 + c)
            if row[search.C_GAP] < best_gap:
                best, best_gap = k, row[search.C_GAP]
        active[side] = best
        if best < 0:
            return interp.NO_BRANCH
    return interp.OK


def contact_at(source, y, psi, fields, valid, active, pose, work):
    """The contact at pose ``(y, psi)``: of a packed table, or of an online search's input.

    :func:`table_contact` or :func:`online_contact`, chosen by the type of ``source`` when
    numba compiles the caller, so that the kernels take no function as an argument (which
    numba's on-disk cache cannot key on). Jitted code only.
    """
    raise NotImplementedError("contact_at is called from jitted code only")


@overload(contact_at, inline="always")
def _contact_at(source, y, psi, fields, valid, active, pose, work):
    searched = isinstance(source, types.BaseNamedTuple) and source.instance_class is OnlineSource
    provider = online_contact if searched else table_contact

    def implementation(source, y, psi, fields, valid, active, pose, work):
        return provider(source, y, psi, fields, valid, active, pose, work)

    return implementation
