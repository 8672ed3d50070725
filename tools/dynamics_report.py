"""Measure the online stage's published figures and write them as a report (docs/dynamics_report.md).

The figures docs/simulation.md refers to, each from the command or function that gives it:

- the examples' headline results (``make demo``'s simulate, quasi-static, creep-curves,
  critical-speed and compare-bogies runs);
- how the linear critical speed depends on the table's y spacing and on the linearisation
  step, and the free wheelset's kinematic wavelength against its pure-rolling value;
- the integrators' evaluations per simulated second and errors against RK4 at 0.25 ms;
- the creep laws' lateral force and spin moment against Kalker's exact theory (the oracle of
  tests/dynamics/test_rolling_contact_oracle.py) over that test's grid.

Usage: ``python tools/dynamics_report.py [--out docs/dynamics_report.md] [--json FILE] [--quick]``
(``--quick`` leaves out the integrators and the exact theory, the slow parts).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import math
import os
import platform
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import contact_tables as ct  # noqa: E402
import dynamics  # noqa: E402
from dynamics.config import critical_speed_options, load_config, simulate_options  # noqa: E402
from dynamics.vehicles.vehicle import load_preset  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
S1002 = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
PSI = np.round(np.arange(-3, 4) * 2.5e-3, 12)  # the default psi spacing, a narrower range


def _table(step: float, span: float, assembly=S1002) -> dynamics.ContactTable:
    n = int(round(span / step))
    y = np.round(np.arange(-n, n + 1) * step, 12)
    return dynamics.ContactTable.from_dataset(ct.build_table(assembly, y=y, psi=PSI, progress=False))


def examples() -> tuple[list[str], dict]:
    """The examples' headline figures, as ``make demo`` runs them."""
    lines, figures = ["## The examples (`make demo`)", ""], {}
    config = load_config(EXAMPLES / "critical_speed.toml", progress=False)
    options, speeds = critical_speed_options(config)
    stability = dynamics.linear_stability(config.vehicle, speeds, creep=config.creep, friction=config.friction)
    ramps = dynamics.critical_speed(config.vehicle, progress=False, **options)
    figures["linear_critical_speed"] = float(stability.attrs["linear_critical_speed"])
    figures["nonlinear_critical_speed_per_ramp"] = [float(v) for v in ramps.attrs["nonlinear_critical_speed_per_ramp"]]
    rates = ", ".join(f"{v:.2f} m/s at {r:g} m/s2" for v, r in zip(figures["nonlinear_critical_speed_per_ramp"],
                                                                   ramps.attrs["ramp_rates"], strict=True))  # fmt: skip
    lines += [f"- `critical_speed.toml` (Manchester bogie, S1002/60E1 1:40, {config.creep}): linear critical speed "
              f"{figures['linear_critical_speed']:.2f} m/s; nonlinear {rates}."]  # fmt: skip

    config = load_config(EXAMPLES / "bogie_curve.toml", progress=False)
    run = dynamics.simulate(config.vehicle, config.track, progress=False, **simulate_options(config))
    figures["curve_max_y_over_q"] = float(np.nanmax(run["y_over_q"]))
    figures["curve_max_track_shift_kN"] = float(np.nanmax(np.abs(run["track_shift_force"]))) / 1e3
    lines += [f"- `bogie_curve.toml` (300 m curve): largest Y/Q {figures['curve_max_y_over_q']:.3f}, largest "
              f"|sum Y| {figures['curve_max_track_shift_kN']:.1f} kN, event {run.attrs['event']}."]  # fmt: skip

    y = np.linspace(config.vehicle.table.y[0], config.vehicle.table.y[-1], 1201)
    held = dynamics.quasi_static(config.vehicle, y, yaw=0.010, speed=float(config.run["speed"]), creep=config.creep,
                                 friction=config.friction)  # fmt: skip
    for side, name in enumerate(("left", "right")):
        ratio = held["y_over_q"].isel(side=side).values
        peak = int(np.nanargmax(ratio))
        nadal = float(held["nadal_limit"].isel(side=side).values[peak])
        figures[f"quasi_static_{name}_max_y_over_q"] = float(ratio[peak])
        lines += [f"- quasi-static at 10 mrad yaw, {name} wheel: largest Y/Q {ratio[peak]:.3f} at "
                  f"{held['y'].values[peak] * 1e3:.2f} mm (Nadal's limit there {nadal:.3f})."]  # fmt: skip

    load = config.vehicle.kernel_parameters(config.friction).wheel_load
    curves = dynamics.creep_curves(config.vehicle.table, load, friction=config.friction)
    mu_n = config.friction * load
    bound = 3 * mu_n * _perimeter(curves.attrs["semi_axis_a"], curves.attrs["semi_axis_b"]) / 32
    lines += ["", f"Creep curves at the centred contact of the S1002/60E1 table ({load / 1e3:.1f} kN, mu "
              f"{config.friction:g}): -F / (mu N) at 1 / 3 saturation creepages, and under pure spin the spin "
              "moment over its full-slip bound 3 mu N P / 32:", "",
              "| law | longitudinal | lateral | lateral from spin | spin moment |",
              "|---|---|---|---|---|"]  # fmt: skip
    for law in curves["law"].values:
        cells = []
        for direction, name in (("longitudinal", "creep_force_x"), ("lateral", "creep_force_y"),
                                ("spin", "creep_force_y")):  # fmt: skip
            at = curves[name].sel(law=law, direction=direction).interp(saturation=[1.0, 3.0]).values / mu_n
            cells.append(f"{-at[0]:.3f} / {-at[1]:.3f}")
        moment = curves["spin_moment"].sel(law=law, direction="spin").interp(saturation=[1.0, 3.0]).values / bound
        cells.append(f"{-moment[0]:.3f} / {-moment[1]:.3f}")
        figures[f"creep_curves_{law}"] = cells
        lines.append(f"| {law} | " + " | ".join(cells) + " |")

    lines += [""] + _tram()
    return lines, figures


