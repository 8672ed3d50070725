"""Jump-aware interpolation of contact tables (DESIGN.md section 6)."""

from __future__ import annotations

import numpy as np
import pytest

import contact_tables as ct
import dynamics
from contact_tables._kernels.flags import JUMP_BEFORE_ENDS
from dynamics import FIELDS, ContactTable, OutOfTableRangeError

ASSEMBLY = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
Y = np.round(np.arange(-90, 91) * 1e-4, 12)
PSI = np.array([-0.01, -0.005, 0.0, 0.005, 0.01])


@pytest.fixture(scope="module")
def dataset():
    return ct.build_table(ASSEMBLY, y=Y, psi=PSI, progress=False)


@pytest.fixture(scope="module")
def table(dataset):
    return ContactTable.from_dataset(dataset)


def test_node_values_are_returned_exactly(dataset, table):
    rng = np.random.default_rng(3)
    for i, j in zip(rng.integers(0, Y.size, 40), rng.integers(0, PSI.size, 40), strict=True):
        result = table.lookup(Y[i], PSI[j])
        node = dataset.isel(y=i, psi=j)
        np.testing.assert_array_equal(result["valid"], node["valid"].values > 0)
        for n, name in enumerate(FIELDS):
            expected = node[name].values
            mask = node["valid"].values > 0
            np.testing.assert_array_equal(result["fields"][..., n][mask], expected[mask])
        np.testing.assert_array_equal(result["active"], node["active"].values)
        assert result["roll_angle"] == node["roll_angle"].item()


def _ends_in_cell(dataset, side, k, y_lo, y_hi):
    """Candidate k of side starts or ends at a jump inside (y_lo, y_hi) in some psi column."""
    jumps = dataset["jump_y"].sel(side=side).values
    labels = np.stack([dataset[f"jump_candidate_{h}"].sel(side=side).values for h in ("before", "after")])
    inside = (jumps > y_lo) & (jumps < y_hi)
    return bool(((labels == k) & inside[None]).any())


def test_interpolated_values_stay_between_the_valid_neighbours(dataset, table):
    # Bilinear weights renormalised over a branch's own valid nodes are a convex combination.
    # A branch that ends at a jump inside the cell is moved towards its values at the jump
    # (the jump is its last node): those queries belong to the straddle test below. A branch
    # that begins or ends inside the cell elsewhere has its gap and sharing weight moved
    # towards their values there, and is absent beyond it.
    rng = np.random.default_rng(4)
    order = ("y", "psi", "side", "candidate")
    values = np.stack([dataset[name].transpose(*order).values for name in FIELDS], -1)
    valid = dataset["valid"].transpose(*order).values > 0
    end_values = np.full(values.shape, np.nan)
    end_values[..., FIELDS.index("gap")] = dataset["branch_end_gap"].transpose(*order).values
    end_values[..., FIELDS.index("sharing_weight")] = dataset["branch_end_sharing_weight"].transpose(*order).values
    has_end = np.isfinite(dataset["branch_end_y"].transpose(*order).values)
    for y, psi in zip(rng.uniform(Y[0], Y[-1], 300), rng.uniform(PSI[0], PSI[-1], 300), strict=True):
        result = table.lookup(y, psi)
        i = min(np.searchsorted(Y, y) - 1, Y.size - 2)
        j = min(np.searchsorted(PSI, psi) - 1, PSI.size - 2)
        corners = values[i : i + 2, j : j + 2].reshape(4, 2, -1, len(FIELDS))
        ok = valid[i : i + 2, j : j + 2].reshape(4, 2, -1)
        for side in range(2):
            for k in range(table.candidates):
                if _ends_in_cell(dataset, ("left", "right")[side], k, Y[i], Y[i + 1]):
                    continue
                ends = has_end[i, j : j + 2, side, k]
                if not result["valid"][side, k]:
                    assert ends.any() or not ok[:, side, k].any()
                    continue
                own = corners[ok[:, side, k], side, k]
                if ends.any():
                    own = np.vstack([own, np.where(np.isnan(end_values[i, j : j + 2, side, k]), own[:1],
                                                   end_values[i, j : j + 2, side, k])[ends]])  # fmt: skip
                got = result["fields"][side, k]
                slack = 4 * np.finfo(float).eps * np.abs(own).max(axis=0)  # rounding of the weighted sum
                assert (got >= own.min(axis=0) - slack).all() and (got <= own.max(axis=0) + slack).all()


