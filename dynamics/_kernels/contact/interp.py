"""Jump-aware interpolation of a packed contact table (numba kernels).

Layout (built by :class:`dynamics.contact.table.ContactTable`, passed whole as a
:class:`PackedTable`): ``fields`` (ny, npsi, 2, K, NF) holds
the per-candidate table variables named in :data:`FIELDS`; ``valid`` (ny, npsi, 2, K) is 1.0
where a candidate (branch) exists; ``pose`` (ny, npsi, 3) holds roll and the two sides'
vertical displacements; ``jumps`` (npsi, 2, J, N_JUMP_COLUMNS) holds ``(y, label_before,
label_after)``, then the values of :data:`JUMP_VALUES` just before and just after the jump
(pairs, in that order), then which of the two branches end there (:data:`J_ENDS`);
``flags`` (ny, npsi) int, from :func:`node_flags`: which nodes have a contact
(:data:`SOLVED`), which y-cells hold a jump of either side (:data:`JUMP_LEFT` shifted by
the side), looked up once instead of searching the jump list at every query, which cells
have one touching branch everywhere inside (:data:`SOLE_SHIFT`) and which hold a branch's
end (:data:`ENDS_LEFT`); ``ends`` (ny, npsi, 2, K, 3): at node i, where a branch valid at
only one of nodes i and i + 1 begins or ends between them, and its gap and sharing weight
there (:data:`END_FIELDS`; NaN elsewhere); ``touching_fields`` (ny, npsi, 2, NF), from
:func:`node_touching`: each node's touching candidate's fields, which :func:`lookup_active`
reads in sole cells.

Rules (DESIGN.md section 6): each branch is interpolated bilinearly in (y, psi) from its own
valid nodes only (weights renormalised over them), and a branch that begins or ends inside
a y-cell exists only on its side of where the table records that (``ends``,
:func:`_branch_with_ends`); the touching branch is the one with the
lowest interpolated gap, except in a y-cell that contains a jump of that side, where it is
the branch before the jump for y below the jump position (interpolated in psi between the
two columns) and the branch after it above, so the switch falls where the table says. In
such a cell the jump acts as a node: the touching branch is interpolated between its node on
the query's side and its recorded values at the jump (for :data:`JUMP_FIELDS`; the other
fields are held) — the only values it has beyond a fold, where it ends — and so are the
pose values (roll, heights). The table records which branches end at each jump: the one
that ends at a fold is interpolated in ``sqrt(|y_jump - y|)``; the other branch, wherever it
has a node on the query's side, is interpolated towards its own recorded values too, so that
both gaps close to 0 at the jump and anything shared between them (the normal load) has no
step. A jump is
matched with the same jump of the neighbouring psi column (same branches, within two
y-cells) and its position and values are interpolated in psi. Queries outside the grid or
NaN return a status; nothing is clamped.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from contact_tables._kernels.flags import JUMP_AFTER_ENDS, JUMP_BEFORE_ENDS

from .._jit import jit, jit_borrowing, jit_borrowing_inline

#: Per-candidate fields, in the order of the last axis of ``fields``.
FIELDS = (
    "gap",
    "normal_gap",
    "contact_x",
    "contact_y",
    "contact_z",
    "s_wheel",
    "s_rail",
    "rolling_radius",
    "contact_angle",
    "wheel_curvature",
    "rail_curvature",
    "semi_axis_a",
    "semi_axis_b",
    "hertz_stiffness",
    "kalker_c11",
    "kalker_c22",
    "kalker_c23",
    "kalker_c33",
    "sharing_weight",
)
F_GAP = FIELDS.index("gap")
F_WEIGHT = FIELDS.index("sharing_weight")
N_FIELDS = len(FIELDS)
#: The table variables of a branch's end inside a y-cell, in the order of the last axis of
#: ``ends`` (ny, npsi, 2, K, 3): where it begins or ends, its gap and sharing weight there.
END_FIELDS = ("branch_end_y", "branch_end_gap", "branch_end_sharing_weight")
E_Y, E_GAP, E_WEIGHT = range(len(END_FIELDS))
POSE_FIELDS = ("roll_angle", "vertical_displacement_left", "vertical_displacement_right")
#: Fields whose values at a jump the table records (the gap is 0 there).
JUMP_FIELDS = ("s_wheel", "s_rail", "contact_angle", "rolling_radius")
_JUMP_INDEX = tuple(FIELDS.index(name) for name in JUMP_FIELDS)
#: Everything a jump record holds before/after the jump: the fields, then the pose (roll and
#: this side's vertical displacement).
JUMP_VALUES = (*JUMP_FIELDS, "roll_angle", "vertical_displacement")
#: Columns of a jump record: its y [m], the labels of the branches touching before and after
#: it, from ``J_VALUES`` on the :data:`JUMP_VALUES` (value ``n`` before the jump at ``J_VALUES
#: + 2 n``, after it at ``J_VALUES + 2 n + 1``), and last which touching branches end at the
#: jump (the table's ``jump_branch_ends`` bits, ``contact_tables._kernels.flags.JUMP_*_ENDS``;
#: 0: a crossing).
J_Y, J_LABEL_BEFORE, J_LABEL_AFTER, J_VALUES = range(4)
J_ENDS = J_VALUES + 2 * len(JUMP_VALUES)
N_JUMP_COLUMNS = J_ENDS + 1
_J_ROLL = len(JUMP_FIELDS)
_J_HEIGHT = len(JUMP_FIELDS) + 1
N_POSE = len(POSE_FIELDS)

#: Bits of ``flags[i, j]``: node (i, j) has a contact on either side; the y-cell from node
#: i to i + 1 holds a jump of the left side (``JUMP_LEFT << 1``: the right side) in psi
#: column j or j + 1.
SOLVED = 1
JUMP_LEFT = 2
#: The ``SOLE_BITS`` bits of ``flags[i, j]`` from bit ``SOLE_SHIFT + SOLE_BITS * side`` up
#: hold 1 + the branch that touches everywhere in the cell from node (i, j) to
#: (i + 1, j + 1) on that side (0: none such, or the cell holds a jump of the side):
#: :func:`lookup_active` takes that branch without comparing the candidates' gaps
#: (:func:`_sole_branch`).
SOLE_SHIFT = 3
SOLE_BITS = 8
#: How much larger than the touching branch's gap any other branch's must stay at a cell's
#: corners for the cell to have a sole touching branch: far above rounding. [m]
SOLE_MARGIN = 1e-9
#: Bit of ``flags[i, j]`` (``<< side`` for the right side): the table records where a branch
#: of the side begins or ends inside the cell from node (i, j) to (i + 1, j + 1) (``ends``),
#: so that only such cells read ``ends``.
ENDS_LEFT = 1 << (SOLE_SHIFT + 2 * SOLE_BITS)
_SOLE_MASK = (1 << SOLE_BITS) - 1


@jit_borrowing_inline
def node_solved(node_flags):
    """1 if the node of ``flags`` value ``node_flags`` has a contact on either side, else 0."""
    return node_flags & SOLVED


@jit_borrowing_inline
def cell_holds_jump(cell_flags, side):
    """Whether the y-cell of ``flags`` value ``cell_flags`` holds a jump of ``side`` (either psi column)."""
    return (cell_flags & (JUMP_LEFT << side)) != 0


@jit_borrowing_inline
def cell_holds_branch_end(cell_flags, side):
    """Whether the table records a branch of ``side`` beginning or ending inside the cell."""
    return (cell_flags & (ENDS_LEFT << side)) != 0


@jit_borrowing_inline
def cell_sole_branch(cell_flags, side):
    """The branch of ``side`` that touches everywhere in the cell (-1: none such)."""
    return ((cell_flags >> (SOLE_SHIFT + SOLE_BITS * side)) & _SOLE_MASK) - 1


@jit_borrowing_inline
def sole_branch_bits(branch, side):
    """The ``flags`` bits that say ``branch`` (-1: none) of ``side`` touches everywhere in the cell."""
    return (branch + 1) << (SOLE_SHIFT + SOLE_BITS * side)


OK = 0
Y_BELOW = 1
Y_ABOVE = 2
PSI_BELOW = 3
PSI_ABOVE = 4
NOT_FINITE = 5
NO_BRANCH = 6


class PackedTable(NamedTuple):
    """A contact table packed for the lookups (``dynamics.ContactTable.packed``): its arrays, SI units."""

    y_grid: np.ndarray  # (ny,) lateral displacements [m]
    psi_grid: np.ndarray  # (npsi,) yaw angles [rad]
    fields: np.ndarray  # (ny, npsi, 2, K, NF) every candidate's FIELDS per node and side
    valid: np.ndarray  # (ny, npsi, 2, K) 1.0 where a candidate exists
    pose: np.ndarray  # (ny, npsi, N_POSE) POSE_FIELDS
    touching_fields: np.ndarray  # (ny, npsi, 2, NF) each side's touching candidate (node_touching)
    jumps: np.ndarray  # (npsi, 2, J, N_JUMP_COLUMNS) jump records per psi column and side
    njumps: np.ndarray  # (npsi, 2) int64, the records in use
    flags: np.ndarray  # (ny, npsi) int64 node and cell flags (node_flags)
    ends: np.ndarray  # (ny, npsi, 2, K, 3) END_FIELDS: where a branch begins or ends inside a y-cell


class Cell(NamedTuple):
    """A pose's table cell: corner rows ``i, i1`` and columns ``j, j1``, and the fractions ``u, v`` across it."""

    i: int
    i1: int
    u: float
    j: int
    j1: int
    v: float


