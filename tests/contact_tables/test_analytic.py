"""Analytic contact cases, solved to solver tolerance against closed forms derived here.

Frames and signs: docs/conventions.md. For psi = 0 the contact is planar (track y-z plane).
A wheelset pose is the lateral shift y, roll phi and axle height z_c; a wheel point at axle
coordinate eta and radius r sits at (y + cos(phi) eta + sin(phi) r, z_c + sin(phi) eta -
cos(phi) r). Both cases reduce to two tangency conditions (one per side) in (phi, z_c);
z_c is eliminated and the remaining equation in phi is solved with brentq to 1e-15 rad.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

import contact_tables as ct
from contact_tables._kernels import search
from profiles_db import load

R0 = 0.46
D = 0.75  # flange_back / 2 + tape_offset


def _centred_gauge(rail_radius: float) -> float:
    """Gauge that puts a circular rail head's centre under the tape circle (gauge point 14 mm down)."""
    return 2 * (D - np.sqrt(rail_radius**2 - (rail_radius - 0.014) ** 2))


# ---------------------------------------------------------------------------------------
# Cone on a circular rail head.
def cone_on_circle(y, tan_gamma, rail_radius, rail_y_left, rail_y_right):
    """Exact contact of a conical wheelset (slope tan_gamma) on circular heads at psi = 0.

    The left generator is the line of slope angle alpha_L = phi + gamma through the roll-
    transformed tape-circle point Q_L; the right one has alpha_R = phi - gamma. Each line is
    tangent to its rail circle (centre C, radius R): (Q - C) . n = R, n = (-sin a, cos a).
    The contact on the rail is C + R n; on the wheel, at arc length (P - Q) . u along the
    generator, i.e. s = that length times cos(gamma).
    """
    gamma = np.arctan(tan_gamma)
    centres = {"left": np.array([rail_y_left, -rail_radius]), "right": np.array([-rail_y_right, -rail_radius])}

    def axle_height(phi, side):
        sign = 1.0 if side == "left" else -1.0
        alpha = phi + sign * gamma
        q = np.array([y + sign * np.cos(phi) * D + np.sin(phi) * R0, sign * np.sin(phi) * D - np.cos(phi) * R0])
        normal = np.array([-np.sin(alpha), np.cos(alpha)])
        # (q + (0, z_c) - C) . n = R  ->  z_c
        return (rail_radius - (q - centres[side]) @ normal) / normal[1], q, alpha, normal

    phi = brentq(lambda p: axle_height(p, "left")[0] - axle_height(p, "right")[0], -0.05, 0.05, xtol=1e-16)
    out = {"roll_angle": phi}
    for side, sign in (("left", 1.0), ("right", -1.0)):
        z_c, q, alpha, normal = axle_height(phi, side)
        point = centres[side] + rail_radius * normal
        along = sign * np.array([np.cos(alpha), np.sin(alpha)])  # increasing s: away from the flange side
        s_wheel = (point - (q + [0.0, z_c])) @ along * np.cos(gamma)
        out[side] = {
            "axle_height": z_c,
            "contact_y": point[0],
            "contact_z": point[1],
            "s_wheel": s_wheel,
            "rolling_radius": R0 - tan_gamma * s_wheel,
            "contact_angle": sign * alpha,
            "s_rail": sign * point[0] - (rail_y_left if side == "left" else rail_y_right),
        }
    return out


@pytest.fixture(scope="module")
def cone_assembly():
    wheel = load("cone", tan_gamma=0.05, half_width=0.06)
    rail = load("circular-rail", radius=0.3, half_width=0.1)
    return ct.Assembly(wheel=wheel, rail=rail, inclination=0.0, gauge=_centred_gauge(0.3))


