"""Benchmark the tram comparison: wall time of each bogie over the frozen trajectory.

Runs ``examples/tram_comparison.toml`` (tables built or taken from ``$WHEELRAIL_CACHE``) on
one thread after a warm-up: each bogie of the comparison (BW, BI, BA) once over the whole
trajectory in the go direction per repeat, the median wall time per bogie, its real-time
factor, and the whole comparison (every bogie both ways) as the sum of the medians.

Usage: ``python tools/bench_tram.py [--repeats 3] [--json FILE]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from _report import report  # noqa: E402

from dynamics.analyses.compare import compare_bogies  # noqa: E402
from dynamics.config import load_config  # noqa: E402

CASE = Path(__file__).resolve().parents[1] / "examples" / "tram_comparison.toml"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", help="write the figures to this JSON file")
    args = parser.parse_args()

    config = load_config(CASE, progress=False)
    bogies = list(config.comparison.get("bogies", ["BW", "BI", "BA"]))
    figures: dict[str, object] = {}
    total = 0.0
    for bogie in bogies:
        compare_bogies(config, bogies=[bogie], directions=["go"])  # warm-up: compilation, step and sub-step maps
        times, simulated = [], 0.0
        for _ in range(args.repeats):
            started = time.perf_counter()
            result = compare_bogies(config, bogies=[bogie], directions=["go"])[(bogie, "go")]
            times.append(time.perf_counter() - started)
            simulated = float(result["time"][-1])
        median = statistics.median(times)
        figures[f"{bogie}_wall_s"] = median
        figures[f"{bogie}_rtf"] = simulated / median
        total += 2 * median
    figures["simulated_s_per_run"] = simulated
    figures["comparison_wall_s"] = total
    figures["threads"] = 1
    report(figures, args.json, width=22)
    return 0


if __name__ == "__main__":
    sys.exit(main())
