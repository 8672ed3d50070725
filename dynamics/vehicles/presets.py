"""The bundled vehicles, ready to run: ``dynamics.presets.bogie("manchester-1", table)``.

Each preset is a TOML file in ``dynamics/data/vehicles/`` with its sources
(:func:`list_presets`, :func:`load_preset`); :func:`wheelset`, :func:`bogie` and
:func:`articulated` pair one with a contact table as a :class:`dynamics.Vehicle`.
"""

from __future__ import annotations

from .vehicle import articulated, bogie, list_presets, load_preset, wheelset

__all__ = ["wheelset", "bogie", "articulated", "list_presets", "load_preset"]
