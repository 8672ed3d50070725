"""The articulated bogie (the seed paper's BA) on single-wheel tables.

References: the wheelset table of the same profiles translated without roll (EN 15302's
mode, whose wheels sit at (y, 0, 0)) for the packed single-wheel table; the model's own
kinematic definition (``dynamics._kernels.vehicles.models._articulated``) for the wheel poses; and,
for the straight-track behaviour, the paper's finding that a small change of the linkage
re-stabilises the bogie (measured here, frozen tram preset: steering gain 0 flanges most of
the time on a straight with irregularities, -0.5 keeps the wheel pairs parallel and runs on
the treads).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import contact_tables as ct
import dynamics
from dynamics import FIELDS
from dynamics.analyses.stability import least_damping
from dynamics.errors import TableMismatchError
from dynamics.simulation.track import Irregularities, rational_psd
from dynamics.vehicles.vehicle import load_preset

TRAM = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40, nominal_radius=0.30)
Y = np.round(np.arange(-120, 121) * 1e-4, 12)
PSI = np.round(np.arange(-4, 5) * 1e-2, 12)


@pytest.fixture(scope="module")
def wheel_table():
    return dynamics.ContactTable.from_dataset(ct.build_single_wheel_table(TRAM, Y, PSI, [0.0], progress=False))


def test_packed_single_wheel_table_is_a_pair_of_wheels_without_common_roll(wheel_table):
    # At zero yaw a wheelset translated without roll puts each wheel at (y, 0, 0): its table
    # and the single-wheel table packed as a pair (side 1 the mirror) agree on both sides,
    # between the nodes and through the jumps.
    translated = dynamics.ContactTable.from_dataset(
        ct.build_table(dataclasses.replace(TRAM, solve_roll=False), Y, PSI, progress=False)
    )
    zero = int(np.flatnonzero(PSI == 0.0)[0])
    for side in range(2):  # the two scans bisect each jump on their own, to the 1 um jump tolerance
        count = wheel_table.njumps[zero, side]
        assert count == translated.njumps[zero, side] > 0
        np.testing.assert_allclose(np.sort(wheel_table.jumps[zero, side, :count, 0]),
                                   np.sort(translated.jumps[zero, side, :count, 0]), atol=1e-6)  # fmt: skip
    queries = np.linspace(-0.0115, 0.0115, 401)
    pair = wheel_table.touching_many(queries, np.zeros(queries.size))
    wheelset = translated.touching_many(queries, np.zeros(queries.size))
    jumps = [wheel_table.jumps[zero, side, : wheel_table.njumps[zero, side], 0] for side in range(2)]
    step = Y[1] - Y[0]
    for name in ("rolling_radius", "s_wheel", "contact_angle", "contact_y"):
        for side in range(2):
            got, want = pair[name][:, side], wheelset[name][:, side]
            in_jump_cell = np.any(np.abs(queries[:, None] - jumps[side][None, :]) < step, axis=1)
            np.testing.assert_allclose(got[~in_jump_cell], want[~in_jump_cell], atol=1e-12, err_msg=name)
            # in a jump's cell the two jump positions (within 1 um) weigh the nodes: a shift of
            # the jump by 2 um moves a value by at most its slope times that
            slope = np.abs(np.gradient(got, queries))
            assert np.all(np.abs(got - want)[in_jump_cell] <= 2e-6 * slope[in_jump_cell] + 1e-12), name
    for y in (-0.0063, 0.0002, 0.0071):
        heights = wheel_table.lookup(y, 0.0)["vertical_displacement"]
        np.testing.assert_allclose(heights, translated.lookup(y, 0.0)["vertical_displacement"], atol=1e-12)
    # The candidates that do not touch, branches beginning or ending between nodes included:
    # each side's shares weighted by the sharing weights agree, away from the jumps' cells and
    # from 2 um around where either table records a branch's end (each bisects it to 1 um).
    ends = np.concatenate([t.ends[:, zero, :, :, 0].ravel() for t in (wheel_table, translated)])
    ends = ends[np.isfinite(ends)]
    assert ends.size > 0
    weight = FIELDS.index("sharing_weight")
    for y in queries:
        if np.any(np.abs(y - ends) < 2e-6) or any(np.any(np.abs(y - j) < step) for j in jumps):
            continue
        got, want = wheel_table.lookup(y, 0.0), translated.lookup(y, 0.0)
        for side in range(2):
            shares = [float((r["valid"][side] * r["fields"][side, :, weight]).sum()) for r in (got, want)]
            assert shares[0] == pytest.approx(shares[1], abs=1e-9), (y, side)


def test_models_and_tables_must_match(wheel_table):
    wheelset_table = dynamics.ContactTable.from_dataset(ct.build_table(TRAM, Y[::10], PSI, progress=False))
    with pytest.raises(TableMismatchError, match="articulated model takes a single-wheel table"):
        dynamics.presets.articulated("tram-bogie", wheelset_table)
    with pytest.raises(TableMismatchError, match="bogie model takes a wheelset table"):
        dynamics.presets.bogie("tram-bogie", wheel_table)
    lopsided = ct.build_single_wheel_table(TRAM, Y[100:], PSI, [0.0], progress=False)
    with pytest.raises(TableMismatchError, match="symmetric about 0"):
        dynamics.ContactTable.from_dataset(lopsided)
    rolled = ct.build_single_wheel_table(TRAM, Y[::20], PSI, [-0.01, 0.01], progress=False)
    with pytest.raises(TableMismatchError, match="no phi = 0 layer"):
        dynamics.ContactTable.from_dataset(rolled)


def test_each_wheel_takes_its_own_pose_from_the_half_frames_and_the_linkage(wheel_table):
    # Half-frames at +-a turned by psi_F and psi_R about the articulation point P: a wheel of
    # the front pair yaws by psi_F + g alpha, the rear by psi_R - g alpha (alpha = psi_F - psi_R),
    # and its centre, e from the frame's axis, moves by x_w sin(psi) + e (cos(psi) - 1).
    gain = 0.3
    parameters = dataclasses.replace(load_preset("tram-bogie"), steering_gain=gain)
    vehicle = dynamics.presets.articulated(parameters, wheel_table)
    y_p, psi_front, psi_rear = 2e-3, 10e-3, -5e-3
    names = vehicle.state_names
    state = np.zeros(len(names))
    state[names.index("articulation_lateral_displacement")] = y_p
    state[names.index("yaw_angle_0")] = psi_front
    state[names.index("yaw_angle_1")] = psi_rear
    result = dynamics.simulate(vehicle, speed=8.0, duration=0.002, initial=dict(zip(names, state, strict=True)),
                               output_step=0.001, progress=False)  # fmt: skip
    first = result.isel(time=0)
    alpha = psi_front - psi_rear
    a = parameters.half_wheelbase
    e = vehicle.wheelset_geometry(0).wheel_centre_offset
    assert float(first["articulation_angle"]) == pytest.approx(alpha, abs=1e-15)
    for pair, (x_w, psi_f, steer) in enumerate(((a, psi_front, gain * alpha), (-a, psi_rear, -gain * alpha))):
        for side, e_w in ((0, e), (1, -e)):
            y_w = y_p + x_w * psi_f + e_w * (math.cos(psi_f) - 1.0)
            expected = wheel_table.touching(y_w, psi_f + steer)
            loaded = int(np.argmax(first["normal_force"].isel(wheelset=pair, side=side).values))
            got = first.isel(wheelset=pair, side=side, candidate=loaded)
            assert float(got["rolling_radius"]) == pytest.approx(expected["rolling_radius"][side], abs=1e-9)
            assert float(got["s_wheel"]) == pytest.approx(expected["s_wheel"][side], abs=1e-9)
        # the pair's lateral displacement is its point on the half-frame's axis
        assert float(first["lateral_displacement"].isel(wheelset=pair)) == pytest.approx(y_p + x_w * psi_f, abs=1e-15)


def test_a_linkage_that_keeps_the_wheel_pairs_parallel_restabilises_it(wheel_table):
    # The paper's question: with the preset's linkage (steering gain 0) the bogie diverges on
    # straight track and runs on its flanges; a gain of -1/2 turns the wheel pairs by
    # (1 + 2 g) alpha = 0 relative to each other (parallel, as on a rigid bogie) and the
    # treads keep it centred. Measured (200 m, 8 m/s, 1.7 mm rms alignment): least damping
    # 4.1 and 0.40 s-1 (the linear motion still grows, slowly; FASTSIM gives 4.3 and 0.37);
    # flanging 83 % and none of the time.
    irregularities = Irregularities.from_psd(220.0, rational_psd(1.5e-7, 0.8246, 0.0206), seed=1)
    track = dynamics.Track([dynamics.Straight(200.0)], irregularities=irregularities)
    flanging, damping = {}, {}
    for gain in (0.0, -0.5):
        parameters = dataclasses.replace(load_preset("tram-bogie"), steering_gain=gain)
        vehicle = dynamics.presets.articulated(parameters, wheel_table)
        damping[gain] = least_damping(vehicle, 8.0)
        result = dynamics.simulate(vehicle, track, speed=8.0, duration=24.0, initial={"lateral_displacement": 2e-3},
                                   progress=False)  # fmt: skip
        assert result.attrs["event"] == "none"
        flanging[gain] = float(result["flange_contact"].any(("wheelset", "side")).mean())
        if gain == -0.5:
            yaw = result["yaw_angle"].values
            alpha = result["articulation_angle"].values
            wheel_yaw_difference = (yaw[:, 0] + gain * alpha) - (yaw[:, 1] - gain * alpha)
            assert np.abs(wheel_yaw_difference).max() < 1e-12
    assert damping[0.0] > 1.0 and damping[-0.5] < 0.2 * damping[0.0]
    assert flanging[0.0] > 0.5 and flanging[-0.5] < 0.05


def test_a_wheel_pair_that_leaves_its_table_is_named(wheel_table):
    # Thrown sideways at 2 m/s from 8 mm, the wheel pairs climb out of the +-12 mm table
    # within 3 ms; the run stops and says which pair's lookup ended it (the run's last failed
    # one), by which coordinate and how far.
    vehicle = dynamics.presets.articulated(load_preset("tram-bogie"), wheel_table)
    thrown = {"lateral_displacement": 0.008, "lateral_velocity": 2.0}
    result = dynamics.simulate(vehicle, speed=8.0, duration=0.5, initial=thrown, progress=False)
    assert result.attrs["event"] == "left_table"
    detail = result.attrs["event_detail"]
    pair, rest = detail.removeprefix("wheel pair ").split(" at t = ", 1)
    assert pair in ("0", "1") and rest.startswith(f"{result.attrs['event_time']:.3f} s: y = ")
    assert "range [-12.0000, 12.0000] mm" in detail and "[contact.grid] y" in detail
    value, excess = detail.split("y = ")[1].split(" um outside")[0].split(" mm is ")
    assert float(value) >= 12.0 and float(excess) > 0.0
