"""The intermediate result of every reader: numbers as in the file, before any frame change."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from ..errors import ProfileFormatError


@dataclass
class RawProfile:
    """Points and header exactly as a file holds them.

    Attributes
    ----------
    path : Path
        The file read.
    file_format : str
        ``"simpack"``, ``"miniprof"`` or ``"text"``.
    lateral, vertical : ndarray of shape (n,)
        The two coordinate columns in the file's own units and signs.
    lines : ndarray of shape (n,)
        1-based line number of each point, for error messages.
    header : dict
        Header fields verbatim (strings as written, original units).
    kind : {"wheel", "rail"} or None
        The kind the file declares, if it does.
    length_factor : float or None
        File length units per metre as the file declares it (1000 for mm), or None.
    z_up : bool or None
        Whether the file's convention has the vertical column pointing up (rail) or as
        radius increase (wheel); None where the format has no convention.
    transforms : list of str
        What the reader already did (header-driven mirroring, shifts).
    """

    path: Path
    file_format: str
    lateral: np.ndarray
    vertical: np.ndarray
    lines: np.ndarray
    header: dict[str, Any] = field(default_factory=dict)
    kind: Literal["wheel", "rail"] | None = None
    length_factor: float | None = None
    z_up: bool | None = None
    transforms: list[str] = field(default_factory=list)

    def line_of(self, index: int) -> int:
        """1-based file line of point ``index``."""
        return int(self.lines[index])


def parse_number_row(
    text: str, path: Path, line_number: int, min_columns: int = 2, fix: str = "fix or remove the line"
) -> list[float]:
    """Parse a whitespace-, comma- or semicolon-separated row of numbers.

    ``fix`` ends the message of a non-numeric token (what the format allows there).

    Raises
    ------
    ProfileFormatError
        If a token is not a number or the row has fewer than ``min_columns`` values.
    """
    tokens = text.replace(",", " ").replace(";", " ").replace("\t", " ").split()
    try:
        values = [float(token) for token in tokens]
    except ValueError:
        bad = next(t for t in tokens if not _is_float(t))
        raise ProfileFormatError(
            f"{path}: line {line_number}: {bad!r} is not a number "
            f"(expected at least {min_columns} numeric columns, got {text.strip()!r}); {fix}"
        ) from None
    if len(values) < min_columns:
        raise ProfileFormatError(
            f"{path}: line {line_number}: expected at least {min_columns} numeric columns, "
            f"got {len(values)} in {text.strip()!r}; the file may be truncated"
        )
    return values


def _is_float(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def read_text_lines(path: Path) -> list[str]:
    """Read a profile file as text lines; MiniProf files are often Windows-1252."""
    data = path.read_bytes()
    if b"\x00" in data:
        raise ProfileFormatError(f"{path}: binary data (NUL bytes); not a text profile file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = data.decode("cp1252", errors="replace")
    return text.splitlines()