def test_queries_straddling_a_jump_return_each_branch_own_side(dataset, table):
    # Naive interpolation of the touching contact (blending the two nodes around a jump) puts the
    # contact between the tread and the flange, where it never is; the branch-wise lookup returns
    # the direct search's contact on each side of the jump. The jump record acts as a node: each
    # value is interpolated between the branch's node and its value at the jump (in sqrt(y_jump - y)
    # for the branch that ends at a fold). Measured 3 um either side of the six jumps at psi = 0:
    # the error is at most 0.038 of the jump's step (s_wheel 3 um before the fold at 6.26 mm; 0.05
    # allowed) and at most 0.16 of the branch's change between its node and the jump (0.2 allowed),
    # except the contact angle just after that fold: the new flange contact moves from the root arc
    # onto the 70 deg flank within a few um (direct search: 1.2165 rad at the jump, 1.2213 3 um and
    # 1.2236 10 um later), which a 0.1 mm grid does not resolve (0.66 of the change, 0.8 % of the
    # step).
    packed = ct.pack(ASSEMBLY)
    column = dataset.sel(psi=0.0)
    found = 0
    for side in ("left", "right"):
        k_side = 0 if side == "left" else 1
        jump_y = column["jump_y"].sel(side=side).values
        for record, y_jump in enumerate(jump_y):
            if not np.isfinite(y_jump):
                continue
            found += 1
            i = np.searchsorted(Y, y_jump) - 1
            active = column["active"].sel(side=side).values
            ends = int(column["jump_branch_ends"].sel(side=side).values[record])
            for name in ("s_wheel", "rolling_radius", "contact_angle"):
                nodes = column[name].sel(side=side).values
                values = {h: column[f"jump_{name}_{h}"].sel(side=side).values[record] for h in ("before", "after")}
                step = abs(values["after"] - values["before"])
                for offset, node, half, new_after_fold in (
                    (-3e-6, i, "before", ends == 2),
                    (3e-6, i + 1, "after", ends == 1),
                ):
                    y = y_jump + offset
                    direct = min(ct.search_pose(packed, y)[side], key=lambda c: c["gap"])[name]
                    looked_up = table.touching(y, 0.0)[name][k_side]
                    change = abs(nodes[node, active[node]] - values[half])
                    f = (y - Y[i]) / (Y[i + 1] - Y[i])
                    naive = (1 - f) * nodes[i, active[i]] + f * nodes[i + 1, active[i + 1]]
                    error = abs(looked_up - direct)
                    assert error <= 0.05 * step
                    if not (new_after_fold and name == "contact_angle"):
                        assert error <= 0.2 * change + 1e-9
                    assert abs(naive - direct) > error
    assert found == 6  # three jumps on each side at psi = 0


def test_pose_values_follow_the_direct_search_through_a_jump(table):
    # Roll and heights are continuous through a jump between two touching branches and step
    # slightly at a fold; the lookup interpolates them between the nodes and their values at the
    # jump. Measured errors: < 1e-7 rad / 1e-7 m at the two crossing jumps, up to 9.4e-6 rad and
    # 7.1e-6 m 3 um after the fold at 6.26 mm (the roll changes fast on the new flange contact);
    # asserted to 2e-5 rad and 1e-5 m.
    packed = ct.pack(ASSEMBLY)
    for y_jump in table.jumps[2, 0, : table.njumps[2, 0], 0]:  # psi = 0, left wheel
        for offset in (-3e-6, 3e-6, -40e-6, 40e-6):
            direct = ct.search_pose(packed, y_jump + offset)
            result = table.lookup(y_jump + offset, 0.0)
            assert result["roll_angle"] == pytest.approx(direct["roll_angle"], abs=2e-5)
            height = direct["axle_height"][0] - 0.46
            assert result["vertical_displacement"][0] == pytest.approx(height, abs=1e-5)
            assert result["vertical_displacement"][1] == result["vertical_displacement"][0]


