"""Readers and writers of profile files; the only place where millimetres are handled.

:func:`read_raw` picks the reader by file suffix (``.prr``/``.prw`` SIMPACK,
``.whl``/``.ban`` MiniProf, anything else plain text/CSV, with a look at the content
for unknown suffixes); :func:`~profiles_db.io.frame.to_profile` brings the result into
the profile frame. :func:`write_profile` writes CSV or SIMPACK by the output suffix.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ProfileFormatError
from ..profile import Profile
from ._atomic import OutputPathError, atomic_output, check_output, prepare_output_folder
from ._memory import InsufficientMemoryError, check_memory
from ._raw import RawProfile, read_text_lines
from .miniprof import read_miniprof
from .simpack import read_simpack, write_simpack
from .text import read_text, write_csv

__all__ = [
    "read_raw",
    "to_profile",
    "write_profile",
    "atomic_output",
    "check_output",
    "prepare_output_folder",
    "OutputPathError",
    "check_memory",
    "InsufficientMemoryError",
    "RawProfile",
    "FORMATS",
]

FORMATS = {
    ".prr": read_simpack,
    ".prw": read_simpack,
    ".whl": read_miniprof,
    ".ban": read_miniprof,
}
WRITERS = {".csv": write_csv, ".txt": write_csv, ".prr": write_simpack, ".prw": write_simpack}


def read_raw(path: str | Path) -> RawProfile:
    """Read a profile file with the reader its suffix (or content) calls for.

    Raises
    ------
    ProfileFormatError
        The file is missing, empty or unreadable by the chosen reader.
    """
    path = Path(path)
    if not path.is_file():
        raise ProfileFormatError(f"{path}: no such file")
    reader = FORMATS.get(path.suffix.lower())
    if reader is None:
        head = "\n".join(read_text_lines(path)[:40]).lower()
        if "header.begin" in head or "point.begin" in head:
            reader = read_simpack
        elif "miniprof" in head or "columndef=" in head or "xypoints=" in head:
            reader = read_miniprof
        else:
            reader = read_text
    return reader(path)


def write_profile(profile: Profile, path: str | Path) -> None:
    """Write a profile by the output suffix: ``.csv``/``.txt`` CSV in mm, ``.prr``/``.prw`` SIMPACK.

    Raises
    ------
    ProfileFormatError
        Unknown suffix, or a SIMPACK suffix that does not match the profile kind.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in WRITERS:
        raise ProfileFormatError(f"{path}: cannot write {suffix!r} files; use one of {', '.join(sorted(WRITERS))}")
    expected = {".prr": "rail", ".prw": "wheel"}.get(suffix)
    if expected is not None and expected != profile.kind:
        raise ProfileFormatError(
            f"{path}: {suffix} is a SIMPACK {expected} file but {profile.name!r} is a {profile.kind}; "
            f"use {'.prw' if profile.kind == 'wheel' else '.prr'}"
        )
    WRITERS[suffix](profile, path)


def __getattr__(name: str):
    """``to_profile`` on first use: its module (the frame's curation) loads scipy, which the CLI need not."""
    if name == "to_profile":
        from .frame import to_profile

        return to_profile
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
