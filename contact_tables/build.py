"""Build a wheelset contact table: scan (y, psi), post-process Hertz/Kalker, make the Dataset.

The scan runs the numba kernel :func:`contact_tables._kernels.search.scan_table` over
chunks of psi columns (a progress bar advances per chunk; the chunks are independent, so
the result does not depend on the chunking or on the thread count).
"""

from __future__ import annotations

import functools
import hashlib
import json
import time
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr

from profiles_db.io import check_memory

from ._kernels import search
from ._kernels._jit import thread_count
from .assembly import SIDES, Assembly
from .conicity import DEFAULT_AMPLITUDES, DELTA_R_VARIABLES, conicity_result
from .errors import GridError
from .hertz import hertz_ellipse, kalker_coefficients
from .packing import CURVATURE_WAVELENGTH, PROMINENCE, RAIL_STEP, STATION_SPACING, PackedAssembly, pack
from .schema import (
    CANDIDATE_FLAGS,
    COORDINATES,
    SCHEMA_VERSION,
    STATUS_FLAGS,
    VARIABLES,
    validate,
    variable_attrs,
)

__all__ = ["ScanSpec", "build_table", "builder_fingerprint", "DEFAULT_Y", "DEFAULT_PSI"]

#: Default grids: y = -12 ... 12 mm step 0.1 mm; psi = -30 ... 30 mrad step 2.5 mrad.
DEFAULT_Y = np.round(np.arange(-120, 121) * 1e-4, 12)
DEFAULT_PSI = np.round(np.arange(-12, 13) * 2.5e-3, 12)


