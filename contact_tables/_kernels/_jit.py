"""The one place where numba options are set for contact_tables kernels.

``cache=True`` keeps compiled code between runs; ``nogil=True`` lets threads run kernels in
parallel; no ``fastmath`` (its no-NaN assumption would delete ``isnan`` checks).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numba
from numba.core import caching, event
from numba.misc.appdirs import AppDirs

__all__ = [
    "jit",
    "jit_borrowing",
    "jit_vectorising",
    "parallel_jit",
    "prange",
    "thread_count",
    "drop_stale_compiled_code",
    "compile_notice",
]

prange = numba.prange

#: The file beside numba's cache files that records which kernel sources they were compiled from.
SOURCES_STAMP = "kernel-sources.sha256"


def drop_stale_compiled_code(cached: list[Path], sources: list[Path]) -> None:
    """Delete numba's cached code in the packages ``cached`` if any kernel source in ``sources`` changed.

    numba checks a cached kernel against its own file only, but the machine code of a kernel
    holds the kernels it calls from other files compiled into it. After such a file changes
    (a ``git pull`` into an editable install), the caller's cache would still run the old
    callee. So a digest of every source file of the packages ``sources`` is kept beside the
    cache of the first of ``cached``; when it differs, the ``.nbi``/``.nbc`` files of all
    ``cached`` packages are deleted and recompiled on use. Each place numba may cache in is
    checked (:func:`_cache_folders`). Called before any kernel is defined. A cache folder
    that cannot be written keeps numba's own check.
    """
    digest = hashlib.sha256()
    for path in sorted(file for directory in sources for file in directory.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    places = [_cache_folders(package) for package in cached]
    used = _place_numba_uses(cached[0])
    for place, folders in enumerate(zip(*places, strict=True)):
        if place != used and not any(folder.is_dir() for folder in folders):
            continue  # numba has not cached there, and will not in this process
        _drop_if_stale(list(folders), digest.hexdigest())


def _cache_folders(package: Path) -> list[Path]:
    """Where numba may keep a package's compiled kernels: its ``__pycache__`` first.

    Then the user-wide cache numba falls back to when ``__pycache__`` cannot be written, and
    the folder under ``NUMBA_CACHE_DIR`` when that is set (both named as numba names them,
    ``<package>_<sha1 of its path>``: ``get_suitable_cache_subpath`` of numba's cache
    locators, a class method of their base class in every numba this project supports).
    """
    subfolder = caching._CacheLocator.get_suitable_cache_subpath(str(package / "__init__.py"))
    folders = [package / "__pycache__", Path(AppDirs(appname="numba", appauthor=False).user_cache_dir) / subfolder]
    if numba.config.CACHE_DIR:
        folders.append(Path(numba.config.CACHE_DIR) / subfolder)
    return folders


def _place_numba_uses(package: Path) -> int:
    """Which of :func:`_cache_folders` numba caches in now: ``NUMBA_CACHE_DIR``, else ``__pycache__`` if writable.

    The order of numba's cache locators. The place numba will write to is stamped at import
    even before it holds any code, so that the code numba then writes there is known to be
    compiled from the sources of this import.
    """
    if numba.config.CACHE_DIR:
        return 2
    pycache = package / "__pycache__"
    writable = os.access(pycache, os.W_OK) if pycache.is_dir() else os.access(package, os.W_OK)
    return 0 if writable else 1


def _drop_if_stale(folders: list[Path], digest: str) -> None:
    """Delete the compiled code in ``folders`` unless the stamp in the first holds ``digest``; stamp it."""
    stamp = folders[0] / SOURCES_STAMP
    try:
        if stamp.read_text() == digest:
            return
    except OSError:
        pass  # no stamp yet
    try:
        for folder in folders:
            for compiled in folder.glob("*.nb[ic]"):
                compiled.unlink(missing_ok=True)
        stamp.parent.mkdir(parents=True, exist_ok=True)
        temporary = stamp.with_name(f".{stamp.name}.{os.getpid()}")
        temporary.write_text(digest)
        temporary.replace(stamp)
    except OSError:
        pass


_HERE = Path(__file__).parent
drop_stale_compiled_code([_HERE], [_HERE])


def jit(function):
    """Compile a kernel: cached, GIL released, IEEE arithmetic.

    Reference counting is asked for explicitly: numba would otherwise compile a kernel called
    from a :func:`jit_borrowing` one without it, and one that allocates would not compile.
    """
    return numba.njit(cache=True, nogil=True, _nrt=True)(function)


def jit_borrowing(function):
    """:func:`jit` without numba's reference counting: for kernels that neither allocate nor return arrays.

    Counting costs an atomic increment and decrement per array each time a kernel takes or
    unpacks one, and the search's inner kernels take the packed assembly (seven arrays) at
    every gap evaluation. Such a kernel borrows the arrays its caller owns.
    """
    return numba.njit(cache=True, nogil=True, _nrt=False)(function)


def jit_vectorising(function):
    """:func:`jit_borrowing` with numpy's error model: for a loop over arrays that LLVM should vectorise.

    Python's error model checks every division for a zero divisor and raises, a branch out of
    the loop that keeps LLVM from vectorising it; numpy's gives inf or NaN, which the loop
    masks itself.
    """
    return numba.njit(cache=True, nogil=True, _nrt=False, error_model="numpy")(function)


def parallel_jit(function):
    """Compile a kernel whose outer loop is a ``prange``."""
    return numba.njit(cache=True, nogil=True, parallel=True)(function)


def thread_count() -> int:
    """Threads numba's ``prange`` runs on now."""
    return numba.get_num_threads()


class _CompileWatch(event.Listener):
    """Times numba's compilations (cache misses: loading cached code is none), in any thread."""

    def __init__(self, on_first: Callable[[], None]):
        self.on_first, self.lock = on_first, threading.Lock()
        self.depth, self.since, self.seconds, self.compiled = 0, 0.0, 0.0, False

    def on_start(self, _event) -> None:
        with self.lock:
            if self.depth == 0:  # an outermost compilation (the callees' are nested in it)
                self.since = time.perf_counter()
                if not self.compiled:
                    self.compiled = True
                    self.on_first()
            self.depth += 1

    def on_end(self, _event) -> None:
        with self.lock:
            self.depth -= 1
            if self.depth == 0:
                self.seconds += time.perf_counter() - self.since


@contextlib.contextmanager
def compile_notice(estimate: str, write: Callable[[str], None]) -> Iterator[None]:
    """Say through ``write`` when numba first compiles inside the block (``estimate``: how long), and for how long.

    Nothing is said when every kernel comes from numba's cache.
    """
    watch = _CompileWatch(lambda: write(f"compiling the numerical kernels for first use ({estimate}; cached for "
                                        "later runs) ..."))  # fmt: skip
    with event.install_listener("numba:compile", watch):
        yield
    if watch.compiled:
        write(f"compiled in {watch.seconds:.0f} s, cached")
