"""The one place where numba options are set for contact_tables kernels.

``cache=True`` keeps compiled code between runs; ``nogil=True`` lets threads run kernels in
parallel; no ``fastmath`` (its no-NaN assumption would delete ``isnan`` checks).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

__all__ = ["jit", "parallel_jit", "prange", "thread_count", "drop_stale_compiled_code"]

prange = numba.prange

#: The file beside numba's cache files that records which kernel sources they were compiled from.
SOURCES_STAMP = "kernel-sources.sha256"


def drop_stale_compiled_code(cached: list[Path], sources: list[Path]) -> None:
    """Delete numba's cached code in the packages ``cached`` if any kernel source in ``sources`` changed.

    numba checks a cached kernel against its own file's timestamp only, but the machine code
    of a kernel holds the kernels it calls from other files compiled into it. After such a
    file changes (a ``git pull`` into an editable install), the caller's cache would still
    run the old callee. So a digest of every source file of the packages ``sources`` is kept
    beside the cache of the first of ``cached``; when it differs, the ``.nbi``/``.nbc``
    files of all ``cached`` packages are deleted and recompiled on use. Called before any
    kernel is defined. A package directory that cannot be written (a read-only install) keeps
    numba's own check.
    """
    digest = hashlib.sha256()
    for path in sorted(file for directory in sources for file in directory.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    stamp = cached[0] / "__pycache__" / SOURCES_STAMP
    try:
        if stamp.read_text() == digest.hexdigest():
            return
    except OSError:
        pass  # no stamp yet
    try:
        for directory in cached:
            for compiled in (directory / "__pycache__").glob("*.nb[ic]"):
                compiled.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        temporary = stamp.with_name(f".{stamp.name}.{os.getpid()}")
        temporary.write_text(digest.hexdigest())
        temporary.replace(stamp)
    except OSError:
        pass


_HERE = Path(__file__).parent
drop_stale_compiled_code([_HERE], [_HERE])


def jit(function):
    """Compile a kernel: cached, GIL released, IEEE arithmetic."""
    return numba.njit(cache=True, nogil=True)(function)


def parallel_jit(function):
    """Compile a kernel whose outer loop is a ``prange``."""
    return numba.njit(cache=True, nogil=True, parallel=True)(function)


def thread_count() -> int:
    """Threads numba's ``prange`` runs on now."""
    return numba.get_num_threads()
