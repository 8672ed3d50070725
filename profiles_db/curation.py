"""Curation of profile points: refuse what is not a usable curve, then smooth and resample.

Repairs (:func:`drop_duplicates`, run by the readers before the checks and recorded in the
profile's ``transforms``): a point that repeats the point before it (closer than
:data:`DUPLICATE_DISTANCE`) is dropped.

Refusals (each a :class:`~profiles_db.errors.ProfileGeometryError` that names the source,
the line or point index and the fix): non-finite values, too few points, duplicated
points left in (:func:`check_geometry` called without :func:`drop_duplicates`), zig-zags
(the curve turning back on itself), backward steps (the curve running back laterally by
more than a threshold), loops and self-intersections.

Smoothing (:func:`smooth`) filters the profile in arc length with a *physical filter
wavelength*: a sinusoidal ripple of that wavelength keeps half its amplitude, longer
ones pass, shorter ones are removed (a penalised least-squares smoother, the discrete form
of a cubic smoothing spline, on samples resampled uniformly in arc length). Genuine kinks
(vertices where the curve turns much more sharply than around them, e.g. a tread cone
meeting a flange-root line) split the curve, so smoothing never rounds them off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from scipy.interpolate import CubicSpline
from scipy.linalg import solveh_banded

from .errors import ProfileGeometryError
from .profile import Profile

__all__ = [
    "MIN_POINTS",
    "DUPLICATE_DISTANCE",
    "MAX_TURN_ANGLE",
    "MAX_BACKSTEP",
    "MAX_ZIGZAG",
    "check_finite",
    "check_geometry",
    "drop_duplicates",
    "find_kinks",
    "smooth",
    "resample",
    "curvature",
    "SmoothedCurve",
    "smooth_curve",
    "sample_points",
]

#: Fewest points a profile may have.
MIN_POINTS = 5
#: Consecutive points closer than this are duplicates: the same point written twice. 1 nm is
#: a thousandth of a profilometer's resolution (about 1 um; the measured MiniProf files give
#: 0.1 um at most) and far above the rounding of the mm -> m conversion (1e-17 m at 0.1 m):
#: it merges repeats, never two measured points. [m]
DUPLICATE_DISTANCE = 1e-9
#: A vertex where the curve turns by more than this is a reversal. [rad]
MAX_TURN_ANGLE = np.deg2rad(150.0)
#: A reversal is a zig-zag when both its segments are longer than this; shorter ones are
#: measurement noise (MiniProf files hold reversals of up to 0.6 mm). [m]
MAX_ZIGZAG = 1e-3
#: Largest lateral run backwards (undercut flanks run back a little). [m]
MAX_BACKSTEP = 5e-3
#: A vertex is a kink when its turn exceeds this and 4 times the turns around it. [rad]
KINK_ANGLE = np.deg2rad(3.0)


def _where(source: str, index: int, lines: np.ndarray | None) -> str:
    if lines is not None and 0 <= index < len(lines):
        return f"{source}: line {int(lines[index])} (point {index})"
    return f"{source}: point {index}"


def check_finite(s: np.ndarray, z: np.ndarray, source: str, lines: np.ndarray | None = None) -> None:
    """Refuse NaN or infinite coordinates and profiles with fewer than ``MIN_POINTS``.

    Raises
    ------
    ProfileGeometryError
        Naming the first bad point and its file line.
    """
    bad = np.flatnonzero(~(np.isfinite(s) & np.isfinite(z)))
    if bad.size:
        i = int(bad[0])
        raise ProfileGeometryError(
            f"{_where(source, i, lines)}: coordinate is not finite ({s[i]}, {z[i]}); "
            f"{bad.size} such point(s) in all; remove them or fix the export"
        )
    if s.size < MIN_POINTS:
        raise ProfileGeometryError(
            f"{source}: only {s.size} point(s); a profile needs at least {MIN_POINTS} (the file may be truncated)"
        )


def drop_duplicates(
    s: np.ndarray,
    z: np.ndarray,
    lines: np.ndarray | None = None,
    *,
    tolerance: float = DUPLICATE_DISTANCE,
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, str | None]:
    """Drop the points that repeat the point before them.

    Parameters
    ----------
    s, z : ndarray of shape (n,)
        Points in file order. [m]
    lines : ndarray of shape (n,), optional
        File line of each point, for the note.
    tolerance : float
        A point closer than this to the last point kept is a repeat. [m]

    Returns
    -------
    s, z : ndarray of shape (m,)
        The points kept, the first of each run of repeats. [m]
    lines : ndarray of shape (m,) or None
        Their file lines.
    note : str or None
        For ``transforms``: how many points were dropped and where (file lines, else point
        indices); None if none was.

    Notes
    -----
    Only repeats are dropped: points that step back, zig-zag or loop stay, for
    :func:`check_geometry` to refuse.
    """
    step = np.hypot(np.diff(s), np.diff(z))
    if not np.any(step < tolerance):
        return s, z, lines, None
    keep = np.ones(s.size, dtype=bool)
    last = 0
    for i in range(1, s.size):  # compared with the last point kept: a slow creep is not a repeat
        if np.hypot(s[i] - s[last], z[i] - z[last]) < tolerance:
            keep[i] = False
        else:
            last = i
    dropped = np.flatnonzero(~keep)
    where = [int(lines[i]) for i in dropped] if lines is not None else dropped.tolist()
    shown = ", ".join(str(w) for w in where[:10]) + (f" and {len(where) - 10} more" if len(where) > 10 else "")
    note = (
        f"dropped {dropped.size} repeated point(s) (within {tolerance * 1e9:g} nm of the point before) at "
        f"{'file line' if lines is not None else 'point'}(s) {shown}"
    )
    return s[keep], z[keep], None if lines is None else lines[keep], note


def check_geometry(
    s: np.ndarray,
    z: np.ndarray,
    source: str,
    lines: np.ndarray | None = None,
    *,
    max_backstep: float = MAX_BACKSTEP,
    max_turn_angle: float = MAX_TURN_ANGLE,
    max_zigzag: float = MAX_ZIGZAG,
) -> None:
    """Refuse duplicated points, zig-zags, backward steps and self-intersections.

    Parameters
    ----------
    s, z : ndarray of shape (n,)
        Points ordered from the flange/gauge side to the field side. [m]
    source : str
        File or profile name for the messages.
    lines : ndarray of shape (n,), optional
        File line of each point.
    max_backstep : float
        Largest allowed lateral run backwards. [m]
    max_turn_angle : float
        Turn at one vertex beyond which the curve reverses. [rad]
    max_zigzag : float
        Length both segments of a reversal must exceed to be refused. [m]

    Raises
    ------
    ProfileGeometryError
        With the point index, its file line and the fix.
    """
    check_finite(s, z, source, lines)
    ds, dz = np.diff(s), np.diff(z)
    length = np.hypot(ds, dz)
    duplicate = np.flatnonzero(length < DUPLICATE_DISTANCE)
    if duplicate.size:
        i = int(duplicate[0]) + 1
        raise ProfileGeometryError(
            f"{_where(source, i, lines)}: duplicates the point before it "
            f"({duplicate.size} duplicate(s) in all); remove repeated rows (profiles_db.curation.drop_duplicates)"
        )
    cross = ds[:-1] * dz[1:] - dz[:-1] * ds[1:]
    dot = ds[:-1] * ds[1:] + dz[:-1] * dz[1:]
    turn = np.abs(np.arctan2(cross, dot))
    shorter = np.minimum(length[:-1], length[1:])
    zigzag = np.flatnonzero((turn > max_turn_angle) & (shorter > max_zigzag))
    if zigzag.size:
        i = int(zigzag[0]) + 1
        raise ProfileGeometryError(
            f"{_where(source, i, lines)}: the curve turns back on itself "
            f"({np.rad2deg(turn[i - 1]):.0f} deg over segments longer than "
            f"{max_zigzag * 1e3:g} mm); the points are out of order or "
            "noisy: sort them along the profile or remove the outlier"
        )
    retreat = np.maximum.accumulate(s) - s
    worst = int(np.argmax(retreat))
    if retreat[worst] > max_backstep:
        raise ProfileGeometryError(
            f"{_where(source, worst, lines)}: the curve runs back laterally by "
            f"{retreat[worst] * 1e3:.2f} mm (limit {max_backstep * 1e3:.1f} mm); points out of "
            "order, or two profiles in one file"
        )
    curve = shapely.LineString(np.column_stack([s, z]))
    if not curve.is_simple:
        i, j = _first_crossing(s, z)
        raise ProfileGeometryError(
            f"{source}: the curve crosses itself (segment after {_where('', i, lines).lstrip(': ')} "
            f"meets segment after {_where('', j, lines).lstrip(': ')}); remove the loop"
        )


def _first_crossing(s: np.ndarray, z: np.ndarray) -> tuple[int, int]:
    """Indices of the first pair of non-adjacent segments that intersect."""
    p0 = np.column_stack([s[:-1], z[:-1]])
    p1 = np.column_stack([s[1:], z[1:]])
    segments = shapely.linestrings(np.stack([p0, p1], axis=1))
    tree = shapely.STRtree(segments)
    pairs = tree.query(segments, predicate="intersects")
    pairs = pairs[:, np.abs(pairs[0] - pairs[1]) > 1]
    if pairs.shape[1] == 0:
        return -1, -1
    first = int(np.argmin(pairs.min(axis=0)))
    i, j = sorted(int(v) for v in pairs[:, first])
    return i, j


def _turn_angles(s: np.ndarray, z: np.ndarray) -> np.ndarray:
    ds, dz = np.diff(s), np.diff(z)
    return np.arctan2(ds[:-1] * dz[1:] - dz[:-1] * ds[1:], ds[:-1] * ds[1:] + dz[:-1] * dz[1:])


def find_kinks(s: np.ndarray, z: np.ndarray, kink_angle: float = KINK_ANGLE) -> np.ndarray:
    """Indices of the genuine kinks of a polyline.

    A vertex is a kink when its turn angle exceeds ``kink_angle`` and 4 times the mean
    absolute turn of the three vertices on either side (so a finely sampled tight arc is
    not a kink, but a corner is).

    Returns
    -------
    ndarray of int
        Vertex indices, increasing.
    """
    turn = np.abs(_turn_angles(s, z))
    kinks = []
    for k, angle in enumerate(turn):
        if angle <= kink_angle:
            continue
        around = np.concatenate([turn[max(0, k - 3) : k], turn[k + 1 : k + 4]])
        if around.size == 0 or angle > 4.0 * around.mean():
            kinks.append(k + 1)
    return np.array(kinks, dtype=int)


def _arc_length(s: np.ndarray, z: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(s), np.diff(z)))])


@dataclass(frozen=True)
class SmoothedCurve:
    """A profile as smoothing splines in arc length ``t``, one piece between kinks.

    Build it with :func:`smooth_curve`; evaluate positions, unit normals and curvature
    at any arc length.
    """

    breaks: np.ndarray
    pieces: tuple  # a CubicSpline per piece, of the (s, z) columns together

    @property
    def length(self) -> float:
        """Total arc length. [m]"""
        return float(self.breaks[-1])

    def _piece(self, t: np.ndarray, side: str) -> np.ndarray:
        return np.clip(np.searchsorted(self.breaks, t, side=side) - 1, 0, len(self.pieces) - 1)

    def evaluate(self, t: np.ndarray, derivative: int = 0, side: str = "right") -> tuple[np.ndarray, np.ndarray]:
        """``s`` and ``z`` (or their ``derivative``-th derivatives in ``t``) at arc length ``t``.

        At a kink (a break between pieces) ``side="right"`` evaluates the piece that starts
        there and ``side="left"`` the piece that ends there.
        """
        t = np.asarray(t, dtype=np.float64)
        piece = self._piece(t, side)
        s, z = np.empty_like(t), np.empty_like(t)
        for k, spline in enumerate(self.pieces):
            mask = piece == k
            s[mask], z[mask] = spline(t[mask], derivative).T
        return s, z

    def curvature(self, t: np.ndarray) -> np.ndarray:
        """Signed curvature, positive where the curve turns left (counter-clockwise). [m-1]"""
        s1, z1 = self.evaluate(t, 1)
        s2, z2 = self.evaluate(t, 2)
        return (s1 * z2 - z1 * s2) / np.hypot(s1, z1) ** 3

    def normal(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Unit normal to the left of the direction of travel (up for a rising-s curve)."""
        s1, z1 = self.evaluate(t, 1)
        norm = np.hypot(s1, z1)
        return -z1 / norm, s1 / norm


