"""The one place where numba options are set for the dynamics kernels (the creep laws among them).

Cached, GIL released, no fastmath (it would drop the NaN checks), and NumPy's error model:
a division by zero gives inf or NaN, which the kernels report through their status, instead
of raising inside a kernel.

The kernels a simulation calls at every evaluation (the table lookup, the contact forces, the
models' right-hand sides, the RK4 step) are compiled with :func:`jit_borrowing`: without
numba's reference counting of arrays. Counting costs an atomic increment and decrement per
array each time a kernel with branches takes, unpacks or slices one, and those kernels pass
dozens of arrays per evaluation: measured on this project's wheelset right-hand side, most
of its time (``tools/bench_dynamics.py``). Such a kernel only borrows the arrays its caller
owns: it must not allocate or return an array (numba refuses to compile one that does).
"""

from __future__ import annotations

from pathlib import Path

import numba

import contact_tables._kernels
from contact_tables._kernels._jit import drop_stale_compiled_code

__all__ = ["jit", "jit_borrowing", "jit_borrowing_inline"]

_HERE = Path(__file__).parent
#: This package and its subpackages (one per wing of ``dynamics``).
_PACKAGES = [_HERE, *sorted(init.parent for init in _HERE.glob("*/__init__.py"))]
# The online stage's kernels (the creep laws among them) call each other and the contact search's kernels.
drop_stale_compiled_code(_PACKAGES, [*_PACKAGES, Path(contact_tables._kernels.__file__).parent])

_OPTIONS = {"cache": True, "nogil": True, "error_model": "numpy"}


def jit(function):
    """Compile a kernel: cached, GIL released, no fastmath (it would drop the NaN checks).

    Reference counting is asked for explicitly: numba would otherwise compile a kernel
    called from a :func:`jit_borrowing` one without it, and one that allocates (FASTSIM's
    grid, the online contact search) would not compile.
    """
    return numba.njit(**_OPTIONS, _nrt=True)(function)


def jit_borrowing(function):
    """:func:`jit` without reference counting: for kernels that neither allocate nor return arrays."""
    return numba.njit(**_OPTIONS, _nrt=False)(function)


def jit_borrowing_inline(function):
    """:func:`jit_borrowing`, inlined into every caller (numba IR).

    For the table lookup and its small helpers: a call between compiled kernels that LLVM
    does not inline passes every array as its fields (15 words for a 5-D one), and the
    lookup takes thirteen arrays. Inlined, the batch lookups ran 1.2 to 1.4 times faster
    (the two versions compiled side by side in one process; ``tools/bench_online.py``:
    1.41 against 1.00 million random full lookups per second). The cost is compile time in
    every caller.
    """
    return numba.njit(**_OPTIONS, _nrt=False, inline="always")(function)
