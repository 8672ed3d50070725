"""Wheelset model on tables: kinematic oscillation, textbook eigenvalues, curving.

Parameter set: Manchester benchmark vehicle 1 (reference/dynamics-parameters.md (b)), with
its suspension softened or removed where a test needs it.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

import contact_tables as ct
import dynamics
import profiles_db
from dynamics.vehicles.vehicle import load_preset

CONE = 0.05  # cone slope of the kinematic-oscillation wheel [1]


@pytest.fixture(scope="module")
def cone_table():
    """A 1:20 cone on a 300 mm circular rail head, upright: one contact per wheel, contact angle ~ the cone's."""
    assembly = ct.Assembly(wheel=profiles_db.load("cone", tan_gamma=CONE), rail=profiles_db.load("circle-rail-R300"),
                           inclination=0.0)  # fmt: skip
    y = np.round(np.arange(-40, 41) * 1e-4, 12)
    psi = np.round(np.arange(-4, 5) * 2.5e-3, 12)
    return dynamics.ContactTable.from_dataset(ct.build_table(assembly, y=y, psi=psi, progress=False))


def _centred_geometry(table):
    """Rolling radius r0, contact half distance b, conicity lambda = d(delta r)/dy / 2 and contact angle at y = 0."""
    h = 1e-4
    at = table.touching_many(np.array([-h, 0.0, h]), np.zeros(3))
    radius = at["rolling_radius"]
    conicity = ((radius[2, 0] - radius[2, 1]) - (radius[0, 0] - radius[0, 1])) / (4 * h)
    half_distance = 0.5 * (at["contact_y"][1, 0] - at["contact_y"][1, 1])
    return radius[1].mean(), half_distance, conicity, at["contact_angle"][1, 0]


def _free_wheelset(table, **options):
    """Manchester wheelset with (almost) no primary suspension: free kinematic motion."""
    parameters = dataclasses.replace(load_preset("manchester-1"), primary_lateral_stiffness=1.0,
                                     primary_lateral_damping=0.0, primary_longitudinal_stiffness=1.0,
                                     primary_longitudinal_damping=0.0)  # fmt: skip
    return dynamics.presets.wheelset(parameters, table, **options)


def _wavelengths(result):
    """Distances between successive downward zero crossings of the lateral displacement. [m]"""
    y = result["lateral_displacement"].values[:, 0]
    s = result["distance"].values
    i = np.flatnonzero((y[:-1] > 0) & (y[1:] <= 0))
    crossings = s[i] - y[i] * (s[i + 1] - s[i]) / (y[i + 1] - y[i])
    return np.diff(crossings)


def _klingel(table):
    """Klingel's wavelength 2 pi sqrt(r0 b / lambda) (dynamics-parameters.md (c)) from the table's geometry."""
    r0, b, conicity, _ = _centred_geometry(table)
    return 2 * math.pi * math.sqrt(r0 * b / conicity)


def test_kinematic_oscillation_has_klingels_wavelength_with_klingels_assumptions(cone_table):
    # Klingel assumes the contact normals vertical: so is the model with the contact angle
    # turned off in the force directions and creepages. Low speed (5 m/s), no suspension.
    # Measured: 1.000007 of Klingel's wavelength.
    klingel = _klingel(cone_table)
    vehicle = _free_wheelset(cone_table, with_contact_angle=False)
    result = dynamics.simulate(vehicle, speed=5.0, duration=3.2 * klingel / 5.0, initial={"lateral_displacement": 1e-3},
                               creep="kalker_linear", output_step=0.002)  # fmt: skip
    wavelengths = _wavelengths(result)
    assert wavelengths.size >= 2
    np.testing.assert_allclose(wavelengths, klingel, rtol=0.02)