def _penalty_for_wavelength(spacing: float, wavelength: float) -> float:
    """Penalty whose smoother (:func:`_smooth_uniform`) passes half of a ripple of ``wavelength``.

    Minimising ``sum w_i (y_i - f_i)^2 + lam * sum (f_{i-1} - 2 f_i + f_{i+1})^2`` on samples
    spaced ``h`` apart passes a sinusoid of wavenumber ``k`` with gain
    ``1 / (1 + lam (2 - 2 cos(k h))^2)``, the discrete form of a cubic smoothing spline's
    ``1 / (1 + lam' k^4)``.
    """
    k = 2.0 * np.pi / wavelength
    return 1.0 / (2.0 - 2.0 * np.cos(k * spacing)) ** 2


def _smooth_uniform(values: np.ndarray, penalty: float) -> np.ndarray:
    """Penalised least squares with second differences (Whittaker), ends pinned, of each column of ``values`` (n, k).

    The normal equations ``(W + lam D^T D) f = W y`` are symmetric positive definite and
    five-diagonal (``D``: the second differences), solved by banded Cholesky.
    """
    n = values.shape[0]
    weights = np.ones(n)
    weights[[0, -1]] = 1e8  # pin the piece ends: kinks and end points stay in place
    # Row r of D is (1, -2, 1) at columns r, r + 1, r + 2 (r = 0 .. n - 3); the bands of D^T D
    # sum each row's products over the pairs of columns it covers.
    rows = np.zeros(n + 2)
    rows[2:n] = 1.0  # rows[c + 2] = 1 where row c of D exists
    main = rows[2:] + 4.0 * rows[1:-1] + rows[:-2]  # rows c, c - 1, c - 2 cover column c
    first = -2.0 * (rows[2:-1] + rows[1:-2])  # (c, c + 1): rows c and c - 1
    second = rows[2:-2]  # (c, c + 2): row c
    bands = np.zeros((3, n))
    bands[2] = weights + penalty * main
    bands[1, 1:] = penalty * first
    bands[0, 2:] = penalty * second
    return solveh_banded(bands, weights[:, None] * values)


