"""The ``wheelrail`` command: one entry point, subcommands mounted from every package.

Run ``wheelrail --help`` for the list. ``profiles_db`` and ``contact_tables`` add their own
command groups; this module assembles them (the top layer of the one-way import order) and
adds the simulation commands ``simulate``, ``critical-speed``, ``quasi-static``,
``creep-curves``, ``compare-bogies`` and ``sweep`` (config schema: :mod:`dynamics.config`).
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path

from contact_tables import cli as tables_cli
from profiles_db import cli as profiles_cli

__all__ = ["main", "build_parser"]

#: Exit code of a command stopped by Ctrl-C (128 + SIGINT, as shells report it).
_INTERRUPTED = 130
#: How long a command's first use compiles, measured from an empty cache on the development
#: machine (2 cores): ``compile`` 185 s, a first ``build`` 67 s (then 4 s), a first ``simulate``
#: of examples/bogie_curve.toml 112 s, a first ``compare-bogies`` 134 s. ``wheelrail compile``
#: (run by ``make install``) does it ahead. The simulation commands not named take
#: ``simulate``'s estimate; the profile commands and those that read a table (``inspect``,
#: ``jumps``) compile nothing.
_COMPILE_ESTIMATE = {
    "build": "about 1 minute on 2 cores",
    "batch": "about 1 minute on 2 cores",
    "conicity": "about 1 minute on 2 cores",
    "simulate": "about 2 minutes on 2 cores",
    "compare-bogies": "2 to 3 minutes on 2 cores",
    "compile": "about 3 minutes on 2 cores",
}


def _notice(command: str):
    """Where a command's compile notice goes: standard error, above any progress bar."""
    from tqdm.auto import tqdm

    return lambda text: tqdm.write(f"wheelrail {command}: {text}", file=sys.stderr)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("wheelrail")
    except PackageNotFoundError:
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    """The ``wheelrail`` argument parser with every package's subcommands."""
    parser = argparse.ArgumentParser(
        prog="wheelrail",
        description="Wheel/rail profiles, contact tables and railway vehicle dynamics.",
    )
    parser.add_argument("--version", action="version", version=f"wheelrail {_version()}")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    profiles_cli.register(subparsers)
    tables_cli.register(subparsers)
    _register_simulation(subparsers)
    return parser


