"""Equivalent conicity per EN 15302 (``shared/reference/conicity-method.md``).

Method A (the default, behind the standard's reference results): integrate the nonlinear
kinematic equation ``y'' + delta_r(y) / (e r0) = 0``. With ``S(y)`` the integral of
``delta_r`` from its zero ``y0``, a motion of energy ``C`` oscillates between ``y1 < y0 <
y2`` with ``S(y1) = S(y2) = C`` and ``S < C`` between them (the turning points are the first
points either side of ``y0`` where ``S`` reaches ``C``); the amplitude is ``(y2 - y1) / 2`` and

    tan(gamma_e) = 2 pi^2 r0 e / lambda^2 = (pi / I)^2,   I = int_{y1}^{y2} dy / sqrt(C - S(y)),

independent of ``e r0``. ``delta_r`` is taken piecewise linear between the table's nodes
and, at each contact jump, switches at the refined jump position (values just before and
after it), so the jumps are resolved, not smeared over a grid step. The integral is done
with ``y = y_m - A cos(t)``, which removes the turning-point singularities, by Gauss-Legendre
between the nodes of ``delta_r``.

Where ``delta_r`` stops restoring beyond ``y0`` (``delta_r <= 0`` at some ``y > y0``, or
``>= 0`` at some ``y < y0``, as on a worn rail where the contact jumps inwards), ``S`` falls
there, and the motions whose energy ``C`` lies just above the peak of ``S`` run past it to
where ``S`` climbs back to ``C``: the amplitude jumps, and the amplitudes in between belong
to no motion. Method A then has no kinematic wavelength to give, and returns NaN with the
reason (:func:`conicity_result`), not the meaningless number an integral through
``C - S(y) <= 0`` would make.

Method B: the slope of a least-squares line through ``delta_r`` over ``y0 +- amplitude``,
halved. Method C: harmonic linearisation ``(1 / (2 pi A)) int delta_r(y0 + A sin t) sin t dt``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

__all__ = [
    "DeltaR",
    "AmplitudeGap",
    "ConicityResult",
    "conicity_result",
    "delta_r_function",
    "equivalent_conicity",
    "DEFAULT_AMPLITUDES",
    "STATUS",
]

#: EN 15302 amplitudes, 1.0 to 7.4 mm in 0.2 mm steps. [m]
DEFAULT_AMPLITUDES = np.round(np.arange(1.0, 7.4 + 1e-9, 0.2), 10) * 1e-3
_QUADRATURE_POINTS = 20000  # of method C's midpoint rule
#: Gauss-Legendre points per piece of method A's integral (:func:`_period_integral`).
_GAUSS_POINTS = 16
_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(_GAUSS_POINTS)
#: Relative step in energy taken either side of a peak of ``S``, to stay off the jump of the
#: amplitude there. [1]
_ENERGY_STEP = 1e-12
#: Iterations of :func:`_energies_of_amplitudes`: it takes 10 to 15, up to 55 where the amplitude
#: rises steeply with the energy (S1002 on 54E1 1:20 at 1 mm).
_MAX_FALSI_STEPS = 100
#: Relative mismatch of a solved motion's amplitude beyond which method A reports it unresolved
#: (the solver leaves ~1e-14). [1]
_AMPLITUDE_RESOLUTION = 1e-9

#: Status codes of a :class:`ConicityResult`, one per amplitude (SciPy style).
STATUS = {
    0: "computed",
    1: "amplitude not positive",
    2: "amplitude beyond what the table's y range supports",
    3: "no oscillation of this amplitude (delta_r not restoring)",
}


@dataclass(frozen=True, slots=True)
class AmplitudeGap:
    """Amplitudes that no motion has, because ``delta_r`` stops restoring beyond ``y0``.

    Attributes
    ----------
    low, high : float
        The amplitudes of the motions just below and just above ``energy``; those strictly
        between have no motion. [m]
    energy : float
        The peak value of ``S`` where the amplitude jumps. [m2]
    spans : tuple of (float, float)
        For each side whose ``S`` peaks at ``energy``: the ``y`` range, in increasing order,
        over which ``delta_r`` does not restore (NaN where that lasts to the table's end). [m]
    reason : str
        Why these amplitudes have no equivalent conicity, in one line.
    """

    low: float
    high: float
    energy: float
    spans: tuple[tuple[float, float], ...]
    reason: str


def _gap_reason(low: float, high: float, spans: list[tuple[int, float, float]]) -> str:
    """The one-line reason of an :class:`AmplitudeGap` (``spans``: side, start, stop [m])."""
    where = " and ".join(
        f"y = {_mm(start)}..{_mm(stop)} mm (delta_r {'<=' if side > 0 else '>='} 0)" for side, start, stop in spans
    )
    return (
        f"no oscillation of this amplitude (EN 15302 method A): delta_r does not restore the wheelset at {where}, "
        f"so every motion turns back before that band or runs past it, and amplitudes {_mm(low)} to {_mm(high)} mm "
        "have no kinematic wavelength"
    )


def _mm(value: float) -> str:
    """A length [m] in mm with 3 decimals, or ``"end"`` where it is NaN (no numpy reprs)."""
    return "end" if not np.isfinite(value) else f"{float(value) * 1e3:.3f}"


@dataclass(frozen=True, slots=True)
class ConicityResult:
    """The equivalent conicity at each amplitude, with a status and a reason where it is NaN.

    Attributes
    ----------
    amplitude : ndarray of shape (n,)
        Amplitudes asked for. [m]
    conicity : ndarray of shape (n,)
        ``tan(gamma_e)``; NaN where ``status`` is not 0. [1]
    status : ndarray of int of shape (n,)
        A code of :data:`STATUS`: 0 computed, 1 amplitude not positive, 2 beyond the table's
        y range, 3 no motion has this amplitude (``delta_r`` not restoring).
    reason : tuple of str
        One line per amplitude saying why ``conicity`` is NaN; ``""`` where it is computed.
    method : str
        ``"A"``, ``"B"`` or ``"C"``.
    """

    amplitude: np.ndarray
    conicity: np.ndarray
    status: np.ndarray
    reason: tuple[str, ...]
    method: str

    def nan_summary(self) -> str:
        """The reasons of the NaN amplitudes in one line, runs of one reason merged; ``""`` if none.

        For instance ``"NaN at 2.8 to 4.6 mm: no oscillation of this amplitude ...; NaN at
        7.4 mm: amplitude 7.400 mm is beyond ..."``.
        """
        runs: list[list] = []
        for amplitude, reason in zip(self.amplitude, self.reason, strict=True):
            if not reason:
                runs.append([])
            elif runs and runs[-1] and runs[-1][-1] == reason:
                runs[-1][1] = amplitude
            else:
                runs.append([amplitude, amplitude, reason])
        parts = []
        for first, last, reason in (run for run in runs if run):
            where = f"{first * 1e3:g}" if first == last else f"{first * 1e3:g} to {last * 1e3:g}"
            parts.append(f"NaN at {where} mm: {reason}")
        return "; ".join(parts)


class DeltaR:
    """A piecewise-linear rolling-radius difference ``delta_r(y)`` and its exact integral.

    Parameters
    ----------
    y : ndarray of shape (n,)
        Increasing lateral displacements; a jump is two points 1 um apart. [m]
    delta_r : ndarray of shape (n,)
        Rolling-radius difference at ``y``. [m]

    Attributes
    ----------
    y0 : float
        The centred position, where ``delta_r`` crosses zero from negative to positive
        (the crossing nearest ``y = 0``). [m]
    top_energy : float
        The highest ``S`` whose motion stays inside the samples on both sides. [m2]
    gaps : tuple of AmplitudeGap
        The amplitudes no motion has, where ``delta_r`` stops restoring; increasing.
    """

    def __init__(self, y: np.ndarray, delta_r: np.ndarray) -> None:
        order = np.argsort(y, kind="stable")
        self.y = np.asarray(y, dtype=np.float64)[order]
        self.delta_r = np.asarray(delta_r, dtype=np.float64)[order]
        if self.y.size < 2:
            raise ValueError(
                f"delta_r has {self.y.size} sample(s) with a value (it is NaN where a wheel does not touch), "
                "too few for a centred position; check the profiles and the y grid"
            )
        if np.any(np.diff(self.y) <= 0):
            repeated = float(self.y[int(np.flatnonzero(np.diff(self.y) <= 0)[0])])
            raise ValueError(f"delta_r samples must have distinct y; y = {_mm(repeated)} mm repeats")
        self.y0 = self._zero()
        self._s_nodes = self._integral_nodes()
        self._walks = {side: self._walk(side) for side in (-1, +1)}
        self.top_energy = min(float(highest[-1]) if highest.size else 0.0 for _, highest in self._walks.values())
        self.gaps = self._amplitude_gaps()

    def __call__(self, y: np.ndarray) -> np.ndarray:
        """``delta_r`` at ``y`` (linear between samples). [m]"""
        return np.interp(y, self.y, self.delta_r)

    def _zero(self) -> float:
        sign = np.sign(self.delta_r)
        crossings = np.flatnonzero((sign[:-1] <= 0) & (sign[1:] > 0))
        if crossings.size == 0:
            raise ValueError(
                f"delta_r does not change sign from negative to positive over y = {_mm(self.y[0])}.."
                f"{_mm(self.y[-1])} mm (it runs from {float(self.delta_r.min()) * 1e3:.4f} to "
                f"{float(self.delta_r.max()) * 1e3:.4f} mm): no centred position; check the profiles and the y grid"
            )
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

    def _part(self, i, side: int) -> tuple[np.ndarray, np.ndarray]:
        """The offsets ``h`` from ``y[i]`` of segment(s) ``i`` that lie on ``side`` of ``y0``: ``(low, high)``. [m]"""
        width = self.y[i + 1] - self.y[i]
        offset = self.y0 - self.y[i]
        holds_y0 = (offset >= 0.0) & (offset <= width)  # the segment holding y0 counts from y0 on
        return np.where(holds_y0 & (side > 0), offset, 0.0), np.where(holds_y0 & (side < 0), offset, width)

    def _walk(self, side: int) -> tuple[np.ndarray, np.ndarray]:
        """Segments on ``side`` of ``y0`` in the order a motion meets them, and the running maximum of ``S``.

        The maximum is exact: ``S`` is quadratic on each segment and peaks inside one where
        ``delta_r`` falls through zero. [m2]
        """
        start = int(np.clip(np.searchsorted(self.y, self.y0, side="right") - 1, 0, self.y.size - 2))
        order = np.arange(start, self.y.size - 1) if side > 0 else np.arange(start, -1, -1)
        width = self.y[order + 1] - self.y[order]
        low, high = np.zeros(order.size), width.copy()
        if order.size:  # the segment holding y0 counts from y0 on
            low[0], high[0] = self._part(start, side)
        ends = [self._integral_from_nodes(self.y[order] + h, self._s_nodes) for h in (low, high)]
        d0, d1 = self.delta_r[order], self.delta_r[order + 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            h = np.where((d0 > 0) & (d1 < 0), d0 / (d0 - d1) * width, np.nan)
        inside = (h > low) & (h < high)  # S peaks where delta_r crosses zero inside the segment
        highest = np.maximum(*ends)
        highest[inside] = np.maximum(highest[inside], self._s_nodes[order][inside] + 0.5 * d0[inside] * h[inside])
        return order, np.maximum.accumulate(highest)

    def _turning_point(self, energy, side: int):
        """The first ``y`` on ``side`` (-1 left, +1 right) of ``y0`` where ``S = energy``. [m]

        ``energy`` a float or an array (then an array of the same shape). The segment is the
        first whose running maximum of ``S`` reaches ``energy``; ``S`` is quadratic on it, so
        the point is the root of a quadratic there, the one met first. NaN if ``S`` never
        reaches ``energy`` inside the samples.
        """
        order, highest = self._walks[side]
        energy = np.asarray(energy, dtype=np.float64)
        if highest.size == 0:
            return np.full(energy.shape, np.nan)[()]
        reached = energy <= highest[-1]
        i = order[np.minimum(np.searchsorted(highest, energy, side="left"), highest.size - 1)]
        width = self.y[i + 1] - self.y[i]
        low, high = self._part(i, side)
        d0 = self.delta_r[i]
        half_curvature = 0.5 * (self.delta_r[i + 1] - d0) / width
        roots = _quadratic_roots(half_curvature, d0, self._s_nodes[i] - energy)
        slack = 1e-12 * width
        kept = [np.where((low - slack <= h) & (h <= high + slack), np.clip(h, low, high), np.nan) for h in roots]
        with np.errstate(invalid="ignore", divide="ignore"):
            # No root: the energy at the segment's peak, lost to rounding; the peak itself.
            peak = np.where(half_curvature < 0, -d0 / (2.0 * half_curvature), high if side > 0 else low)
        first = np.fmin(*kept) if side > 0 else np.fmax(*kept)
        first = np.where(np.isnan(first), np.clip(peak, low, high), first)
        return np.where(reached, self.y[i] + first, np.nan)[()]

    def amplitude(self, energy):
        """Half the distance between the turning points of the motion of ``energy`` (float or array). [m]"""
        return 0.5 * (self._turning_point(energy, +1) - self._turning_point(energy, -1))

    def max_amplitude(self) -> float:
        """Largest amplitude the samples support (the motion must stay inside them). [m]"""
        return self.amplitude(self.top_energy * (1 - _ENERGY_STEP))

    def _peaks(self, side: int) -> list[tuple[float, float, float]]:
        """The peaks of ``S`` on ``side`` of ``y0`` higher than every ``S`` before them.

        Walking away from ``y0``, ``S`` rises where ``delta_r`` restores (``side * delta_r >
        0``) and falls where it does not; a peak is where ``delta_r`` stops restoring.

        Returns
        -------
        list of (y_peak, energy, y_restoring)
            Where ``delta_r`` stops restoring [m], ``S`` there [m2], and where it restores
            again (NaN: not before the table's end) [m].
        """
        ys = self.y[self.y > self.y0] if side > 0 else self.y[self.y < self.y0][::-1]
        push = side * self(ys)
        peaks, highest = [], 0.0
        for k in np.flatnonzero((push[:-1] > 0) & (push[1:] <= 0)):
            y_peak = float(ys[k] + push[k] / (push[k] - push[k + 1]) * (ys[k + 1] - ys[k]))
            energy = float(self.integral(np.array([y_peak]))[0])
            if energy <= highest:
                continue  # in the shadow of an earlier, higher peak: no motion turns here
            highest = energy
            again = np.flatnonzero(push[k + 1 :] > 0)
            y_again = np.nan
            if again.size:
                j = k + 1 + int(again[0])
                y_again = float(ys[j - 1] + push[j - 1] / (push[j - 1] - push[j]) * (ys[j] - ys[j - 1]))
            peaks.append((y_peak, energy, y_again))
        return peaks

    def _amplitude_gaps(self) -> tuple[AmplitudeGap, ...]:
        """Where the amplitude jumps with the energy: the peaks of ``S`` below the top energy."""
        by_energy: dict[float, list[tuple[int, float, float]]] = {}
        for side in (-1, +1):
            for y_peak, energy, y_again in self._peaks(side):
                if energy >= self.top_energy * (1 - _ENERGY_STEP):
                    continue  # the motion of this energy leaves the table anyway
                match = next((e for e in by_energy if abs(e - energy) <= 1e-9 * energy), energy)
                span = (side, y_peak, y_again) if side > 0 else (side, y_again, y_peak)
                by_energy.setdefault(match, []).append(span)
        gaps = []
        for energy in sorted(by_energy):
            low = float(self.amplitude(energy * (1 - _ENERGY_STEP)))
            high = float(self.amplitude(energy * (1 + _ENERGY_STEP)))
            spans = sorted(by_energy[energy], key=lambda span: span[1] if np.isfinite(span[1]) else -np.inf)
            gaps.append(
                AmplitudeGap(
                    low, high, energy, tuple((start, stop) for _, start, stop in spans), _gap_reason(low, high, spans)
                )
            )
        return tuple(gaps)


def _quadratic_roots(a, b, c) -> tuple[np.ndarray, np.ndarray]:
    """The two real roots of ``a h^2 + b h + c`` elementwise (stable form), NaN where there are fewer.

    Linear where ``a`` vanishes against ``b`` (one root, or none if ``b`` is 0 too).
    """
    a, b, c = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (a, b, c)))
    linear = (np.abs(a) * 1e12 < np.abs(b)) | (a == 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        discriminant = b * b - 4.0 * a * c
        q = -0.5 * (b + np.copysign(np.sqrt(np.where(discriminant < 0.0, np.nan, discriminant)), b))
        first = np.where(linear, np.where(b != 0.0, -c / b, np.nan), np.where(q != 0.0, q / a, 0.0))
        second = np.where(linear | (q == 0.0), np.nan, c / q)
    return first, second


def _beyond_table(dr: DeltaR, amplitude: float, reach: float) -> str:
    return (
        f"amplitude {_mm(amplitude)} mm is beyond what the table supports ({_mm(reach)} mm: the motion must stay "
        f"inside y = {_mm(dr.y[0])}..{_mm(dr.y[-1])} mm); widen the y grid"
    )


def _method_a(dr: DeltaR, amplitudes: np.ndarray) -> list[tuple[float, int, str]]:
    """Method A at each amplitude: rows ``(tan(gamma_e), status, reason)``.

    The energies of the motions are split at the peaks of ``S`` (:attr:`DeltaR.gaps`);
    within each piece the amplitude grows continuously with the energy, and every ``y``
    strictly between the turning points has ``S(y) < C``. The energies of all amplitudes
    are found together (:func:`_energies_of_amplitudes`). Where ``delta_r`` is about 0 at a
    turning point the amplitude can run over a band within the energy's last digits: an
    amplitude in such a band has no resolvable motion (status 3).
    """
    rows: list[tuple[float, int, str] | None] = [None] * len(amplitudes)
    reach = dr.max_amplitude()
    solved, lows, highs = [], [], []
    for n, amplitude in enumerate(amplitudes):
        if not amplitude > 0:
            rows[n] = np.nan, 1, f"amplitude {amplitude * 1e3:g} mm is not positive; give amplitudes > 0"
            continue
        if not amplitude < reach:
            rows[n] = np.nan, 2, _beyond_table(dr, amplitude, reach)
            continue
        low, high = 1e-30, dr.top_energy * (1 - _ENERGY_STEP)
        for gap in dr.gaps:
            if amplitude <= gap.low:
                high = gap.energy * (1 - _ENERGY_STEP)
                break
            if amplitude < gap.high:
                rows[n] = np.nan, 3, gap.reason
                break
            low = gap.energy * (1 + _ENERGY_STEP)
        if rows[n] is None:
            solved.append(n)
            lows.append(low)
            highs.append(high)
    if not solved:
        return rows
    wanted = np.asarray(amplitudes, dtype=np.float64)[solved]
    energies = _energies_of_amplitudes(dr, wanted, np.array(lows), np.array(highs))
    left, right = dr._turning_point(energies, -1), dr._turning_point(energies, +1)
    integrals = _period_integrals(dr, energies, left, right)
    for n, amplitude, reached, integral in zip(solved, wanted, 0.5 * (right - left), integrals, strict=True):
        if abs(reached - amplitude) > _AMPLITUDE_RESOLUTION * amplitude:
            rows[n] = np.nan, 3, (
                f"no oscillation of this amplitude resolved (EN 15302 method A): energies equal to the last digit "
                f"give amplitudes {reached * 1e3:.6f} and {amplitude * 1e3:.6f} mm and none between (delta_r about "
                "0 at a turning point)"
            )  # fmt: skip
        else:
            rows[n] = float((np.pi / integral) ** 2), 0, ""
    return rows


def _energies_of_amplitudes(dr: DeltaR, amplitudes: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """The energies ``C`` in ``(low, high)`` whose motions have ``amplitudes`` [m], to 1e-14 relative. [m2]

    Regula falsi with the Illinois modification (an end kept twice running has its value
    halved), elementwise, in ``u = sqrt(C)``, in which a cone's amplitude is linear: ``A``
    grows continuously with ``C`` on each bracket, a piece between two amplitude gaps, but
    it can rise steeply where ``delta_r`` is about 0 at a turning point. The bracket closes
    to 1e-14; of its two ends the one whose amplitude is nearer is returned.
    """
    u_low, u_high = np.sqrt(low), np.sqrt(high)
    excess_low, excess_high = dr.amplitude(low) - amplitudes, dr.amplitude(high) - amplitudes
    f_low, f_high = excess_low, excess_high  # the values regula falsi uses (Illinois halves them)
    moved = np.zeros(amplitudes.size)  # the end replaced last: -1 the low one, +1 the high one
    for _ in range(_MAX_FALSI_STEPS):
        closed = (u_high - u_low <= 0.5e-14 * u_high) | (excess_low == 0.0) | (excess_high == 0.0)
        if closed.all():
            break
        with np.errstate(invalid="ignore", divide="ignore"):
            following = u_high - f_high * (u_high - u_low) / (f_high - f_low)
        outside = ~((following > u_low) & (following < u_high))
        following = np.where(outside, 0.5 * (u_low + u_high), following)
        excess = dr.amplitude(following * following) - amplitudes
        below = (excess < 0.0) & ~closed
        above = ~below & ~closed
        f_high = np.where(below & (moved < 0), 0.5 * f_high, f_high)
        f_low = np.where(above & (moved > 0), 0.5 * f_low, f_low)
        u_low, f_low = np.where(below, following, u_low), np.where(below, excess, f_low)
        u_high, f_high = np.where(above, following, u_high), np.where(above, excess, f_high)
        excess_low, excess_high = np.where(below, excess, excess_low), np.where(above, excess, excess_high)
        moved = np.where(below, -1.0, np.where(above, 1.0, moved))
    u = np.where(np.abs(excess_low) <= np.abs(excess_high), u_low, u_high)
    return u * u


def _period_integrals(dr: DeltaR, energies: np.ndarray, y1: np.ndarray, y2: np.ndarray) -> np.ndarray:
    """``I = int_{y1}^{y2} dy / sqrt(C - S(y))`` between the turning points of the motions of energies ``C``. [1]

    With ``y = y_m - A cos(t)`` the integrand ``A sin(t) / sqrt(C - S(y))`` has no
    singularity at the turning points (``C - S`` vanishes there like ``t^2``) and is
    analytic between the nodes of ``delta_r`` (``S`` is quadratic there), so Gauss-Legendre
    on each piece between them converges fast: :data:`_GAUSS_POINTS` points per piece agree
    with 32 to 6e-10 over the EN 15302 amplitudes of S1002 on 60E1 1:40 and 54E1 1:20, the
    wear-simulation pair and the averaged measured wheel (a midpoint rule of 20,000 points
    over the whole motion: 4e-9). A node within 1e-9 A of a turning point bounds no piece:
    rounding would put ``C - S`` below 0 in it. All motions' pieces are evaluated together.
    """
    mid, half = 0.5 * (y1 + y2), 0.5 * (y2 - y1)
    inside = (dr.y[None, :] > (y1 + 1e-9 * half)[:, None]) & (dr.y[None, :] < (y2 - 1e-9 * half)[:, None])
    lowers, uppers, owners = [], [], []
    for n in range(energies.size):
        angles = np.arccos(np.clip((mid[n] - dr.y[inside[n]]) / half[n], -1.0, 1.0))
        bounds = np.concatenate([[0.0], angles, [np.pi]])
        lowers.append(bounds[:-1])
        uppers.append(bounds[1:])
        owners.append(np.full(bounds.size - 1, n))
    lower, upper, owner = (np.concatenate(parts) for parts in (lowers, uppers, owners))
    centre, width = 0.5 * (upper + lower), 0.5 * (upper - lower)
    t = centre[:, None] + width[:, None] * _GAUSS_NODES[None, :]
    y = mid[owner, None] - half[owner, None] * np.cos(t)
    remaining = np.maximum(energies[owner, None] - dr.integral(y.ravel()).reshape(y.shape), 1e-300)
    pieces = np.sum(width[:, None] * _GAUSS_WEIGHTS[None, :] * half[owner, None] * np.sin(t) / np.sqrt(remaining), 1)
    return np.bincount(owner, weights=pieces, minlength=energies.size)


def _outside_window(dr: DeltaR, amplitude: float) -> tuple[float, int, str] | None:
    """NaN and the reason where ``y0 +- amplitude`` leaves the table (methods B and C)."""
    if not amplitude > 0:
        return np.nan, 1, f"amplitude {amplitude * 1e3:g} mm is not positive; give amplitudes > 0"
    if dr.y0 - amplitude < dr.y[0] or dr.y0 + amplitude > dr.y[-1]:
        return (
            np.nan,
            2,
            (
                f"y0 +- amplitude = {_mm(dr.y0 - amplitude)}..{_mm(dr.y0 + amplitude)} mm leaves the table's "
                f"y = {_mm(dr.y[0])}..{_mm(dr.y[-1])} mm; widen the y grid"
            ),
        )
    return None


def _method_b(dr: DeltaR, amplitude: float) -> tuple[float, int, str]:
    outside = _outside_window(dr, amplitude)
    if outside is not None:
        return outside
    y = np.linspace(dr.y0 - amplitude, dr.y0 + amplitude, 2001)
    return float(np.polyfit(y, dr(y), 1)[0] / 2.0), 0, ""


def _method_c(dr: DeltaR, amplitude: float) -> tuple[float, int, str]:
    outside = _outside_window(dr, amplitude)
    if outside is not None:
        return outside
    t = (np.arange(_QUADRATURE_POINTS) + 0.5) * 2 * np.pi / _QUADRATURE_POINTS
    values = dr(dr.y0 + amplitude * np.sin(t)) * np.sin(t)
    return float(values.sum() * (2 * np.pi / _QUADRATURE_POINTS) / (2 * np.pi * amplitude)), 0, ""


def _each(method):
    """A method of one amplitude, as a method of several: its rows, one per amplitude."""
    return lambda dr, amplitudes: [method(dr, float(amplitude)) for amplitude in amplitudes]


_METHODS = {"A": _method_a, "B": _each(_method_b), "C": _each(_method_c)}


def delta_r_function(table: xr.Dataset) -> DeltaR:
    """``delta_r(y)`` at psi = 0 of a contact table, switching at the refined jumps.

    Raises
    ------
    ValueError
        If the table has no ``psi = 0`` column.
    """
    if not np.any(np.isclose(table["psi"].values, 0.0, rtol=0, atol=1e-12)):
        raise ValueError("equivalent conicity needs a psi = 0 column in the table")
    column = _psi0_column(table)
    delta_r = column["delta_r"]
    ok = np.isfinite(delta_r)
    y, delta_r = table["y"].values[ok], delta_r[ok]
    radii = {}
    for side, active, radius in zip(_SIDES, column["active"], column["rolling_radius"], strict=True):
        radii[side] = radius[ok][np.arange(y.size), np.clip(active[ok], 0, None)]
    extra_y, extra_dr = [], []
    for y_jump, radius_of in _jump_events(column):
        for offset, half in ((-0.5e-6, 0), (0.5e-6, 1)):
            left, right = (radius_of[side][half] if side in radius_of else float(np.interp(y_jump, y, radii[side]))
                           for side in _SIDES)  # fmt: skip
            extra_y.append(y_jump + offset)
            extra_dr.append(left - right)
    keep = np.ones(y.size, dtype=bool)
    for value in extra_y:  # a node closer than the jump points would break monotone y
        keep &= np.abs(y - value) > 0.25e-6
    return DeltaR(np.concatenate([y[keep], extra_y]), np.concatenate([delta_r[keep], extra_dr]))


#: The variables of a table that :func:`delta_r_function` reads.
DELTA_R_VARIABLES = ("delta_r", "active", "rolling_radius", "jump_y", "jump_rolling_radius_before",
                     "jump_rolling_radius_after")  # fmt: skip
_SIDES = ("left", "right")


def _psi0_column(table: xr.Dataset) -> dict[str, np.ndarray]:
    """The :data:`DELTA_R_VARIABLES` of the table's psi = 0 column, as arrays with the side first (left, right).

    Read from the Variables: selecting on the Dataset builds indexes and costs ten times as much.
    """
    psi = int(np.argmin(np.abs(table["psi"].values)))
    sides = [list(table.indexes["side"]).index(side) for side in _SIDES]
    column = {}
    for name in DELTA_R_VARIABLES:
        variable = table.variables[name].isel(psi=psi)
        column[name] = variable.transpose("side", ...).values[sides] if "side" in variable.dims else variable.values
    return column


def _jump_events(column: dict[str, np.ndarray]) -> list[tuple[float, dict[str, tuple[float, float]]]]:
    """The jumps of a psi column in y order, those of the two wheels within 2 um merged.

    Each is ``(y, {side: (rolling radius before, after)})`` [m]. A jump of one wheel moves
    the wheelset's roll, and the other wheel's contact may jump with it, at the same y.
    """
    found = []
    for n, side in enumerate(_SIDES):
        jumps = column["jump_y"][n]
        before, after = column["jump_rolling_radius_before"][n], column["jump_rolling_radius_after"][n]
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


def conicity_result(table, amplitude, method: str = "A") -> ConicityResult:
    """Equivalent conicity at one or more amplitudes, with a status and reason for each NaN.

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
    ConicityResult
        ``conicity`` [1], ``status`` (:data:`STATUS`) and ``reason`` per amplitude, in the
        order given.

    Raises
    ------
    ValueError
        An unknown ``method``, a table without a psi = 0 column, or a ``delta_r`` with no
        centred position.

    Examples
    --------
    A ``delta_r`` that stops restoring between 2 and 3 mm has no motion of amplitude 3 mm:

    >>> y = np.linspace(-0.01, 0.01, 2001)
    >>> dr = DeltaR(y, 0.1 * (y - 0.003 * np.sign(y) * (np.abs(y) > 0.002)))
    >>> result = conicity_result(dr, [0.001, 0.003])
    >>> result.status.tolist(), result.reason[1][:44]
    ([0, 3], 'no oscillation of this amplitude (EN 15302 m')
    """
    if method not in _METHODS:
        raise ValueError(f"method={str(method)!r}; use one of {', '.join(sorted(_METHODS))}")
    dr = table if isinstance(table, DeltaR) else delta_r_function(table)
    amplitudes = np.atleast_1d(np.asarray(amplitude, dtype=np.float64))
    rows = _METHODS[method](dr, amplitudes)
    return ConicityResult(
        amplitude=amplitudes,
        conicity=np.array([row[0] for row in rows], dtype=np.float64),
        status=np.array([row[1] for row in rows], dtype=np.int64),
        reason=tuple(row[2] for row in rows),
        method=method,
    )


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
        ``tan(gamma_e)`` [1]; NaN where the table is too narrow for the amplitude, or where
        no motion has the amplitude (method A, ``delta_r`` not restoring); the reasons are
        in :func:`conicity_result`.

    Examples
    --------
    >>> cone = DeltaR(np.linspace(-0.01, 0.01, 201), 2 * 0.05 * np.linspace(-0.01, 0.01, 201))
    >>> round(equivalent_conicity(cone, 0.003), 9)
    0.05
    """
    values = conicity_result(table, amplitude, method).conicity
    return float(values[0]) if np.ndim(amplitude) == 0 else values