def test_values_are_continuous_across_a_psi_column(table):
    # The jump positions of neighbouring psi columns are matched and interpolated: crossing a
    # column (psi = 0) changes nothing but by the interpolation's own slope.
    for y_jump in table.jumps[2, 0, : table.njumps[2, 0], 0]:
        for y in (y_jump - 20e-6, y_jump + 20e-6):
            below = table.touching(y, -1e-9)["s_wheel"][0]
            above = table.touching(y, 1e-9)["s_wheel"][0]
            assert abs(below - above) < 1e-8


def test_the_tread_branch_agrees_with_the_direct_search():
    # Validation grid at psi = 0 (tread contact, |y| < 4 mm, 0.05 mm or more from the central
    # jump), table step 0.1 mm. Measured max errors: r 0.37 um, s_wheel 10.2 um, contact angle
    # 3.4e-5 rad, falling as the step squared (0.05 mm: 0.08 um, 2.3 um, 7.5e-6). Asserted: r within
    # 1 um (the target), s_wheel within 12 um, contact angle within 5e-5 rad.
    packed = ct.pack(ASSEMBLY)
    table = ContactTable.from_dataset(ct.build_table(ASSEMBLY, y=np.round(np.arange(-45, 46) * 1e-4, 12),
                                                     psi=np.array([0.0]), progress=False))  # fmt: skip
    jumps = table.jumps[0, :, : table.njumps.max(), 0].ravel()
    for y in np.linspace(-4e-3, 4e-3, 157) + 1.7e-6:
        if np.min(np.abs(jumps - y)) < 0.05e-3:
            continue
        got = table.touching(y, 0.0)
        direct = ct.search_pose(packed, y)
        for k, side in enumerate(("left", "right")):
            c = min(direct[side], key=lambda c: c["gap"])
            assert got["rolling_radius"][k] == pytest.approx(c["rolling_radius"], abs=1e-6)
            assert got["s_wheel"][k] == pytest.approx(c["s_wheel"], abs=12e-6)
            assert got["contact_angle"][k] == pytest.approx(c["contact_angle"], abs=5e-5)


def test_the_flange_branch_agrees_with_the_direct_search():
    # Validation poses on the flange branch, psi = 0, from 1 mm beyond the flange jump at 6.26 mm
    # to 11.9 mm (contact angles 61 to 40 deg, falling towards the flange tip), table step
    # 0.05 mm. Measured max errors on both wheels: r 0.43 um (1.68 um at 0.1 mm: as the step
    # squared, so 1 um needs a step below about 0.077 mm), s_wheel 0.14 um, contact angle
    # 2.2e-5 rad. Asserted: r within 1 um (the target), s_wheel within 1 um, contact
    # angle within 5e-5 rad (tools/table_accuracy.py reports every branch, spacing and yaw).
    packed = ct.pack(ASSEMBLY)
    table = ContactTable.from_dataset(ct.build_table(ASSEMBLY, y=np.round(np.arange(-240, 241) * 5e-5, 12),
                                                     psi=np.array([0.0]), progress=False))  # fmt: skip
    flange_jump = table.jumps[0, 0, : table.njumps[0, 0], 0].max()  # the left wheel's, at +6.26 mm
    for y in np.linspace(flange_jump + 1e-3, 11.9e-3, 120) + 1.7e-7:
        for pose_y, k, side in ((y, 0, "left"), (-y, 1, "right")):  # each wheel on its flange
            got = table.touching(pose_y, 0.0)
            c = min(ct.search_pose(packed, pose_y)[side], key=lambda c: c["gap"])
            assert got["rolling_radius"][k] == pytest.approx(c["rolling_radius"], abs=1e-6)
            assert got["s_wheel"][k] == pytest.approx(c["s_wheel"], abs=1e-6)
            assert got["contact_angle"][k] == pytest.approx(c["contact_angle"], abs=5e-5)


