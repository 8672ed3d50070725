"""Benchmark fleet batches: tables per minute on 1 and 2 workers, and the fleet summary's memory.

Generates synthetic wear variants of S1002 (tread hollowing 0-3 mm x flange thinning 0-4 mm,
``profiles_db.wear``), written as CSV profiles, and builds their tables on 60E1 1:40 with
``contact_tables.build_many`` on a LocalCluster of 1 and then 2 worker processes (one numba
thread each), on a small grid (y -8..8 mm in 0.5 mm, psi 0). Reports tables per minute
(cluster start-up included, and without it: the batch's own wall time), then reads the
headline numbers of ``--fleet`` tables (the 2-worker output, copied up to that count) with
``contact_tables.fleet.fleet_summary`` and reports its time, its peak Python allocation
(tracemalloc) and the process's resident memory before and after (Linux).

Usage: ``python tools/bench_fleet.py [--tables 200] [--fleet 1000] [--json FILE]``
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np
from _report import report

import profiles_db
from contact_tables.batch import BatchRow, build_many
from contact_tables.fleet import fleet_summary
from profiles_db.io import write_profile
from profiles_db.wear import hollow_tread, thin_flange

GRID = {"y": np.round(np.arange(-16, 17) * 5e-4, 12), "psi": np.array([0.0])}


def _variants(folder: Path, count: int) -> list[BatchRow]:
    """``count`` worn S1002 wheels as CSV files in ``folder``, one batch row each on 60E1."""
    new = profiles_db.load("S1002")
    side = int(np.ceil(np.sqrt(count)))
    rows = []
    for n in range(count):
        depth, thinning = 3e-3 * (n // side) / side, 4e-3 * (n % side) / side
        wheel = hollow_tread(new, depth) if depth > 0 else new
        wheel = thin_flange(wheel, thinning) if thinning > 0 else wheel
        path = folder / f"wheel_{n:05d}.csv"
        write_profile(wheel, path)
        rows.append(BatchRow(f"worn_{n:05d}", {"wheel": str(path), "rail": "60E1"}))
    return rows


def _tables_per_minute(rows, out: Path, workers: int) -> tuple[float, float]:
    from dask.distributed import Client, LocalCluster

    started = time.perf_counter()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, env={"NUMBA_NUM_THREADS": "1"},
                           dashboard_address=":0")  # fmt: skip
    with Client(cluster) as client:
        client.run(lambda: build_many.__module__)  # the workers are up
        ready = time.perf_counter()
        summary = build_many(rows, out, client=client, progress=False, **GRID)
        done = time.perf_counter()
    cluster.close()
    built = int(np.count_nonzero(summary["status"].values == "built"))
    return 60.0 * built / (done - started), 60.0 * built / (done - ready)


def _memory() -> dict[str, float]:
    """This process's resident and peak resident memory (Linux /proc), MiB."""
    values = {}
    for line in Path("/proc/self/status").read_text().splitlines():
        key, _, rest = line.partition(":")
        if key in ("VmRSS", "VmHWM"):
            values[key] = float(rest.split()[0]) / 1024
    return values


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tables", type=int, default=200, help="tables per scaling run")
    parser.add_argument("--fleet", type=int, default=1000, help="tables in the fleet summary")
    parser.add_argument("--json", help="write the figures to this JSON file")
    args = parser.parse_args()
    figures: dict[str, object] = {}
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        (scratch / "wheels").mkdir()
        rows = _variants(scratch / "wheels", max(args.tables, 1))
        # warm-up: the numba cache on disk is filled once, outside the timing
        build_many(rows[:2], scratch / "warm", workers=1, progress=False, **GRID)
        for workers in (1, 2):
            total, batch = _tables_per_minute(rows, scratch / f"out{workers}", workers)
            figures[f"tables_per_min_{workers}_workers"] = total
            figures[f"tables_per_min_{workers}_workers_after_startup"] = batch
        figures["speedup_2_vs_1"] = figures["tables_per_min_2_workers_after_startup"] / figures[
            "tables_per_min_1_workers_after_startup"]  # fmt: skip
        fleet = scratch / "fleet"
        fleet.mkdir()
        tables = sorted((scratch / "out2").glob("worn_*.nc"))
        for n in range(args.fleet):
            shutil.copy(tables[n % len(tables)], fleet / f"table_{n:05d}.nc")
        before = _memory()
        tracemalloc.start()
        started = time.perf_counter()
        summary = fleet_summary(fleet)
        seconds = time.perf_counter() - started
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        after = _memory()
        figures["process_rss_MiB_before_after"] = f"{before['VmRSS']:.1f} -> {after['VmRSS']:.1f}"
        figures["process_peak_rss_MiB_before_after"] = f"{before['VmHWM']:.1f} -> {after['VmHWM']:.1f}"
        figures["fleet_tables"] = int(summary.sizes["table"])
        figures["fleet_summary_s"] = seconds
        figures["fleet_summary_peak_MiB"] = peak / 2**20
        figures["table_file_KiB"] = tables[0].stat().st_size / 1024
    report(figures, args.json, width=44)
    return 0


if __name__ == "__main__":
    sys.exit(main())
