"""The NetCDF schema of contact tables (version 3): names, dimensions, units, validation.

See DESIGN.md section 5 and ``docs/contact_tables.md``. Every variable carries ``units``
(UDUNITS), ``long_name`` and ``symbol``; :func:`validate` runs on write and on open.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ._kernels import flags
from .errors import TableSchemaError

__all__ = [
    "SCHEMA_VERSION",
    "VARIABLES",
    "SINGLE_WHEEL_VARIABLES",
    "TABLE_KINDS",
    "STATUS_FLAGS",
    "validate",
    "variable_attrs",
    "touching",
]

SCHEMA_VERSION = 3

_POSE = ("y", "psi")
_SIDE = ("y", "psi", "side")
_CAND = ("y", "psi", "side", "candidate")
_JUMP = ("psi", "side", "jump")

#: name -> (dims, units, long_name, symbol)
VARIABLES: dict[str, tuple[tuple[str, ...], str, str, str]] = {
    "roll_angle": (_POSE, "rad", "wheelset roll angle about +x", "phi"),
    "delta_r": (_POSE, "m", "rolling radius difference r_left - r_right of the touching points", "delta_r"),
    "status": (_POSE, "1", "pose status (bit flags)", "status"),
    "overflow": (_POSE, "1", "candidates beyond the table's candidate slots (dropped)", "n_overflow"),
    "vertical_displacement": (_SIDE, "m", "wheelset centre height above nominal where this side touches", "z"),
    "active": (_SIDE, "1", "index of the touching candidate", "k_active"),
    "valid": (_CAND, "1", "candidate is a local minimum of the gap at this pose", "valid"),
    "gap": (_CAND, "m", "vertical gap between wheel and rail at the candidate", "g"),
    "normal_gap": (_CAND, "m", "gap along the contact normal, gap * cos(contact_angle)", "g_n"),
    "contact_x": (_CAND, "m", "longitudinal shift of the contact from below its wheel-circle centre (yaw)", "x_c"),
    "contact_y": (_CAND, "m", "lateral position of the contact point, track frame", "y_c"),
    "contact_z": (_CAND, "m", "height of the contact point on the rail, track frame", "z_c"),
    "s_wheel": (_CAND, "m", "lateral position of the contact on the wheel profile", "s_w"),
    "s_rail": (_CAND, "m", "lateral position of the contact on the rail profile as given", "s_r"),
    "rolling_radius": (_CAND, "m", "wheel rolling radius at the contact", "r"),
    "contact_angle": (_CAND, "rad", "contact angle, positive pushing the wheel to the track centre", "delta"),
    "wheel_curvature": (_CAND, "m-1", "transverse wheel profile curvature, convex positive, smoothed", "k_w"),
    "rail_curvature": (_CAND, "m-1", "transverse rail profile curvature, convex positive, smoothed", "k_r"),
    "hertz_A": (_CAND, "m-1", "Hertz A, half relative curvature in the rolling direction", "A"),
    "hertz_B": (_CAND, "m-1", "Hertz B, half relative transverse curvature", "B"),
    "semi_axis_a": (_CAND, "m", "Hertz semi-axis in the rolling direction at the reference load", "a"),
    "semi_axis_b": (_CAND, "m", "Hertz semi-axis in the lateral direction at the reference load", "b"),
    "hertz_stiffness": (_CAND, "N m-1.5", "Hertz constant K in N = K * approach^1.5", "K_H"),
    "kalker_c11": (_CAND, "1", "Kalker coefficient C11", "C11"),
    "kalker_c22": (_CAND, "1", "Kalker coefficient C22", "C22"),
    "kalker_c23": (_CAND, "1", "Kalker coefficient C23", "C23"),
    "kalker_c33": (_CAND, "1", "Kalker coefficient C33 (unverified table)", "C33"),
    "climb": (_CAND, "m", "climb from the gap minimum to a lower gap along the profile (inf: the lowest)", "c"),
    "sharing_weight": (_CAND, "1", "share of its Hertz stiffness the candidate carries (1: a distinct minimum)", "w"),
    "candidate_flag": (_CAND, "1", "candidate flags (bit flags)", "flag"),
    "branch_end_y": (_CAND, "m", "where between this node and the next in y the candidate begins or ends", "y_end"),
    "branch_end_gap": (_CAND, "m", "the candidate's gap where it begins or ends", "g_end"),
    "branch_end_sharing_weight": (_CAND, "1", "the candidate's sharing weight where it begins or ends", "w_end"),
    "jump_y": (_JUMP, "m", "lateral displacement at which the contact jumps", "y_jump"),
    "jump_s_wheel_before": (_JUMP, "m", "wheel contact position before the jump", "s_w-"),
    "jump_s_wheel_after": (_JUMP, "m", "wheel contact position after the jump", "s_w+"),
    "jump_s_rail_before": (_JUMP, "m", "rail contact position before the jump", "s_r-"),
    "jump_s_rail_after": (_JUMP, "m", "rail contact position after the jump", "s_r+"),
    "jump_contact_angle_before": (_JUMP, "rad", "contact angle before the jump", "delta-"),
    "jump_contact_angle_after": (_JUMP, "rad", "contact angle after the jump", "delta+"),
    "jump_rolling_radius_before": (_JUMP, "m", "rolling radius before the jump", "r-"),
    "jump_rolling_radius_after": (_JUMP, "m", "rolling radius after the jump", "r+"),
    "jump_roll_angle_before": (_JUMP, "rad", "wheelset roll just before the jump", "phi-"),
    "jump_roll_angle_after": (_JUMP, "rad", "wheelset roll just after the jump", "phi+"),
    "jump_vertical_displacement_before": (_JUMP, "m", "this side's vertical displacement just before the jump", "z-"),
    "jump_vertical_displacement_after": (_JUMP, "m", "this side's vertical displacement just after the jump", "z+"),
    "jump_candidate_before": (_JUMP, "1", "candidate touching before the jump (-1: no jump)", "k-"),
    "jump_candidate_after": (_JUMP, "1", "candidate touching after the jump (-1: no jump)", "k+"),
    "jump_branch_ends": (_JUMP, "1", "touching branches that end at the jump (bits; 0: a crossing, -1: no jump)", "e"),
    "equivalent_conicity": (("amplitude",), "1", "equivalent conicity (EN 15302 method A) at psi = 0", "tan_gamma_e"),
}

#: Variables of a wheelset table that a single-wheel table does not have: its roll is a
#: coordinate and it has no partner wheel (no Delta r, no conicity).
_WHEELSET_ONLY = ("roll_angle", "delta_r", "equivalent_conicity", "jump_roll_angle_before", "jump_roll_angle_after")
_SINGLE_DIMS = {
    _POSE: ("y", "psi", "phi"),
    _SIDE: ("y", "psi", "phi"),
    _CAND: ("y", "psi", "phi", "candidate"),
    _JUMP: ("psi", "phi", "jump"),
}
_SINGLE_LONG_NAMES = {
    "vertical_displacement": "wheel centre height above nominal where the wheel touches",
    "jump_vertical_displacement_before": "wheel centre height above nominal just before the jump",
    "jump_vertical_displacement_after": "wheel centre height above nominal just after the jump",
}
#: name -> (dims, units, long_name, symbol) of a single-wheel table (``table_kind = "single_wheel"``):
#: one wheel on one rail over (y, psi, phi), no ``side`` dimension.
SINGLE_WHEEL_VARIABLES: dict[str, tuple[tuple[str, ...], str, str, str]] = {
    name: (_SINGLE_DIMS[dims], units, _SINGLE_LONG_NAMES.get(name, long_name), symbol)
    for name, (dims, units, long_name, symbol) in VARIABLES.items()
    if name not in _WHEELSET_ONLY
}

COORDINATES = {
    "y": ("m", "wheelset lateral displacement, positive to the left"),
    "psi": ("rad", "wheelset yaw angle, positive nose to the left"),
    "amplitude": ("m", "amplitude of the kinematic oscillation"),
}
SINGLE_WHEEL_COORDINATES = {
    "y": ("m", "wheel lateral displacement from its nominal position, positive to the left"),
    "psi": ("rad", "wheel yaw angle about its centre, positive nose to the left"),
    "phi": ("rad", "wheel roll angle about its centre, about +x"),
}

#: Bit flags of ``status``, of ``flags`` and of ``jump_branch_ends`` (CF flag_masks /
#: flag_meanings): the values of :mod:`contact_tables._kernels.flags`, by name.
STATUS_FLAGS = {
    "conformal": flags.STATUS_CONFORMAL,
    "overflow": flags.STATUS_OVERFLOW,
    "search_failed": flags.STATUS_SEARCH_FAILED,
    "ill_conditioned": flags.STATUS_ILL_CONDITIONED,
    "edge": flags.STATUS_EDGE,
    "no_contact": flags.STATUS_NO_CONTACT,
}
CANDIDATE_FLAGS = {
    "ill_conditioned": flags.CANDIDATE_ILL_CONDITIONED,
    "edge": flags.CANDIDATE_EDGE,
    "conformal": flags.CANDIDATE_CONFORMAL,
}
JUMP_END_FLAGS = {"before_branch_ends": flags.JUMP_BEFORE_ENDS, "after_branch_ends": flags.JUMP_AFTER_ENDS}

#: Table kinds (global attribute ``table_kind``).
TABLE_KINDS = ("wheelset", "single_wheel")

REQUIRED_ATTRS = (
    "schema_version",
    "table_kind",
    "title",
    "wheel_profile_left",
    "wheel_profile_right",
    "rail_profile_left",
    "rail_profile_right",
    "wheel_profile_left_sha256",
    "wheel_profile_right_sha256",
    "rail_profile_left_sha256",
    "rail_profile_right_sha256",
    "assembly",
    "scan",
    "software_version",
    "created",
    "history",
    "conventions",
)


#: Global attributes of a single-wheel table: one wheel and one rail, the side of the
#: assembly they come from, and the nominal track y of the wheel centre.
SINGLE_WHEEL_REQUIRED_ATTRS = tuple(
    key for key in REQUIRED_ATTRS if not key.startswith(("wheel_profile_", "rail_profile_"))
) + ("wheel_profile", "rail_profile", "wheel_profile_sha256", "rail_profile_sha256", "wheel_side", "wheel_centre_y")


def variable_attrs(name: str, single_wheel: bool = False) -> dict[str, object]:
    """``units``, ``long_name``, ``symbol`` (and CF flag attributes) of a schema variable."""
    _, units, long_name, symbol = (SINGLE_WHEEL_VARIABLES if single_wheel else VARIABLES)[name]
    attrs: dict[str, object] = {"units": units, "long_name": long_name, "symbol": symbol}
    if name == "status":
        attrs["flag_masks"] = list(STATUS_FLAGS.values())
        attrs["flag_meanings"] = " ".join(STATUS_FLAGS)
    elif name == "candidate_flag":
        attrs["flag_masks"] = list(CANDIDATE_FLAGS.values())
        attrs["flag_meanings"] = " ".join(CANDIDATE_FLAGS)
    elif name == "jump_branch_ends":
        attrs["flag_masks"] = list(JUMP_END_FLAGS.values())
        attrs["flag_meanings"] = " ".join(JUMP_END_FLAGS)
    return attrs


def validate(ds: xr.Dataset, source: str = "table") -> xr.Dataset:
    """Check a contact table (wheelset or single wheel) against schema version :data:`SCHEMA_VERSION`.

    Raises
    ------
    TableSchemaError
        Naming the first problem (version, kind, missing variable or attribute, dimensions, units).
    """
    version = ds.attrs.get("schema_version")
    if version is None:
        raise TableSchemaError(
            f"{source}: not a contact table (no schema_version attribute); build one with 'wheelrail build'"
        )
    if version != SCHEMA_VERSION:
        shown = int(version) if isinstance(version, int | np.integer) else repr(version)
        raise TableSchemaError(
            f"{source}: schema_version {shown} is not {SCHEMA_VERSION}; rebuild the table with this "
            "version of wheelrail ('wheelrail build ...')"
        )
    kind = ds.attrs.get("table_kind")
    if kind not in TABLE_KINDS:
        raise TableSchemaError(f"{source}: table_kind {kind!r} is not one of {list(TABLE_KINDS)}")
    single = kind == "single_wheel"
    required = SINGLE_WHEEL_REQUIRED_ATTRS if single else REQUIRED_ATTRS
    missing = [key for key in required if key not in ds.attrs]
    if missing:
        raise TableSchemaError(f"{source}: missing global attributes {missing}")
    coordinates = SINGLE_WHEEL_COORDINATES if single else COORDINATES
    variables = ds.variables  # xarray Variables: their dims and attrs, without building DataArrays
    for name, (units, _) in coordinates.items():
        if name not in ds.coords:
            raise TableSchemaError(f"{source}: missing coordinate {name!r}")
        if variables[name].attrs.get("units") != units:
            raise TableSchemaError(
                f"{source}: coordinate {name!r} has units {variables[name].attrs.get('units')!r}, not {units!r}"
            )
    if not single and list(variables["side"].values) != ["left", "right"]:
        raise TableSchemaError(f"{source}: side must be ['left', 'right'], got {list(variables['side'].values)}")
    for name, (dims, units, _, _) in (SINGLE_WHEEL_VARIABLES if single else VARIABLES).items():
        if name not in variables:
            raise TableSchemaError(f"{source}: missing variable {name!r}")
        if variables[name].dims != dims:
            raise TableSchemaError(f"{source}: variable {name!r} has dims {variables[name].dims}, expected {dims}")
        if variables[name].attrs.get("units") != units:
            raise TableSchemaError(
                f"{source}: variable {name!r} has units {variables[name].attrs.get('units')!r}, not {units!r}"
            )
    for name in coordinates:
        values = variables[name].values
        if values.size > 1 and not (values[1:] > values[:-1]).all():
            raise TableSchemaError(f"{source}: coordinate {name!r} is not strictly increasing")
    return ds


def touching(table: xr.Dataset, name: str) -> xr.DataArray:
    """Values of ``name`` at the touching candidate of each pose and side (``active``), dims (y, psi, side).

    NaN where a side touches nowhere (``active`` < 0).
    """
    index = table["active"].clip(min=0)
    values = table[name].isel(candidate=index)
    return values.where(table["active"] >= 0)