def _tram() -> list[str]:
    from dynamics.analyses.compare import compare_bogies, linkage_sweep, summarise

    previous = os.environ.get("WHEELRAIL_CACHE")
    with tempfile.TemporaryDirectory() as cache:
        os.environ["WHEELRAIL_CACHE"] = cache  # its tables built afresh
        config = load_config(EXAMPLES / "tram_comparison.toml", progress=False)
        summary = summarise(compare_bogies(config), config.track)
        sweep = linkage_sweep(config, "steering_gain", [-0.5, 0.0])
    if previous is None:
        del os.environ["WHEELRAIL_CACHE"]
    else:
        os.environ["WHEELRAIL_CACHE"] = previous
    sections = [str(s) for s in summary["section"].values]
    curves = [s for s in sections if not s.startswith("ST")]
    straights = [s for s in sections if s.startswith("ST")]
    lines = ["`tram_comparison.toml` (8 m/s, 50 m curves, both directions): mean dissipated power in the curves, "
             "time share flanging on the straights, and the linkage sweep:", "",
             "| bogie | power in the curves [kW] | on the straights [W] | flanging on the straights |",
             "|---|---|---|---|"]  # fmt: skip
    for bogie in summary["bogie"].values:
        at = summary.sel(bogie=bogie)
        power = at["mean_dissipated_power"].sel(section=curves).values / 1e3
        straight = at["mean_dissipated_power"].sel(section=straights).values
        flanging = at["flange_time_fraction"].sel(section=straights).values
        lines.append(f"| {bogie} | {power.min():.2f} to {power.max():.2f} | {straight.min():.0f} to "
                     f"{straight.max():.0f} | {flanging.min():.3f} to {flanging.max():.3f} |")  # fmt: skip
    lines += [""] + [f"- steering gain {g:g}: least damping {d:.3f} 1/s, flange contacts per km on the straights "
                     f"{f:.1f}" for g, d, f in zip(sweep["value"].values, sweep["least_damping"].values,
                                                    sweep["flange_contacts_per_km"].values, strict=True)]  # fmt: skip
    return lines


def _perimeter(a: float, b: float) -> float:
    from scipy.special import ellipe

    big, small = max(a, b), min(a, b)
    return 4 * big * float(ellipe(1 - (small / big) ** 2))


