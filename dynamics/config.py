"""Run configurations in TOML for ``wheelrail simulate`` and ``wheelrail critical-speed``.

The schema (every value in SI units; paths relative to the config file)::

    [vehicle]
    model = "bogie"              # "wheelset", "bogie" or "articulated" (on a single-wheel table)
    preset = "manchester-1"      # dynamics/data/vehicles/NAME.toml
    car_body = true              # bogie: half car body on the secondary suspension
    independent_wheels = false   # true: each wheel on its own bearing (IRW pair, BI bogie)
    [vehicle.parameters]         # optional overrides of any VehicleParameters field
    primary_longitudinal_stiffness = 31.391e6

    [contact]
    table = "s1002_60e1.nc"      # a contact table file (single_wheel_table = FILE for the
                                 # articulated bogie), or build them (cached):
    axle_tables = ["large.nc", "small.nc"]   # optional: a table per wheelset, leading first
                                 # (single_wheel_axle_tables: per wheel pair of "articulated")
    axle_radii = [0.30, 0.195]   # or: built from [contact.assembly] with these nominal radii
    creep = "polach"             # kalker_linear, shen_hedrick_elkins, polach, fastsim, fastsim:grid=20x30
    friction = 0.3
    [contact.assembly]           # as `wheelrail build --spec` ([assembly], [grid], [scan])
    wheel = "S1002"
    rail = "60E1"
    inclination = 0.025
    [contact.grid]
    psi = {min = -0.015, max = 0.015, step = 0.0025}

    [[track]]                    # sections in order; default: straight
    type = "straight"            # or "curve"
    length = 200.0
    [[track]]
    type = "curve"
    radius = 300.0               # + turns left
    length = 200.0
    cant = 0.1                   # outer rail's superelevation [m]
    transition = 50.0            # clothoid length at each end [m]

    [irregularities]
    file = "measured.csv"        # columns distance,alignment,cross_level [m]; or generate:
    seed = 1                     # (instead of file) from the rational spectrum
    alignment_psd = {amplitude = 2e-7, omega_c = 0.82, omega_r = 0.02}   # m2 rad/m, rad/m
                                 # or alignment_psd = "ore-b176-high" (the standard's constants)
    cross_level_psd = {amplitude = 1e-7, omega_c = 0.82, omega_r = 0.02}
    wavelengths = [3.0, 150.0]   # band [m]

    [run]                        # wheelrail simulate
    speed = 30.0
    duration = 10.0
    initial_lateral_displacement = 0.003
    output_step = 0.01
    stop_on = ["flange_climb"]   # end the run there; also "wheel_unloading" (all are reported)
    unloading_fraction = 0.1     # wheel unloading: load below this fraction of the static load ...
    unloading_time = 0.05        # ... for at least this long [s]
    integrator = "auto"          # "switching", "rosenbrock", "rk23" (tolerance = ...), or "rk4" (time_step = ... [s])

    [comparison]                 # wheelrail compare-bogies (dynamics.analyses.compare)
    bogies = ["BW", "BI", "BA"]  # wheelset, independent-wheel and articulated bogies (and "BA-modified")
    directions = ["go", "back"]

    [sweep]                      # wheelrail sweep (dynamics.sweep, on dask)
    analysis = "least_damping"   # "critical_speed" (ramp over the speeds' range) or "simulate"
    speeds = {min = 40.0, max = 100.0, step = 10.0}
    parameters = {primary_longitudinal_stiffness = [15e6, 31.391e6]}
    tables = {new = "s1002_60e1.nc", worn = "worn.nc"}   # optional
    duration = 10.0              # simulate: seconds per run
    ramp = {deceleration = 0.5}  # critical_speed: options of dynamics.critical_speed

    [critical_speed]             # wheelrail critical-speed
    start_speed = 80.0
    end_speed = 30.0
    deceleration = 0.5
    threshold = 0.0005
    linear_speeds = {min = 10.0, max = 120.0, step = 5.0}

A table built from ``[contact.assembly]`` is cached in ``$WHEELRAIL_CACHE`` (default
``~/.cache/wheelrail/tables``) under the hash of its assembly, grid and scan settings, the
table schema's version and the code that builds it (:func:`contact_tables.builder_fingerprint`:
changed code builds anew).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import contact_tables
from contact_tables.schema import SCHEMA_VERSION
from profiles_db import resolve

from .contact.table import ContactTable
from .creep import CREEP_LAWS, accepted_specs, creep_law
from .errors import ConfigError, TableMismatchError
from .simulation.run import ADAPTIVE_INTEGRATORS, INTEGRATORS, STOP_EVENTS, UNLOADING_FRACTION, UNLOADING_TIME
from .simulation.track import (
    ERRI_B176_ALIGNMENT,
    Curve,
    Irregularities,
    Straight,
    Track,
    erri_b176_alignment_psd,
    rational_psd,
)
from .vehicles.registry import VEHICLE_MODELS
from .vehicles.vehicle import Vehicle, VehicleParameters, list_presets, load_preset

__all__ = ["RunConfig", "load_config", "table_cache_dir", "simulate_options", "critical_speed_options", "sweep_options"]

_SECTIONS = {
    "vehicle": {"model", "preset", "car_body", "independent_wheels", "parameters"},
    "contact": {
        "table",
        "single_wheel_table",
        "axle_tables",
        "single_wheel_axle_tables",
        "axle_radii",
        "creep",
        "friction",
        "assembly",
        "grid",
        "scan",
    },
    "track": None,  # a list of sections, checked on its own
    "irregularities": {"file", "seed", "alignment_psd", "cross_level_psd", "wavelengths"},
    "run": {
        "speed",
        "duration",
        "initial_lateral_displacement",
        "initial_yaw_angle",
        "output_step",
        "stop_on",
        "unloading_fraction",
        "unloading_time",
        "integrator",
        "time_step",
        "tolerance",
    },  # fmt: skip
    "comparison": {"bogies", "directions"},
    "sweep": {"speeds", "analysis", "parameters", "tables", "duration", "ramp"},
    "critical_speed": {
        "start_speed",
        "end_speed",
        "deceleration",
        "threshold",
        "settle_time",
        "disturbance",
        "linear_speeds",
    },  # fmt: skip
}
_TRACK_KEYS = {"straight": {"type", "length"}, "curve": {"type", "radius", "length", "cant", "transition"}}
_PROFILE_KEYS = ("wheel", "rail", "wheel_left", "wheel_right", "rail_left", "rail_right")


@dataclass(frozen=True)
class RunConfig:
    """A parsed configuration: what ``simulate`` and ``critical_speed`` need, and the raw tables."""

    path: Path
    vehicle: Vehicle
    track: Track
    creep: str
    friction: float
    run: dict = field(default_factory=dict)
    critical_speed: dict = field(default_factory=dict)
    comparison: dict = field(default_factory=dict)
    tables: dict = field(default_factory=dict)  # kind -> ContactTable, or a tuple of one per wheelset
    sweep: dict = field(default_factory=dict)


def table_cache_dir() -> Path:
    """Where built tables are cached (``$WHEELRAIL_CACHE`` or ``~/.cache/wheelrail/tables``)."""
    return Path(os.environ.get("WHEELRAIL_CACHE", Path.home() / ".cache" / "wheelrail" / "tables"))


_NAMED_ALIGNMENT_SPECTRA = {f"ore-b176-{level}": level for level in ERRI_B176_ALIGNMENT}
"""TOML names of the bundled alignment spectra (``[irregularities] alignment_psd``)."""


def _check_keys(section: str, data: dict, allowed: set[str]) -> None:
    unknown = set(data) - allowed
    if unknown:
        raise ConfigError(
            f"[{section}]: unknown key(s) {', '.join(sorted(unknown))}; accepted: {', '.join(sorted(allowed))}"
        )


def _number(section: str, data: dict, key: str, default=None, positive: bool = False) -> float:
    if key not in data:
        if default is None:
            raise ConfigError(f"[{section}] {key} is required (a number in SI units)")
        return default
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise ConfigError(f"[{section}] {key} = {value!r}: expected a number in SI units")
    if positive and not value > 0:
        raise ConfigError(f"[{section}] {key} = {value!r}: must be > 0")
    return float(value)


def _grid(entry, name: str) -> np.ndarray:
    if isinstance(entry, dict):
        missing = {"min", "max", "step"} - set(entry)
        if missing:
            raise ConfigError(f"{name} lacks {sorted(missing)}; give {{min = ..., max = ..., step = ...}}")
        count = int(round((entry["max"] - entry["min"]) / entry["step"])) + 1
        return np.round(entry["min"] + entry["step"] * np.arange(count), 12)
    return np.asarray(entry, dtype=float)


def _axle_tables(contact: dict, base: Path, kind: str) -> tuple[ContactTable, ...]:
    """``[contact] axle_tables`` (or ``single_wheel_axle_tables``): the files opened, each checked for ``kind``."""
    key_name = "axle_tables" if kind == "wheelset" else "single_wheel_axle_tables"
    files = contact[key_name]
    if not isinstance(files, list) or not files or not all(isinstance(file, str) for file in files):
        raise ConfigError(
            f"[contact] {key_name} = {files!r}: give a list of table files, one per wheelset, leading first"
        )
    return tuple(_open_table(base, file, kind, f"[contact] {key_name}: {file!r}") for file in files)


def _open_table(base: Path, file: str, kind: str, named: str) -> ContactTable:
    """The table in ``file`` (relative to ``base``), checked to be of ``kind``; ``named``: its key, for errors."""
    path = (base / file).expanduser()
    if not path.exists():
        raise ConfigError(f"{named}: no such file ({path})")
    table = ContactTable.open(path)
    if (kind == "single_wheel") != table.single_wheel:
        raise ConfigError(f"{named} is not a {kind.replace('_', '-')} table")
    return table


def _axle_radii(contact: dict) -> list[float]:
    """``[contact] axle_radii``: positive nominal radii [m], one per wheelset, for tables built from the assembly."""
    radii = contact["axle_radii"]
    if "assembly" not in contact:
        raise ConfigError("[contact] axle_radii builds a table per axle from [contact.assembly]: give the assembly")
    if (
        not isinstance(radii, list) or not radii
        or not all(isinstance(r, int | float) and not isinstance(r, bool) and 0.05 <= r <= 1.0 for r in radii)
    ):  # fmt: skip
        raise ConfigError(f"[contact] axle_radii = {radii!r}: give a list of nominal radii in metres, 0.05 to 1, "
                          "one per wheelset, leading first")  # fmt: skip
    return [float(r) for r in radii]


def _table(contact: dict, base: Path, progress: bool, kind: str = "wheelset") -> ContactTable:
    """The configuration's contact table of ``kind``: its file, or built (and cached) from the assembly.

    A single-wheel table (``kind = "single_wheel"``, for the articulated bogie) comes from
    ``[contact] single_wheel_table = FILE`` or from the same assembly and grid, at roll 0.
    """
    key_name = "table" if kind == "wheelset" else "single_wheel_table"
    if key_name in contact:
        if "assembly" in contact:
            raise ConfigError(f"[contact]: give either {key_name} = FILE or [contact.assembly], not both")
        return _open_table(base, contact[key_name], kind, f"[contact] {key_name} = {contact[key_name]!r}")
    if "assembly" not in contact:
        raise ConfigError(f"[contact]: give {key_name} = FILE (a contact table) or a [contact.assembly] to build one")
    fields = dict(contact["assembly"])
    for key in _PROFILE_KEYS:
        if isinstance(fields.get(key), str):  # a file is taken from the config's folder
            fields[key] = resolve(fields[key], base=base)
    try:
        assembly = contact_tables.Assembly(**fields)
    except TypeError as error:
        raise ConfigError(f"[contact.assembly]: {error}") from None
    grid = contact.get("grid", {})
    y = _grid(grid["y"], "[contact.grid] y") if "y" in grid else contact_tables.DEFAULT_Y
    psi = _grid(grid["psi"], "[contact.grid] psi") if "psi" in grid else contact_tables.DEFAULT_PSI
    spec = contact_tables.ScanSpec(**contact.get("scan", {}))
    key = json.dumps(
        [kind, SCHEMA_VERSION, contact_tables.builder_fingerprint(), assembly.to_json(), y.tolist(), psi.tolist(),
         dataclasses.asdict(spec)], sort_keys=True,
    )  # fmt: skip
    cached = table_cache_dir() / f"{hashlib.sha256(key.encode()).hexdigest()[:24]}.nc"
    if not cached.exists():
        cached.parent.mkdir(parents=True, exist_ok=True)
        if kind == "wheelset":
            table = contact_tables.build_table(assembly, y, psi, candidates=spec.candidates, spec=spec,
                                               progress=progress)  # fmt: skip
        else:
            table = contact_tables.build_single_wheel_table(assembly, y, psi, [0.0], candidates=spec.candidates,
                                                            spec=spec, progress=progress)  # fmt: skip
        contact_tables.write_table(table, cached)
    return ContactTable.open(cached)


def _vehicle(data: dict, table: ContactTable | tuple[ContactTable, ...]) -> Vehicle:
    _check_keys("vehicle", data, _SECTIONS["vehicle"])
    model = data.get("model", "bogie")
    if model not in VEHICLE_MODELS:
        raise ConfigError(f"[vehicle] model = {model!r}; accepted: {', '.join(sorted(VEHICLE_MODELS))}")
    preset = data.get("preset", "manchester-1")
    if preset not in list_presets():
        raise ConfigError(f"[vehicle] preset = {preset!r}; accepted: {', '.join(list_presets())}")
    parameters = load_preset(preset)
    overrides = data.get("parameters", {})
    known = {f.name for f in dataclasses.fields(VehicleParameters)} - {"name", "source"}
    _check_keys("vehicle.parameters", overrides, known)
    try:
        parameters = dataclasses.replace(parameters, **overrides)
    except (TypeError, ValueError) as error:
        raise ConfigError(f"[vehicle.parameters]: {error}") from None
    options = {"car_body": bool(data.get("car_body", True))} if VEHICLE_MODELS[model].car_body else {}
    options["independent_wheels"] = bool(data.get("independent_wheels", False))
    try:
        return Vehicle(parameters, model, table, **options)
    except TableMismatchError as error:  # the tables are of the model's kind: one per axle that do not fit it
        raise ConfigError(f"[contact] axle tables of [vehicle] model = {model!r}: {error}") from None


def _track(sections: list, irregularities: dict, base: Path) -> Track:
    parsed = []
    for n, entry in enumerate(sections):
        kind = entry.get("type")
        if kind not in _TRACK_KEYS:
            raise ConfigError(f"[[track]] section {n + 1}: type = {kind!r}; accepted: straight, curve")
        _check_keys(f"[track] section {n + 1}", entry, _TRACK_KEYS[kind])
        values = {key: _number(f"[track] section {n + 1}", entry, key) for key in entry if key != "type"}
        try:
            parsed.append(Straight(**values) if kind == "straight" else Curve(**values))
        except (TypeError, ValueError) as error:
            raise ConfigError(f"[[track]] section {n + 1}: {error}") from None
    sections = parsed or [Straight(1000.0)]
    measured = None
    if irregularities:
        _check_keys("irregularities", irregularities, _SECTIONS["irregularities"])
        if "file" in irregularities:
            measured = Irregularities.from_csv(base / irregularities["file"])
        elif "alignment_psd" in irregularities:
            spectra = [_spectrum(key, irregularities.get(key)) for key in ("alignment_psd", "cross_level_psd")]
            length = sum(section.total_length for section in sections) + 50.0
            wavelengths = tuple(irregularities.get("wavelengths", (3.0, 150.0)))
            measured = Irregularities.from_psd(length, *spectra, seed=int(irregularities.get("seed", 0)),
                                               wavelengths=wavelengths)  # fmt: skip
        else:
            raise ConfigError("[irregularities]: give file = CSV, or alignment_psd = {amplitude, omega_c, omega_r} or "
                              f"one of {', '.join(_NAMED_ALIGNMENT_SPECTRA)}")  # fmt: skip
    return Track(sections, irregularities=measured)


def _spectrum(key: str, entry):
    """``[irregularities] key``: a named alignment spectrum or ``{amplitude, omega_c, omega_r}``."""
    if entry is None:
        return None
    named = _NAMED_ALIGNMENT_SPECTRA if key == "alignment_psd" else {}
    if not isinstance(entry, dict):
        if not isinstance(entry, str) or entry not in named:
            raise ConfigError(f"[irregularities] {key} = {entry!r}: give {{amplitude, omega_c, omega_r}}"
                              + (f" or one of {', '.join(named)}" if named else ""))  # fmt: skip
        return erri_b176_alignment_psd(named[entry])
    _check_keys(f"irregularities.{key}", entry, {"amplitude", "omega_c", "omega_r"})
    return rational_psd(**{name: _number(f"irregularities.{key}", entry, name) for name in entry})


def load_config(path: str | Path, progress: bool = True) -> RunConfig:
    """Read and check a run configuration (see the module docstring for the schema).

    Raises
    ------
    ConfigError
        Naming the section, the key and the accepted values.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such config file") from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML ({error})") from None
    unknown = set(data) - set(_SECTIONS)
    if unknown:
        raise ConfigError(f"{path}: unknown section(s) {', '.join(sorted(unknown))}; accepted: "
                          f"{', '.join(sorted(_SECTIONS))}")  # fmt: skip
    base = path.parent
    contact = data.get("contact", {})
    _check_keys("contact", contact, _SECTIONS["contact"])
    creep = contact.get("creep", "polach")
    if str(creep).partition(":")[0] not in CREEP_LAWS:
        raise ConfigError(f"[contact] creep = {creep!r}; accepted: {accepted_specs()}")
    try:
        creep_law(creep)
    except ValueError as error:  # a bad option
        raise ConfigError(f"[contact] {error}") from None
    friction = _number("contact", contact, "friction", 0.3, positive=True)
    comparison = data.get("comparison", {})
    _check_keys("comparison", comparison, _SECTIONS["comparison"])
    vehicle_data = data.get("vehicle", {})
    # An unknown model is refused by _vehicle, with the accepted names.
    kind = VEHICLE_MODELS.get(vehicle_data.get("model", "bogie"), VEHICLE_MODELS["bogie"]).table_kind
    kinds = {kind}
    for bogie in comparison.get("bogies", []):
        kinds.add("single_wheel" if bogie.startswith("BA") else "wheelset")  # the comparison's articulated bogies
    tables = {}
    for needed in sorted(kinds):
        per_axle = "axle_tables" if needed == "wheelset" else "single_wheel_axle_tables"
        if per_axle in contact:
            tables[needed] = _axle_tables(contact, base, needed)
        elif "axle_radii" in contact:
            tables[needed] = tuple(
                _table({**contact, "assembly": {**contact.get("assembly", {}), "nominal_radius": radius}}, base,
                       progress, needed)
                for radius in _axle_radii(contact)
            )  # fmt: skip
        else:
            tables[needed] = _table(contact, base, progress, needed)
    vehicle = _vehicle(vehicle_data, tables[kind])
    track = _track(data.get("track", []), data.get("irregularities", {}), base)
    run = data.get("run", {})
    if "stop_at_nadal" in run:
        raise ConfigError('[run] stop_at_nadal is now stop_on = ["flange_climb"] (Y/Q over 2 m above Nadal\'s limit)')
    _check_keys("run", run, _SECTIONS["run"])
    critical = data.get("critical_speed", {})
    _check_keys("critical_speed", critical, _SECTIONS["critical_speed"])
    sweep = data.get("sweep", {})
    _check_keys("sweep", sweep, _SECTIONS["sweep"])
    return RunConfig(path, vehicle, track, creep, friction, run, critical, comparison, tables, sweep)


