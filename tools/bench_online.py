"""Benchmark the online contact lookup against an online contact search of the same pose.

Builds the default S1002 / 60E1 1:40 table, then, on one thread after a warm-up, times
(median of repeats) batches of random (y, psi) queries through the full two-wheel lookup
(every candidate of both wheels) and the touching-candidate lookup, both also along a random
walk of poses (as a simulation queries them) and at poses all in one table cell (a
lookup's work with its table data in cache and its branches predictable: what random
queries cost beyond it is cache misses and mispredicted branches), and in the same run the
exact single-pose search (``contact_tables`` kernel ``solve_pose``) of the same poses; prints
lookups per second, searches per second and their ratio, and the evaluations per second of
each creep law on random creepages.

The lookups write into one output buffer of :data:`CHUNK` queries, used again for the next
ones, as a simulation uses each lookup at once: writing every result of 200 000 full lookups
to its own row (182 MB) would time the memory's write bandwidth too.

Usage: ``python tools/bench_online.py [--queries 200000] [--repeats 5] [--json FILE]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from _report import report  # noqa: E402

import contact_tables as ct  # noqa: E402
from contact_tables._kernels import search  # noqa: E402
from dynamics import ContactTable  # noqa: E402
from dynamics._kernels.contact import interp
from dynamics.creep import CREEP_LAWS, CreepContact, creep_law, evaluate_batch  # noqa: E402

#: Queries per kernel call; the outputs of one call (0.9 MB of full lookups) stay in cache.
CHUNK = 1000


def in_chunks(kernel, table, ys, psis, outputs):
    """A call running ``kernel(table, ys, psis, *outputs)`` over :data:`CHUNK` queries at a time."""

    def call():
        for start in range(0, ys.size, CHUNK):
            kernel(table, ys[start : start + CHUNK], psis[start : start + CHUNK], *outputs)

    return call


def full_lookup_outputs(candidates: int) -> tuple[np.ndarray, ...]:
    """Output buffers of :data:`CHUNK` full two-wheel lookups (``interp.lookup_batch``), ``candidates`` per side."""
    return (np.zeros((CHUNK, 2, candidates, len(interp.FIELDS))), np.zeros((CHUNK, 2), dtype=np.int64),
            np.zeros((CHUNK, interp.N_POSE)), np.zeros(CHUNK, dtype=np.int64))  # fmt: skip


def median_rate(count: int, repeats: int, call) -> float:
    """``count`` over the median time of ``call()`` [1/s], after one warm-up call."""
    call()  # warm-up
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        call()
        times.append(time.perf_counter() - started)
    return count / statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=200_000)
    parser.add_argument("--searches", type=int, default=2_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", help="write the figures to this JSON file")
    args = parser.parse_args()

    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    table = ContactTable.from_dataset(ct.build_table(assembly, progress=False))
    rng = np.random.default_rng(0)
    ys = rng.uniform(-0.0119, 0.0119, args.queries)
    psis = rng.uniform(-0.0299, 0.0299, args.queries)
    full = full_lookup_outputs(table.candidates)
    active = (np.zeros((CHUNK, 2, len(interp.FIELDS))), np.zeros((CHUNK, 2), dtype=np.int64),
              np.zeros(CHUNK, dtype=np.int64))  # fmt: skip

    def lookups(ys, psis):
        return in_chunks(interp.lookup_batch, table.packed, ys, psis, full)

    def active_lookups(ys, psis):
        return in_chunks(interp.lookup_active_batch, table.packed, ys, psis, active)

    # A simulation's poses follow each other closely: a random walk of 10 um / 10 urad steps.
    walk_ys = np.clip(np.cumsum(rng.normal(0.0, 1e-5, args.queries)), -0.0119, 0.0119)
    walk_psis = np.clip(np.cumsum(rng.normal(0.0, 1e-5, args.queries)), -0.0299, 0.0299)
    # Poses inside one cell (between the grid's nodes next to y = 1.2 mm, psi = 1.2 mrad).
    cell_y, cell_psi = table.y[np.searchsorted(table.y, 1.2e-3)], table.psi[np.searchsorted(table.psi, 1.2e-3)]
    step_y, step_psi = table.y[1] - table.y[0], table.psi[1] - table.psi[0]
    cell_ys = cell_y + step_y * rng.uniform(0.05, 0.95, args.queries)
    cell_psis = cell_psi + step_psi * rng.uniform(0.05, 0.95, args.queries)

    out_of_range = 0
    for start in range(0, ys.size, CHUNK):  # untimed: the queries' statuses
        chunk = slice(start, min(start + CHUNK, ys.size))
        interp.lookup_batch(table.packed, ys[chunk], psis[chunk], *full)
        out_of_range += int((full[3][: chunk.stop - start] != interp.OK).sum())
    packed = ct.pack(assembly)
    gaps = search.scan_scratch(packed)
    cand = np.zeros((2, search.MAX_SCAN, search.N_FIELDS))
    # The table's roll at each pose: the warm start a simulation would have.
    rolls = [table.lookup(ys[q], psis[q])["roll_angle"] for q in range(args.searches)]

    def searches():
        for q in range(args.searches):
            search.solve_pose(packed, ys[q], psis[q], rolls[q], True, ct.ScanSpec().prominence, gaps, cand)

    creepages = np.column_stack([rng.normal(0, 2e-3, 20_000), rng.normal(0, 2e-3, 20_000), rng.normal(0, 0.2, 20_000)])
    forces = np.zeros_like(creepages)
    contact = CreepContact(6e-3, 4e-3, 4.7, 4.35, 2.1, 0.95, 8.2e10, 0.3, 80e3)
    laws = {name: creep_law(name) for name in CREEP_LAWS}
    creep_rates = {
        name: median_rate(
            creepages.shape[0],
            args.repeats,
            lambda law=law: evaluate_batch(law, contact, 30.0, creepages, forces),
        )  # fmt: skip
        for name, law in laws.items()
    }
    figures = {
        "lookups_per_s": median_rate(ys.size, args.repeats, lookups(ys, psis)),
        "lookups_per_s_walk": median_rate(ys.size, args.repeats, lookups(walk_ys, walk_psis)),
        "lookups_per_s_one_cell": median_rate(ys.size, args.repeats, lookups(cell_ys, cell_psis)),
        "active_lookups_per_s": median_rate(ys.size, args.repeats, active_lookups(ys, psis)),
        "active_lookups_per_s_walk": median_rate(ys.size, args.repeats, active_lookups(walk_ys, walk_psis)),
        "active_lookups_per_s_one_cell": median_rate(ys.size, args.repeats, active_lookups(cell_ys, cell_psis)),
        "online_search_per_s": median_rate(args.searches, args.repeats, searches),
        "creep_evals_per_s": creep_rates,
        "threads": 1,
        "queries": int(ys.size),
        "out_of_range_queries": out_of_range,
    }
    figures["ratio"] = figures["lookups_per_s"] / figures["online_search_per_s"]
    report(figures, args.json, width=29)
    return 0


if __name__ == "__main__":
    sys.exit(main())
