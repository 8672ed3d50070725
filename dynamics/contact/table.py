"""Contact tables packed for the online kernels: :class:`ContactTable`.

``ContactTable.open(path)`` (or ``.from_dataset(ds)``) validates the table with
:func:`contact_tables.open_table` / the schema, and packs it into contiguous float64 arrays
that :mod:`dynamics._kernels.contact.interp` takes directly. Interpolation rules: see that module.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

import contact_tables
from contact_tables.schema import validate

from .._kernels.contact import interp
from ..errors import OutOfTableRangeError, TableMismatchError

__all__ = ["ContactTable", "FIELDS"]

FIELDS = interp.FIELDS
#: A batch query this many times beyond the table's reach is in the wrong unit (mm for m). [1]
UNIT_SLIP = 10.0
#: The lookup statuses of a query outside the table, by the coordinate that is outside.
OUT_OF_RANGE = {
    interp.Y_BELOW: "y",
    interp.Y_ABOVE: "y",
    interp.PSI_BELOW: "psi",
    interp.PSI_ABOVE: "psi",
}


@dataclass(frozen=True, eq=False)
class ContactTable:
    """A wheelset contact table as arrays for numba kernels.

    Attributes
    ----------
    y, psi : ndarray
        Grid. [m], [rad]
    fields : ndarray of shape (ny, npsi, 2, K, NF)
        Per-candidate values in the order of :data:`FIELDS` (SI).
    valid : ndarray of shape (ny, npsi, 2, K)
        1.0 where the candidate exists.
    pose : ndarray of shape (ny, npsi, 3)
        Roll [rad] and vertical displacement of the left and right sides [m].
    jumps : ndarray of shape (npsi, 2, J, N_JUMP_COLUMNS)
        ``(y [m], candidate before, candidate after)``, the values of
        :data:`dynamics._kernels.contact.interp.JUMP_VALUES` before/after each jump and which
        branches end there (see :mod:`dynamics._kernels.contact.interp`).
    njumps : ndarray of shape (npsi, 2)
        Jumps per column and side.
    ends : ndarray of shape (ny, npsi, 2, K, 3)
        At node i, for a branch that begins or ends between nodes i and i + 1: where, and
        its gap and sharing weight there (:data:`dynamics._kernels.contact.interp.END_FIELDS`); NaN
        elsewhere.
    touching_fields : ndarray of shape (ny, npsi, 2, NF)
        Each node's touching candidate's fields per side
        (:func:`dynamics._kernels.contact.interp.node_touching`).
    flags : ndarray of shape (ny, npsi), int
        Which nodes have a contact, which y-cells hold a jump and which cells have one
        touching branch throughout (:func:`dynamics._kernels.contact.interp.node_flags`).
    attrs : dict
        The table's global attributes (provenance, assembly JSON, headline numbers).
    """

    y: np.ndarray
    psi: np.ndarray
    fields: np.ndarray
    valid: np.ndarray
    pose: np.ndarray
    jumps: np.ndarray
    njumps: np.ndarray
    ends: np.ndarray
    touching_fields: np.ndarray
    flags: np.ndarray
    attrs: dict

    @classmethod
    def open(cls, path: str | Path) -> ContactTable:
        """Open, validate and pack a NetCDF contact table (wheelset or single wheel)."""
        return cls._of_kind(contact_tables.open_table(path))  # open_table validates

    @classmethod
    def from_dataset(cls, table: xr.Dataset) -> ContactTable:
        """Validate and pack a contact table Dataset (the current schema version, wheelset or single wheel)."""
        return cls._of_kind(validate(table))

    @classmethod
    def _of_kind(cls, table: xr.Dataset) -> ContactTable:
        return cls._single_wheel(table) if table.attrs["table_kind"] == "single_wheel" else cls._packed(table)

    @classmethod
    def _single_wheel(cls, table: xr.Dataset) -> ContactTable:
        """Pack a single-wheel table's ``phi = 0`` layer as a pair of wheels with no common roll.

        Side 0 is the wheel as tabulated (left-canonical), side 1 the same wheel mirrored
        (the right wheel at the same track pose: the table at ``(-y, -psi)``, lateral
        positions negated, each jump's before and after exchanged), so one lookup at a
        wheel's pose relative to the rails serves a left wheel (side 0) or a right one (side
        1). Each side keeps its own height; the roll is 0. The articulated bogie uses it: it
        has no wheel roll relative to the track, so only the ``phi = 0`` layer is needed,
        and the mirror needs grids symmetric about 0.
        """
        y, psi, phi = (table[name].values for name in ("y", "psi", "phi"))
        if not np.any(phi == 0.0):
            raise TableMismatchError(
                f"{table.attrs['title']}: no phi = 0 layer (phi = {phi.tolist()} rad); the independent-wheel models "
                "take the wheel at zero roll relative to the track: rebuild with --phi covering 0"
            )
        if not (np.allclose(y, -y[::-1], rtol=0, atol=1e-12) and np.allclose(psi, -psi[::-1], rtol=0, atol=1e-12)):
            raise TableMismatchError(
                f"{table.attrs['title']}: the y and psi grids must be symmetric about 0 (the right wheels use the "
                "mirrored table); rebuild with --y -A:A:STEP --psi -B:B:STEP"
            )
        layer = table.sel(phi=0.0, drop=True)
        mirrored = layer.isel(y=slice(None, None, -1), psi=slice(None, None, -1)).assign_coords(y=y, psi=psi)
        mirrored["contact_y"] = -mirrored["contact_y"]
        mirrored["jump_y"] = -mirrored["jump_y"]
        # A branch end sits at the node below its cell: reversed, the cell from node i to i + 1
        # is the one from ny - 2 - i to ny - 1 - i, so the ends move down one node.
        for name in interp.END_FIELDS:
            mirrored[name] = mirrored[name].shift(y=-1)
        mirrored["branch_end_y"] = -mirrored["branch_end_y"]
        for name in [name for name in layer.data_vars if name.startswith("jump_") and name.endswith("_before")]:
            after = name.removesuffix("_before") + "_after"
            mirrored[name], mirrored[after] = mirrored[after].copy(), mirrored[name].copy()
        ends = mirrored["jump_branch_ends"].values
        swapped = np.where(ends >= 0, ((ends & 1) << 1) | ((ends & 2) >> 1), ends)
        mirrored["jump_branch_ends"] = (mirrored["jump_branch_ends"].dims, swapped)
        pair = xr.concat([layer, mirrored], dim=xr.DataArray(["left", "right"], dims="side", name="side"))
        pair["roll_angle"] = (("y", "psi"), np.zeros((y.size, psi.size)))
        at_jump = np.where(np.isfinite(pair["jump_y"]), 0.0, np.nan)
        pair["jump_roll_angle_before"] = pair["jump_roll_angle_after"] = (pair["jump_y"].dims, at_jump)
        pair.attrs = dict(table.attrs)
        return cls._packed(pair)

    @classmethod
    def _packed(cls, table: xr.Dataset) -> ContactTable:
        """Pack a validated contact table Dataset (a wheelset's layout)."""
        order = ("y", "psi", "side", "candidate")
        valid = np.ascontiguousarray(table["valid"].transpose(*order).values > 0, dtype=np.float64)
        fields = np.stack([table[name].transpose(*order).values for name in FIELDS], axis=-1)
        bad = (valid > 0)[..., None] & ~np.isfinite(fields)
        if bad.any():
            index = np.argwhere(bad)[0]
            raise TableMismatchError(
                f"contact table holds a non-finite {FIELDS[index[4]]} at a valid candidate "
                f"(y = {table['y'].values[index[0]] * 1e3:.3f} mm, "
                f"psi = {table['psi'].values[index[1]] * 1e3:.3f} mrad); rebuild it"
            )
        fields = np.where((valid > 0)[..., None], fields, 0.0)
        renaming = _branch_renaming(fields[..., FIELDS.index("s_wheel")], valid > 0)
        ends = _renamed_ends(np.stack([table[name].transpose(*order).values for name in interp.END_FIELDS], axis=-1),
                             valid > 0, renaming)  # fmt: skip
        fields = _renamed(fields, renaming)
        valid = np.ascontiguousarray(_renamed(valid, renaming))
        pose = np.stack(
            [
                table["roll_angle"].values,
                table["vertical_displacement"].sel(side="left").values,
                table["vertical_displacement"].sel(side="right").values,
            ],
            axis=-1,
        )
        jump_y = table["jump_y"].transpose("psi", "side", "jump").values
        before = table["jump_candidate_before"].transpose("psi", "side", "jump").values
        after = table["jump_candidate_after"].transpose("psi", "side", "jump").values
        present = np.isfinite(jump_y) & (before >= 0) & (after >= 0)
        njumps = np.ascontiguousarray(present.sum(axis=-1), dtype=np.int64)  # C order: one compiled lookup
        y_grid = table["y"].values
        values = [jump_y, _renamed_jump_labels(before, jump_y, y_grid, renaming, 0),
                  _renamed_jump_labels(after, jump_y, y_grid, renaming, 1)]  # fmt: skip
        for name in interp.JUMP_VALUES:
            for half in ("before", "after"):
                values.append(table[f"jump_{name}_{half}"].transpose("psi", "side", "jump").values)
        values.append(table["jump_branch_ends"].transpose("psi", "side", "jump").values)
        packed = np.stack(values, axis=-1)
        jumps = np.zeros((*jump_y.shape, interp.N_JUMP_COLUMNS))
        for column, side in np.ndindex(njumps.shape):
            rows = np.flatnonzero(present[column, side])
            jumps[column, side, : rows.size] = packed[column, side, rows]
        y_grid = np.ascontiguousarray(y_grid, dtype=np.float64)
        jumps = np.ascontiguousarray(jumps)
        fields = np.ascontiguousarray(fields, dtype=np.float64)
        return cls(
            y=y_grid,
            psi=np.ascontiguousarray(table["psi"].values, dtype=np.float64),
            fields=fields,
            valid=valid,
            pose=np.ascontiguousarray(np.nan_to_num(pose), dtype=np.float64),  # failed poses have no candidate: unused
            jumps=jumps,
            njumps=njumps,
            ends=ends,
            touching_fields=interp.node_touching(fields, valid),
            flags=interp.node_flags(y_grid, fields, valid, jumps, njumps, ends),
            attrs=dict(table.attrs),
        )

    @property
    def single_wheel(self) -> bool:
        """True for a packed single-wheel table (two wheels with no common axle)."""
        return self.attrs.get("table_kind") == "single_wheel"

    @property
    def candidates(self) -> int:
        """Candidate slots per side (K)."""
        return self.valid.shape[3]

    def flange_angles(self) -> np.ndarray:
        """The largest contact angle of a touching contact in the table, per side (the flange angle). [rad]

        The touching candidate of a node is its lowest gap (``touching_fields``; the table's
        ``active`` one); NaN for a side that touches nowhere. A candidate that does not touch
        does not count: on a measured wheel such a gap minimum can face the rail's
        near-vertical side 7.7 mm away (88.6 degrees on the wheel of car 7216 on the default
        grid, against 70.7 for the touching contacts), and Nadal's limit at mu = 0.3 would be
        3.05, not 1.38. The table's ``max_contact_angle`` headline is the larger of the two.
        Computed once per table (every run asks twice).
        """
        if "_flange_angles" not in self.__dict__:
            touches = (self.valid > 0).any(axis=3)
            angles = np.where(touches, self.touching_fields[..., FIELDS.index("contact_angle")], -np.inf)
            found = np.where(touches.any(axis=(0, 1)), angles.max(axis=(0, 1)), np.nan)
            object.__setattr__(self, "_flange_angles", found)  # set once on the frozen dataclass, as a cached property
        return self.__dict__["_flange_angles"].copy()

    @property
    def packed(self) -> interp.PackedTable:
        """The table's arrays as the lookup kernels take them (``dynamics._kernels.contact.interp``)."""
        return interp.PackedTable(self.y, self.psi, self.fields, self.valid, self.pose, self.touching_fields,
                                  self.jumps, self.njumps, self.flags, self.ends)  # fmt: skip

    def query_problem(self, status: int, y: float, psi: float) -> str:
        """Why a lookup at ``(y [m], psi [rad])`` returned ``status`` (not ``OK``), and what to do, in words."""
        if status == interp.NOT_FINITE:
            return f"contact table query y={y} m, psi={psi} rad is not finite"
        if status in OUT_OF_RANGE:
            name = OUT_OF_RANGE[status]
            grid = self.y if name == "y" else self.psi
            value = y if name == "y" else psi
            unit, small_unit = ("mm", "um") if name == "y" else ("mrad", "urad")
            excess = grid[0] - value if value < grid[0] else value - grid[-1]
            beyond = np.format_float_positional(excess * 1e6, precision=4, fractional=False, trim="-")  # no exponent
            cause = (
                "the wheel has climbed the flange, or the table is too narrow"
                if name == "y"
                else "the wheelset yaws more than the table covers"
            )
            return (
                f"{name} = {value * 1e3:.4f} {unit} is {beyond} {small_unit} outside the contact table's "
                f"range [{grid[0] * 1e3:.4f}, {grid[-1] * 1e3:.4f}] {unit}: {cause}; rebuild it with a wider --{name} "
                f"(in a simulation config: [contact.grid] {name})"
            )
        if status == interp.NO_BRANCH:
            return (
                f"no contact candidate on one side at y = {y * 1e3:.4f} mm, psi = {psi * 1e3:.4f} mrad "
                "(the table has no contact there)"
            )
        raise ValueError(f"lookup status {status!r} is not a failure")

    def _check_units(self, ys: np.ndarray, psis: np.ndarray) -> None:
        """Refuse queries beyond :data:`UNIT_SLIP` times the table's reach: they are in mm or mrad, not SI."""
        for name, values, grid, small in (("y", ys, self.y, "mm"), ("psi", psis, self.psi, "mrad")):
            reach = max(abs(grid[0]), abs(grid[-1]))
            furthest = float(np.nanmax(np.abs(values), initial=0.0))
            if furthest > UNIT_SLIP * reach:
                unit = "m" if name == "y" else "rad"
                raise ValueError(
                    f"{name} queries reach {furthest:g} {unit}, {furthest / reach:.0f} times the table's "
                    f"+-{reach:g} {unit}: give {name} in {unit} (SI), not {small}"
                )

    def _raise(self, status: int, y: float, psi: float) -> None:
        if status != interp.OK:
            raise OutOfTableRangeError(self.query_problem(status, y, psi))

    def lookup(self, y: float, psi: float = 0.0) -> dict:
        """Interpolate every candidate of both sides at ``(y, psi)``.

        Returns
        -------
        dict
            ``fields`` (2, K, NF) in the order of :data:`FIELDS`, ``valid`` (2, K), ``active``
            (2,) and the pose values ``roll_angle``, ``vertical_displacement`` (2,).

        Raises
        ------
        OutOfTableRangeError
            Outside the grid, NaN, or no candidate: naming the value and the table's range.
        """
        k = self.candidates
        out_fields = np.zeros((2, k, len(FIELDS)))
        out_valid = np.zeros((2, k))
        out_active = np.zeros(2, dtype=np.int64)
        out_pose = np.zeros(interp.N_POSE)
        work = np.empty((3, len(FIELDS)))
        status = interp.lookup(self.packed, float(y), float(psi), out_fields, out_valid, out_active, out_pose, work)
        self._raise(status, y, psi)
        return {
            "fields": out_fields,
            "valid": out_valid > 0,
            "active": out_active,
            "roll_angle": out_pose[0],
            "vertical_displacement": out_pose[1:],
        }

    def touching(self, y: float, psi: float = 0.0) -> dict[str, np.ndarray]:
        """The touching candidate's fields of both sides, by name, shape (2,) each (SI)."""
        out_fields = np.zeros((2, len(FIELDS)))
        out_active = np.zeros(2, dtype=np.int64)
        status = interp.lookup_active(
            self.packed,
            float(y),
            float(psi),
            out_fields,
            out_active,
            np.empty((4 + self.candidates, len(FIELDS))),
        )
        self._raise(status, y, psi)
        return {name: out_fields[:, n] for n, name in enumerate(FIELDS)} | {"active": out_active}

    def touching_many(self, y: np.ndarray, psi: np.ndarray) -> dict[str, np.ndarray]:
        """:meth:`touching` at many poses at once (arrays of equal shape); fields shaped (n, 2).

        Queries out of range get NaN fields and active candidate -1 and are listed in
        ``status`` (0 = ok, see :mod:`dynamics._kernels.contact.interp`), instead of raising; queries
        :data:`UNIT_SLIP` times beyond the table (millimetres for metres) raise ``ValueError``.
        """
        ys = np.ascontiguousarray(np.ravel(y), dtype=np.float64)
        psis = np.ascontiguousarray(np.broadcast_to(np.ravel(psi), ys.shape), dtype=np.float64)
        self._check_units(ys, psis)
        out_fields = np.zeros((ys.size, 2, len(FIELDS)))
        out_active = np.zeros((ys.size, 2), dtype=np.int64)
        status = np.zeros(ys.size, dtype=np.int64)
        interp.lookup_active_batch(self.packed, ys, psis, out_fields, out_active, status)
        out_fields[status != interp.OK] = np.nan
        out_active[status != interp.OK] = -1
        return {name: out_fields[..., n] for n, name in enumerate(FIELDS)} | {"active": out_active, "status": status}


#: A candidate of one psi column that continues no branch of the previous column counts this
#: far from it when the columns' candidates are matched. [m]
_UNMATCHED_COST = 3e-3


def _branch_renaming(s_wheel: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """New candidate numbers that name each branch alike in every psi column.

    The table numbers each psi column's branches on its own (along y), so candidate 1 of one
    column may be candidate 2 of the next; the interpolation in psi needs one number per
    branch. Column by column, the candidates are matched to those of the (renamed) previous
    column by the permutation with the least total distance between matched wheel positions
    (:data:`_UNMATCHED_COST` for a candidate without a partner), summed over each stretch
    of y nodes where the column has the same branches (and, for a branch that starts there,
    over its whole life in the column). The column's own numbers already follow each branch
    along y, so a branch going on from one stretch into the next keeps its name; only
    branches that start there are named afresh. Where the branches' topology changes
    between two columns (a fold in one, a crossing in the other) no naming may fit both,
    and that psi cell then sees a branch end and another start.

    Parameters
    ----------
    s_wheel : ndarray of shape (ny, npsi, 2, K)
        Wheel contact positions. [m]
    valid : bool ndarray of shape (ny, npsi, 2, K)

    Returns
    -------
    ndarray of int, shape (ny, npsi, 2, K)
        The new number of each old candidate.
    """
    ny, npsi, _, k = valid.shape
    permutations = np.array(list(itertools.permutations(range(k))))  # (P, K): old q -> new p[q]
    renaming = np.broadcast_to(np.arange(k), valid.shape).copy()
    for column in range(1, npsi):
        for side in range(2):
            ref_s = _renamed(s_wheel[:, column - 1, side], renaming[:, column - 1, side])
            ref_valid = _renamed(valid[:, column - 1, side], renaming[:, column - 1, side])
            here_s, here_valid = s_wheel[:, column, side], valid[:, column, side]
            partner_s = ref_s[:, permutations]  # (ny, P, K): the previous column's value at p[q]
            partner_valid = ref_valid[:, permutations]
            distance = np.where(partner_valid, np.abs(partner_s - here_s[:, None, :]), _UNMATCHED_COST)
            cost = np.where(here_valid[:, None, :], distance, 0.0).sum(axis=-1)  # (ny, P)
            # The column's own numbers follow each branch along y: one renaming per stretch
            # of nodes with the same branches.
            starts = np.flatnonzero(np.r_[True, np.any(here_valid[1:] != here_valid[:-1], axis=-1)])
            previous = 0
            for start, stop in zip(starts, np.r_[starts[1:], ny], strict=True):
                going_on = here_valid[start] & (here_valid[start - 1] if start > 0 else False)
                # A branch starting here is named on its whole life in this column.
                window = stop
                for q in np.flatnonzero(here_valid[start] & ~going_on):
                    ended = np.flatnonzero(~here_valid[start:, q])
                    window = max(window, start + (ended[0] if ended.size else ny - start))
                total = cost[start:window].sum(axis=0)
                # A branch that goes on from the node before keeps its name.
                kept = np.all((permutations == permutations[previous]) | ~going_on, axis=-1)
                previous = int(np.argmin(np.where(kept, total, np.inf)))
                renaming[start:stop, column, side] = permutations[previous]
    return renaming


def _renamed_ends(ends: np.ndarray, valid: np.ndarray, renaming: np.ndarray) -> np.ndarray:
    """Branch ends (ny, npsi, 2, K, 3) under the new candidate numbers, as a C-contiguous array.

    An end stored at node i lies in the cell from node i to i + 1; its branch is a candidate
    at one of the two nodes and takes its new number there (the renaming may differ between
    nodes of a column where other branches start).
    """
    out = np.full(ends.shape, np.nan)
    for i, column, side, old in zip(*np.nonzero(np.isfinite(ends[..., 0])), strict=True):
        node = i if valid[i, column, side, old] else i + 1
        out[i, column, side, renaming[node, column, side, old]] = ends[i, column, side, old]
    return np.ascontiguousarray(out)


def _renamed(values: np.ndarray, renaming: np.ndarray) -> np.ndarray:
    """``values`` (..., K[, NF]) with old candidate ``q`` moved to slot ``renaming[..., q]``."""
    out = np.empty_like(values)
    index = renaming if values.ndim == renaming.ndim else renaming[..., None]
    np.put_along_axis(out, np.broadcast_to(index, values.shape), values, axis=renaming.ndim - 1)
    return out


def _renamed_jump_labels(labels, jump_y, y_grid, renaming, half):
    """Jump labels (npsi, 2, J) renamed at the node before (half 0) or after (half 1) each jump."""
    out = labels.copy()
    for column, side, record in zip(*np.nonzero(np.isfinite(jump_y) & (labels >= 0)), strict=True):
        node = np.searchsorted(y_grid, jump_y[column, side, record]) - 1 + half
        out[column, side, record] = renaming[node, column, side, int(labels[column, side, record])]
    return out
