"""Single-wheel tables (one wheel on one rail over y, psi, phi) against the wheelset search.

The references are the wheelset table itself: a wheelset at (y, psi) with its solved roll
phi puts each wheel at a pose about the wheel's own centre (the frame change below), and the
single wheel must touch there exactly as that side of the wheelset does; and the wheelset
translated without roll (EN 15302's reference mode), whose wheels sit at (y, 0, 0).
"""

from __future__ import annotations

import numpy as np
import pytest

import contact_tables as ct
import dynamics
from contact_tables.errors import TableSchemaError
from dynamics import ContactTable
from dynamics.cli import main
from dynamics.errors import TableMismatchError

ASSEMBLY = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
#: Solver tolerance of a contact position (Brent's 1e-7 m on the profile, then Newton to 1e-12 m) [m]
#: and of a contact angle (the rail slope there) [rad].
POSITION_TOLERANCE = 1e-9
ANGLE_TOLERANCE = 1e-8


def _wheel_pose(y: float, psi: float, phi: float, side: str) -> tuple[float, float, float]:
    """Pose of one wheel of a wheelset at (y, psi, phi), about the wheel centre, canonical frame.

    The left wheel centre sits at e = wheel_offset on the axle: Rz(psi) Rx(phi) moves it to
    track y = y + e cos(psi) cos(phi), i.e. e (cos psi cos phi - 1) from its nominal place. A
    right wheel is the left wheel of the mirrored pose (-y, -psi, -phi).
    """
    if side == "right":
        y, psi, phi = -y, -psi, -phi
    e = ASSEMBLY.wheel_offset
    return y + e * (np.cos(psi) * np.cos(phi) - 1.0), psi, phi


@pytest.fixture(scope="module")
def wheelset_table():
    y = np.array([-4.0, 0.0, 3.0, 6.5, 7.5, 9.0]) * 1e-3
    psi = np.array([-10.0, 0.0, 8.0]) * 1e-3
    return ct.build_table(ASSEMBLY, y, psi, progress=False)


@pytest.mark.parametrize("side", ["left", "right"])
def test_single_wheel_touches_where_its_side_of_the_wheelset_does(wheelset_table, side):
    mirror = 1.0 if side == "left" else -1.0
    for y in wheelset_table["y"].values:
        for psi in wheelset_table["psi"].values:
            pose = wheelset_table.sel(y=y, psi=psi, side=side)
            roll = float(wheelset_table["roll_angle"].sel(y=y, psi=psi))
            y_w, psi_w, phi_w = _wheel_pose(y, psi, roll, side)
            wheel = ct.build_single_wheel_table(ASSEMBLY, [y_w], [psi_w], [phi_w], side=side, progress=False)
            node = wheel.isel(y=0, psi=0, phi=0)
            # the wheel centre's height: the wheelset's plus e sin(phi) for this wheel
            expected_height = float(pose["vertical_displacement"]) + ASSEMBLY.wheel_offset * np.sin(phi_w)
            assert float(node["vertical_displacement"]) == pytest.approx(expected_height, abs=POSITION_TOLERANCE)
            wheelset_candidates = pose.where(pose["valid"] > 0, drop=True)
            wheel_candidates = node.where(node["valid"] > 0, drop=True)
            assert wheel_candidates["candidate"].size == wheelset_candidates["candidate"].size
            for k in range(wheelset_candidates["candidate"].size):
                expected = wheelset_candidates.isel(candidate=k)
                match = int(np.argmin(np.abs(wheel_candidates["s_wheel"].values - float(expected["s_wheel"]))))
                got = wheel_candidates.isel(candidate=match)
                for name in ("s_wheel", "rolling_radius", "contact_x", "contact_z", "gap"):
                    assert float(got[name]) == pytest.approx(float(expected[name]), abs=POSITION_TOLERANCE), name
                # lateral position: track frame for the wheelset, canonical (mirrored) for a right wheel
                assert float(got["contact_y"]) == pytest.approx(
                    mirror * float(expected["contact_y"]), abs=POSITION_TOLERANCE
                )
                assert float(got["contact_angle"]) == pytest.approx(
                    float(expected["contact_angle"]), abs=ANGLE_TOLERANCE
                )


def test_unrolled_single_wheel_is_the_wheelset_translated_without_roll():
    y = np.round(np.arange(-10, 11) * 5e-4, 12)
    translated = ct.build_table(ct.Assembly(wheel="S1002", rail="60E1", solve_roll=False), y, [0.0], progress=False)
    wheel = ct.build_single_wheel_table(ASSEMBLY, y, [0.0], [0.0], progress=False)
    for name in ("vertical_displacement",):
        np.testing.assert_allclose(
            wheel[name].values[:, 0, 0], translated[name].sel(side="left").values[:, 0], atol=POSITION_TOLERANCE
        )
    touching = wheel.isel(psi=0, phi=0)
    expected = translated.isel(psi=0).sel(side="left")
    for name in ("rolling_radius", "s_wheel", "contact_angle"):
        got = np.take_along_axis(touching[name].values, touching["active"].values[:, None], axis=1)[:, 0]
        want = np.take_along_axis(expected[name].values, expected["active"].values[:, None], axis=1)[:, 0]
        np.testing.assert_allclose(got, want, atol=POSITION_TOLERANCE)
    # and the jumps of the translated wheel's left side, along y
    np.testing.assert_allclose(
        np.sort(wheel["jump_y"].values[0, 0][np.isfinite(wheel["jump_y"].values[0, 0])]),
        np.sort(expected["jump_y"].values[np.isfinite(expected["jump_y"].values)]),
        atol=2e-6,  # each bisected to the 1 um jump tolerance
    )


