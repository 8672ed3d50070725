"""Linear stability: the model's Jacobian about its equilibrium and eigenvalues against speed.

:func:`jacobian` differentiates the full nonlinear model (table contact, creep law) by
central differences about the centred state on straight track; :func:`linear_stability`
gives the eigenvalues over a range of speeds and the linear critical speed, where the least
damped mode's real part crosses zero.
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from scipy.optimize import brentq

from ..simulation.inputs import STEP, jacobian
from ..simulation.run import simulate
from ..vehicles.vehicle import Vehicle

__all__ = ["jacobian", "least_damping", "linear_stability", "critical_speed", "limit_cycle_amplitudes"]


def _least_damping(values: np.ndarray) -> float:
    """Largest real part of eigenvalues ``values``, leaving out zero modes (a constant state). [s-1]"""
    return float(values[np.abs(values) > 1e-6].real.max())


def least_damping(vehicle: Vehicle, speed: float, *, creep: str = "polach", friction: float = 0.3,
                  step: float = STEP) -> float:  # fmt: skip
    """The largest real part of the eigenvalues linearised on straight track at ``speed`` (> 0 grows). [s-1]"""
    return _least_damping(_eigenvalues(vehicle, speed, creep, friction, step))


def _eigenvalues(vehicle, speed, creep, friction, step) -> np.ndarray:
    return np.linalg.eigvals(jacobian(vehicle, speed, creep=creep, friction=friction, step=step))


def linear_stability(vehicle: Vehicle, speeds, *, creep: str = "polach", friction: float = 0.3,
                     step: float = STEP) -> xr.Dataset:  # fmt: skip
    """Eigenvalues of the linearised model against speed and the linear critical speed.

    ``step``: the Jacobian's central-difference step (:func:`jacobian`).

    Returns
    -------
    xarray.Dataset
        ``eigenvalue_real`` [s-1] and ``eigenvalue_imag`` [rad s-1] over ``(speed, mode)``
        (modes sorted by real part, least damped first), ``damping_ratio`` [1] and
        ``frequency`` [Hz]; attribute ``linear_critical_speed`` [m s-1] (NaN if the least
        damped mode does not cross zero within ``speeds``).
    """
    speeds = np.asarray(speeds, dtype=float)
    if speeds.ndim != 1 or speeds.size < 1 or np.any(speeds <= 0):
        raise ValueError("speeds must be a 1-D array of positive speeds [m/s]")
    n = len(vehicle.state_names)
    eigen = np.zeros((speeds.size, n), dtype=complex)
    for i, v in enumerate(speeds):
        values = _eigenvalues(vehicle, v, creep, friction, step)
        eigen[i] = values[np.argsort(-values.real)]
    growth = np.array([_least_damping(values) for values in eigen])
    critical = np.nan
    crossing = np.flatnonzero((growth[:-1] < 0) & (growth[1:] >= 0))
    if crossing.size:
        lo, hi = speeds[crossing[0]], speeds[crossing[0] + 1]
        critical = brentq(lambda v: _least_damping(_eigenvalues(vehicle, v, creep, friction, step)), lo, hi, xtol=1e-3)
    magnitude = np.abs(eigen)
    ratio = np.where(magnitude > 0, -eigen.real / np.where(magnitude > 0, magnitude, 1.0), np.nan)
    return xr.Dataset(
        {
            "eigenvalue_real": (("speed", "mode"), eigen.real, {"units": "s-1"}),
            "eigenvalue_imag": (("speed", "mode"), eigen.imag, {"units": "rad s-1"}),
            "damping_ratio": (("speed", "mode"), ratio, {"units": "1"}),
            "frequency": (("speed", "mode"), np.abs(eigen.imag) / (2 * np.pi), {"units": "Hz"}),
        },
        coords={"speed": ("speed", speeds, {"units": "m s-1"}), "mode": np.arange(n)},
        attrs={
            "linear_critical_speed": critical,
            "creep_law": creep,
            "friction": friction,
            "model": vehicle.model,
            "vehicle": vehicle.parameters.name,
        },  # fmt: skip
    )


def limit_cycle_amplitudes(result: xr.Dataset, wheelset: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Half peak-to-peak lateral displacement per oscillation cycle and the speed there.

    Cycles run between successive upward zero crossings of the lateral displacement about
    its running mean (the curve or cant offset removed). Returns ``(speed [m s-1],
    amplitude [m])``, one entry per complete cycle.
    """
    y = result["lateral_displacement"].values[:, wheelset]
    speed = result["speed"].values
    upward = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    speeds, amplitudes = [], []
    for start, stop in zip(upward[:-1], upward[1:], strict=True):
        cycle = y[start : stop + 1]
        speeds.append(speed[start : stop + 1].mean())
        amplitudes.append(0.5 * (cycle.max() - cycle.min()))
    return np.asarray(speeds), np.asarray(amplitudes)


#: What a speed ramp found (``ramp_findings`` of :func:`critical_speed`).
FOUND = "found"
NO_LIMIT_CYCLE = "no_limit_cycle"
HUNTING_TO_THE_END = "hunting_to_the_end"


