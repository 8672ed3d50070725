"""Track layout: straight sections and circular curves with clothoid transitions and cant.

A :class:`Track` is a list of sections run one after another from distance 0. A
:class:`Curve` of signed radius (+ turns left) has a circular arc of ``length`` with its
``cant`` (superelevation of the outer rail [m]), entered and left through clothoids of
``transition`` length each, over which curvature and cant change linearly. The models read
the track as samples every ``step`` metres of curvature, track roll angle (cant plus cross
level, in the Rx sense of ``docs/conventions.md``: positive lifts the left rail) and lateral
alignment (:meth:`Track.sampled`). Beyond the last section the track stays as it ends.

Track irregularities: lateral alignment and cross level [m] read from a measured file
(:meth:`Irregularities.from_csv`) or generated with a seed from one-sided power spectral
densities (:meth:`Irregularities.from_psd`, e.g. the rational form :func:`rational_psd` or
the ORE B176 high-level alignment spectrum :func:`erri_b176_alignment_psd`), added to the
design geometry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["Straight", "Curve", "Track", "Irregularities", "rational_psd", "erri_b176_alignment_psd"]


def rational_psd(amplitude: float, omega_c: float, omega_r: float):
    """``S(Omega) = A Omega_c^2 / ((Omega^2 + Omega_r^2) (Omega^2 + Omega_c^2))`` [m2 / (rad/m)].

    The form of the ORE B176 / ERRI alignment and vertical-level spectra; ``amplitude``
    ``A`` [m2 rad/m] and the break frequencies ``omega_c``, ``omega_r`` [rad/m] are the
    caller's. :func:`erri_b176_alignment_psd` gives the bundled standard constants.
    """
    if not (amplitude > 0 and omega_c > 0 and omega_r >= 0):
        raise ValueError("rational_psd needs amplitude > 0, omega_c > 0 and omega_r >= 0 (SI: m2 rad/m, rad/m)")

    def psd(omega):
        omega = np.asarray(omega, dtype=float)
        return amplitude * omega_c**2 / ((omega**2 + omega_r**2) * (omega**2 + omega_c**2))

    return psd


ERRI_B176_ALIGNMENT = {"high": (6.125e-7, 0.8246, 0.0206)}
"""ORE B176 alignment spectrum constants ``(A [m2 rad/m], Omega_c, Omega_r [rad/m])`` by level.