def test_out_of_range_and_nan_raise_with_the_range(table):
    with pytest.raises(OutOfTableRangeError, match=r"y = 12.0000 mm is 3000 um outside .* \[-9.0000, 9.0000\] mm"):
        table.lookup(0.012, 0.0)
    with pytest.raises(OutOfTableRangeError, match=r"psi = -20.0000 mrad"):
        table.touching(0.0, -0.02)
    with pytest.raises(OutOfTableRangeError, match="not finite"):
        table.lookup(float("nan"), 0.0)


def test_batch_queries_in_millimetres_are_refused(table):
    reach = table.y[-1]
    ys_mm = np.linspace(-5.0, 5.0, 11)  # meant as mm
    with pytest.raises(
        ValueError, match=rf"y queries reach 5 m, {5.0 / reach:.0f} times the table's \+-{reach:g} m: give y in m"
    ):
        table.touching_many(ys_mm, np.zeros(ys_mm.size))
    with pytest.raises(ValueError, match=r"give psi in rad \(SI\), not mrad"):
        table.touching_many(np.zeros(3), np.full(3, 5.0))  # 5 mrad as 5
    # just beyond the table is out of range as before: NaN and the status, no error
    beyond = table.touching_many(np.array([reach * 1.5]), np.zeros(1))
    assert np.isnan(beyond["rolling_radius"]).all() and beyond["status"][0] != 0


def test_open_validates_the_file(tmp_path, dataset):
    path = ct.write_table(dataset, tmp_path / "t.nc")
    assert dynamics.ContactTable.open(path).fields.shape == (Y.size, PSI.size, 2, 3, len(FIELDS))
    broken = dataset.drop_vars("semi_axis_a")
    with pytest.raises(ct.TableSchemaError):
        ContactTable.from_dataset(broken)


def test_branches_are_named_alike_across_psi_columns():
    # The table numbers each psi column's branches on its own: on the default S1002/60E1 grid the
    # left flange branch is candidate 1 at psi = 27.5 mrad and 2 at 30 mrad. Unrenamed, a y sweep
    # between them (28.75 mrad) switched the touching candidate 24 times on the left wheel and 68
    # on the right (measured), with steps of up to 9 mm in rolling radius, where the columns have
    # three jumps each. Renamed, a sweep through the middle of every psi cell switches exactly
    # as often as the columns jump, each switch between the two columns' jump positions.
    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    table = ContactTable.from_dataset(ct.build_table(assembly, progress=False))
    ys = np.linspace(-0.0119, 0.0119, 12001)
    for column in range(table.psi.size - 1):
        psi = 0.5 * (table.psi[column] + table.psi[column + 1])
        touching = table.touching_many(ys, np.full(ys.size, psi))
        for side in (0, 1):
            switches = ys[1:][np.diff(touching["active"][:, side]) != 0]
            jumps = [table.jumps[c, side, : table.njumps[c, side], 0] for c in (column, column + 1)]
            assert switches.size == jumps[0].size == jumps[1].size == 3
            low, high = np.minimum(*jumps), np.maximum(*jumps)
            assert np.all((switches >= low - 2e-6) & (switches <= high + 2e-6))


def test_a_failed_pose_is_left_out_of_the_pose_interpolation(dataset):
    # A pose the contact search could not solve is stored as NaN with no candidate. Next to it the
    # roll and heights come from the solved corners only (renormalised), never from a 0 in its
    # place; at the failed node itself there is nothing to return and the lookup says so.
    failed = dataset.copy(deep=True)
    iy, ip = 95, 2  # y = 0.5 mm, psi = 0
    failed["valid"][dict(y=iy, psi=ip)] = False
    for name in ("roll_angle", "vertical_displacement"):
        failed[name][dict(y=iy, psi=ip)] = np.nan
    table = ContactTable.from_dataset(failed)
    y_mid, psi_mid = 0.5 * (Y[iy] + Y[iy + 1]), 0.5 * (PSI[ip] + PSI[ip + 1])
    corners = [(iy + 1, ip), (iy, ip + 1), (iy + 1, ip + 1)]
    expected = np.mean([dataset["roll_angle"].values[c] for c in corners])
    assert table.lookup(y_mid, psi_mid)["roll_angle"] == pytest.approx(expected, rel=1e-12)
    with pytest.raises(OutOfTableRangeError, match="no contact candidate"):
        table.lookup(Y[iy], PSI[ip])


