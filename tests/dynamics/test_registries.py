"""What it takes to add a creep law or a vehicle model: one call of a public registry and a numba function.

References: Coulomb's law of sliding friction (the force mu N against the sliding direction)
for a toy law whose forces are known in closed form, and Kalker's linear theory
(kalker-hertz.md section 2: fx = -G a b C11 xi_x, fy = -G a b (C22 xi_y + sqrt(ab) C23 phi),
mz = -G (ab)^1.5 (-C23 xi_y + sqrt(ab) C33 phi)) written again here, independently of the
project's kernel, for a registered law that must run a simulation as the built-in one does.
The toy vehicle model is the textbook suspended wheelset on straight level track (Iwnicki,
Handbook of Railway Vehicle Dynamics, ch. 9; the seed lecture's wheelset model): m y'' = F_y
- 2 (k_y y + c_y y'), I_z psi'' = M_z - 2 b1^2 (k_x psi + c_x psi'), I_y Omega' = M_l + M_r,
its equations written here and only the contact forces taken from the project's kernel; on
such track it is the built-in wheelset model, so the two must move alike.
"""

from __future__ import annotations

import dataclasses
import math

import numba
import numpy as np
import pytest

import contact_tables as ct
import dynamics
from dynamics._kernels.vehicles.models import (
    EVENT_LEFT_TABLE,
    EVENT_NONE,
    WHEELSET_STATE,
    WS_OMEGA_L,
    WS_OMEGA_R,
    WS_PSI,
    WS_VPSI,
    WS_VY,
    WS_Y,
    wheelset_contact,
)
from dynamics.creep import CREEP_LAWS, creep_law, register_creep_law
from dynamics.vehicles.registry import VEHICLE_MODELS, VehicleModel, register_vehicle_model

FRICTION = 0.3


@numba.njit(cache=False)
def sliding(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin):
    """Full sliding: mu N against the creepage (no spin moment)."""
    size = math.hypot(xi_x, xi_y)
    if size == 0.0:
        return 0.0, 0.0, 0.0
    return -friction * normal * xi_x / size, -friction * normal * xi_y / size, 0.0


@numba.njit(cache=False)
def linear_theory(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin):
    """Kalker's linear theory from kalker-hertz.md section 2."""
    area = a * b
    root = math.sqrt(area)
    fx = -shear_modulus * area * c11 * xi_x
    fy = -shear_modulus * area * (c22 * xi_y + root * c23 * spin)
    mz = -shear_modulus * area * root * (-c23 * xi_y + root * c33 * spin)
    return fx, fy, mz


@pytest.fixture
def registered(request):
    """Register a law for one test and take it out of the registry afterwards."""

    def register(name, function, summary):
        entry = register_creep_law(name, function, summary)
        request.addfinalizer(lambda: CREEP_LAWS.pop(name))
        return entry

    return register


@pytest.fixture(scope="module")
def table():
    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    y = np.round(np.arange(-30, 31) * 2.5e-4, 12)
    psi = np.round(np.arange(-4, 5) * 2.5e-3, 12)
    return dynamics.ContactTable.from_dataset(ct.build_table(assembly, y=y, psi=psi, progress=False))


def test_a_registered_law_gives_its_closed_form_through_the_creep_curves(registered, table):
    registered("toy_sliding", sliding, "full sliding at any creepage")
    load = 60e3
    curves = dynamics.creep_curves(table, load, friction=FRICTION, laws=["toy_sliding", "polach"], points=11)
    toy = curves.sel(law="toy_sliding")
    moving = curves["saturation"] > 0
    np.testing.assert_allclose(toy["creep_force_x"].sel(direction="longitudinal")[moving], -FRICTION * load, rtol=1e-12)
    np.testing.assert_allclose(toy["creep_force_y"].sel(direction="lateral")[moving], -FRICTION * load, rtol=1e-12)
    assert float(abs(toy["spin_moment"]).max()) == 0.0
    assert float(toy["creep_force_x"].sel(direction="longitudinal", saturation=0.0)) == 0.0