def sweep_options(config: RunConfig) -> dict:
    """Keyword arguments of :func:`dynamics.sweep` from ``[sweep]`` (and ``[run]``'s initial state)."""
    section = config.sweep
    if "speeds" not in section:
        raise ConfigError("[sweep] speeds is required: a list or {min, max, step} in m/s")
    speeds = _grid(section["speeds"], "[sweep] speeds")
    parameters = {}
    for name, values in section.get("parameters", {}).items():
        parameters[name] = _grid(values, f"[sweep.parameters] {name}")
    tables = None
    if "tables" in section:
        tables = {}
        for label, file in section["tables"].items():
            path = (config.path.parent / file).expanduser()
            if not path.exists():
                raise ConfigError(f"[sweep.tables] {label} = {file!r}: no such file ({path})")
            tables[label] = ContactTable.open(path)
    return {
        "speeds": speeds,
        "parameters": parameters,
        "tables": tables,
        "analysis": section.get("analysis", "least_damping"),
        "duration": _number("sweep", section, "duration", 10.0, positive=True),
        "ramp": dict(section.get("ramp", {})),
        "initial": {"lateral_displacement": _number("run", config.run, "initial_lateral_displacement", 0.0)},
        "creep": config.creep,
        "friction": config.friction,
    }


def simulate_options(config: RunConfig) -> dict:
    """Keyword arguments of :func:`dynamics.simulate` from ``[run]``."""
    run = config.run
    initial = {
        "lateral_displacement": _number("run", run, "initial_lateral_displacement", 0.0),
        "yaw_angle": _number("run", run, "initial_yaw_angle", 0.0),
    }
    options = {
        "speed": _number("run", run, "speed", positive=True),
        "duration": _number("run", run, "duration", positive=True),
        "initial": initial,
        "creep": config.creep,
        "friction": config.friction,
        "output_step": _number("run", run, "output_step", 0.01, positive=True),
        "stop_on": _stop_on(run),
        "unloading_fraction": _number("run", run, "unloading_fraction", UNLOADING_FRACTION),
        "unloading_time": _number("run", run, "unloading_time", UNLOADING_TIME),
    }
    if "integrator" in run:
        if run["integrator"] not in INTEGRATORS:
            raise ConfigError(f"[run] integrator = {run['integrator']!r}; accepted: {', '.join(INTEGRATORS)}")
        options["integrator"] = run["integrator"]
    if "time_step" in run:
        options["dt"] = _number("run", run, "time_step", positive=True)
    if "tolerance" in run:
        options["tolerance"] = _number("run", run, "tolerance", positive=True)
    if options.get("integrator") in ADAPTIVE_INTEGRATORS and "dt" in options:
        raise ConfigError(
            f"[run]: time_step is the rk4 step; integrator = {options['integrator']!r} sizes its steps from tolerance"
        )
    return options


