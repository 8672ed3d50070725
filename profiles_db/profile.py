"""The :class:`Profile` value type: one wheel or rail cross-section in the profile frame.

Frame and signs: see ``docs/conventions.md`` (profile frame). In short, ``s`` is the lateral
coordinate and ``z`` the height, both in metres. Wheel: origin on the tape circle, flange at
negative ``s``, ``z`` = increase of rolling radius. Rail: origin at the rail's reference
point (the top of the head on its axis), gauge side at negative ``s``, ``z`` up.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

import numpy as np

__all__ = ["Profile", "KINDS", "check_inclination", "STEEPEST_INCLINATION"]

KINDS = ("wheel", "rail")

#: The steepest rail inclination taken (its tangent): 1:20 and 1:40 are in use, 1:30 in places. [1]
STEEPEST_INCLINATION = 0.1


def check_inclination(value: float, label: str = "inclination") -> float:
    """``value`` as a rail inclination's tangent, refused where no rail is inclined that much.

    Raises
    ------
    ValueError
        ``|value| > STEEPEST_INCLINATION`` or not finite (``--inclination 1/4`` for 1/40).
    """
    tangent = float(value)
    if not (math.isfinite(tangent) and abs(tangent) <= STEEPEST_INCLINATION):
        ratio = f" (1:{1 / tangent:.3g})" if math.isfinite(tangent) and tangent else ""
        raise ValueError(
            f"{label}={tangent:g}{ratio} is steeper than any rail's inclination (1:40 = 0.025 and 1:20 = 0.05 are "
            f"in use, 1:{1 / STEEPEST_INCLINATION:g} at most): give its tangent, e.g. 1/40"
        )
    return tangent


#: Canonical points are rounded to this many decimals of a metre (0.1 nm) before hashing,
#: so that the hash does not depend on the last bit of a floating-point conversion.
_HASH_DECIMALS = 10


def _frozen_array(values: Any, name: str) -> np.ndarray:
    array = np.array(values, dtype=np.float64, copy=True).reshape(-1)
    array.flags.writeable = False
    return array


@dataclass(frozen=True, slots=True, eq=False)
class Profile:
    """A wheel or rail profile in the project's profile frame.

    Parameters
    ----------
    name : str
        Readable name (registry name or file stem).
    kind : {"wheel", "rail"}
        What the profile is.
    s : ndarray of shape (n,)
        Lateral coordinate of the points, ordered from the flange (wheel) or gauge (rail)
        side to the field side. [m]
    z : ndarray of shape (n,)
        Height: radius increase for a wheel, height above the reference point for a rail. [m]
    inclination : float or None
        For a rail that is already inclined (canted) in its points, the tangent of the
        inclination (e.g. ``1/40``); ``None`` for an upright rail or a wheel. [1]
    metadata : mapping
        Where the points came from, kept verbatim: file, header fields in their original
        units, comment, and ``transforms`` (the list of what the reader did).

    Notes
    -----
    A profile is a polyline: ``s`` need not increase monotonically (vertical or undercut
    flanks are allowed), but the curve must be simple. Use
    :func:`profiles_db.curation.check_geometry` to validate one.
    """

    name: str
    kind: Literal["wheel", "rail"]
    s: np.ndarray
    z: np.ndarray
    inclination: float | None = None
    metadata: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"Profile kind must be one of {KINDS}, got {self.kind!r}")
        s = _frozen_array(self.s, "s")
        z = _frozen_array(self.z, "z")
        if s.shape != z.shape:
            raise ValueError(f"Profile {self.name!r}: s and z must have the same length, got {s.size} and {z.size}")
        if self.kind == "wheel" and self.inclination is not None:
            raise ValueError(f"Profile {self.name!r}: only a rail can carry an inclination")
        object.__setattr__(self, "s", s)
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "metadata", MappingProxyType(dict(self.metadata)))

    @property
    def points(self) -> np.ndarray:
        """Points as an array of shape (n, 2), columns ``s`` and ``z``. [m]"""
        return np.column_stack([self.s, self.z])

    @property
    def sha256(self) -> str:
        """SHA-256 of the kind and the canonical points (rounded to 0.1 nm)."""
        digest = hashlib.sha256(self.kind.encode())
        digest.update(np.ascontiguousarray(np.round(self.points, _HASH_DECIMALS)).tobytes())
        return digest.hexdigest()

    @property
    def transforms(self) -> tuple[str, ...]:
        """What the reader or generator did to the source points, in order."""
        return tuple(self.metadata.get("transforms", ()))

    def __len__(self) -> int:
        return int(self.s.size)

    def __repr__(self) -> str:
        extra = "" if self.inclination is None else f", inclination={self.inclination:.6g}"
        return (
            f"Profile(name={self.name!r}, kind={self.kind!r}, n={len(self)}, "
            f"s=[{self.s.min() * 1e3:.3f}, {self.s.max() * 1e3:.3f}] mm{extra})"
        )

    def replace(self, **changes: Any) -> Profile:
        """Return a copy with some fields changed (like :func:`dataclasses.replace`)."""
        values = {
            "name": self.name,
            "kind": self.kind,
            "s": self.s,
            "z": self.z,
            "inclination": self.inclination,
            "metadata": dict(self.metadata),
        }
        values.update(changes)
        return Profile(**values)

    def with_transform(self, s: np.ndarray, z: np.ndarray, note: str) -> Profile:
        """Return a copy with new points and ``note`` appended to ``transforms``."""
        metadata = dict(self.metadata)
        metadata["transforms"] = [*self.metadata.get("transforms", ()), note]
        return self.replace(s=s, z=z, metadata=metadata)