def test_tram_wheel_over_tight_curve_yaw():
    """A 0.195 m tram wheel (the seed paper's inner wheels) over +-80 mrad of yaw: solved everywhere."""
    tram = ct.Assembly(wheel="S1002", rail="60E1", nominal_radius=0.195)
    psi = np.array([-80.0, -40.0, 0.0, 40.0, 80.0]) * 1e-3
    wheel = ct.build_single_wheel_table(tram, np.round(np.arange(-8, 9) * 1e-3, 12), psi, [-0.01, 0.0, 0.01],
                                        progress=False)  # fmt: skip
    assert np.isfinite(wheel["vertical_displacement"].values).all()
    assert (wheel["active"].values >= 0).all()
    # the wheel radius enters the geometry: at the centred pose r = 0.195 m + the profile's rise at s_wheel
    centred = wheel.sel(y=0.0, psi=0.0, phi=0.0)
    k = int(centred["active"])
    s = float(centred["s_wheel"].isel(candidate=k))
    rise = np.interp(s, ASSEMBLY.wheel_left.s, ASSEMBLY.wheel_left.z)
    assert float(centred["rolling_radius"].isel(candidate=k)) == pytest.approx(0.195 + rise, abs=1e-6)
    # large yaw moves a flange contact ahead of the wheel centre (the yaw shift), more at 80 than at 40 mrad
    flange = wheel.sel(y=0.008, phi=0.0)
    shifts = [abs(float(flange.sel(psi=p)["contact_x"].isel(candidate=int(flange.sel(psi=p)["active"])))) for p in
              (0.04, 0.08)]  # fmt: skip
    assert shifts[1] > shifts[0] > 1e-3


def test_single_wheel_table_round_trip_and_refusals(tmp_path):
    wheel = ct.build_single_wheel_table(ASSEMBLY, [-0.002, 0.0, 0.002], [0.0], [0.0], progress=False)
    assert wheel.attrs["table_kind"] == "single_wheel" and "side" not in wheel.dims
    path = ct.write_table(wheel, tmp_path / "wheel.nc")
    again = ct.open_table(path)
    assert again.attrs["wheel_side"] == "left" and again.attrs["wheel_centre_y"] == pytest.approx(0.75)
    np.testing.assert_array_equal(again["s_wheel"].values, wheel["s_wheel"].values)
    with pytest.raises(TableSchemaError, match="missing variable 'contact_angle'"):
        ct.write_table(wheel.drop_vars("contact_angle"), tmp_path / "bad.nc")
    packed = ContactTable.from_dataset(wheel)  # a pair of such wheels, for the articulated bogie
    assert packed.single_wheel
    with pytest.raises(TableMismatchError, match="the bogie model takes a wheelset table"):
        dynamics.presets.bogie("manchester-1", packed)
    with pytest.raises(ct.AssemblyError, match="side='middle'"):
        ct.build_single_wheel_table(ASSEMBLY, [0.0], [0.0], [0.0], side="middle")


def test_roll_layers_with_different_jump_counts_share_one_jump_dimension():
    # The measured wheel of car 7216 (../shared/profiles) jumps a different number of times at
    # each roll angle; the layers are padded to the most: labels -1 (int32), positions NaN.
    assembly = ct.Assembly(wheel="measured-wheel-car7216", rail="60E1", inclination=1 / 40)
    wheel = ct.build_single_wheel_table(assembly, psi=[0.0], phi=[-0.01, 0.0, 0.01], progress=False)
    before = wheel["jump_candidate_before"]
    counts = (before >= 0).sum("jump").values.ravel()
    assert len(set(counts)) > 1 and wheel.sizes["jump"] == counts.max()
    assert before.dtype == np.int32 and wheel["jump_branch_ends"].dtype == np.int32
    padding = np.isnan(wheel["jump_y"].values)
    assert padding.any() and (before.values[padding] == -1).all() and (before.values[~padding] >= 0).all()


def test_cli_builds_and_inspects_a_single_wheel_table(tmp_path, capsys):
    path = tmp_path / "wheel.nc"
    code = main(["build", "--wheel", "S1002", "--rail", "60E1", "--single-wheel", "--y", "-8:8:0.5", "--psi", "0:0:1",
                 "--phi", "-5:5:5", "--no-progress", "-o", str(path)])  # fmt: skip
    assert code == 0
    assert ct.open_table(path)["phi"].size == 3
    assert main(["inspect", str(path)]) == 0
    out = capsys.readouterr().out
    assert "phi -5.00 .. 5.00 mrad (3)" in out and "the left wheel, centre at track y 750.0 mm" in out
    assert main(["jumps", str(path), "--phi", "0"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 3 and all(line.startswith("phi   0.00 mrad") for line in lines)
    assert main(["conicity", str(path)]) == 2
    assert "needs a wheelset table" in capsys.readouterr().err
    assert main(["build", "--wheel", "S1002", "--rail", "60E1", "--phi", "0:1:1", "-o", str(tmp_path / "x.nc")]) == 2
    assert "add --single-wheel" in capsys.readouterr().err