def test_the_touching_lookup_returns_the_full_lookups_touching_candidate(table):
    # lookup_active takes a cell's sole touching branch from the node records without
    # comparing gaps (interp.SOLE_SHIFT); everywhere, jump cells included, it must return
    # exactly what the full lookup returns for its touching candidate.
    from dynamics._kernels.contact import interp

    rng = np.random.default_rng(8)
    ys, psis = rng.uniform(Y[0], Y[-1], 20_000), rng.uniform(PSI[0], PSI[-1], 20_000)
    ys[:2000] = rng.choice(Y, 2000)  # on grid lines and nodes
    psis[1000:3000] = rng.choice(PSI, 2000)
    touching = table.touching_many(ys, psis)
    n, k = ys.size, table.candidates
    fields, active = np.zeros((n, 2, k, len(FIELDS))), np.zeros((n, 2), dtype=np.int64)
    pose, status = np.zeros((n, interp.N_POSE)), np.zeros(n, dtype=np.int64)
    interp.lookup_batch(table.packed, ys, psis, fields, active, pose, status)
    np.testing.assert_array_equal(touching["status"], status)
    ok = status == interp.OK
    np.testing.assert_array_equal(touching["active"][ok], active[ok])
    for n_field, name in enumerate(FIELDS):
        expected = np.take_along_axis(fields[ok][..., n_field], active[ok][..., None], axis=2)[..., 0]
        np.testing.assert_array_equal(touching[name][ok], expected)


def _one_cell(gaps, valid, ends=None):
    """A one-cell PackedTable (2 x 2 nodes, both sides alike) with these gaps [m] and valid flags; its sole branches.

    ``gaps`` and ``valid`` are (2, 2, K) over (y node, psi node, branch); the other fields are
    the branch number plus 1, so that a blend shows which branch it came from. ``ends``
    (2, K, 3), optional: per psi column and branch, where in the cell it begins or ends, its
    gap and sharing weight there (NaN: nowhere).
    """
    from dynamics._kernels.contact import interp

    k = gaps.shape[-1]
    valid = np.broadcast_to(valid[:, :, None, :], (2, 2, 2, k)).astype(np.float64).copy()
    fields = np.broadcast_to(np.arange(1.0, k + 1.0)[:, None], (2, 2, 2, k, len(FIELDS))).copy()
    fields[..., interp.F_GAP] = gaps[:, :, None, :]
    fields *= valid[..., None]
    y_grid, psi_grid = np.array([0.0, 1e-4]), np.array([0.0, 1e-3])
    jumps, njumps = np.zeros((2, 2, 1, interp.N_JUMP_COLUMNS)), np.zeros((2, 2), dtype=np.int64)
    packed_ends = np.full((2, 2, 2, k, len(interp.END_FIELDS)), np.nan)
    if ends is not None:
        packed_ends[0] = np.asarray(ends)[:, None]
    flags = interp.node_flags(y_grid, fields, valid, jumps, njumps, packed_ends)
    sole = [interp.cell_sole_branch(flags[0, 0], side) for side in range(2)]
    pose = np.zeros((2, 2, interp.N_POSE))
    touching = interp.node_touching(fields, valid)
    return interp.PackedTable(y_grid, psi_grid, fields, valid, pose, touching, jumps, njumps, flags, packed_ends), sole