def smooth_curve(profile: Profile, wavelength: float, kink_angle: float = KINK_ANGLE) -> SmoothedCurve:
    """Smoothing splines of a profile in arc length, split at its kinks.

    Parameters
    ----------
    profile : Profile
        The profile (already curated).
    wavelength : float
        Filter wavelength: ripples this long keep half their amplitude; 0 interpolates. [m]
    kink_angle : float
        Threshold of :func:`find_kinks`. [rad]

    Returns
    -------
    SmoothedCurve
    """
    s, z = profile.s, profile.z
    t = _arc_length(s, z)
    points = np.column_stack([s, z])
    cuts = [0, *find_kinks(s, z, kink_angle).tolist(), s.size - 1]
    pieces = []
    for start, stop in zip(cuts[:-1], cuts[1:], strict=True):
        index = np.arange(start, stop + 1)
        if index.size < 5:  # too short to smooth: a cubic through its points
            index = np.arange(max(0, start - 2), min(s.size, stop + 3))
        if wavelength <= 0:  # interpolation: the not-a-knot cubic spline through the points
            pieces.append(CubicSpline(t[index], points[index]))
            continue
        # Resample the piece uniformly in arc length, filter, and interpolate the result.
        length = t[index[-1]] - t[index[0]]
        mean_spacing = length / (index.size - 1)
        count = max(5, int(np.ceil(length / min(mean_spacing, wavelength / 8.0))) + 1)
        uniform = np.linspace(t[index[0]], t[index[-1]], count)
        penalty = _penalty_for_wavelength(uniform[1] - uniform[0], wavelength)
        pieces.append(CubicSpline(uniform, _smooth_uniform(CubicSpline(t[index], points[index])(uniform), penalty)))
    return SmoothedCurve(breaks=np.array([t[c] for c in cuts]), pieces=tuple(pieces))


