"""The bogie frame's roll on the vertical suspension and the wheel loads it shifts.

Parameters: Manchester benchmark vehicle 1 (reference/dynamics-parameters.md (b): primary
vertical 1220 kN/m and 4 kN s/m per axlebox, secondary vertical 430 kN/m and 20 kN s/m per
side, anti-roll bar 940 kN m/rad, bogie Ixx 1722 kg m2, springs 1.0 m either side). The
expected values are the rigid-body statics and the one-degree-of-freedom roll oscillator of
those springs.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import contact_tables as ct
import dynamics
from dynamics.vehicles.vehicle import load_preset

TWIST = 3e-3  # cross level per metre of track (1 in 333), m/m


@pytest.fixture(scope="module")
def table():
    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    psi = np.round(np.arange(-4, 5) * 2.5e-3, 12)
    return dynamics.ContactTable.from_dataset(ct.build_table(assembly, psi=psi, progress=False))


def _without_roll(parameters):
    return dataclasses.replace(parameters, primary_vertical_stiffness=0.0)


def _without_lateral_levers(parameters):
    return dataclasses.replace(parameters, primary_lateral_height=0.0, secondary_lateral_height=0.0)


def test_frame_roll_mode_is_the_oscillator_of_the_vertical_springs(table):
    # Without the contact angle in the force directions and the spin creepage (the textbook
    # switches) the creepages are zero at the centred state, so the frame's roll changes no
    # force on the wheelsets to first order: the roll block of the linearisation is the frame on its springs,
    # I s^2 + (2 C_p + C_s) s + (2 K_p + K_s) = 0, and its roots are eigenvalues of the whole.
    # The lateral forces act at the frame's centre here (no lever arms: the next test has them).
    parameters = _without_lateral_levers(load_preset("manchester-1"))
    vehicle = dynamics.presets.bogie(parameters, table, with_contact_angle=False, with_spin=False)
    names = vehicle.state_names
    angle, rate = names.index("frame_roll_angle"), names.index("frame_roll_rate")
    half, secondary_half = parameters.primary_half_spacing, parameters.secondary_half_spacing
    stiffness = 2 * (2 * parameters.primary_vertical_stiffness * half**2) + (
        2 * parameters.secondary_vertical_stiffness * secondary_half**2 + parameters.anti_roll_stiffness
    )
    damping = 2 * (2 * parameters.primary_vertical_damping * half**2) + (
        2 * parameters.secondary_vertical_damping * secondary_half**2
    )
    inertia = parameters.frame_roll_inertia
    matrix = dynamics.jacobian(vehicle, 40.0, creep="kalker_linear")
    assert matrix[rate, angle] == pytest.approx(-stiffness / inertia, rel=1e-6)
    assert matrix[rate, rate] == pytest.approx(-damping / inertia, rel=1e-6)
    others = [n for n in range(len(names)) if n not in (angle, rate)]
    coupling = np.abs(matrix[np.ix_(others, [angle, rate])]).max(axis=1)
    assert np.all(coupling <= 1e-12 * np.abs(matrix[others]).max(axis=1))  # zero up to rounding
    roots = np.roots([inertia, damping, stiffness])
    values = np.linalg.eigvals(matrix)
    for root in roots:
        assert np.min(np.abs(values - root)) < 1e-6 * abs(root)


def test_lateral_springs_roll_the_frame_through_their_lever_arms(table):
    # The primary lateral springs act d_p = 0.6 - 0.46 m below the frame's centre of gravity,
    # the secondary ones d_s = 0.8275 - 0.6 m above it (reference/dynamics-parameters.md (b),
    # CRH heights). Their energy (k/2) (y_w - y_f - d_p phi)^2 per axlebox and
    # (k_s/2) (y_f - d_s phi - y_c)^2 per side adds these terms to the linearisation between
    # the frame's roll phi and the lateral motions (rigid-body statics), the same both ways,
    # and changes no other entry. Against the same bogie with the forces at the frame's centre.
    parameters = load_preset("manchester-1")
    d_p, d_s = parameters.frame_height - 0.46, 0.8275 - parameters.frame_height
    assert (parameters.primary_lateral_arm, parameters.secondary_lateral_arm) == pytest.approx((d_p, d_s), rel=1e-12)
    matrices = [
        dynamics.jacobian(dynamics.presets.bogie(preset, table), 40.0, creep="kalker_linear")
        for preset in (parameters, _without_lateral_levers(parameters))
    ]
    change = matrices[0] - matrices[1]
    names = dynamics.presets.bogie(parameters, table).state_names
    angle, rate = names.index("frame_roll_angle"), names.index("frame_roll_rate")
    k_p, c_p = parameters.primary_lateral_stiffness, parameters.primary_lateral_damping
    k_s, c_s = parameters.secondary_lateral_stiffness, parameters.secondary_lateral_damping
    inertia, frame_mass = parameters.frame_roll_inertia, parameters.frame_mass
    body_mass, wheelset_mass = parameters.car_body_mass / 2, parameters.wheelset_mass
    stiffness, damping = -4 * k_p * d_p + 2 * k_s * d_s, -4 * c_p * d_p + 2 * c_s * d_s  # frame lateral - roll
    expected = {  # (row, column): change of the entry; rows are the accelerations
        (rate, angle): -(4 * k_p * d_p**2 + 2 * k_s * d_s**2) / inertia,
        (rate, rate): -(4 * c_p * d_p**2 + 2 * c_s * d_s**2) / inertia,
        (rate, names.index("frame_lateral_displacement")): stiffness / inertia,
        (rate, names.index("frame_lateral_velocity")): damping / inertia,
        (names.index("frame_lateral_velocity"), angle): stiffness / frame_mass,
        (names.index("frame_lateral_velocity"), rate): damping / frame_mass,
        (rate, names.index("body_lateral_displacement")): -2 * k_s * d_s / inertia,
        (rate, names.index("body_lateral_velocity")): -2 * c_s * d_s / inertia,
        (names.index("body_lateral_velocity"), angle): -2 * k_s * d_s / body_mass,
        (names.index("body_lateral_velocity"), rate): -2 * c_s * d_s / body_mass,
    }
    for w in range(2):
        for kind, spring in (("displacement", k_p), ("velocity", c_p)):
            expected[rate, names.index(f"lateral_{kind}_{w}")] = 2 * spring * d_p / inertia
        expected[names.index(f"lateral_velocity_{w}"), angle] = 2 * k_p * d_p / wheelset_mass
        expected[names.index(f"lateral_velocity_{w}"), rate] = 2 * c_p * d_p / wheelset_mass
    for (row, column), value in expected.items():
        assert change[row, column] == pytest.approx(value, rel=1e-6), (names[row], names[column])
        change[row, column] = 0.0
    assert np.all(np.abs(change) <= 1e-9 * np.abs(matrices[1]).max(axis=1, keepdims=True))  # nothing else


def test_lateral_forces_roll_the_frame_only_away_from_the_steady_curve(table):
    # On a curve the track's lateral acceleration a loads the primary with (m_f + m_b) a and
    # the secondary with m_b a; that overturning moment is in the wheel loads' quasi-static
    # transfer, so the lever arms count the forces from those values (no double count). The
    # frame's roll acceleration then changes by d_p m_f y_f'' + (d_p + d_s) m_b y_c'' over its
    # inertia (the frame's and body's lateral accelerations relative to the track; the lateral
    # force balances of frame and body), at any state with the frame level (no roll moving
    # the springs' points).
    from dynamics._kernels.vehicles import models
    from dynamics.simulation.inputs import kernel_inputs

    track = dynamics.Track([dynamics.Curve(radius=-600.0, length=400.0, cant=0.15)])
    parameters = load_preset("manchester-1")
    names = dynamics.presets.bogie(parameters, table).state_names
    state = np.zeros(len(names))
    rng = np.random.default_rng(5)
    for name, scale in (("lateral_displacement", 2e-3), ("yaw_angle", 1e-3), ("lateral_velocity", 0.02)):
        for index in [n for n, full in enumerate(names) if full.startswith(name)]:
            state[index] = rng.uniform(-scale, scale)
    derivatives = []
    for preset in (parameters, _without_lateral_levers(parameters)):
        model = kernel_inputs(dynamics.presets.bogie(preset, table), track, "polach", 0.3, 400.0)
        dx = np.zeros(len(names))
        candidates, wheels = np.zeros((2, 2, table.candidates, 10)), np.zeros((2, 2, 5))
        assert models.right_hand_side(model, 0.0, state, dx, 200.0, 30.0, 0.0, candidates, wheels) == 0
        derivatives.append(dx)
    with_levers, without = derivatives
    rate = names.index("frame_roll_rate")
    frame, body = with_levers[names.index("frame_lateral_velocity")], with_levers[names.index("body_lateral_velocity")]
    d_p, d_s = parameters.primary_lateral_arm, parameters.secondary_lateral_arm
    moment = d_p * parameters.frame_mass * frame + (d_p + d_s) * parameters.car_body_mass / 2 * body
    assert with_levers[rate] - without[rate] == pytest.approx(moment / parameters.frame_roll_inertia, rel=1e-9)
    others = [n for n in range(len(names)) if n != rate]
    np.testing.assert_array_equal(with_levers[others], without[others])  # the level frame moves no spring point


def test_track_twist_shifts_the_wheel_loads_through_the_primary_springs(table):
    # A bogie centred on a track whose cross level rises TWIST per metre, frame level with the
    # track at its centre: each wheelset sits on the track's roll at its axle, theta_w, so its
    # primary springs take the moment K_p (theta_w - theta_c) (K_p = 2 k_z b1^2) and its wheels
    # carry -+ K_p (theta_c - theta_w) / (2 b) more than without the springs (rigid-body
    # statics): the leading left and trailing right wheels gain, the others lose.
    distance = np.array([-10.0, 10.0])
    irregularities = dynamics.Irregularities(distance, np.zeros(2), TWIST * distance)
    track = dynamics.Track([dynamics.Straight(100.0)], irregularities=irregularities)
    parameters = load_preset("manchester-1")
    loads = {}
    for label, preset in (("with", parameters), ("without", _without_roll(parameters))):
        vehicle = dynamics.presets.bogie(preset, table)
        result = dynamics.simulate(vehicle, track, speed=1.0, duration=0.01, progress=False)
        loads[label] = result["vertical_force"].values[0]  # at t = 0: (wheelset, side)
    samples, start, step = track.sampled(end=10.0)
    grid = start + step * np.arange(samples.shape[0])
    a = parameters.half_wheelbase
    theta = np.interp([a, 0.0, -a], grid, samples[:, 1])  # leading axle, centre, trailing axle
    half_distance = vehicle.wheelset_geometry(0).contact_half_distance
    primary = 2 * parameters.primary_vertical_stiffness * parameters.primary_half_spacing**2
    for w, theta_w in ((0, theta[0]), (1, theta[2])):
        gain = primary * (theta_w - theta[1]) / (2 * half_distance)
        expected = np.array([gain, -gain])
        np.testing.assert_allclose(loads["with"][w] - loads["without"][w], expected, rtol=1e-6)
    assert loads["with"][0, 0] > loads["without"][0, 0] and loads["with"][1, 0] < loads["without"][1, 0]
    assert loads["with"].sum() == pytest.approx(loads["without"].sum(), rel=1e-9)  # only shifted


def test_a_rolling_frame_needs_its_roll_inertia():
    with pytest.raises(ValueError, match="frame_roll_inertia must be > 0 with primary_vertical_stiffness"):
        dataclasses.replace(load_preset("manchester-1"), frame_roll_inertia=0.0)
    assert _without_roll(load_preset("manchester-1")).primary_roll_stiffness == 0.0