def _register_simulation(subparsers: argparse._SubParsersAction) -> None:
    simulate = subparsers.add_parser("simulate", help="simulate a vehicle on a track (config: TOML)")
    simulate.add_argument("config", type=Path, help="run configuration (schema: docs/simulation.md)")
    simulate.add_argument("-o", "--output", type=Path, required=True, help="NetCDF result to write (atomically)")
    simulate.add_argument("--plot", type=Path, metavar="PNG", help="also plot the time histories")
    simulate.add_argument("--no-progress", action="store_true", help="no progress bars")
    simulate.set_defaults(handler=_simulate, runner=_run_simulation)

    critical = subparsers.add_parser("critical-speed", help="linear and nonlinear critical speed (config: TOML)")
    critical.add_argument("config", type=Path, help="run configuration with a [critical_speed] section")
    critical.add_argument("-o", "--output", type=Path, help="NetCDF bifurcation diagram to write (atomically)")
    critical.add_argument("--plot", type=Path, metavar="PNG", help="also plot the bifurcation diagram")
    critical.add_argument("--no-progress", action="store_true", help="no progress bars")
    critical.set_defaults(handler=_critical_speed, runner=_run_simulation)

    quasi = subparsers.add_parser(
        "quasi-static", help="a wheelset's contact forces and Y/Q against lateral displacement (config: TOML)"
    )
    quasi.add_argument("config", type=Path, help="run configuration (its vehicle, contact and [run] speed)")
    quasi.add_argument("--y", help="lateral displacements MIN:MAX:STEP in mm (default: the table's range, 0.02 mm)")
    quasi.add_argument("--yaw", type=float, default=0.0, help="yaw angle (angle of attack) in mrad (default 0)")
    quasi.add_argument("--speed", type=float, help="forward speed in m/s (default: the config's [run] speed, or 20)")
    quasi.add_argument("-o", "--output", type=Path, help="NetCDF of the results to write (atomically)")
    quasi.add_argument("--plot", type=Path, metavar="PNG", help="plot normal forces and Y/Q against y")
    quasi.add_argument("--no-progress", action="store_true", help="no progress bars")
    quasi.set_defaults(handler=_quasi_static, runner=_run_simulation)

    curves = subparsers.add_parser("creep-curves", help="every creep law's force against creepage (config: TOML)")
    curves.add_argument("config", type=Path, help="run configuration (its table's centred contact, wheel load, mu)")
    curves.add_argument("--laws", help="comma-separated creep law specs (default all), e.g. "
                        "polach,polach:ka=1,ks=0.4,a=0.4,b=0.6,fastsim:grid=20x30")  # fmt: skip
    curves.add_argument("-o", "--output", type=Path, help="NetCDF of the curves to write (atomically)")
    curves.add_argument("--plot", type=Path, metavar="PNG", help="plot the curves")
    curves.add_argument("--no-progress", action="store_true", help="no progress bars")
    curves.set_defaults(handler=_creep_curves, runner=_run_simulation)

    sweep = subparsers.add_parser("sweep", help="an analysis over speeds x tables x parameters on dask (config: TOML)")
    sweep.add_argument("config", type=Path, help="a run configuration with a [sweep] section")
    sweep.add_argument("-o", "--output", type=Path, required=True, help="NetCDF of the results (atomically)")
    tables_cli.add_cluster_options(sweep)
    sweep.add_argument("--no-progress", action="store_true", help="no progress bars")
    sweep.set_defaults(handler=_sweep, runner=_run_simulation)

    compare = subparsers.add_parser(
        "compare-bogies", help="the seed paper's comparison: wheelset and independent-wheel bogies (config: TOML)"
    )
    compare.add_argument("config", type=Path, help="a bogie run configuration with a [comparison] section")
    compare.add_argument("-o", "--output", type=Path, required=True, help="folder for the results and the plots")
    compare.add_argument(
        "--sweep",
        metavar="PARAMETER=V1,V2,...",
        help="also sweep one articulated-bogie parameter (e.g. steering_gain=-1,-0.5,0,0.5) over the straights",
    )
    compare.add_argument("--no-progress", action="store_true", help="no progress bars")
    compare.set_defaults(handler=_compare_bogies, runner=_run_simulation)

    warm = subparsers.add_parser(
        "compile", help="compile and cache the numerical kernels now, so that first runs start at once"
    )
    warm.set_defaults(handler=_compile, runner=_run_simulation)


def _compile(args: argparse.Namespace) -> int:
    from .warm_up import warm_up

    total = warm_up(lambda line: print(f"  {line}"))
    print(f"every kernel ready (compiled, or loaded from numba's cache) in {total:.0f} s")
    return 0


def _run_simulation(args: argparse.Namespace) -> int:
    """Run a simulation command (any config-driven one); bad input becomes a one-line message, exit code 2.

    The outputs are checked first: their folders exist and can be written (``compare-bogies``'
    folder is created).
    """
    from profiles_db import ProfileError, UnknownProfileError
    from profiles_db.io import check_output, prepare_output_folder

    from .errors import OutOfTableRangeError, TableMismatchError

    try:
        if args.command == "compare-bogies":
            prepare_output_folder(args.output)
        else:
            for option in ("output", "plot"):
                if getattr(args, option, None) is not None:
                    check_output(getattr(args, option), f"--{option}")
        return args.handler(args)
    except (ProfileError, UnknownProfileError, OutOfTableRangeError, TableMismatchError, FileNotFoundError,
            ValueError, KeyError) as error:  # fmt: skip
        print(f"wheelrail {args.command}: error: {error}", file=sys.stderr)
        return 2


def _write_outputs(args: argparse.Namespace, result, figure) -> None:
    """Write ``result`` to ``--output`` (NetCDF, atomically) and ``figure()`` to ``--plot``, where given."""
    from .simulation.run import write_result

    if args.output:
        write_result(result, args.output)
        print(f"wrote {args.output}")
    if args.plot:
        _save_figure(figure(), args.plot)