@pytest.mark.parametrize("y", [0.0, 0.002, -0.004, 0.0075])
def test_cone_on_circular_rail(cone_assembly, y):
    rail_y = [cone_assembly.placement(side).lateral_offset for side in ("left", "right")]
    expected = cone_on_circle(y, 0.05, 0.3, *rail_y)
    result = ct.search_pose(cone_assembly, y)
    assert result["roll_angle"] == pytest.approx(expected["roll_angle"], abs=1e-12)
    for k, side in enumerate(("left", "right")):
        (contact,) = result[side]
        assert result["axle_height"][k] == pytest.approx(expected[side]["axle_height"], abs=1e-10)
        for name in ("contact_y", "contact_z", "s_wheel", "rolling_radius"):
            assert contact[name] == pytest.approx(expected[side][name], abs=1e-9), name
        assert contact["contact_angle"] == pytest.approx(expected[side]["contact_angle"], abs=1e-9)
        assert contact["gap"] == pytest.approx(0.0, abs=1e-12)


def test_cone_table_delta_r_is_not_the_linearised_one(cone_assembly):
    # The exact delta_r differs from 2 tan(gamma) y because the contact moves on the rail head.
    table = ct.build_table(cone_assembly, y=np.array([-0.006, 0.0, 0.006]), psi=np.array([0.0]), progress=False)
    rail_y = [cone_assembly.placement(side).lateral_offset for side in ("left", "right")]
    for i, y in enumerate([-0.006, 0.0, 0.006]):
        exact = cone_on_circle(y, 0.05, 0.3, *rail_y)
        delta_r = exact["left"]["rolling_radius"] - exact["right"]["rolling_radius"]
        assert table["delta_r"].values[i, 0] == pytest.approx(delta_r, abs=1e-10)
        s_rail = table["s_rail"].sel(side="left").values[i, 0, 0]
        assert s_rail == pytest.approx(exact["left"]["s_rail"], abs=1e-9)
    assert abs(table["delta_r"].values[2, 0] - 2 * 0.05 * 0.006) > 1e-6


# ---------------------------------------------------------------------------------------
# Circular wheel on a circular rail: a four-bar mechanism.
def circle_on_circle(y, wheel_radius, rail_radius, rail_y_left, rail_y_right):
    """Exact contact of circular wheel profiles on circular rail heads at psi = 0.

    The left wheel profile is the circle of centre (eta, zeta) = (D, R_w - r0) in the
    wheelset frame; the contact lies on the line through the wheel and rail circle centres,
    which stay R_w + R_r apart (external contact). The two wheelset-fixed centres, the two
    fixed rail centres and these two links form the four-bar mechanism of the seed lecture.
    """
    link = wheel_radius + rail_radius
    rails = {"left": np.array([rail_y_left, -rail_radius]), "right": np.array([-rail_y_right, -rail_radius])}

    def wheel_centre(phi, side):
        sign = 1.0 if side == "left" else -1.0
        eta, zeta = sign * D, wheel_radius - R0
        return np.array([y + np.cos(phi) * eta - np.sin(phi) * zeta, np.sin(phi) * eta + np.cos(phi) * zeta])

    def axle_height(phi, side):
        centre = wheel_centre(phi, side)
        dy = centre[0] - rails[side][0]
        return rails[side][1] + np.sqrt(link**2 - dy**2) - centre[1]

    phi = brentq(lambda p: axle_height(p, "left") - axle_height(p, "right"), -0.05, 0.05, xtol=1e-16)
    z_c = axle_height(phi, "left")
    out = {"roll_angle": phi}
    for side, sign in (("left", 1.0), ("right", -1.0)):
        centre = wheel_centre(phi, side) + [0.0, z_c]
        normal = (centre - rails[side]) / link
        point = rails[side] + rail_radius * normal
        eta = np.cos(phi) * (point[0] - y) + np.sin(phi) * (point[1] - z_c)
        s_wheel = sign * eta - D
        out[side] = {
            "contact_y": point[0],
            "contact_z": point[1],
            "s_wheel": s_wheel,
            "rolling_radius": R0 - (wheel_radius - np.sqrt(wheel_radius**2 - s_wheel**2)),
            "contact_angle": np.arctan2(-sign * normal[0], normal[1]),
        }
    return out


