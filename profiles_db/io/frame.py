"""Bring a :class:`RawProfile` into the profile frame, deciding from the shape itself.

Order of the steps (each recorded in ``Profile.metadata["transforms"]``):

0. **Files written by** :func:`profiles_db.io.text.write_csv` (``# frame: profiles_db``)
   are already in the frame and are read as they are.
1. **Units.** As given (``units=``), as the file declares them, or inferred from the
   profile width: 5–500 file units wide means mm, 0.005–0.5 means m; anything else is
   refused, naming the ``units`` option.
2. **Finite values and point count** (with file line numbers); a point that repeats the
   point before it is dropped (:func:`profiles_db.curation.drop_duplicates`, recorded).
3. **Kind.** As given, as the file declares it, or from the shape (a flange makes a wheel;
   a head with two steep flanks makes a rail).
4. **z direction.** A wheel's flange is its highest point, a rail's head top is its
   highest point. Where the shape shows neither (flat or circular test profiles) the
   format's own convention is used and the assumption recorded.
5. **Side.** A wheel's flange goes to negative ``s``. A rail's gauge side goes to negative
   ``s``: it is the side whose flank, 14 mm below the top, lies farther from the top point
   (inclination and gauge-corner wear both move the top towards the field side); a rail
   measured on one flank only has that flank taken as gauge side when it lies more than
   38 mm from the top, as field side when less than 33 mm; otherwise the caller must say
   (``side=``). A symmetric head has no gauge side to find: negative ``s`` is assumed and
   recorded.
6. **Lateral origin of a wheel.** Kept when the wheel back face (the lowest ``s``) lies
   65–75 mm on the flange side of the origin (the file is in the tape-circle frame);
   shifted by ``tape_offset`` when it lies within 5 mm of the origin (the file is measured
   from the back face, as MiniProf does); otherwise refused, naming ``lateral_origin``.
   Then ``z`` is shifted so that the tape circle has ``z = 0``. A rail keeps the file's
   reference point as origin (see docs/conventions.md).
7. **Geometry checks** of :func:`profiles_db.curation.check_geometry`.
"""

from __future__ import annotations

import re
from typing import Literal

import numpy as np

from ..curation import check_finite, check_geometry, drop_duplicates
from ..errors import ProfileOrientationError
from ..profile import Profile, check_inclination
from ._raw import RawProfile

__all__ = ["to_profile", "find_flange", "find_head_top", "GAUGE_DEPTH", "TAPE_HEIGHT_TOLERANCE"]

#: Depth below the head top at which rail flanks are compared (the gauge height). [m]
GAUGE_DEPTH = 0.014
_MM = 1e-3
#: A wheel whose tape-circle height is within this of zero is left as it is (the EN 15302
#: zone coefficients, rounded to 5 decimals of a mm, leave a few nm there). [m]
TAPE_HEIGHT_TOLERANCE = 1e-8
_UNIT_FACTORS = {"mm": 1000.0, "m": 1.0}
_DECLARED_INCLINATION = re.compile(r"already inclined[^0-9]*tan\s*=\s*([0-9.eE+-]+)")
_SAYS_INCLINED = re.compile(r"\b(cant|canted|inclined)\b", re.IGNORECASE)


