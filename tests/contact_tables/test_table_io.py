"""The NetCDF table: schema, atomic write, validation on open, bad input."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
import xarray as xr

import contact_tables as ct
from contact_tables.schema import SCHEMA_VERSION, STATUS_FLAGS, VARIABLES

GRID = dict(y=np.round(np.arange(-10, 11) * 0.5e-3, 12), psi=np.array([-0.005, 0.0, 0.005]), progress=False)


@pytest.fixture(scope="module")
def table():
    return ct.build_table(ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40), **GRID)


def test_table_carries_the_schema(table):
    assert table.attrs["schema_version"] == SCHEMA_VERSION
    assert table.attrs["table_kind"] == "wheelset"
    for name, (dims, units, _, _) in VARIABLES.items():
        assert table[name].dims == dims
        assert table[name].attrs["units"] == units and table[name].attrs["long_name"]
    assert list(table["side"].values) == ["left", "right"]
    assembly = json.loads(table.attrs["assembly"])
    assert assembly["gauge"] == 1.435 and assembly["wheel_left"]["name"] == "S1002"
    assert table.attrs["wheel_profile_left_sha256"] == assembly["wheel_left"]["sha256"]
    assert table["status"].attrs["flag_meanings"].split()[0] == "conformal"
    # Headline numbers as attributes (DESIGN.md section 4).
    for key in ("equivalent_conicity_2mm", "equivalent_conicity_3mm", "equivalent_conicity_4mm", "jump_y_left",
                "max_contact_angle", "flangeway_clearance"):  # fmt: skip
        assert key in table.attrs
    # S1002 flange thickness 32.5 mm each, flange back 1360 mm, gauge 1435 mm -> 5 mm per side.
    assert table.attrs["flangeway_clearance"] == pytest.approx(0.005, abs=1e-6)


def test_write_and_open_round_trip(table, tmp_path):
    path = ct.write_table(table, tmp_path / "s1002_60e1.nc")
    back = ct.open_table(path)
    xr.testing.assert_identical(back, table)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left


def test_interrupted_write_leaves_the_previous_file(table, tmp_path, monkeypatch):
    path = ct.write_table(table, tmp_path / "t.nc")
    before = path.read_bytes()

    def fail(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(xr.Dataset, "to_netcdf", fail)
    with pytest.raises(KeyboardInterrupt):
        ct.write_table(table, path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.nc"]


def test_open_refuses_other_schema_versions(table, tmp_path):
    old = table.copy()
    old.attrs["schema_version"] = 1  # before the candidates' climb and sharing weight
    path = tmp_path / "old.nc"
    old.to_netcdf(path)
    with pytest.raises(ct.TableSchemaError, match="schema_version 1 is not 3; rebuild"):
        ct.open_table(path)


def test_open_refuses_a_table_missing_a_variable(table, tmp_path):
    path = tmp_path / "broken.nc"
    table.drop_vars("contact_angle").to_netcdf(path)
    with pytest.raises(ct.TableSchemaError, match="missing variable 'contact_angle'"):
        ct.open_table(path)


def test_open_refuses_a_file_that_is_not_netcdf(tmp_path):
    path = tmp_path / "notes.nc"
    path.write_text("not a table")
    with pytest.raises(ct.TableSchemaError, match="not a readable NetCDF"):
        ct.open_table(path)


@pytest.mark.parametrize(
    ("grid", "message"),
    [(dict(y=[0.001, 0.0]), "y grid must increase strictly"), (dict(psi=[np.nan]), "finite numbers"),
     (dict(y=[]), "non-empty")],
)  # fmt: skip
def test_bad_grids_are_refused(grid, message):
    with pytest.raises(ct.GridError, match=message):
        ct.build_table(ct.Assembly(wheel="S1002", rail="60E1"), progress=False, **grid)


def test_assembly_refuses_wrong_kinds_and_clashing_inclinations():
    with pytest.raises(ct.AssemblyError, match="is a rail profile, expected a wheel"):
        ct.Assembly(wheel="60E1", rail="60E1")
    with pytest.raises(ct.AssemblyError, match="already inclined .* inclination='as-given'"):
        ct.Assembly(wheel="S1002", rail="EN15302-RailA", inclination=1 / 40)
    with pytest.raises(ct.AssemblyError, match="gauge=14.35 is outside"):
        ct.Assembly(wheel="S1002", rail="60E1", gauge=14.35)
    ct.Assembly(wheel="S1002", rail="EN15302-RailA", inclination="as-given", gauge_reference="origin")


def test_profiles_that_cannot_touch_are_reported_in_the_status():
    # Gauge 1.6 m: the wheel's field-side edge (0.81 m out) rests on the gauge corner: "edge".
    # Gauge 1.8 m: the rails lie beyond the wheels: "no_contact", and no delta_r.
    edge = ct.build_table(ct.Assembly(wheel="S1002", rail="60E1", gauge=1.6), y=[0.0], psi=[0.0], progress=False)
    assert edge["status"].values[0, 0] & 16
    apart = ct.build_table(ct.Assembly(wheel="S1002", rail="60E1", gauge=1.8), y=[0.0], psi=[0.0], progress=False)
    assert apart["status"].values[0, 0] & 32
    assert np.isnan(apart["delta_r"].values[0, 0])


def test_rail_a_origin_lies_under_the_tape_circle():
    # conicity-method.md: gauge 1435 mm measured 14 mm below Rail A's own origin puts the origin
    # exactly under the wheel's tape circle (0.750 m from the track centre).
    assembly = ct.Assembly(wheel="EN15302-A", rail="EN15302-RailA", inclination="as-given", gauge_reference="origin")
    # The zone coefficients (rounded to 5 decimals) put it 0.04 um off: the gauge point lies at
    # -32.50004 mm (rail-profiles.md 2.1 zone 1, solved here on the profile's spline).
    assert assembly.placement("left").lateral_offset == pytest.approx(0.750, abs=0.1e-6)


def test_search_pose_refuses_nan():
    with pytest.raises(ct.ContactSearchError, match="not finite"):
        ct.search_pose(ct.Assembly(wheel="S1002", rail="60E1"), float("nan"))


def test_write_is_atomic_even_without_a_folder_prefix(table, tmp_path):
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        ct.write_table(table, "plain.nc")
    finally:
        os.chdir(cwd)
    assert (tmp_path / "plain.nc").is_file()


def test_undercut_rail_faces_are_flagged_ill_conditioned():
    # A head whose gauge face overhangs (runs back under itself between s = -36 and -33 mm):
    # there the vertical gap sees two rail surfaces, so the rail grid flags it (1) and a
    # contact on it would carry the ill_conditioned flag (DESIGN.md section 4).
    from contact_tables._kernels import search
    from profiles_db import Profile

    top = np.linspace(-0.033, 0.030, 300)
    s = np.concatenate([np.linspace(-0.033, -0.036, 30)[:-1], top])
    z = np.concatenate([np.linspace(-0.030, -0.012, 30)[:-1], -0.012 + 0.012 * (1 - ((top - 0.0) / 0.036) ** 2)])
    rail = Profile(name="overhang", kind="rail", s=s, z=z)
    packed = ct.pack(ct.Assembly(wheel="S1002", rail=rail, inclination=0.0, gauge_height=0.005))
    grid = packed.rail_start[0] + packed.rail_step[0] * np.arange(packed.rail_count[0])
    offset = ct.Assembly(wheel="S1002", rail=rail, inclination=0.0, gauge_height=0.005).placement("left").lateral_offset
    flag = packed.rail[0, search.RFLAG, : packed.rail_count[0]]
    overhang = (grid > offset - 0.0359) & (grid < offset - 0.0331)
    assert (flag[overhang] == 1).all()
    assert (flag[(grid > offset - 0.030) & (grid < offset + 0.025)] == 0).all()


def test_search_pose_follows_the_assembly_roll_setting():
    fixed = ct.Assembly(wheel="S1002", rail="60E1", solve_roll=False)
    assert ct.search_pose(fixed, 0.003)["roll_angle"] == 0.0
    assert ct.search_pose(fixed, 0.003, solve_roll=True)["roll_angle"] > 0.0


def test_spec_candidate_count_is_kept_unless_overridden():
    assembly = ct.Assembly(wheel="S1002", rail="60E1")
    grid = dict(y=[0.0], psi=[0.0], progress=False)
    assert ct.build_table(assembly, spec=ct.ScanSpec(candidates=2), **grid)["candidate"].size == 2
    assert ct.build_table(assembly, spec=ct.ScanSpec(candidates=2), candidates=1, **grid)["candidate"].size == 1


def test_poses_without_contact_store_nan_not_plausible_numbers():
    table = ct.build_table(ct.Assembly(wheel="S1002", rail="60E1", gauge=1.8), y=[0.0], psi=[0.0], progress=False)
    assert np.isnan(table["roll_angle"].values[0, 0])
    assert np.isnan(table["vertical_displacement"].values).all()


def test_flangeway_clearance_uses_the_assembly_tape_offset():
    # Sd is measured from the back face, tape_offset from the tape circle: with a 65 mm offset the
    # S1002 flange (drawn in its own frame) is 5 mm thinner, so the clearance grows by 5 mm per side.
    wide = ct.build_table(ct.Assembly(wheel="S1002", rail="60E1", tape_offset=0.065), y=[0.0], psi=[0.0],
                          progress=False)  # fmt: skip
    assert wide.attrs["flangeway_clearance"] == pytest.approx(0.010, abs=1e-6)


def test_written_tables_get_the_usual_permissions(table, tmp_path):
    umask = os.umask(0o022)
    try:
        path = ct.write_table(table, tmp_path / "mode.nc")
    finally:
        os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o644


def test_a_measured_wheel_keeps_every_jump():
    # The measured worn wheel of car 7216 (MiniProf, ../shared/profiles) on 60E1 1:40 switches
    # its touching point ten times per side along y at psi = 0 (a table once kept eight). Every
    # switch of the touching candidate between neighbouring nodes is a jump, refined inside
    # that y-cell: the table holds one record for each.
    assembly = ct.Assembly(wheel="measured-wheel-car7216", rail="60E1", inclination=1 / 40)
    table = ct.build_table(assembly, psi=[0.0], progress=False)
    y = table["y"].values
    active = table["active"].values[:, 0, :]  # (y, side)
    switch = (active[1:] != active[:-1]) & (active[1:] >= 0) & (active[:-1] >= 0)
    assert switch.sum(axis=0).min() > 8
    for side in range(2):
        jump_y = table["jump_y"].values[0, side]
        recorded = np.sort(jump_y[table["jump_candidate_before"].values[0, side] >= 0])
        cells = np.flatnonzero(switch[:, side])
        assert recorded.size == cells.size
        assert np.all((y[cells] < recorded) & (recorded < y[cells + 1]))


def test_a_table_without_conicity_says_why():
    table = ct.build_table(ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40), y=GRID["y"], psi=[0.005],
                           progress=False)  # fmt: skip
    assert np.isnan(table["equivalent_conicity"].values).all()
    assert table["equivalent_conicity"].attrs["comment"] == (
        "not computed: equivalent conicity needs a psi = 0 column in the table"
    )


def test_a_roll_jump_is_solved_again_from_the_last_solved_roll():
    # The wear-simulation wheel on its rail (../shared/profiles, flangeway 1.13 mm) at psi =
    # +-22.5 mrad: between y = 1.7 and 1.8 mm (and the mirrored poses) the wheelset rolls onto a
    # flange and the roll jumps by 0.011 rad. The guess extrapolated across the jump finds no
    # contact at 1.9 mm; solved again from the last solved roll, every pose is solved, and each
    # is a solution that a search started from its roll returns. (A failed pose once also
    # steered the next one's guess: scanned from y = -12 mm, 3266 of the 6025 poses of the
    # default grid failed.)
    assembly = ct.Assembly(wheel="wear-simulation-wheel-288", rail="wear-simulation-rail-288", inclination=0)
    y = np.round(np.arange(-25, 26) * 1e-4, 12)
    table = ct.build_table(assembly, y=y, psi=[-0.0225, 0.0225], progress=False)
    unsolved = STATUS_FLAGS["no_contact"] | STATUS_FLAGS["search_failed"]
    assert not np.any(table["status"].values & unsolved)
    roll = table["roll_angle"].values
    assert np.abs(np.diff(roll[:, 1])).max() > 0.01  # the roll jump
    psi = (-0.0225, 0.0225)
    again = [[ct.search_pose(assembly, float(y[i]), psi[j], roll_guess=float(roll[i, j]))["roll_angle"]
              for j in range(2)] for i in range(y.size)]  # fmt: skip
    # Same solution to the search's accuracy: Brent leaves a minimum up to 4 of its tolerances
    # (1e-7 m) from the true one, which raises the gap by up to curvature * d^2 / 2 with the gap's
    # curvature along the profile at most the wheel's plus the rail's; the roll balance turns that
    # into a roll through the lever between the two contacts (about the 1.5 m of their y).
    kappa = np.nanmax(np.abs(table["wheel_curvature"].values)) + np.nanmax(np.abs(table["rail_curvature"].values))
    roll_accuracy = 0.5 * kappa * (4 * 1e-7) ** 2 / 1.5  # per solve [rad]
    np.testing.assert_allclose(roll, again, rtol=0, atol=2 * roll_accuracy)  # distinct solutions differ by 0.011


def test_a_pose_with_two_rigid_solutions_keeps_the_one_reached_from_the_centre():
    # The averaged measured wheel (../shared/profiles, MINIPROF, not smoothed) on 60E1 1:40 has
    # poses with two solutions of roll and height. Scanned from y = -12 mm upwards a column came
    # into them from the flange on one side and from the centre on the other, and the table of
    # this symmetric pair was not symmetric: 184 of 6025 poses, the roll -0.0092 rad at y = -9 mm,
    # psi = -12.5 mrad and +0.0022 at the mirrored pose. Scanned outwards from y = 0 both ways,
    # each side reaches them from the centred wheelset: roll(y, psi) = -roll(-y, -psi) exactly.
    assembly = ct.Assembly(wheel="averaged-wheel", rail="60E1", inclination=1 / 40)
    table = ct.build_table(assembly, psi=[-0.0125, 0.0, 0.0125], progress=False)
    roll = table["roll_angle"].values
    np.testing.assert_array_equal(roll, -roll[::-1, ::-1])
    angle = table["contact_angle"].values  # (y, psi, side, candidate), at the touching candidate:
    active = table["active"].values[..., None]
    touching = np.take_along_axis(angle, active, axis=-1)[..., 0]
    np.testing.assert_array_equal(touching[:, :, 0], touching[::-1, ::-1, 1])


def test_each_side_is_packed_from_its_own_profiles():
    # A symmetric assembly's right side reuses the left's rows; an assembly whose sides differ
    # (a worn wheel on the right, a larger left wheel, a rail of another section on the right)
    # must pack each side as the symmetric assembly of that side's own profiles packs it.
    worn = "wear-simulation-wheel-288"
    mixed = ct.pack(ct.Assembly(wheel_left="S1002", wheel_right=worn, rail_left="60E1", rail_right="54E1",
                                inclination=1 / 40, nominal_radius_left=0.46))  # fmt: skip
    left = ct.pack(ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40, nominal_radius=0.46))
    right = ct.pack(ct.Assembly(wheel=worn, rail="54E1", inclination=1 / 40))
    for name in ("wheel", "rail"):
        n, m = getattr(left, f"{name}_count")[0], getattr(right, f"{name}_count")[1]
        np.testing.assert_array_equal(getattr(mixed, name)[0, :, :n], getattr(left, name)[0, :, :n])
        np.testing.assert_array_equal(getattr(mixed, name)[1, :, :m], getattr(right, name)[1, :, :m])
    assert (mixed.rail_start[0], mixed.rail_start[1]) == (left.rail_start[0], right.rail_start[1])
    np.testing.assert_array_equal(left.wheel[0], left.wheel[1])  # a symmetric assembly's sides are alike
