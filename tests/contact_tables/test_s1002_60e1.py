"""S1002 on 60E1 inclined 1:40: symmetry, jumps, the yaw shift of the flange contact, the file.

Assembly: DESIGN.md section 3 defaults (gauge 1.435 m at 14 mm, flange back 1.360 m, r0
0.46 m). The Manchester contact benchmark places the jumps to flange contact between
y = 4.5 and 6.5 mm (reference/rail-profiles.md section 4).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.optimize import fsolve

import contact_tables as ct
from contact_tables._kernels import search
from profiles_db import load

Y = np.round(np.arange(-36, 37) * 0.25e-3, 12)
PSI = np.array([-0.01, -0.005, 0.0, 0.005, 0.01])


@pytest.fixture(scope="module")
def assembly():
    return ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)


@pytest.fixture(scope="module")
def table(assembly):
    return ct.build_table(assembly, y=Y, psi=PSI, progress=False)


def _active(table, name):
    values = table[name].values
    return np.take_along_axis(values, table["active"].values[..., None], axis=-1)[..., 0]


def test_every_pose_touches_both_rails(table):
    assert (table["status"].values & 0b111110 == 0).all()  # no failure bits (conformal allowed)
    assert np.abs(_active(table, "gap")).max() < 1e-12


def test_symmetric_pair_left_at_y_psi_equals_right_at_minus_y_minus_psi(table):
    # Solver tolerance (1e-9 m, rad) everywhere except within 50 um of a jump of the left wheel:
    # just before a fold (a minimum about to vanish) the gap's minimum flattens and the contact
    # position becomes ill-conditioned, so there the two solves agree to 1e-6 only.
    mirrored = table.isel(y=slice(None, None, -1), psi=slice(None, None, -1))
    jumps = np.nan_to_num(table["jump_y"].sel(side="left").values, nan=1.0)  # (psi, jump)
    near_jump = np.abs(table["y"].values[:, None, None] - jumps[None, :, :]).min(axis=-1, initial=1.0) < 50e-6
    for name, sign in [("rolling_radius", 1), ("contact_angle", 1), ("s_wheel", 1), ("s_rail", 1), ("contact_x", 1),
                       ("contact_y", -1), ("contact_z", 1), ("semi_axis_a", 1), ("semi_axis_b", 1)]:  # fmt: skip
        left = _active(table.sel(side="left"), name)
        right = sign * _active(mirrored.sel(side="right"), name)
        tolerance = 1e-8 if name.startswith("semi_axis") else 1e-9
        np.testing.assert_allclose(left[~near_jump], right[~near_jump], rtol=0, atol=tolerance)
        np.testing.assert_allclose(left[near_jump], right[near_jump], rtol=0, atol=1e-6)
    np.testing.assert_allclose(table["roll_angle"].values, -mirrored["roll_angle"].values, rtol=0, atol=1e-12)
    np.testing.assert_allclose(table["delta_r"].values, -mirrored["delta_r"].values, rtol=0, atol=1e-8)
    for k in range(PSI.size):
        left = table["jump_y"].sel(side="left").values[k]
        right = table["jump_y"].sel(side="right").values[PSI.size - 1 - k]
        np.testing.assert_allclose(np.sort(left[np.isfinite(left)]), np.sort(-right[np.isfinite(right)]), atol=2e-6)


def test_jumps_of_the_flanging_wheel_are_found_and_refined(table):
    # Between 4.5 and 6.5 mm (Manchester benchmark, rail-profiles.md 4) the left wheel jumps
    # from the tread to the flange root, then to the flange; each jump refined to 1 um.
    jumps = table["jump_y"].sel(side="left", psi=0.0).values
    jumps = jumps[np.isfinite(jumps)]
    flange = jumps[(jumps > 4.5e-3) & (jumps < 6.5e-3)]
    assert flange.size == 2
    before = table["jump_contact_angle_before"].sel(side="left", psi=0.0).values[: jumps.size]
    after = table["jump_contact_angle_after"].sel(side="left", psi=0.0).values[: jumps.size]
    assert after[-1] > 0.9 and before[-1] < after[-1]  # onto the flange (S1002 flank 70 deg = 1.22 rad)
    # Refined to 1 um: the active contact is on the "before" side just below, "after" just above.
    s_before = table["jump_s_wheel_before"].sel(side="left", psi=0.0).values[: jumps.size]
    s_after = table["jump_s_wheel_after"].sel(side="left", psi=0.0).values[: jumps.size]
    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    for y_jump, s_lo, s_hi in zip(jumps, s_before, s_after, strict=True):
        below = ct.search_pose(assembly, y_jump - 1e-6)["left"]
        above = ct.search_pose(assembly, y_jump + 1e-6)["left"]
        touching_below = min(below, key=lambda c: c["gap"])["s_wheel"]
        touching_above = min(above, key=lambda c: c["gap"])["s_wheel"]
        assert abs(touching_below - s_lo) < abs(touching_below - s_hi)
        assert abs(touching_above - s_hi) < abs(touching_above - s_lo)


def test_delta_r_is_continuous_between_jumps(assembly):
    # On a 5 um grid, delta_r changes by a step that shrinks when the step is refined, except
    # at the listed jumps, where it does not. Near a fold (a minimum about to vanish, just
    # before the flange jump at 6.26 mm) delta_r is continuous but steep, like sqrt(y_c - y),
    # so a refinement by 8 shrinks the step by at least sqrt(8) / 2 there.
    y = np.round(np.arange(-1800, 1801) * 5e-6, 12)
    column = ct.build_table(assembly, y=y, psi=np.array([0.0]), progress=False).sel(psi=0.0)
    delta_r = column["delta_r"].values
    jumps = np.concatenate([column["jump_y"].sel(side=s).values for s in ("left", "right")])
    jumps = jumps[np.isfinite(jumps)]
    assert jumps.size == 6
    steps = np.abs(np.diff(delta_r))
    has_jump = np.array([np.any((jumps > a) & (jumps < b)) for a, b in zip(y[:-1], y[1:], strict=True)])
    assert has_jump.sum() == jumps.size
    packed = ct.pack(assembly)

    def delta_r_at(value):
        result = ct.search_pose(packed, value)
        radii = [min(result[side], key=lambda c: c["gap"])["rolling_radius"] for side in ("left", "right")]
        return radii[0] - radii[1]

    for i in np.argsort(np.where(has_jump, -1.0, steps))[-10:]:  # the ten steepest continuous steps
        fine = abs(delta_r_at(y[i] + 5e-6 * 7 / 16) - delta_r_at(y[i] + 5e-6 * 9 / 16))
        assert fine < steps[i] / (np.sqrt(8) / 2)
    for y_jump in jumps:  # a jump stays a jump at 1 um
        assert abs(delta_r_at(y_jump + 1e-6) - delta_r_at(y_jump - 1e-6)) > 0.1e-3


def _tangency_solution(assembly, y, psi, roll, axle_height):
    """Contact of the left wheel at a given pose, from the 3D tangency conditions alone.

    Only the pose (roll, axle height) comes from the table; the contact itself is found by a
    dense search and Newton (fsolve) on the tangency equations.

    Wheel surface W(theta, s) = c + Rz(psi) Rx(phi) (r(s) sin(theta), d + s, -r(s) cos(theta)),
    rail surface P(x, u) = (x, Y + s_r(u), z_r(u)) (the placed rail profile as a cubic spline
    in its own point index u), unknowns (theta, s, u, x, g): W - P - (0, 0, g) = 0 and the wheel
    normal parallel to the rail normal (zero x component, and y-z components parallel).
    """
    wheel = load("S1002")
    radius = CubicSpline(wheel.s, 0.46 + wheel.z)
    placement = assembly.placement("left")
    rail = placement.profile
    rail_y = CubicSpline(np.arange(rail.s.size), placement.lateral_offset + rail.s)
    rail_z = CubicSpline(np.arange(rail.s.size), placement.vertical_offset + rail.z)
    c, s_ = np.cos, np.sin
    rotation = np.array([[c(psi), -s_(psi), 0], [s_(psi), c(psi), 0], [0, 0, 1]]) @ np.array(
        [[1, 0, 0], [0, c(roll), -s_(roll)], [0, s_(roll), c(roll)]]
    )
    centre = np.array([0.0, y, axle_height])

    def wheel_point(theta, s):
        r = radius(s)
        return centre + rotation @ np.array([r * np.sin(theta), 0.75 + s, -r * np.cos(theta)])

    def wheel_normal(theta, s):
        # d W / d theta x d W / d s, divided by r: (-sin(theta), r'(s), cos(theta)) in the axle frame
        return rotation @ np.array([-np.sin(theta), radius(s, 1), np.cos(theta)])

    def equations(unknowns):
        theta, s, u, x, g = unknowns
        gap = wheel_point(theta, s) - np.array([x, rail_y(u), rail_z(u)]) - np.array([0, 0, g])
        n_w = wheel_normal(theta, s)
        n_r = np.array([0.0, -rail_z(u, 1), rail_y(u, 1)])
        return [*gap, n_w[0], n_w[1] * n_r[2] - n_w[2] * n_r[1]]

    # Dense start: the rail parameter under the wheel point, then Newton (fsolve) to 1e-14.
    u_grid = np.linspace(0, rail.s.size - 1, 20001)
    # Dense start, independent of the kernel: the lowest vertical gap over wheel points on a
    # (theta, s) grid, the rail height under each point from the rail spline.
    s_grid = np.linspace(-0.045, -0.030, 301)
    theta_grid = np.linspace(-0.06, 0.06, 1201)
    th, ss = np.meshgrid(theta_grid, s_grid)
    r = radius(ss)
    points = centre[:, None, None] + np.einsum(
        "ij,jab->iab", rotation, np.stack([r * np.sin(th), 0.75 + ss, -r * np.cos(th)])
    )
    u_grid = np.linspace(0, rail.s.size - 1, 20001)
    order = np.argsort(rail_y(u_grid))
    rail_height = np.interp(points[1], rail_y(u_grid)[order], rail_z(u_grid)[order])
    k = np.unravel_index(np.argmin(points[2] - rail_height), th.shape)
    theta0, s0 = th[k], ss[k]
    u0 = u_grid[np.argmin(np.abs(rail_y(u_grid) - points[1][k]))]
    solution, info, ok, message = fsolve(equations, [theta0, s0, u0, points[0][k], 0.0], full_output=True, xtol=1e-14)
    assert ok == 1, message
    return solution


@pytest.mark.parametrize("y", [0.007, 0.008])
def test_yaw_shift_of_the_flange_contact_matches_the_3d_tangency_solution(assembly, y):
    psi = 0.01
    result = ct.search_pose(assembly, y, psi)
    flange = min(result["left"], key=lambda c: c["gap"])
    assert flange["contact_angle"] > 0.9  # on the flange
    # contact_x is the shift from below the wheel-circle centre, which itself sits at
    # -sin(psi) cos(phi) (0.75 m + s) in track x.
    roll = result["roll_angle"]
    centre_x = -np.sin(psi) * np.cos(roll) * (0.75 + flange["s_wheel"])
    theta, s, u, x, g = _tangency_solution(assembly, y, psi, roll, result["axle_height"][0])
    assert abs(g) < 1e-9  # the independent solution touches too
    # Issue 3 "Must show": agreement to < 1e-6 m.
    assert flange["contact_x"] + centre_x == pytest.approx(x, abs=1e-6)
    assert flange["s_wheel"] == pytest.approx(s, abs=1e-6)
    # A large shift on the flange: about r tan(delta) psi = 0.48 m * 2.7 * 0.01 = 13 mm in size,
    # against 0.1 mm on the tread (reference/000 lecture: "fundamental for the flange").
    assert abs(flange["contact_x"]) > 3e-3
    tread = min(ct.search_pose(assembly, 0.002, psi)["left"], key=lambda c: c["gap"])
    assert abs(tread["contact_x"]) < 0.5e-3


def test_results_do_not_depend_on_the_thread_count(assembly):
    import numba

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("one CPU: nothing to compare")
    grid = dict(y=np.round(np.arange(-20, 21) * 0.3e-3, 12), psi=np.array([-0.02, 0.0, 0.02]), progress=False)
    previous = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = ct.build_table(assembly, **grid)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        many = ct.build_table(assembly, **grid)
    finally:
        numba.set_num_threads(previous)
    for name in ("roll_angle", "gap", "s_wheel", "contact_x", "jump_y"):
        np.testing.assert_array_equal(one[name].values, many[name].values)


def test_results_do_not_depend_on_how_the_columns_are_split_into_kernel_calls(assembly):
    # The build runs every psi column in one call without a progress bar and in about ten
    # calls with one; each column's halves and jumps are solved from that column alone.
    from contact_tables.build import run_scan

    y, psi = np.round(np.arange(-20, 21) * 0.3e-3, 12), np.array([-0.02, -0.01, 0.0, 0.01, 0.02])
    packed = ct.pack(assembly)
    whole = run_scan(packed, y, psi, assembly, ct.ScanSpec())
    by_column = run_scan(packed, y, psi, assembly, ct.ScanSpec(), chunk=1)
    for name, values in whole.items():
        np.testing.assert_array_equal(values, by_column[name], err_msg=name)


def test_a_shallow_minimum_takes_its_share_of_the_load_from_zero(assembly):
    # The tread has a second, shallow gap minimum (a climb of 2.3 um to the saddle, below the
    # 5 um prominence), which the search keeps only once its gap is within the prominence P of
    # the lowest: from y = 0.09-0.10 mm at psi 0. Its sharing weight w = 3 u^2 - 2 u^3, u = 1 -
    # gap / P, is 0 on that boundary (contact_tables._kernels.search.sharing_weights), and it
    # grows to 1 as the minimum becomes the lowest (0.225 mm). Where it first appears, u is
    # one 1 um step of y (its gap moves by about 0.04 um, P / 125) plus the scan's own offset:
    # the keep test takes the gaps at stations 0.2 mm apart, up to about 0.1 um above the
    # refined minimum (P / 50). So u < 0.03 and w < 3 * 0.03^2.
    packed = ct.pack(assembly)
    weights, gaps = [], []
    for y in np.arange(0.080e-3, 0.2205e-3, 1e-6):  # up to just before it becomes the lowest
        left = ct.search_pose(packed, y)["left"]
        lowest = min(c["gap"] for c in left)
        assert all(c["sharing_weight"] == 1.0 for c in left if c["gap"] == lowest)
        assert all(0.0 <= c["sharing_weight"] <= 1.0 for c in left)
        shallow = [c for c in left if c["gap"] > lowest]
        weights.append(shallow[0]["sharing_weight"] if shallow else np.nan)
        gaps.append(shallow[0]["gap"] if shallow else np.nan)
    kept = np.flatnonzero(np.isfinite(weights))
    first, last = kept[0], kept[-1]
    assert 0.08e-3 + first * 1e-6 == pytest.approx(0.095e-3, abs=0.005e-3)
    prominence = ct.ScanSpec().prominence
    assert np.abs(np.diff(gaps[first : first + 2])) < prominence / 100
    assert 1.0 - gaps[first] / prominence < 0.03
    assert weights[first] < 3 * 0.03**2
    assert np.all(np.diff(weights[first : last + 1]) > 0.0) and weights[last] > 0.99


def test_the_scan_gives_the_gap_of_the_continuous_profile_at_each_station(assembly):
    # The scan computes its station gaps in its own vectorised loop; at a station's arc length
    # the continuous (Hermite) profile passes through the station's point with its tangent, so
    # both must give the same gap to rounding, and "no rail" (BIG) at the same stations.
    # Random poses reach past the flange (|y| up to 15 mm) and yaw the locus off the circles'
    # bottoms (|psi| up to 40 mrad).
    packed = ct.pack(assembly)
    gaps = search.scan_scratch(packed)
    rng = np.random.default_rng(29)
    far_from_rail = 0
    for y, psi, phi in rng.uniform([-0.015, -0.04, -0.01], [0.015, 0.04, 0.01], (20, 3)):
        pose = search.make_pose(y, psi, phi)
        for side in (0, 1):
            side_pose = search._side_pose(pose, side)
            count = search.scan_side(packed, side, side_pose, gaps)
            stations = packed.wheel[side, search.T, : packed.wheel_count[side] : search.SCAN_STRIDE]
            assert count == stations.size
            expected = np.array([search.gap_at(packed, side, side_pose, t) for t in stations])
            big = expected == search.BIG
            far_from_rail += int(big.sum())
            np.testing.assert_array_equal(gaps[:count] == search.BIG, big)
            np.testing.assert_allclose(gaps[:count][~big], expected[~big], rtol=0, atol=1e-13)
    assert far_from_rail > 0  # the poses reach stations with no rail below