def _save_figure(figure, path: Path) -> None:
    import matplotlib.pyplot as plt

    from profiles_db.io import atomic_output

    with atomic_output(path) as temporary:
        figure.savefig(temporary, dpi=120, format=path.suffix.lstrip(".") or "png")
    plt.close(figure)
    print(f"wrote {path}")


def _simulate(args: argparse.Namespace) -> int:
    import numpy as np

    from . import plots
    from .config import load_config, simulate_options
    from .errors import RunInterrupted
    from .simulation.run import event_lines, simulate, write_result

    config = load_config(args.config, progress=not args.no_progress)
    try:
        result = simulate(
            config.vehicle, config.track, progress=False if args.no_progress else None, **simulate_options(config)
        )
    except RunInterrupted as interrupted:  # keep what was simulated
        result = interrupted.result
    result.attrs["history"] = f"{getattr(args, 'command_line', 'wheelrail simulate')} ({args.config})"
    write_result(result, args.output)
    ended = result.attrs["event"]
    print(f"wrote {args.output}: {result.sizes['time']} rows, {float(result['time'][-1]):.2f} s simulated"
          + (f", ended by {ended.replace('_', ' ')}" if ended != "none" else ""))  # fmt: skip
    lines = event_lines(result)
    print(f"events: {len(lines)}" if lines else "events: none")
    for line in lines:
        print(f"  {line}")
    for w in result["wheelset"].values:
        one = result.sel(wheelset=w)
        print(f"wheelset {w}: max |y| {float(np.abs(one['lateral_displacement']).max()) * 1e3:.2f} mm, "
              f"max Y/Q {float(one['y_over_q'].max()):.3f}, max |sum Y| "
              f"{float(np.abs(one['track_shift_force']).max()) / 1e3:.1f} kN, mean dissipated power "
              f"{float(one['dissipated_power'].sum('side').mean()) / 1e3:.2f} kW")  # fmt: skip
    if args.plot:
        _save_figure(plots.simulation_figure(result), args.plot)
    return _INTERRUPTED if ended == "interrupted" else 0


def _quasi_static(args: argparse.Namespace) -> int:
    import numpy as np

    from . import plots
    from .analyses.quasi_static import quasi_static
    from .config import load_config

    config = load_config(args.config, progress=not args.no_progress)
    table = config.vehicle.table
    if args.y is None:
        ys = np.arange(table.y[0], table.y[-1] + 1e-9, 2e-5)
    else:
        ys = tables_cli.parse_range(args.y, 1e-3, "y")
    speed = args.speed if args.speed is not None else float(config.run.get("speed", 20.0))
    result = quasi_static(config.vehicle, ys, args.yaw * 1e-3, speed=speed, creep=config.creep,
                          friction=config.friction)  # fmt: skip
    result.attrs["history"] = f"{getattr(args, 'command_line', 'wheelrail quasi-static')} ({args.config})"
    print(f"quasi-static contact of the first wheelset at yaw {args.yaw:g} mrad, {speed:g} m/s, "
          f"y from {ys[0] * 1e3:g} to {ys[-1] * 1e3:g} mm ({ys.size} poses)")  # fmt: skip
    for side, into_its_rail in (("left", args.yaw > 0), ("right", args.yaw < 0)):
        one = result.sel(side=side)
        ratio = one["y_over_q"].values
        if not np.isfinite(ratio).any():
            print(f"{side} wheel: carries no load in this range")
            continue
        peak = int(np.nanargmax(ratio))
        summary = f"{side} wheel: max Y/Q {ratio[peak]:.3f} at y = {ys[peak] * 1e3:.2f} mm; "
        flanging = np.flatnonzero(one["flange_contact"].values)
        if flanging.size == 0:
            print(summary + "no flange contact in this range")
            continue
        summary += (f"flange contact from y = {ys[flanging[0]] * 1e3:.2f} to {ys[flanging[-1]] * 1e3:.2f} mm, "
                    f"Nadal's limit {float(np.nanmax(one['nadal_limit'])):.3f}")  # fmt: skip
        if args.yaw != 0 and not into_its_rail:
            summary += (" (yawed away from its rail: the creep force pushes the flange down, so a Y/Q above the "
                        "limit is no climb)")  # fmt: skip
        print(summary)
    _write_outputs(args, result, lambda: plots.quasi_static_figure(result))
    return 0