def _stop_on(run: dict) -> tuple[str, ...]:
    """``[run] stop_on``: the events that end a run (:data:`dynamics.simulation.run.STOP_EVENTS`)."""
    stop_on = run.get("stop_on", ["left_table"])
    if isinstance(stop_on, str):
        stop_on = [stop_on]
    unknown = [name for name in stop_on if name not in STOP_EVENTS]
    if not isinstance(stop_on, list) or unknown:
        raise ConfigError(f"[run] stop_on = {stop_on!r}: give a list of {', '.join(STOP_EVENTS)}")
    return tuple(stop_on)


def critical_speed_options(config: RunConfig) -> tuple[dict, np.ndarray | None]:
    """Keyword arguments of :func:`dynamics.critical_speed` from ``[critical_speed]``, and the linear speeds."""
    section = config.critical_speed
    options = {
        "start_speed": _number("critical_speed", section, "start_speed", positive=True),
        "end_speed": _number("critical_speed", section, "end_speed", positive=True),
        "deceleration": _number("critical_speed", section, "deceleration", 0.5, positive=True),
        "threshold": _number("critical_speed", section, "threshold", 0.5e-3, positive=True),
        "settle_time": _number("critical_speed", section, "settle_time", 5.0, positive=True),
        "disturbance": _number("critical_speed", section, "disturbance", 5e-3, positive=True),
        "creep": config.creep,
        "friction": config.friction,
    }
    speeds = _grid(section["linear_speeds"], "[critical_speed] linear_speeds") if "linear_speeds" in section else None
    return options, speeds