def critical_speed(
    vehicle: Vehicle,
    *,
    start_speed: float,
    end_speed: float,
    deceleration: float = 0.5,
    settle_time: float = 5.0,
    disturbance: float = 5e-3,
    threshold: float = 0.5e-3,
    creep: str = "polach",
    friction: float = 0.3,
    check_ramp: bool = True,
    progress: bool | None = None,
) -> xr.Dataset:
    """Nonlinear critical speed from a speed ramp, high to low, after a lateral disturbance.

    The vehicle starts at ``start_speed`` displaced by ``disturbance``, runs ``settle_time``
    at that speed into its limit cycle (if there is one), then slows down at
    ``deceleration`` to ``end_speed``. The limit-cycle amplitude of the leading wheelset is
    followed cycle by cycle (:func:`limit_cycle_amplitudes`); the nonlinear critical speed is
    the speed at which it falls below ``threshold`` for good (the lowest speed that still
    sustains a limit cycle). A ramp lags behind the slowly decaying oscillation, so with
    ``check_ramp`` the ramp is run again four times slower and both results are kept.

    Returns
    -------
    xarray.Dataset
        Bifurcation diagram: ``amplitude`` [m] against ``speed`` [m s-1] per cycle, over
        ``(ramp, cycle)``; attrs ``nonlinear_critical_speed`` (of the slowest ramp),
        ``nonlinear_critical_speed_per_ramp``, ``ramp_rates`` [m s-2], ``threshold`` [m],
        ``ramp_agreement`` (relative difference between the two ramps) and ``ramp_findings``
        (per ramp, comma-separated: :data:`FOUND`; :data:`NO_LIMIT_CYCLE`, no amplitude
        reached the threshold, so the critical speed lies above ``start_speed``, if there is
        one and the disturbance reaches its limit cycle; :data:`HUNTING_TO_THE_END`, still
        hunting at ``end_speed``, so it lies below).
        The critical speed of a ramp that found none is NaN.
    """
    if not start_speed > end_speed > 0.0 or not deceleration > 0.0:
        raise ValueError("need start_speed > end_speed > 0 and deceleration > 0 (m/s, m/s2)")
    rates = [deceleration, deceleration / 4.0] if check_ramp else [deceleration]
    integrator = vehicle.description.ramp_integrator
    curves, criticals, findings = [], [], []
    for rate in rates:
        settled = simulate(vehicle, speed=start_speed, duration=settle_time, creep=creep, friction=friction,
                           initial={"lateral_displacement": disturbance}, integrator=integrator,
                           progress=False)  # fmt: skip
        if settled.attrs["event"] != "none":
            raise RuntimeError(
                f"the run at {start_speed} m/s ended with {settled.attrs['event']}{_detail(settled)}: start lower"
            )
        state = _final_state(vehicle, settled.isel(time=-1))
        ramp = simulate(vehicle, speed=start_speed, duration=(start_speed - end_speed) / rate, creep=creep,
                        friction=friction, acceleration=-rate, initial=state, integrator=integrator,
                        progress=progress)  # fmt: skip
        if ramp.attrs["event"] != "none":
            event, time = ramp.attrs["event"], ramp.attrs["event_time"]
            raise RuntimeError(f"the speed ramp ended with {event} at t = {time:.3f} s{_detail(ramp)}")
        speeds, amplitudes = limit_cycle_amplitudes(ramp)
        above = np.flatnonzero(amplitudes >= threshold)
        if above.size == 0:
            findings.append(NO_LIMIT_CYCLE)
        elif above[-1] == amplitudes.size - 1:
            findings.append(HUNTING_TO_THE_END)
        else:
            findings.append(FOUND)
        criticals.append(float(speeds[above[-1]]) if findings[-1] == FOUND else np.nan)
        curves.append((speeds, amplitudes))
    cycles = max(len(s) for s, _ in curves)
    speed = np.full((len(rates), cycles), np.nan)
    amplitude = np.full((len(rates), cycles), np.nan)
    for r, (s, a) in enumerate(curves):
        speed[r, : s.size], amplitude[r, : a.size] = s, a
    agreement = abs(criticals[0] - criticals[-1]) / criticals[-1] if len(criticals) > 1 else np.nan
    return xr.Dataset(
        {
            "speed": (("ramp", "cycle"), speed, {"units": "m s-1", "long_name": "mean speed over the cycle"}),
            "amplitude": (("ramp", "cycle"), amplitude, {"units": "m", "long_name": "limit-cycle amplitude"}),
        },
        coords={"ramp": ("ramp", np.asarray(rates), {"units": "m s-2", "long_name": "deceleration"})},
        attrs={
            "nonlinear_critical_speed": criticals[-1],
            "nonlinear_critical_speed_per_ramp": criticals,
            "ramp_findings": ",".join(findings),
            "ramp_rates": rates,
            "threshold": threshold,
            "ramp_agreement": agreement,
            "creep_law": creep,
            "friction": friction,
            "model": vehicle.model,
            "vehicle": vehicle.parameters.name,
        },  # fmt: skip
    )


def _final_state(vehicle: Vehicle, row: xr.Dataset) -> dict:
    """The state at one time row of a result, by state name (to continue a run)."""
    state = {}
    for name in vehicle.state_names:
        base, _, index = name.rpartition("_")
        if name in row.data_vars:  # the wheelset model's entries, the frame's and the body's
            state[name] = float(row[name].squeeze())
        elif base in row.data_vars:  # the bogie's wheelsets: name_0, name_1
            state[name] = float(row[base].isel(wheelset=int(index)))
    return state


def _detail(result: xr.Dataset) -> str:
    """``" (detail)"`` of the event that ended a run (which wheelset left its table, where), or ""."""
    detail = result.attrs.get("event_detail", "")
    return f" ({detail})" if detail else ""
