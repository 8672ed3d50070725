"""Manchester benchmark vehicle 1 bogie on S1002 / 60E1 1:40: hunting, critical speeds, curving, events.

Parameters: reference/dynamics-parameters.md (b). The figures these tests produce are
reported in the issue note; the tests check what must hold whatever the figures are.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import contact_tables as ct
import dynamics


@pytest.fixture(scope="module")
def table():
    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    psi = np.round(np.arange(-6, 7) * 2.5e-3, 12)  # +-15 mrad: enough for the bogie's yaw in a 300 m curve
    return dynamics.ContactTable.from_dataset(ct.build_table(assembly, psi=psi, progress=False))


@pytest.fixture(scope="module")
def bogie(table):
    return dynamics.presets.bogie("manchester-1", table)


def test_linear_critical_speed_is_where_the_least_damped_mode_crosses_zero(bogie):
    stability = dynamics.linear_stability(bogie, np.arange(40.0, 121.0, 20.0))
    critical = stability.attrs["linear_critical_speed"]
    assert 40.0 < critical < 120.0
    # least_damping leaves out the zero modes (the two spins' difference on a rigid axle:
    # its eigenvalue is 0 up to rounding, of either sign)
    assert dynamics.least_damping(bogie, critical - 2.0) < 0.0 < dynamics.least_damping(bogie, critical + 2.0)


def test_nonlinear_critical_speed_converges_in_ramp_rate(bogie):
    # Must show (issue 5): within 2 % between two ramp rates a factor 4 apart.
    result = dynamics.critical_speed(bogie, start_speed=70.0, end_speed=35.0, deceleration=1.0, progress=False)
    fast, slow = result.attrs["nonlinear_critical_speed_per_ramp"]
    assert result.attrs["ramp_rates"] == [1.0, 0.25]
    assert np.isfinite(fast) and np.isfinite(slow)
    assert abs(fast - slow) / slow < 0.02
    # The bifurcation diagram holds the limit-cycle branch above the critical speed.
    amplitude = result["amplitude"].sel(ramp=0.25)
    speed = result["speed"].sel(ramp=0.25)
    assert float(amplitude.where(speed > slow + 2.0).min()) >= result.attrs["threshold"]
    assert float(amplitude.where(speed < slow - 2.0).max()) < result.attrs["threshold"]


def test_a_ramp_that_misses_the_critical_speed_says_which_way(bogie):
    # The nonlinear critical speed of this bogie on this table is 50.3 m/s at 1 m/s2 (the table
    # examples/critical_speed.toml builds; docs/validation.md, "The examples (`make demo`)"):
    # a ramp wholly below it finds no limit cycle, one wholly above it still hunts at its end.
    # Neither has a critical speed, and each says which way it lies.
    below = dynamics.critical_speed(bogie, start_speed=45.0, end_speed=40.0, check_ramp=False, progress=False)
    above = dynamics.critical_speed(bogie, start_speed=70.0, end_speed=60.0, check_ramp=False, progress=False)
    assert below.attrs["ramp_findings"] == dynamics.analyses.stability.NO_LIMIT_CYCLE
    assert above.attrs["ramp_findings"] == dynamics.analyses.stability.HUNTING_TO_THE_END
    assert np.isnan(below.attrs["nonlinear_critical_speed"]) and np.isnan(above.attrs["nonlinear_critical_speed"])


def _curve_run(bogie, radius):
    track = dynamics.Track([dynamics.Straight(50.0), dynamics.Curve(radius=radius, length=200.0, cant=0.1,
                                                                    transition=50.0)])  # fmt: skip
    result = dynamics.simulate(bogie, track, speed=20.0, duration=15.0)
    assert result.attrs["event"] == "none"
    return result.isel(time=np.searchsorted(result["distance"].values, 250.0))  # mid-arc


def test_bogie_in_a_300_m_curve_flanges_on_the_leading_outer_wheel(bogie):
    left = _curve_run(bogie, 300.0)  # a left curve: the right rail is the outer one
    flange = left["flange_contact"].values  # (wheelset, side)
    assert flange[0, 1] and not flange[0, 0] and not flange[1].any()
    assert left["lateral_displacement"].values[0] < -5e-3  # out to the outer (right) rail
    attack = float(left["yaw_angle"][0])
    assert attack < 0.0  # nose towards the outer rail
    assert float(left["y_over_q"][0, 1]) < float(left["nadal_limit"][0, 1])
    # The same curve to the right is its mirror image (conventions.md signs).
    right = _curve_run(bogie, -300.0)
    np.testing.assert_allclose(right["lateral_displacement"], -left["lateral_displacement"], atol=1e-6)
    np.testing.assert_allclose(right["yaw_angle"], -left["yaw_angle"], atol=1e-6)
    assert right["flange_contact"].values[0, 0]


def test_leaving_the_table_stops_the_run_and_keeps_the_results(bogie, tmp_path):
    # A leading wheelset hit sideways at 2 m/s on its flange climbs out of the +-12 mm table:
    # 1813 kg at 2 m/s carry 3.6 kJ; the flange's Q tan(70 deg) ~ 150 kN over the last mm takes 150 J.
    initial = {"lateral_displacement_0": 0.008, "lateral_velocity_0": 2.0}
    result = dynamics.simulate(bogie, speed=30.0, duration=2.0, initial=initial)
    assert result.attrs["event"] == "left_table"
    assert 0.0 <= result.attrs["event_time"] < 2.0
    assert result.sizes["time"] >= 1 and np.isfinite(result["lateral_displacement"]).all()
    # It says which wheelset left by which coordinate, how far, and the table's range.
    detail = result.attrs["event_detail"]
    top = bogie.table.y[-1] * 1e3
    assert detail.startswith(f"wheelset 0 at t = {result.attrs['event_time']:.3f} s: y = ")
    assert f"outside the contact table's range [{-top:.4f}, {top:.4f}] mm" in detail
    value, excess = re.search(r"y = (-?[\d.]+) mm is ([\d.]+) um outside", detail).groups()
    assert float(value) >= top and float(excess) > 0.0
    path = dynamics.write_result(result, tmp_path / "run.nc")
    assert path.exists() and not list(tmp_path.glob(".*.tmp"))


def test_bad_input_names_the_option(bogie):
    with pytest.raises(ValueError, match="unknown creep law 'coulomb'"):
        dynamics.simulate(bogie, speed=30.0, duration=1.0, creep="coulomb")
    with pytest.raises(ValueError, match="unknown initial state 'roll'"):
        dynamics.simulate(bogie, speed=30.0, duration=1.0, initial={"roll": 0.01})
    with pytest.raises(ValueError, match="speed ramp reaches"):
        dynamics.simulate(bogie, speed=30.0, duration=10.0, acceleration=-5.0)


@pytest.mark.parametrize(("psi", "start"), [(0.0, 5.9e-3), (-8.05e-3, 5.9e-3), (-2.5e-3, 0.0), (11e-3, 4.7e-3)])
def test_wheel_forces_are_continuous_through_the_jumps(table, psi, start):
    # A step in the force as the wheelset crosses a contact jump would make it chatter on the
    # jump (it did, in a 300 m curve, before the branches leaving a jump cell were continued).
    # Continuity test: halving the sampling step halves the largest step of a continuous
    # function (Lipschitz), while a discontinuity keeps it.
    from dynamics.simulation.run import lateral_contact_force

    vehicle = dynamics.presets.wheelset("manchester-1", table)

    def largest_step(spacing):
        force = lateral_contact_force(vehicle, np.arange(start, start + 0.7e-3, spacing), psi, 20.0)
        assert np.isfinite(force).all()
        return np.abs(np.diff(force)).max()

    assert largest_step(0.5e-6) / largest_step(1e-6) < 0.7
