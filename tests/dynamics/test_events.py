"""Events of a run: wheel unloading and flange climb where the physics puts them, reported, and ending the run
where asked; an unloaded wheel has no contact geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

import contact_tables as ct
import dynamics
from dynamics import plots
from dynamics.simulation.run import event_lines
from dynamics.simulation.track import Curve, Straight, Track
from dynamics.vehicles.vehicle import load_preset

GRAVITY = 9.80665  # standard gravity [m s-2]
PRESET = load_preset("manchester-1")  # reference/dynamics-parameters.md, Manchester benchmark vehicle 1
#: examples/bogie_curve.toml at 150 m/s: a 300 m curve with 100 mm cant after 50 m of straight,
#: 50 m clothoids (the issue's case: it derails and the run said nothing).
FAST_CURVE = Track([Straight(50.0), Curve(radius=300.0, length=200.0, cant=0.1, transition=50.0), Straight(100.0)])
#: A 100 m curve with 150 mm cant taken at 4 m/s with friction 0.6: the cant excess loads the
#: inner wheels, whose saturated creep forces push the leading wheelset onto the outer flange.
TIGHT_CURVE = Track([Straight(10.0), Curve(radius=100.0, length=60.0, cant=0.15, transition=20.0)])


@pytest.fixture(scope="module")
def table():
    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    psi = np.round(np.arange(-6, 7) * 5e-3, 12)  # +-30 mrad: the bogie's yaw in the 100 m curve
    return dynamics.ContactTable.from_dataset(ct.build_table(assembly, psi=psi, progress=False))


@pytest.fixture(scope="module")
def bogie(table):
    return dynamics.presets.bogie("manchester-1", table)


@pytest.fixture(scope="module")
def fast(bogie):
    return dynamics.simulate(bogie, FAST_CURVE, speed=150.0, duration=1.0)


def _contact_half_distance(table) -> float:
    """Half the lateral distance of the centred wheelset's contact points (the load transfer's lever). [m]"""
    centred = table.lookup(0.0, 0.0)
    y_index = dynamics.FIELDS.index("contact_y")
    left, right = (centred["fields"][side, centred["active"][side], y_index] for side in (0, 1))
    return 0.5 * (left - right)


def _events(result) -> list[tuple[str, int, str]]:
    """(kind, wheelset, side) of every event of a run."""
    columns = (result[f"events_{name}"].values for name in ("kind", "wheelset", "side"))
    return [(str(kind), int(wheelset), str(side)) for kind, wheelset, side in zip(*columns, strict=True)]


def _quasi_static_unloading_onset(table, speed, x_wheelset):
    """When the inner (left) wheel's quasi-static load falls to 10 % of the static load (FAST_CURVE). [s]

    Derived here: the carried mass m (per axle) at its centre of gravity h above the rails,
    under the track frame's uncompensated lateral acceleration a = V^2 kappa - g sin(theta),
    moves m a h / (2 b) of load from the inner to the outer wheel, b the contact half
    distance. Over the clothoid kappa and the cant ramp linearly, sin(theta) = cant / 1.5 m.
    """
    mass = PRESET.wheelset_mass + PRESET.frame_mass / 2.0 + PRESET.car_body_mass / 4.0
    height = (PRESET.car_body_mass / 4.0 * PRESET.car_body_height + PRESET.frame_mass / 2.0 * PRESET.frame_height
              + PRESET.wheelset_mass * 0.46) / mass  # the axle's height: S1002's nominal radius  # fmt: skip
    static = mass * GRAVITY / 2.0
    transfer_per_ramp = mass * (speed**2 / 300.0 - GRAVITY * 0.1 / 1.5) * height / (2.0 * _contact_half_distance(table))
    ramp = 0.9 * static / transfer_per_ramp  # the clothoid's fraction where the load is 0.1 of the static
    return (50.0 + 50.0 * ramp - x_wheelset) / speed


def test_the_fast_curve_unloads_the_inner_wheels_where_the_load_transfer_says(fast, table):
    a = PRESET.half_wheelbase
    events = {(str(kind), int(wheelset), str(side)): i for i, (kind, wheelset, side) in enumerate(_events(fast))}
    unloaded = {event for event in events if event[0] == "wheel_unloading"}
    assert unloaded == {("wheel_unloading", 0, "left"), ("wheel_unloading", 1, "left")}  # the inner wheels
    assert fast.attrs["event"] == "none"  # reported, not stopped: stop_on is the user's choice
    static = PRESET.axle_mass * GRAVITY / 2.0
    load = fast["vertical_force"]
    for wheelset, x_wheelset in ((0, a), (1, -a)):
        i = events[("wheel_unloading", wheelset, "left")]
        onset = _quasi_static_unloading_onset(table, 150.0, x_wheelset)
        # The event begins at the first output row (0.01 s apart) at or after the quasi-static
        # onset, or one row earlier: the creep forces' vertical parts and the roll of the frame
        # move the load by a few kN against the 54 kN static one (~1 ms of the ramp here).
        start = float(fast["events_start"][i])
        assert math.ceil(onset / 0.01 - 1e-9) * 0.01 - 0.01 - 1e-9 <= start <= math.ceil(onset / 0.01) * 0.01 + 1e-9
        # From the records: every row from its start is below 10 % of the static load, the one
        # before is not, and it is reported 0.05 s later with the lowest load and the limit.
        one = load.sel(wheelset=wheelset, side="left")
        rows = (fast["time"] >= start - 1e-9) & (fast["time"] <= float(fast["events_time"][i]) + 1e-9)
        assert bool((one[rows] < 0.1 * static).all()) and float(one[np.argmax(rows.values) - 1]) >= 0.1 * static
        assert float(fast["events_time"][i]) == pytest.approx(start + 0.05, abs=1e-9)
        assert float(fast["events_value"][i]) == float(one[rows].min())
        assert float(fast["events_limit"][i]) == pytest.approx(0.1 * static, rel=1e-12)
        assert fast["events_unit"][i] == "N"


def test_a_run_told_to_stop_on_unloading_ends_there_with_the_same_rows(fast, bogie):
    stopped = dynamics.simulate(bogie, FAST_CURVE, speed=150.0, duration=1.0, stop_on=["wheel_unloading"])
    first = float(fast["events_time"].min())
    assert stopped.attrs["event"] == "wheel_unloading"
    assert stopped.attrs["event_time"] == pytest.approx(first, abs=1e-12)
    assert float(stopped["time"][-1]) == pytest.approx(first, abs=1e-12)  # the row that ended it is kept
    assert stopped.attrs["event_detail"] == str(stopped["events_detail"][0].item())
    rows = stopped.sizes["time"]
    for name in ("lateral_displacement", "vertical_force", "y_over_q"):
        np.testing.assert_array_equal(stopped[name].values, fast[name].values[:rows])


def test_an_unloaded_wheel_has_no_rolling_radius_and_the_plot_leaves_a_gap(fast):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    unloaded = fast["normal_force"] <= 0.0
    assert bool(unloaded.any())
    assert bool(fast["rolling_radius"].where(unloaded).isnull().all())
    assert float(fast["rolling_radius"].where(~unloaded).min()) > 0.4  # the loaded ones: S1002's radius ~0.46 m
    figure, ax = plt.subplots()
    plots.plot_rolling_radius(ax, fast, wheelset=0)
    drawn = np.concatenate([line.get_ydata() for line in ax.get_lines()])
    assert np.isnan(drawn).any() and np.nanmin(drawn) > 400.0  # [mm]
    plt.close(figure)


@pytest.fixture(scope="module")
def tight(bogie):
    return dynamics.simulate(bogie, TIGHT_CURVE, speed=4.0, duration=20.0, friction=0.6, output_step=0.01)


def _sliding_mean_ratio(result, wheelset, side, window=2.0):
    """Y/Q's mean over the rows of the last ``window`` metres, a wheel without load counting 0 (written here)."""
    one = result.sel(wheelset=wheelset, side=side)
    lateral, vertical = one["lateral_force"].values, one["vertical_force"].values
    ratio = np.divide(lateral, vertical, out=np.zeros_like(lateral), where=vertical > 0.0)
    distance = result["distance"].values
    means = np.full(distance.size, np.nan)
    for row in range(distance.size):
        if distance[row] - distance[0] >= window:  # a full window behind it
            inside = (distance >= distance[row] - window) & (np.arange(distance.size) <= row)
            means[row] = ratio[inside].mean()
    return means


