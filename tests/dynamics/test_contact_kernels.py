"""Creepages from material velocities, and normal-load sharing between candidates."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize

import contact_tables as ct
from dynamics import FIELDS, ContactTable
from dynamics._kernels.contact.kinematics import creepages, share_normal_load


def _rotation(psi, phi, theta):
    c, s = np.cos, np.sin
    rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    ry = np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    return rz @ rx @ ry


@pytest.mark.parametrize("seed", range(6))
def test_creepages_equal_finite_differences_of_the_material_point(seed):
    # The wheelset as a rigid body: X(t) = (V t, y(t), z(t)) + R(t) P with R = Rz(psi) Rx(phi) Ry(Omega t),
    # all angles moving at their rates; the material point P is the one at the contact at t = 0.
    rng = np.random.default_rng(seed)
    speed = rng.uniform(5, 60)
    y, z = rng.uniform(-0.008, 0.008), 0.46
    psi, phi = rng.uniform(-0.02, 0.02), rng.uniform(-0.01, 0.01)
    rates = dict(y_dot=rng.uniform(-0.3, 0.3), z_dot=rng.uniform(-0.05, 0.05), psi_dot=rng.uniform(-0.5, 0.5),
                 phi_dot=rng.uniform(-0.2, 0.2))  # fmt: skip
    spin = speed / 0.46 * (1 + rng.uniform(-0.01, 0.01))
    side = int(rng.integers(0, 2))
    delta = rng.uniform(0.0, 1.2)
    point = np.array([rng.uniform(-0.01, 0.01), (0.75 if side == 0 else -0.75) + rng.uniform(-0.03, 0.03), -0.46])

    def position(t):
        rotation = _rotation(psi + rates["psi_dot"] * t, phi + rates["phi_dot"] * t, spin * t)
        body = _rotation(psi, phi, 0.0).T @ point
        return np.array([speed * t, y + rates["y_dot"] * t, z + rates["z_dot"] * t]) + rotation @ body

    h = 1e-6
    velocity = (position(h) - position(-h)) / (2 * h)
    ahead = _rotation(psi + rates["psi_dot"] * h, phi + rates["phi_dot"] * h, spin * h)
    behind = _rotation(psi - rates["psi_dot"] * h, phi - rates["phi_dot"] * h, -spin * h)
    rotation_rate = (ahead - behind) / (2 * h)
    skew = rotation_rate @ _rotation(psi, phi, 0.0).T
    omega = np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
    sign = -1.0 if side == 0 else 1.0
    normal = np.array([0.0, sign * np.sin(delta), np.cos(delta)])
    lateral = np.array([0.0, np.cos(delta), -sign * np.sin(delta)])
    expected = (velocity[0] / speed, velocity @ lateral / speed, omega @ normal / speed)
    got = creepages(side, delta, tuple(point), speed, rates["y_dot"], rates["z_dot"], psi, rates["psi_dot"], phi,
                    rates["phi_dot"], spin)  # fmt: skip
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-7)


def test_rolling_wheelset_creepages_match_the_textbook_forms():
    # Centred, unyawed wheelset rolling at Omega = V / r with yaw rate psi_dot: longitudinal
    # creepage -l0 psi_dot / V on the left wheel (l0 = 0.75 m), no lateral creepage, spin
    # (psi_dot cos(delta) - Omega sin(delta)) / V (DESIGN.md section 6); without psi_dot, pure rolling.
    speed, radius, delta, psi_dot = 30.0, 0.46, 0.3, 0.2
    xi_x, xi_y, spin = creepages(
        0, delta, (0.0, 0.75, -radius), speed, 0.0, 0.0, 0.0, psi_dot, 0.0, 0.0, speed / radius
    )
    assert xi_x == pytest.approx(-0.75 * psi_dot / speed, rel=1e-14)
    assert xi_y == pytest.approx(0.0, abs=1e-15)
    assert spin == pytest.approx((psi_dot * np.cos(delta) - speed / radius * np.sin(delta)) / speed, rel=1e-14)
    rolling = creepages(1, delta, (0.0, -0.75, -radius), speed, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, speed / radius)
    np.testing.assert_allclose(rolling[:2], 0.0, atol=1e-15)


def test_single_contact_carries_the_load_through_its_normal():
    # One candidate at contact angle delta: N cos(delta) = Q.
    normal = np.zeros(1)
    cosine = np.array([np.cos(0.4)])
    share_normal_load(60e3, np.array([0.0]), cosine, np.array([9e10]), cosine, np.array([1.0]), normal)
    assert normal[0] * np.cos(0.4) == pytest.approx(60e3, rel=1e-12)


@pytest.mark.parametrize("reach", [1.0 - 1e-6, 1.0 + 1e-6])
def test_a_second_candidate_shares_the_load_only_within_the_first_ones_approach(reach):
    # The lower candidate alone penetrates p = (Q / (cos(d) K))^(2/3) along its normal, which is
    # an approach of p / cos(d); a second candidate whose gap is just beyond that stays unloaded,
    # one just within it takes a share, and the load balance holds either way.
    load, cosines, stiffness = 60e3, np.cos(np.array([0.05, 0.9])), np.array([9e10, 7e10])
    alone_approach = (load / (cosines[0] * stiffness[0])) ** (2 / 3) / cosines[0]
    gaps = np.array([0.0, reach * alone_approach])
    normal = np.zeros(2)
    share_normal_load(load, gaps, cosines, stiffness, cosines, np.ones(2), normal)
    assert normal @ cosines == pytest.approx(load, rel=1e-9)
    if reach > 1.0:
        assert normal[1] == 0.0
    else:
        assert normal[1] > 0.0


@pytest.mark.parametrize("seed", range(8))
def test_shared_load_solves_the_vertical_balance(seed):
    # Three candidates a few micrometres apart share a wheel's load: their forces follow the root of
    # sum_k K_k ((Delta - gap_k) cos d_k)_+^1.5 v_k = Q (DESIGN.md section 6), found here
    # independently by bracketing (scipy's brentq).
    rng = np.random.default_rng(seed)
    gaps = np.array([0.0, *rng.uniform(0.0, 8e-6, 2)])
    cosines = np.cos(rng.uniform(0.0, 1.1, 3))
    stiffness = rng.uniform(5e10, 2e11, 3)
    vertical = cosines * rng.uniform(0.9, 1.1, 3)
    load = 60e3

    def carried(approach):
        penetration = np.clip((approach - gaps) * cosines, 0.0, None)
        return np.sum(stiffness * penetration**1.5 * vertical)

    root = scipy.optimize.brentq(lambda a: carried(a) - load, 0.0, 1e-3, xtol=1e-18, rtol=1e-15)
    normal = np.zeros(3)
    share_normal_load(load, gaps, cosines, stiffness, vertical, np.ones(3), normal)
    assert normal @ vertical == pytest.approx(load, rel=1e-9)
    expected = stiffness * np.clip((root - gaps) * cosines, 0.0, None) ** 1.5
    np.testing.assert_allclose(normal, expected, rtol=1e-8, atol=1e-9 * load)


def test_load_split_goes_continuously_through_the_flange_root_jump():
    # S1002/60E1, left wheel around the jump at 4.99 mm: with the gaps, angles and Hertz constants
    # the table interpolates, the 50 kN load is carried exactly at every pose; 0.4 mm before the
    # jump it is nearly all on the tread, 0.4 mm after nearly all on the flange root; and the split
    # has no step: refining the 10 um interval where the share changes most into 20 steps of 0.5 um
    # splits that change into parts each far below it (a step would stay whole in one part):
    # measured 0.050 of it, i.e. 1/20, as for a smooth split; 0.25 allowed.
    # (Beyond 5.5 mm the tread branch ends while still 87 um apart and its last 3 % of load drops
    # off: see the issue note.)
    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    table = ContactTable.from_dataset(ct.build_table(assembly, y=np.round(np.arange(30, 71) * 1e-4, 12),
                                                     psi=np.array([0.0]), progress=False))  # fmt: skip
    y_jump = table.jumps[0, 0, 0, 0]
    after = int(table.jumps[0, 0, 0, 2])
    gap, angle, stiffness = FIELDS.index("gap"), FIELDS.index("contact_angle"), FIELDS.index("hertz_stiffness")
    load = 50e3

    def shares(y_values):
        values = []
        for y in y_values:
            result = table.lookup(y, 0.0)
            fields, valid = result["fields"][0], result["valid"][0].astype(float)
            normal = np.zeros(fields.shape[0])
            cosines = np.cos(fields[:, angle])
            share_normal_load(load, fields[:, gap], cosines, fields[:, stiffness], cosines, valid, normal)
            assert normal @ np.cos(fields[:, angle]) == pytest.approx(load, rel=1e-9)
            values.append(normal[after] * np.cos(fields[after, angle]) / load)
        return np.array(values)

    coarse_y = y_jump + np.arange(-0.4e-3, 0.4e-3 + 5e-6, 10e-6)
    coarse = shares(coarse_y)
    assert coarse[0] < 0.1 and coarse[-1] > 0.9
    steepest = np.abs(np.diff(coarse)).argmax()
    fine = shares(np.linspace(coarse_y[steepest], coarse_y[steepest + 1], 21))
    assert np.abs(np.diff(fine)).max() < 0.25 * abs(coarse[steepest + 1] - coarse[steepest])