def to_profile(
    raw: RawProfile,
    *,
    name: str | None = None,
    kind: Literal["wheel", "rail"] | None = None,
    units: Literal["mm", "m"] | None = None,
    z_direction: Literal["up", "down"] | None = None,
    side: Literal["negative", "positive"] | None = None,
    lateral_origin: Literal["auto", "tape-circle", "back-face"] = "auto",
    inclination: float | None = None,
    tape_offset: float = 0.070,
) -> Profile:
    """Convert raw file points to a :class:`Profile` in the profile frame.

    Parameters
    ----------
    raw : RawProfile
        What a reader returned.
    name : str, optional
        Profile name; default the file stem.
    kind : {"wheel", "rail"}, optional
        Overrides the file's declaration and the shape evidence.
    units : {"mm", "m"}, optional
        Length unit of the file's numbers.
    z_direction : {"up", "down"}, optional
        Whether the file's vertical column points up (rail) / is radius increase (wheel).
    side : {"negative", "positive"}, optional
        Where the flange (wheel) or gauge face (rail) lies in the file's lateral column.
    lateral_origin : {"auto", "tape-circle", "back-face"}
        Where the file's lateral origin of a wheel is.
    inclination : float, optional
        For a rail whose points are already inclined: the tangent of the inclination.
    tape_offset : float
        Distance of the tape circle from the wheel back face. [m]

    Returns
    -------
    Profile

    Raises
    ------
    ProfileError
        A subclass naming the file, the problem and the option that resolves it.
    """
    source = str(raw.path)
    transforms = list(raw.transforms)
    lines = raw.lines
    check_finite(raw.lateral, raw.vertical, source, lines)
    if _written_in_frame(raw):
        return _profile_as_written(raw, name)
    factor = _length_factor(raw, units, transforms)
    s = raw.lateral / factor
    z = raw.vertical / factor
    s, z, lines, dropped = drop_duplicates(s, z, lines)
    if dropped:
        transforms.append(dropped)

    kind = _kind(raw, kind, s, z, transforms)
    z = _orient_vertical(raw, kind, z_direction, s, z, transforms)
    if _needs_mirror(raw, kind, side, s, z, transforms):
        s = -s
        transforms.append("mirrored in s (flange/gauge side moved to negative s)")
    if s[0] > s[-1]:
        s, z, lines = s[::-1].copy(), z[::-1].copy(), lines[::-1].copy()
        transforms.append("point order reversed (flange/gauge side first)")
    if kind == "wheel":
        s, z = _wheel_origin(raw, s, z, lateral_origin, tape_offset, transforms)
    check_geometry(s, z, source, lines)

    metadata = {
        "source": source,
        "format": raw.file_format,
        "header": dict(raw.header),
        "original_units": "mm" if factor == 1000.0 else ("m" if factor == 1.0 else f"1/{factor:g} m"),
        "transforms": transforms,
    }
    comment = raw.header.get("comment")
    if comment is not None:
        metadata["comment"] = comment
    rail_inclination = _inclination(raw, kind, inclination) if kind == "rail" else None
    return Profile(
        name=name or raw.path.stem,
        kind=kind,
        s=s,
        z=z,
        inclination=rail_inclination,
        metadata=metadata,
    )


def _option_hint(key: str, *values: str) -> str:
    """How to pass a reader option, in the API's, the command line's and a profile spec's words."""
    flag = "--" + key.replace("_", "-")
    choices = " or ".join(values)
    return f"pass {key}={choices} ({flag} {values[0]}, or FILE:{key}={values[0]} where a profile is named)"


def _written_in_frame(raw: RawProfile) -> bool:
    return raw.file_format == "text" and str(raw.header.get("frame", "")).startswith("profiles_db")


def _profile_as_written(raw: RawProfile, name: str | None) -> Profile:
    """A CSV that :func:`profiles_db.io.text.write_csv` wrote: already in the profile frame."""
    if raw.kind is None or raw.length_factor is None:
        raise ProfileOrientationError(
            f"{raw.path}: says it is in the profiles_db frame but lacks '# kind:' or '# units:'"
        )
    inclination = raw.header.get("inclination")
    s, z = raw.lateral / raw.length_factor, raw.vertical / raw.length_factor
    s, z, lines, dropped = drop_duplicates(s, z, raw.lines)
    check_geometry(s, z, str(raw.path), lines)
    return Profile(
        name=name or raw.header.get("name") or raw.path.stem,
        kind=raw.kind,
        s=s,
        z=z,
        inclination=None if inclination is None else float(inclination),
        metadata={
            "source": str(raw.path),
            "format": raw.file_format,
            "header": dict(raw.header),
            "transforms": [
                "read as written by profiles_db (already in the profile frame)",
                *([dropped] if dropped else []),
            ],
        },
    )


