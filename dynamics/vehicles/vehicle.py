"""Vehicle parameters, presets and the vehicles the simulator runs.

:class:`VehicleParameters` holds one rail vehicle's masses, inertias, suspension and
geometry in SI (a frozen dataclass: ``dataclasses.replace`` makes variants). Presets are
TOML files in ``dynamics/data/vehicles/`` with their sources; :func:`load_preset` reads one.
:class:`Vehicle` pairs parameters with a model (``"wheelset"``: one wheelset on its primary
suspension to a frame that follows the track; ``"bogie"``: two wheelsets and a bogie frame,
optionally with a half car body; ``"articulated"``: the seed paper's articulated bogie BA, two
half-frames with a yaw joint, each carrying a pair of independent wheels) and a contact table.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources

import numpy as np

from contact_tables import BuiltAssembly

from .._kernels.vehicles import models
from ..contact.table import ContactTable
from ..errors import TableMismatchError
from .registry import VehicleModel, vehicle_model

__all__ = ["VehicleParameters", "Vehicle", "load_preset", "list_presets", "wheelset", "bogie", "articulated"]


@dataclass(frozen=True, slots=True)
class VehicleParameters:
    """A two-bogie rail vehicle with two-axle bogies (per-axlebox and per-side values).

    Attributes
    ----------
    name, source : str
        Preset name and where its values come from.
    wheelset_mass : float
        [kg]
    wheelset_yaw_inertia, wheelset_spin_inertia : float
        About the vertical axis and about the axle. [kg m2]
    wheel_spin_inertia : float
        One independent wheel about its axle (independent-wheel models); 0, the default,
        takes half the wheelset's. [kg m2]
    primary_lateral_stiffness, primary_longitudinal_stiffness : float
        Per axlebox. [N m-1]
    primary_lateral_damping, primary_longitudinal_damping : float
        Per axlebox. [N s m-1]
    primary_half_spacing : float
        Half the lateral distance of the axleboxes' longitudinal and vertical springs. [m]
    primary_vertical_stiffness : float
        Per axlebox [N m-1]; 0, the default, leaves roll out (the wheel loads are the
        quasi-static ones). With it, the bogie frame rolls and the primary springs' roll
        moment shifts load between each wheelset's wheels (``dynamics._kernels.vehicles.models``).
    primary_vertical_damping : float
        Per axlebox. [N s m-1]
    frame_mass : float
        [kg]
    frame_yaw_inertia, frame_roll_inertia : float
        About the vertical and the longitudinal axis (the roll inertia is needed with
        ``primary_vertical_stiffness``). [kg m2]
    half_wheelbase : float
        [m]
    secondary_lateral_stiffness, secondary_longitudinal_stiffness : float
        Per bogie side. [N m-1]
    secondary_lateral_damping, secondary_longitudinal_damping : float
        Per bogie side. [N s m-1]
    secondary_half_spacing : float
        Half the lateral distance of the secondary springs. [m]
    secondary_yaw_stiffness : float
        Bogie-to-body bending (yaw) stiffness besides the springs. [N m rad-1]
    secondary_vertical_stiffness, secondary_vertical_damping : float
        Per bogie side, at ``secondary_half_spacing`` (the frame's roll). [N m-1], [N s m-1]
    anti_roll_stiffness : float
        Anti-roll bar between frame and body. [N m rad-1]
    bump_clearance : float
        Free lateral travel of the frame relative to the body before the bump stop. [m]
    bump_travel, bump_force : tuple of float
        Bump-stop force [N] against travel beyond the clearance [m] (piecewise linear).
    articulation_stiffness, articulation_damping : float
        Articulated bogie: yaw spring [N m rad-1] and damper [N m s rad-1] between its two
        half-frames.
    steering_gain : float
        Articulated bogie without a ``steering_arm``: the linkage turns each wheel pair
        relative to its half-frame by this times the articulation angle (the front pair
        further into the turn, the rear pair out of it). [1]
    steering_arm, rod_anchor_x, rod_anchor_offset : float
        Articulated bogie: the wheel-alignment linkage (:mod:`dynamics.vehicles.linkage`):
        each wheel's steering arm, pointing inwards from its kingpin; where its connecting
        rod is anchored on the other half-frame, behind the joint; and the anchor's lateral
        offset from the arm's tip (0: the rod along x; + away from the centre line). The
        steer then closes each rod's loop; ``steering_arm = 0``: no linkage. [m]
    car_body_mass : float
        Whole car body. [kg]
    half_bogie_distance : float
        [m]
    car_body_height, frame_height : float
        Centres of gravity above the rails (for the load transfer in curves; the frame's
        also for its roll). [m]
    primary_lateral_height, secondary_lateral_height : float
        Heights above the rails at which the primary and the secondary lateral forces act
        on the frame; with roll, their lever arms about its centre of gravity roll the
        frame. 0, the default: not given, the force acts at the frame's centre (no lever). [m]
    """

    name: str
    source: str
    wheelset_mass: float
    wheelset_yaw_inertia: float
    wheelset_spin_inertia: float
    primary_lateral_stiffness: float
    primary_lateral_damping: float
    primary_longitudinal_stiffness: float
    primary_longitudinal_damping: float
    primary_half_spacing: float
    frame_mass: float
    frame_yaw_inertia: float
    half_wheelbase: float
    secondary_lateral_stiffness: float
    secondary_lateral_damping: float
    secondary_longitudinal_stiffness: float
    secondary_longitudinal_damping: float
    secondary_half_spacing: float
    secondary_yaw_stiffness: float
    car_body_mass: float
    half_bogie_distance: float
    car_body_height: float
    frame_height: float
    wheel_spin_inertia: float = 0.0
    bump_clearance: float = math.inf
    bump_travel: tuple[float, ...] = ()
    bump_force: tuple[float, ...] = ()
    articulation_stiffness: float = 0.0
    articulation_damping: float = 0.0
    steering_gain: float = 0.0
    steering_arm: float = 0.0
    rod_anchor_x: float = 0.0
    rod_anchor_offset: float = 0.0
    primary_vertical_stiffness: float = 0.0
    primary_vertical_damping: float = 0.0
    frame_roll_inertia: float = 0.0
    secondary_vertical_stiffness: float = 0.0
    secondary_vertical_damping: float = 0.0
    anti_roll_stiffness: float = 0.0
    primary_lateral_height: float = 0.0
    secondary_lateral_height: float = 0.0

    def __post_init__(self):
        signed = ("steering_gain", "rod_anchor_offset")  # may be negative
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, float | int) and not isinstance(value, bool) and f.name not in signed:
                if not value >= 0.0:
                    raise ValueError(f"vehicle parameter {f.name} = {value} must be a number >= 0")
        for name in ("wheelset_mass", "wheelset_yaw_inertia", "wheelset_spin_inertia", "frame_mass",
                     "frame_yaw_inertia", "half_wheelbase", "primary_half_spacing"):  # fmt: skip
            if not getattr(self, name) > 0.0:
                raise ValueError(f"vehicle parameter {name} must be > 0, got {getattr(self, name)}")
        if self.primary_vertical_stiffness > 0.0 and not self.frame_roll_inertia > 0.0:
            raise ValueError(
                f"vehicle parameter frame_roll_inertia must be > 0 with primary_vertical_stiffness > 0 (the frame "
                f"rolls on it), got {self.frame_roll_inertia}; set it, or primary_vertical_stiffness = 0 for no roll"
            )
        for name in ("steering_gain", "rod_anchor_offset"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"vehicle parameter {name} = {getattr(self, name)} must be finite")
        if len(self.bump_travel) != len(self.bump_force) or np.any(np.diff(self.bump_travel) <= 0):
            raise ValueError("bump_travel and bump_force must be equally long, bump_travel increasing")

    @property
    def axle_mass(self) -> float:
        """Mass carried per axle, its own included. [kg]"""
        return self.car_body_mass / 4.0 + self.frame_mass / 2.0 + self.wheelset_mass

    @property
    def primary_roll_stiffness(self) -> float:
        """Roll stiffness of a wheelset's primary vertical springs, ``2 k_z b1^2``. [N m rad-1]"""
        return 2.0 * self.primary_vertical_stiffness * self.primary_half_spacing**2

    @property
    def primary_roll_damping(self) -> float:
        """Roll damping of a wheelset's primary vertical dampers, ``2 c_z b1^2``. [N m s rad-1]"""
        return 2.0 * self.primary_vertical_damping * self.primary_half_spacing**2

    @property
    def secondary_roll_stiffness(self) -> float:
        """Roll stiffness between frame and body: ``2 k_s b2^2`` and the anti-roll bar. [N m rad-1]"""
        return 2.0 * self.secondary_vertical_stiffness * self.secondary_half_spacing**2 + self.anti_roll_stiffness

    @property
    def secondary_roll_damping(self) -> float:
        """Roll damping between frame and body, ``2 c_s b2^2``. [N m s rad-1]"""
        return 2.0 * self.secondary_vertical_damping * self.secondary_half_spacing**2

    @property
    def primary_lateral_arm(self) -> float:
        """How far below the frame's centre of gravity the primary lateral forces act (0 if not given). [m]"""
        return self.frame_height - self.primary_lateral_height if self.primary_lateral_height > 0.0 else 0.0

    @property
    def secondary_lateral_arm(self) -> float:
        """How far above the frame's centre of gravity the secondary lateral forces act (0 if not given). [m]"""
        return self.secondary_lateral_height - self.frame_height if self.secondary_lateral_height > 0.0 else 0.0

    def wheel_load(self) -> float:
        """Static vertical load per wheel. [N]"""
        return self.axle_mass * models.GRAVITY / 2.0

    def load_transfer_height(self, axle_height: float) -> float:
        """Height of the centre of gravity of the mass carried per axle. [m]"""
        parts = (
            (self.car_body_mass / 4.0, self.car_body_height),
            (self.frame_mass / 2.0, self.frame_height),
            (self.wheelset_mass, axle_height),
        )
        return sum(m * h for m, h in parts) / self.axle_mass


@dataclass(frozen=True, eq=False)
class Vehicle:
    """A vehicle model ready to simulate: parameters, model name and contact table.

    Attributes
    ----------
    parameters : VehicleParameters
    model : str
        ``"wheelset"``, ``"bogie"`` or ``"articulated"`` (:data:`dynamics.vehicles.registry.VEHICLE_MODELS`).
    table : ContactTable
        Contact table of every wheelset; for ``"articulated"`` a single-wheel table
        (``ContactTable.open`` of ``contact_tables.build_single_wheel_table``'s output), whose
        wheels share no axle. Given a sequence of tables, one per wheelset (wheel pair),
        leading first: wheels that differ from axle to axle (radii, profiles, wear); then
        ``table`` is the leading one's and ``axle_tables`` holds them all.
    car_body : bool
        Bogie models: True adds a half car body moving laterally on the secondary
        suspension; False lets the body follow the track.
    independent_wheels : bool
        Each wheel spins freely on its own bearing: an independently rotating wheel pair on
        an axle bridge (``"wheelset"``), a bogie with four independent wheels (``"bogie"``,
        the seed paper's BI). The lateral and yaw geometry stays the wheelset table's.
    free_spin, with_contact_angle, with_spin : bool
        Model switches: the rotation perturbation degree of freedom, the contact angle in
        the force directions (gravitational stiffness) with the roll and height rates in the
        creepages, the spin creepage. All True for real use; the textbook linear model turns
        them off.
    flange_angle : float
        A wheel is flanging when a loaded contact has a larger contact angle. [rad]
    online : contact_tables.Assembly, optional
        Search the contact of this assembly at every evaluation instead of interpolating the
        table (for comparisons: :mod:`dynamics.contact.online`); the table still gives the nominal
        geometry.
    online_pose_slopes : bool
        With ``online``: find the roll's and heights' slopes too (three searches an
        evaluation), so that the model is the table's; without, the roll and height rates
        are left out of the creepages (one search, as ``tools/bench_dynamics.py`` times it).
    axle_tables : tuple of ContactTable
        One table per wheelset, leading first, or empty: ``table`` for every one
        (:attr:`tables`).
    """

    parameters: VehicleParameters
    model: str
    table: ContactTable
    car_body: bool = True
    independent_wheels: bool = False
    free_spin: bool = True
    with_contact_angle: bool = True
    with_spin: bool = True
    flange_angle: float = 0.35
    online: object = None
    online_pose_slopes: bool = False
    axle_tables: tuple = ()

    def __post_init__(self):
        description = vehicle_model(self.model)
        if isinstance(self.table, list | tuple):
            object.__setattr__(self, "axle_tables", tuple(self.table))
            object.__setattr__(self, "table", self.axle_tables[0] if self.axle_tables else None)
        if self.axle_tables:
            self._check_axle_tables(description)
        for table in self.tables:
            if not isinstance(table, ContactTable):
                raise TypeError(
                    f"a vehicle's table is a dynamics.ContactTable (ContactTable.open(FILE)), not {table!r}"
                )
            if (description.table_kind == "single_wheel") != table.single_wheel:
                needed = "a single-wheel" if description.table_kind == "single_wheel" else "a wheelset"
                raise TableMismatchError(
                    f"the {self.model} model takes {needed} table; {table.attrs.get('title', 'this table')} is "
                    f"a {table.attrs.get('table_kind')} table (contact_tables.build_table builds wheelset tables, "
                    "build_single_wheel_table single-wheel ones)"
                )
        if not description.wheels_on_axles:
            object.__setattr__(self, "independent_wheels", True)  # its wheels have no axle

    def _check_axle_tables(self, description: VehicleModel) -> None:
        """Refuse axle tables that are not one per wheelset, leading with ``table``, alike in what the kernels share."""
        count, wheelsets = len(self.axle_tables), description.wheelsets
        if count != wheelsets:
            raise TableMismatchError(
                f"the {self.model} model has {wheelsets} {description.unit}s and takes one table each, or one for all; "
                f"got {count} tables"
            )
        if self.axle_tables[0] is not self.table:
            raise TableMismatchError("axle_tables[0] is the leading wheelset's table and must be the vehicle's table")
        first = self.axle_tables[0]
        for w, table in enumerate(self.axle_tables[1:], start=1):
            if table.candidates != first.candidates:
                raise TableMismatchError(
                    f"the table of {description.unit} {w} has {table.candidates} candidate slots, the leading one's "
                    f"{first.candidates}: build them with the same --candidates"
                )
            if BuiltAssembly.of(table).shear_modulus != BuiltAssembly.of(first).shear_modulus:
                raise TableMismatchError(
                    f"the table of {description.unit} {w} is of another material (shear modulus) than the leading "
                    "one's: the model takes one for all wheels"
                )

    @property
    def tables(self) -> tuple[ContactTable, ...]:
        """The contact table of each wheelset (wheel pair), leading first."""
        return self.axle_tables or (self.table,) * self.wheelsets

    @property
    def description(self) -> VehicleModel:
        """The model's :class:`~dynamics.vehicles.registry.VehicleModel`."""
        return vehicle_model(self.model)

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the model's state entries."""
        return self.description.state_names

    @property
    def wheelsets(self) -> int:
        """Number of wheelsets in the model."""
        return self.description.wheelsets

    def flange_angles(self) -> np.ndarray:
        """Per side, the smallest flange angle of the tables (``ContactTable.flange_angles``): Nadal's lowest. [rad]"""
        return np.fmin.reduce([table.flange_angles() for table in self.tables])

    def wheelset_geometry(self, wheelset: int = 0) -> models.WheelsetGeometry:
        """The :class:`~dynamics._kernels.vehicles.models.WheelsetGeometry` of ``wheelset`` (0 leads): its table's."""
        table = self.tables[wheelset]
        assembly = BuiltAssembly.of(table)
        radius_l, radius_r = assembly.nominal_radius_left, assembly.nominal_radius_right
        centred = table.touching(0.0, 0.0)
        return models.WheelsetGeometry(
            radius_l=float(radius_l),
            radius_r=float(radius_r),
            rolling_radius=float(np.mean(centred["rolling_radius"])),
            reference_load=float(assembly.reference_load),
            contact_half_distance=0.5 * float(centred["contact_y"][0] - centred["contact_y"][1]),
            load_transfer_height=self.parameters.load_transfer_height(0.5 * (radius_l + radius_r)),
            wheel_centre_offset=float(assembly.flange_back / 2.0 + assembly.tape_offset),
        )

    def kernel_parameters(self, friction: float) -> models.ModelParameters:
        """The :class:`~dynamics._kernels.vehicles.models.ModelParameters` the kernels take."""
        p = self.parameters
        shear_modulus = BuiltAssembly.of(self.table).shear_modulus
        has_body = self.description.car_body and self.car_body
        return models.ModelParameters(
            model=-1 if self.description.code is None else self.description.code,  # -1: registered equations
            wheelset_mass=p.wheelset_mass,
            wheelset_yaw_inertia=p.wheelset_yaw_inertia,
            wheelset_spin_inertia=p.wheelset_spin_inertia,
            wheel_spin_inertia=p.wheel_spin_inertia if p.wheel_spin_inertia > 0 else p.wheelset_spin_inertia / 2.0,
            independent_wheels=self.independent_wheels,
            primary_lateral_stiffness=p.primary_lateral_stiffness,
            primary_lateral_damping=p.primary_lateral_damping,
            primary_longitudinal_stiffness=p.primary_longitudinal_stiffness,
            primary_longitudinal_damping=p.primary_longitudinal_damping,
            primary_half_spacing=p.primary_half_spacing,
            primary_roll_stiffness=p.primary_roll_stiffness,
            primary_roll_damping=p.primary_roll_damping,
            frame_mass=p.frame_mass,
            frame_yaw_inertia=p.frame_yaw_inertia,
            frame_roll_inertia=p.frame_roll_inertia,
            primary_lateral_arm=p.primary_lateral_arm,
            secondary_lateral_arm=p.secondary_lateral_arm,
            half_wheelbase=p.half_wheelbase,
            secondary_lateral_stiffness=p.secondary_lateral_stiffness,
            secondary_lateral_damping=p.secondary_lateral_damping,
            secondary_longitudinal_stiffness=p.secondary_longitudinal_stiffness,
            secondary_longitudinal_damping=p.secondary_longitudinal_damping,
            secondary_half_spacing=p.secondary_half_spacing,
            secondary_yaw_stiffness=p.secondary_yaw_stiffness,
            secondary_roll_stiffness=p.secondary_roll_stiffness,
            secondary_roll_damping=p.secondary_roll_damping,
            bump_clearance=p.bump_clearance,
            body_mass=p.car_body_mass / 2.0 if has_body else 0.0,
            half_bogie_distance=p.half_bogie_distance,
            wheel_load=p.wheel_load(),
            carried_mass=p.axle_mass,
            shear_modulus=shear_modulus,
            friction=float(friction),
            free_spin=self.free_spin,
            with_contact_angle=self.with_contact_angle,
            with_spin=self.with_spin,
            articulation_stiffness=p.articulation_stiffness,
            articulation_damping=p.articulation_damping,
            steering_gain=p.steering_gain,
            steering_arm=p.steering_arm,
            rod_anchor_x=p.rod_anchor_x,
            rod_anchor_offset=p.rod_anchor_offset,
        )


def list_presets() -> list[str]:
    """Names of the bundled vehicle presets."""
    folder = resources.files("dynamics") / "data" / "vehicles"
    return sorted(entry.name.removesuffix(".toml") for entry in folder.iterdir() if entry.name.endswith(".toml"))


def load_preset(name: str) -> VehicleParameters:
    """Read the bundled preset ``name`` (``dynamics/data/vehicles/NAME.toml``)."""
    available = list_presets()
    if name not in available:
        raise KeyError(f"unknown vehicle preset {name!r}; available: {', '.join(available)}")
    text = (resources.files("dynamics") / "data" / "vehicles" / f"{name}.toml").read_text(encoding="utf-8")
    data = tomllib.loads(text)
    values = {"name": name, "source": data.get("source", "").strip()}
    known = {f.name for f in dataclasses.fields(VehicleParameters)}
    for section in ("wheelset", "primary", "frame", "secondary", "car_body", "bump_stop", "articulation"):
        for key, value in data.get(section, {}).items():
            if key not in known:
                raise KeyError(f"preset {name}: unknown key [{section}] {key}; known: {', '.join(sorted(known))}")
            values[key] = tuple(float(v) for v in value) if isinstance(value, list) else float(value)
    return VehicleParameters(**values)


def wheelset(preset: str | VehicleParameters, table: ContactTable | Sequence[ContactTable], **options) -> Vehicle:
    """The suspended single wheelset of a preset, on a frame that follows the track."""
    parameters = load_preset(preset) if isinstance(preset, str) else preset
    return Vehicle(parameters, "wheelset", table, **options)


def bogie(preset: str | VehicleParameters, table: ContactTable | Sequence[ContactTable], **options) -> Vehicle:
    """The two-axle bogie of a preset (with a half car body unless ``car_body=False``).

    ``table``: one for every wheelset, or a sequence of one per wheelset (wheel pair), leading first.
    """
    parameters = load_preset(preset) if isinstance(preset, str) else preset
    return Vehicle(parameters, "bogie", table, **options)


def articulated(preset: str | VehicleParameters, table: ContactTable | Sequence[ContactTable], **options) -> Vehicle:
    """The articulated bogie (BA) of a preset on a single-wheel table (half car body unless ``car_body=False``).

    ``table``: one for every wheelset, or a sequence of one per wheelset (wheel pair), leading first.
    """
    parameters = load_preset(preset) if isinstance(preset, str) else preset
    return Vehicle(parameters, "articulated", table, **options)
