"""Compile and cache every kernel a user's first commands need, ahead of time (``wheelrail compile``).

numba compiles each kernel on first use and caches it on disk; a first ``wheelrail build``
or ``simulate`` otherwise spends a minute or more compiling. :func:`warm_up` runs tiny
versions of the main jobs (a table build of each kind, a run of each model with each
integrator, the linearisation, the quasi-static sweep, the creep curves), so that the real
ones start at once. ``make install`` calls it.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

import contact_tables as ct

from .analyses.creep_curves import creep_curves
from .analyses.quasi_static import quasi_static
from .analyses.stability import least_damping
from .contact.table import ContactTable
from .simulation.run import simulate
from .vehicles import vehicle as presets

__all__ = ["warm_up"]

#: Tiny grids: a few poses are enough to compile every kernel of a job. [m], [rad]
_Y = np.round(np.arange(-2, 3) * 1e-3, 12)
_PSI = np.array([-0.005, 0.0, 0.005])
_PHI = np.array([-0.005, 0.0, 0.005])


def warm_up(report: Callable[[str], None] = print) -> float:
    """Run the tiny jobs; ``report`` hears each one's name and time. Returns the total time. [s]"""
    started = time.perf_counter()

    def step(name: str, job: Callable[[], object]) -> object:
        begun = time.perf_counter()
        value = job()
        report(f"{name}: {time.perf_counter() - begun:.1f} s")
        return value

    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    table = ContactTable.from_dataset(step("wheelset table", lambda: ct.build_table(assembly, _Y, _PSI,
                                                                                     progress=False)))  # fmt: skip
    single = ContactTable.from_dataset(step("single-wheel table", lambda: ct.build_single_wheel_table(
        assembly, _Y, _PSI, _PHI, progress=False)))  # fmt: skip
    step("conicity", lambda: ct.equivalent_conicity(ct.build_table(assembly, _Y, [0.0], progress=False), 0.002))
    models = {
        "wheelset": presets.wheelset("manchester-1", table),
        "bogie": presets.bogie("manchester-1", table),
        "articulated bogie": presets.articulated("tram-bogie", single),
    }
    for name, vehicle in models.items():
        for integrator in ("rk4", "rk23", "rosenbrock"):
            step(f"{name}, {integrator}", lambda v=vehicle, i=integrator: simulate(
                v, speed=10.0, duration=0.02, integrator=i, output_step=0.01, progress=False))  # fmt: skip
        step(f"{name}, linearisation", lambda v=vehicle: least_damping(v, 10.0))
    step("quasi-static", lambda: quasi_static(models["wheelset"], _Y[1:-1], 0.0))
    step("creep curves", lambda: creep_curves(table, 50e3, points=3))
    return time.perf_counter() - started