"high" is the ORE B176 high level (poor track). Checked against the spectrum the GENSYS track
manual tabulates for "ORE B176 high level" (program TRC_IPSD, PSD_LAT, in m2/(1/m) against
1/m; http://www.gensys.se/doc_html/trc_ipsd.html): ``2 pi S(2 pi f)`` reproduces its values
at 0.02, 0.1, 0.2 and 100 1/m to 1e-5. The low level is not bundled: no citable source of
its constants was found.
"""


def erri_b176_alignment_psd(level: str = "high"):
    """The ORE B176 lateral alignment spectrum of ``level`` as a :func:`rational_psd`.

    High level: 1.21 mm rms of alignment between 3 and 25 m wavelength, 3.53 mm between 3
    and 150 m. Constants and their source: :data:`ERRI_B176_ALIGNMENT`.
    """
    if level not in ERRI_B176_ALIGNMENT:
        raise ValueError(f"ORE B176 alignment level {level!r} is not bundled; use one of "
                         f"{sorted(ERRI_B176_ALIGNMENT)} or rational_psd(A, omega_c, omega_r)")  # fmt: skip
    return rational_psd(*ERRI_B176_ALIGNMENT[level])


@dataclass(frozen=True, slots=True)
class Straight:
    """Straight track of ``length`` [m]."""

    length: float

    def __post_init__(self):
        if not self.length > 0.0:
            raise ValueError(f"Straight length must be > 0 m, got {self.length}")

    @property
    def total_length(self) -> float:
        """[m]"""
        return self.length


@dataclass(frozen=True, slots=True)
class Curve:
    """Circular curve with clothoid transitions.

    Attributes
    ----------
    radius : float
        Signed radius, + for a curve to the left. [m]
    length : float
        Length of the circular arc. [m]
    cant : float
        Superelevation of the outer rail on the arc (>= 0). [m]
    transition : float
        Length of each clothoid (entry and exit); curvature and cant ramp linearly. [m]
    """

    radius: float
    length: float
    cant: float = 0.0
    transition: float = 0.0

    def __post_init__(self):
        if not abs(self.radius) > 0.0 or not math.isfinite(self.radius):
            raise ValueError(f"Curve radius must be finite and non-zero (+ turns left), got {self.radius}")
        if not self.length >= 0.0 or not self.transition >= 0.0 or self.length + self.transition <= 0.0:
            raise ValueError(f"Curve length and transition must be >= 0 m and not both 0: {self.length}, "
                             f"{self.transition}")  # fmt: skip
        if not 0.0 <= self.cant < 0.3:
            raise ValueError(f"Curve cant is the outer rail's superelevation in m (0 to 0.3), got {self.cant}")

    @property
    def total_length(self) -> float:
        """Arc plus both transitions. [m]"""
        return self.length + 2.0 * self.transition


@dataclass(frozen=True, slots=True)
class Irregularities:
    """Measured lateral alignment and cross level along the track.

    Attributes
    ----------
    distance : ndarray
        Increasing distance along the track. [m]
    alignment : ndarray
        Lateral shift of both rails, + to the left. [m]
    cross_level : ndarray
        Height of the left rail above the right one. [m]
    """

    distance: np.ndarray
    alignment: np.ndarray
    cross_level: np.ndarray

    def __post_init__(self):
        d = np.asarray(self.distance, dtype=float)
        if d.ndim != 1 or d.size < 2 or np.any(np.diff(d) <= 0):
            raise ValueError("irregularity distances must be a 1-D increasing array of at least 2 values")
        for name in ("alignment", "cross_level"):
            if np.shape(getattr(self, name)) != d.shape or not np.all(np.isfinite(getattr(self, name))):
                raise ValueError(f"irregularity {name} must be finite and shaped like distance {d.shape}")

    @classmethod
    def from_psd(
        cls,
        length: float,
        alignment_psd,
        cross_level_psd=None,
        *,
        seed: int = 0,
        step: float = 0.25,
        wavelengths: tuple[float, float] = (3.0, 150.0),
    ) -> Irregularities:
        """Irregularities with the given one-sided spectra: cosines of random phase.

        ``y(s) = sum_k sqrt(2 S(Omega_k) dOmega) cos(Omega_k s + phi_k)`` over the spatial
        frequencies ``Omega_k = k dOmega`` (``dOmega = 2 pi / L``, ``L`` the generated length)
        inside the ``wavelengths`` band [m], summed by an inverse FFT; the phases come from
        ``numpy.random.default_rng(seed)``, so a seed gives the same track every time. The
        signal is periodic over ``L`` and its mean square is exactly ``sum_k S(Omega_k)
        dOmega``, the spectrum's integral over the band.

        Parameters
        ----------
        length : float
            Track length to cover (rounded up to an even number of steps). [m]
        alignment_psd, cross_level_psd : callable
            ``S(Omega)`` [m2 / (rad/m)] of the lateral alignment and of the cross level
            (height of the left rail above the right one); no cross level if None.
        """
        short, long = wavelengths
        if not (0 < short < long) or not length > 0 or not 0 < step < short / 2:
            raise ValueError("from_psd needs length > 0, 0 < wavelengths[0] < wavelengths[1] and 0 < step < "
                             "wavelengths[0] / 2 (m)")  # fmt: skip
        count = 2 * math.ceil(length / step / 2)
        spacing = 2 * np.pi / (count * step)
        omega = spacing * np.arange(count // 2 + 1)
        band = (omega >= 2 * np.pi / long) & (omega <= 2 * np.pi / short)
        band[[0, -1]] = False  # no mean and no Nyquist term
        rng = np.random.default_rng(seed)
        signals = []
        for psd in (alignment_psd, cross_level_psd):
            phases = rng.uniform(0.0, 2 * np.pi, omega.size)
            if psd is None:
                signals.append(np.zeros(count))
                continue
            amplitude = np.zeros(omega.size)
            amplitude[band] = np.sqrt(2.0 * np.asarray(psd(omega[band]), dtype=float) * spacing)
            signals.append(np.fft.irfft(0.5 * count * amplitude * np.exp(1j * phases), n=count))
        return cls(step * np.arange(count), signals[0], signals[1])

    @classmethod
    def from_csv(cls, path: str | Path) -> Irregularities:
        """Read a CSV with columns ``distance,alignment,cross_level`` in metres (header line)."""
        path = Path(path)
        try:
            data = np.genfromtxt(path, delimiter=",", names=True)
        except OSError as error:
            raise FileNotFoundError(f"{path}: cannot read the irregularity file ({error})") from error
        missing = {"distance", "alignment", "cross_level"} - set(data.dtype.names or ())
        if missing:
            raise ValueError(f"{path}: missing column(s) {sorted(missing)}; the header must name "
                             "distance,alignment,cross_level (metres)")  # fmt: skip
        return cls(data["distance"], data["alignment"], data["cross_level"])


@dataclass(frozen=True)
class Track:
    """Track sections from distance 0, with optional irregularities.

    Attributes
    ----------
    sections : list of Straight or Curve
    irregularities : Irregularities or None
    rail_distance : float
        Lateral distance of the rails' contact points, for cant angles. [m]
    """

    sections: list = field(default_factory=lambda: [Straight(1000.0)])
    irregularities: Irregularities | None = None
    rail_distance: float = 1.5

    def __post_init__(self):
        if not self.sections:
            raise ValueError("a Track needs at least one section")
        for section in self.sections:
            if not isinstance(section, Straight | Curve):
                raise TypeError(f"track sections are Straight or Curve, got {section!r}")

    @property
    def length(self) -> float:
        """Total length of the sections. [m]"""
        return float(sum(section.total_length for section in self.sections))

    def design(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Curvature [m-1] and cant [m, signed: + lifts the left rail] at distances ``s``."""
        s = np.asarray(s, dtype=float)
        curvature = np.zeros_like(s)
        cant = np.zeros_like(s)
        start = 0.0
        for section in self.sections:
            if isinstance(section, Curve):
                kappa = 1.0 / section.radius
                height = -math.copysign(section.cant, section.radius)  # the outer rail goes up
                t, arc = section.transition, section.length
                knots = [start, start + t, start + t + arc, start + 2 * t + arc]
                ramp = np.interp(s, knots, [0.0, 1.0, 1.0, 0.0], left=0.0, right=0.0)
                curvature += kappa * ramp
                cant += height * ramp
            start += section.total_length
        return curvature, cant

    def sampled(self, step: float = 0.25, end: float | None = None) -> tuple[np.ndarray, float, float]:
        """Track samples for the kernels: ``(array (n, 3), start [m], step [m])``.

        Columns: curvature [m-1], track roll angle [rad], lateral alignment [m] (see the
        module docstring), from -10 m to ``end`` (default the track's length) + 10 m.
        """
        end = self.length if end is None else end
        s = np.arange(-10.0, end + 10.0 + step, step)
        curvature, cant = self.design(s)
        alignment = np.zeros_like(s)
        if self.irregularities is not None:
            irr = self.irregularities
            alignment = np.interp(s, irr.distance, irr.alignment, left=0.0, right=0.0)
            cant = cant + np.interp(s, irr.distance, irr.cross_level, left=0.0, right=0.0)
        roll = np.arcsin(np.clip(cant / self.rail_distance, -1.0, 1.0))
        return np.ascontiguousarray(np.stack([curvature, roll, alignment], axis=1)), float(s[0]), float(step)
