"""The Manchester bogie in a curve with the creep law exact_table next to FASTSIM and Polach.

Runs ``examples/bogie_curve.toml`` (the bogie with its half car body through a 300 m curve with
100 mm cant at 20 m/s) once per law, the same table and integrator, and prints per law over the
full curve (its transitions left out): each wheel's mean creep force |F| [kN], wear number [N]
and dissipated power [kW], summed over the wheels of each wheelset, and each figure's
difference from exact_table's (the exact theory, interpolated).

Usage: ``python tools/curve_creep_laws.py [--laws exact_table fastsim polach] [--json FILE]``
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from _report import report  # noqa: E402

from dynamics.config import load_config, simulate_options  # noqa: E402
from dynamics.simulation.run import simulate  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "bogie_curve.toml"
CURVE = (100.0, 200.0)  # distance along the track of the full curve: after the 50 m straight and 50 m transition [m]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--laws", nargs="+", default=["exact_table", "fastsim", "polach"])
    parser.add_argument("--json", help="write the figures to this JSON file")
    args = parser.parse_args()

    config = load_config(EXAMPLE, progress=False)
    options = simulate_options(config)
    figures: dict[str, object] = {}
    measures = {}
    for law in args.laws:
        result = simulate(config.vehicle, config.track, progress=False, **{**options, "creep": law})
        distance = result["distance"].values
        inside = (distance >= CURVE[0]) & (distance <= CURVE[1])
        per_wheel = result.isel(time=inside)
        force = np.hypot(per_wheel["creep_force_x"], per_wheel["creep_force_y"]).sum("candidate", skipna=True)
        rows = {
            "creep force kN": (force.mean("time") / 1e3).sum("side").values,
            "wear number N": per_wheel["wear_number"].mean("time").sum("side").values,
            "dissipated power kW": (per_wheel["dissipated_power"].mean("time") / 1e3).sum("side").values,
        }
        measures[law] = rows
        for name, values in rows.items():
            figures[f"{law} {name} per wheelset"] = {f"wheelset {w}": float(v) for w, v in enumerate(values)}
    if "exact_table" in measures:
        for law in args.laws:
            if law == "exact_table":
                continue
            for name in measures[law]:
                difference = (measures[law][name] / measures["exact_table"][name] - 1) * 100
                figures[f"{law} {name} vs exact_table %"] = {f"wheelset {w}": float(v) for w, v in
                                                              enumerate(difference)}  # fmt: skip
    report(figures, args.json, width=52)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
