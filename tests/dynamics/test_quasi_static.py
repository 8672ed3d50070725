"""``dynamics.quasi_static`` and ``wheelrail quasi-static``: a wheelset's contact held at each lateral displacement.

References: the simulation's own record of the same state (its first output row: the
quasi-static contact comes from the same kernels), the mirror symmetry of a symmetric
wheelset on symmetric rails, the vertical equilibrium of the wheel loads (DESIGN.md section
6: the vertical components of the normal and creep forces carry each wheel's load) and
Nadal's formula (reference/dynamics-parameters.md section (d)).
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

import contact_tables as ct
import dynamics
from dynamics.analyses.quasi_static import quasi_static
from dynamics.cli import main
from dynamics.simulation.run import nadal_limit

ASSEMBLY = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
YAW = 0.005  # nose to the left, into the left rail [rad]


@pytest.fixture(scope="module")
def vehicle():
    psi = np.array([-YAW, 0.0, YAW])
    table = dynamics.ContactTable.from_dataset(ct.build_table(ASSEMBLY, psi=psi, progress=False))
    return dynamics.presets.wheelset("manchester-1", table)


def test_it_is_what_a_simulation_records_for_the_same_state(vehicle):
    # A run's first row holds the contact at its initial state: at rest in the moving frame,
    # the wheels at rolling speed, as quasi_static holds the wheelset.
    start = {"lateral_displacement": 0.004, "yaw_angle": YAW}
    run = dynamics.simulate(vehicle, speed=25.0, duration=0.01, initial=start, progress=False).isel(time=0)
    held = quasi_static(vehicle, start["lateral_displacement"], YAW, speed=25.0).isel(y=0)
    for name in ("normal_force", "creep_force_x", "creep_force_y", "creepage_y", "contact_angle", "lateral_force",
                 "vertical_force", "y_over_q", "dissipated_power"):  # fmt: skip
        np.testing.assert_allclose(held[name], run[name].isel(wheelset=0), rtol=1e-12, atol=1e-9, err_msg=name)


def test_a_symmetric_wheelset_gives_mirrored_wheels(vehicle):
    ys = np.linspace(-0.008, 0.008, 33)
    plus, minus = quasi_static(vehicle, ys, YAW), quasi_static(vehicle, -ys, -YAW)
    for name in ("lateral_force", "vertical_force", "y_over_q", "flange_angle", "dissipated_power"):
        np.testing.assert_allclose(plus[name].sel(side="left"), minus[name].sel(side="right"), rtol=1e-6,
                                   atol=1e-6, err_msg=name)  # fmt: skip


def test_the_wheel_loads_are_carried(vehicle):
    # The roll moment moves load between the wheels; their sum is the two static wheel loads.
    ys = np.linspace(-0.009, 0.009, 91)
    result = quasi_static(vehicle, ys, YAW)
    wheel_load = vehicle.kernel_parameters(0.3).wheel_load
    np.testing.assert_allclose(result["vertical_force"].sum("side"), 2.0 * wheel_load, rtol=1e-9)


def test_the_load_passes_from_tread_to_flange_and_nadal_is_given_while_flanging(vehicle):
    ys = np.array([0.0, 0.004, 0.008])
    result = quasi_static(vehicle, ys, YAW).sel(side="left")
    # One loaded contact at each of these poses: the table's touching one, on the tread at 0
    # and 4 mm and on the flange at 8 mm.
    assert ((result["normal_force"] > 0).sum("candidate") == 1).all()
    loaded = result["contact_angle"].where(result["normal_force"] > 0).max("candidate")
    touching = [vehicle.table.touching(y, YAW)["contact_angle"][0] for y in ys]
    np.testing.assert_allclose(loaded, touching, rtol=1e-12)
    flanging = result["flange_contact"].values
    assert flanging.tolist() == [False, False, True]
    flange_angle = vehicle.table.flange_angles()[0]
    assert float(result["nadal_limit"].sel(y=0.008)) == pytest.approx(nadal_limit(flange_angle, 0.3), rel=1e-12)
    assert np.isnan(result["nadal_limit"].sel(y=0.0))


def test_a_pose_outside_the_table_is_refused_with_the_range(vehicle):
    with pytest.raises(dynamics.OutOfTableRangeError, match=r"1 of 2 poses: y = 13.0000 mm is 1000 um outside"):
        quasi_static(vehicle, [0.0, 0.013], 0.0)
    with pytest.raises(ValueError, match="speed must be > 0"):
        quasi_static(vehicle, 0.0, 0.0, speed=0.0)


CONFIG = """
[vehicle]
model = "wheelset"
preset = "manchester-1"

[contact]
creep = "polach"
friction = 0.3

[contact.assembly]
wheel = "S1002"
rail = "60E1"
inclination = 0.025

[contact.grid]
y = {min = -0.012, max = 0.012, step = 0.0002}
psi = {min = -0.005, max = 0.005, step = 0.005}

[run]
speed = 30.0
duration = 1.0
"""


def test_the_command_writes_the_results_and_a_plot_and_sums_them_up(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("WHEELRAIL_CACHE", str(tmp_path / "cache"))
    config = tmp_path / "run.toml"
    config.write_text(CONFIG)
    output, plot = tmp_path / "held.nc", tmp_path / "held.png"
    assert main(["quasi-static", str(config), "--y", "-8:8:0.5", "--yaw", "5", "-o", str(output), "--plot",
                 str(plot), "--no-progress"]) == 0  # fmt: skip
    result = xr.open_dataset(output)
    assert result.sizes["y"] == 33 and result.attrs["yaw_angle"] == pytest.approx(YAW)
    assert result.attrs["speed"] == 30.0  # the config's [run] speed
    assert plot.stat().st_size > 10_000
    out = capsys.readouterr().out
    assert "left wheel: max Y/Q" in out and "flange contact from y = " in out
    assert "right wheel" in out and "yawed away from its rail" in out
    assert main(["quasi-static", str(config), "--y", "-8:14:0.5", "--no-progress"]) == 2
    assert "y = 12.5000 mm is 500 um outside" in capsys.readouterr().err
