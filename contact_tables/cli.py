"""``wheelrail build | batch | fleet-summary | inspect | jumps | conicity | creep-table``: the offline stage's commands.

Mounted by :mod:`dynamics.cli`. Grids on the command line are in mm and mrad (the flags say
so); a TOML spec (``--spec``) mirrors :class:`~contact_tables.Assembly`, the grid and
:class:`~contact_tables.ScanSpec` in SI units::

    [assembly]
    wheel = "S1002"            # registry name or a profile file (beside the spec), options after a colon
    rail = "60E1"
    inclination = 0.025        # or "as-given"
    gauge = 1.435
    nominal_radius = 0.46

    [grid]                     # metres and radians
    y = {min = -0.012, max = 0.012, step = 1e-4}
    psi = {min = -0.03, max = 0.03, step = 0.0025}
    phi = {min = -0.02, max = 0.02, step = 0.005}   # single wheel (--single-wheel) only

    [scan]
    candidates = 3
    prominence = 5e-6
"""

from __future__ import annotations

import argparse
import shutil
import sys
import time
import tomllib
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from profiles_db.io import atomic_output, check_output, prepare_output_folder

from .errors import AssemblyError, ContactSearchError, GridError, TableSchemaError

if TYPE_CHECKING:  # the commands import what they use when they run: the CLI starts without numba or xarray
    from .assembly import Assembly
    from .build import ScanSpec

__all__ = ["register", "run", "add_cluster_options"]

_PROFILE_KEYS = ("wheel", "rail", "wheel_left", "wheel_right", "rail_left", "rail_right")


def _fraction(text: str) -> float | str:
    if text == "as-given":
        return text
    try:
        return float(Fraction(text))
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"{text!r} is not a number, a fraction like 1/40, or as-given") from None


def parse_range(text: str, scale: float, label: str) -> np.ndarray:
    """The grid of a ``MIN:MAX:STEP`` option ``--label`` (inclusive), times ``scale`` (to SI units)."""
    try:
        low, high, step = (float(part) for part in text.split(":"))
    except ValueError:
        raise GridError(f"--{label} {text!r}: expected MIN:MAX:STEP, e.g. -12:12:0.1") from None
    if step <= 0 or high < low:
        raise GridError(f"--{label} {text!r}: STEP must be positive and MAX >= MIN")
    count = int(round((high - low) / step)) + 1
    return np.round((low + step * np.arange(count)) * scale, 12)


def _grid_from_table(entry, name: str) -> np.ndarray:
    if isinstance(entry, dict):
        missing = {"min", "max", "step"} - set(entry)
        if missing:
            raise GridError(
                f"[grid] {name} lacks {sorted(missing)}; give {{min = ..., max = ..., step = ...}} in SI units"
            )
        count = int(round((entry["max"] - entry["min"]) / entry["step"])) + 1
        return np.round(entry["min"] + entry["step"] * np.arange(count), 12)
    return np.asarray(entry, dtype=float)


def _axis(option: str | None, grid: dict, name: str, default: np.ndarray) -> np.ndarray:
    """A grid axis from its command-line option (mm or mrad), else the spec's ``[grid]``, else the default."""
    if option:
        return parse_range(option, 1e-3, name)
    return _grid_from_table(grid[name], name) if name in grid else default