def _pure_rolling_wavelength(table):
    """The wavelength of a wheelset that rolls without creep as it shifts and rolls, from the table's geometry. [m]

    With the lever arms from the axle, the wheel points have no velocity along their normals,
    so a wheel rolls without lateral creep when its point's track-y velocity vanishes:
    ``y' + r0 phi' - V psi = 0`` with ``phi = sigma y`` (the roll's coefficient); and without
    longitudinal creep when ``psi' = -V lambda y / (r0 b)``. Together ``(1 + sigma r0) y'' =
    -V^2 lambda y / (r0 b)``: the wavelength ``2 pi sqrt(r0 b (1 + sigma r0) / lambda)``,
    Klingel's with the roll's lateral motion of the contact points (dynamics-parameters.md (c)).
    """
    r0, b, conicity, _ = _centred_geometry(table)
    h = 1e-4
    sigma = (table.lookup(h, 0.0)["roll_angle"] - table.lookup(-h, 0.0)["roll_angle"]) / (2 * h)
    return 2 * math.pi * math.sqrt(r0 * b * (1 + sigma * r0) / conicity)


@pytest.mark.parametrize("creep", ["kalker_linear", "polach", "fastsim:grid=10x10"])
def test_kinematic_oscillation_of_the_full_model_has_the_pure_rolling_wavelength(cone_table, creep):
    # The full model (contact angles, roll, spin) on the 1:20 cone, free of its suspension,
    # at 5 m/s, where the creep forces that the inertia needs are small: within 0.3 % of the
    # pure-rolling wavelength (4 % longer than Klingel's here, by the roll's sigma r0).
    expected = _pure_rolling_wavelength(cone_table)
    result = dynamics.simulate(_free_wheelset(cone_table), speed=5.0, duration=3.2 * expected / 5.0,
                               initial={"lateral_displacement": 1e-3}, creep=creep, output_step=0.002)  # fmt: skip
    np.testing.assert_allclose(_wavelengths(result), expected, rtol=3e-3)


def test_independent_wheels_show_no_kinematic_oscillation(cone_table):
    # The same free wheelset, its wheels on their own bearings (an IRW pair on an axle
    # bridge): without longitudinal creep nothing turns a lateral offset into a yaw moment,
    # so the kinematic mode is gone. Linearised at 5 m/s the rigid wheelset has an
    # oscillatory pair at the pure-rolling frequency of the test above, the IRW pair only
    # real eigenvalues; simulated, the rigid wheelset oscillates
    # while the IRW pair's lateral displacement runs one way until it leaves the table (it
    # has no guidance: the seed paper's "poor centring"; a positive real eigenvalue).
    speed = 5.0
    rigid, independent = _free_wheelset(cone_table), _free_wheelset(cone_table, independent_wheels=True)
    rolling_rate = 2 * math.pi * speed / _pure_rolling_wavelength(cone_table)
    rigid_values = np.linalg.eigvals(dynamics.jacobian(rigid, speed, creep="kalker_linear"))
    oscillating = rigid_values[np.abs(rigid_values.imag) > 1e-6]
    assert oscillating.size == 2 and np.abs(oscillating.imag) == pytest.approx(rolling_rate, rel=0.01)
    independent_values = np.linalg.eigvals(dynamics.jacobian(independent, speed, creep="kalker_linear"))
    assert np.all(np.abs(independent_values.imag) < 1e-6 * np.abs(independent_values).max())
    assert independent_values.real.max() > 1.0  # the yaw divergence [s-1]
    duration = 3.2 * _klingel(cone_table) / speed
    runs = [
        dynamics.simulate(vehicle, speed=speed, duration=duration, initial={"lateral_displacement": 1e-3},
                          creep="kalker_linear", output_step=0.002)
        for vehicle in (rigid, independent)
    ]  # fmt: skip
    assert _wavelengths(runs[0]).size >= 2 and runs[0].attrs["event"] == "none"
    y = runs[1]["lateral_displacement"].values[:, 0]
    assert np.all(np.diff(y) <= 0.0)  # no return: not a single extremum
    assert runs[1].attrs["event"] == "left_table"
    # It says where: by the bottom of the table's y range, some way below it.
    detail = re.search(r"^wheelset 0 at t = .*: y = (-?[\d.]+) mm is ([\d.]+) um outside .*\[(-?[\d.]+), ",
                       runs[1].attrs["event_detail"])  # fmt: skip
    assert float(detail[3]) == pytest.approx(independent.table.y[0] * 1e3, abs=1e-9)
    assert float(detail[1]) <= float(detail[3]) and float(detail[2]) > 0.0