@jit_borrowing_inline
def locate(grid, value):
    """Cell index ``i`` and fraction ``f`` with ``grid[i] <= value <= grid[i + 1]``; status.

    ``i`` is the last node at or below ``value`` (the last cell for the grid's end). On a
    uniform grid (the tables' usual one) the first guess is that cell; else a bisection finds it.
    """
    n = grid.size
    if not math.isfinite(value):
        return 0, 0.0, NOT_FINITE
    if n == 1:
        return 0, 0.0, OK if value == grid[0] else (1 if value < grid[0] else 2)
    if value < grid[0]:
        return 0, 0.0, 1
    if value > grid[n - 1]:
        return 0, 0.0, 2
    lo = min(int((value - grid[0]) / (grid[n - 1] - grid[0]) * (n - 1)), n - 2)
    if not (grid[lo] <= value and (value < grid[lo + 1] or lo == n - 2)):
        lo = cell_by_bisection(grid, value)
    return lo, (value - grid[lo]) / (grid[lo + 1] - grid[lo]), OK


@jit_borrowing_inline
def cell_by_bisection(grid, value):
    """The last node ``i < grid.size - 1`` with ``grid[i] <= value`` (0 below the grid), by bisection."""
    lo, hi = 0, grid.size - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if grid[mid] <= value:
            lo = mid
        else:
            hi = mid
    return lo


