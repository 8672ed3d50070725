"""Quasi-static wheelset contact: loads, creep forces and Y/Q against lateral displacement.

:func:`quasi_static` holds the vehicle's first wheelset at each lateral displacement, at one
yaw angle, on straight track, at rest relative to a frame moving at ``speed``, its wheels
spinning at rolling speed, and returns what a simulation records for it, from the same
kernels: each candidate's normal and creep forces and creepages, and each wheel's Y, Q,
Y/Q, Nadal's limit while it flanges, wear number and dissipated power. It shows how the
wheel load passes from tread to flange as the wheelset shifts, and how near an angle of
attack brings Y/Q to Nadal's limit, without a time run. ``wheelrail quasi-static`` is its
command line.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .._kernels.contact import interp
from ..errors import OutOfTableRangeError
from ..simulation.run import nadal_limit, quasi_static_rows, record_variables, wheel_checks
from ..vehicles.vehicle import Vehicle

__all__ = ["quasi_static"]


def quasi_static(
    vehicle: Vehicle, y, yaw: float = 0.0, *, speed: float = 20.0, creep: str = "polach", friction: float = 0.3
) -> xr.Dataset:
    """The first wheelset's contact at each lateral displacement ``y`` [m] at yaw ``yaw`` [rad].

    Parameters
    ----------
    vehicle : Vehicle
        Its first wheelset's parameters, its table and its static wheel load are used; the
        rest of the vehicle is held at rest.
    y : array_like
        Lateral displacements of the wheelset relative to the track. [m]
    yaw : float
        Yaw angle (angle of attack), + nose to the left. [rad]
    speed : float
        Forward speed. [m s-1]
    creep : str
        Creep law spec (:func:`dynamics.creep.creep_law`).
    friction : float
        Friction coefficient. [1]

    Returns
    -------
    xarray.Dataset
        Over ``y`` (and ``side``, ``candidate``): the candidate variables of
        :func:`dynamics.simulate` (``normal_force``, creep forces, creepages, ...), the wheel
        variables (``lateral_force`` Y, ``vertical_force`` Q, ``flange_angle``, ...),
        ``y_over_q``, ``nadal_limit`` (NaN while a wheel does not flange),
        ``flange_contact`` and ``track_shift_force``.

    Raises
    ------
    OutOfTableRangeError
        A pose outside the table, naming the value and the table's range.
    """
    ys = np.atleast_1d(np.asarray(y, dtype=float))
    if ys.ndim != 1:
        raise ValueError(f"y must be a number or a 1-D array of lateral displacements [m], got shape {ys.shape}")
    if not speed > 0.0:
        raise ValueError(f"speed must be > 0 m/s, got {speed}")
    status, _, candidates, wheels = quasi_static_rows(vehicle, ys, yaw, speed, creep, friction)
    failed = np.flatnonzero(status != interp.OK)
    if failed.size:
        first = failed[0]
        raise OutOfTableRangeError(
            f"{failed.size} of {ys.size} poses: {vehicle.table.query_problem(int(status[first]), ys[first], yaw)}"
        )
    data = record_variables(candidates, wheels, ("y", "side"))
    data.update(wheel_checks(vehicle, wheels, nadal_limit(vehicle.table.flange_angles(), friction), ("y", "side")))
    coords = {
        "y": ("y", ys, {"units": "m", "long_name": "lateral displacement of the wheelset"}),
        "side": ["left", "right"],
        "candidate": np.arange(candidates.shape[2]),
    }
    result = xr.Dataset(data, coords=coords)
    result.attrs.update(
        yaw_angle=float(yaw),
        speed=float(speed),
        creep_law=creep,
        friction=float(friction),
        vehicle=vehicle.parameters.name,
        table=vehicle.table.attrs.get("title", ""),
        conventions="docs/conventions.md (track frame, signs)",
    )
    return result