def test_independent_wheels_in_a_curve_roll_at_their_own_speeds(cone_table):
    # Each wheel of an IRW pair rolls freely: in a curve of radius R the outer wheel travels
    # V (1 + b / R) and the inner V (1 - b / R), so the settled spins are those speeds over
    # the wheels' rolling radii, with no lateral shift needed to make up the difference (a
    # rigid wheelset needs delta r = 2 b r0 / R, the test below). One contact per wheel (the
    # cone): with two, as S1002/60E1 has near y = 0, the two points of one wheel would pull
    # against each other. What is left of the longitudinal creepage balances the axle moment
    # of the spin moment and the lateral force, below 1e-6 here.
    table = cone_table
    radius, speed = 1200.0, 10.0
    vehicle = dynamics.presets.wheelset("manchester-1", table, independent_wheels=True)
    track = dynamics.Track([dynamics.Straight(20.0), dynamics.Curve(radius=radius, length=300.0, transition=40.0)])
    result = dynamics.simulate(vehicle, track, speed=speed, duration=25.0, creep="polach", friction=0.3)
    assert result.attrs["event"] == "none"
    end = result.isel(time=-1, wheelset=0)
    g = vehicle.wheelset_geometry(0)
    touching = table.touching(float(end["lateral_displacement"]), float(end["yaw_angle"]))
    for side, sign, name in ((0, -1.0, "spin_perturbation_left"), (1, 1.0, "spin_perturbation_right")):
        travel = speed * (1.0 + sign * g.contact_half_distance / radius)
        spin = speed / g.rolling_radius + float(end[name])
        assert spin == pytest.approx(travel / touching["rolling_radius"][side], rel=2e-6)
    assert np.abs(end["creepage_x"].values).max() < 1e-6


def _textbook_matrix(m, inertia, ky, kpsi, f11, f22, b, conicity, r0, speed):
    """State matrix (state y, psi, y', psi') of the textbook model, dynamics-parameters.md (a2).

    m y'' + 2 f22 (y'/V - psi) + ky y = 0 and I psi'' + 2 f11 (b^2 psi'/V + b lambda y / r0) + kpsi psi = 0.
    """
    return np.array([
        [0, 0, 1, 0],
        [0, 0, 0, 1],
        [-ky / m, 2 * f22 / m, -2 * f22 / (m * speed), 0],
        [-2 * f11 * b * conicity / (r0 * inertia), -kpsi / inertia, 0, -2 * f11 * b**2 / (inertia * speed)],
    ])  # fmt: skip


@pytest.mark.parametrize("speed", [10.0, 30.0, 60.0])
def test_linearised_wheelset_matches_the_textbook_two_dof_model(cone_table, speed):
    # The textbook model has no gravitational stiffness, no spin and a wheel rolling at V / r0:
    # the model with those switched off, Kalker's linear law, primary damping removed (the
    # textbook has none). f11 = G a b C11, f22 = G a b C22 at the contact's normal force,
    # with the semi-axes scaled from the table's reference load (Hertz, N^(1/3)).
    parameters = dataclasses.replace(load_preset("manchester-1"), primary_lateral_damping=0.0,
                                     primary_longitudinal_damping=0.0)  # fmt: skip
    vehicle = dynamics.presets.wheelset(parameters, cone_table, free_spin=False, with_contact_angle=False,
                                        with_spin=False)  # fmt: skip
    p = vehicle.kernel_parameters(0.3)
    at = cone_table.touching(0.0, 0.0)
    normal = p.wheel_load / math.cos(at["contact_angle"][0])
    scale = (normal / vehicle.wheelset_geometry(0).reference_load) ** (1 / 3)
    ab = at["semi_axis_a"][0] * at["semi_axis_b"][0] * scale**2
    f11, f22 = p.shear_modulus * ab * at["kalker_c11"][0], p.shear_modulus * ab * at["kalker_c22"][0]
    r0, b, conicity, _ = _centred_geometry(cone_table)
    reference = _textbook_matrix(parameters.wheelset_mass, parameters.wheelset_yaw_inertia,
                                 2 * parameters.primary_lateral_stiffness,
                                 2 * parameters.primary_longitudinal_stiffness * parameters.primary_half_spacing**2,
                                 f11, f22, b, conicity, r0, speed)  # fmt: skip
    expected = np.sort_complex(np.linalg.eigvals(reference))
    matrix = dynamics.jacobian(vehicle, speed, creep="kalker_linear")
    got = np.linalg.eigvals(matrix[:4, :4])  # the spin entry is frozen (free_spin=False)
    got = np.sort_complex(got)
    np.testing.assert_allclose(got, expected, rtol=0.01)


