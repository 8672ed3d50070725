"""Package attributes imported on first use (PEP 562), so that ``import package`` and the CLI start fast.

A package lists where each public name lives; the first access imports that module (numba,
xarray and scipy load only when a name that needs them is used) and keeps the value. Any
other submodule is reached as an attribute too (``dynamics.vehicles``), as an eager package's
would be once imported.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable


def lazy_attributes(package: str, where: dict[str, str]) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package``: ``where`` maps each name to its module, relative (``".build"``).

    A name that is its module's last part and not an attribute of it (``"rolling": ".rolling"``)
    is the module itself.
    """

    def __getattr__(name: str) -> object:
        if name not in where:
            try:
                return importlib.import_module(f".{name}", package)
            except ModuleNotFoundError as missing:
                if missing.name != f"{package}.{name}":
                    raise
                raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        module = importlib.import_module(where[name], package)
        is_module = where[name].rsplit(".", 1)[-1] == name and not hasattr(module, name)
        value = module if is_module else getattr(module, name)
        setattr(importlib.import_module(package), name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(where)

    return __getattr__, __dir__
