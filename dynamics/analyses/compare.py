"""The seed paper's bogie comparison: wheelset bogie against independent-wheel bogies.

Fisette et al. (``shared/reference``, section 3) run a half tram over a reference trajectory
(straight, right curve, straight, left curve, straight) in both directions and compare the
bogies by their wheel rolling radii over time (flange contact shows as radius excursions,
their figures 9-10), their lateral positions and the contact's dissipated power (figure 11).
:func:`compare_bogies` does the same for the bogies of :data:`BOGIES` from one run
configuration (``wheelrail compare-bogies CONFIG.toml``; the frozen tram case is
``examples/tram_comparison.toml``). The way back runs the mirrored track (sections in
reverse order, curves turning the other way, irregularities mirrored) with the bogie turned
round (:func:`turned_round`: with a table per axle, the trailing wheels now lead); every result
carries ``track_distance``, the distance in the track's own frame, so go and back overlay.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import xarray as xr

from ..config import RunConfig, simulate_options
from ..simulation.run import simulate
from ..simulation.track import Curve, Irregularities, Straight, Track
from ..vehicles.registry import VEHICLE_MODELS
from ..vehicles.vehicle import Vehicle
from .stability import least_damping

__all__ = [
    "BOGIES",
    "DIRECTIONS",
    "bogie_vehicle",
    "reverse_track",
    "turned_round",
    "compare_bogies",
    "summarise",
    "straight_track_damping",
    "section_spans",
    "linkage_sweep",
]

#: Bogie variants by the paper's and the lecture's names: the vehicle model, its options and
#: the parameters it changes. The paper's three bogies are BW, BA (the original articulated
#: bogie) and BA-modified, which differ in one dimension of the wheel-alignment linkage
#: (:mod:`dynamics.vehicles.linkage`): 0.5 m steering arms, their rods anchored on the other
#: half-frame 0.25 m across the centre line, 0.9 m behind the joint in the original (each rod
#: runs through the joint, so the pairs keep the yaw of their half-frames, to first order)
#: and at the joint's station in the modified one (the pairs stay parallel, a first-order gain
#: of -1/2: stable on examples/tram_paper.toml's straights with its large wheels leading,
#: notebooks/independent_wheels section 5). BI is the lecture's.
_ORIGINAL_LINKAGE = {"steering_arm": 0.5, "rod_anchor_x": 0.9, "rod_anchor_offset": -0.5}
BOGIES = {
    "BW": ("bogie", {"independent_wheels": False}, {}),  # two rigid wheelsets
    "BI": ("bogie", {"independent_wheels": True}, {}),  # independent wheels, axle bridges, rigid frame
    "BA": ("articulated", {}, _ORIGINAL_LINKAGE),  # two half-frames with a yaw joint and a steering linkage
    "BA-modified": ("articulated", {}, {**_ORIGINAL_LINKAGE, "rod_anchor_x": 0.0}),
}
DIRECTIONS = ("go", "back")


def bogie_vehicle(config: RunConfig, name: str, **overrides) -> Vehicle:
    """The configuration's vehicle as the bogie variant ``name`` of :data:`BOGIES`.

    ``overrides``: vehicle parameters set on top of the configuration's and the variant's
    (``steering_gain=-0.5, steering_arm=0.0``: the linear linkage instead of the variant's rods).
    """
    if name not in BOGIES:
        raise ValueError(f"unknown bogie {name!r}; accepted: {', '.join(BOGIES)}")
    model, options, changes = BOGIES[name]
    kind = VEHICLE_MODELS[model].table_kind
    if kind not in config.tables:
        raise ValueError(f"{config.path}: no {kind.replace('_', '-')} table for {name}; list it in [comparison] bogies")
    parameters = dataclasses.replace(config.vehicle.parameters, **{**changes, **overrides})
    return Vehicle(parameters, model, config.tables[kind], car_body=config.vehicle.car_body, **options)


def turned_round(vehicle: Vehicle) -> Vehicle:
    """The vehicle running the other way: its wheelsets' tables in reverse order (the same vehicle with one table).

    The models are front/rear symmetric but for their wheels: the seed paper's tram bogie has
    300 mm wheels at the tram's end and 195 mm inner ones, so "back" runs small wheels first.
    """
    if not vehicle.axle_tables:
        return vehicle
    tables = vehicle.axle_tables[::-1]
    return dataclasses.replace(vehicle, table=tables[0], axle_tables=tables)


def reverse_track(track: Track) -> Track:
    """The track run the other way: sections reversed, curves mirrored, irregularities mirrored.

    Running backwards the vehicle's left is the track's right, so a left curve becomes a
    right one and the alignment and cross level change sign; distance ``s`` becomes
    ``L - s`` (``L`` the track's length).
    """
    sections = [
        dataclasses.replace(section, radius=-section.radius) if isinstance(section, Curve) else section
        for section in reversed(track.sections)
    ]
    irregularities = None
    if track.irregularities is not None:
        irr = track.irregularities
        inside = irr.distance <= track.length
        distance = track.length - irr.distance[inside][::-1]
        irregularities = Irregularities(distance, -irr.alignment[inside][::-1], -irr.cross_level[inside][::-1])
    return Track(sections, irregularities=irregularities, rail_distance=track.rail_distance)


def section_spans(track: Track) -> list[tuple[str, float, float]]:
    """``(label, start, end)`` of every section in track distance: ``ST1``, ``RC1`` (right curve), ``LC1`` ...

    A curve's span runs over its arc and transitions.
    """
    spans, start, counts = [], 0.0, {"ST": 0, "RC": 0, "LC": 0}
    for section in track.sections:
        kind = "ST" if isinstance(section, Straight) else ("LC" if section.radius > 0 else "RC")
        counts[kind] += 1
        spans.append((f"{kind}{counts[kind]}", start, start + section.total_length))
        start += section.total_length
    return spans


def _run_options(config: RunConfig) -> dict:
    """``simulate`` options of ``[run]``; without a duration, the time to cover the track less 1 s."""
    run = dict(config.run)
    speed = run.get("speed")
    if "duration" not in run and isinstance(speed, int | float) and speed > 0:
        run["duration"] = config.track.length / speed - 1.0
    return simulate_options(dataclasses.replace(config, run=run))


def compare_bogies(config: RunConfig, bogies=None, directions=None, progress: bool = False,
                   overrides: dict | None = None) -> dict:  # fmt: skip
    """Run the configuration's bogie as each variant in ``bogies``, both ways over its track.

    Parameters
    ----------
    config : RunConfig
        A bogie configuration (``[vehicle] model = "bogie"``); ``[run] duration`` defaults
        to the time to cover the track less 1 s.
    bogies : list of str, optional
        Keys of :data:`BOGIES`; default the configuration's ``[comparison] bogies``, or all.
    directions : list of str, optional
        ``"go"`` and/or ``"back"``; default ``[comparison] directions``, or both.
    progress : bool
        Progress bars of the runs.
    overrides : dict, optional
        Vehicle parameters set on every variant (:func:`bogie_vehicle`).

    Returns
    -------
    dict
        ``{(bogie, direction): result Dataset}`` with the coordinate ``track_distance`` [m].
    """
    if config.vehicle.wheelsets < 2:
        raise ValueError(f"{config.path}: the comparison needs [vehicle] model = 'bogie', not {config.vehicle.model!r}")
    bogies = list(config.comparison.get("bogies", BOGIES) if bogies is None else bogies)
    directions = list(config.comparison.get("directions", DIRECTIONS) if directions is None else directions)
    unknown = [name for name in bogies if name not in BOGIES]
    if unknown:
        raise ValueError(f"unknown bogie(s) {unknown}; accepted: {', '.join(BOGIES)}")
    bad = [d for d in directions if d not in DIRECTIONS]
    if bad:
        raise ValueError(f"unknown direction(s) {bad}; accepted: {', '.join(DIRECTIONS)}")
    options = _run_options(config)
    tracks = {"go": config.track, "back": reverse_track(config.track)}
    results = {}
    for name in bogies:
        vehicle = bogie_vehicle(config, name, **(overrides or {}))
        for direction in directions:
            running = vehicle if direction == "go" else turned_round(vehicle)
            result = simulate(running, tracks[direction], progress=progress, **options)
            distance = result["distance"].values
            along = distance if direction == "go" else config.track.length - distance
            attrs = {"units": "m", "long_name": "distance in the track's frame"}
            result = result.assign_coords(track_distance=("time", along, attrs))
            result.attrs.update(bogie=name, direction=direction)
            results[(name, direction)] = result
    return results


def summarise(results: dict, track: Track) -> xr.Dataset:
    """Per bogie, direction and track section: power, energy, flange contacts, lateral excursion.

    Returns
    -------
    xarray.Dataset
        Over ``(bogie, direction, section)``: ``mean_dissipated_power`` [W] (all wheels of the
        bogie), ``dissipated_energy`` [J], ``flange_contacts_per_km`` [km-1] (each wheel's
        flanging episodes in the section, one already running at its start included),
        ``flange_time_fraction`` [1] and ``lateral_rms`` [m] (leading wheelset); over
        ``(bogie, direction, section, wheelset, side)``, each wheel's ``mean_angle_of_attack``
        (its mean absolute yaw relative to the rails) [rad] and ``max_y_over_q_2m`` (the largest
        of its Y/Q averaged over 2 m) [1]. Sections as :func:`section_spans`, a row per section.
    """
    spans = section_spans(track)
    bogies = sorted({key[0] for key in results}, key=list(BOGIES).index)
    directions = [d for d in DIRECTIONS if any(key[1] == d for key in results)]
    names = ("mean_dissipated_power", "dissipated_energy", "flange_contacts_per_km", "flange_time_fraction",
             "lateral_rms")  # fmt: skip
    values = {name: np.full((len(bogies), len(directions), len(spans)), np.nan) for name in names}
    wheelsets = max(result.sizes["wheelset"] for result in results.values())
    per_wheel = ("mean_angle_of_attack", "max_y_over_q_2m")
    shape = (len(bogies), len(directions), len(spans), wheelsets, 2)
    wheel_values = {name: np.full(shape, np.nan) for name in per_wheel}
    for (bogie, direction), result in results.items():
        i, j = bogies.index(bogie), directions.index(direction)
        along = result["track_distance"].values
        time = result["time"].values
        power = result["dissipated_power"].sum(("wheelset", "side")).values
        flanging = result["flange_contact"].values > 0
        for k, (_, start, end) in enumerate(spans):
            inside = (along >= min(start, end)) & (along < max(start, end))
            if inside.sum() < 2:
                continue
            seconds = time[inside]
            values["mean_dissipated_power"][i, j, k] = power[inside].mean()
            values["dissipated_energy"][i, j, k] = np.trapezoid(power[inside], seconds)
            here = flanging[inside]
            onsets = np.count_nonzero(here[0]) + np.count_nonzero(here[1:] & ~here[:-1])
            covered = abs(along[inside][-1] - along[inside][0])
            values["flange_contacts_per_km"][i, j, k] = onsets / covered * 1e3 if covered > 0 else math.nan
            values["flange_time_fraction"][i, j, k] = flanging[inside].any(axis=(1, 2)).mean()
            lateral = result["lateral_displacement"].values[inside, 0]
            values["lateral_rms"][i, j, k] = np.sqrt(np.mean(lateral**2))
            attack = np.abs(result["angle_of_attack"].values[inside])
            wheel_values["mean_angle_of_attack"][i, j, k, : attack.shape[1]] = attack.mean(axis=0)
            quotient = np.abs(result["y_over_q_2m"].values[inside])
            finite = np.isfinite(quotient)
            largest = np.where(finite, quotient, -np.inf).max(axis=0)
            wheel_values["max_y_over_q_2m"][i, j, k, : quotient.shape[1]] = np.where(
                finite.any(axis=0), largest, np.nan
            )
    units = {"mean_dissipated_power": "W", "dissipated_energy": "J", "flange_contacts_per_km": "km-1",
             "flange_time_fraction": "1", "lateral_rms": "m", "mean_angle_of_attack": "rad",
             "max_y_over_q_2m": "1"}  # fmt: skip
    variables = {name: (("bogie", "direction", "section"), values[name], {"units": units[name]}) for name in names}
    for name in per_wheel:
        dims = ("bogie", "direction", "section", "wheelset", "side")
        variables[name] = (dims, wheel_values[name], {"units": units[name]})
    return xr.Dataset(
        variables,
        coords={
            "wheelset": np.arange(wheelsets),
            "side": ["left", "right"],
            "bogie": bogies,
            "direction": directions,
            "section": [label for label, _, _ in spans],
            "section_start": ("section", [start for _, start, _ in spans], {"units": "m"}),
            "section_end": ("section", [end for _, _, end in spans], {"units": "m"}),
        },
    )


def straight_track_damping(config: RunConfig, bogies) -> xr.DataArray:
    """Each bogie's least damping on straight track at the run's speed [s-1] (> 0: a motion grows), over ``bogie``.

    The largest real part of the eigenvalues of the model linearised about the centred state
    (:func:`dynamics.analyses.stability.least_damping`), with the configuration's creep law and
    friction.
    """
    speed = _run_options(config)["speed"]
    damping = [least_damping(bogie_vehicle(config, name), speed, creep=config.creep, friction=config.friction)
               for name in bogies]  # fmt: skip
    return xr.DataArray(
        damping,
        coords={"bogie": list(bogies)},
        dims="bogie",
        name="least_damping",
        attrs={"units": "s-1", "long_name": "least damping on straight track", "speed": speed},
    )


def linkage_sweep(config: RunConfig, parameter: str, values, progress: bool = False) -> xr.Dataset:
    """The articulated bogie's straight-track behaviour against one of its parameters.

    For each value of the vehicle parameter ``parameter`` (``rod_anchor_x``,
    ``articulation_stiffness``, ``steering_gain``: the linear linkage, without the rods of
    :data:`BOGIES`, ...): the least damping of the model linearised on straight
    track at the run's speed (the largest real part of its eigenvalues, zero modes left out:
    > 0 grows), and the run over the configuration's track (go direction) summarised over its
    straight sections: flange contacts per km and the time share flanging.

    Returns
    -------
    xarray.Dataset
        Over ``value``: ``least_damping`` [s-1], ``flange_contacts_per_km`` [km-1],
        ``flange_time_fraction`` [1], ``lateral_rms`` [m] (straight sections together).
    """
    values = np.asarray(values, dtype=float)
    base = bogie_vehicle(config, "BA").parameters  # (refused without a single-wheel table)
    if parameter not in {f.name for f in dataclasses.fields(base)}:
        raise ValueError(f"unknown vehicle parameter {parameter!r} to sweep")
    speed = _run_options(config)["speed"]
    straights = [label for label, _, _ in section_spans(config.track) if label.startswith("ST")]
    out = {name: np.full(values.size, np.nan) for name in ("least_damping", "flange_contacts_per_km",
                                                           "flange_time_fraction", "lateral_rms")}  # fmt: skip
    for n, value in enumerate(values):
        overrides = {parameter: float(value)}
        if parameter == "steering_gain":
            overrides["steering_arm"] = 0.0  # the gain steers the pairs where there are no rods
        vehicle = bogie_vehicle(config, "BA", **overrides)
        out["least_damping"][n] = least_damping(vehicle, speed, creep=config.creep, friction=config.friction)
        results = compare_bogies(config, bogies=["BA"], directions=["go"], progress=progress, overrides=overrides)
        summary = summarise(results, config.track).sel(bogie="BA", direction="go", section=straights)
        lengths = summary["section_end"] - summary["section_start"]
        out["flange_contacts_per_km"][n] = float((summary["flange_contacts_per_km"] * lengths).sum() / lengths.sum())
        out["flange_time_fraction"][n] = float((summary["flange_time_fraction"] * lengths).sum() / lengths.sum())
        out["lateral_rms"][n] = float(np.sqrt((summary["lateral_rms"] ** 2 * lengths).sum() / lengths.sum()))
    units = {"least_damping": "s-1", "flange_contacts_per_km": "km-1", "flange_time_fraction": "1",
             "lateral_rms": "m"}  # fmt: skip
    return xr.Dataset(
        {name: ("value", out[name], {"units": units[name]}) for name in out},
        coords={"value": ("value", values, {"long_name": parameter})},
        attrs={"parameter": parameter, "speed": speed},
    )
