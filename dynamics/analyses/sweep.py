"""Parameter sweeps of vehicle analyses on ``dask.distributed``: one labelled Dataset.

:func:`sweep` runs an analysis at every point of a grid of speeds, contact tables and vehicle
parameters, each point a task on a dask client (the same one a table batch uses:
:func:`contact_tables.batch.dask_client`), and gathers the scalar results over the grid's
dimensions. Analyses: ``"least_damping"`` (the linearised model's largest eigenvalue real
part on straight track, > 0 grows), ``"critical_speed"`` (the nonlinear critical speed of a
speed ramp over the speeds' range and the linear one, per table and parameters) and
``"simulate"`` (a run over the given track: the
leading wheelset's largest lateral displacement, the largest Y/Q, the mean dissipated power,
the time share flanging, the event that ended it and, for ``"left_table"``, which wheelset
left by which coordinate).
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import xarray as xr

from contact_tables.batch import close_owned, dask_client

from ..simulation.run import event_lines, simulate
from ..simulation.track import Track
from ..vehicles.vehicle import Vehicle
from .stability import critical_speed, least_damping, linear_stability

__all__ = ["sweep", "ANALYSES"]

#: Analyses and the results each gives per grid point, with units ("": a text, no unit).
ANALYSES = {
    "least_damping": {"least_damping": "s-1"},
    "critical_speed": {"nonlinear_critical_speed": "m s-1", "linear_critical_speed": "m s-1"},
    "simulate": {
        "max_lateral_displacement": "m",
        "max_y_over_q": "1",
        "mean_dissipated_power": "W",
        "flange_time_fraction": "1",
        "event": "",
        "event_detail": "",
        "events": "",
    },  # fmt: skip
}


def _point(vehicle: Vehicle, track: Track | None, speed: float, analysis: str, options: dict) -> dict:
    """One grid point's results (run on a worker); ``speed`` is unused by ``"critical_speed"``."""
    creep, friction = options["creep"], options["friction"]
    if analysis == "critical_speed":
        speeds = options["speeds"]
        ramp = critical_speed(vehicle, start_speed=float(speeds.max()), end_speed=float(speeds.min()), creep=creep,
                              friction=friction, progress=False, **options["ramp"])  # fmt: skip
        linear = linear_stability(vehicle, speeds, creep=creep, friction=friction)
        return {
            "nonlinear_critical_speed": float(ramp.attrs["nonlinear_critical_speed"]),
            "linear_critical_speed": float(linear.attrs["linear_critical_speed"]),
        }
    if analysis == "least_damping":
        return {"least_damping": least_damping(vehicle, speed, creep=creep, friction=friction)}
    result = simulate(vehicle, track, speed=speed, duration=options["duration"], initial=options["initial"],
                      creep=creep, friction=friction, progress=False)  # fmt: skip
    return {
        "max_lateral_displacement": float(np.abs(result["lateral_displacement"].isel(wheelset=0)).max()),
        "max_y_over_q": float(result["y_over_q"].max()),
        "mean_dissipated_power": float(result["dissipated_power"].sum(("wheelset", "side")).mean()),
        "flange_time_fraction": float(result["flange_contact"].any(("wheelset", "side")).mean()),
        "event": str(result.attrs["event"]),
        "event_detail": str(result.attrs["event_detail"]),
        "events": "; ".join(event_lines(result)),
    }