def _assembly_and_grid(args: argparse.Namespace) -> tuple[Assembly, np.ndarray, np.ndarray, np.ndarray, ScanSpec]:
    """The assembly, the y, psi and (single wheel) phi grids and the scan settings of a command."""
    from profiles_db import resolve

    from .assembly import Assembly
    from .build import DEFAULT_PSI, DEFAULT_Y, ScanSpec
    from .single_wheel import DEFAULT_PHI

    spec_data = tomllib.loads(Path(args.spec).read_text()) if args.spec else {}
    fields = dict(spec_data.get("assembly", {}))
    for key in _PROFILE_KEYS:
        value = getattr(args, key, None)
        if value is not None:
            fields[key] = value
    if args.inclination is not None:
        fields["inclination"] = args.inclination
    if args.no_roll:
        fields["solve_roll"] = False
    base = Path(args.spec).parent if args.spec else None  # a spec's relative files are beside it
    for key in _PROFILE_KEYS:
        if isinstance(fields.get(key), str):
            in_spec = args.spec and getattr(args, key, None) is None
            fields[key] = resolve(fields[key], base=base if in_spec else None)
    grid = spec_data.get("grid", {})
    y = _axis(args.y, grid, "y", DEFAULT_Y)
    psi = _axis(args.psi, grid, "psi", DEFAULT_PSI)
    phi = _axis(getattr(args, "phi", None), grid, "phi", DEFAULT_PHI)
    scan = dict(spec_data.get("scan", {}))
    if args.candidates is not None:
        scan["candidates"] = args.candidates
    if getattr(args, "smooth", None) is not None:
        scan["geometry_wavelength"] = args.smooth * 1e-3
    return Assembly(**fields), y, psi, phi, ScanSpec(**scan)


def _add_assembly_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("assembly (profiles: registry NAME[:key=value,...] or a file)")
    for key in _PROFILE_KEYS:
        group.add_argument(f"--{key.replace('_', '-')}", dest=key, metavar="PROFILE")
    group.add_argument("--inclination", type=_fraction, help="rail inclination, e.g. 1/40, 1/20, 0 or as-given")
    group.add_argument("--no-roll", action="store_true", help="translate without rolling (EN 15302 reference mode)")
    group.add_argument("--spec", type=Path, help="TOML spec: [assembly], [grid], [scan] in SI units")