def spacing() -> tuple[list[str], dict]:
    """Linear critical speeds against the table's y spacing and the linearisation step; the kinematic wavelength."""
    lines = ["## Table spacing and the linearisation step", "",
             "Linear critical speed [m/s], S1002/60E1 1:40, Kalker linear, psi every 2.5 mrad, at the "
             "linearisation steps 1e-9 / 1e-7 / 1e-5 (`dynamics.linear_stability(..., step=)`):", "",
             "| y spacing | Cooperrider wheelset | Manchester bogie | free wheelset's wavelength [m] (pure rolling) |",
             "|---|---|---|---|"]  # fmt: skip
    figures = {}
    free = dataclasses.replace(load_preset("manchester-1"), primary_lateral_stiffness=1.0,
                               primary_lateral_damping=0.0, primary_longitudinal_stiffness=1.0,
                               primary_longitudinal_damping=0.0)  # fmt: skip
    for step, span in ((1e-4, 12e-3), (5e-5, 4e-3), (2.5e-5, 2e-3)):
        table = _table(step, span)
        cells = []
        for make, speeds in (
            (lambda t: dynamics.presets.wheelset("cooperrider", t), np.arange(60.0, 160.0, 10.0)),
            (lambda t: dynamics.presets.bogie("manchester-1", t), np.arange(50.0, 130.0, 10.0)),
        ):
            values = [
                dynamics.linear_stability(make(table), speeds, creep="kalker_linear", step=h).attrs[
                    "linear_critical_speed"
                ]
                for h in (1e-9, 1e-7, 1e-5)
            ]
            cells.append(" / ".join(f"{v:.2f}" for v in values))  # fmt: skip
        wavelength, expected = _kinematic_wavelength(dynamics.presets.wheelset(free, table), table, step)
        cells.append(f"{wavelength:.3f} ({expected:.3f})")
        figures[f"spacing_{step * 1e3:g}mm"] = cells
        lines.append(f"| {step * 1e3:g} mm | " + " | ".join(cells) + " |")
    return lines, figures


def _kinematic_wavelength(vehicle, table, h) -> tuple[float, float]:
    """The free wheelset's simulated wavelength at 10 um and 5 m/s, and 2 pi sqrt(r0 b (1 + sigma r0) / lambda)."""
    at = table.touching_many(np.array([-h, 0.0, h]), np.zeros(3))
    radius = at["rolling_radius"]
    conicity = ((radius[2, 0] - radius[2, 1]) - (radius[0, 0] - radius[0, 1])) / (4 * h)
    r0, b = radius[1].mean(), 0.5 * (at["contact_y"][1, 0] - at["contact_y"][1, 1])
    sigma = (table.lookup(h, 0.0)["roll_angle"] - table.lookup(-h, 0.0)["roll_angle"]) / (2 * h)
    expected = 2 * math.pi * math.sqrt(r0 * b * (1 + sigma * r0) / conicity)
    run = dynamics.simulate(vehicle, speed=5.0, duration=3.2 * expected / 5.0, initial={"lateral_displacement": 1e-5},
                            creep="kalker_linear", output_step=0.002, progress=False)  # fmt: skip
    y, s = run["lateral_displacement"].values[:, 0], run["distance"].values
    i = np.flatnonzero((y[:-1] > 0) & (y[1:] <= 0))
    crossings = s[i] - y[i] * (s[i + 1] - s[i]) / (y[i + 1] - y[i])
    return float(np.diff(crossings).mean()), float(expected)


INTEGRATION_CASES = (
    ("Manchester wheelset, 50 m/s, 10 s", "wheelset", 50.0, 10.0, None),
    ("wheelset, 20 m/s, 10 s", "wheelset", 20.0, 10.0, None),
    ("Manchester bogie, 30 m/s, 10 s", "bogie", 30.0, 10.0, None),
    ("bogie, 50 m/s, 10 s", "bogie", 50.0, 10.0, None),
    ("bogie, 60 m/s, 10 s (hunting)", "bogie", 60.0, 10.0, None),
    ("bogie, 15 m/s into a 300 m curve with 100 mm cant, 6 s", "bogie", 15.0, 6.0, "curve"),
)