def test_yaw_free_wheelset_settles_at_pure_rolling_in_a_1200_m_curve():
    # Without yaw restraint the longitudinal creep forces must vanish: the wheelset moves out
    # until the rolling-radius difference is 2 b r0 / R (b the contact half distance).
    table = dynamics.ContactTable.from_dataset(
        ct.build_table(
            ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40),
            psi=np.round(np.arange(-4, 5) * 2.5e-3, 12),
            progress=False,
        )  # fmt: skip
    )
    radius = 1200.0
    parameters = dataclasses.replace(load_preset("manchester-1"), primary_longitudinal_stiffness=0.0)
    vehicle = dynamics.presets.wheelset(parameters, table)
    track = dynamics.Track([dynamics.Straight(20.0), dynamics.Curve(radius=radius, length=500.0, transition=40.0)])
    result = dynamics.simulate(vehicle, track, speed=10.0, duration=45.0, creep="polach", friction=0.3)
    assert result.attrs["event"] == "none"
    y = float(result["lateral_displacement"][-1, 0])
    psi = float(result["yaw_angle"][-1, 0])
    assert abs(float(result["lateral_displacement"][-100, 0]) - y) < 1e-6  # settled
    at = table.touching(y, psi)
    delta_r = at["rolling_radius"][0] - at["rolling_radius"][1]
    r0, b = vehicle.wheelset_geometry(0).rolling_radius, vehicle.wheelset_geometry(0).contact_half_distance
    assert y < 0  # a left curve: the wheelset moves out, to the right
    assert delta_r == pytest.approx(-2 * b * r0 / radius, rel=0.05)


def test_presets_carry_the_reference_values_and_their_sources():
    # dynamics-parameters.md (b) Manchester vehicle 1 and (a1) Cooperrider (DYTSI).
    from dynamics.vehicles.vehicle import list_presets

    assert {"manchester-1", "cooperrider"} <= set(list_presets())
    manchester = load_preset("manchester-1")
    assert (manchester.wheelset_mass, manchester.frame_mass, manchester.car_body_mass) == (1813.0, 2615.0, 32000.0)
    assert (manchester.primary_lateral_stiffness, manchester.primary_longitudinal_stiffness) == (3.884e6, 31.391e6)
    assert manchester.half_wheelbase == 1.28 and manchester.bump_force[-1] == 230000.0
    assert (manchester.primary_vertical_stiffness, manchester.primary_vertical_damping) == (1.22e6, 4.0e3)
    assert (manchester.secondary_vertical_stiffness, manchester.anti_roll_stiffness) == (430.0e3, 940.0e3)
    assert manchester.frame_roll_inertia == 1722.0
    cooperrider = load_preset("cooperrider")
    assert (cooperrider.wheelset_mass, cooperrider.wheelset_yaw_inertia, cooperrider.frame_mass) == (
        1022.0,
        678.0,
        2918.9,
    )
    assert (cooperrider.primary_lateral_stiffness, cooperrider.primary_longitudinal_stiffness) == (1.823e6, 3.646e6)
    assert cooperrider.half_wheelbase == 1.074
    for preset in (manchester, cooperrider):
        assert "dynamics-parameters.md" in preset.source
    with pytest.raises(KeyError, match="available: cooperrider, manchester-1"):
        load_preset("ice3")


def test_dynamics_presets_is_the_vehicles_presets_module():
    # The presets' TOML files live in dynamics/data/vehicles/: no folder shadows the module.
    import importlib

    module = importlib.import_module("dynamics.vehicles.presets")
    assert module is dynamics.presets and callable(module.bogie) and callable(module.articulated)
    assert set(module.list_presets()) >= {"manchester-1", "cooperrider", "tram-bogie"}
