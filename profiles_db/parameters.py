"""Wheel wear parameters (EN 15313) and rail head measures.

Wheel, in the profile frame (``docs/conventions.md``): the back face of the wheel lies at
``s = -tape_offset`` (-70 mm), the tape circle at ``s = 0``, ``z = 0``.

* flange height ``Sh``: height of the flange tip above the tape circle;
* flange thickness ``Sd``: lateral distance from the back face to the flange front,
  10 mm above the tape circle;
* flange slope ``qR``: lateral distance between the ``Sd`` point and the flange-front
  point 2 mm below the flange tip;
* flange angle: steepest chord of the flange front over a 2 mm rise, between 2 mm
  above the tape circle and the qR point (a chord, not a point slope, so that
  measurement noise does not make the flank look steeper than it is).

For S1002 these are 28.000, 32.50, 10.79 mm and 70.0 deg (``reference/wheel-profiles.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .curation import smooth_curve
from .errors import ProfileGeometryError
from .profile import Profile

__all__ = [
    "WheelParameters",
    "wheel_parameters",
    "flange_front_position",
    "head_top",
    "flank_position",
    "gauge_point",
    "head_width_at",
    "level_crossing",
]

#: Height of the flange-thickness measuring point above the tape circle (EN 15313). [m]
SD_HEIGHT = 0.010
#: Depth of the qR point below the flange tip (EN 15313). [m]
QR_DEPTH = 0.002
#: Rise of the chord that measures the flange angle. [m]
_ANGLE_RISE = 0.002


@dataclass(frozen=True, slots=True)
class WheelParameters:
    """EN 15313 flange measures of a wheel profile.

    Attributes
    ----------
    flange_height : float
        ``Sh``. [m]
    flange_thickness : float
        ``Sd``. [m]
    flange_slope : float
        ``qR``. [m]
    flange_angle : float
        Steepest flange-front chord angle to the horizontal, over a 2 mm rise. [rad]
    flange_tip : float
        Lateral position of the flange tip. [m]
    """

    flange_height: float
    flange_thickness: float
    flange_slope: float
    flange_angle: float
    flange_tip: float


def _tip_index(wheel: Profile) -> int:
    return int(np.argmax(wheel.z))


def flange_front_position(wheel: Profile, height: float) -> float:
    """Lateral position of the flange front at ``height`` above the tape circle.

    Walks from the flange tip towards the tread to the first point below ``height``.

    Parameters
    ----------
    wheel : Profile
        A wheel in the profile frame.
    height : float
        Height above the tape circle. [m]

    Returns
    -------
    float
        ``s`` of the flange front at that height. [m]

    Raises
    ------
    ProfileGeometryError
        If the flange front does not reach down to ``height``.
    """
    return float(_flange_front_positions(wheel, np.array([height]))[0])


def _flange_front_positions(wheel: Profile, heights: np.ndarray) -> np.ndarray:
    """:func:`flange_front_position` at each of ``heights`` [m]: on the polyline from the tip, the first crossing.

    Exact on the straight flank, as MiniProf measures.
    """
    tip = _tip_index(wheel)
    s, z = wheel.s[tip:], wheel.z[tip:]
    crossing = (z[None, 1:] < heights[:, None]) & (heights[:, None] <= z[None, :-1])  # (height, segment)
    first = np.argmax(crossing, axis=1)
    missing = ~crossing[np.arange(heights.size), first]
    if missing.any():
        raise ProfileGeometryError(
            f"{wheel.name}: the flange front never comes down to {heights[missing][0] * 1e3:.2f} mm above the "
            "tape circle; is this a wheel profile with a flange?"
        )
    fraction = (z[first] - heights) / (z[first] - z[first + 1])
    return s[first] + fraction * (s[first + 1] - s[first])


def wheel_parameters(wheel: Profile, tape_offset: float = 0.070) -> WheelParameters:
    """Flange height, thickness, slope (``Sh``, ``Sd``, ``qR``) and flange angle.

    Parameters
    ----------
    wheel : Profile
        A wheel with a flange, in the profile frame.
    tape_offset : float
        Distance of the tape circle from the back face. [m]

    Returns
    -------
    WheelParameters

    Raises
    ------
    ProfileGeometryError
        The profile is not a wheel, or its flange is too low for the measuring points.

    Examples
    --------
    >>> from profiles_db.generators import s1002
    >>> p = wheel_parameters(s1002())
    >>> [round(v * 1e3, 2) for v in (p.flange_height, p.flange_thickness, p.flange_slope)]
    [28.0, 32.5, 10.79]
    """
    if wheel.kind != "wheel":
        raise ProfileGeometryError(f"{wheel.name}: wear parameters need a wheel, got a {wheel.kind}")
    tip = _tip_index(wheel)
    height = float(wheel.z[tip])
    if height <= SD_HEIGHT + QR_DEPTH:
        raise ProfileGeometryError(
            f"{wheel.name}: flange height {height * 1e3:.2f} mm is too low to measure Sd at "
            f"{SD_HEIGHT * 1e3:g} mm and qR {QR_DEPTH * 1e3:g} mm below the tip"
        )
    sd_point = flange_front_position(wheel, SD_HEIGHT)
    qr_point = flange_front_position(wheel, height - QR_DEPTH)
    centres = np.arange(0.002 + _ANGLE_RISE / 2, height - QR_DEPTH - _ANGLE_RISE / 2, 0.25e-3)
    runs = _flange_front_positions(wheel, centres - _ANGLE_RISE / 2) - _flange_front_positions(
        wheel, centres + _ANGLE_RISE / 2
    )
    return WheelParameters(
        flange_height=height,
        flange_thickness=sd_point + tape_offset,
        flange_slope=sd_point - qr_point,
        flange_angle=float(np.arctan2(_ANGLE_RISE, max(float(runs.min()), 1e-12))),
        flange_tip=float(wheel.s[tip]),
    )


def level_crossing(profile: Profile, i: int, j: int, level: float) -> float:
    """Lateral position where the profile's spline crosses height ``level`` between points ``i``, ``j``.

    The crossing is found on the interpolating spline of the profile (not on the polyline,
    which is inaccurate on steep parts such as a gauge corner sampled in equal steps of s).
    """
    curve = _spline(profile)
    t = curve.breaks[0] + np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(profile.s), np.diff(profile.z)))])
    lo, hi = sorted((t[i], t[j]))
    root = brentq(lambda u: float(curve.evaluate(np.array([u]))[1][0]) - level, lo, hi, xtol=1e-13)
    return float(curve.evaluate(np.array([root]))[0][0])


def _spline(profile: Profile):
    key = (profile.sha256, len(profile))
    if key not in _SPLINES:
        if len(_SPLINES) > 64:
            _SPLINES.clear()
        _SPLINES[key] = smooth_curve(profile, 0.0)
    return _SPLINES[key]


_SPLINES: dict = {}


def head_top(rail: Profile) -> tuple[float, float]:
    """Highest point of a rail head, ``(s, z)``. [m]"""
    top = int(np.argmax(rail.z))
    return float(rail.s[top]), float(rail.z[top])


def flank_position(rail: Profile, depth: float, side: str = "gauge") -> float:
    """Lateral position of a rail flank ``depth`` below the head top.

    Parameters
    ----------
    rail : Profile
        A rail in the profile frame.
    depth : float
        Depth below the highest point. [m]
    side : {"gauge", "field"}
        Which flank (gauge side is negative ``s``).

    Raises
    ------
    ProfileGeometryError
        If the flank does not reach that depth.
    """
    s, z = rail.s, rail.z
    top = int(np.argmax(z))
    level = z[top] - depth
    step = -1 if side == "gauge" else 1
    index = top
    while 0 <= index + step < s.size:
        nxt = index + step
        if z[nxt] < level:
            fraction = (z[index] - level) / (z[index] - z[nxt])
            return float(s[index] + fraction * (s[nxt] - s[index]))
        index = nxt
    raise ProfileGeometryError(f"{rail.name}: the {side}-side flank does not reach {depth * 1e3:g} mm below the top")


def gauge_point(rail: Profile, depth: float = 0.014) -> float:
    """Gauge-measuring point: the gauge flank ``depth`` below the head top (14 mm). [m]"""
    return flank_position(rail, depth, "gauge")


def head_width_at(rail: Profile, depth: float) -> float:
    """Width of the rail head between its flanks, ``depth`` below the top. [m]"""
    return flank_position(rail, depth, "field") - flank_position(rail, depth, "gauge")
