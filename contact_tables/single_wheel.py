"""Single-wheel contact tables: one wheel on one rail over (y, psi, phi).

A wheel that shares no rigid axle with its partner (an articulated tram bogie) has its own
contact model: the seed paper's five-degree-of-freedom wheel, whose vertical position follows
from the contact (Fisette et al., ``shared/reference``, section 2.2). The table gives it over
the wheel's lateral displacement ``y`` from its nominal position, its yaw ``psi`` and roll
``phi``, all about the wheel centre (the tape-circle point of its axis); the wheel-centre
height is solved so that the wheel touches, as the wheelset table solves a wheelset's.

The search is the wheelset's (:mod:`contact_tables._kernels.search`) with the roll held,
the left side alone, and the wheel's axle coordinate taken from its own centre: the same
candidates, branches, jumps and per-candidate quantities (schema
:data:`contact_tables.schema.SINGLE_WHEEL_VARIABLES`, ``docs/contact_tables.md``). A wheel of
the right-hand side is tabulated in the canonical left-hand frame, like every right side
(``docs/conventions.md``): a right wheel at (y, psi, phi) is the table's (-y, -psi, -phi)
with the lateral quantities mirrored.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import asdict
from datetime import UTC, datetime

import numpy as np
import xarray as xr

from ._kernels import search
from .assembly import SIDES, Assembly
from .build import (
    DEFAULT_PSI,
    DEFAULT_Y,
    ScanSpec,
    check_build_memory,
    check_grid,
    max_touching_angle,
    pack_for_scan,
    progress_bar,
    run_scan,
    scan_dataset,
    scan_spec,
    software_version,
)
from .errors import AssemblyError
from .schema import SCHEMA_VERSION, SINGLE_WHEEL_COORDINATES, SINGLE_WHEEL_VARIABLES, validate, variable_attrs

__all__ = ["build_single_wheel_table", "DEFAULT_PHI"]

#: Default roll grid: -20 ... 20 mrad in 5 mrad steps. [rad]
DEFAULT_PHI = np.round(np.arange(-4, 5) * 5e-3, 12)


def _one_wheel_assembly(assembly: Assembly, side: str) -> Assembly:
    """The assembly with both sides made of ``side``'s wheel and rail, roll not solved."""
    return dataclasses.replace(
        assembly,
        wheel=assembly.wheel_profile(side),
        rail=assembly.rail_profile(side),
        wheel_left=None,
        wheel_right=None,
        rail_left=None,
        rail_right=None,
        nominal_radius=assembly.radius(side),
        nominal_radius_left=None,
        nominal_radius_right=None,
        solve_roll=False,
    )


