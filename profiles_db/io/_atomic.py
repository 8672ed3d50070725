"""Atomic file output, and the checks a command makes of its outputs before any work.

:func:`atomic_output` writes to a temporary ``.NAME.HOST-PID.XXXX.part`` beside the target,
then renames it into place. A process killed mid-write leaves its part behind; the next
write or check in that folder removes the parts of processes of this host that no longer
run, and any older than :data:`STALE_PART_AGE`.
"""

from __future__ import annotations

import contextlib
import os
import socket
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

__all__ = ["atomic_output", "atomic_write_text", "check_output", "prepare_output_folder", "OutputPathError"]

#: A part this old is stale wherever it was written (no write takes a day). [s]
STALE_PART_AGE = 86400.0


class OutputPathError(ValueError):
    """An output file or folder that cannot be written: named, with the fix."""


def _host() -> str:
    """The host name as parts carry it (dots made underscores: a part's fields are dot-separated)."""
    return socket.gethostname().replace(".", "_")


def _owner_tag() -> str:
    """``HOST-PID`` of this process, as its parts carry it."""
    return f"{_host()}-{os.getpid()}"


def _is_stale(part: Path, host: str) -> bool:
    """A part left by a process of ``host`` that no longer runs, or one older than :data:`STALE_PART_AGE`."""
    try:
        if time.time() - part.stat().st_mtime > STALE_PART_AGE:
            return True
    except FileNotFoundError:
        return False
    fields = part.name.removesuffix(".part").rsplit(".", 2)  # ".NAME", "HOST-PID", random letters
    owner = fields[-2] if len(fields) == 3 else ""
    part_host, _, pid = owner.rpartition("-")
    if part_host != host or not pid.isdigit():
        return False
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return True
    except PermissionError:  # another user's process: alive
        return False
    return False


def remove_stale_parts(folder: str | Path) -> list[Path]:
    """Remove the parts interrupted writes left in ``folder`` (see the module); returns them."""
    host = _host()
    removed = []
    for part in Path(folder).glob(".*.part"):
        if _is_stale(part, host):
            part.unlink(missing_ok=True)
            removed.append(part)
    return removed


@contextlib.contextmanager
def atomic_output(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path`` in one rename.

    Readers never see a half-written file, and an interrupted write leaves no file or the
    previous one (a killed process leaves its part, removed by the next write there). The
    result gets the usual permissions (0666 less the umask).
    """
    path = Path(path)
    remove_stale_parts(path.parent)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.{_owner_tag()}.", suffix=".part", dir=path.parent)
    os.close(handle)
    try:
        yield Path(temporary)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_output`)."""
    with atomic_output(path) as temporary:
        temporary.write_text(text, encoding="utf-8", newline="\n")


def _probe(folder: Path, label: str) -> None:
    """Create and remove a file in ``folder``: raise :class:`OutputPathError` if it cannot be written."""
    try:
        handle, probe = tempfile.mkstemp(prefix=".write-check.", dir=folder)
    except OSError as error:
        raise OutputPathError(
            f"{label}: cannot write in {folder} ({error.strerror}); choose a folder you can write to"
        ) from None
    os.close(handle)
    os.unlink(probe)


def check_output(path: str | Path, option: str = "--output") -> Path:
    """Check, before any work, that the file ``path`` can be written atomically; returns it.

    Its folder must exist and be writable, and ``path`` must not be a folder. Stale parts of
    interrupted writes there are removed.

    Raises
    ------
    OutputPathError
        Naming the option, the path and the fix.
    """
    path = Path(path)
    label = f"{option} {path}"
    if path.is_dir():
        raise OutputPathError(f"{label} is a folder; give a file name in it")
    folder = path.parent
    if not folder.is_dir():
        raise OutputPathError(f"{label}: the folder {folder} does not exist; create it first (mkdir -p {folder})")
    _probe(folder, label)
    remove_stale_parts(folder)
    return path


def prepare_output_folder(folder: str | Path, option: str = "--output") -> Path:
    """Create the output folder ``folder`` if need be and check it is writable, before any work; returns it.

    Raises
    ------
    OutputPathError
        ``folder`` is a file, or cannot be created or written.
    """
    folder = Path(folder)
    label = f"{option} {folder}"
    if folder.exists() and not folder.is_dir():
        raise OutputPathError(f"{label} is a file; give a folder for the outputs")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OutputPathError(f"{label}: cannot create the folder ({error.strerror})") from None
    _probe(folder, label)
    remove_stale_parts(folder)
    return folder