@pytest.mark.parametrize(("wheel_radius", "rail_radius"), [(0.1, 0.3), (0.05, 0.1)])
@pytest.mark.parametrize("y", [0.0, 0.003, -0.006])
def test_circle_on_circle_is_a_four_bar_mechanism(wheel_radius, rail_radius, y):
    wheel = load("circular-wheel", radius=wheel_radius, half_width=0.8 * wheel_radius)
    rail = load("circular-rail", radius=rail_radius, half_width=0.1 if rail_radius > 0.1 else 0.06)
    assembly = ct.Assembly(wheel=wheel, rail=rail, inclination=0.0, gauge=_centred_gauge(rail_radius))
    rail_y = [assembly.placement(side).lateral_offset for side in ("left", "right")]
    expected = circle_on_circle(y, wheel_radius, rail_radius, *rail_y)
    result = ct.search_pose(assembly, y)
    assert result["roll_angle"] == pytest.approx(expected["roll_angle"], abs=1e-11)
    for side in ("left", "right"):
        (contact,) = result[side]
        for name in ("contact_y", "contact_z", "s_wheel", "rolling_radius", "contact_angle"):
            assert contact[name] == pytest.approx(expected[side][name], abs=1e-9), (side, name)


def test_circle_files_on_circle_files(profile_dir):
    # ../shared/profiles circ_r100.prw on circ_r300.prr: the same four-bar solution. The files
    # hold their circles to 6 decimals of a mm and depart from the exact circle by up to
    # 0.05 um (test_readers), so positions agree to 1 um here, not to solver tolerance.
    # circ_r100.prw's crown point (s = 0) lies 49 nm below the circle through its
    # neighbours (the file's -0.000000 where the others are offset by +0.000049 mm): that
    # notch moves the centred contact 46 um aside, so the poses used keep clear of it.
    from profiles_db import load_file

    wheel = load_file(profile_dir / "circ_r100.prw")
    rail = load_file(profile_dir / "circ_r300.prr")
    assembly = ct.Assembly(wheel=wheel, rail=rail, inclination=0.0, gauge=_centred_gauge(0.3))
    rail_y = [assembly.placement(side).lateral_offset for side in ("left", "right")]
    for y in (0.003, -0.005):
        expected = circle_on_circle(y, 0.1, 0.3, *rail_y)
        result = ct.search_pose(assembly, y)
        for side in ("left", "right"):
            (contact,) = result[side]
            assert contact["s_wheel"] == pytest.approx(expected[side]["s_wheel"], abs=1e-6)
            assert contact["contact_y"] == pytest.approx(expected[side]["contact_y"], abs=1e-6)


def test_climb_of_a_double_well_is_its_saddle_height():
    # g(t) = (t^2 - 1)^2 + 0.1 t has minima near t = -1 (the lower) and t = 1 and a saddle
    # near t = 0, all from the roots of g'(t) = 4 t^3 - 4 t + 0.1. On stations h apart the
    # highest station next to the saddle is within h^2 |g''| / 8 of it (|g''| <= 4 there).
    h = 1e-3
    stations = np.arange(-2.0, 2.0 + h / 2, h / search.SCAN_STRIDE)
    wheel = np.zeros((2, 8, stations.size))
    wheel[0, search.T] = stations
    counts, none = np.full(2, stations.size), np.zeros(2)
    packed = search.PackedAssembly(wheel, counts, none, np.zeros((2, 4, 1)), none, none, np.ones(2, dtype=np.int64))
    scanned = stations[:: search.SCAN_STRIDE]

    def g(t):
        return (t**2 - 1.0) ** 2 + 0.1 * t

    gaps = g(scanned)
    lower, saddle, upper = np.sort(np.roots([4.0, 0.0, -4.0, 0.1]).real)
    climb = search.climb_of(packed, 0, gaps, scanned.size, upper, g(upper))
    assert climb == pytest.approx(g(saddle) - g(upper), abs=4.0 * h**2 / 8.0)
    assert search.climb_of(packed, 0, gaps, scanned.size, lower, g(lower)) == np.inf