def _creep_curves(args: argparse.Namespace) -> int:
    from . import plots
    from .analyses.creep_curves import DIRECTIONS, creep_curves
    from .config import load_config

    config = load_config(args.config, progress=not args.no_progress)
    laws = _law_specs(args.laws) if args.laws else None
    load = config.vehicle.kernel_parameters(config.friction).wheel_load
    speed = float(config.run.get("speed", 20.0))
    curves = creep_curves(config.vehicle.table, load, friction=config.friction, laws=laws, speed=speed)
    attrs = curves.attrs
    print(f"centred contact of {attrs['table']}: N = {load / 1e3:.1f} kN, mu = {config.friction:g}, "
          f"a = {attrs['semi_axis_a'] * 1e3:.2f} mm, b = {attrs['semi_axis_b'] * 1e3:.2f} mm; "
          "-F / (mu N) at 1 and 3 saturation creepages:")  # fmt: skip
    mu_n = config.friction * load
    for law in curves["law"].values:
        figures = []
        for direction, name in DIRECTIONS.items():
            at = curves[name].sel(law=law, direction=direction).interp(saturation=[1.0, 3.0])
            figures.append(f"{direction} {-float(at[0]) / mu_n:.3f} / {-float(at[1]) / mu_n:.3f}")
        print(f"  {law:20s} " + ", ".join(figures))
    _write_outputs(args, curves, lambda: plots.creep_curves_figure(curves))
    return 0


def _law_specs(text: str) -> list[str]:
    """Creep law specs from a comma-separated list, a spec's own comma-separated options kept with it."""
    from .creep import CREEP_LAWS

    specs: list[str] = []
    for part in text.split(","):
        if specs and ":" in specs[-1] and "=" in part and part.partition(":")[0] not in CREEP_LAWS:
            specs[-1] += "," + part  # another option of the spec before
        else:
            specs.append(part)
    return specs


def _critical_speed(args: argparse.Namespace) -> int:
    from . import plots
    from .analyses.stability import critical_speed, linear_stability
    from .config import critical_speed_options, load_config

    config = load_config(args.config, progress=not args.no_progress)
    options, speeds = critical_speed_options(config)
    stability = None
    if speeds is not None:
        stability = linear_stability(config.vehicle, speeds, creep=config.creep, friction=config.friction)
        print(f"linear critical speed: {stability.attrs['linear_critical_speed']:.2f} m/s "
              f"(speeds {speeds[0]:g} to {speeds[-1]:g} m/s)")  # fmt: skip
    result = critical_speed(config.vehicle, progress=False if args.no_progress else None, **options)
    if stability is not None:
        result.attrs["linear_critical_speed"] = stability.attrs["linear_critical_speed"]
    _print_nonlinear_critical_speed(result.attrs, options["start_speed"], options["end_speed"])
    _write_outputs(args, result, lambda: plots.critical_speed_figure(result, stability))
    return 0