@jit_borrowing_inline
def _cell(y_grid, psi_grid, y, psi):
    """The (y, psi) cell of a query: ``(i, i1, u, j, j1, v, status)``, corners and fractions.

    ``i1 = i`` (``j1 = j``) on a grid of one node. The status names the first coordinate out
    of range (``Y_BELOW`` ... ``PSI_ABOVE``) or ``NOT_FINITE``.
    """
    i, u, status = locate(y_grid, y)
    if status != OK:
        return 0, 0, 0.0, 0, 0, 0.0, status if status == NOT_FINITE else (Y_BELOW if status == 1 else Y_ABOVE)
    j, v, status = locate(psi_grid, psi)
    if status != OK:
        return 0, 0, 0.0, 0, 0, 0.0, status if status == NOT_FINITE else (PSI_BELOW if status == 1 else PSI_ABOVE)
    return i, min(i + 1, y_grid.size - 1), u, j, min(j + 1, psi_grid.size - 1), v, OK


@jit_borrowing_inline
def _bilinear_weights(u, v):
    """Weights of the corners (i, j), (i1, j), (i, j1), (i1, j1) at fractions ``u, v`` of a cell."""
    return (1.0 - u) * (1.0 - v), u * (1.0 - v), (1.0 - u) * v, u * v


@jit_borrowing_inline
def _cell_weights(y_grid, psi_grid, y, psi):
    """The cell of ``(y, psi)`` (:func:`_cell`) with its four bilinear corner weights."""
    i, i1, u, j, j1, v, status = _cell(y_grid, psi_grid, y, psi)
    w00, w10, w01, w11 = _bilinear_weights(u, v)
    return i, i1, u, j, j1, v, w00, w10, w01, w11, status


@jit_borrowing
def _column_jump(jumps, njumps, column, side, y_lo, y_hi):
    """The first jump of ``side`` in ``column`` with ``y_lo < y < y_hi``: (record, before, after)."""
    for k in range(njumps[column, side]):
        y = jumps[column, side, k, J_Y]
        if y_lo < y < y_hi:
            return k, int(jumps[column, side, k, J_LABEL_BEFORE]), int(jumps[column, side, k, J_LABEL_AFTER])
    return -1, -1, -1


@jit_borrowing
def _matching_jump(jumps, njumps, column, side, before, after, y_near, reach):
    """The record of ``column``'s jump between the same branches within ``reach`` of ``y_near`` (-1: none)."""
    best, best_k = reach, -1
    for k in range(njumps[column, side]):
        if (
            int(jumps[column, side, k, J_LABEL_BEFORE]) == before
            and int(jumps[column, side, k, J_LABEL_AFTER]) == after
        ):
            d = abs(jumps[column, side, k, J_Y] - y_near)
            if d <= best:
                best, best_k = d, k
    return best_k


@jit_borrowing
def _cell_has_jump(y_grid, jumps, njumps, i, j, side, ncolumns):
    """Whether a jump of ``side`` lies inside y-cell ``i`` in psi column ``j`` or ``j + 1``.

    :func:`node_flags` keeps the answer per cell, the quick test before :func:`_cell_jump`.
    """
    for column in range(j, min(j + 2, ncolumns)):
        record, _, _ = _column_jump(jumps, njumps, column, side, y_grid[i], y_grid[i + 1])
        if record >= 0:
            return True
    return False


@jit_borrowing
def _cell_jump(y_grid, jumps, njumps, i, j, v, side, ncolumns, at_jump):
    """The jump of ``side`` inside y-cell ``i`` (either psi column), interpolated in psi.

    Returns ``(y_jump, before, after, fold_before, fold_after)`` (before = -1 if none): the
    last two are the psi-weighted shares of the two columns in which the branch before
    (after) ends at the jump; and writes the jump record's
    :data:`JUMP_VALUES`, interpolated in psi like its position, into ``at_jump``
    (2, len(JUMP_VALUES)): row 0 just before, row 1 just after the jump. The same jump of the
    other column is looked for within two y-cells; if there is none, this column's jump is
    used as it is.
    """
    reach = 2.0 * (y_grid[i + 1] - y_grid[i])
    for column, other, weight in ((j, j + 1, v), (j + 1, j, 1.0 - v)):
        if column >= ncolumns:
            continue
        k, before, after = _column_jump(jumps, njumps, column, side, y_grid[i], y_grid[i + 1])
        if k < 0:
            continue
        k_other = -1
        if other < ncolumns:
            k_other = _matching_jump(jumps, njumps, other, side, before, after, jumps[column, side, k, J_Y], reach)
        w_own = 1.0 if k_other < 0 else 1.0 - weight
        y_jump = w_own * jumps[column, side, k, J_Y]
        for n in range(len(JUMP_VALUES)):
            for half in range(2):
                at_jump[half, n] = w_own * jumps[column, side, k, J_VALUES + 2 * n + half]
        fold_before, fold_after = _end_shares(jumps[column, side, k, J_ENDS], w_own)
        if k_other >= 0:
            y_jump += weight * jumps[other, side, k_other, J_Y]
            for n in range(len(JUMP_VALUES)):
                for half in range(2):
                    at_jump[half, n] += weight * jumps[other, side, k_other, J_VALUES + 2 * n + half]
            shares = _end_shares(jumps[other, side, k_other, J_ENDS], weight)
            fold_before, fold_after = fold_before + shares[0], fold_after + shares[1]
        return y_jump, before, after, fold_before, fold_after
    return np.nan, -1, -1, 0.0, 0.0


