"""Memory checks before long work: refuse a job that cannot fit, before it starts."""

from __future__ import annotations

import os

__all__ = ["available_memory", "check_memory", "InsufficientMemoryError"]


class InsufficientMemoryError(ValueError):
    """A job that needs more memory than the machine has available: sized, with the fix."""


def available_memory() -> int | None:
    """Bytes a new allocation can take without swapping (Linux ``MemAvailable``), or None where unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as stream:
            for line in stream:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None


def _size(count: float) -> str:
    return f"{count / 2**30:.1f} GiB" if count >= 2**30 else f"{count / 2**20:.0f} MiB"


def check_memory(needed: float, what: str, fix: str) -> None:
    """Raise :class:`InsufficientMemoryError` if ``needed`` bytes exceed the memory available.

    ``what`` names the job (``"a 2401 x 12001 grid"``), ``fix`` says how to make it smaller.
    """
    available = available_memory()
    if available is not None and needed > available:
        raise InsufficientMemoryError(
            f"{what} needs about {_size(needed)} of memory and {_size(available)} is available; {fix}"
        )
