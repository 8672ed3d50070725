"""SIMPACK rail/wheel profile files (``.prr`` rail, ``.prw`` wheel): reader and writer.

The format: ``!`` starts a comment anywhere on a line, ``%`` at the start of a line
comments the whole line; ``header.begin/end`` holds ``type`` (0 rail, 1 wheel);
``spline.begin/end`` holds the processing keys and a ``point.begin/end`` block of
``y z [weight]`` rows. Processing keys applied here, in SIMPACK's numbered order:
``shift.y``/``shift.z`` (2), ``rotate`` (3), ``bound.y/z.min/max`` (4, active when
min < max), ``mirror.y``/``mirror.z`` (5), ``inversion`` (6), ``units.len.f`` (7, file
length units per metre). SIMPACK's profile frame has z pointing down for a rail (depth
below the top) and, for a wheel, z = radius increase.

Every ``X.begin`` must be closed by its ``X.end``, innermost first: a file that ends with a
block still open (a download or copy cut short) is refused as truncated, not read as a
shorter profile.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ProfileFormatError
from ..profile import Profile
from ._raw import RawProfile, parse_number_row, read_text_lines

__all__ = ["read_simpack", "write_simpack"]

_KIND_BY_TYPE = {0: "rail", 1: "wheel"}
_KIND_BY_SUFFIX = {".prr": "rail", ".prw": "wheel"}


def _strip_comment(line: str) -> str:
    if line.lstrip().startswith("%"):
        return ""
    return line.split("!", 1)[0].strip()


def _parse_value(raw: str) -> str | float:
    raw = raw.strip()
    if len(raw) >= 2 and raw[0] == raw[-1] == "'":
        return raw[1:-1]
    try:
        return float(raw)
    except ValueError:
        return raw


def read_simpack(path: str | Path) -> RawProfile:
    """Read a SIMPACK ``.prr``/``.prw`` file into a :class:`RawProfile`.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    RawProfile
        Points after the header's processing keys, in the file's length unit.

    Raises
    ------
    ProfileFormatError
        No ``point.begin`` block, a non-numeric point row, an unknown profile ``type``, an
        ``X.end`` that closes no open ``X.begin``, or a file that ends inside a block
        (truncated).
    """
    path = Path(path)
    header: dict[str, str | float] = {}
    rows: list[list[float]] = []
    lines: list[int] = []
    text_lines = read_text_lines(path)
    blocks: list[tuple[str, int]] = []  # the open blocks, innermost last: (name, line of X.begin)
    last_line = max((n for n, line in enumerate(text_lines, start=1) if _strip_comment(line)), default=0)
    cut_row = None  # the last line, a point row cut short by the truncation
    for number, line in enumerate(text_lines, start=1):
        text = _strip_comment(line)
        if not text:
            continue
        lowered = text.lower()
        section = blocks[-1][0] if blocks else None
        if lowered.endswith(".begin") and " " not in lowered:
            blocks.append((lowered[: -len(".begin")], number))
            continue
        if lowered.endswith(".end") and " " not in lowered:
            _close_block(blocks, lowered[: -len(".end")], number, path)
            continue
        if section == "point":
            try:
                rows.append(parse_number_row(text, path, number))
            except ProfileFormatError:
                if number < last_line:
                    raise
                cut_row = number  # reported below, with the block the file ends in
                continue
            lines.append(number)
        elif "=" in text:
            key, value = text.split("=", 1)
            prefix = "header." if section == "header" else ""
            header[prefix + key.strip()] = _parse_value(value)
        elif section is not None:
            raise ProfileFormatError(f"{path}: line {number}: unexpected text {text!r} in the {section} block")
    if blocks:
        missing = " and ".join(f"'{name}.end'" for name, _ in reversed(blocks))
        name, opened = blocks[-1]
        cut = "" if cut_row is None else f", its last row (line {cut_row}) cut short"
        raise ProfileFormatError(
            f"{path}: the file ends (line {len(text_lines)}) before {missing}: the '{name}.begin' block of "
            f"line {opened} is never closed{cut}, so the file looks truncated; download or copy it again"
        )
    if not rows:
        raise ProfileFormatError(
            f"{path}: no points found (a SIMPACK profile needs a 'point.begin' ... 'point.end' block of 'y z' rows)"
        )
    points = np.array([row[:2] for row in rows], dtype=np.float64)
    kind = _kind(path, header)
    raw = RawProfile(
        path=path,
        file_format="simpack",
        lateral=points[:, 0],
        vertical=points[:, 1],
        lines=np.array(lines),
        header=header,
        kind=kind,
        length_factor=_number(header, "units.len.f", path, default=None),
        z_up=(kind == "wheel"),
    )
    _apply_processing(raw)
    return raw


def _close_block(blocks: list[tuple[str, int]], name: str, number: int, path: Path) -> None:
    """Close the innermost open block, which must be ``name``."""
    if not blocks or blocks[-1][0] != name:
        inside = f"the open '{blocks[-1][0]}.begin' block of line {blocks[-1][1]}" if blocks else "no open block"
        raise ProfileFormatError(
            f"{path}: line {number}: '{name}.end' does not close {inside}; "
            "every 'X.begin' needs its 'X.end', innermost first"
        )
    blocks.pop()


def _number(header: dict, key: str, path: Path, default: float | None) -> float | None:
    if key not in header:
        return default
    value = header[key]
    if isinstance(value, float):
        return value
    raise ProfileFormatError(f"{path}: header key {key} = {value!r} is not a number")


def _kind(path: Path, header: dict) -> str | None:
    declared = header.get("header.type")
    if declared is None:
        return _KIND_BY_SUFFIX.get(path.suffix.lower())
    if declared not in _KIND_BY_TYPE:
        raise ProfileFormatError(f"{path}: header type = {declared!r}; SIMPACK uses 0 (rail) or 1 (wheel)")
    return _KIND_BY_TYPE[int(declared)]


def _apply_processing(raw: RawProfile) -> None:
    """Apply SIMPACK's processing keys 2-6 to the points, in SIMPACK's order."""
    header, path = raw.header, raw.path
    y, z = raw.lateral.copy(), raw.vertical.copy()
    keep = np.ones(y.size, dtype=bool)
    shift_y = _number(header, "shift.y", path, 0.0)
    shift_z = _number(header, "shift.z", path, 0.0)
    if shift_y or shift_z:
        y, z = y + shift_y, z + shift_z
        raw.transforms.append(f"shifted by ({shift_y:g}, {shift_z:g}) file units (shift.y/z)")
    angle = _number(header, "rotate", path, 0.0)
    if angle:
        angle_rad = angle / (_number(header, "units.ang.f", path, 1.0) or 1.0)
        c, s = np.cos(angle_rad), np.sin(angle_rad)
        y, z = c * y - s * z, s * y + c * z
        raw.transforms.append(f"rotated by {angle_rad:g} rad about x (rotate)")
    for axis, values in (("y", y), ("z", z)):
        low = _number(header, f"bound.{axis}.min", path, 1.0)
        high = _number(header, f"bound.{axis}.max", path, 0.0)
        if low < high:
            keep &= (values >= low) & (values <= high)
            raw.transforms.append(f"kept {axis} in [{low:g}, {high:g}] (bound.{axis})")
    if _number(header, "mirror.y", path, 0.0):
        y = -y
        raw.transforms.append("mirrored in y (mirror.y = 1)")
    if _number(header, "mirror.z", path, 0.0):
        z = -z
        raw.transforms.append("mirrored in z (mirror.z = 1)")
    order = np.arange(y.size)[keep]
    if _number(header, "inversion", path, 0.0):
        order = order[::-1]
        raw.transforms.append("point order inverted (inversion = 1)")
    raw.lateral, raw.vertical, raw.lines = y[order], z[order], raw.lines[order]


def write_simpack(profile: Profile, path: str | Path) -> None:
    """Write a profile as a SIMPACK ``.prr`` (rail) or ``.prw`` (wheel) file in mm.

    The file uses SIMPACK's frame (rail z down), ``units.len.f = 1000`` and no processing
    keys, so :func:`read_simpack` followed by the frame change returns the same points.

    Parameters
    ----------
    profile : Profile
        The profile to write.
    path : str or Path
        Output file; written atomically (temporary file, then rename).
    """
    from ._atomic import atomic_write_text

    sign = 1.0 if profile.kind == "wheel" else -1.0
    comment = str(profile.metadata.get("comment", profile.name)).replace("'", "`")
    lines = [
        "! SIMPACK rail-wheel profile written by wheelrail (profiles_db)",
        f"! name: {profile.name}   sha256: {profile.sha256}",
        "header.begin",
        "  version = 1",
        f"  type = {0 if profile.kind == 'rail' else 1}",
        "header.end",
        "spline.begin",
        "  approx.smooth = 0.0",
        f"  comment = '{comment}'",
        "  units.len.f = 1000.",
        "  units.ang.f = 1.",
    ]
    if profile.inclination is not None:
        lines.append(f"! already inclined: tan = {profile.inclination:.12g}")
    lines.append("  point.begin")
    lines += [f"  {s * 1e3:+.12e}  {sign * z * 1e3:+.12e}" for s, z in zip(profile.s, profile.z, strict=True)]
    lines += ["  point.end", "spline.end", ""]
    atomic_write_text(Path(path), "\n".join(lines))