def _length_factor(raw: RawProfile, units: str | None, transforms: list[str]) -> float:
    extent = float(np.nanmax(raw.lateral) - np.nanmin(raw.lateral)) if raw.lateral.size else 0.0
    if units is not None:
        if units not in _UNIT_FACTORS:
            raise ProfileOrientationError(f"{raw.path}: units={units!r}; use 'mm' or 'm'")
        factor = _UNIT_FACTORS[units]
        transforms.append(f"lengths in {units} as given")
    elif raw.length_factor is not None:
        factor = raw.length_factor
        width = extent / factor
        if not 0.005 <= width <= 0.5:
            raise ProfileOrientationError(
                f"{raw.path}: the file declares {factor:g} length units per metre, which makes "
                f"the profile {width:g} m wide (a wheel or rail is 5-500 mm wide); "
                f"{_option_hint('units', 'mm', 'm')} to override"
            )
        if factor != 1.0:
            transforms.append(f"lengths converted to m (file: {factor:g} units per m)")
        return factor
    elif 5.0 <= extent <= 500.0:
        factor = 1000.0
        transforms.append(f"lengths inferred as mm (width {extent:g} units) and converted to m")
    elif 0.005 <= extent <= 0.5:
        factor = 1.0
        transforms.append(f"lengths inferred as m (width {extent:g} units)")
    else:
        raise ProfileOrientationError(
            f"{raw.path}: cannot tell the length unit: the profile is {extent:g} units wide "
            f"(5-500 means mm, 0.005-0.5 means m); {_option_hint('units', 'mm', 'm')}"
        )
    return factor


def find_flange(s: np.ndarray, z: np.ndarray) -> tuple[int, int] | None:
    """Find a wheel flange: a peak near one end, well above the tread.

    Parameters
    ----------
    s, z : ndarray of shape (n,)
        Points in metres, in file order.

    Returns
    -------
    (index, sign) or None
        Index of the flange tip and +1 if it is a maximum of ``z`` (z is radius increase),
        -1 if a minimum (z points the other way); None if no flange, or both readings fit.

    Notes
    -----
    A flange tip is an extremum within the outer 40 % of the lateral extent, at least
    10 mm beyond the median height (the tread), with the profile falling by at least 1 mm
    from it towards the nearer end (the flange back).
    """
    width = s.max() - s.min()
    found = []
    for sign in (1, -1):
        height = sign * z
        tip = int(np.argmax(height))
        fraction = (s[tip] - s.min()) / width
        if 0.4 < fraction < 0.6:
            continue
        nearer_end = 0 if abs(s[0] - s[tip]) < abs(s[-1] - s[tip]) else -1
        above_tread = height[tip] - np.median(height)
        back_drop = height[tip] - height[nearer_end]
        if above_tread >= 10 * _MM and back_drop >= 1 * _MM:
            found.append((tip, sign))
    return found[0] if len(found) == 1 else None


def find_head_top(s: np.ndarray, z: np.ndarray) -> tuple[int, int] | None:
    """Find a rail head top: an interior extremum with the profile falling to both ends.

    Returns
    -------
    (index, sign) or None
        Index of the top and +1 if it is a maximum of ``z`` (z up), -1 if a minimum;
        None when neither or both readings fit.

    Notes
    -----
    The profile must fall by more than 0.1 mm towards both ends and by more than 2 mm
    towards at least one of them.
    """
    found = []
    for sign in (1, -1):
        height = sign * z
        top = int(np.argmax(height))
        drops = height[top] - height[0], height[top] - height[-1]
        if min(drops) > 0.1 * _MM and max(drops) > 2 * _MM:
            found.append((top, sign))
    return found[0] if len(found) == 1 else None


