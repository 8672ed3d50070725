"""What a contact table's user should know about it: the warnings ``build``, ``batch`` and ``inspect`` print.

:func:`table_warnings` turns the per-pose ``status`` flags, holes (poses without a touching
contact's values) and a non-monotonic rolling-radius difference into one line each, with
what to do.
"""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from .schema import touching

__all__ = ["table_warnings", "table_holes"]

#: What each ``status`` bit means for the user, and what to do about it.
STATUS_ADVICE = {
    "conformal": "the touching contact is near-conformal: its Hertz ellipse is unreliable",
    "overflow": (
        "more gap minima than candidate slots: those with the largest gaps were dropped, never the touching "
        "one (--smooth 1 or 2 filters a measured profile's noise)"
    ),
    "search_failed": "the contact search did not converge: no values there",
    "ill_conditioned": "touching on an undercut or near-vertical rail face, where the vertical gap is ill-conditioned",
    "edge": "touching at the end of a profile: a profile that ends too soon, or a y range too wide",
    "no_contact": "no contact: check the gauge and the profiles' sides and origins (wheelrail profiles show)",
}


def table_holes(table: xr.Dataset) -> int:
    """Poses and sides without a touching contact's rolling radius (a lookup there fails)."""
    return int(touching(table, "rolling_radius").isnull().sum())


def table_warnings(table: xr.Dataset) -> list[str]:
    """One line per thing to know about ``table`` (a wheelset or single-wheel table), empty if none."""
    lines = []
    status = table["status"].values
    meanings = table["status"].attrs["flag_meanings"].split()
    for bit, meaning in zip(table["status"].attrs["flag_masks"], meanings, strict=True):
        count = int(np.count_nonzero(status & bit))
        if count:
            advice = STATUS_ADVICE.get(meaning, meaning.replace("_", " "))
            lines.append(f"{meaning}: {count} of {status.size} poses, {advice}")
    holes = table_holes(table)
    if holes:
        total = table["active"].size
        lines.append(f"holes: {holes} of {total} poses and sides have no touching contact's values; a simulation "
                     "that reaches one stops there")  # fmt: skip
    decreasing = json.loads(table.attrs.get("delta_r_decreasing", "[]"))
    if decreasing:
        spans = ", ".join(f"{a * 1e3:.2f}..{b * 1e3:.2f}" for a, b in decreasing)
        lines.append(f"delta_r is not monotonic at psi = 0: it decreases over y = {spans} mm")
    return lines
