"""The articulated bogie's wheel-alignment linkage against its own geometry.

References: the loop closure solved numerically here (brentq on each rod's length, every wheel
written out in its own half-frame's axes rather than by the kernel's symmetries), its first
order derived in the kernel's docstring and below (steer = (h a + d (e - c)) / (c (a + d))
times the articulation; (e - c) / c for a rod along x), and the circle geometry of a curve:
with the joint and both pairs' centres on the centre line, each half-frame lies on a chord (yaw
asin(a / 2R)), the track's tangent at a point of the arc turns by twice the chord's angle, a
rigid bogie's leading wheelset meets the rail at about a / R, and a pair's kingpin line makes
the chord's angle with the radius.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from dynamics.vehicles.linkage import WHEELS, Linkage, curve_inscription, radial_arm, wheel_steer

A, E = 0.90, 0.75  # the tram bogie's half wheelbase and kingpin offset [m]
RADIAL = Linkage(A, E, radial_arm(E), A, E - radial_arm(E))


def _rotate(angle, point):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * point[0] - s * point[1], s * point[0] + c * point[1]])


def _steer_by_closure(linkage, alpha, front, left):
    """The wheel's steer from its rod's length, both half-frames turned by +-alpha / 2 (psi_F = alpha / 2)."""
    a, e, c, d, h = linkage
    x_sign, y_sign = (1.0 if front else -1.0), (1.0 if left else -1.0)
    own, other = (alpha / 2, -alpha / 2) if front else (-alpha / 2, alpha / 2)
    kingpin = np.array([x_sign * a, y_sign * e])
    anchor = _rotate(other, np.array([-x_sign * d, y_sign * h]))

    def tip(steer):  # the arm points inwards from the kingpin, turned with the half-frame and the steer
        return _rotate(own, kingpin + _rotate(steer, np.array([0.0, -y_sign * c])))

    length = np.linalg.norm(np.array([x_sign * a, y_sign * (e - c)]) - np.array([-x_sign * d, y_sign * h]))
    return brentq(lambda steer: np.linalg.norm(tip(steer) - anchor) - length, -0.5, 0.5, xtol=1e-15)


@pytest.mark.parametrize("linkage", [RADIAL, Linkage(A, E, 0.4, 0.3, 0.2)], ids=["radial", "oblique_rod"])
@pytest.mark.parametrize(("front", "left"), WHEELS)
def test_steer_closes_the_loop(linkage, front, left):
    for alpha in (-0.15, -0.04, 0.0, 0.01, 0.08, 0.15):
        steer, slope = wheel_steer(linkage, alpha, front, left)
        assert steer == pytest.approx(_steer_by_closure(linkage, alpha, front, left), abs=1e-12)
        h = 1e-6
        numeric = _steer_by_closure(linkage, alpha + h, front, left) - _steer_by_closure(
            linkage, alpha - h, front, left
        )
        assert slope == pytest.approx(numeric / (2 * h), rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("arm", [0.3, radial_arm(E), 0.7])
def test_a_rod_along_x_steers_at_e_minus_c_over_c(arm):
    linkage = Linkage(A, E, arm, A, E - arm)
    for front, left in WHEELS:
        _, slope = wheel_steer(linkage, 0.0, front, left)
        assert slope == pytest.approx((1.0 if front else -1.0) * (E - arm) / arm, rel=1e-12)


@pytest.mark.parametrize("arm, anchor_x, anchor_y", [(0.5, 0.9, -0.25), (0.5, 0.0, -0.25), (0.5, 0.9, -0.75),
                                                     (0.4, 0.6, 0.1), (0.6, 1.2, 0.3)])  # fmt: skip
def test_any_rod_steers_at_its_first_order_gain(arm, anchor_x, anchor_y):
    # The rod from the arm's tip T = (a, e - c) to the anchor A = (-d, h) keeps its length: to
    # first order (T - A) . (dT - dA) = 0 with dT = (c sigma, 0) and dA = (h alpha, d alpha)
    # (A turned by -alpha), so sigma = alpha (h a + d (e - c)) / (c (a + d)). A rod through
    # the joint (h a = -d (e - c)) does not steer; anchored at the joint's station (d = 0) it
    # steers at h / c.
    a, e, c, d, h = A, E, arm, anchor_x, anchor_y
    gain = (h * a + d * (e - c)) / (c * (a + d))
    for front, left in WHEELS:
        _, slope = wheel_steer(Linkage(a, e, c, d, h), 0.0, front, left)
        assert slope == pytest.approx((1.0 if front else -1.0) * gain, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("radius", [13.0, 18.0, 25.0, 50.0, 100.0, 300.0, 1000.0, -13.0, -50.0])
def test_the_radial_linkage_inscribes_every_wheel_nearly_radially(radius):
    got = curve_inscription(RADIAL, radius)
    frame = math.asin(A / (2 * radius))
    for n, (front, left) in enumerate(WHEELS):
        yaw_frame = frame if front else -frame
        steer = wheel_steer(RADIAL, 2 * frame, front, left)[0]
        kingpin = _rotate(yaw_frame, np.array([A if front else -A, E if left else -E]))
        # the tangent's direction at the kingpin: perpendicular to the radius from the curve's centre
        radial = kingpin - np.array([0.0, radius])
        tangent = math.atan2(radial[0], -radial[1]) if radius > 0 else math.atan2(-radial[0], radial[1])
        assert got["angle_of_attack"][n] == pytest.approx(yaw_frame + steer - tangent, abs=1e-12)
        # steered towards radial: under 1 % of a rigid bogie's leading wheelset's a / R
        assert abs(got["angle_of_attack"][n]) < 0.01 * A / abs(radius)
    # the radial gauge: kingpins at +-e on a line at the chord's angle to the radius
    distance = math.sqrt(radius**2 - (A / 2) ** 2) / math.cos(frame)  # to each pair's centre on the arc: R
    assert distance == pytest.approx(abs(radius))
    inner = math.sqrt(radius**2 - 2 * abs(radius) * E * math.cos(frame) + E**2)
    outer = math.sqrt(radius**2 + 2 * abs(radius) * E * math.cos(frame) + E**2)
    np.testing.assert_allclose(got["radial_gauge"], outer - inner, rtol=0, atol=1e-12)
    # 2 e less about e (a / 2R)^2: 0.9 mm at 13 m, what the paper's eccentric mechanism makes up
    assert 2 * E - got["radial_gauge"][0] == pytest.approx(E * (A / (2 * radius)) ** 2, rel=0.02)


def test_the_linkage_linearises_to_its_first_order_gain():
    # On straight track the model with the linkage, linearised about the centred state, is the
    # model whose pairs steer by (e - c) / c times the articulation (the first order above):
    # the steer's second-order terms cancel between left and right and in central differences.
    import dataclasses

    import contact_tables as ct
    import dynamics
    from dynamics.vehicles.vehicle import load_preset

    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40, nominal_radius=0.30)
    table = dynamics.ContactTable.from_dataset(
        ct.build_single_wheel_table(assembly, np.round(np.arange(-20, 21) * 2.5e-4, 12),
                                    np.round(np.arange(-2, 3) * 1e-2, 12), [0.0], progress=False)
    )  # fmt: skip
    preset = load_preset("tram-bogie")
    e = dynamics.presets.articulated(preset, table).wheelset_geometry(0).wheel_centre_offset
    arm = 0.4
    with_linkage = dataclasses.replace(preset, steering_arm=arm, rod_anchor_x=A)
    with_gain = dataclasses.replace(preset, steering_gain=(e - arm) / arm)
    matrices = [dynamics.jacobian(dynamics.presets.articulated(p, table), 10.0) for p in (with_linkage, with_gain)]
    np.testing.assert_allclose(matrices[0], matrices[1], rtol=1e-7, atol=1e-6 * np.abs(matrices[1]).max())
