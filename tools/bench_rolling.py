"""Benchmark the exact rolling-contact solver: time per case against the grid, and FASTSIM's in the same run.

The contact of kalker-hertz.md's worked example (section 3a: a 0.46 m cone on a 0.3 m rail
crown, A = 1.087 and B = 1.667 m-1) at 80 kN, E = 210 GPa, nu = 0.3, mu = 0.3, on n x n elements
across its Hertz ellipse (plus two exterior rows all round); three tangential cases: no slip
(the linear theory), partial slip with spin (xi = 1e-3, eta = -5e-4, phi = 0.5 m-1) and near
saturation (xi = 4e-3, eta = 2e-3). For each n the median over repeats of the normal solve
(Polonsky & Keer from the quadratic gap) and of each tangential solve, and the Gauss-Seidel
sweeps it took; then FASTSIM's evaluations per second on the same partial-slip case (its
default 40 x 40 grid) and the ratio to the solver at 40 elements. With ``--table-ratios N``,
the build of a creep table of N ellipse ratios (spread over the default ones) on the bundled
table's nodes and settings, in this process: seconds per ratio and solves per second.

Usage: ``python tools/bench_rolling.py [--repeats 5] [--elements 10 20 40 60] [--table-ratios 2] [--json FILE]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from _report import report  # noqa: E402

from contact_tables import creep_table, hertz, rolling  # noqa: E402
from dynamics.creep import DEFAULT_CREEP_TABLE, CreepContact, creep_law, evaluate_batch  # noqa: E402

E, NU, MU, LOAD = 2.1e11, 0.3, 0.3, 8e4
G = E / (2 * (1 + NU))
A, B = 0.5 / 0.46, 0.5 / 0.3  # [m-1]
CASES = {"no slip": ((1e-6, 0.0), 0.0, np.inf), "partial slip": ((1e-3, -5e-4), 0.5, MU),
         "near saturation": ((4e-3, 2e-3), 0.0, MU)}  # fmt: skip


def _median_seconds(function, repeats: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeats):
        started = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - started)
    return statistics.median(times), result


def _creep_table_build(count: int) -> dict[str, float]:
    """Build ``count`` ratios of a creep table on the bundled table's nodes, elements and tolerance, one process."""
    bundled = creep_table.open_creep_table(DEFAULT_CREEP_TABLE)
    picks = np.unique(np.linspace(0, creep_table.DEFAULT_RATIOS.size - 1, max(count, 2)).round().astype(int))
    started = time.perf_counter()
    creep_table.build_creep_table(creep_table.DEFAULT_RATIOS[picks], bundled.t_size.values, bundled.angle.values,
                                  bundled.spin_angle.values, float(bundled.attrs["poisson_ratio"]),
                                  int(bundled.attrs["elements"]), float(bundled.attrs["tolerance"]), workers=0,
                                  progress=False)  # fmt: skip
    seconds = time.perf_counter() - started
    solves = picks.size * (bundled.t_size.size - 1) * bundled.angle.size * bundled.spin_angle.size
    return {
        "creep table ratios": picks.size,
        "creep table elements": int(bundled.attrs["elements"]),
        "creep table s per ratio": seconds / picks.size,
        "creep table solves/s": solves / seconds,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--elements", type=int, nargs="+", default=[10, 20, 40, 60])
    parser.add_argument("--table-ratios", type=int, default=0,
                        help="time a creep-table build of this many ratios (at least 2)")  # fmt: skip
    parser.add_argument("--json", help="write the figures to this JSON file")
    args = parser.parse_args()

    semi_a, semi_b, _ = (float(v[0]) for v in hertz.hertz_ellipse(np.array([A]), np.array([B]), LOAD, E, NU))
    warm = rolling.hertz_grid(semi_a, semi_b, elements=6)  # compile (or load) the kernels first
    rolling.solve_rolling(rolling.hertz_pressure(warm, semi_a, semi_b, LOAD, G, NU), (1e-3, 0.0), 0.0, MU)
    rolling.solve_normal(warm, rolling.quadratic_gap(warm, A, B), LOAD, G, NU)
    figures: dict[str, object] = {}
    for elements in args.elements:
        grid = rolling.hertz_grid(semi_a, semi_b, elements=elements)
        seconds, normal = _median_seconds(
            lambda grid=grid: rolling.solve_normal(grid, rolling.quadratic_gap(grid, A, B), LOAD, G, NU), args.repeats
        )
        row = {"normal ms": 1e3 * seconds, "normal iterations": normal.iterations}
        for name, (creepage, spin, friction) in CASES.items():
            seconds, result = _median_seconds(
                lambda normal=normal, creepage=creepage, spin=spin, friction=friction: rolling.solve_rolling(
                    normal, creepage, spin, friction, tolerance=1e-6
                ),
                args.repeats,
            )  # fmt: skip
            row[f"{name} ms"] = 1e3 * seconds
            row[f"{name} sweeps"] = result.sweeps
        figures[f"{elements} x {elements}"] = row
    coefficients = hertz.kalker_coefficients(np.array([semi_a]), np.array([semi_b]), NU)
    contact = CreepContact(semi_a, semi_b, *(float(coefficients[k][0]) for k in ("c11", "c22", "c23", "c33")), G, MU,
                           LOAD)  # fmt: skip
    (xi, eta), spin, _ = CASES["partial slip"]
    creepages = np.tile([xi, eta, spin], (2000, 1))
    out = np.zeros_like(creepages)
    law = creep_law("fastsim")
    evaluate_batch(law, contact, 30.0, creepages[:2], out[:2])
    seconds, _ = _median_seconds(lambda: evaluate_batch(law, contact, 30.0, creepages, out), args.repeats)
    figures["fastsim evaluations/s"] = creepages.shape[0] / seconds
    if "40 x 40" in figures:
        figures["fastsim / solver (40 x 40, partial slip)"] = figures["40 x 40"]["partial slip ms"] * 1e-3 / (
            seconds / creepages.shape[0]
        )  # fmt: skip
    if args.table_ratios:
        figures.update(_creep_table_build(args.table_ratios))
    figures["threads"] = 1
    report(figures, args.json, width=44)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