def _kind(raw: RawProfile, kind: str | None, s: np.ndarray, z: np.ndarray, transforms: list[str]) -> str:
    if kind is not None:
        if kind not in ("wheel", "rail"):
            raise ProfileOrientationError(f"{raw.path}: kind={kind!r}; use 'wheel' or 'rail'")
        if raw.kind is not None and raw.kind != kind:
            transforms.append(f"kind {kind} as given (the file says {raw.kind})")
        return kind
    if raw.kind is not None:
        return raw.kind
    if find_flange(s, z) is not None:
        transforms.append("kind inferred as wheel (a flange was found)")
        return "wheel"
    top = find_head_top(s, z)
    if top is not None:
        height = top[1] * z
        if min(height[top[0]] - height[0], height[top[0]] - height[-1]) > 10 * _MM:
            transforms.append("kind inferred as rail (a head with two flanks was found)")
            return "rail"
    raise ProfileOrientationError(
        f"{raw.path}: cannot tell whether this is a wheel or a rail profile "
        f"(no flange and no rail head found); {_option_hint('kind', 'wheel', 'rail')}"
    )


def _orient_vertical(raw, kind, z_direction, s, z, transforms) -> np.ndarray:
    if z_direction is not None:
        if z_direction not in ("up", "down"):
            raise ProfileOrientationError(f"{raw.path}: z_direction={z_direction!r}; use 'up' or 'down'")
        transforms.append(f"z direction {z_direction} as given")
        return z if z_direction == "up" else -z
    feature = find_flange(s, z) if kind == "wheel" else find_head_top(s, z)
    what = "flange tip" if kind == "wheel" else "head top"
    if feature is not None:
        if feature[1] < 0:
            transforms.append(f"z flipped (the {what} is the lowest point in the file)")
            return -z
        return z
    if np.ptp(z) < 1e-7:
        transforms.append("z direction irrelevant (flat profile)")
        return z
    if raw.z_up is None:
        raise ProfileOrientationError(
            f"{raw.path}: cannot tell which way z points: no {what} stands out and the "
            f"format has no convention; {_option_hint('z_direction', 'up', 'down')}"
        )
    transforms.append(f"z direction from the {raw.file_format} convention (no {what} stands out)")
    return z if raw.z_up else -z


def _needs_mirror(raw, kind, side, s, z, transforms) -> bool:
    if side is not None:
        if side not in ("negative", "positive"):
            raise ProfileOrientationError(f"{raw.path}: side={side!r}; use 'negative' or 'positive'")
        transforms.append(f"flange/gauge side at {side} lateral coordinate as given")
        return side == "positive"
    if kind == "wheel":
        flange = find_flange(s, z)
        if flange is None:
            transforms.append("no flange found: flange side assumed at negative s as in the file")
            return False
        return s[flange[0]] > 0.5 * (s.min() + s.max())
    return _rail_gauge_positive(raw, s, z, transforms)


def _flank_crossing(s: np.ndarray, z: np.ndarray, top: int, step: int, level: float) -> float | None:
    """Lateral position where the profile, walked from the top, first drops below ``level``."""
    index = top
    while 0 <= index + step < s.size:
        nxt = index + step
        if z[nxt] < level:
            fraction = (z[index] - level) / (z[index] - z[nxt])
            return float(s[index] + fraction * (s[nxt] - s[index]))
        index = nxt
    return None