def sweep(
    vehicle: Vehicle,
    track: Track | None = None,
    *,
    speeds,
    parameters: dict | None = None,
    tables: dict | None = None,
    analysis: str = "least_damping",
    creep: str = "polach",
    friction: float = 0.3,
    duration: float = 10.0,
    initial: dict | None = None,
    ramp: dict | None = None,
    client=None,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
) -> xr.Dataset:
    """Run ``analysis`` over speeds x tables x vehicle parameters, one dask task per point.

    Parameters
    ----------
    vehicle : Vehicle
        The base vehicle.
    track : Track, optional
        For ``"simulate"`` (default straight).
    speeds : array_like
        [m s-1]
    parameters : dict, optional
        ``{VehicleParameters field: values}``; each adds a dimension.
    tables : dict, optional
        ``{label: ContactTable}`` to run on instead of the vehicle's own (a ``table``
        dimension); default the vehicle's table, labelled ``"table"``.
    analysis : str
        A key of :data:`ANALYSES`.
    creep, friction, duration, initial
        The analysis' settings (``duration`` [s] and ``initial`` state for ``"simulate"``).
    ramp : dict, optional
        ``"critical_speed"``: options of :func:`dynamics.critical_speed` (``deceleration``,
        ``threshold``, ``check_ramp`` ...); its ramp runs from the largest to the smallest of
        ``speeds``, which also give the linear critical speed's range.
    client, scheduler, workers
        As :func:`contact_tables.batch.dask_client` (default a local cluster).
    progress : bool
        A progress bar of the points done.

    Returns
    -------
    xarray.Dataset
        The results of :data:`ANALYSES` ``[analysis]`` over ``(speed, table, *parameters)``
        (``(table, *parameters)`` for ``"critical_speed"``).
    """
    if analysis not in ANALYSES:
        raise ValueError(f"unknown analysis {analysis!r}; accepted: {', '.join(ANALYSES)}")
    speeds = np.asarray(speeds, dtype=float).reshape(-1)
    if speeds.size == 0 or not np.all(speeds > 0):
        raise ValueError("speeds must be positive [m/s]")
    parameters = {name: np.asarray(values, dtype=float).reshape(-1) for name, values in (parameters or {}).items()}
    known = {f.name for f in dataclasses.fields(vehicle.parameters)}
    unknown = sorted(set(parameters) - known)
    if unknown:
        raise ValueError(f"unknown vehicle parameter(s) {unknown} to sweep; known: {', '.join(sorted(known))}")
    tables = tables or {"table": vehicle.table}
    options = {"creep": creep, "friction": friction, "duration": duration, "initial": initial, "speeds": speeds,
               "ramp": ramp or {}}  # fmt: skip
    names = list(parameters)
    per_speed = analysis != "critical_speed"  # a critical speed is one number over the speed range
    shape = (speeds.size if per_speed else 1, len(tables), *(parameters[name].size for name in names))
    client, owned = dask_client(client, scheduler, workers)
    try:
        from dask.distributed import as_completed
        from tqdm.auto import tqdm

        futures = {}
        table_list = list(tables.values())
        for index in itertools.product(*(range(n) for n in shape)):
            values = {name: float(parameters[name][index[2 + k]]) for k, name in enumerate(names)}
            variant = dataclasses.replace(vehicle, table=table_list[index[1]],
                                          parameters=dataclasses.replace(vehicle.parameters, **values))  # fmt: skip
            future = client.submit(_point, variant, track, float(speeds[index[0]]), analysis, options, pure=False)
            futures[future] = index
        results = {}
        with tqdm(total=len(futures), unit="point", desc="sweep", disable=not progress) as bar:
            for future in as_completed(futures):
                results[futures[future]] = future.result()
                bar.update(1)
    finally:
        if owned:
            close_owned(client)
    data = {}
    dims = ("speed", "table", *names) if per_speed else ("table", *names)
    for name, units in ANALYSES[analysis].items():
        values = np.empty(shape, dtype=object if name.startswith("event") else float)
        for index, result in results.items():
            values[index] = result[name]
        data[name] = (dims, values if per_speed else values[0], {"units": units} if units else {})
    coords = {"speed": ("speed", speeds, {"units": "m s-1"}), "table": list(tables)}
    coords |= {name: (name, parameters[name]) for name in names}
    attrs = {"analysis": analysis, "creep_law": creep, "friction": friction, "vehicle": vehicle.parameters.name,
             "model": vehicle.model}  # fmt: skip
    return xr.Dataset(data, coords=coords, attrs=attrs)