def test_a_registered_law_runs_a_simulation_as_the_built_in_law_it_restates(registered, table):
    registered("toy_linear", linear_theory, "Kalker's linear theory, restated")
    wheelset = dynamics.presets.wheelset("manchester-1", table)
    run = dict(speed=30.0, duration=0.5, initial={"lateral_displacement": 2e-3}, dt=5e-4, friction=FRICTION)
    built_in = dynamics.simulate(wheelset, creep="kalker_linear", **run)
    toy = dynamics.simulate(wheelset, creep="toy_linear", **run)
    assert built_in.attrs["creep_law"] == "kalker_linear" and toy.attrs["creep_law"] == "toy_linear"
    scale = float(abs(built_in["lateral_displacement"]).max())
    np.testing.assert_allclose(toy["lateral_displacement"], built_in["lateral_displacement"], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(toy["creep_force_y"], built_in["creep_force_y"], rtol=1e-9, atol=1e-6)


def test_the_registry_refuses_what_the_kernels_could_not_call(registered):
    registered("toy_options", sliding, "full sliding")
    with pytest.raises(ValueError, match="'toy_options:grid=2x2': toy_options takes no options"):
        creep_law("toy_options:grid=2x2")
    with pytest.raises(ValueError, match="registered already"):
        register_creep_law("polach", sliding, "another Polach")
    with pytest.raises(ValueError, match="lower-case letters"):
        register_creep_law("Toy Law", sliding, "a name with a space")
    with pytest.raises(TypeError, match="numba.njit"):
        register_creep_law("toy_python", sliding.py_func, "not compiled")
    with pytest.raises(
        ValueError,
        match="accepted: kalker_linear, shen_hedrick_elkins, polach, fastsim, exact_table, toy_options, exact_table:",
    ):
        creep_law("toy_unknown")


@numba.njit(cache=False)
def textbook_wheelset(model, t, x, dx, s, speed, acceleration, out_candidates, out_wheels):
    """The suspended wheelset's equations on straight level track (module docstring)."""
    status, lateral, yaw, axle_l, axle_r, _, _ = wheelset_contact(
        model, 0, x, s, speed, 0.0, 0.0, out_candidates[0], out_wheels[0]
    )
    if status != 0:
        return EVENT_LEFT_TABLE
    p, r0 = model.parameters, model.geometry[0].rolling_radius
    y, psi, vy, vpsi = x[WS_Y], x[WS_PSI], x[WS_VY], x[WS_VPSI]
    dx[WS_Y], dx[WS_PSI] = vy, vpsi
    dx[WS_VY] = (lateral - 2.0 * (p.primary_lateral_stiffness * y + p.primary_lateral_damping * vy)) / p.wheelset_mass
    yaw_spring = 2.0 * p.primary_half_spacing**2 * (p.primary_longitudinal_stiffness * psi
                                                   + p.primary_longitudinal_damping * vpsi)  # fmt: skip
    dx[WS_VPSI] = (yaw - yaw_spring) / p.wheelset_yaw_inertia
    dx[WS_OMEGA_L] = dx[WS_OMEGA_R] = (axle_l + axle_r) / p.wheelset_spin_inertia - acceleration / r0
    return EVENT_NONE


TOY_MODEL = VehicleModel(
    "toy_wheelset", None, "the textbook suspended wheelset, its equations in a test", wheelsets=1,
    table_kind="wheelset", unit="wheelset", integrator="rosenbrock", ramp_integrator="rosenbrock",
    tolerances={"rk23": 3e-7, "rosenbrock": 1e-7}, car_body=False, wheels_on_axles=True, state=WHEELSET_STATE,
    equations=textbook_wheelset,
)  # fmt: skip


def test_a_registered_vehicle_model_runs_through_the_driver_as_the_built_in_one_it_restates(table):
    register_vehicle_model(TOY_MODEL)
    try:
        built_in = dynamics.presets.wheelset("manchester-1", table)
        toy = dataclasses.replace(built_in, model="toy_wheelset")
        assert toy.state_names == built_in.state_names and toy.wheelsets == 1
        run = dict(speed=30.0, duration=0.5, initial={"lateral_displacement": 2e-3}, integrator="rk4", dt=5e-4)
        expected, got = dynamics.simulate(built_in, **run), dynamics.simulate(toy, **run)
    finally:
        VEHICLE_MODELS.pop("toy_wheelset")
    assert got.attrs["model"] == "toy_wheelset"
    scale = float(abs(expected["lateral_displacement"]).max())
    np.testing.assert_allclose(got["lateral_displacement"], expected["lateral_displacement"], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(got["yaw_angle"], expected["yaw_angle"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(got["creep_force_y"], expected["creep_force_y"], rtol=1e-9, atol=1e-6)


def test_switching_asks_for_both_tolerances_of_a_model_that_gives_one(table):
    # The check comes before the run, so the toy's equations are never compiled here.
    register_vehicle_model(dataclasses.replace(TOY_MODEL, tolerances={"rosenbrock": 1e-7}))
    try:
        toy = dataclasses.replace(dynamics.presets.wheelset("manchester-1", table), model="toy_wheelset")
        with pytest.raises(ValueError, match="toy_wheelset model has no default rk23 tolerance for integrator 'swi"):
            dynamics.simulate(toy, speed=30.0, duration=0.1, integrator="switching", tolerance=1e-7)
    finally:
        VEHICLE_MODELS.pop("toy_wheelset")


def test_the_model_registry_refuses_what_the_driver_could_not_run():
    with pytest.raises(ValueError, match="'wheelset' is registered already"):
        register_vehicle_model(dataclasses.replace(TOY_MODEL, name="wheelset"))
    with pytest.raises(ValueError, match="code must be None"):
        register_vehicle_model(dataclasses.replace(TOY_MODEL, code=0))
    with pytest.raises(ValueError, match="equations must be a numba.njit function"):
        register_vehicle_model(dataclasses.replace(TOY_MODEL, equations=textbook_wheelset.py_func))
    with pytest.raises(ValueError, match="integrator 'euler' needs its tolerance"):
        register_vehicle_model(dataclasses.replace(TOY_MODEL, integrator="euler"))
    with pytest.raises(ValueError, match="integrator 'switching' needs the rk23 tolerance in tolerances"):
        register_vehicle_model(dataclasses.replace(TOY_MODEL, integrator="switching", tolerances={"rosenbrock": 1e-7}))
    assert "toy_wheelset" not in VEHICLE_MODELS
    with pytest.raises(ValueError, match="unknown vehicle model 'toy_wheelset'; choose one of wheelset, bogie"):
        dynamics.Vehicle(dynamics.presets.load_preset("manchester-1"), "toy_wheelset", None)
