"""The one place where numba options are set for dynamics kernels and creep laws.

Cached, GIL released, no fastmath (it would drop the NaN checks), and NumPy's error model:
a division by zero gives inf or NaN, which the kernels report through their status, instead
of raising inside a kernel.
"""

from __future__ import annotations

import numba

__all__ = ["jit", "jit_inline"]


def jit(function):
    """Compile a kernel: cached, GIL released, no fastmath (it would drop the NaN checks)."""
    return numba.njit(cache=True, nogil=True, error_model="numpy")(function)


def jit_inline(function):
    """:func:`jit`, inlined into every caller (numba IR): for a hot body shared by two entry points."""
    return numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")(function)