@pytest.mark.parametrize(
    ("other_gaps", "other_valid", "sole"),
    [
        # the other branch is 1 mm clear at every corner: branch 0 touches throughout
        ([[1e-3, 1e-3], [1e-3, 1e-3]], [[1, 1], [1, 1]], 0),
        # it dips below branch 0 at one corner: the two gaps cross inside the cell
        ([[1e-3, 1e-3], [1e-3, -1e-4]], [[1, 1], [1, 1]], -1),
        # it comes within 0.5 nm of branch 0 at one corner: less than SOLE_MARGIN, left to the gaps
        ([[1e-3, 1e-3], [1e-3, 5e-4 + 5e-10]], [[1, 1], [1, 1]], -1),
        # valid at the y = 0 corners only, above everything branch 0 has: still branch 0's cell
        ([[2e-3, 2e-3], [0.0, 0.0]], [[1, 1], [0, 0]], 0),
        # valid at the y = 0 corners only, 0.25 mm: above branch 0 there (0 mm), but held at 0.25 mm
        # across the cell (its weights renormalised in psi) it is below branch 0's 0.5 mm at y = 0.1 mm
        ([[2.5e-4, 2.5e-4], [0.0, 0.0]], [[1, 1], [0, 0]], -1),
    ],
)
def test_a_cell_has_a_sole_touching_branch_only_where_no_other_can_touch(other_gaps, other_valid, sole):
    from dynamics._kernels.contact import interp

    tread = np.array([[0.0, 0.0], [5e-4, 5e-4]])  # branch 0: gap 0 at y = 0, 0.5 mm at y = 0.1 mm
    gaps = np.stack([tread, np.array(other_gaps)], axis=-1)
    valid = np.stack([np.ones((2, 2)), np.array(other_valid)], axis=-1) > 0
    table, found = _one_cell(gaps, valid)
    np.testing.assert_array_equal(found, [sole, sole])
    _check_touching_lookup(table, sole)
    if sole < 0 and other_valid[1] == [0, 0]:
        # the case that needs the conservative rule: branch 1 does touch near y = 0.1 mm
        full_fields, full_valid, full_active = np.zeros((2, 2, len(FIELDS))), np.zeros((2, 2)), np.zeros(2, int)
        interp.lookup(table, 0.9e-4, 0.0, full_fields, full_valid, full_active, np.zeros(interp.N_POSE),
                      np.zeros((6, len(FIELDS))))  # fmt: skip
        np.testing.assert_array_equal(full_active, [1, 1])


def _check_touching_lookup(table, sole):
    """The touching lookup equals the full lookup's touching candidate all over the one cell; ``sole`` there if >= 0."""
    from dynamics._kernels.contact import interp

    for y in np.linspace(0.0, 1e-4, 11):
        for psi in (0.0, 4e-4, 1e-3):
            full_fields, full_valid = np.zeros((2, 2, len(FIELDS))), np.zeros((2, 2))
            full_active, out_pose = np.zeros(2, dtype=np.int64), np.zeros(interp.N_POSE)
            work = np.zeros((4 + 2, len(FIELDS)))  # lookup_active's scratch: 4 + K rows
            interp.lookup(table, y, psi, full_fields, full_valid, full_active, out_pose, work)
            out_fields, out_active = np.zeros((2, len(FIELDS))), np.zeros(2, dtype=np.int64)
            status = interp.lookup_active(table, y, psi, out_fields, out_active, work)
            assert status == interp.OK
            np.testing.assert_array_equal(out_active, full_active)
            np.testing.assert_array_equal(out_fields, full_fields[[0, 1], full_active])
            if sole >= 0:
                np.testing.assert_array_equal(out_active, [sole, sole])


