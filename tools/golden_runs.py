"""Record a set of runs, or compare them bit for bit with a recording: the guard of a refactor.

    .venv/bin/python tools/golden_runs.py record DIR     # write DIR/NAME.nc for every case
    .venv/bin/python tools/golden_runs.py compare DIR    # run again; exit 1 unless every value is identical

To check a change, record with the code before it (a worktree of the earlier commit first on
``PYTHONPATH``: ``git worktree add /tmp/before HEAD~1`` then ``PYTHONPATH=/tmp/before``) and compare
with the code after. The cases cover both table kinds, lookups at random poses, each vehicle
model with the fixed-step and the adaptive integrators, the linearisation, a critical-speed
ramp and the quasi-static sweep, on small grids (about a minute in all). Every data variable
and coordinate is compared with ``np.array_equal`` (NaN equal to NaN), and every attribute
but the provenance of a build (time, version, duration).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import xarray as xr

import contact_tables as ct
import dynamics
from dynamics.contact.table import ContactTable

#: Attributes that record when, by what and how fast a result was made: not compared.
PROVENANCE = {
    "created", "made", "wheelrail_version", "build_seconds", "builder_version", "wall_time", "run_seconds",
    "software_version", "history",
}  # fmt: skip

_ASSEMBLY = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
_Y = np.round(np.arange(-100, 101) * 1e-4, 12)  # [m]
_PSI = np.round(np.arange(-3, 4) * 5e-3, 12)  # [rad]


def _cases() -> dict[str, Callable[[], xr.Dataset]]:
    """The recorded cases, each a function returning a Dataset; tables are built once."""
    built: dict = {}

    def table() -> xr.Dataset:
        if "table" not in built:
            built["table"] = ct.build_table(_ASSEMBLY, _Y, _PSI, progress=False)
        return built["table"]

    def single() -> xr.Dataset:
        if "single" not in built:
            built["single"] = ct.build_single_wheel_table(
                _ASSEMBLY, _Y[::4], np.round(np.arange(-4, 5) * 0.01, 12), np.round(np.arange(-2, 3) * 5e-3, 12),
                progress=False,
            )  # fmt: skip
        return built["single"]

    def lookups() -> xr.Dataset:
        packed = ContactTable.from_dataset(table())
        random = np.random.default_rng(26)
        y, psi = random.uniform(-0.0099, 0.0099, 2000), random.uniform(-0.0149, 0.0149, 2000)
        fields = packed.touching_many(y, psi)
        dims = {1: ("query",), 2: ("query", "side"), 3: ("query", "side", "entry")}
        return xr.Dataset({name: (dims[np.ndim(value)], np.asarray(value)) for name, value in fields.items()})

    def vehicles() -> dict:
        packed, packed_single = ContactTable.from_dataset(table()), ContactTable.from_dataset(single())
        return {
            "wheelset": dynamics.presets.wheelset("manchester-1", packed),
            "bogie": dynamics.presets.bogie("manchester-1", packed),
            "articulated": dynamics.presets.articulated("tram-bogie", packed_single),
        }

    def run(model: str, integrator: str) -> Callable[[], xr.Dataset]:
        def case() -> xr.Dataset:
            vehicle = vehicles()[model]
            track = dynamics.Track([dynamics.Straight(20.0), dynamics.Curve(radius=400.0, length=60.0, cant=0.08,
                                                                            transition=20.0)])  # fmt: skip
            return dynamics.simulate(vehicle, track, speed=20.0, duration=2.0, integrator=integrator,
                                     initial={"lateral_displacement": 0.003}, progress=False)  # fmt: skip

        return case

    def stability() -> xr.Dataset:
        return dynamics.linear_stability(vehicles()["bogie"], np.array([30.0, 60.0, 90.0]))

    def ramp() -> xr.Dataset:
        return dynamics.critical_speed(vehicles()["bogie"], start_speed=70.0, end_speed=60.0, deceleration=5.0,
                                       settle_time=0.5, progress=False)  # fmt: skip

    def quasi_static() -> xr.Dataset:
        return dynamics.quasi_static(vehicles()["wheelset"], np.linspace(0.0, 0.009, 31), yaw=0.005)

    cases = {"table": table, "single_wheel_table": single, "lookups": lookups}
    for model in ("wheelset", "bogie", "articulated"):
        for integrator in ("rk4", "rk23", "rosenbrock", "switching"):
            cases[f"{model}_{integrator}"] = run(model, integrator)
    cases.update(linear_stability=stability, critical_speed_ramp=ramp, quasi_static=quasi_static)
    return cases


def differences(before: xr.Dataset, after: xr.Dataset) -> list[str]:
    """What differs between two recordings of a case, in words (empty: identical)."""
    found = []
    for name in sorted(set(before.variables) | set(after.variables)):
        if name not in before.variables or name not in after.variables:
            found.append(f"{name}: only {'after' if name in after.variables else 'before'}")
            continue
        old, new = before[name].values, after[name].values
        same_kind = old.shape == new.shape and old.dtype == new.dtype
        numeric = old.dtype.kind in "fc"
        if not same_kind or not np.array_equal(old, new, equal_nan=numeric):
            if same_kind and numeric:
                gap = np.nanmax(np.abs(old - new)) if old.size else 0.0
                found.append(f"{name}: values differ, by up to {gap:.3g}")
            else:
                found.append(f"{name}: {old.shape} {old.dtype} before, {new.shape} {new.dtype} after, or values differ")
    for name in sorted((set(before.attrs) | set(after.attrs)) - PROVENANCE):
        if str(before.attrs.get(name)) != str(after.attrs.get(name)):
            found.append(
                f"attribute {name}: {before.attrs.get(name)!s:.80} before, {after.attrs.get(name)!s:.80} after"
            )
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=["record", "compare"])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--only", nargs="*", help="case names (default: all)")
    args = parser.parse_args(argv)
    cases = _cases()
    names = args.only or list(cases)
    if args.mode == "record":
        args.folder.mkdir(parents=True, exist_ok=True)
    failed = 0
    for name in names:
        path = args.folder / f"{name}.nc"
        if args.mode == "compare" and not path.exists():
            print(f"{name}: not in {args.folder} (a case the recording's tree did not have)")
            continue
        result = cases[name]()
        if args.mode == "record":
            dynamics.write_result(result, path)
            print(f"recorded {name}")
            continue
        with xr.open_dataset(path) as stored:
            roundtrip = path.with_name(f".{name}.after.nc")
            dynamics.write_result(result, roundtrip)  # compared as stored: the same encoding both ways
            with xr.open_dataset(roundtrip) as fresh:
                found = differences(stored.load(), fresh.load())
            roundtrip.unlink()
        failed += bool(found)
        print(f"{name}: {'identical' if not found else 'DIFFERS'}")
        for line in found[:20]:
            print(f"    {line}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
