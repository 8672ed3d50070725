"""numba's cached kernels are dropped when any kernel source they may have compiled in changes.

numba checks a cached kernel only against its own file, while its machine code holds the
kernels it calls from other files; ``drop_stale_compiled_code`` keys the caches on every
source they depend on.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numba

from contact_tables._kernels._jit import SOURCES_STAMP, compile_notice, drop_stale_compiled_code


def _package(root, name, source):
    package = root / name
    (package / "__pycache__").mkdir(parents=True)
    (package / "kernels.py").write_text(source)
    return package


def _compile(package):
    """Stand-ins for numba's index and code files."""
    for suffix in ("nbi", "nbc"):
        (package / "__pycache__" / f"kernels.step-10.py311.{suffix}").write_bytes(b"compiled")


def _cached(package):
    return sorted(path.suffix for path in (package / "__pycache__").glob("*.nb[ic]"))


def test_caches_stay_while_the_sources_stay_and_go_when_a_callee_changes(tmp_path):
    caller = _package(tmp_path, "caller", "def step(): return callee()\n")
    callee = _package(tmp_path, "callee", "def callee(): return 1\n")
    _compile(caller)
    drop_stale_compiled_code([caller], [caller, callee])  # no stamp yet: whatever is there is of unknown origin
    assert _cached(caller) == [] and (caller / "__pycache__" / SOURCES_STAMP).exists()
    _compile(caller)
    drop_stale_compiled_code([caller], [caller, callee])  # nothing changed
    assert _cached(caller) == [".nbc", ".nbi"]
    (callee / "kernels.py").write_text("def callee(): return 2\n")  # the caller's file is untouched
    drop_stale_compiled_code([caller], [caller, callee])
    assert _cached(caller) == []


def test_a_cache_that_cannot_be_written_is_no_error(tmp_path):
    # (A read-only install; here `__pycache__` is a file, as a permission test fails as root.)
    package = tmp_path / "package"
    package.mkdir()
    (package / "kernels.py").write_text("x = 1\n")
    (package / "__pycache__").write_text("not a directory")
    drop_stale_compiled_code([package], [package])
    assert (package / "__pycache__").read_text() == "not a directory"


def _compile_with_numba(root, cache):
    """Run the package's real cached kernel in a fresh interpreter caching under ``cache`` (NUMBA_CACHE_DIR)."""
    environment = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    subprocess.run([sys.executable, "-c", "import package.kernels"], cwd=root, env=environment, check=True)
    return sorted(path.suffix for path in cache.rglob("*.nb[ic]"))


def test_caches_under_numba_cache_dir_are_checked_too(tmp_path, monkeypatch):
    # numba names the folder under NUMBA_CACHE_DIR itself: the caches come from a real numba run.
    package = _package(
        tmp_path, "package", "import numba\n\n@numba.njit(cache=True)\ndef one():\n    return 1\n\none()\n"
    )
    (package / "__init__.py").write_text("")
    callee = _package(tmp_path, "callee", "def callee(): return 1\n")
    cache = tmp_path / "numba-cache"
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(cache))
    assert _compile_with_numba(tmp_path, cache) == [".nbc", ".nbi"]
    drop_stale_compiled_code([package], [package, callee])  # no stamp there yet
    assert sorted(path.suffix for path in cache.rglob("*.nb[ic]")) == []
    assert _compile_with_numba(tmp_path, cache) == [".nbc", ".nbi"]
    drop_stale_compiled_code([package], [package, callee])  # nothing changed
    assert sorted(path.suffix for path in cache.rglob("*.nb[ic]")) == [".nbc", ".nbi"]
    (callee / "kernels.py").write_text("def callee(): return 2\n")
    drop_stale_compiled_code([package], [package, callee])
    assert sorted(path.suffix for path in cache.rglob("*.nb[ic]")) == []


def test_an_empty_numba_cache_dir_is_stamped_so_its_new_caches_last(tmp_path, monkeypatch):
    # The first import under a new NUMBA_CACHE_DIR finds no folder; numba then caches there.
    # The next import must keep that code (it was compiled from the same sources).
    package = _package(
        tmp_path, "package", "import numba\n\n@numba.njit(cache=True)\ndef one():\n    return 1\n\none()\n"
    )
    (package / "__init__.py").write_text("")
    cache = tmp_path / "new-numba-cache"
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(cache))
    drop_stale_compiled_code([package], [package])  # the import, before any kernel exists
    assert _compile_with_numba(tmp_path, cache) == [".nbc", ".nbi"]
    drop_stale_compiled_code([package], [package])  # the next import: same sources
    assert sorted(path.suffix for path in cache.rglob("*.nb[ic]")) == [".nbc", ".nbi"]


def test_the_compile_notice_speaks_only_when_numba_compiles():
    """A fresh kernel compiles inside the block: one notice with the estimate, then the time.

    The same kernel called again is already compiled (as a kernel loaded from numba's cache
    is): nothing is said.
    """

    @numba.njit
    def twice(x):
        return 2.0 * x

    heard = []
    with compile_notice("a moment", heard.append):
        assert twice(1.5) == 3.0
        assert twice(2.5) == 5.0  # same signature: no second compilation, no second notice
    assert len(heard) == 2, heard
    assert heard[0].startswith("compiling the numerical kernels for first use (a moment;")
    assert heard[1].startswith("compiled in ") and heard[1].endswith(" s, cached")

    heard.clear()
    with compile_notice("a moment", heard.append):
        assert twice(4.0) == 8.0
    assert heard == []
