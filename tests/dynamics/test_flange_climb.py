"""Quasi-static flange climb: saturated creep on the flange gives Nadal's Y/Q limit."""

import math

import numpy as np
import pytest

import contact_tables as ct
from dynamics import FIELDS, ContactTable
from dynamics._kernels.contact.kinematics import WheelMotion, axle_direction, creepages, share_normal_load
from dynamics._kernels.vehicles.wheelset_forces import contact_point
from dynamics.creep import shen_hedrick_elkins

SHEAR_MODULUS = 8.0e10  # steel [Pa]
WHEEL_LOAD = 50e3  # [N]
SPEED = 20.0  # [m s-1]
YAW = 0.02  # angle of attack: nose to the left, into the left rail [rad]


def _nadal(delta, friction):
    """(tan delta - mu) / (1 + mu tan delta): reference/dynamics-parameters.md section (d)."""
    return (math.tan(delta) - friction) / (1.0 + friction * math.tan(delta))


@pytest.fixture(scope="module")
def flange_table():
    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    y = np.round(np.arange(63, 81) * 1e-4, 12)  # past the fold at 6.26 mm: flange contact only
    return assembly, ContactTable.from_dataset(ct.build_table(assembly, y=y, psi=np.array([0.0, YAW]), progress=False))


def _flange_forces(table, assembly, y, friction):
    """Normal and lateral (contact-plane) force, contact angle and SHE saturation at pose (y, YAW)."""
    result = table.lookup(y, YAW)
    fields, valid = result["fields"][0], result["valid"][0]
    assert valid.sum() == 1  # the left wheel touches on its flange only
    f = dict(zip(FIELDS, fields[result["active"][0]], strict=True))
    delta = f["contact_angle"]
    axle_height = assembly.radius("left") + result["vertical_displacement"][0]
    roll = result["roll_angle"]
    # the wheel's point at the contact, from the wheelset centre (the simulator's lever arm)
    axle = axle_direction(math.cos(YAW), math.sin(YAW), roll)
    reference = WheelMotion(y, axle_height, math.cos(YAW), math.sin(YAW), *axle, SPEED, 0.0, 0.0, 0.0, 0.0, 0.0)
    point = contact_point(fields[result["active"][0]], 0, math.sin(delta), math.cos(delta), reference)

    def creep(spin_rate):
        return creepages(0, delta, tuple(point), SPEED, 0.0, 0.0, YAW, 0.0, roll, 0.0, spin_rate)

    # The spin rate that leaves no longitudinal creepage here (xi_x is linear in it): Nadal's
    # case is pure lateral sliding, so the spin creepage is left out as well.
    at_0, at_1 = creep(0.0)[0], creep(1.0)[0]
    xi_x, xi_y, _ = creep(-at_0 / (at_1 - at_0))
    assert xi_x == pytest.approx(0.0, abs=1e-12)
    normal, vertical_per_normal = WHEEL_LOAD / math.cos(delta), math.cos(delta)
    normals = np.zeros(1)
    for _ in range(50):  # the creep force scales with N: iterate N and the load balance
        fx, fy, _ = shen_hedrick_elkins(
            f["semi_axis_a"], f["semi_axis_b"], f["kalker_c11"], f["kalker_c22"], f["kalker_c23"],
            f["kalker_c33"], SHEAR_MODULUS, friction, normal, xi_x, xi_y, 0.0,
        )  # fmt: skip
        vertical_per_normal = math.cos(delta) + fy / normal * math.sin(delta)
        share_normal_load(
            WHEEL_LOAD, np.zeros(1), np.array([math.cos(delta)]), np.array([f["hertz_stiffness"]]),
            np.array([vertical_per_normal]), np.ones(1), normals,
        )  # fmt: skip
        if abs(normals[0] - normal) < 1e-9 * normal:
            break
        normal = normals[0]
    linear = SHEAR_MODULUS * f["semi_axis_a"] * f["semi_axis_b"] * f["kalker_c22"] * abs(xi_y)
    return normal, fx, fy, delta, xi_y, linear / (friction * normal)


@pytest.mark.parametrize("friction", [0.1, 0.36])
@pytest.mark.parametrize("y", [6.4e-3, 7.0e-3, 8.0e-3])
def test_saturated_flange_creep_reaches_nadal_limit(flange_table, y, friction):
    # The left wheel flanging with an angle of attack: its contact slides down the flange
    # (xi_y < 0), so the rail's creep force on it points up the flange (fy > 0) and, saturated at
    # mu N, the flange force Y = N sin(delta) - fy cos(delta) over the wheel load
    # Q = N cos(delta) + fy sin(delta) is Nadal's limit at the looked-up contact angle. Once the
    # force is mu N up the flange and the load balance holds, the last line is algebra; what the
    # test checks is that the chain gets there: the creepage's sign from the kinematics, the
    # law's saturation, and the normal load solved with the creep force's vertical part.
    # (Measured: contact angles 66.97, 60.64, 54.39 deg; 27 to 92 times the saturation limit.)
    assembly, table = flange_table
    normal, fx, fy, delta, xi_y, saturation = _flange_forces(table, assembly, y, friction)
    assert xi_y < 0.0 and fy > 0.0
    assert saturation > 3.0  # SHE is saturated exactly at mu N beyond 3 times the limit
    assert math.hypot(fx, fy) == pytest.approx(friction * normal, rel=1e-12)
    assert normal * math.cos(delta) + fy * math.sin(delta) == pytest.approx(WHEEL_LOAD, rel=1e-9)
    flange_force = normal * math.sin(delta) - fy * math.cos(delta)
    assert flange_force / WHEEL_LOAD == pytest.approx(_nadal(delta, friction), rel=1e-9)


def test_nadal_formula_matches_the_reference_table():
    # reference/dynamics-parameters.md (d): 70 deg (S1002) 2.077 at mu = 0.1 and 1.200 at 0.36;
    # 60 deg 0.845 at 0.36.
    assert _nadal(math.radians(70), 0.1) == pytest.approx(2.077, abs=5e-4)
    assert _nadal(math.radians(70), 0.36) == pytest.approx(1.200, abs=5e-4)
    assert _nadal(math.radians(60), 0.36) == pytest.approx(0.845, abs=5e-4)


def test_nadal_limit_takes_the_steepest_touching_contact():
    # The measured wheel of car 7216 (../shared/profiles) on 60E1 1:40: at psi = -17.5 mrad a
    # gap minimum that does not touch (7.7 mm away) faces the rail's near-vertical side at
    # 88.6 degrees. The flange angle is that of the steepest touching contact, 69.1 degrees on
    # these three psi columns: Nadal's limit 1.30 at mu = 0.3, not 3.05.
    assembly = ct.Assembly(wheel="measured-wheel-car7216", rail="60E1", inclination=1 / 40)
    dataset = ct.build_table(assembly, psi=[-0.0175, 0.0, 0.0175], progress=False)
    angle = dataset["contact_angle"].values  # (y, psi, side, candidate)
    touching = np.take_along_axis(angle, dataset["active"].values[..., None], axis=-1)[..., 0]
    flange_angles = ContactTable.from_dataset(dataset).flange_angles()
    np.testing.assert_array_equal(flange_angles, np.nanmax(touching, axis=(0, 1)))
    assert dataset.attrs["max_contact_angle"] == flange_angles.max()  # the table's headline says the same
    assert math.degrees(np.nanmax(angle)) > 88.5
    assert math.degrees(flange_angles.max()) == pytest.approx(69.11, abs=0.01)