def smooth(profile: Profile, wavelength: float, spacing: float = 1e-4) -> Profile:
    """Smooth a profile with a physical filter wavelength and resample it uniformly.

    Parameters
    ----------
    profile : Profile
        Curated profile.
    wavelength : float
        Filter wavelength (half amplitude passes). [m]
    spacing : float
        Arc-length spacing of the output points; kinks are kept as points. [m]

    Returns
    -------
    Profile
        The smoothed profile, with the step recorded in ``transforms``.
    """
    curve = smooth_curve(profile, wavelength)
    t = sample_points(curve, spacing)
    s, z = curve.evaluate(t)
    return profile.with_transform(
        s, z, f"smoothed (wavelength {wavelength * 1e3:g} mm), resampled every {spacing * 1e3:g} mm"
    )


def resample(profile: Profile, spacing: float = 1e-4) -> Profile:
    """Resample a profile uniformly in arc length without smoothing; kinks are kept.

    Parameters
    ----------
    profile : Profile
        Curated profile.
    spacing : float
        Arc-length spacing of the output points. [m]
    """
    curve = smooth_curve(profile, 0.0)
    s, z = curve.evaluate(sample_points(curve, spacing))
    return profile.with_transform(s, z, f"resampled every {spacing * 1e3:g} mm")


def sample_points(curve: SmoothedCurve, spacing: float) -> np.ndarray:
    """Arc lengths about ``spacing`` apart that include every break (kink) of ``curve``. [m]"""
    samples = [np.array([curve.breaks[0]])]
    for start, stop in zip(curve.breaks[:-1], curve.breaks[1:], strict=True):
        count = max(1, int(np.ceil((stop - start) / spacing)))
        samples.append(np.linspace(start, stop, count + 1)[1:])
    return np.concatenate(samples)


def curvature(profile: Profile, wavelength: float, spacing: float = 1e-4) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lateral position, height and curvature of the smoothed profile.

    Returns
    -------
    s, z : ndarray of shape (m,)
        Points of the smoothed profile. [m]
    kappa : ndarray of shape (m,)
        Signed curvature, positive where the profile is convex seen from above. [m-1]
    """
    curve = smooth_curve(profile, wavelength)
    t = sample_points(curve, spacing)
    s, z = curve.evaluate(t)
    return s, z, -curve.curvature(t)
