"""Online contact search for the vehicle models, in place of a table (for comparisons).

:func:`online_source` packs an assembly for :func:`dynamics._kernels.contact.online.online_contact`,
which searches the contact at every call. It exists to measure what the tables save
(``tools/bench_dynamics.py``) and, with the pose slopes, as the table-free reference of
``tools/table_convergence.py``; simulations use tables.
"""

from __future__ import annotations

import numpy as np

import contact_tables
from contact_tables._kernels import search
from contact_tables.hertz import hertz_ellipse, kalker_coefficients

from .._kernels.contact.online import OnlineSource

__all__ = ["online_source", "hertz_table"]


def hertz_table(assembly: contact_tables.Assembly, points: int = 4001) -> np.ndarray:
    """Semi-axes, stiffness and Kalker coefficients against ``A / (A + B)`` at ``A + B = 1 m-1``.

    Rows over ``A / (A + B)`` from 0 to 1 (ends nudged inside), columns as
    :data:`dynamics._kernels.contact.online.N_HERTZ` says; at the assembly's reference load.
    """
    ratio = np.clip(np.linspace(0.0, 1.0, points), 1e-4, 1.0 - 1e-4)
    a, b, stiffness = hertz_ellipse(ratio, 1.0 - ratio, assembly.reference_load, assembly.youngs_modulus,
                                    assembly.poisson_ratio)  # fmt: skip
    kalker = kalker_coefficients(a, b, assembly.poisson_ratio)
    return np.ascontiguousarray(
        np.column_stack([a, b, stiffness, kalker["c11"], kalker["c22"], kalker["c23"], kalker["c33"]])
    )


def online_source(
    assembly: contact_tables.Assembly, spec: contact_tables.ScanSpec | None = None, pose_slopes: bool = False
) -> OnlineSource:
    """The ``OnlineSource`` of ``assembly`` (``dynamics._kernels.contact.online``): its online search's input.

    ``pose_slopes``: also find the roll's and heights' slopes (two more searches a call), so
    that the roll and height rates enter the creepages as they do with a table.
    """
    spec = contact_tables.ScanSpec() if spec is None else spec
    packed = contact_tables.pack(assembly)
    mean_radius = 0.5 * (assembly.radius("left") + assembly.radius("right"))
    return OnlineSource(
        packed, float(spec.prominence), hertz_table(assembly), float(mean_radius), search.scan_scratch(packed),
        np.zeros((2, search.MAX_SCAN, search.N_FIELDS)), np.zeros(1), bool(pose_slopes),
    )  # fmt: skip
