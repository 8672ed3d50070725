"""Equivalent conicity per EN 15302 (``shared/reference/conicity-method.md``).

Method A (the default, behind the standard's reference results): integrate the nonlinear
kinematic equation ``y'' + delta_r(y) / (e r0) = 0``. With ``S(y)`` the integral of
``delta_r`` from its zero ``y0``, a motion of energy ``C`` oscillates between ``y1 < y0 <
y2`` with ``S(y1) = S(y2) = C``; the amplitude is ``(y2 - y1) / 2`` and

    tan(gamma_e) = 2 pi^2 r0 e / lambda^2 = (pi / I)^2,   I = int_{y1}^{y2} dy / sqrt(C - S(y)),

independent of ``e r0``. ``delta_r`` is taken piecewise linear between the table's nodes
and, at each contact jump, switches at the refined jump position (values just before and
after it), so the jumps are resolved, not smeared over a grid step. The integral is done
with ``y = y_m - A cos(t)``, which removes the turning-point singularities.

Method B: the slope of a least-squares line through ``delta_r`` over ``y0 +- amplitude``,
halved. Method C: harmonic linearisation ``(1 / (2 pi A)) int delta_r(y0 + A sin t) sin t dt``.
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from scipy.optimize import brentq

__all__ = ["DeltaR", "delta_r_function", "equivalent_conicity", "DEFAULT_AMPLITUDES"]

#: EN 15302 amplitudes, 1.0 to 7.4 mm in 0.2 mm steps. [m]
DEFAULT_AMPLITUDES = np.round(np.arange(1.0, 7.4 + 1e-9, 0.2), 10) * 1e-3
_QUADRATURE_POINTS = 20000


class DeltaR:
    """A piecewise-linear rolling-radius difference ``delta_r(y)`` and its exact integral.

    Parameters
    ----------
    y : ndarray of shape (n,)
        Increasing lateral displacements; a jump is two points 1 um apart. [m]
    delta_r : ndarray of shape (n,)
        Rolling-radius difference at ``y``. [m]
    """

    def __init__(self, y: np.ndarray, delta_r: np.ndarray) -> None:
        order = np.argsort(y, kind="stable")
        self.y = np.asarray(y, dtype=np.float64)[order]
        self.delta_r = np.asarray(delta_r, dtype=np.float64)[order]
        if np.any(np.diff(self.y) <= 0):
            raise ValueError("delta_r samples must have distinct y")
        self.y0 = self._zero()
        self._s_nodes = self._integral_nodes()
        self._branches = {}
        for side in (-1, +1):  # samples on each side of y0, walking away from it, with S there
            ys = self.y[self.y < self.y0][::-1] if side < 0 else self.y[self.y > self.y0]
            self._branches[side] = (ys, np.maximum.accumulate(self.integral(ys)))

    def __call__(self, y: np.ndarray) -> np.ndarray:
        """``delta_r`` at ``y`` (linear between samples). [m]"""
        return np.interp(y, self.y, self.delta_r)

    def _zero(self) -> float:
        sign = np.sign(self.delta_r)
        crossings = np.flatnonzero((sign[:-1] <= 0) & (sign[1:] > 0))
        if crossings.size == 0:
            raise ValueError("delta_r does not change sign from negative to positive: no centred position")
        i = crossings[np.argmin(np.abs(self.y[crossings]))]
        y_a, y_b, d_a, d_b = self.y[i], self.y[i + 1], self.delta_r[i], self.delta_r[i + 1]
        return float(y_a - d_a * (y_b - y_a) / (d_b - d_a))

    def _integral_nodes(self) -> np.ndarray:
        steps = 0.5 * (self.delta_r[1:] + self.delta_r[:-1]) * np.diff(self.y)
        nodes = np.concatenate([[0.0], np.cumsum(steps)])
        return nodes - self._integral_from_nodes(np.array([self.y0]), nodes)[0]

    def _integral_from_nodes(self, y: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        i = np.clip(np.searchsorted(self.y, y, side="right") - 1, 0, self.y.size - 2)
        h = y - self.y[i]
        slope = (self.delta_r[i + 1] - self.delta_r[i]) / (self.y[i + 1] - self.y[i])
        return nodes[i] + self.delta_r[i] * h + 0.5 * slope * h * h

    def integral(self, y: np.ndarray) -> np.ndarray:
        """``S(y)``, the exact integral of ``delta_r`` from ``y0``. [m2]"""
        return self._integral_from_nodes(np.asarray(y, dtype=np.float64), self._s_nodes)

    def _turning_point(self, energy: float, side: int) -> float:
        """The ``y`` on ``side`` (-1 left, +1 right) of ``y0`` where ``S = energy``.

        ``S`` is quadratic on each segment, so the point is the root of a quadratic there.
        """
        ys, ss = self._branches[side]
        if ss.size == 0 or energy > ss[-1]:
            return np.nan
        guess = float(np.interp(energy, ss, ys))
        base = int(np.clip(np.searchsorted(self.y, guess, side="right") - 1, 0, self.y.size - 2))
        for i in (base, base - side, base + side):
            if not 0 <= i < self.y.size - 1:
                continue
            width = float(self.y[i + 1] - self.y[i])
            d0 = float(self.delta_r[i])
            half_curvature = 0.5 * float(self.delta_r[i + 1] - d0) / width
            constant = float(self._s_nodes[i]) - energy
            for h in _quadratic_roots(half_curvature, d0, constant):
                if -1e-15 * width <= h <= width * (1 + 1e-12):
                    y = float(self.y[i]) + h
                    if (y - self.y0) * side >= 0:
                        return y
        return guess

    def amplitude(self, energy: float) -> float:
        """Half the distance between the turning points of the motion of ``energy``. [m]"""
        return 0.5 * (self._turning_point(energy, +1) - self._turning_point(energy, -1))

    def max_amplitude(self) -> float:
        """Largest amplitude the samples support (the motion must stay inside them). [m]"""
        energy = min(float(self.integral(self.y[:1])[0]), float(self.integral(self.y[-1:])[0]))
        return self.amplitude(energy * (1 - 1e-12))


def _quadratic_roots(a: float, b: float, c: float) -> tuple[float, ...]:
    """Real roots of ``a h^2 + b h + c`` (stable form; linear when ``a`` vanishes)."""
    if abs(a) * 1e12 < abs(b) or a == 0.0:
        return (-c / b,) if b != 0.0 else ()
    discriminant = b * b - 4.0 * a * c
    if discriminant < 0.0:
        return ()
    q = -0.5 * (b + np.copysign(np.sqrt(discriminant), b))
    return (q / a, c / q) if q != 0.0 else (0.0,)


def _method_a(dr: DeltaR, amplitude: float) -> float:
    if not 0 < amplitude < dr.max_amplitude():
        return np.nan
    top = min(float(dr.integral(dr.y[:1])[0]), float(dr.integral(dr.y[-1:])[0])) * (1 - 1e-12)
    energy = brentq(lambda c: dr.amplitude(c) - amplitude, 1e-30, top, xtol=1e-30, rtol=1e-14)
    y1, y2 = dr._turning_point(energy, -1), dr._turning_point(energy, +1)
    mid, half = 0.5 * (y1 + y2), 0.5 * (y2 - y1)
    t = (np.arange(_QUADRATURE_POINTS) + 0.5) * np.pi / _QUADRATURE_POINTS
    y = mid - half * np.cos(t)
    remaining = np.maximum(energy - dr.integral(y), 1e-300)
    integral = np.sum(half * np.sin(t) / np.sqrt(remaining)) * np.pi / _QUADRATURE_POINTS
    return float((np.pi / integral) ** 2)


def _method_b(dr: DeltaR, amplitude: float) -> float:
    if dr.y0 - amplitude < dr.y[0] or dr.y0 + amplitude > dr.y[-1]:
        return np.nan
    y = np.linspace(dr.y0 - amplitude, dr.y0 + amplitude, 2001)
    return float(np.polyfit(y, dr(y), 1)[0] / 2.0)


def _method_c(dr: DeltaR, amplitude: float) -> float:
    if dr.y0 - amplitude < dr.y[0] or dr.y0 + amplitude > dr.y[-1]:
        return np.nan
    t = (np.arange(_QUADRATURE_POINTS) + 0.5) * 2 * np.pi / _QUADRATURE_POINTS
    values = dr(dr.y0 + amplitude * np.sin(t)) * np.sin(t)
    return float(values.sum() * (2 * np.pi / _QUADRATURE_POINTS) / (2 * np.pi * amplitude))


_METHODS = {"A": _method_a, "B": _method_b, "C": _method_c}


def delta_r_function(table: xr.Dataset) -> DeltaR:
    """``delta_r(y)`` at psi = 0 of a contact table, switching at the refined jumps.

    Raises
    ------
    ValueError
        If the table has no ``psi = 0`` column.
    """
    if not np.any(np.isclose(table["psi"].values, 0.0, rtol=0, atol=1e-12)):
        raise ValueError("equivalent conicity needs a psi = 0 column in the table")
    column = table.sel(psi=0.0, method="nearest")
    y = column["y"].values
    delta_r = column["delta_r"].values
    ok = np.isfinite(delta_r)
    y, delta_r = y[ok], delta_r[ok]
    radii = {}
    for side in ("left", "right"):
        active = column["active"].sel(side=side).values[ok]
        radius = column["rolling_radius"].sel(side=side).values[ok]
        radii[side] = radius[np.arange(y.size), np.clip(active, 0, None)]
    extra_y, extra_dr = [], []
    for y_jump, radius_of in _jump_events(column):
        for offset, half in ((-0.5e-6, 0), (0.5e-6, 1)):
            left, right = (radius_of[side][half] if side in radius_of else float(np.interp(y_jump, y, radii[side]))
                           for side in ("left", "right"))  # fmt: skip
            extra_y.append(y_jump + offset)
            extra_dr.append(left - right)
    keep = np.ones(y.size, dtype=bool)
    for value in extra_y:  # a node closer than the jump points would break monotone y
        keep &= np.abs(y - value) > 0.25e-6
    return DeltaR(np.concatenate([y[keep], extra_y]), np.concatenate([delta_r[keep], extra_dr]))


def _jump_events(column: xr.Dataset) -> list[tuple[float, dict[str, tuple[float, float]]]]:
    """The jumps of a psi column in y order, those of the two wheels within 2 um merged.

    Each is ``(y, {side: (rolling radius before, after)})`` [m]. A jump of one wheel moves
    the wheelset's roll, and the other wheel's contact may jump with it, at the same y.
    """
    found = []
    for side in ("left", "right"):
        jumps = column["jump_y"].sel(side=side).values
        before = column["jump_rolling_radius_before"].sel(side=side).values
        after = column["jump_rolling_radius_after"].sel(side=side).values
        found += [
            (float(jumps[k]), side, float(before[k]), float(after[k])) for k in np.flatnonzero(np.isfinite(jumps))
        ]
    events = []
    for y_jump, side, before, after in sorted(found):
        if events and y_jump - events[-1][0] <= 2e-6 and side not in events[-1][1]:
            events[-1][1][side] = (before, after)
        else:
            events.append((y_jump, {side: (before, after)}))
    return events


def equivalent_conicity(table, amplitude, method: str = "A") -> np.ndarray | float:
    """Equivalent conicity ``tan(gamma_e)`` at one or more amplitudes.

    Parameters
    ----------
    table : xarray.Dataset or DeltaR
        A contact table (its psi = 0 column is used) or a ``delta_r`` function.
    amplitude : float or array_like
        Amplitude of the lateral oscillation. [m]
    method : {"A", "B", "C"}
        EN 15302 method A (nonlinear kinematic equation, default), B (linear regression),
        C (harmonic linearisation).

    Returns
    -------
    float or ndarray
        ``tan(gamma_e)`` [1]; NaN where the table is too narrow for the amplitude.

    Examples
    --------
    >>> cone = DeltaR(np.linspace(-0.01, 0.01, 201), 2 * 0.05 * np.linspace(-0.01, 0.01, 201))
    >>> round(equivalent_conicity(cone, 0.003), 9)
    0.05
    """
    if method not in _METHODS:
        raise ValueError(f"method={method!r}; use one of {sorted(_METHODS)}")
    dr = table if isinstance(table, DeltaR) else delta_r_function(table)
    values = np.array([_METHODS[method](dr, float(a)) for a in np.atleast_1d(amplitude)])
    return float(values[0]) if np.ndim(amplitude) == 0 else values