def _rail_gauge_positive(raw, s, z, transforms) -> bool:
    top = int(np.argmax(z))
    level = z[top] - GAUGE_DEPTH
    crossings = [_flank_crossing(s, z, top, step, level) for step in (-1, 1)]
    distance = {"negative": None, "positive": None}
    for crossing in crossings:
        if crossing is not None:
            distance["negative" if crossing < s[top] else "positive"] = abs(crossing - s[top])
    near, far = distance["negative"], distance["positive"]
    if near is not None and far is not None:
        if abs(near - far) <= 1 * _MM:
            transforms.append("symmetric head: gauge side assumed at negative s as in the file")
            return False
        return far > near
    if near is None and far is None:
        transforms.append("no flank 14 mm below the top: gauge side assumed at negative s")
        return False
    lone_side, lone = ("negative", near) if near is not None else ("positive", far)
    if lone > 38 * _MM:
        transforms.append(f"one flank measured ({lone * 1e3:.1f} mm from the top at 14 mm depth): taken as gauge side")
        return lone_side == "positive"
    if lone < 33 * _MM:
        transforms.append(f"one flank measured ({lone * 1e3:.1f} mm from the top at 14 mm depth): taken as field side")
        return lone_side == "negative"
    raise ProfileOrientationError(
        f"{raw.path}: only one rail flank is measured and its distance from the top "
        f"({lone * 1e3:.1f} mm) does not tell gauge from field side; {_option_hint('side', 'negative', 'positive')}, "
        "where the gauge face lies in the file"
    )


def _wheel_origin(raw, s, z, lateral_origin, tape_offset, transforms):
    flange = find_flange(s, z)
    if lateral_origin not in ("auto", "tape-circle", "back-face"):
        raise ProfileOrientationError(
            f"{raw.path}: lateral_origin={lateral_origin!r}; use 'auto', 'tape-circle' or 'back-face'"
        )
    if lateral_origin == "auto":
        back = s.min()
        if flange is None:
            transforms.append("no flange: lateral origin kept as in the file")
            lateral_origin = "tape-circle"
        elif -tape_offset - 5 * _MM <= back <= -tape_offset + 5 * _MM:
            lateral_origin = "tape-circle"
        elif abs(back) <= 5 * _MM:
            lateral_origin = "back-face"
        else:
            raise ProfileOrientationError(
                f"{raw.path}: cannot tell where the wheel back face is: the innermost point lies "
                f"{back * 1e3:.1f} mm from the file origin (expected about -70 mm for a file in the "
                f"tape-circle frame or 0 for one measured from the back face); "
                f"{_option_hint('lateral_origin', 'tape-circle', 'back-face')}"
            )
    if lateral_origin == "back-face":
        s = s - tape_offset
        transforms.append(f"shifted by {-tape_offset * 1e3:g} mm in s (file measured from the back face)")
    tape_height = _height_at(s, z, 0.0, flange)
    if tape_height is None:
        transforms.append("tape circle (s = 0) not in the profile: z kept")
    elif abs(tape_height) > TAPE_HEIGHT_TOLERANCE:
        z = z - tape_height
        transforms.append(f"z shifted by {-tape_height * 1e3:.4f} mm so the tape circle has z = 0")
    return s, z


def _height_at(s: np.ndarray, z: np.ndarray, position: float, flange) -> float | None:
    """Height where the tread (beyond the flange tip) crosses lateral ``position``."""
    start = 0 if flange is None else int(np.argmin(np.abs(s - s[flange[0]])))
    for i in range(start, s.size - 1):
        if (s[i] - position) * (s[i + 1] - position) <= 0 and s[i] != s[i + 1]:
            fraction = (position - s[i]) / (s[i + 1] - s[i])
            return float(z[i] + fraction * (z[i + 1] - z[i]))
    return None


def _inclination(raw: RawProfile, kind: str, inclination: float | None) -> float | None:
    if inclination is not None:
        try:
            return check_inclination(inclination)
        except ValueError as error:
            raise ProfileOrientationError(f"{raw.path}: {error}") from None
    comment = str(raw.header.get("comment", ""))
    declared = raw.header.get("inclination") or _first_group(_DECLARED_INCLINATION, comment)
    if declared is not None:
        return float(declared)
    if _SAYS_INCLINED.search(comment):
        raise ProfileOrientationError(
            f"{raw.path}: the file says the rail is already inclined ({comment!r}) but not by "
            f"how much; {_option_hint('inclination', '1/40', '1/20')} so the assembly does not incline it again"
        )
    return None


def _first_group(pattern: re.Pattern, text: str) -> str | None:
    match = pattern.search(text)
    return match.group(1) if match else None