def build_single_wheel_table(
    assembly: Assembly,
    y=None,
    psi=None,
    phi=None,
    *,
    side: str = "left",
    candidates: int | None = None,
    spec: ScanSpec | None = None,
    progress: bool = True,
) -> xr.Dataset:
    """Scan one wheel of ``assembly`` on its rail over (y, psi, phi) and return its table.

    Parameters
    ----------
    assembly : Assembly
        Profiles and dimensions; the wheel and rail of ``side`` are used, placed as in the
        assembly (gauge, inclination, tape-circle position).
    y : array_like, optional
        Increasing lateral displacements of the wheel centre from its nominal position;
        default -12 to 12 mm in 0.1 mm steps. [m]
    psi : array_like, optional
        Increasing yaw angles about the wheel centre; default -30 to 30 mrad in 2.5 mrad
        steps (tram curves of 13-50 m radius need about +-80 mrad). [rad]
    phi : array_like, optional
        Increasing roll angles about the wheel centre, relative to the track; default -20
        to 20 mrad in 5 mrad steps. [rad]
    side : {"left", "right"}
        Which wheel of the assembly (tabulated in the canonical left-hand frame).
    candidates : int, optional
        Candidate slots (1 to 3); overrides ``spec.candidates``.
    spec : ScanSpec, optional
        Sampling and thresholds (default ``ScanSpec()``).
    progress : bool
        Show a progress bar (one step per roll angle).

    Returns
    -------
    xarray.Dataset
        ``table_kind = "single_wheel"``, validated (``contact_tables.schema``).
    """
    if side not in SIDES:
        raise AssemblyError(f"side={side!r}; choose 'left' or 'right'")
    y = check_grid(DEFAULT_Y if y is None else y, "y", "m")
    psi = check_grid(DEFAULT_PSI if psi is None else psi, "psi", "rad")
    phi = check_grid(DEFAULT_PHI if phi is None else phi, "phi", "rad")
    spec = scan_spec(spec, candidates)
    check_build_memory(y.size * psi.size * phi.size, spec.candidates, f"{y.size} x {psi.size} x {phi.size}")
    started = time.perf_counter()
    wheel_assembly = _one_wheel_assembly(assembly, side)
    packed = pack_for_scan(wheel_assembly, spec)
    # The kernel turns the wheel about its axle origin: put that origin at the wheel centre.
    centre = wheel_assembly.wheel_offset
    wheel = packed.wheel.copy()
    wheel[:, search.ETA, :] -= centre
    packed = packed._replace(wheel=wheel, wheel_offset=np.zeros(2))
    track_y = centre + y
    bar = progress_bar(phi.size, progress, unit="roll angle", desc="single-wheel table")
    layers = []
    for roll in phi:
        raw = run_scan(packed, track_y, psi, wheel_assembly, spec, fixed_roll=float(roll), sides=1, y_centred=centre)
        layers.append(_single_layer(scan_dataset(wheel_assembly, spec, track_y, psi, raw, derived=False), y, centre))
        bar.update(1)
    bar.close()
    table = xr.concat(_same_jump_slots(layers), dim=xr.DataArray(phi, dims="phi", name="phi"), combine_attrs="drop")
    table = xr.Dataset(
        {
            name: (dims, table[name].transpose(*dims).values, variable_attrs(name, single_wheel=True))
            for name, (dims, *_rest) in SINGLE_WHEEL_VARIABLES.items()
        },
        coords={
            "y": ("y", y, _coord_attrs("y")),
            "psi": ("psi", psi, _coord_attrs("psi")),
            "phi": ("phi", phi, _coord_attrs("phi")),
            "candidate": ("candidate", np.arange(spec.candidates)),
            "jump": ("jump", table["jump"].values),
        },
    )
    table.attrs.update(_attrs(assembly, side, spec, centre, table))
    table.attrs["build_seconds"] = round(time.perf_counter() - started, 3)
    return validate(table)


def _same_jump_slots(layers: list[xr.Dataset]) -> list[xr.Dataset]:
    """The roll angles' layers with as many jump slots each as the one with most (empty: NaN, labels -1)."""
    slots = np.arange(max(layer.sizes["jump"] for layer in layers))
    labels = ("jump_candidate_before", "jump_candidate_after", "jump_branch_ends")
    return [layer.reindex(jump=slots, fill_value={name: -1 for name in labels}) for layer in layers]


def _single_layer(layer: xr.Dataset, y: np.ndarray, centre: float) -> xr.Dataset:
    """One roll angle's wheelset-shaped scan reduced to its left side, y from the wheel's nominal place."""
    left = layer.sel(side="left", drop=True).assign_coords(y=y)
    left["jump_y"] = left["jump_y"] - centre
    left["branch_end_y"] = left["branch_end_y"] - centre
    return left


def _coord_attrs(name: str) -> dict[str, str]:
    units, long_name = SINGLE_WHEEL_COORDINATES[name]
    return {"units": units, "long_name": long_name}


def _attrs(assembly: Assembly, side: str, spec: ScanSpec, centre: float, table: xr.Dataset) -> dict[str, object]:
    wheel, rail = assembly.wheel_profile(side), assembly.rail_profile(side)
    centred = table.sel(psi=0.0, phi=0.0, method="nearest")
    jumps = centred["jump_y"].values
    return {
        "schema_version": SCHEMA_VERSION,
        "table_kind": "single_wheel",
        "title": f"Single-wheel contact table {wheel.name} / {rail.name} ({side} wheel)",
        "wheel_profile": wheel.name,
        "rail_profile": rail.name,
        "wheel_profile_sha256": wheel.sha256,
        "rail_profile_sha256": rail.sha256,
        "wheel_side": side,
        "wheel_centre_y": centre,
        "assembly": assembly.to_json(),
        "scan": json.dumps({**asdict(spec), "amplitudes": list(spec.amplitudes)}),
        "software_version": software_version(),
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "history": f"built by contact_tables.build_single_wheel_table ({software_version()})",
        "conventions": "docs/conventions.md (track frame, profile frame, signs); schema docs/contact_tables.md",
        "jump_y_centred": json.dumps([round(float(v), 9) for v in jumps[np.isfinite(jumps)]]),
        "max_contact_angle": max_touching_angle(table),
    }