@jit_borrowing
def _end_shares(ends, weight):
    """``weight`` given to (the branch before ends, the branch after ends) by a record's end bits."""
    bits = int(ends)
    return (weight if bits & JUMP_BEFORE_ENDS else 0.0), (weight if bits & JUMP_AFTER_ENDS else 0.0)


@jit_borrowing
def _toward_jump(table, cell, side, label, row, y_row, y, y_jump, at_jump, half, fold_share, out):
    """A branch in a jump cell: from its node row ``row`` towards its recorded values at the jump.

    ``out`` holds the branch's bilinear values over the cell on entry. The :data:`JUMP_FIELDS`
    and the gap are replaced by interpolation between the node values (interpolated in psi)
    and the recorded values at the jump (gap 0 there): linear in y, except for a branch that
    ends at the jump (a fold: its minimum vanishes there and the contact moves like
    ``sqrt(|y_jump - y|)``), which is interpolated in that square root; ``fold_share`` (0 to 1,
    interpolated in psi) blends the two. The other fields keep their bilinear values, which
    are continuous through the jump. Returns False if the branch has no node on the query's
    side.
    """
    fields, valid, j, j1, v = table.fields, table.valid, cell.j, cell.j1, cell.v
    total = 0.0
    gap = 0.0
    for b, w in ((j, 1.0 - v), (j1, v)):
        if w > 0.0 and valid[row, b, side, label] > 0.0:
            total += w
    if total == 0.0:
        return False
    remaining = (y_jump - y) / (y_jump - y_row) if y_jump != y_row else 0.0  # 1 at the node, 0 at the jump
    remaining = min(max(remaining, 0.0), 1.0)
    node_weight = fold_share * math.sqrt(remaining) + (1.0 - fold_share) * remaining
    for n in range(len(JUMP_FIELDS) + 1):
        index = _JUMP_INDEX[n] if n < len(JUMP_FIELDS) else F_GAP
        node = 0.0
        for b, w in ((j, 1.0 - v), (j1, v)):
            if w > 0.0 and valid[row, b, side, label] > 0.0:
                node += w * fields[row, b, side, label, index]
        node /= total
        if n < len(JUMP_FIELDS):
            out[index] = node_weight * node + (1.0 - node_weight) * at_jump[half, n]
        else:
            gap = node * remaining  # the gap closes to 0 at the jump
    out[F_GAP] = gap
    return True


@jit_borrowing
def _copy(source, target):
    """``target[:] = source`` (1-D, same size) without reference counting."""
    for n in range(source.size):
        target[n] = source[n]


@jit_borrowing
def _has_contact(valid, i, j):
    """1.0 if the pose at node (i, j) has a candidate on either side (it was solved), else 0.0."""
    for side in range(2):
        for k in range(valid.shape[3]):
            if valid[i, j, side, k] > 0.0:
                return 1.0
    return 0.0


@jit_borrowing_inline
def _corner_weights(valid, i, i1, j, j1, side, k, w00, w10, w01, w11):
    """Bilinear weights of branch ``k`` over its own valid corners, normalised, and their sum before.

    The weights are divided by the sum once here, so that blending a field takes no division
    (18 fields a candidate); all four are 0 where the branch has no valid corner.
    """
    a = w00 * valid[i, j, side, k]
    b = w10 * valid[i1, j, side, k]
    c = w01 * valid[i, j1, side, k]
    d = w11 * valid[i1, j1, side, k]
    total = a + b + c + d
    if total > 0.0:
        return a / total, b / total, c / total, d / total, total
    return 0.0, 0.0, 0.0, 0.0, total


@jit_borrowing_inline
def _blend(fields, i, i1, j, j1, side, k, n, a, b, c, d):
    """Field ``n`` of branch ``k`` from the corners with normalised weights ``a, b, c, d``."""
    value = a * fields[i, j, side, k, n] + b * fields[i1, j, side, k, n]
    return value + c * fields[i, j1, side, k, n] + d * fields[i1, j1, side, k, n]


@jit_borrowing_inline
def _blend_records(f00, f10, f01, f11, a, b, c, d, out):
    """``out = a f00 + b f10 + c f01 + d f11``: four corners' records (NF,) with their weights.

    The loop runs to ``out.size``, not to the constant :data:`N_FIELDS`: LLVM then
    vectorises it (with a constant count it unrolls it into scalar code). Measured with
    ``tools/bench_online.py``: 12.0 against 11.3 million touching-candidate lookups per
    second; in :func:`lookup`, which blends every candidate, the scalar loop of
    :func:`_blend` was faster (5.5 against 5.1 million).
    """
    for n in range(out.size):
        out[n] = a * f00[n] + b * f10[n] + c * f01[n] + d * f11[n]