def _nadal(table, side, mu):
    """Nadal's limit (tan d - mu) / (1 + mu tan d) (reference/dynamics-parameters.md (d)) at the
    steepest touching contact of the side's wheels."""
    delta = table.flange_angles()[0 if side == "left" else 1]
    return (math.tan(delta) - mu) / (1.0 + mu * math.tan(delta))


def test_the_tight_curve_flags_flange_climb_on_the_leading_outer_wheel(tight, table):
    nadal = _nadal(table, "right", 0.6)
    assert _events(tight) == [("flange_climb", 0, "right")]
    means = _sliding_mean_ratio(tight, 0, "right")
    first = int(np.argmax(np.nan_to_num(means, nan=-1.0) > nadal))
    assert means[first] > nadal and bool((np.nan_to_num(means[:first], nan=0.0) <= nadal).all())
    assert float(tight["events_time"][0]) == pytest.approx(float(tight["time"][first]), abs=1e-12)
    assert float(tight["events_value"][0]) == pytest.approx(means[first], rel=1e-12)
    assert float(tight["events_limit"][0]) == pytest.approx(nadal, rel=1e-12)
    assert float(tight["events_start"][0]) <= float(tight["time"][first]) - 2.0 / 4.0 + 0.01  # a 2 m window at 4 m/s
    # the other wheels stay below it over their windows
    for wheelset, side in ((0, "left"), (1, "left"), (1, "right")):
        assert np.nanmax(_sliding_mean_ratio(tight, wheelset, side)) <= _nadal(table, side, 0.6)
    # and the words say the same
    line = event_lines(tight)[0]
    assert line.startswith(f"flange climb: wheelset 0 right at t = {float(tight['time'][first]):.3f} s: ")
    assert f"Y/Q {means[first]:.3f} over the last 2 m, above Nadal's limit {nadal:.3f}" in line


