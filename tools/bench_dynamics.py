"""Benchmark the vehicle models: simulated seconds per wall-clock second (real-time factor).

Builds the default S1002 / 60E1 1:40 table and runs, on one thread after a warm-up, the
Manchester suspended wheelset and bogie (with half car body) on straight track at 50 m/s
from a 3 mm lateral offset, Polach creep, the default integrator (``"auto"``: ``"switching"``
for both, at their default tolerances); median of repeats of the
whole ``dynamics.simulate`` call (Dataset included), the right-hand side's evaluations per
simulated second and the mean step. In the same run:
each model's share of its evaluations spent in the first simulated second (the transient
from the offset, which holds most of the bogie's work);
each model with the two adaptive integrators the default switches between and with RK4
at its automatic step (the ratios are the default's gain, each the median over pairs of
runs timed in turn), the same bogie with the contact searched online at every
evaluation instead of the table (shorter runs: it is slow), and that ratio; both models
again with RK4 at a fixed 2 ms step, and the bogie's hunting amplitude at 60 m/s with 2 ms
against 1 ms steps (RK4's step cap).

Usage: ``python tools/bench_dynamics.py [--duration 20] [--repeats 5] [--json FILE]``
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import sys
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from _report import report  # noqa: E402

import contact_tables as ct  # noqa: E402
import dynamics  # noqa: E402


def _rtf(vehicle, duration: float, repeats: int, **options) -> float:
    """Median simulated seconds per wall second of ``simulate`` (after one warm-up run)."""
    return _timed(vehicle, duration, repeats, **options)[0]


#: The benchmarked run: straight track at 50 m/s from a 3 mm lateral offset.
RUN = {"speed": 50.0, "initial": {"lateral_displacement": 3e-3}, "progress": False}


def _timed(vehicle, duration: float, repeats: int, warm_up: bool = True, **options) -> tuple[float, float, float]:
    """Median real-time factor of ``simulate`` (after a warm-up run), evaluations per simulated second, mean step."""
    run = {**RUN, **options}
    if warm_up:
        dynamics.simulate(vehicle, duration=min(duration, 0.5), **run)
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        result = dynamics.simulate(vehicle, duration=duration, **run)
        times.append(time.perf_counter() - started)
    return duration / statistics.median(times), result.attrs["evaluations"] / duration, result.attrs["time_step"]


def _speed_up(vehicle, duration: float, repeats: int, **options) -> float:
    """Median over pairs of runs, the default's and one with ``options`` timed in turn, of their time ratio.

    Taken in turn, a spell of load on this shared machine slows both runs of a pair alike.
    """
    for run in (options, {}):
        dynamics.simulate(vehicle, duration=min(duration, 0.5), **RUN, **run)
    ratios = []
    for _ in range(repeats):
        other, default = (_timed(vehicle, duration, 1, warm_up=False, **run)[0] for run in (options, {}))
        ratios.append(default / other)
    return statistics.median(ratios)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds per table run")
    parser.add_argument("--online-duration", type=float, default=1.0, help="simulated seconds per online run")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", help="write the figures to this JSON file")
    args = parser.parse_args()

    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    table = dynamics.ContactTable.from_dataset(ct.build_table(assembly, progress=False))
    wheelset = dynamics.presets.wheelset("manchester-1", table)
    bogie = dynamics.presets.bogie("manchester-1", table)
    online = dataclasses.replace(bogie, online=assembly)
    figures = {}
    figures["wheelset_rtf"], figures["wheelset_evaluations_per_s"], figures["wheelset_mean_step_s"] = _timed(
        wheelset, args.duration, args.repeats
    )
    figures["bogie_rtf"], figures["bogie_evaluations_per_s"], figures["bogie_mean_step_s"] = _timed(
        bogie, args.duration, args.repeats
    )
    for name, vehicle in (("wheelset", wheelset), ("bogie", bogie)):
        first = dynamics.simulate(vehicle, duration=1.0, **RUN).attrs["evaluations"]
        figures[f"{name}_first_second_share"] = first / (figures[f"{name}_evaluations_per_s"] * args.duration)
    figures["bogie_online_rtf"] = _rtf(online, args.online_duration, max(1, args.repeats // 2))
    figures["ratio"] = figures["bogie_rtf"] / figures["bogie_online_rtf"]
    for name, vehicle in (("wheelset", wheelset), ("bogie", bogie)):
        for other in ("rk23", "rosenbrock", "rk4"):
            rtf, evaluations, step = _timed(vehicle, args.duration, args.repeats, integrator=other)
            figures[f"{name}_{other}_rtf"], figures[f"{name}_{other}_evaluations_per_s"] = rtf, evaluations
            figures[f"{name}_default_vs_{other}"] = _speed_up(vehicle, args.duration, args.repeats, integrator=other)
        figures[f"{name}_rk4_time_step_s"] = step
    # RK4 at a fixed 2 ms step (no sub-steps): what its accuracy cap costs (see dynamics.simulation.run.MAX_STEP).
    figures["wheelset_rtf_2ms"] = _rtf(wheelset, args.duration, args.repeats, dt=2e-3)
    figures["bogie_rtf_2ms"] = _rtf(bogie, args.duration, args.repeats, dt=2e-3)
    hunting = dict(speed=60.0, duration=10.0, initial={"lateral_displacement": 3e-3})  # a 1.3 mm limit cycle
    coarse, fine = (dynamics.simulate(bogie, **hunting, dt=step) for step in (2e-3, 1e-3))
    amplitude = [np.abs(r["lateral_displacement"].values[-200:, 0]).max() for r in (coarse, fine)]
    figures["amplitude_2ms_vs_1ms"] = float(amplitude[0] / amplitude[1] - 1.0)
    figures["threads"] = 1
    report(figures, args.json, width=38)
    return 0


if __name__ == "__main__":
    sys.exit(main())