@jit_borrowing_inline
def lookup(table, y, psi, out_fields, out_valid, out_active, out_pose, work):
    """Interpolate a :class:`PackedTable` at pose ``(y, psi)``.

    Writes ``out_fields`` (2, K, NF), ``out_valid`` (2, K), ``out_active`` (2,) and
    ``out_pose`` (3,); ``work`` (3, NF) is scratch space. Returns a status (``OK``,
    ``Y_BELOW`` ... ``NO_BRANCH``).

    ``out_valid`` is 0 for an absent candidate and otherwise its share: 1 where it is valid
    at all four corners of the cell (and for the branch a jump record completes); less for a
    branch that begins or ends inside the cell, from 0 where it does (:func:`_branch_with_ends`;
    without a recorded end, the cell's bilinear weight on its valid corners). The load sharing
    fades a candidate in by that share, so that forces stay continuous where a non-touching
    branch appears.
    """
    i, i1, u, j, j1, v, status = _cell(table.y_grid, table.psi_grid, y, psi)
    if status != OK:
        return status
    return _lookup_in_cell(table, y, Cell(i, i1, u, j, j1, v), out_fields, out_valid, out_active, out_pose, work)


@jit_borrowing
def lookup_with_slopes(table, y, psi, out_fields, out_valid, out_active, out_pose, work):
    """:func:`lookup`, and the pose values' slopes by y and psi (:func:`_slopes_in_cell`).

    ``out_pose`` (3 N_POSE,): the pose values, then their slopes by y, then by psi.
    """
    i, i1, u, j, j1, v, status = _cell(table.y_grid, table.psi_grid, y, psi)
    if status != OK:
        return status
    cell = Cell(i, i1, u, j, j1, v)
    status = _lookup_in_cell(table, y, cell, out_fields, out_valid, out_active, out_pose[:N_POSE], work)
    if status == OK:
        _slopes_in_cell(table, cell, out_pose)
    return status


@jit_borrowing_inline
def _lookup_in_cell(table, y, cell, out_fields, out_valid, out_active, out_pose, work):
    """:func:`lookup` in the :class:`Cell` ``cell`` of :func:`_cell`."""
    y_grid, flags, pose = table.y_grid, table.flags, table.pose
    i, i1, u, j, j1, v = cell
    weights = _bilinear_weights(u, v)
    w00, w10, w01, w11 = weights
    result = OK
    jump_side, jump_y, jump_roll, jump_height = -1, np.nan, np.nan, np.nan
    for side in range(2):
        best, at_jump, y_jump, roll_at_jump, height_at_jump = _side_in_cell(
            table, cell, weights, y, side, out_fields[side], out_valid[side], work
        )
        if at_jump and jump_side < 0:  # the pose follows the first jump of the cell
            jump_side, jump_y, jump_roll, jump_height = side, y_jump, roll_at_jump, height_at_jump
        out_active[side] = best
        if best < 0:
            result = NO_BRANCH
    # Pose values: bilinear over the nodes that have a contact (a failed pose has none); in a
    # jump cell, from the nodes on the query's side towards the jump.
    a = w00 * node_solved(flags[i, j])
    b = w10 * node_solved(flags[i1, j])
    c = w01 * node_solved(flags[i, j1])
    d = w11 * node_solved(flags[i1, j1])
    total = a + b + c + d
    if total == 0.0:
        result = NO_BRANCH
        total = 1.0
    for n in range(N_POSE):
        out_pose[n] = (a * pose[i, j, n] + b * pose[i1, j, n] + c * pose[i, j1, n] + d * pose[i1, j1, n]) / total
    if jump_side >= 0:
        row = i if y < jump_y else i1
        y_row = y_grid[row]
        f = (y - y_row) / (jump_y - y_row) if jump_y != y_row else 1.0
        shared = pose[row, j, 1] == pose[row, j, 2]  # roll solved: both sides at one height
        for n, target in ((0, jump_roll), (1 + jump_side, jump_height)):
            at_row = (1.0 - v) * pose[row, j, n] + v * pose[row, j1, n]
            out_pose[n] = (1.0 - f) * at_row + f * target
        if shared:
            out_pose[2 - jump_side] = out_pose[1 + jump_side]
    return result


@jit_borrowing_inline
def _side_in_cell(table, cell, weights, y, side, out_fields, out_valid, work):
    """One side of :func:`lookup` in a cell: every candidate into ``out_fields`` (K, NF) and ``out_valid`` (K,).

    ``weights``: the four corners' bilinear weights (:func:`_bilinear_weights`).

    Returns ``(branch, at_jump, y_jump, roll, height)``: the touching branch (-1: none), and
    whether the cell holds a jump of this side, with :func:`_jump_in_cell`'s position and pose
    values there. A branch missing at some corners whose end the table records in the cell
    takes :func:`_branch_with_ends`.
    """
    fields, valid, ends = table.fields, table.valid, table.ends
    i, i1, _, j, j1, _ = cell
    w00, w10, w01, w11 = weights
    cell_flags = table.flags[i, j]
    best, best_gap = -1, 1e300
    everywhere = w00 + w10 + w01 + w11
    has_ends = cell_holds_branch_end(cell_flags, side)
    for k in range(valid.shape[3]):
        a, b, c, d, total = _corner_weights(valid, i, i1, j, j1, side, k, w00, w10, w01, w11)
        if has_ends and 0.0 < total < everywhere and _ends_in_cell(ends, i, j, j1, side, k):
            total = _branch_with_ends(table, cell, y, side, k, out_fields[k])
            out_valid[k] = total
        elif total > 0.0:
            out_valid[k] = total
            for n in range(N_FIELDS):
                out_fields[k, n] = _blend(fields, i, i1, j, j1, side, k, n, a, b, c, d)
        if total > 0.0:
            if out_fields[k, F_GAP] < best_gap:
                best, best_gap = k, out_fields[k, F_GAP]
        else:
            out_valid[k] = 0.0
            for n in range(N_FIELDS):
                out_fields[k, n] = 0.0
    if i1 > i and cell_holds_jump(cell_flags, side):
        chosen, y_jump, roll_at_jump, height_at_jump = _jump_in_cell(table, cell, y, side, out_fields, out_valid, work)
        if chosen >= 0:
            if out_valid[chosen] > 0.0:
                best = chosen
            return best, True, y_jump, roll_at_jump, height_at_jump
    return best, False, np.nan, np.nan, np.nan