def integration() -> tuple[list[str], dict]:
    """Each integrator's evaluations per simulated second and largest lateral error against RK4 at 0.25 ms."""
    table = dynamics.ContactTable.from_dataset(ct.build_table(S1002, psi=np.round(np.arange(-6, 7) * 2.5e-3, 12),
                                                              progress=False))  # fmt: skip
    lines = ["## Integration", "",
             "From a 3 mm offset, Polach, output every 10 ms, against RK4 at 0.25 ms: right-hand-side evaluations per "
             "simulated second (the Jacobians' included) and, in brackets, the largest lateral error of a wheelset:",
             "", "| case | RK4, automatic step | RK23, default | Rosenbrock, default |",
             "|---|---|---|---|"]  # fmt: skip
    figures = {}
    curve = dynamics.Track([dynamics.Straight(30.0), dynamics.Curve(radius=300.0, length=200.0, cant=0.1,
                                                                     transition=30.0)])  # fmt: skip
    for label, model, speed, duration, track in INTEGRATION_CASES:
        vehicle = getattr(dynamics.presets, model)("manchester-1", table)
        run = dict(speed=speed, duration=duration, initial={"lateral_displacement": 3e-3}, progress=False)
        if track == "curve":
            run = dict(run, initial={}, track=curve)
        reference = dynamics.simulate(vehicle, dt=2.5e-4, **run)
        cells = []
        for integrator in ("rk4", "rk23", "rosenbrock"):
            result = dynamics.simulate(vehicle, integrator=integrator, **run)
            error = float(np.abs(result["lateral_displacement"] - reference["lateral_displacement"]).max())
            cells.append(f"{result.attrs['evaluations'] / duration:,.0f} ({error * 1e6:.3g} um)".replace(",", " "))
        figures[label] = cells
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines, figures


def creep_laws() -> tuple[list[str], dict]:
    """The creep laws' lateral force and spin moment against the exact theory over the oracle test's grid."""
    path = ROOT / "tests" / "dynamics" / "test_rolling_contact_oracle.py"
    spec = importlib.util.spec_from_file_location("rolling_contact_oracle", path)
    oracle = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = oracle  # the module's dataclasses look themselves up there
    spec.loader.exec_module(oracle)
    from dynamics.creep import CREEP_LAWS

    errors = {name: ([], []) for name in ("shen_hedrick_elkins", "polach", "fastsim")}
    cases = 0
    for ratio in oracle.LAW_RATIOS:
        (a, b, *coefficients), results = oracle._law_cases(ratio)
        bound = 3 * oracle.MU * oracle.N * oracle.ellipse_perimeter(a, b) / 32
        mu_n = oracle.MU * oracle.N
        for creepage, (_, exact_fy, exact_mz) in results:
            cases += 1
            for name, (force, moment) in errors.items():
                _, fy, mz = CREEP_LAWS[name].function(a, b, *coefficients, oracle.G, oracle.MU, oracle.N, *creepage)
                force.append((fy - exact_fy) / mu_n)
                moment.append((mz - exact_mz) / bound)
    lines = ["## Creep laws against Kalker's exact theory", "",
             f"Over the {cases} cases of `tests/dynamics/test_rolling_contact_oracle.py` (a/b 0.1 to 10, creepages "
             "from the linear range to full slip, lateral creepage with and against the spin): the lateral force's "
             "error over mu N and the spin moment's over its full-slip bound, rms / largest:", "",
             "| law | lateral force | spin moment |", "|---|---|---|"]  # fmt: skip
    figures = {}
    for name, (force, moment) in errors.items():
        force, moment = np.abs(force), np.abs(moment)
        cells = [f"{np.sqrt(np.mean(force**2)):.3f} / {force.max():.3f}",
                 f"{np.sqrt(np.mean(moment**2)):.3f} / {moment.max():.3f}"]  # fmt: skip
        figures[f"creep_{name}"] = cells
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines, figures


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "dynamics_report.md"), help="the report to write")
    parser.add_argument("--json", help="also write the figures to this JSON file")
    parser.add_argument("--quick", action="store_true", help="leave out the integrators and the exact theory")
    args = parser.parse_args()
    started = time.perf_counter()
    parts = [examples, spacing] + ([] if args.quick else [integration, creep_laws])
    body, figures = [], {}
    for part in parts:
        lines, values = part()
        body += lines + [""]
        figures.update(values)
        print("\n".join(lines), flush=True)
    header = ["# Online stage: measured figures", "",
              f"Written by `tools/dynamics_report.py` on {datetime.now(UTC):%Y-%m-%d} ({platform.machine()}, "
              f"{os.cpu_count()} cores, one numba thread; {time.perf_counter() - started:.0f} s). Run it again after a "
              "change to the online stage; the methods are in [simulation.md](simulation.md).", ""]  # fmt: skip
    Path(args.out).write_text("\n".join(header + body))
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
