"""The single-pose contact search as a Python function (the kernel is ``_kernels.search.solve_pose``)."""

from __future__ import annotations

import numpy as np

from ._kernels import search as kernels
from .assembly import SIDES, Assembly
from .errors import ContactSearchError
from .packing import PROMINENCE, PackedAssembly, pack

__all__ = ["search_pose"]

_FIELDS = {
    "gap": kernels.C_GAP,
    "contact_x": kernels.C_X,
    "contact_y": kernels.C_Y,
    "contact_z": kernels.C_Z,
    "s_wheel": kernels.C_S,
    "rolling_radius": kernels.C_R,
    "contact_angle": kernels.C_DELTA,
    "wheel_curvature": kernels.C_KW,
    "rail_curvature": kernels.C_KR,
    "climb": kernels.C_CLIMB,
    "sharing_weight": kernels.C_WEIGHT,
}


def search_pose(
    assembly: Assembly | PackedAssembly,
    y: float,
    psi: float = 0.0,
    *,
    solve_roll: bool | None = None,
    roll_guess: float = 0.0,
    prominence: float = PROMINENCE,
) -> dict:
    """Solve one wheelset pose exactly (no table): roll, heights and every candidate.

    Parameters
    ----------
    assembly : Assembly or PackedAssembly
        The wheelset (packed once with :func:`contact_tables.pack` for repeated calls).
    y : float
        Lateral displacement. [m]
    psi : float
        Yaw angle. [rad]
    solve_roll : bool, optional
        Solve the roll balance (True) or keep the roll 0, each side on its own; default the
        assembly's ``solve_roll`` (True for a packed assembly).
    roll_guess : float
        Warm start of the roll. [rad]
    prominence : float
        Candidate prominence. [m]

    Returns
    -------
    dict
        ``roll_angle`` [rad], ``axle_height`` per side [m], ``status`` (bit flags), and per
        side a list of candidates (dicts of the fields in ``_FIELDS``, SI), field side first.

    Raises
    ------
    ContactSearchError
        If the roll balance cannot be bracketed (names the pose).
    """
    packed = assembly if isinstance(assembly, PackedAssembly) else pack(assembly)
    if solve_roll is None:
        solve_roll = assembly.solve_roll if isinstance(assembly, Assembly) else True
    if not (np.isfinite(y) and np.isfinite(psi)):
        raise ContactSearchError(f"pose y={y}, psi={psi} is not finite")
    gaps = kernels.scan_scratch(packed)
    cand = np.zeros((2, kernels.MAX_SCAN, kernels.N_FIELDS))
    roll, axle_l, axle_r, ncand, _, status = kernels.solve_pose(
        packed, float(y), float(psi), float(roll_guess), bool(solve_roll), float(prominence), gaps, cand
    )
    if status & kernels.STATUS_SEARCH_FAILED:
        raise ContactSearchError(
            f"pose y={y * 1e3:.4f} mm, psi={psi * 1e3:.3f} mrad: the roll balance found no root, or did not settle "
            "on one set of minima; try another roll_guess or a smaller prominence"
        )
    result = {"roll_angle": roll, "axle_height": (axle_l, axle_r), "status": int(status)}
    for k, side in enumerate(SIDES):
        result[side] = [{name: float(cand[k, c, index]) for name, index in _FIELDS.items()} for c in range(ncand[k])]
    return result