@jit_borrowing_inline
def _ends_in_cell(ends, i, j, j1, side, k):
    """Whether the table records where branch ``k`` begins or ends in y-cell ``i``, in psi column ``j`` or ``j1``."""
    return math.isfinite(ends[i, j, side, k, E_Y]) or math.isfinite(ends[i, j1, side, k, E_Y])


@jit_borrowing
def _branch_with_ends(table, cell, y, side, k, out):
    """A branch that begins or ends inside y-cell ``i``, where the table records it: ``out`` (NF,); its share.

    Each psi column (weight ``1 - v`` for ``j``, ``v`` for ``j1``) contributes its y
    interpolation: between its two nodes where the branch is at both; where it is at one
    only and the column records its end ``y_end`` (``ends``: :data:`END_FIELDS`), the node's
    values on that node's side of ``y_end``, with the gap and the sharing weight interpolated
    linearly from the node to their values at ``y_end``, and a weight falling linearly from
    the column's at the node to 0 at ``y_end``; nothing beyond. So a branch born inside the
    cell carries no load before it exists and fades in from there (its sharing weight, about 0
    where a candidate appears, mostly does that already); without a recorded end, the node's
    bilinear weight alone (the fade over the whole cell). Returns the columns' total weight:
    the branch's share (:func:`lookup`'s ``out_valid``, which the load sharing smooths); 0
    where it is nowhere.
    """
    fields, valid, ends, y_grid = table.fields, table.valid, table.ends, table.y_grid
    i, i1, u, j, j1, v = cell
    weights = (1.0 - v, v) if j1 > j else (1.0, 0.0)
    total = gap = weight = 0.0
    for n in range(N_FIELDS):
        out[n] = 0.0
    for column in range(2):
        b, w_column = (j, weights[0]) if column == 0 else (j1, weights[1])
        if w_column == 0.0:
            continue
        here, there = valid[i, b, side, k] > 0.0, valid[i1, b, side, k] > 0.0
        for row, w_row, present in ((i, 1.0 - u, here), (i1, u, there)):
            if not present:
                continue
            w, to_end = w_column * w_row, 0.0
            y_end = ends[i, b, side, k, E_Y]
            if here != there and math.isfinite(y_end):
                y_row = y_grid[row]
                if (row == i and y > y_end) or (row == i1 and y < y_end):
                    continue  # beyond the branch's end
                to_end = (y - y_row) / (y_end - y_row) if y_end != y_row else 1.0
                w = w_column * (1.0 - to_end)
            total += w
            for n in range(N_FIELDS):
                out[n] += w * fields[row, b, side, k, n]
            row_gap, row_weight = fields[row, b, side, k, F_GAP], fields[row, b, side, k, F_WEIGHT]
            if to_end > 0.0:
                row_gap += to_end * (ends[i, b, side, k, E_GAP] - row_gap)
                row_weight += to_end * (ends[i, b, side, k, E_WEIGHT] - row_weight)
            gap += w * row_gap
            weight += w * row_weight
    if total > 0.0:
        for n in range(N_FIELDS):
            out[n] /= total
        out[F_GAP], out[F_WEIGHT] = gap / total, weight / total
    return total


@jit_borrowing
def _jump_in_cell(table, cell, y, side, out_fields, out_valid, work):
    """:func:`lookup` for one side in a y-cell flagged to hold a jump: the branches that meet there.

    ``out_fields`` (K, NF) and ``out_valid`` (K,) hold the side's bilinear values on entry;
    the two branches of the jump are interpolated towards their values at it
    (:func:`_toward_jump`). Returns ``(branch, y_jump, roll, height)``: the branch on the
    query's side of the jump (-1: no jump in the cell after all), the jump's position [m]
    and the roll [rad] and this side's vertical displacement [m] just on the query's side
    of it. Not inlined: few lookups need it (as :func:`_touching_in_cell`).
    """
    y_grid, i, i1 = table.y_grid, cell.i, cell.i1
    at_jump = work[:2]
    scratch = work[2]
    y_jump, before, after, fold_before, fold_after = _cell_jump(
        y_grid, table.jumps, table.njumps, i, cell.j, cell.v, side, table.psi_grid.size, at_jump
    )
    if before < 0:
        return -1, np.nan, np.nan, np.nan
    below = y < y_jump
    half = 0 if below else 1
    chosen = before if below else after
    fold = fold_before if below else fold_after
    row, y_row = (i, y_grid[i]) if below else (i1, y_grid[i1])
    _copy(out_fields[chosen], scratch)
    if _toward_jump(table, cell, side, chosen, row, y_row, y, y_jump, at_jump, half, fold, scratch):
        _copy(scratch, out_fields[chosen])
        out_valid[chosen] = 1.0
    # The other branch touches too at the jump: where it has a node on the query's side it
    # also goes from there to its recorded values, so both are continuous through the jump.
    # Where it has none (it ends, or starts, between the jump and that node) it keeps its
    # values at the jump and fades out towards the node: its weight share (out_valid) goes
    # from 1 at the jump to 0 at the node.
    other = after if below else before
    _copy(out_fields[other], scratch)
    if _toward_jump(table, cell, side, other, row, y_row, y, y_jump, at_jump, 1 - half, 0.0, scratch):
        _copy(scratch, out_fields[other])
        out_valid[other] = 1.0
    elif out_valid[other] > 0.0:
        for n in range(len(JUMP_FIELDS)):
            out_fields[other, _JUMP_INDEX[n]] = at_jump[1 - half, n]
        out_fields[other, F_GAP] = 0.0
        out_valid[other] = (y_row - y) / (y_row - y_jump) if y_row != y_jump else 0.0
    return chosen, y_jump, at_jump[half, _J_ROLL], at_jump[half, _J_HEIGHT]