def _print_nonlinear_critical_speed(attrs, start_speed: float, end_speed: float) -> None:
    """The ramps' nonlinear critical speed, or what to change where a ramp found none."""
    from .analyses.stability import HUNTING_TO_THE_END, NO_LIMIT_CYCLE

    threshold = attrs["threshold"] * 1e3
    findings = attrs["ramp_findings"].split(",")
    if NO_LIMIT_CYCLE in findings or HUNTING_TO_THE_END in findings:
        ramps = zip(findings, attrs["ramp_rates"], attrs["nonlinear_critical_speed_per_ramp"], strict=True)
        for finding, rate, speed in ramps:
            if finding == NO_LIMIT_CYCLE:
                print(f"nonlinear critical speed: none found at {rate:g} m/s2: no limit cycle of {threshold:g} mm "
                      f"or more from {start_speed:g} down to {end_speed:g} m/s; raise start_speed in "
                      f"[critical_speed] above the linear critical speed")  # fmt: skip
            elif finding == HUNTING_TO_THE_END:
                print(f"nonlinear critical speed: none found at {rate:g} m/s2: still hunting at {end_speed:g} m/s; "
                      f"lower end_speed in [critical_speed]")  # fmt: skip
            else:
                print(f"nonlinear critical speed: {speed:.2f} m/s at {rate:g} m/s2 (amplitude threshold "
                      f"{threshold:g} mm)")  # fmt: skip
        return
    per_ramp = ", ".join(
        f"{v:.2f} m/s at {r:g} m/s2"
        for v, r in zip(attrs["nonlinear_critical_speed_per_ramp"], attrs["ramp_rates"], strict=True)
    )
    print(f"nonlinear critical speed: {attrs['nonlinear_critical_speed']:.2f} m/s ({per_ramp}; amplitude "
          f"threshold {threshold:g} mm; ramps agree to {attrs['ramp_agreement']:.1%})")  # fmt: skip


def _compare_bogies(args: argparse.Namespace) -> int:
    import time

    from . import plots
    from .analyses.compare import compare_bogies, section_spans, straight_track_damping, summarise
    from .config import load_config
    from .simulation.run import write_result

    config = load_config(args.config, progress=not args.no_progress)
    started = time.perf_counter()
    results = compare_bogies(config, progress=not args.no_progress)
    seconds = time.perf_counter() - started
    for (bogie, direction), result in results.items():
        result.attrs["history"] = f"{getattr(args, 'command_line', 'wheelrail compare-bogies')} ({args.config})"
        write_result(result, args.output / f"{bogie}_{direction}.nc")
    summary = summarise(results, config.track)
    summary["least_damping"] = straight_track_damping(config, summary["bogie"].values)
    write_result(summary, args.output / "summary.nc")
    simulated = sum(float(result["time"][-1]) for result in results.values())
    print(f"wrote {len(results)} runs and summary.nc to {args.output}: {simulated:.1f} s simulated in "
          f"{seconds:.1f} s")  # fmt: skip
    width = max(6, *(len(str(bogie)) + 1 for bogie in summary["bogie"].values))
    print(f"{'bogie':<{width}}{'way':<5}{'section':<8}{'power [W]':>11}{'energy [kJ]':>12}{'flange/km':>10}"
          f"{'flanging':>9}{'y rms [mm]':>11}")  # fmt: skip
    for bogie in summary["bogie"].values:
        for direction in summary["direction"].values:
            for section in summary["section"].values:
                row = summary.sel(bogie=bogie, direction=direction, section=section)
                energy, per_km = float(row["dissipated_energy"]) / 1e3, float(row["flange_contacts_per_km"])
                print(f"{bogie:<{width}}{direction:<5}{section:<8}{float(row['mean_dissipated_power']):>11.0f}"
                      f"{energy:>12.2f}{per_km:>10.1f}{float(row['flange_time_fraction']):>9.1%}"
                      f"{float(row['lateral_rms']) * 1e3:>11.2f}")  # fmt: skip
    damping = summary["least_damping"]
    print(f"least damping on straight track ({damping.attrs['speed']:g} m/s, > 0 grows): "
          + ", ".join(f"{bogie} {float(value):.3f} 1/s" for bogie, value in zip(damping["bogie"].values, damping.values,
                                                                                strict=True)))  # fmt: skip
    for name, figure in plots.comparison_figures(results, section_spans(config.track)).items():
        _save_figure(figure, args.output / f"{name}.png")
    if args.sweep:
        _linkage_sweep(args, config)
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from .analyses.sweep import sweep
    from .config import load_config, sweep_options
    from .simulation.run import write_result

    config = load_config(args.config, progress=not args.no_progress)
    options = sweep_options(config)
    result = sweep(config.vehicle, config.track, scheduler=args.scheduler, workers=args.workers,
                   progress=not args.no_progress, **options)  # fmt: skip
    result.attrs["history"] = f"{getattr(args, 'command_line', 'wheelrail sweep')} ({args.config})"
    write_result(result, args.output)
    print(f"wrote {args.output}: {options['analysis']} over {dict(result.sizes)}")
    for name in result.data_vars:
        values = result[name].values
        if values.dtype.kind == "f":
            units = result[name].attrs.get("units", "")
            print(f"{name:<26} min {float(values.min()):.4g}  max {float(values.max()):.4g} {units}")
    return 0


