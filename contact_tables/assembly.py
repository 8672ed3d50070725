"""The wheel/rail assembly: profiles per side and how they sit in the track.

Frames and signs: ``docs/conventions.md``. Every profile is given in the profile frame,
which is the left-hand side's; the right-hand side uses the same canonical definition,
mirrored by the contact search. Placement:

* a wheel's tape circle lies ``flange_back / 2 + tape_offset`` from the wheelset centre
  (0.750 m by default), so the wheel point ``s`` sits at axle coordinate
  ``flange_back / 2 + tape_offset + s``;
* a rail is inclined by ``inclination`` (unless its points already are), then shifted so
  that its gauge point, ``gauge_height`` below the reference, lies ``gauge / 2`` from the
  track centre. The reference is the highest point of the (inclined) head for
  ``gauge_reference="top"`` and the profile's own origin for ``"origin"`` (as EN 15302
  does for Rail A); the reference is placed at track height 0.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

import profiles_db
from profiles_db import Profile
from profiles_db.generators import incline
from profiles_db.profile import check_inclination

from .errors import AssemblyError

__all__ = ["Assembly", "BuiltAssembly", "RailPlacement", "SIDES"]

SIDES = ("left", "right")


@dataclass(frozen=True)
class RailPlacement:
    """How a (canonical, left-hand) rail profile sits in the track.

    Attributes
    ----------
    profile : Profile
        The rail as used: inclined if the assembly inclined it.
    lateral_offset : float
        Track y of the profile origin: ``y = lateral_offset + s``. [m]
    vertical_offset : float
        Track z of the profile origin: ``z = vertical_offset + z_profile``. [m]
    inclination_applied : float
        Inclination the assembly applied (0 when the points were used as given). [1]
    """

    profile: Profile
    lateral_offset: float
    vertical_offset: float
    inclination_applied: float

    def to_profile_s(self, y_track: np.ndarray, z_track: np.ndarray) -> np.ndarray:
        """Lateral position on the rail profile *as given* of track points (left-canonical). [m]"""
        s = np.asarray(y_track) - self.lateral_offset
        z = np.asarray(z_track) - self.vertical_offset
        if self.inclination_applied == 0.0:
            return s
        angle = np.arctan(self.inclination_applied)
        return np.cos(angle) * s + np.sin(angle) * z


def _resolve(value: str | Profile | None, kind: str, label: str) -> Profile | None:
    if value is None:
        return None
    profile = profiles_db.resolve(value) if isinstance(value, str) else value
    if not isinstance(profile, Profile):
        raise AssemblyError(
            f"{label} must be a registry name, a profile file or a profiles_db.Profile, got {type(value).__name__}"
        )
    if profile.kind != kind:
        raise AssemblyError(f"{label}: {profile.name!r} is a {profile.kind} profile, expected a {kind}")
    return profile


def _positive(label: str, value: float, low: float, high: float) -> None:
    if not (np.isfinite(value) and low < value < high):
        raise AssemblyError(f"{label}={value} is outside ({low:g}, {high:g}); give it in SI units")


@dataclass(frozen=True)
class Assembly:
    """A wheelset on a track: profiles per side and the assembly dimensions (SI).

    Parameters
    ----------
    wheel, rail : str or Profile, optional
        Profile for both sides: a spec of :func:`profiles_db.resolve` (registry name or file, options
        after a colon) or a :class:`profiles_db.Profile`.
    wheel_left, wheel_right, rail_left, rail_right : str or Profile, optional
        Per-side profiles (asymmetric pairs), each in the canonical left-hand frame.
    inclination : float or "as-given"
        Rail inclination (tangent: 1/40, 1/20, 0) applied to upright rails; a rail whose
        points are already inclined is used as given when this matches it or is
        ``"as-given"``.
    gauge : float
        Track gauge between the gauge faces. [m]
    gauge_height : float
        Depth of the gauge-measuring point below the reference. [m]
    gauge_reference : {"top", "origin"}
        Reference of ``gauge_height``: top of the inclined head, or the profile origin.
    flange_back : float
        Flange-back (back-to-back) distance. [m]
    tape_offset : float
        Tape circle from the wheel back face. [m]
    nominal_radius : float
        Rolling radius at the tape circle. [m]
    nominal_radius_left, nominal_radius_right : float, optional
        Per-wheel radii (e.g. 0.460 / 0.459). [m]
    youngs_modulus : float
        Young's modulus of wheel and rail steel. [Pa]
    poisson_ratio : float
        Poisson's ratio. [1]
    reference_load : float
        Normal load at which Hertz semi-axes are tabulated. [N]
    solve_roll : bool
        True: the wheelset rolls so both wheels touch. False: translated without rolling,
        each wheel/rail pair solved on its own (the EN 15302 reference calculation).
    """

    wheel: str | Profile | None = None
    rail: str | Profile | None = None
    wheel_left: str | Profile | None = None
    wheel_right: str | Profile | None = None
    rail_left: str | Profile | None = None
    rail_right: str | Profile | None = None
    inclination: float | Literal["as-given"] = 1 / 40
    gauge: float = 1.435
    gauge_height: float = 0.014
    gauge_reference: Literal["top", "origin"] = "top"
    flange_back: float = 1.360
    tape_offset: float = 0.070
    nominal_radius: float = 0.46
    nominal_radius_left: float | None = None
    nominal_radius_right: float | None = None
    youngs_modulus: float = 2.1e11
    poisson_ratio: float = 0.28
    reference_load: float = 50e3
    solve_roll: bool = True
    _placements: tuple = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for kind in ("wheel", "rail"):
            both = _resolve(getattr(self, kind), kind, kind)
            object.__setattr__(self, kind, both)
            for side in SIDES:
                name = f"{kind}_{side}"
                chosen = getattr(self, name)
                if chosen is None and both is None:
                    raise AssemblyError(f"no {kind} profile for the {side} side: pass {kind}= or {name}=")
                object.__setattr__(self, name, both if chosen is None else _resolve(chosen, kind, name))
        if self.inclination != "as-given":
            try:
                check_inclination(self.inclination)
            except (TypeError, ValueError) as error:
                raise AssemblyError(str(error)) from None
        _positive("gauge", self.gauge, 0.5, 2.5)
        _positive("gauge_height", self.gauge_height, 0.0, 0.05)
        _positive("flange_back", self.flange_back, 0.4, 2.5)
        _positive("tape_offset", self.tape_offset, 0.0, 0.2)
        for side in SIDES:
            _positive(f"nominal_radius_{side}", self.radius(side), 0.05, 1.0)
        _positive("youngs_modulus", self.youngs_modulus, 1e9, 1e13)
        _positive("poisson_ratio", self.poisson_ratio, 0.0, 0.5)
        _positive("reference_load", self.reference_load, 0.0, 1e7)
        if self.gauge_reference not in ("top", "origin"):
            raise AssemblyError(f"gauge_reference={self.gauge_reference!r}; use 'top' or 'origin'")
        object.__setattr__(self, "_placements", tuple(self._place_rail(side) for side in SIDES))

    def wheel_profile(self, side: str) -> Profile:
        """Wheel profile of ``side`` ("left" or "right"), canonical left-hand frame."""
        return getattr(self, f"wheel_{side}")

    def rail_profile(self, side: str) -> Profile:
        """Rail profile of ``side`` as given, canonical left-hand frame."""
        return getattr(self, f"rail_{side}")

    def radius(self, side: str) -> float:
        """Nominal rolling radius of the wheel on ``side``. [m]"""
        value = getattr(self, f"nominal_radius_{side}")
        return float(self.nominal_radius if value is None else value)

    @property
    def wheel_offset(self) -> float:
        """Axle coordinate of the tape circles: ``flange_back / 2 + tape_offset``. [m]"""
        return self.flange_back / 2.0 + self.tape_offset

    @property
    def shear_modulus(self) -> float:
        """Shear modulus ``E / (2 (1 + nu))``. [Pa]"""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    def placement(self, side: str) -> RailPlacement:
        """How the rail of ``side`` sits in the (left-canonical) track frame."""
        return self._placements[SIDES.index(side)]

    def _place_rail(self, side: str) -> RailPlacement:
        from profiles_db import parameters  # scipy, when a rail is placed: reading a table's assembly needs none

        rail = self.rail_profile(side)
        applied = 0.0
        if rail.inclination is not None:
            if self.inclination != "as-given" and not np.isclose(float(self.inclination), rail.inclination):
                raise AssemblyError(
                    f"rail_{side} {rail.name!r} is already inclined (tan = {rail.inclination:g}) but the assembly "
                    f"asks for inclination={self.inclination:g}; pass inclination='as-given' or the same value"
                )
            used = rail
        elif self.inclination == "as-given" or float(self.inclination) == 0.0:
            used = rail
        else:
            applied = float(self.inclination)
            used = incline(rail, applied)
        if self.gauge_reference == "top":
            reference_height = parameters.head_top(used)[1]
        else:
            reference_height = 0.0
        gauge_point = self._gauge_point(used, reference_height)
        return RailPlacement(
            profile=used,
            lateral_offset=self.gauge / 2.0 - gauge_point,
            vertical_offset=-reference_height,
            inclination_applied=applied,
        )

    def _gauge_point(self, rail: Profile, reference_height: float) -> float:
        """Gauge-side flank position ``gauge_height`` below ``reference_height``. [m]"""
        from profiles_db import parameters

        level = reference_height - self.gauge_height
        z = rail.z
        top = int(np.argmax(z))
        for i in range(top, 0, -1):
            if z[i - 1] < level <= z[i]:
                return parameters.level_crossing(rail, i - 1, i, level)
        raise AssemblyError(
            f"rail {rail.name!r}: its gauge side does not reach {self.gauge_height * 1e3:g} mm below the "
            f"{self.gauge_reference} reference, so the gauge cannot be set; extend the profile or use "
            "gauge_reference='origin'"
        )

    def to_json(self) -> str:
        """The assembly as JSON: dimensions, and per side the profile names and sha256."""
        data: dict[str, Any] = {
            key: getattr(self, key)
            for key in (
                "inclination",
                "gauge",
                "gauge_height",
                "gauge_reference",
                "flange_back",
                "tape_offset",
                "youngs_modulus",
                "poisson_ratio",
                "reference_load",
                "solve_roll",
            )
        }
        for side in SIDES:
            data[f"nominal_radius_{side}"] = self.radius(side)
            for kind in ("wheel", "rail"):
                profile = getattr(self, f"{kind}_{side}")
                data[f"{kind}_{side}"] = {"name": profile.name, "sha256": profile.sha256}
        return json.dumps(data, sort_keys=True)


@dataclass(frozen=True)
class BuiltAssembly:
    """The assembly a table was built with, as its ``assembly`` attribute records it (:meth:`Assembly.to_json`).

    The dimensions in SI; the profiles by name and sha256 only (``wheel_left`` ... are
    ``{"name": ..., "sha256": ...}``). ``BuiltAssembly.of(table)`` reads a table's.
    """

    inclination: float | str
    gauge: float
    gauge_height: float
    gauge_reference: str
    flange_back: float
    tape_offset: float
    youngs_modulus: float
    poisson_ratio: float
    reference_load: float
    solve_roll: bool
    nominal_radius_left: float
    nominal_radius_right: float
    wheel_left: dict
    wheel_right: dict
    rail_left: dict
    rail_right: dict

    @classmethod
    def from_json(cls, text: str) -> BuiltAssembly:
        """Parse :meth:`Assembly.to_json`'s text."""
        return cls(**json.loads(text))

    @classmethod
    def of(cls, table) -> BuiltAssembly:
        """The assembly of a contact table (``xarray.Dataset``), from its ``assembly`` attribute."""
        return cls.from_json(table.attrs["assembly"])

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)) of wheel and rail. [Pa]"""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