@jit_borrowing
def _slopes_in_cell(table, cell, out):
    """Derivatives of the pose values by y and psi in the :class:`Cell` ``cell``: ``out[N_POSE:]``.

    ``out`` (3 N_POSE,) as :func:`lookup_with_slopes`' ``out_pose``, its first ``N_POSE`` left
    alone: then d/dy [rad m-1, 1], then d/dpsi [1, m rad-1]; from the bilinear corners of the
    cell over the nodes that have a contact (0 if a pair of them lacks one). In a cell
    holding a jump the pose itself is interpolated towards the jump (:func:`lookup`); these
    slopes stay the cell's bilinear ones there.
    """
    y_grid, psi_grid, flags, pose = table.y_grid, table.psi_grid, table.flags, table.pose
    i, i1, u, j, j1, v = cell
    by_y, by_psi = N_POSE, 2 * N_POSE
    for n in range(N_POSE):
        out[by_y + n] = out[by_psi + n] = 0.0
    if i1 > i:
        for b, w in ((j, 1.0 - v), (j1, v)):
            if node_solved(flags[i, b]) and node_solved(flags[i1, b]):
                for n in range(N_POSE):
                    out[by_y + n] += w * (pose[i1, b, n] - pose[i, b, n]) / (y_grid[i1] - y_grid[i])
    if j1 > j:
        for a, w in ((i, 1.0 - u), (i1, u)):
            if node_solved(flags[a, j]) and node_solved(flags[a, j1]):
                for n in range(N_POSE):
                    out[by_psi + n] += w * (pose[a, j1, n] - pose[a, j, n]) / (psi_grid[j1] - psi_grid[j])


@jit_borrowing_inline
def lookup_active(table, y, psi, out_fields, out_active, work):
    """Interpolate only the touching candidate's fields of both sides (``out_fields`` (2, NF)).

    The values and the branch are :func:`lookup`'s touching candidate's. In a cell with a
    sole touching branch (:data:`SOLE_SHIFT`: 98 % of the default table's cells) that
    branch is the touching candidate at each corner, and its values are read from
    ``touching_fields`` (:func:`node_touching`): 1/K of the memory of ``fields``, both
    sides' records side by side. Other cells take :func:`_touching_in_cell`. ``work``
    (4 + K, NF) is scratch space.
    """
    i, i1, u, j, j1, v, w00, w10, w01, w11, status = _cell_weights(table.y_grid, table.psi_grid, y, psi)
    if status != OK:
        return status
    touching_fields = table.touching_fields
    result = OK
    cell_flags = table.flags[i, j]
    total = w00 + w10 + w01 + w11  # the weights of a branch valid at all four corners, as _corner_weights
    n00, n10, n01, n11 = w00 / total, w10 / total, w01 / total, w11 / total
    for side in range(2):
        sole = cell_sole_branch(cell_flags, side)
        if sole >= 0:
            _blend_records(
                touching_fields[i, j, side], touching_fields[i1, j, side], touching_fields[i, j1, side],
                touching_fields[i1, j1, side], n00, n10, n01, n11, out_fields[side],
            )  # fmt: skip
            out_active[side] = sole
        else:
            out_active[side] = _touching_in_cell(
                table, Cell(i, i1, u, j, j1, v), (w00, w10, w01, w11), y, side, out_fields[side], work
            )
            if out_active[side] < 0:
                result = NO_BRANCH
    return result


@jit_borrowing
def _touching_in_cell(table, cell, weights, y, side, out, work):
    """:func:`lookup_active` for one side in a cell without a sole touching branch: the branch (-1: none).

    Interpolates every candidate of the side as :func:`lookup` does (:func:`_side_in_cell`,
    into ``work[3:]``) and writes the touching one's fields into ``out`` (NF,). Not inlined:
    the few cells that need it would otherwise make every lookup slower (measured on random
    queries in cells with a sole branch, as ``tools/bench_online.py`` makes them: 10.2
    million lookups per second with this inlined, 14.1 without).
    """
    k_max = table.valid.shape[3]
    side_fields, side_valid = work[3 : 3 + k_max], work[3 + k_max]
    best, _, _, _, _ = _side_in_cell(table, cell, weights, y, side, side_fields, side_valid[:k_max], work)
    if best >= 0:
        _copy(side_fields[best], out)
    return best