def test_a_branch_born_inside_a_cell_is_absent_before_its_recorded_start_and_fades_in_from_there():
    # Branch 1 is a candidate at the y = 0.1 mm nodes only and begins at y = 0.06 mm (psi column
    # 0) and 0.04 mm (column 1), its gap there 8 um and its sharing weight 0. Before its start
    # it has no share; from there its share grows linearly to the column's weight at the node,
    # and its gap and sharing weight run linearly from their values at the start to the node's.
    from dynamics._kernels.contact import interp

    tread = np.zeros((2, 2))
    gaps = np.stack([tread, np.full((2, 2), 6e-6)], axis=-1)
    valid = np.stack([np.ones((2, 2)), np.array([[0, 0], [1, 1]])], axis=-1) > 0
    ends = np.array([[[np.nan] * 3, [0.6e-4, 8e-6, 0.0]], [[np.nan] * 3, [0.4e-4, 8e-6, 0.0]]])
    table, sole = _one_cell(gaps, valid, ends)  # branch 1's fields, its sharing weight too: 2
    out_fields, out_valid, out_active = np.zeros((2, 2, len(FIELDS))), np.zeros((2, 2)), np.zeros(2, int)
    for y, psi, share, gap, weight in [
        (0.5e-4, 0.0, 0.0, None, None),  # before the start of column 0
        (0.8e-4, 0.0, 0.5, 7e-6, 1.0),  # halfway from the start to the node
        (1e-4, 0.0, 1.0, 6e-6, 2.0),  # at the node
        # psi halfway: column 0 a quarter of its way from the start (share 0.125 of its 0.5, gap
        # 7.5 um, weight 0.5), column 1 halfway (0.25 of 0.5, 7 um, 1.0)
        (0.7e-4, 0.5e-3, 0.375, (0.125 * 7.5e-6 + 0.25 * 7e-6) / 0.375, (0.125 * 0.5 + 0.25 * 1.0) / 0.375),
    ]:
        interp.lookup(table, y, psi, out_fields, out_valid, out_active, np.zeros(interp.N_POSE),
                      np.zeros((6, len(FIELDS))))  # fmt: skip
        assert out_valid[0, 1] == pytest.approx(share, abs=1e-12)
        if share > 0.0:
            assert out_fields[0, 1, interp.F_GAP] == pytest.approx(gap, rel=1e-12)
            assert out_fields[0, 1, interp.F_WEIGHT] == pytest.approx(weight, rel=1e-12)
            assert out_fields[0, 1, 2] == 2.0  # the other fields are the node's
    np.testing.assert_array_equal(sole, [0, 0])  # branch 1 stays 6 um clear of branch 0 everywhere
    _check_touching_lookup(table, 0)


def test_a_cell_is_not_sole_where_a_branch_ends_below_the_touching_gap():
    # Branch 1 is 1 mm clear at its nodes but reaches a gap of 0.1 mm where it ends inside the
    # cell, below branch 0's 0.5 mm at y = 0.1 mm: the cell has no sole touching branch.
    tread = np.array([[0.0, 0.0], [5e-4, 5e-4]])
    gaps = np.stack([tread, np.array([[0.0, 0.0], [1e-3, 1e-3]])], axis=-1)
    valid = np.stack([np.ones((2, 2)), np.array([[0, 0], [1, 1]])], axis=-1) > 0
    ends = np.array([[[np.nan] * 3, [0.5e-4, 1e-4, 0.0]], [[np.nan] * 3, [0.5e-4, 1e-4, 0.0]]])
    table, sole = _one_cell(gaps, valid, ends)
    np.testing.assert_array_equal(sole, [-1, -1])
    _check_touching_lookup(table, -1)
    clear = np.array([[[np.nan] * 3, [0.5e-4, 2e-3, 0.0]], [[np.nan] * 3, [0.5e-4, 2e-3, 0.0]]])
    table, sole = _one_cell(gaps, valid, clear)
    np.testing.assert_array_equal(sole, [0, 0])
    _check_touching_lookup(table, 0)


