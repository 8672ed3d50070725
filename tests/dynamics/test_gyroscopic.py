"""The wheelset's gyroscopic moments: yaw from its roll rate, wheel loads from its yaw rate.

Rigid-body mechanics: the spinning parts' angular momentum ``H e_axle`` turns with the axle,
``e_axle ~ (-psi, 1, phi)`` for small yaw and roll, so ``d(H e_axle)/dt = H (-psi_dot, 0,
phi_dot)``. The yaw equation gains ``-H phi_dot``; the roll follows the table, so the wheel
loads carry ``-H psi_dot``: the left wheel ``H psi_dot / (2 b)`` less, the right one as much
more. Parameters: Manchester benchmark vehicle 1 (reference/dynamics-parameters.md (b):
wheelset Iyy 112 kg m2, Izz 1120 kg m2, mass 1813 kg, wheel radius 0.46 m).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import contact_tables as ct
import dynamics
from dynamics._kernels.contact import interp
from dynamics._kernels.vehicles.wheelset_forces import (
    CANDIDATE_FIELDS,
    W_VERTICAL,
    WHEEL_FIELDS,
    ContactModel,
    WheelsetMotion,
    WheelsetSupport,
    new_scratch,
    wheelset_forces,
)
from dynamics.creep import creep_law
from dynamics.vehicles.vehicle import load_preset

SPEED = 50.0  # m/s


@pytest.fixture(scope="module")
def table():
    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    psi = np.round(np.arange(-4, 5) * 2.5e-3, 12)
    return dynamics.ContactTable.from_dataset(ct.build_table(assembly, psi=psi, progress=False))


def _forces(table, spin_momentum, y, psi, y_dot, psi_dot, yaw_rate, track_roll_rate):
    """``wheelset_forces`` of the Manchester wheelset: its outputs, the wheels, the lookup (scratch), parameters."""
    vehicle = dynamics.presets.wheelset("manchester-1", table)
    p, g = vehicle.kernel_parameters(0.3), vehicle.wheelset_geometry(0)
    scratch = new_scratch(table.candidates, np.full(4, np.nan))
    candidates = np.zeros((2, table.candidates, len(CANDIDATE_FIELDS)))
    wheels = np.zeros((2, len(WHEEL_FIELDS)))
    spin = SPEED / g.rolling_radius
    contact = ContactModel(creep_law("polach"), p.shear_modulus, p.friction, g.reference_load, True, True)
    motion = WheelsetMotion(y, psi, y_dot, psi_dot, yaw_rate, spin, spin, spin_momentum, track_roll_rate, SPEED)
    support = WheelsetSupport(g.radius_l, g.radius_r, g.contact_half_distance, p.wheel_load, p.wheel_load, 0.0, 0.0,
                              0.0, 0.0)  # fmt: skip
    result = wheelset_forces(table.packed, scratch, contact, motion, support, candidates, wheels)
    assert result[0] == interp.OK
    return result, wheels, scratch, p


def test_the_roll_rate_turns_the_spinning_wheelset_in_yaw(table):
    # Without yaw rate the wheel loads, and so every contact force, are the same with and
    # without the spin's momentum: the yaw moment differs by -H phi_dot alone, phi_dot = the
    # table's roll slope times the lateral velocity plus the track's roll rate.
    momentum = 112.0 * SPEED / 0.46
    y_dot, track_roll_rate = 0.03, 4e-3
    (_, lateral, yaw, *_), wheels, scratch, _ = _forces(table, momentum, 2e-3, 1e-3, y_dot, 0.0, 0.0, track_roll_rate)
    (_, lateral_0, yaw_0, *_), wheels_0, _, _ = _forces(table, 0.0, 2e-3, 1e-3, y_dot, 0.0, 0.0, track_roll_rate)
    pose = scratch.pose
    roll_rate = pose[interp.N_POSE] * y_dot + track_roll_rate
    assert pose[interp.N_POSE] > 0.0  # the left wheel rises as the wheelset moves left
    assert yaw - yaw_0 == pytest.approx(-momentum * roll_rate, rel=1e-9)
    assert lateral == lateral_0
    np.testing.assert_array_equal(wheels, wheels_0)


def test_the_yaw_rate_shifts_load_to_the_right_wheel_when_turning_left(table):
    # The rails supply the roll moment -H psi_dot: Q_left - Q_right = -H psi_dot / b.
    momentum = 112.0 * SPEED / 0.46
    yaw_rate = 0.02  # rad/s, e.g. V / R on a 2500 m left-hand curve
    _, wheels, _, _ = _forces(table, momentum, 0.0, 0.0, 0.0, 0.0, yaw_rate, 0.0)
    _, wheels_0, _, _ = _forces(table, 0.0, 0.0, 0.0, 0.0, 0.0, yaw_rate, 0.0)
    half_distance = dynamics.presets.wheelset("manchester-1", table).wheelset_geometry(0).contact_half_distance
    shift = momentum * yaw_rate / (2 * half_distance)
    change = wheels[:, W_VERTICAL] - wheels_0[:, W_VERTICAL]
    np.testing.assert_allclose(change, [-shift, shift], rtol=1e-6)  # 162 N: 12 174 N m s x 0.02 rad/s / 1.5 m


def test_the_linearised_wheelset_has_the_gyroscopic_couplings(table):
    # Doubling the spin inertia doubles H (= I_y V / r0 at the centred state); the yaw row then
    # changes by -dH phi_y / I_z in the lateral-velocity column (phi_y: the table's roll slope
    # at the centre), and the lateral row by dH tan(delta_0) / (b m) in the yaw-rate column
    # (the load shift tilts the normal forces' lateral parts: (Q_r - Q_l) tan(delta_0)). Without
    # the spin creepage every creepage vanishes at the centred state, so nothing else changes
    # (with it, the spin's creep forces there would change with the loads as well).
    parameters = load_preset("manchester-1")
    heavier = dataclasses.replace(parameters, wheelset_spin_inertia=2 * parameters.wheelset_spin_inertia)
    vehicles = [dynamics.presets.wheelset(preset, table, with_spin=False) for preset in (parameters, heavier)]
    matrices = [dynamics.jacobian(vehicle, SPEED, creep="kalker_linear") for vehicle in vehicles]
    names = vehicles[0].state_names
    vy, vpsi = names.index("lateral_velocity"), names.index("yaw_rate")
    p, g = vehicles[0].kernel_parameters(0.3), vehicles[0].wheelset_geometry(0)
    extra = parameters.wheelset_spin_inertia * SPEED / g.rolling_radius
    _, _, (fields, _, active, pose, _, _, _), _ = _forces(table, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    angle = fields[0, active[0], interp.FIELDS.index("contact_angle")]
    change = matrices[1] - matrices[0]
    assert change[vpsi, vy] == pytest.approx(-extra * pose[interp.N_POSE] / p.wheelset_yaw_inertia, rel=1e-4)
    lateral = extra * np.tan(angle) / (g.contact_half_distance * p.wheelset_mass)
    assert change[vy, vpsi] == pytest.approx(lateral, rel=1e-3)
    for row, column in ((vpsi, vy), (vy, vpsi)):
        change[row, column] = 0.0
    others = [n for n in range(len(names)) if not names[n].startswith("spin_perturbation")]
    scale = np.abs(matrices[0][others]).max(axis=1, keepdims=True)
    assert np.all(np.abs(change[others]) <= 1e-6 * scale)
