"""Same-run speed comparison of this tree against another commit: the figures of a performance change.

Checks the other commit out into a temporary git worktree and measures both trees in fresh
processes, alternating them round by round so that the machine's load falls on both alike;
prints each figure's median over the rounds for both trees and their ratio (this tree over
the other: above 1 is faster here). Each round runs, on one thread unless said:

- ``tables``: the default S1002 / 60E1 1:40 table (241 x 25 poses), built on every thread
  numba has, median of ``--repeats`` builds: poses per second of the whole build and of its
  scan kernel alone, and the serial seconds around the kernel;
- ``simulation``: the Manchester wheelset and bogie, Polach, 20 s at 50 m/s from a 3 mm
  offset, each tree on the same table file (built by this tree): times real time and the
  right-hand side's evaluations per simulated second;
- ``lookups``: 400,000 touching-candidate lookups at random poses (``touching_many``), and
  the same poses' full two-wheel lookups (``lookup_batch``, as ``bench_online.py``);
- ``creep``: each built-in creep law's evaluations per second on 20,000 random creepages at
  one contact (``bench_online.py``'s cases, ``evaluate_batch``).

Each tree compiles its kernels in its own ``__pycache__`` on the first round; that round is
a warm-up and not counted.

Usage: ``python tools/bench_compare.py [--against HEAD~1] [--rounds 3] [--repeats 3]
[--what tables simulation lookups] [--json FILE]``
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _report import report

ROOT = Path(__file__).resolve().parent.parent
KINDS = ("tables", "simulation", "lookups", "creep")


def measure(kind: str, repeats: int, table_path: str) -> dict[str, float]:
    """The figures of ``kind`` for the tree this process imports (run as ``--child``)."""
    import numpy as np

    import contact_tables as ct
    import dynamics

    if kind == "tables":
        from contact_tables import build

        assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
        run_scan, scan_times = build.run_scan, []

        def timed_scan(*args, **options):
            started = time.perf_counter()
            result = run_scan(*args, **options)
            scan_times.append(time.perf_counter() - started)
            return result

        build.run_scan = timed_scan
        ct.build_table(assembly, progress=False)
        scan_times.clear()
        times = []
        for _ in range(repeats):
            started = time.perf_counter()
            table = ct.build_table(assembly, progress=False)
            times.append(time.perf_counter() - started)
        poses = table.sizes["y"] * table.sizes["psi"]
        whole, scan = statistics.median(times), statistics.median(scan_times)
        return {"table poses/s": poses / whole, "table scan poses/s": poses / scan, "table serial s": whole - scan}
    if kind == "creep":
        from dynamics.creep import CREEP_LAWS, CreepContact, creep_law, evaluate_batch

        random = np.random.default_rng(1)
        creepages = np.column_stack([random.normal(0, 2e-3, 20_000), random.normal(0, 2e-3, 20_000),
                                     random.normal(0, 0.2, 20_000)])  # fmt: skip
        forces = np.zeros_like(creepages)
        contact = CreepContact(6e-3, 4e-3, 4.7, 4.35, 2.1, 0.95, 8.2e10, 0.3, 80e3)
        figures = {}
        for name in CREEP_LAWS:
            law = creep_law(name)
            evaluate_batch(law, contact, 30.0, creepages[:10], forces[:10])
            times = []
            for _ in range(repeats):
                started = time.perf_counter()
                evaluate_batch(law, contact, 30.0, creepages, forces)
                times.append(time.perf_counter() - started)
            figures[f"{name} evaluations/s"] = creepages.shape[0] / statistics.median(times)
        return figures
    table = dynamics.ContactTable.from_dataset(ct.open_table(table_path))
    if kind == "lookups":
        from bench_online import full_lookup_outputs, in_chunks, median_rate

        from dynamics._kernels.contact import interp

        random = np.random.default_rng(1)
        y, psi = random.uniform(-0.011, 0.011, 400_000), random.uniform(-0.009, 0.009, 400_000)
        full = in_chunks(interp.lookup_batch, table.packed, y, psi, full_lookup_outputs(table.candidates))
        return {
            "touching lookups/s": median_rate(y.size, repeats, lambda: table.touching_many(y, psi)),
            "full lookups/s": median_rate(y.size, repeats, full),  # as bench_online.py
        }
    figures = {}
    for name, preset in (("wheelset", dynamics.presets.wheelset), ("bogie", dynamics.presets.bogie)):
        vehicle = preset("manchester-1", table)
        run = dict(speed=50.0, duration=20.0, initial={"lateral_displacement": 3e-3}, creep="polach", progress=False)
        dynamics.simulate(vehicle, **{**run, "duration": 0.5})
        times = []
        for _ in range(repeats):
            started = time.perf_counter()
            result = dynamics.simulate(vehicle, **run)
            times.append(time.perf_counter() - started)
        figures[f"{name} x real time"] = run["duration"] / statistics.median(times)
        figures[f"{name} evaluations/s"] = result.attrs["evaluations"] / run["duration"]
    return figures


def _child(tree: Path, kind: str, repeats: int, table_path: str) -> dict[str, float]:
    """Run :func:`measure` in a fresh process that imports ``tree``."""
    threads = {} if kind == "tables" else {"NUMBA_NUM_THREADS": "1"}
    env = {**os.environ, "PYTHONPATH": str(tree), **threads}
    command = [sys.executable, str(Path(__file__).resolve()), "--child", kind, "--repeats", str(repeats),
               "--table", table_path]  # fmt: skip
    done = subprocess.run(command, env=env, cwd=tempfile.gettempdir(), capture_output=True, text=True)
    if done.returncode:
        raise SystemExit(f"the {kind} benchmark failed in {tree}:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", default="HEAD~1", help="the commit to compare with (default HEAD~1)")
    parser.add_argument("--rounds", type=int, default=3, help="counted rounds, after one warm-up round")
    parser.add_argument("--repeats", type=int, default=3, help="runs per measurement in a round (their median)")
    parser.add_argument("--what", nargs="+", choices=KINDS, default=list(KINDS))
    parser.add_argument("--json", help="write the figures to this JSON file")
    parser.add_argument("--child", choices=KINDS, help=argparse.SUPPRESS)
    parser.add_argument("--table", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(measure(args.child, args.repeats, args.table)))
        return 0
    with tempfile.TemporaryDirectory(prefix="bench_compare_") as scratch:
        other = Path(scratch) / "other"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--quiet", str(other), args.against],
                       check=True)  # fmt: skip
        try:
            table_path = str(Path(scratch) / "table.nc")
            if {"simulation", "lookups"} & set(args.what):
                import contact_tables as ct

                assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
                ct.write_table(ct.build_table(assembly, progress=False), table_path)
            trees = {"this tree": ROOT, args.against: other}
            rounds: dict[str, list[dict[str, float]]] = {name: [] for name in trees}
            for number in range(args.rounds + 1):
                for name, tree in trees.items():
                    figures = {}
                    for kind in args.what:
                        figures |= _child(tree, kind, args.repeats, table_path)
                    if number:  # round 0 compiles and warms up
                        rounds[name].append(figures)
                print(f"round {number} of {args.rounds} done", file=sys.stderr, flush=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(other)], check=False)
    medians = {name: {key: statistics.median(r[key] for r in runs) for key in runs[0]} for name, runs in rounds.items()}
    figures = {"against": args.against, "rounds": args.rounds, "repeats": args.repeats}
    for key in medians["this tree"]:
        here, there = medians["this tree"][key], medians[args.against][key]
        ratio = there / here if key.endswith(" s") else here / there  # seconds: less is faster
        figures[key] = {"this tree": here, args.against: there, "speed-up": ratio}
    report(figures, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