def add_cluster_options(parser: argparse.ArgumentParser) -> None:
    """``--scheduler ADDRESS | --workers N``: where a command's dask tasks run."""
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="a dask scheduler (tcp://host:8786); default local")
    where.add_argument("--workers", type=int, help="local worker processes (default: one per core)")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the contact-table commands (build, batch, fleet-summary, inspect, jumps, conicity, creep-table)."""
    build = subparsers.add_parser("build", help="build a contact table (NetCDF)")
    _add_assembly_options(build)
    build.add_argument("--y", help="lateral displacements MIN:MAX:STEP in mm (default -12:12:0.1)")
    build.add_argument("--psi", help="yaw angles MIN:MAX:STEP in mrad (default -30:30:2.5)")
    build.add_argument("--candidates", type=int, help="candidate slots per side (1-3)")
    build.add_argument(
        "--single-wheel",
        action="store_true",
        help="one wheel on its rail over (y, psi, phi), for independent wheels (table_kind single_wheel)",
    )
    build.add_argument("--phi", help="single wheel: roll angles MIN:MAX:STEP in mrad (default -20:20:5)")
    build.add_argument("--side", choices=("left", "right"), default="left",
                       help="single wheel: which wheel of the assembly")  # fmt: skip
    build.add_argument(
        "--smooth",
        type=float,
        metavar="MM",
        help="noise filter of the geometry, wavelength in mm (1-2 for measured profiles)",
    )
    build.add_argument("--no-progress", action="store_true", help="no progress bar")
    build.add_argument("-o", "--output", type=Path, required=True, help="NetCDF file to write (atomically)")
    build.set_defaults(handler=_build, runner=run)

    batch = subparsers.add_parser("batch", help="build the tables of many wheel/rail pairs on dask (CSV of pairs)")
    batch.add_argument("pairs", type=Path, help="CSV: id, wheel, rail (or per side), assembly overrides in SI")
    batch.add_argument("-o", "--output", type=Path, required=True, help="folder for ROW.nc, summary.csv, summary.nc")
    add_cluster_options(batch)
    batch.add_argument("--y", help="lateral displacements MIN:MAX:STEP in mm (default -12:12:0.1)")
    batch.add_argument("--psi", help="yaw angles MIN:MAX:STEP in mrad (default -30:30:2.5)")
    batch.add_argument("--smooth", type=float, metavar="MM", help="noise filter of the geometry (measured profiles)")
    batch.add_argument("--no-progress", action="store_true", help="no progress bar")
    batch.set_defaults(handler=_batch, runner=run)

    fleet = subparsers.add_parser("fleet-summary", help="headline numbers of every table in a folder, and their spread")
    fleet.add_argument("folder", type=Path, help="a folder of contact tables (e.g. a batch's output)")
    fleet.add_argument("-o", "--output", type=Path, help="write the summary as NetCDF (atomically)")
    fleet.add_argument("--plot", type=Path, metavar="PNG", help="histogram of the equivalent conicity")
    fleet.add_argument("--limit", type=float, default=0.3, help="list the tables above this conicity at 3 mm")
    fleet.set_defaults(handler=_fleet_summary, runner=run)

    inspect = subparsers.add_parser("inspect", help="summarise a contact table; exit 1 if it has holes")
    inspect.add_argument("table", type=Path)
    inspect.add_argument("--plot", type=Path, metavar="PNG", help="also plot delta r, contact angles, positions and "
                         "semi-axes against y (wheelset tables)")  # fmt: skip
    inspect.add_argument("--psi", type=float, help="yaw angle of the plot [mrad] (default 0)")
    inspect.set_defaults(handler=_inspect, runner=run)

    jumps = subparsers.add_parser("jumps", help="list the contact jumps of a table")
    jumps.add_argument("table", type=Path)
    jumps.add_argument("--psi", type=float, help="only this yaw angle [mrad]")
    jumps.add_argument("--phi", type=float, help="single-wheel table: only this roll angle [mrad]")
    jumps.set_defaults(handler=_jumps, runner=run)

    conicity = subparsers.add_parser("conicity", help="equivalent conicity (EN 15302) of a table or a profile pair")
    conicity.add_argument("table", type=Path, nargs="?", help="a contact table; or give the profiles")
    _add_assembly_options(conicity)
    conicity.add_argument("--amplitude", type=float, nargs="+", default=[2.0, 3.0, 4.0], help="amplitudes [mm]")
    conicity.add_argument("--method", choices=("A", "B", "C"), default="A", help="EN 15302 method (default A)")
    conicity.set_defaults(handler=_conicity, runner=run, y=None, psi=None, candidates=None)

    creep = subparsers.add_parser("creep-table", help="tabulate Kalker's exact creep forces on dask (NetCDF)",
                                  description="Kalker's exact creep forces over normalised creepages "
                                  "(contact_tables.creep_table); --workers 0 solves in this process.")  # fmt: skip
    creep.add_argument("-o", "--output", type=Path, required=True, help="NetCDF file to write (atomically)")
    creep.add_argument("--ratios", type=float, nargs="+", metavar="A/B",
                       help="ellipse ratios a/b (default 17 log-spaced over 0.1-10)")  # fmt: skip
    creep.add_argument("--nodes", type=int, default=17, help="nodes of the creepage's size over t = 0..2 (default 17)")
    creep.add_argument("--angle-step", type=float, default=10.0, metavar="DEG",
                       help="step of the creepage's direction and the spin's share (default 10 degrees)")  # fmt: skip
    creep.add_argument("--elements", type=int, default=20, help="elements across the ellipse (default 20)")
    creep.add_argument("--poisson", type=float, default=0.28, help="Poisson's ratio of both bodies (default 0.28)")
    add_cluster_options(creep)
    creep.add_argument("--no-progress", action="store_true", help="no progress bar")
    creep.set_defaults(handler=_creep_table, runner=run)


def _build(args: argparse.Namespace) -> int:
    from .build import build_table
    from .io import write_table
    from .single_wheel import build_single_wheel_table

    check_output(args.output)
    assembly, y, psi, phi, spec = _assembly_and_grid(args)
    if args.single_wheel:
        table = build_single_wheel_table(
            assembly, y, psi, phi, side=args.side, candidates=spec.candidates, spec=spec, progress=not args.no_progress
        )
        poses = f"{y.size} x {psi.size} x {phi.size}"
    else:
        if args.phi:
            raise GridError("--phi is a single-wheel grid; add --single-wheel (a wheelset's roll is solved)")
        table = build_table(assembly, y, psi, candidates=spec.candidates, spec=spec, progress=not args.no_progress)
        poses = f"{y.size} x {psi.size}"
    table.attrs["history"] += f"; {getattr(args, 'command_line', 'wheelrail build')}"
    write_table(table, args.output)
    print(f"wrote {args.output}: {poses} poses in {table.attrs['build_seconds']:.2f} s")
    _print_warnings(table)
    return 0


def _creep_table(args: argparse.Namespace) -> int:
    from .creep_table import DEFAULT_RATIOS, build_creep_table, write_creep_table

    check_output(args.output)
    if args.nodes < 2 or args.elements < 2:
        raise ValueError(f"--nodes and --elements must be at least 2 (got {args.nodes}, {args.elements})")
    steps = 90.0 / args.angle_step
    if not (args.angle_step > 0 and abs(steps - round(steps)) < 1e-9):
        raise ValueError(f"--angle-step must divide 90 degrees (got {args.angle_step})")
    ratios = np.sort(args.ratios) if args.ratios else DEFAULT_RATIOS
    nodes = np.linspace(0.0, 2.0, args.nodes)
    angles = np.linspace(0.0, 0.5 * np.pi, round(steps) + 1)
    spin_angles = np.linspace(-0.5 * np.pi, 0.5 * np.pi, 2 * round(steps) + 1)
    parts = args.output.with_name(args.output.name + ".parts")  # each ratio kept as it is solved
    if kept := len(list(parts.glob("ratio-*.npy"))):
        print(f"{kept} kept ratio files in {parts}: those of these settings are read, not solved again")
    try:
        table = build_creep_table(ratios, nodes, angles, spin_angles, args.poisson, args.elements,
                                  workers=args.workers, scheduler=args.scheduler, parts=parts,
                                  progress=not args.no_progress)  # fmt: skip
    except KeyboardInterrupt:
        kept = len(list(parts.glob("ratio-*.npy")))
        print(f"wheelrail creep-table: {kept} ratio files kept in {parts}; the same command continues from there",
              file=sys.stderr)  # fmt: skip
        raise
    write_creep_table(table, args.output)
    shutil.rmtree(parts, ignore_errors=True)
    cases = ratios.size * nodes.size * angles.size * spin_angles.size
    print(f"wrote {args.output}: {cases} cases in {table.attrs['build_seconds']:.1f} s")
    return 0


def _batch(args: argparse.Namespace) -> int:
    from .batch import build_many, read_pairs
    from .build import DEFAULT_PSI, DEFAULT_Y, ScanSpec

    prepare_output_folder(args.output)
    rows = read_pairs(args.pairs)
    spec = ScanSpec(geometry_wavelength=args.smooth * 1e-3) if args.smooth is not None else ScanSpec()
    y, psi = _axis(args.y, {}, "y", DEFAULT_Y), _axis(args.psi, {}, "psi", DEFAULT_PSI)
    started = time.perf_counter()
    summary = build_many(rows, args.output, scheduler=args.scheduler, workers=args.workers, y=y, psi=psi, spec=spec,
                         progress=not args.no_progress)  # fmt: skip
    status = summary["status"].values
    counts = {name: int(np.count_nonzero(status == name)) for name in ("built", "skipped", "failed")}
    print(f"{len(rows)} rows in {time.perf_counter() - started:.1f} s: {counts['built']} built, {counts['skipped']} "
          f"skipped, {counts['failed']} failed; summary in {args.output / 'summary.csv'}")  # fmt: skip
    for n in np.flatnonzero(status == "failed"):
        print(f"failed {summary['id'].values[n]}: {summary['message'].values[n]}", file=sys.stderr)
    warned = [n for n in np.flatnonzero(status == "built") if summary["message"].values[n]]
    if warned:
        print(f"{len(warned)} built tables have warnings (the message column of summary.csv), e.g. "
              f"{summary['id'].values[warned[0]]}: {summary['message'].values[warned[0]]}")  # fmt: skip
    return 1 if counts["failed"] else 0


def _fleet_summary(args: argparse.Namespace) -> int:
    from .fleet import fleet_summary

    for path, option in ((args.output, "--output"), (args.plot, "--plot")):
        if path:
            check_output(path, option)
    summary = fleet_summary(args.folder)
    count = summary.sizes["table"]
    if count == 0:
        raise FileNotFoundError(f"{args.folder}: no wheelset contact tables (*.nc) here")
    print(f"{count} tables in {args.folder}")
    for name, unit, scale in (("equivalent_conicity_2mm", "", 1.0), ("equivalent_conicity_3mm", "", 1.0),
                              ("equivalent_conicity_4mm", "", 1.0), ("max_contact_angle", " rad", 1.0),
                              ("flangeway_clearance", " mm", 1e3)):  # fmt: skip
        values = summary[name].values * scale
        finite = values[np.isfinite(values)]
        if finite.size:
            low, median, p95, high = np.percentile(finite, [0, 50, 95, 100])
            print(f"{name:<24} min {low:.4f}  median {median:.4f}  95 % {p95:.4f}  max {high:.4f}{unit}"
                  f"  ({values.size - finite.size} without a value)")  # fmt: skip
    above = np.flatnonzero(summary["equivalent_conicity_3mm"].values > args.limit)
    print(f"{above.size} tables above a conicity of {args.limit:g} at 3 mm" + (":" if above.size else ""))
    for n in above[:20]:
        print(f"  {summary['equivalent_conicity_3mm'].values[n]:.4f}  {summary['path'].values[n]}")
    if above.size > 20:
        print(f"  ... and {above.size - 20} more")
    if args.output:
        with atomic_output(args.output) as temporary:
            summary.to_netcdf(temporary, engine="netcdf4")
        print(f"wrote {args.output}")
    if args.plot:
        from .plots import conicity_histogram

        conicity_histogram(summary, args.plot, args.limit)
        print(f"wrote {args.plot}")
    return 0


def _format_jump(column, label: str, k: int) -> str:
    """One jump of a column (the jump variables at one psi and side, or psi and phi)."""

    def value(name: str) -> float:
        return float(column[name].values[k])

    return (
        f"{label}  y {value('jump_y') * 1e3:8.4f} mm  "
        f"wheel {value('jump_s_wheel_before') * 1e3:7.2f} -> {value('jump_s_wheel_after') * 1e3:7.2f} mm  "
        f"rail {value('jump_s_rail_before') * 1e3:7.2f} -> {value('jump_s_rail_after') * 1e3:7.2f} mm  "
        f"delta {value('jump_contact_angle_before'):.3f} -> {value('jump_contact_angle_after'):.3f} rad"
    )


def _jump_lines(table, psi_mrad: float | None = None, phi_mrad: float | None = None) -> list[str]:
    """The table's jumps, a line each (a single-wheel table's per roll angle, optionally one)."""
    from .assembly import SIDES

    single = table.attrs["table_kind"] == "single_wheel"
    lines = []
    for k_psi, psi in enumerate(table["psi"].values):
        if psi_mrad is not None and abs(psi * 1e3 - psi_mrad) > 1e-9:
            continue
        at_psi = table.isel(psi=k_psi)
        if single:
            columns = [
                (f"phi {phi * 1e3:6.2f} mrad", at_psi.isel(phi=k))
                for k, phi in enumerate(table["phi"].values)
                if phi_mrad is None or abs(phi * 1e3 - phi_mrad) < 1e-9
            ]
        else:
            columns = [(f"{side:<5}", at_psi.sel(side=side)) for side in SIDES]
        for name, column in columns:
            label = f"{name} psi {psi * 1e3:7.2f} mrad"
            for k in np.flatnonzero(np.isfinite(column["jump_y"].values)):
                lines.append(_format_jump(column, label, int(k)))
    return lines


def _inspect_single_wheel(path: Path, table) -> int:
    from .diagnostics import table_holes

    attrs = table.attrs
    y, psi, phi = (table[name].values for name in ("y", "psi", "phi"))
    print(f"table       {path}  ({attrs['title']}, schema {attrs['schema_version']})")
    print(
        f"grid        y {y[0] * 1e3:.2f} .. {y[-1] * 1e3:.2f} mm ({y.size}), psi {psi[0] * 1e3:.2f} .. "
        f"{psi[-1] * 1e3:.2f} mrad ({psi.size}), phi {phi[0] * 1e3:.2f} .. {phi[-1] * 1e3:.2f} mrad ({phi.size}), "
        f"{table['candidate'].size} candidates"
    )
    for kind in ("wheel", "rail"):
        key = f"{kind}_profile"
        print(f"{kind:<11} {attrs[key]}  sha256 {attrs[key + '_sha256'][:16]}...")
    print(f"wheel       the {attrs['wheel_side']} wheel, centre at track y {attrs['wheel_centre_y'] * 1e3:.1f} mm")
    print(f"contact     max contact angle {attrs['max_contact_angle']:.3f} rad")
    print("jumps at psi = 0, phi = 0:")
    zero_psi, zero_phi = psi[int(np.argmin(np.abs(psi)))], phi[int(np.argmin(np.abs(phi)))]
    for line in _jump_lines(table, zero_psi * 1e3, zero_phi * 1e3) or ["  none"]:
        print("  " + line)
    _print_warnings(table)
    holes = table_holes(table)
    made = f"{attrs['created']} by wheelrail {attrs['software_version']}"
    print(f"made        {made} in {attrs.get('build_seconds', '?')} s")
    return 1 if holes else 0


#: A touching contact steeper than this is on the flange (as ``dynamics`` counts flange contact). [rad]
_FLANGE_ANGLE = 0.35


def _flanging_amplitudes(table, psi: float) -> list[int]:
    """Which of the 2, 3 and 4 mm headline amplitudes reach flange contact at ``psi`` [rad]."""
    from .schema import touching

    angle = touching(table.sel(psi=psi), "contact_angle").max("side")
    y = np.abs(table["y"].values)
    return [mm for mm in (2, 3, 4) if np.nanmax(angle.values[y <= mm * 1e-3], initial=0.0) > _FLANGE_ANGLE]


def _print_warnings(table) -> None:
    """Print the table's warnings (:func:`contact_tables.diagnostics.table_warnings`)."""
    from .diagnostics import table_warnings

    for line in table_warnings(table):
        print(f"warning     {line}")