def test_a_run_told_to_stop_on_flange_climb_ends_at_its_row(tight, bogie):
    stopped = dynamics.simulate(bogie, TIGHT_CURVE, speed=4.0, duration=20.0, friction=0.6, output_step=0.01,
                                stop_on=("flange_climb",))  # fmt: skip
    assert stopped.attrs["event"] == "flange_climb"
    assert stopped.attrs["event_time"] == pytest.approx(float(tight["events_time"][0]), abs=1e-12)
    assert stopped.attrs["event_distance"] == pytest.approx(4.0 * stopped.attrs["event_time"], rel=1e-12)
    np.testing.assert_array_equal(stopped["y_over_q"].values, tight["y_over_q"].values[: stopped.sizes["time"]])


def test_the_example_speed_has_no_events(bogie, table):
    # At 20 m/s the uncompensated acceleration is 20^2/300 - 9.81 * 0.1 / 1.5 = 0.68 m/s2: the
    # load transfer a h / (g b) is under 0.15 of the static load, far from unloading a wheel.
    a_nc = 20.0**2 / 300.0 - GRAVITY * 0.1 / 1.5
    assert a_nc * 1.5 / (GRAVITY * _contact_half_distance(table)) < 0.15  # h < 1.5 m
    result = dynamics.simulate(bogie, FAST_CURVE, speed=20.0, duration=10.0)
    assert result.sizes["events"] == 0 and event_lines(result) == []


def test_bad_event_options_name_the_option(bogie):
    with pytest.raises(ValueError, match=r"stop_on: unknown event 'derailment'; choose from wheel_unloading"):
        dynamics.simulate(bogie, speed=20.0, duration=0.1, stop_on=["derailment"])
    with pytest.raises(ValueError, match=r"unloading_fraction is of the static wheel load, in \[0, 1\); got 10"):
        dynamics.simulate(bogie, speed=20.0, duration=0.1, unloading_fraction=10)
    with pytest.warns(RuntimeWarning, match=r"the 2 m flange-climb window holds 1.3 rows; use output_step <= 0.0033 s"):
        dynamics.simulate(bogie, speed=150.0, duration=0.02, stop_on=["flange_climb"])
