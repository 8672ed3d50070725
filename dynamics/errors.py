"""Exceptions and warnings raised by :mod:`dynamics`."""

from __future__ import annotations

__all__ = ["OutOfTableRangeError", "TableMismatchError", "ConfigError", "RunInterrupted"]


class OutOfTableRangeError(ValueError):
    """A query outside a contact table (or NaN): names the quantity, the value and the range."""


class TableMismatchError(ValueError):
    """A contact table that does not fit what the model expects (kind, candidates, profiles)."""


class ConfigError(ValueError):
    """A malformed run configuration: names the section, the key and the accepted values."""


class RunInterrupted(KeyboardInterrupt):
    """A run stopped by Ctrl-C; ``result`` holds everything up to that moment (event ``"interrupted"``)."""

    def __init__(self, result):
        super().__init__(f"interrupted at t = {result.attrs['event_time']:.3f} s")
        self.result = result