def _inspect(args: argparse.Namespace) -> int:
    from .assembly import SIDES, BuiltAssembly
    from .diagnostics import table_holes
    from .io import open_table

    if args.psi is not None and not args.plot:
        raise ValueError(f"--psi {args.psi:g} chooses the yaw angle of the plot: give --plot PNG too")
    args.psi = 0.0 if args.psi is None else args.psi
    if args.plot:
        check_output(args.plot, "--plot")
    table = open_table(args.table)
    if table.attrs["table_kind"] == "single_wheel":
        if args.plot:
            raise ValueError(f"--plot draws wheelset tables; {args.table} is a single-wheel table (leave out --plot)")
        return _inspect_single_wheel(args.table, table)
    attrs = table.attrs
    y, psi = table["y"].values, table["psi"].values
    if args.plot and not np.any(np.isclose(psi, args.psi * 1e-3, rtol=0, atol=1e-9)):
        columns = ", ".join(f"{value * 1e3:g}" for value in psi)
        raise ValueError(f"--psi {args.psi:g}: {args.table} has no such column; its psi [mrad]: {columns}")
    print(f"table       {args.table}  ({attrs['title']}, schema {attrs['schema_version']})")
    print(
        f"grid        y {y[0] * 1e3:.2f} .. {y[-1] * 1e3:.2f} mm ({y.size}), "
        f"psi {psi[0] * 1e3:.2f} .. {psi[-1] * 1e3:.2f} mrad ({psi.size}), {table['candidate'].size} candidates"
    )
    for side in SIDES:
        for kind in ("wheel", "rail"):
            key = f"{kind}_profile_{side}"
            print(f"{kind + ' ' + side:<11} {attrs[key]}  sha256 {attrs[key + '_sha256'][:16]}...")
    assembly = BuiltAssembly.of(table)
    print(
        f"assembly    gauge {assembly.gauge * 1e3:.1f} mm at {assembly.gauge_height * 1e3:.0f} mm "
        f"({assembly.gauge_reference}), inclination {assembly.inclination}, flange back "
        f"{assembly.flange_back * 1e3:.1f} mm, radii {assembly.nominal_radius_left:.4f}/"
        f"{assembly.nominal_radius_right:.4f} m, roll {'solved' if assembly.solve_roll else 'fixed at 0'}"
    )
    print(
        "conicity    "
        + ", ".join(f"{mm} mm: {attrs[f'equivalent_conicity_{mm}mm']:.4f}" for mm in (2, 3, 4))
        + "  (EN 15302 method A, psi = 0)"
    )
    if "comment" in table["equivalent_conicity"].attrs:
        print(f"            {table['equivalent_conicity'].attrs['comment']}")
    flanging = _flanging_amplitudes(table, psi[int(np.argmin(np.abs(psi)))])
    if flanging:
        print(f"            at {', '.join(f'{mm}' for mm in flanging)} mm: flange contact within the amplitude "
              f"(a touching contact steeper than {np.degrees(_FLANGE_ANGLE):.0f} deg)")  # fmt: skip
    print(
        f"flangeway   {attrs['flangeway_clearance'] * 1e3:.2f} mm per side; max contact angle "
        f"{attrs['max_contact_angle']:.3f} rad"
    )
    print("jumps at psi = 0:")
    zero = int(np.argmin(np.abs(psi)))
    for line in _jump_lines(table, psi[zero] * 1e3) or ["  none"]:
        print("  " + line)
    _print_warnings(table)
    holes = table_holes(table)
    made = f"{attrs['created']} by wheelrail {attrs['software_version']}"
    print(f"made        {made} in {attrs.get('build_seconds', '?')} s")
    print(f"history     {attrs['history']}")
    if args.plot:
        _save_table_figure(table, args.psi * 1e-3, args.plot)
    return 1 if holes else 0


