"""Fleet summaries: the headline numbers of many contact tables, without loading the tables.

Every table stores its headline numbers as global attributes (DESIGN.md section 4:
equivalent conicity at 2/3/4 mm, jump positions, maximum contact angle, flangeway
clearance). :func:`fleet_summary` reads only those attributes, one file at a time (the
NetCDF header, not the variables), so thousands of tables take little memory;
:func:`open_fleet_table` opens one table lazily (dask-backed) when its data is wanted.
"""

from __future__ import annotations

import json
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

__all__ = ["fleet_summary", "open_fleet_table", "FLEET_NUMBERS"]

#: Headline numbers of a wheelset table gathered by :func:`fleet_summary`, with units.
FLEET_NUMBERS = {
    "equivalent_conicity_2mm": "1",
    "equivalent_conicity_3mm": "1",
    "equivalent_conicity_4mm": "1",
    "max_contact_angle": "rad",
    "flangeway_clearance": "m",
}


def _first_jump(text: str | None, side: str) -> float:
    """The jump nearest to the centred pose on ``side``'s flange side (left: smallest y > 0). [m]"""
    values = np.asarray(json.loads(text) if text else [], dtype=float)
    toward = values[values > 0] if side == "left" else -values[values < 0]
    return float(toward.min()) if toward.size else np.nan


def fleet_summary(folder: str | Path, pattern: str = "*.nc") -> xr.Dataset:
    """The headline numbers of every wheelset table matching ``pattern`` in ``folder``.

    Files that are not wheelset contact tables (a batch's ``summary.nc``, single-wheel
    tables) are left out; unreadable ones are listed in the ``skipped`` attribute.

    Returns
    -------
    xarray.Dataset
        Over ``table``: ``path``, ``wheel``, ``rail`` (left side) and :data:`FLEET_NUMBERS`,
        ``jumps_left``/``jumps_right`` (number of jumps at psi = 0) and ``first_jump_left``/
        ``first_jump_right`` [m] (the nearest on each side's flange side).
    """
    paths, wheels, rails, numbers, counts, first = [], [], [], {name: [] for name in FLEET_NUMBERS}, [], []
    skipped = []
    for path in sorted(Path(folder).glob(pattern)):
        try:
            with netCDF4.Dataset(path) as handle:
                attrs = {name: handle.getncattr(name) for name in handle.ncattrs()}
        except OSError as error:
            skipped.append(f"{path.name}: {error}")
            continue
        if attrs.get("table_kind") != "wheelset":
            continue
        paths.append(str(path))
        wheels.append(str(attrs.get("wheel_profile_left", "")))
        rails.append(str(attrs.get("rail_profile_left", "")))
        for name in FLEET_NUMBERS:
            numbers[name].append(float(attrs.get(name, np.nan)))
        jumps = [json.loads(attrs.get(f"jump_y_{side}", "[]")) for side in ("left", "right")]
        counts.append([len(j) for j in jumps])
        first.append([_first_jump(attrs.get(f"jump_y_{side}"), side) for side in ("left", "right")])
    counts_array = np.array(counts, dtype=np.int64).reshape(-1, 2)
    first_array = np.array(first, dtype=float).reshape(-1, 2)
    data = {
        "path": ("table", np.array(paths, dtype=object)),
        "wheel": ("table", np.array(wheels, dtype=object)),
        "rail": ("table", np.array(rails, dtype=object)),
        **{name: ("table", np.array(values), {"units": FLEET_NUMBERS[name]}) for name, values in numbers.items()},
        "jumps_left": ("table", counts_array[:, 0]),
        "jumps_right": ("table", counts_array[:, 1]),
        "first_jump_left": ("table", first_array[:, 0], {"units": "m"}),
        "first_jump_right": ("table", first_array[:, 1], {"units": "m"}),
    }
    return xr.Dataset(data, coords={"table": np.arange(len(paths))}, attrs={"skipped": json.dumps(skipped)})


def open_fleet_table(summary: xr.Dataset, table: int) -> xr.Dataset:
    """Open one table of a fleet summary lazily (variables as dask arrays, read when computed)."""
    return xr.open_dataset(summary["path"].values[table], engine="netcdf4", chunks={})