@dataclass(frozen=True)
class ScanSpec:
    """How the contact search samples and judges the profiles (all SI).

    Attributes
    ----------
    candidates : int
        Candidate slots per side (K, at most 3).
    station_spacing : float
        Arc-length spacing of the wheel stations scanned for minima. [m]
    rail_step : float
        Spacing of the rail height grid. [m]
    curvature_wavelength : float
        Smoothing wavelength of the transverse curvatures for Hertz (about the patch width). [m]
    geometry_wavelength : float
        Noise filter applied to the geometry itself; 0 uses the profiles as given (kinks are
        kept in any case). 1-2 mm suits measured (MiniProf) profiles. [m]
    prominence : float
        A local minimum of the gap is a candidate when it stands out by this much. [m]
    jump_tolerance : float
        Bisection tolerance of a jump position. [m]
    conformal_curvature : float
        Relative transverse curvature (wheel + rail, convex positive) below which a contact
        is flagged near-conformal and Hertz is unreliable. [m-1]
    amplitudes : tuple of float
        Amplitudes of the equivalent conicity. [m]
    """

    candidates: int = 3
    station_spacing: float = STATION_SPACING
    rail_step: float = RAIL_STEP
    curvature_wavelength: float = CURVATURE_WAVELENGTH
    geometry_wavelength: float = 0.0
    prominence: float = PROMINENCE
    jump_tolerance: float = 1e-6
    conformal_curvature: float = 0.5
    amplitudes: tuple[float, ...] = field(default_factory=lambda: tuple(DEFAULT_AMPLITUDES))

    def __post_init__(self) -> None:
        if not 1 <= self.candidates <= 3:
            raise GridError(f"candidates={self.candidates}; the schema holds 1 to 3 candidate slots")
        for name in ("station_spacing", "rail_step", "curvature_wavelength", "prominence", "jump_tolerance"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise GridError(f"{name}={value} must be a positive number (SI units)")
        if not (np.isfinite(self.geometry_wavelength) and self.geometry_wavelength >= 0):
            raise GridError(f"geometry_wavelength={self.geometry_wavelength} must be >= 0 (metres)")


#: The largest ``|y|`` [m], ``|psi|`` and ``|phi|`` [rad] a grid may reach: a wheelset never goes further,
#: and a grid that does is in mm or mrad.
GRID_LIMITS = {"y": 0.1, "psi": 0.2, "phi": 0.2}
#: Memory a build holds at its peak per pose and candidate slot: the scan's arrays, the
#: Dataset and the copy NetCDF writing makes (measured: 3.05 kB per pose with 3 slots over
#: 481 x 25 poses, the Dataset 1.28 kB of it). [B]
PEAK_BYTES_PER_SLOT = 1500


def check_grid(values, name: str, unit: str) -> np.ndarray:
    """``values`` as a float64 grid, checked: finite, strictly increasing, within :data:`GRID_LIMITS` [``unit``].

    Raises
    ------
    GridError
        Naming the grid, the value and the fix (a grid in mm or mrad is named as such).
    """
    array = np.asarray(values, dtype=np.float64).reshape(-1)
    if array.size == 0 or not np.all(np.isfinite(array)):
        raise GridError(f"{name} grid must be a non-empty array of finite numbers [{unit}]")
    reach = float(np.max(np.abs(array)))
    if reach > GRID_LIMITS[name]:
        small = "mm" if unit == "m" else "mrad"
        raise GridError(
            f"{name} grid reaches {reach:g} {unit}, beyond any wheelset's {GRID_LIMITS[name]:g} {unit}: the grid is in "
            f"{unit} (SI), not {small}"
        )
    if array.size > 1 and not np.all(np.diff(array) > 0):
        bad = int(np.flatnonzero(np.diff(array) <= 0)[0])
        raise GridError(
            f"{name} grid must increase strictly; {name}[{bad + 1}] = {array[bad + 1]} follows {array[bad]}"
        )
    return array


def check_build_memory(poses: int, candidates: int, grid: str) -> None:
    """Refuse, before the scan, a build of ``poses`` poses that the machine's memory cannot hold."""
    check_memory(poses * candidates * PEAK_BYTES_PER_SLOT, f"a table of {grid} poses", "use a coarser or narrower grid")


def run_scan(packed: PackedAssembly, y: np.ndarray, psi: np.ndarray, assembly: Assembly, spec: ScanSpec,
             progress: bool = False, chunk: int | None = None, fixed_roll: float = 0.0,
             sides: int = 2, y_centred: float = 0.0) -> dict[str, np.ndarray]:  # fmt: skip
    """Run the kernel over the grid, in chunks of psi columns; raw kernel outputs.

    Each column is scanned outwards from its node nearest ``y_centred`` [m], the centred pose.

    Without ``assembly.solve_roll`` the roll is ``fixed_roll`` [rad]; ``sides=1`` solves the
    left side alone (a single wheel).
    """
    ny, npsi, k = y.size, psi.size, spec.candidates
    out = {
        "cand": np.full((ny, npsi, 2, k, search.N_FIELDS), np.nan),
        "valid": np.zeros((ny, npsi, 2, k), dtype=np.bool_),
        "roll": np.zeros((ny, npsi)),
        "axle": np.zeros((ny, npsi, 2)),
        "active": np.full((ny, npsi, 2), -1, dtype=np.int64),
        "overflow": np.zeros((ny, npsi), dtype=np.int64),
        "status": np.zeros((ny, npsi), dtype=np.int64),
        # The kernel finds at most one jump per y-cell: room for every one a column can hold.
        "jumps": np.full((npsi, 2, max(ny - 1, 1), search.N_JUMP_FIELDS), np.nan),
        "njumps": np.zeros((npsi, 2), dtype=np.int64),
        "ends": np.full((ny, npsi, 2, k, search.N_END_FIELDS), np.nan),
    }
    # Columns per kernel call: all of them without a bar (each call ends when its slowest thread
    # does); with one, about ten calls, each with work for every thread.
    chunk = chunk or (max(4 * thread_count(), -(-npsi // 10)) if progress else npsi)
    bar = progress_bar(npsi, progress)
    for start in range(0, npsi, chunk):
        part = slice(start, min(start + chunk, npsi))
        pieces = {
            key: np.ascontiguousarray(value[:, part]) for key, value in out.items() if key not in ("jumps", "njumps")
        }
        jumps = np.ascontiguousarray(out["jumps"][part])
        njumps = np.ascontiguousarray(out["njumps"][part])
        settings = search.ScanSettings(
            y, np.ascontiguousarray(psi[part]), float(y_centred), bool(assembly.solve_roll), float(fixed_roll),
            int(sides), float(spec.prominence), int(k), float(spec.jump_tolerance),
        )  # fmt: skip
        search.scan_table(packed, settings, search.ScanOutputs(**pieces, jumps=jumps, njumps=njumps))
        for key, value in pieces.items():
            out[key][:, part] = value
        out["jumps"][part], out["njumps"][part] = jumps, njumps
        bar.update(part.stop - part.start)
    bar.close()
    return out


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass


def progress_bar(total: int, enabled: bool, unit: str = "psi column", desc: str = "contact table"):
    """A tqdm bar of ``total`` steps (``unit``), or one that shows nothing when not ``enabled``."""
    if not enabled:
        return _NoBar()
    from tqdm.auto import tqdm

    return tqdm(total=total, unit=unit, desc=desc)


def scan_spec(spec: ScanSpec | None, candidates: int | None) -> ScanSpec:
    """``spec`` (default ``ScanSpec()``) with ``candidates`` slots when given."""
    spec = spec or ScanSpec()
    return spec if candidates is None else ScanSpec(**{**asdict(spec), "candidates": candidates})


def pack_for_scan(assembly: Assembly, spec: ScanSpec) -> PackedAssembly:
    """The assembly packed with the sampling of ``spec``."""
    return pack(assembly, spec.station_spacing, spec.rail_step, spec.curvature_wavelength, spec.geometry_wavelength)


def build_table(
    assembly: Assembly,
    y=None,
    psi=None,
    *,
    candidates: int | None = None,
    spec: ScanSpec | None = None,
    progress: bool = True,
) -> xr.Dataset:
    """Scan a wheel/rail assembly over (y, psi) and return the contact table.

    Parameters
    ----------
    assembly : Assembly
        Profiles and dimensions.
    y : array_like, optional
        Increasing lateral displacements; default -12 to 12 mm in 0.1 mm steps. [m]
    psi : array_like, optional
        Increasing yaw angles; default -30 to 30 mrad in 2.5 mrad steps. [rad]
    candidates : int, optional
        Candidate slots per side (1 to 3); overrides ``spec.candidates`` when given.
    spec : ScanSpec, optional
        Sampling and thresholds (default ``ScanSpec()``).
    progress : bool
        Show a progress bar.

    Returns
    -------
    xarray.Dataset
        The table in the current schema version (``contact_tables.schema``), validated.

    Raises
    ------
    GridError
        A grid that is empty, not finite or not strictly increasing.
    """
    y = check_grid(DEFAULT_Y if y is None else y, "y", "m")
    psi = check_grid(DEFAULT_PSI if psi is None else psi, "psi", "rad")
    spec = scan_spec(spec, candidates)
    check_build_memory(y.size * psi.size, spec.candidates, f"{y.size} x {psi.size}")
    started = time.perf_counter()
    packed = pack_for_scan(assembly, spec)
    raw = run_scan(packed, y, psi, assembly, spec, progress)
    table = scan_dataset(assembly, spec, y, psi, raw)
    table.attrs["build_seconds"] = round(time.perf_counter() - started, 3)
    return validate(table)


def _hertz(assembly: Assembly, spec: ScanSpec, radius, angle, kappa_w, kappa_r, roll):
    # The wheel's curvature in the rolling direction is cos(delta_w) / r with delta_w the contact
    # angle seen from the wheel: the track-frame angle less the roll on the left, plus it on the right.
    wheel_angle = angle - np.array([1.0, -1.0])[None, None, :, None] * roll[:, :, None, None]
    A = 0.5 * np.cos(wheel_angle) / radius
    B = 0.5 * (kappa_w + kappa_r)
    conformal = (kappa_w + kappa_r) < spec.conformal_curvature
    # Hertz needs B > 0; a flagged near-conformal (or concave-looking, B <= 0) contact takes the
    # least relative curvature that is not flagged, so its ellipse is wide but finite.
    hertzian_B = np.where(conformal, 0.5 * spec.conformal_curvature, B)
    a, b, stiffness = hertz_ellipse(A, hertzian_B, assembly.reference_load, assembly.youngs_modulus,
                                    assembly.poisson_ratio)  # fmt: skip
    kalker = kalker_coefficients(a, b, assembly.poisson_ratio)
    return A, B, a, b, stiffness, kalker, conformal


def _jump_slots(raw: dict[str, np.ndarray]) -> int:
    """Jump records a table keeps per (psi, side): the most that any column of the scan found, at least 1."""
    return max(int(raw["njumps"].max()), 1)


def scan_dataset(assembly: Assembly, spec: ScanSpec, y, psi, raw, derived: bool = True) -> xr.Dataset:
    """The raw scan as a schema Dataset; ``derived=False`` leaves out the conicity and the attributes."""
    cand = raw["cand"]
    valid = raw["valid"]
    field_of = {name: np.where(valid, cand[..., index], np.nan) for name, index in (
        ("gap", search.C_GAP), ("contact_x", search.C_X), ("contact_y", search.C_Y), ("contact_z", search.C_Z),
        ("s_wheel", search.C_S), ("rolling_radius", search.C_R), ("contact_angle", search.C_DELTA),
        ("wheel_curvature", search.C_KW), ("rail_curvature", search.C_KR), ("climb", search.C_CLIMB),
        ("sharing_weight", search.C_WEIGHT),
    )}  # fmt: skip
    rail_y = cand[..., search.C_YRAIL]
    s_rail = np.full(rail_y.shape, np.nan)
    for k, side in enumerate(SIDES):
        s_rail[:, :, k] = assembly.placement(side).to_profile_s(rail_y[:, :, k], cand[:, :, k, :, search.C_Z])
    field_of["s_rail"] = np.where(valid, s_rail, np.nan)
    A, B, a, b, stiffness, kalker, conformal = _hertz(
        assembly, spec, field_of["rolling_radius"], field_of["contact_angle"], field_of["wheel_curvature"],
        field_of["rail_curvature"], raw["roll"],
    )  # fmt: skip
    flags = np.where(valid, np.nan_to_num(cand[..., search.C_FLAG]).astype(np.int64), 0)
    flags |= np.where(valid & conformal, CANDIDATE_FLAGS["conformal"], 0)
    active = raw["active"]
    failed = (raw["status"] & (STATUS_FLAGS["no_contact"] | STATUS_FLAGS["search_failed"])) != 0
    safe_active = np.clip(active, 0, None)[..., None]
    active_conformal = np.take_along_axis(conformal & valid, safe_active, axis=-1)[..., 0] & (active >= 0)
    status = raw["status"] | np.where(active_conformal.any(axis=-1), STATUS_FLAGS["conformal"], 0)
    active_radius = np.take_along_axis(np.nan_to_num(field_of["rolling_radius"]), safe_active, axis=-1)[..., 0]
    delta_r = np.where((active >= 0).all(axis=-1) & ~failed, active_radius[..., 0] - active_radius[..., 1], np.nan)
    radii = np.array([assembly.radius(side) for side in SIDES])
    side_missing = ~valid.any(axis=-1) | failed[..., None]  # no solution for this side of the pose
    data = {
        "roll_angle": np.where(failed, np.nan, raw["roll"]),
        "delta_r": delta_r,
        "status": status.astype(np.int32),
        "overflow": raw["overflow"].astype(np.int32),
        "vertical_displacement": np.where(
            side_missing, np.nan, raw["axle"] - (radii.mean() if assembly.solve_roll else radii)
        ),
        "active": active.astype(np.int32),
        "valid": valid.astype(np.int8),
        **field_of,
        "normal_gap": field_of["gap"] * np.cos(field_of["contact_angle"]),
        "hertz_A": np.where(valid, A, np.nan),
        "hertz_B": np.where(valid, B, np.nan),
        "semi_axis_a": a,
        "semi_axis_b": b,
        "hertz_stiffness": stiffness,
        "kalker_c11": kalker["c11"],
        "kalker_c22": kalker["c22"],
        "kalker_c23": kalker["c23"],
        "kalker_c33": kalker["c33"],
        "candidate_flag": flags.astype(np.int32),
    }
    jumps = raw["jumps"][:, :, : _jump_slots(raw)]
    for name, index in (
        ("jump_y", search.J_Y), ("jump_s_wheel_before", search.J_S_BEFORE), ("jump_s_wheel_after", search.J_S_AFTER),
        ("jump_contact_angle_before", search.J_DELTA_BEFORE), ("jump_contact_angle_after", search.J_DELTA_AFTER),
        ("jump_rolling_radius_before", search.J_R_BEFORE), ("jump_rolling_radius_after", search.J_R_AFTER),
    ):  # fmt: skip
        data[name] = jumps[..., index]
    for name, y_index, z_index in (
        ("jump_s_rail_before", search.J_YRAIL_BEFORE, search.J_Z_BEFORE),
        ("jump_s_rail_after", search.J_YRAIL_AFTER, search.J_Z_AFTER),
    ):
        values = np.full(jumps.shape[:-1], np.nan)
        for k, side in enumerate(SIDES):
            values[:, k] = assembly.placement(side).to_profile_s(jumps[:, k, :, y_index], jumps[:, k, :, z_index])
        data[name] = values
    data["jump_roll_angle_before"] = jumps[..., search.J_ROLL_BEFORE]
    data["jump_roll_angle_after"] = jumps[..., search.J_ROLL_AFTER]
    reference = np.full(2, radii.mean()) if assembly.solve_roll else radii
    for name, index in (("before", search.J_AXLE_BEFORE), ("after", search.J_AXLE_AFTER)):
        data[f"jump_vertical_displacement_{name}"] = jumps[..., index] - reference[None, :, None]
    for name, index in (
        ("jump_candidate_before", search.J_LABEL_BEFORE),
        ("jump_candidate_after", search.J_LABEL_AFTER),
    ):
        data[name] = np.nan_to_num(jumps[..., index], nan=-1.0).astype(np.int32)  # -1: no jump
    data["jump_branch_ends"] = np.nan_to_num(jumps[..., search.J_ENDS], nan=-1.0).astype(np.int32)
    for name, index in (
        ("branch_end_y", search.E_Y), ("branch_end_gap", search.E_GAP),
        ("branch_end_sharing_weight", search.E_WEIGHT),
    ):  # fmt: skip
        data[name] = raw["ends"][..., index]
    coords = {
        "y": ("y", y, _coord_attrs("y")),
        "psi": ("psi", psi, _coord_attrs("psi")),
        "side": ("side", np.array(SIDES)),
        "candidate": ("candidate", np.arange(spec.candidates)),
        "jump": ("jump", np.arange(jumps.shape[2])),
        "amplitude": ("amplitude", np.array(spec.amplitudes), _coord_attrs("amplitude")),
    }
    variables = {
        name: (dims, data[name], variable_attrs(name))
        for name, (dims, *_rest) in VARIABLES.items()
        if name != "equivalent_conicity"
    }
    if derived:  # from a Dataset of the few variables the conicity reads: the whole table is assembled once
        conicity, comment = _conicity_or_nan(xr.Dataset({n: variables[n] for n in DELTA_R_VARIABLES}, coords), spec)
        attrs = variable_attrs("equivalent_conicity") | ({"comment": comment} if comment else {})
        variables["equivalent_conicity"] = ("amplitude", conicity, attrs)
    table = xr.Dataset(variables, coords=coords)
    if derived:
        table.attrs.update(_global_attrs(assembly, spec, table))
    return table


def _coord_attrs(name: str) -> dict[str, str]:
    units, long_name = COORDINATES[name]
    return {"units": units, "long_name": long_name}


def _conicity_or_nan(table: xr.Dataset, spec: ScanSpec) -> tuple[np.ndarray, str]:
    """The equivalent conicity at the spec's amplitudes, and why it is NaN where it is (``""``: nowhere)."""
    try:
        result = conicity_result(table, np.array(spec.amplitudes))
    except ValueError as error:
        return np.full(len(spec.amplitudes), np.nan), f"not computed: {error}"
    return result.conicity, result.nan_summary()


def max_touching_angle(table: xr.Dataset) -> float:
    """The largest contact angle of a touching contact in a table (the flange angle reached). [rad]

    A candidate that does not touch does not count: it can face the rail's near-vertical side
    far away (88.6 degrees on the measured wheel of car 7216, 7.7 mm from touching).
    """
    active = table["active"].values  # (y, psi, side)
    angle = np.take_along_axis(table["contact_angle"].values, np.clip(active, 0, None)[..., None], axis=-1)[..., 0]
    angle = angle[(active >= 0) & np.isfinite(angle)]
    return float(angle.max()) if angle.size else float("nan")  # NaN where no pose touches


@functools.cache
def builder_fingerprint() -> str:
    """sha256 of the source code that builds a table (``profiles_db`` and ``contact_tables``).

    Part of the keys under which built tables are cached and batches skip tables already
    built: a table made by other code is built again.
    """
    digest = hashlib.sha256()
    import profiles_db

    for package in (Path(__file__).parent, Path(profiles_db.__file__).parent):
        for path in sorted(package.rglob("*.py")):
            digest.update(path.relative_to(package.parent).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


@functools.cache
def software_version() -> str:
    """The installed wheelrail version (package metadata; "unknown" in a source tree not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("wheelrail")
    except PackageNotFoundError:
        return "unknown"


def _headlines(assembly: Assembly, table: xr.Dataset) -> dict[str, object]:
    """Headline numbers stored as attributes, so a fleet summary need not open the table."""
    from profiles_db import ProfileError
    from profiles_db.parameters import wheel_parameters

    out: dict[str, object] = {}
    amplitude, conicity = table["amplitude"].values, table["equivalent_conicity"].values
    for millimetres in (2, 3, 4):  # linear between the amplitudes, NaN beyond them (as xarray's interp)
        value = np.interp(millimetres * 1e-3, amplitude, conicity, left=np.nan, right=np.nan)
        out[f"equivalent_conicity_{millimetres}mm"] = float(value)
    at_zero = int(table.indexes["psi"].get_indexer([0.0], method="nearest")[0])  # the psi column nearest 0
    for k, side in enumerate(SIDES):
        jumps = table["jump_y"].values[at_zero, k]  # (psi, side, jump)
        out[f"jump_y_{side}"] = json.dumps([round(float(v), 9) for v in jumps[np.isfinite(jumps)]])
    delta_r = table["delta_r"].values[:, at_zero]  # (y, psi)
    y = table["y"].values
    falling = np.flatnonzero(np.diff(delta_r) < 0)
    spans: list[list[float]] = []
    for i in falling:  # merge neighbouring decreasing steps into spans
        if spans and abs(spans[-1][1] - y[i]) < 1e-12:
            spans[-1][1] = float(y[i + 1])
        else:
            spans.append([float(y[i]), float(y[i + 1])])
    out["delta_r_decreasing"] = json.dumps(spans)
    out["max_contact_angle"] = max_touching_angle(table)
    try:
        thickness = sum(
            wheel_parameters(assembly.wheel_profile(side), assembly.tape_offset).flange_thickness for side in SIDES
        )
        out["flangeway_clearance"] = float((assembly.gauge - assembly.flange_back - thickness) / 2)
    except ProfileError:
        out["flangeway_clearance"] = float("nan")
    return out


def _global_attrs(assembly: Assembly, spec: ScanSpec, table: xr.Dataset) -> dict[str, object]:
    attrs: dict[str, object] = {
        "schema_version": SCHEMA_VERSION,
        "table_kind": "wheelset",
        "title": f"Contact table {assembly.wheel_left.name} / {assembly.rail_left.name}",
        "assembly": assembly.to_json(),
        "scan": json.dumps({**asdict(spec), "amplitudes": list(spec.amplitudes)}),
        "software_version": software_version(),
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "history": f"built by contact_tables.build_table ({software_version()})",
        "conventions": "docs/conventions.md (track frame, profile frame, signs); schema docs/contact_tables.md",
    }
    for side in SIDES:
        for kind in ("wheel", "rail"):
            profile = getattr(assembly, f"{kind}_{side}")
            attrs[f"{kind}_profile_{side}"] = profile.name
            attrs[f"{kind}_profile_{side}_sha256"] = profile.sha256
    attrs.update(_headlines(assembly, table))
    return attrs