def _save_table_figure(table, psi: float, path: Path) -> None:
    """Write :func:`contact_tables.plots.table_figure` at ``psi`` [rad] to a PNG, atomically."""
    import matplotlib.pyplot as plt

    from .plots import table_figure

    figure = table_figure(table, psi)
    with atomic_output(path) as temporary:
        figure.savefig(temporary, dpi=120, format="png")
    plt.close(figure)
    print(f"wrote {path}")


def _jumps(args: argparse.Namespace) -> int:
    from .io import open_table

    table = open_table(args.table)
    lines = _jump_lines(table, args.psi, args.phi)
    print("\n".join(lines) if lines else "no jumps")
    return 0


def _conicity(args: argparse.Namespace) -> int:
    from .build import build_table
    from .conicity import conicity_result
    from .io import open_table

    if args.table is not None:
        table = open_table(args.table)
        if table.attrs["table_kind"] != "wheelset":
            raise TableSchemaError(f"{args.table}: a single-wheel table; the conicity needs a wheelset table")
    else:
        args.psi = "0:0:1"
        assembly, y, psi, _, spec = _assembly_and_grid(args)
        table = build_table(assembly, y, psi, spec=spec, progress=False)
    result = conicity_result(table, np.array(args.amplitude) * 1e-3, method=args.method)
    for amplitude, value, reason in zip(args.amplitude, result.conicity, result.reason, strict=True):
        print(f"amplitude {amplitude:5.2f} mm   tan(gamma_e) = {value:.4f}" + (f"   ({reason})" if reason else ""))
    return 0


def run(args: argparse.Namespace) -> int:
    """Run a parsed contact-table command; errors become one-line messages, exit code 2."""
    from profiles_db import ProfileError, UnknownProfileError

    try:
        return args.handler(args)
    except (
        AssemblyError,
        GridError,
        TableSchemaError,
        ContactSearchError,
        ProfileError,
        UnknownProfileError,
        FileNotFoundError,
        tomllib.TOMLDecodeError,
        ValueError,
    ) as error:
        print(f"wheelrail {args.command}: error: {error}", file=sys.stderr)
        return 2