@jit_borrowing
def _sole_branch(fields, valid, ends, i, i1, j, j1, side):
    """The branch of ``side`` with the lowest interpolated gap everywhere in a cell, or -1.

    The cell has corners (i, j), (i1, j), (i, j1), (i1, j1). Such a branch is valid at all
    four, and every other branch's gap exceeds its gap by more than :data:`SOLE_MARGIN`
    everywhere inside: for a branch also valid at all four, because its gap does so at each
    corner (both are interpolated with the same weights); for one valid at some corners,
    because its least gap at them, and where it begins or ends in the cell, does so over this
    branch's largest (an interpolant stays between its nodes' values and those at its ends).
    """
    k_max = valid.shape[3]
    corners = ((i, j), (i1, j), (i, j1), (i1, j1))
    for k in range(k_max):
        complete, highest = True, -np.inf
        for a, b in corners:
            complete = complete and valid[a, b, side, k] > 0.0
            highest = max(highest, fields[a, b, side, k, F_GAP])
        if not complete:
            continue
        sole = True
        for other in range(k_max):
            if other == k:
                continue
            count, lowest, closest = 0, np.inf, np.inf
            for a, b in corners:
                if valid[a, b, side, other] > 0.0:
                    count += 1
                    lowest = min(lowest, fields[a, b, side, other, F_GAP])
                    closest = min(closest, fields[a, b, side, other, F_GAP] - fields[a, b, side, k, F_GAP])
                if a == i and i1 > i and math.isfinite(ends[i, b, side, other, E_Y]):
                    lowest = min(lowest, ends[i, b, side, other, E_GAP])
            if count == 4 and closest <= SOLE_MARGIN or 0 < count < 4 and lowest <= highest + SOLE_MARGIN:
                sole = False
        if sole:
            return k
    return -1


@jit
def node_flags(y_grid, fields, valid, jumps, njumps, ends):
    """``flags`` (ny, npsi) of a packed table (the ``SOLVED``, ``JUMP_LEFT``, ``SOLE_SHIFT``, ``ENDS_LEFT`` bits).

    Read them with :func:`node_solved`, :func:`cell_holds_jump`, :func:`cell_holds_branch_end`
    and :func:`cell_sole_branch`.
    """
    ny, npsi = valid.shape[0], valid.shape[1]
    if valid.shape[3] >= _SOLE_MASK:
        raise ValueError("too many candidate slots per side for the flags' SOLE bits")
    flags = np.zeros((ny, npsi), dtype=np.int64)
    for i in range(ny):
        for j in range(npsi):
            flags[i, j] = SOLVED if _has_contact(valid, i, j) else 0
            for side in range(2):
                for k in range(valid.shape[3]):
                    if i < ny - 1 and _ends_in_cell(ends, i, j, min(j + 1, npsi - 1), side, k):
                        flags[i, j] |= ENDS_LEFT << side
                if i < ny - 1 and _cell_has_jump(y_grid, jumps, njumps, i, j, side, npsi):
                    flags[i, j] |= JUMP_LEFT << side
                else:
                    sole = _sole_branch(fields, valid, ends, i, min(i + 1, ny - 1), j, min(j + 1, npsi - 1), side)
                    flags[i, j] |= sole_branch_bits(sole, side)
    return flags


@jit
def node_touching(fields, valid):
    """``touching_fields`` (ny, npsi, 2, NF): at each node, the fields of each side's candidate with the lowest gap.

    Zeros for a side without a candidate at the node.
    """
    ny, npsi, k_max = valid.shape[0], valid.shape[1], valid.shape[3]
    touching = np.zeros((ny, npsi, 2, fields.shape[4]))
    for i in range(ny):
        for j in range(npsi):
            for side in range(2):
                best, best_gap = -1, np.inf
                for k in range(k_max):
                    if valid[i, j, side, k] > 0.0 and fields[i, j, side, k, F_GAP] < best_gap:
                        best, best_gap = k, fields[i, j, side, k, F_GAP]
                if best >= 0:
                    touching[i, j, side] = fields[i, j, side, best]
    return touching


@jit
def lookup_batch(table, ys, psis, out_fields, out_active, out_pose, out_status):
    """:func:`lookup` at many poses, keeping every candidate: ``out_fields`` (n, 2, K, NF)."""
    one_valid, work = np.empty((2, table.valid.shape[3])), np.empty((3, N_FIELDS))
    _lookup_rows(table, ys, psis, out_fields, out_active, out_pose, out_status, one_valid, work)


@jit_borrowing
def _lookup_rows(table, ys, psis, out_fields, out_active, out_pose, out_status, one_valid, work):
    """:func:`lookup_batch`'s loop, compiled without reference counting.

    A counting loop counts every array it passes at each call: measured, a third of a
    lookup's time (``tools/bench_online.py``).
    """
    for q in range(ys.size):
        out_status[q] = lookup(table, ys[q], psis[q], out_fields[q], one_valid, out_active[q], out_pose[q], work)


@jit
def lookup_active_batch(table, ys, psis, out_fields, out_active, out_status):
    """:func:`lookup_active` at many poses: ``out_fields`` (n, 2, NF)."""
    work = np.empty((4 + table.valid.shape[3], N_FIELDS))
    _lookup_active_rows(table, ys, psis, out_fields, out_active, out_status, work)


@jit_borrowing
def _lookup_active_rows(table, ys, psis, out_fields, out_active, out_status, work):
    """:func:`lookup_active_batch`'s loop, without reference counting (as :func:`_lookup_rows`)."""
    for q in range(ys.size):
        out_status[q] = lookup_active(table, ys[q], psis[q], out_fields[q], out_active[q], work)