def test_the_touching_lookup_follows_the_full_lookup_in_a_jump_cell_where_the_jump_branch_has_no_weight():
    # Found in review: a jump recorded in psi column 1 only, between branch 0 (valid at the one
    # corner y = 0, psi = 1 mrad) and branch 1 (valid everywhere). On psi column 0 branch 0 has
    # no weight, so branch 1 touches; the full lookup still moves it towards its values at the
    # jump (the gap closes there), which the touching lookup used to skip (gap 2.0e-4 against
    # 1.2e-4 m at y = 0.02 mm; this test failed there).
    from dynamics._kernels.contact import interp

    y_grid, psi_grid, k = np.array([0.0, 1e-4]), np.array([0.0, 1e-3]), 2
    valid = np.zeros((2, 2, 2, k))
    valid[:, :, :, 1] = 1.0
    valid[0, 1, :, 0] = 1.0
    fields = np.zeros((2, 2, 2, k, len(FIELDS)))
    fields[..., 1, :] = 7.0
    fields[..., 1, interp.F_GAP] = 2e-4
    fields[0, 1, :, 0, :] = 3.0
    fields[0, 1, :, 0, interp.F_GAP] = 0.0
    jumps, njumps = np.zeros((2, 2, 1, interp.N_JUMP_COLUMNS)), np.zeros((2, 2), dtype=np.int64)
    jumps[1, :, 0, :3] = (0.5e-4, 0, 1)  # y, branch before, branch after
    jumps[1, :, 0, 3 : interp.J_ENDS] = 5.0  # the recorded values at the jump
    jumps[1, :, 0, interp.J_ENDS] = JUMP_BEFORE_ENDS
    njumps[1, :] = 1
    ends = np.full((2, 2, 2, k, len(interp.END_FIELDS)), np.nan)
    flags = interp.node_flags(y_grid, fields, valid, jumps, njumps, ends)
    pose = np.zeros((2, 2, interp.N_POSE))
    touching = interp.node_touching(fields, valid)
    table = interp.PackedTable(y_grid, psi_grid, fields, valid, pose, touching, jumps, njumps, flags, ends)
    work = np.zeros((4 + k, len(FIELDS)))
    for y in np.linspace(0.0, 1e-4, 21):
        for psi in (0.0, 5e-4):
            full_fields, full_valid, full_active = np.zeros((2, k, len(FIELDS))), np.zeros((2, k)), np.zeros(2, int)
            interp.lookup(table, y, psi, full_fields, full_valid, full_active, np.zeros(interp.N_POSE), work)
            out_fields, out_active = np.zeros((2, len(FIELDS))), np.zeros(2, int)
            interp.lookup_active(table, y, psi, out_fields, out_active, work)
            np.testing.assert_array_equal(out_active, full_active)
            np.testing.assert_array_equal(out_fields, full_fields[[0, 1], full_active])


def test_a_branch_born_between_nodes_carries_nothing_before_the_direct_search_finds_it():
    # S1002/60E1 1:40 at psi = 0 has a shallow second tread minimum on the left wheel that
    # becomes a candidate between the nodes y = 0 and 0.1 mm of the default grid. The table
    # records where (branch_end_y); the lookup gives it no share before that, where it used to
    # fade it in from y = 0 (share 0.5 at 0.05 mm). The online search, warm-started along y as a
    # simulation would be, first lists it within 2 um of the recorded place.
    from dynamics._kernels.contact.online import online_contact
    from dynamics.contact.online import online_source

    y = np.round(np.arange(-20, 21) * 1e-4, 12)
    dataset = ct.build_table(ASSEMBLY, y=y, psi=np.array([0.0]), progress=False)
    table = ContactTable.from_dataset(dataset)
    ends = dataset["branch_end_y"].sel(side="left", psi=0.0).values[20]  # the cell from y = 0 to 0.1 mm
    born = float(ends[np.isfinite(ends)][0])
    assert 0.0 < born < 1e-4
    source = online_source(ASSEMBLY)
    fields, valid = np.zeros((2, 3, len(FIELDS))), np.zeros((2, 3))
    first_listed = None
    for query in np.arange(0.0, 1e-4, 5e-7):
        result = table.lookup(query, 0.0)
        second = [k for k in range(table.candidates) if k != result["active"][0] and result["valid"][0, k]]
        if query < born:
            assert not second
        online_contact(source, query, 0.0, fields, valid, np.zeros(2, int), np.zeros(9), np.zeros((3, len(FIELDS))))
        if first_listed is None and valid[0].sum() > 1:
            first_listed = query
    assert first_listed == pytest.approx(born, abs=2e-6)


def test_packed_arrays_are_c_ordered_for_both_table_kinds(table):
    # numba compiles a kernel once per array layout: a Fortran-ordered array from one table
    # kind would compile every lookup, model and integrator a second time for it.
    single = ContactTable.from_dataset(
        ct.build_single_wheel_table(ASSEMBLY, Y[::30], PSI[1:4], np.array([-0.005, 0.0, 0.005]), progress=False)
    )
    for kind, packed in (("wheelset", table), ("single-wheel", single)):
        assert all(array.flags.c_contiguous for array in packed.packed), kind