def _linkage_sweep(args: argparse.Namespace, config) -> None:
    from . import plots
    from .analyses.compare import linkage_sweep
    from .simulation.run import write_result

    parameter, _, listed = args.sweep.partition("=")
    try:
        values = [float(value) for value in listed.split(",")]
    except ValueError:
        raise ValueError(f"--sweep {args.sweep!r}: expected PARAMETER=V1,V2,... with numbers") from None
    sweep = linkage_sweep(config, parameter.strip(), values, progress=not args.no_progress)
    write_result(sweep, args.output / "sweep.nc")
    print(f"articulated bogie, straight track at {sweep.attrs['speed']:g} m/s, against {parameter}:")
    print(f"{'value':>8}{'least damping [1/s]':>21}{'flange/km':>11}{'flanging':>10}{'y rms [mm]':>12}")
    for n, value in enumerate(sweep["value"].values):
        row = sweep.isel(value=n)
        print(f"{value:>8g}{float(row['least_damping']):>21.3f}{float(row['flange_contacts_per_km']):>11.1f}"
              f"{float(row['flange_time_fraction']):>10.1%}{float(row['lateral_rms']) * 1e3:>12.2f}")  # fmt: skip
    _save_figure(plots.sweep_figure(sweep), args.output / "sweep.png")


_RANGE = re.compile(r"^-?[0-9.]+:-?[0-9.]+(:[0-9.]+)?$")


def _join_negative_ranges(argv: list[str]) -> list[str]:
    """Let ``--y -12:12:0.1`` through: argparse would take ``-12:12:0.1`` for an option."""
    joined: list[str] = []
    for token in argv:
        if joined and joined[-1].startswith("--") and "=" not in joined[-1] and _RANGE.match(token):
            joined[-1] = f"{joined[-1]}={token}"
        else:
            joined.append(token)
    return joined


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``wheelrail``; returns the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(_join_negative_ranges(argv))
    args.command_line = " ".join(["wheelrail", *argv])
    from contact_tables._kernels._jit import compile_notice  # numba: after --help, which needs none

    try:
        with compile_notice(_COMPILE_ESTIMATE.get(args.command, _COMPILE_ESTIMATE["simulate"]), _notice(args.command)):
            return args.runner(args)
    except KeyboardInterrupt:
        print(f"wheelrail {args.command}: interrupted (Ctrl-C); finished outputs are kept, none is half-written",
              file=sys.stderr)  # fmt: skip
        return _INTERRUPTED
    except MemoryError:
        print(f"wheelrail {args.command}: error: out of memory; use a coarser grid, a longer output step or a "
              "shorter run", file=sys.stderr)  # fmt: skip
        return 2
    except BrokenPipeError:
        if not _stdout_reader_gone():
            raise  # a broken pipe elsewhere (a socket, a worker): a real error
        # the output piped into a reader that stopped (``| head``): not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit's flush
        return 0
    except OSError as error:  # a write refused after the checks (disk full, permissions changed)
        where = f"{error.filename}: " if error.filename else ""
        print(f"wheelrail {args.command}: error: {where}{error.strerror or error}", file=sys.stderr)
        return 2


def _stdout_reader_gone() -> bool:
    """True if standard output is a pipe whose reading end has closed (poll reports an error on it)."""
    import select

    try:
        poller = select.poll()
        poller.register(sys.stdout.fileno(), select.POLLOUT)
        return any(events & select.POLLERR for _, events in poller.poll(0))
    except (AttributeError, OSError, ValueError):  # no poll (Windows), or stdout is no file
        return False


if __name__ == "__main__":
    sys.exit(main())
