"""The exact rolling-contact solver against closed forms and Kalker's table.

Sources: ``shared/reference/rolling-contact.md`` (R: the influence coefficients in section 2,
Hertz, Cattaneo-Mindlin, Carter and the full-slip limits in section 4, the signs in
sections 1 and 3), ``shared/reference/kalker-hertz.md`` (K: Kalker's C11, C22, C23, table
1a/1b) and Johnson, *Contact Mechanics* (1985), section 4.2 (the Hertz ellipse relations,
written out below). Every expected number is computed here from those formulas or read from
those tables.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate
from scipy.special import ellipe, ellipk

from contact_tables import rolling

G, NU, MU = 8.0e10, 0.28, 0.3  # [Pa], [1], [1]
LOAD = 1e5  # [N]


def _circle_radius(load: float, relative_radius: float, poisson_ratio: float) -> float:
    """R section 4: a^3 = 3 N R (1 - nu) / (4 G) for identical bodies."""
    return (3 * load * relative_radius * (1 - poisson_ratio) / (4 * G)) ** (1 / 3)


def test_influence_coefficients_are_the_point_kernels_integrated_over_an_element():
    # R section 2: the coefficients of a uniform traction on a rectangle are the point kernels
    # (1 - nu)/(pi G r), [(1 - nu)/r + nu X^2/r^3]/(pi G), [(1 - nu)/r + nu Y^2/r^3]/(pi G) and
    # nu X Y/(pi G r^3) integrated over it, and those of a pressure's tangential displacements
    # -K X/(pi G r^2), -K Y/(pi G r^2); the self term has the closed form
    # (1 - nu)/(pi G) 2 [dx asinh(dy/dx) + dy asinh(dx/dy)], and the pressure's tangential ones
    # vanish there (odd in X, in Y).
    grid = rolling.hertz_grid(1e-3, 0.5e-3, elements=4, margin=0)  # elements 0.5 x 0.25 mm
    difference = 0.13  # Kalker's K: the pressure's tangential kernels -K X/(pi G r^2), -K Y/(pi G r^2)
    influence = rolling.influence_coefficients(grid, G, NU, difference)
    mx, my = grid.shape
    dx, dy = grid.dx, grid.dy
    scale = 1 / (np.pi * G)
    self_term = (1 - NU) * scale * 2 * (dx * np.arcsinh(dy / dx) + dy * np.arcsinh(dx / dy))
    assert influence.nn[mx, my - 1] == pytest.approx(self_term, rel=1e-13)
    kernels = {
        "nn": lambda x, y: (1 - NU) * scale / np.hypot(x, y),
        "xx": lambda x, y: scale * ((1 - NU) / np.hypot(x, y) + NU * x * x / np.hypot(x, y) ** 3),
        "yy": lambda x, y: scale * ((1 - NU) / np.hypot(x, y) + NU * y * y / np.hypot(x, y) ** 3),
        "xy": lambda x, y: scale * NU * x * y / np.hypot(x, y) ** 3,
        "xn": lambda x, y: -difference * scale * x / np.hypot(x, y) ** 2,
        "yn": lambda x, y: -difference * scale * y / np.hypot(x, y) ** 2,
    }
    for kx, ky in ((3, 2), (2, -1), (-3, 1), (1, 0), (-4, -3)):
        for name, kernel in kernels.items():
            x0, y0 = kx * dx, ky * dy
            expected, _ = integrate.dblquad(lambda y, x, kernel=kernel: kernel(x, y), x0 - dx / 2, x0 + dx / 2,
                                            y0 - dy / 2, y0 + dy / 2, epsabs=1e-22, epsrel=1e-11)  # fmt: skip
            value = getattr(influence, name)[kx + mx, ky + my - 1]
            assert value == pytest.approx(expected, rel=1e-9, abs=1e-25), (name, kx, ky)
    assert influence.xn[mx, my - 1] == influence.yn[mx, my - 1] == 0.0
    assert rolling.influence_coefficients(grid, G, NU).xn is None  # quasi-identical: no coupling


def _hertz_from_axes(a: float, b: float, load: float) -> tuple[float, float, float, float]:
    """Johnson (1985) eqs. 4.39-4.41 for semi-axes ``a`` (x) and ``b`` (y): A, B, p0 and the approach.

    With e^2 = 1 - (minor/major)^2 and E* = G / (1 - nu) for identical bodies: the curvature sum
    along the major axis is p0 minor (K - E) / (E* major^2 e^2), along the minor axis
    p0 minor ((major/minor)^2 E - K) / (E* major^2 e^2), and the approach p0 minor K / E*.
    """
    major, minor = max(a, b), min(a, b)
    e2 = 1 - (minor / major) ** 2
    k, e = ellipk(e2), ellipe(e2)
    p0 = 3 * load / (2 * np.pi * a * b)
    e_star = G / (1 - NU)
    common = p0 * minor / (e_star * major**2 * e2)
    along_major, along_minor = common * (k - e), common * ((major / minor) ** 2 * e - k)
    A, B = (along_major, along_minor) if a >= b else (along_minor, along_major)
    return A, B, p0, p0 * minor * k / e_star


@pytest.mark.parametrize("ratio", [0.1, 0.5, 0.9999, 2.0, 10.0])
def test_normal_problem_gives_hertz_pressure_semi_axes_and_approach(ratio):
    # The gap A x^2 + B y^2 of the ellipse a x b under the load: the solved pressure peaks at
    # p0, its contact fills the ellipse's bounding box (on element edges) and the approach is
    # Hertz's. The scheme converges at second order (R section 3 [here]: -0.8 % / -0.2 % / -0.06 %
    # on the peak at 10 / 20 / 40 elements): at 20 elements within 0.1 % (approach) and 0.3 %
    # (peak), and 40 elements at least three times closer.
    c = 5e-3
    a, b = c * np.sqrt(ratio), c / np.sqrt(ratio)
    A, B, p0, approach = _hertz_from_axes(a, b, LOAD)
    errors = []
    for elements in (20, 40):
        grid = rolling.hertz_grid(a, b, elements=elements)
        solution = rolling.solve_normal(grid, rolling.quadratic_gap(grid, A, B), LOAD, G, NU)
        x, y = grid.mesh()
        inside = solution.in_contact
        assert np.abs(x[inside]).max() + grid.dx / 2 == pytest.approx(a, rel=1e-12)
        assert np.abs(y[inside]).max() + grid.dy / 2 == pytest.approx(b, rel=1e-12)
        assert solution.pressure.sum() * grid.dx * grid.dy == pytest.approx(LOAD, rel=1e-12)
        errors.append((abs(solution.approach / approach - 1), abs(solution.pressure.max() / p0 - 1)))
    (approach_20, peak_20), (approach_40, peak_40) = errors
    assert approach_20 < 1e-3 and peak_20 < 3e-3
    assert approach_40 < approach_20 / 3 and peak_40 < peak_20 / 3


def test_a_shift_from_rest_gives_cattaneo_mindlins_force_and_stick_circle():
    # R section 4: shifting body 1 by W = 3 mu N (2 - nu) / (8 G a) [1 - (c/a)^2] leaves a stick
    # circle of radius c and the force mu N [1 - (c/a)^3] against the shift. Mindlin's solution
    # leaves out the coupling of x and y tractions through nu (the solver keeps it), and the stick
    # edge is resolved to an element (a / 10 at 20 elements): within 0.5 % at 20 elements and
    # closer at 40, the stick radius within one element; p_y sums to 0 by symmetry.
    a = _circle_radius(LOAD, 0.3, NU)
    for stick_ratio in (0.3, 0.6, 0.9):
        shift = 3 * MU * LOAD * (2 - NU) / (8 * G * a) * (1 - stick_ratio**2)
        errors = []
        for elements in (20, 40):
            grid = rolling.hertz_grid(a, a, elements=elements)
            normal = rolling.hertz_pressure(grid, a, a, LOAD, G, NU)
            result = rolling.solve_shift(normal, (shift, 0.0), MU)
            assert result.force_x < 0  # against the shift
            errors.append(abs(-result.force_x / (MU * LOAD * (1 - stick_ratio**3)) - 1))
            assert np.sqrt(result.stick_area / np.pi) == pytest.approx(stick_ratio * a, abs=grid.dx)
            assert abs(result.force_y) < 1e-9 * MU * LOAD
        assert errors[0] < 5e-3 and errors[1] < errors[0]


def test_plane_rolling_gives_carters_force_and_stick_zone_at_the_leading_edge():
    # R section 4 (Carter 1926): with xi~ = |xi| R / (mu a), F_x / (mu F_n) = 1 - (1 - xi~)^2
    # against the creepage (F_x < 0 for xi > 0), the stick zone [a - 2 a', a] at the leading
    # edge with a' = a (1 - xi~). A strip 200 a wide (R section 2) under Hertz's 2D pressure.
    # The scheme is first order (R section 3 [here]: 1 % at 40 elements, 0.4 % at 100): within
    # 1 % at 50 elements and 0.5 % at 100, the error halving; the stick zone within one element.
    radius, a = 0.5, 5e-3
    width = 200 * a
    normal_per_width = np.pi * a * a * G / (4 * radius * (1 - NU))  # R section 4, 2D Hertz
    for relative in (0.25, 0.5, 0.75):
        xi = relative * MU * a / radius
        expected = 1 - (1 - relative) ** 2
        errors = []
        for elements in (50, 100):
            grid = rolling.hertz_grid(a, a, elements=elements, strip_width=width)
            normal = rolling.hertz_pressure(grid, a, a, normal_per_width * width, G, NU)
            result = rolling.solve_rolling(normal, (xi, 0.0), 0.0, MU)
            errors.append(-result.force_x / (MU * normal.load) / expected - 1)
            stick_x = grid.x[result.stick[:, 0]]
            half_stick = a * (1 - relative)
            assert stick_x.min() - grid.dx / 2 == pytest.approx(a - 2 * half_stick, abs=grid.dx)
            assert stick_x.max() + grid.dx / 2 == pytest.approx(a, abs=grid.dx)
        assert 0 < errors[0] < 1e-2 and 0 < errors[1] < 5e-3
        assert errors[1] == pytest.approx(errors[0] / 2, rel=0.1)


# K table 1a (a/b <= 1, g = a/b) and 1b (a/b >= 1, g = b/a): (a/b, nu): (C11, C22, C23).
KALKER = {
    (1.0, 0.0): (3.40, 3.40, 1.33),
    (1.0, 0.25): (4.12, 3.67, 1.47),
    (1.0, 0.5): (5.20, 3.98, 1.63),
    (0.5, 0.25): (3.62, 3.01, 0.929),
    (2.0, 0.25): (5.10, 4.90, 2.62),
}


@pytest.mark.parametrize(("ratio", "poisson_ratio"), list(KALKER))
def test_the_no_slip_limit_gives_kalkers_linear_coefficients(ratio, poisson_ratio):
    # The linear theory (friction without bound), R section 3: F_x = -G c^2 C11 xi, F_y = -G c^2
    # C22 eta, F_y = -G c^3 C23 phi (c^2 = a b) and M_z = +G c^3 C23 eta (C32 = -C23). The
    # reference's own runs reach Kalker's table to about 1 % near 70 elements; at 60 elements
    # across the ellipse (CONTACT's dx/6 spin lever, section 1) C11, C22 and C23 within 1 %.
    c = 5e-3
    a, b = c * np.sqrt(ratio), c / np.sqrt(ratio)
    grid = rolling.hertz_grid(a, b, elements=60)
    normal = rolling.hertz_pressure(grid, a, b, LOAD, G, poisson_ratio)
    small = 1e-6
    longitudinal = rolling.solve_rolling(normal, (small, 0.0), 0.0, np.inf, tolerance=1e-7)
    lateral = rolling.solve_rolling(normal, (0.0, small), 0.0, np.inf, tolerance=1e-7)
    spin = rolling.solve_rolling(normal, (0.0, 0.0), small / c, np.inf, tolerance=1e-7)
    c11, c22, c23 = KALKER[(ratio, poisson_ratio)]
    assert -longitudinal.force_x / (G * c * c * small) == pytest.approx(c11, rel=1e-2)
    assert -lateral.force_y / (G * c * c * small) == pytest.approx(c22, rel=1e-2)
    assert -spin.force_y / (G * c**2 * small) == pytest.approx(c23, rel=1e-2)
    # C32 = -C23 by reciprocity: M_z from eta has no lever correction and converges from below,
    # as the reference's runs (1.45 against 1.47 at 70 elements): within 2 %.
    assert lateral.moment_z / (G * c**3 * small) == pytest.approx(c23, rel=2e-2)
    assert np.all(longitudinal.stick[normal.in_contact])


def test_full_sliding_is_the_quadrature_of_mu_p_n_against_the_rigid_slip():
    # R section 4: far beyond saturation every element slips with p_t = -mu p_n w/|w| (here the
    # elastic slip is 1e-13 of the rigid one, so its direction is w's to rounding), so the
    # forces are the quadratures F = -mu sum p_n w/|w| dA and M_z = -mu sum p_n (x w_y - y
    # w_x)/|w| dA over the elements (w = (xi - phi y, eta + phi x'), x' = x + dx/6 the solver's
    # spin lever): |F| = mu N for pure creepage. Under pure spin about a Hertz ellipse's centre
    # the moment tends to mu int p_n r dA = 3 mu N P / 32 (P = 4 a_max E(e)), the discrete
    # pressure's converging at second order (within 0.2 % at 20 elements, twice closer at 40).
    for ratio in (1.0, 0.5, 3.0):
        c = 5e-3
        a, b = c * np.sqrt(ratio), c / np.sqrt(ratio)
        major, minor = max(a, b), min(a, b)
        perimeter = 4 * major * ellipe(1 - (minor / major) ** 2)
        errors = []
        for elements in (20, 40):
            grid = rolling.hertz_grid(a, b, elements=elements)
            normal = rolling.hertz_pressure(grid, a, b, LOAD, G, NU)
            x, y = grid.mesh()
            area, p = grid.dx * grid.dy, normal.pressure
            for creepage, spin in (((1e9, 0.0), 0.0), ((0.0, -1e9), 0.0), ((7e8, 7e8), 0.0), ((0.0, 0.0), 1e15)):
                sliding = rolling.solve_rolling(normal, creepage, spin, MU)
                assert not sliding.stick.any()
                wx, wy = creepage[0] - spin * y, creepage[1] + spin * (x + grid.dx / 6)
                along_x, along_y = -MU * p * wx / np.hypot(wx, wy), -MU * p * wy / np.hypot(wx, wy)
                scale = MU * LOAD
                assert sliding.force_x == pytest.approx(along_x.sum() * area, abs=1e-12 * scale)
                assert sliding.force_y == pytest.approx(along_y.sum() * area, abs=1e-12 * scale)
                moment = np.sum(x * along_y - y * along_x) * area
                assert sliding.moment_z == pytest.approx(moment, abs=1e-12 * scale * a)
                if spin == 0.0:
                    assert np.hypot(sliding.force_x, sliding.force_y) == pytest.approx(scale, rel=1e-12)
                else:
                    assert sliding.moment_z < 0  # against the spin
                    errors.append(abs(-sliding.moment_z / (3 * MU * LOAD * perimeter / 32) - 1))
        assert errors[0] < 2e-3 and errors[1] < errors[0] / 2


def test_rolling_dissipates_what_the_creepages_put_in():
    # Steady rolling, R section 1: the tractions' power on the slip equals V (xi F_x + eta F_y +
    # phi M_z) and is <= 0 (in the continuum the elastic part int p . du/dx vanishes: the
    # convolution with A commutes with d/dx and A is symmetric). The discrete slip
    # u(x) - u(x + dx) adds (dp^T A dp) / (2 dx) >= 0 (dp: the tractions' differences along x,
    # A positive definite; p vanishes at the grid's edges), an O(dx) share that makes the
    # dissipation smaller than the input and halves as the elements halve. Half-way to
    # saturation (|xi| R / (mu a) = 0.5), where the slip zone is large:
    a = _circle_radius(LOAD, 0.3, NU)
    shortfalls = []
    for elements in (20, 40):
        grid = rolling.hertz_grid(a, a, elements=elements)
        normal = rolling.hertz_pressure(grid, a, a, LOAD, G, NU)
        xi, eta = 2.4e-3, -1.8e-3
        result = rolling.solve_rolling(normal, (xi, eta), 0.0, MU, tolerance=1e-11)
        supplied = xi * result.force_x + eta * result.force_y
        assert supplied < result.frictional_power < 0
        shortfalls.append(1 - result.frictional_power / supplied)
    assert shortfalls[0] < 0.15
    assert shortfalls[1] == pytest.approx(shortfalls[0] / 2, rel=0.1)


def test_reversed_lateral_creepage_and_spin_mirror_the_solution():
    # R section 5 (symmetries of a Hertzian quasi-identical contact): (eta, phi) -> -(eta, phi)
    # mirrors the problem in y, flipping F_y and M_z and keeping F_x; without them F_x is odd in
    # xi. The grid is symmetric: equal to the iteration's tolerance.
    a = _circle_radius(LOAD, 0.3, NU)
    grid = rolling.hertz_grid(a, 0.7 * a, elements=16)
    normal = rolling.hertz_pressure(grid, a, 0.7 * a, LOAD, G, NU)
    base = rolling.solve_rolling(normal, (3e-4, 2e-4), 40.0, MU, tolerance=1e-11)
    mirrored = rolling.solve_rolling(normal, (3e-4, -2e-4), -40.0, MU, tolerance=1e-11)
    scale = MU * LOAD
    assert mirrored.force_x == pytest.approx(base.force_x, abs=1e-8 * scale)
    assert mirrored.force_y == pytest.approx(-base.force_y, abs=1e-8 * scale)
    assert mirrored.moment_z == pytest.approx(-base.moment_z, abs=1e-8 * scale * a)
    forward = rolling.solve_rolling(normal, (3e-4, 0.0), 0.0, MU, tolerance=1e-11)
    backward = rolling.solve_rolling(normal, (-3e-4, 0.0), 0.0, MU, tolerance=1e-11)
    assert backward.force_x == pytest.approx(-forward.force_x, abs=1e-8 * scale)
    assert forward.force_x < 0  # R section 1: a positive creepage gives F_x < 0 on body 1


def _oracle():
    """The test-only exact theory of ``tests/dynamics/test_rolling_contact_oracle.py``: dense semi-smooth Newton."""
    path = Path(__file__).parents[1] / "dynamics" / "test_rolling_contact_oracle.py"
    spec = importlib.util.spec_from_file_location("rolling_contact_oracle", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("fft_refresh", [False, True])
@pytest.mark.parametrize("spin_lever", [0.0, 1 / 6])
def test_gauss_seidel_agrees_with_an_independent_newton_solver_of_the_same_discrete_problem(spin_lever, fft_refresh,
                                                                                          monkeypatch):  # fmt: skip
    # The oracle (another algorithm, written independently for the creep-law tests) solves the
    # same discretisation: Hertz's pressure on the elements whose centres lie in the ellipse, the
    # shifted coefficients with delta_q = dx, the spin lever spin_lever * dx. Both iterate to
    # 1e-10 or better: the totals agree to 1e-9 of mu N. The sweeps run both ways: all slips
    # kept current by direct updates, or recomputed by FFT at each sweep's start (large grids).
    if fft_refresh:
        monkeypatch.setattr(rolling, "_FFT_REFRESH_FROM", 0)
    oracle = _oracle()
    elements = 16
    for ratio, creepage, spin in ((1.0, (1e-3, 0.0), 0.0), (0.5, (2e-4, -6e-4), 30.0), (2.5, (0.0, 3e-4), -80.0),
                                  (1.6, (4e-3, 1e-3), 0.0)):  # fmt: skip
        c = 5e-3
        a, b = c * np.sqrt(ratio), c / np.sqrt(ratio)
        expected = oracle.exact_creep(a, b, G, NU, MU, LOAD, *creepage, spin, elements, spin_lever=spin_lever)
        grid = rolling.hertz_grid(a, b, elements=elements)
        normal = rolling.hertz_pressure(grid, a, b, LOAD, G, NU)
        result = rolling.solve_rolling(normal, creepage, spin, MU, spin_lever=spin_lever, tolerance=1e-12)
        scale = MU * LOAD
        assert result.force_x == pytest.approx(expected[0], abs=1e-9 * scale)
        assert result.force_y == pytest.approx(expected[1], abs=1e-9 * scale)
        assert result.moment_z == pytest.approx(expected[2], abs=1e-9 * scale * c)


def test_bad_input_is_refused_with_the_fix():
    grid = rolling.hertz_grid(1e-3, 1e-3, elements=4)
    with pytest.raises(ValueError, match="one value per element"):
        rolling.solve_normal(grid, np.zeros((3, 3)), LOAD, G, NU)
    with pytest.raises(ValueError, match="must be positive"):
        rolling.solve_normal(grid, rolling.quadratic_gap(grid, 1.0, 1.0), 0.0, G, NU)
    with pytest.raises(ValueError, match="elements >= 2"):
        rolling.hertz_grid(1e-3, 1e-3, elements=1)


@pytest.mark.parametrize(
    ("a", "b", "elements", "creepage", "spin"),
    [
        (6e-3, 3.6e-3, 14, (4e-4, -3e-4), 30.0),
        # a/b = 10, a case of the bundled creep table's grid: a relaxed step there would leave an
        # element's traction beyond its bound with a zero slip (it then takes the full step)
        (5e-3 * 10**0.5, 5e-3 / 10**0.5, 28, (-3.1242219185220803e-4, -3.3107378148915917e-4), -4.357539218465741e-3),
    ],
)
def test_relaxation_changes_the_sweeps_not_the_solution(a, b, elements, creepage, spin):
    # The relaxed Gauss-Seidel has the same fixed point as full steps: at a fixed point every
    # element's adhesive change is 0 whatever it is scaled by. Both stop when a sweep changes no
    # traction by more than 1e-11 of the largest; the last change bounds the error only through
    # the rate of convergence, and 1e-9 leaves a factor of 100 for it.
    grid = rolling.hertz_grid(a, b, elements=elements)
    normal = rolling.hertz_pressure(grid, a, b, LOAD, G, NU)
    full = rolling.solve_rolling(normal, creepage, spin, MU, tolerance=1e-11, relaxation=1.0)
    relaxed = rolling.solve_rolling(normal, creepage, spin, MU, tolerance=1e-11, relaxation=0.7)
    scale = float(np.hypot(full.traction_x, full.traction_y).max())
    assert np.abs(relaxed.traction_x - full.traction_x).max() <= 1e-9 * scale
    assert np.abs(relaxed.traction_y - full.traction_y).max() <= 1e-9 * scale
    np.testing.assert_array_equal(relaxed.stick, full.stick)


@pytest.mark.parametrize(
    ("a", "b", "elements", "strip"),
    [(6e-3, 3.6e-3, 14, None), (6e-3, 1e-3, 24, None), (2e-3, 8e-3, 20, None), (5e-3, 5e-3, 30, 1.0)],
)
def test_sweeps_refreshed_by_fft_are_the_direct_sweeps(a, b, elements, strip, monkeypatch):
    # Recomputing all slips by FFT at each sweep's start and updating directly only those of
    # the elements still to visit is the same Gauss-Seidel iteration: the same sweeps, and
    # tractions and slips equal to rounding (the FFT's, ~1e-15 of the largest products).
    grid = rolling.hertz_grid(a, b, elements=elements, strip_width=strip)
    normal = rolling.hertz_pressure(grid, a, b, LOAD, G, NU)
    cases = [("rolling", (4e-4, -3e-4), 30.0), ("rolling", (3e-3, 1e-3), 0.0), ("shift", (2e-6, 1e-6), None)]
    for refresh_from in (10**9, 0):
        monkeypatch.setattr(rolling, "_FFT_REFRESH_FROM", refresh_from)
        results = [
            rolling.solve_rolling(normal, creepage, spin, MU, tolerance=1e-10) if kind == "rolling"
            else rolling.solve_shift(normal, creepage, MU, tolerance=1e-10)
            for kind, creepage, spin in cases
        ]  # fmt: skip
        if refresh_from:
            direct = results
    for by_fft, by_direct, (kind, creepage, _) in zip(results, direct, cases, strict=True):
        scale = float(np.hypot(by_direct.traction_x, by_direct.traction_y).max())
        rigid_slip = float(np.hypot(*creepage)) / (grid.dx if kind == "shift" else 1.0)  # [1], as the slips
        assert by_fft.sweeps == by_direct.sweeps
        assert np.abs(by_fft.traction_x - by_direct.traction_x).max() <= 1e-12 * scale
        assert np.abs(by_fft.traction_y - by_direct.traction_y).max() <= 1e-12 * scale
        assert np.abs(by_fft.slip_x - by_direct.slip_x).max() <= 1e-12 * rigid_slip
        assert np.abs(by_fft.slip_y - by_direct.slip_y).max() <= 1e-12 * rigid_slip
        np.testing.assert_array_equal(by_fft.stick, by_direct.stick)


def test_relaxation_beyond_one_is_refused():
    grid = rolling.hertz_grid(1e-3, 1e-3, elements=4)
    normal = rolling.hertz_pressure(grid, 1e-3, 1e-3, LOAD, G, NU)
    with pytest.raises(ValueError, match=r"relaxation must lie in \(0, 1\]"):
        rolling.solve_shift(normal, (1e-6, 0.0), MU, relaxation=1.5)


def test_combined_materials_are_the_references_constants():
    # R section 1: 1/G = (1/G1 + 1/G2)/2, nu/G = (nu1/G1 + nu2/G2)/2 and K = (G/4) [(1 - 2 nu1)/G1
    # - (1 - 2 nu2)/G2]: 0 for like bodies, odd in the exchange of the bodies; a rigid body 1 on
    # an incompressible body 2 does not couple (K = 0), on a compressible one K -> -(1 - 2 nu2)/2.
    steel = rolling.combined_materials(8.1e10, 0.28, 8.1e10, 0.28)
    assert (steel.shear_modulus, steel.poisson_ratio, steel.difference) == pytest.approx((8.1e10, 0.28, 0.0))
    g1, nu1, g2, nu2 = 8e10, 0.3, 2e10, 0.45
    mixed = rolling.combined_materials(g1, nu1, g2, nu2)
    g = 2 / (1 / g1 + 1 / g2)
    assert mixed.shear_modulus == pytest.approx(g, rel=1e-15)
    assert mixed.poisson_ratio == pytest.approx(g * (nu1 / g1 + nu2 / g2) / 2, rel=1e-15)
    assert mixed.difference == pytest.approx(g / 4 * ((1 - 2 * nu1) / g1 - (1 - 2 * nu2) / g2), rel=1e-15)
    assert rolling.combined_materials(g2, nu2, g1, nu1).difference == pytest.approx(-mixed.difference, rel=1e-15)
    assert rolling.combined_materials(1e20, 0.3, g2, 0.5).difference == pytest.approx(0.0, abs=1e-9)  # G / G1
    assert rolling.combined_materials(1e20, 0.3, g2, 0.3).difference == pytest.approx(-0.2, rel=1e-9)
    with pytest.raises(ValueError, match="poisson_ratio_2 must lie in"):
        rolling.combined_materials(g1, nu1, g2, 0.7)
    with pytest.raises(ValueError, match="shear_modulus_1 must be positive"):
        rolling.combined_materials(0.0, nu1, g2, nu2)


def _dense(kernel, mx, my):
    """The influence matrix of an :class:`rolling.Influence` array over the grid's elements, flat ``ix * my + iy``."""
    ix, iy = np.divmod(np.arange(mx * my), my)
    return kernel[ix[:, None] - ix[None, :] + mx, iy[:, None] - iy[None, :] + my - 1]


def _behind(field):
    """``field(x) - field(x + dx)`` on the grid (0 beyond the leading edge): the steady slip's differences."""
    return field - np.concatenate([field[1:], np.zeros((1, field.shape[1]))])


@pytest.mark.parametrize("difference", [0.12, -0.2])
def test_different_materials_satisfy_both_problems_contact_conditions(difference):
    # Bodies of different materials (K != 0, R sections 1-2): the slip over a step is S = dx w +
    # sum_J A_tt (q_J) + sum_J A_tn (p_n,J - p_n,J+1) (the steady pressure's tangential
    # displacements too) and the deformed gap e = h + A_nn p_n + A_nx p_x + A_ny p_y - approach,
    # A_nx = -A_xn. Assembled here as dense matrices from the coefficients (checked against the
    # point kernels above), the returned solution must satisfy both problems' conditions:
    # adhesion S = 0 where |p_t| < mu p_n, slip p_t = -mu p_n S/|S|, p_n e = 0, e >= 0.
    a = _circle_radius(LOAD, 0.3, NU)
    relative_radius = 0.3
    grid = rolling.hertz_grid(a, a, elements=12)
    gap = rolling.quadratic_gap(grid, 1 / (2 * relative_radius), 1 / (2 * relative_radius))
    normal = rolling.solve_normal(grid, gap, LOAD, G, NU, difference=difference)
    (xi, eta), spin = (4e-4, -2e-4), 0.3
    result = rolling.solve_rolling(normal, (xi, eta), spin, MU, tolerance=1e-12)
    assert result.alternations > 1
    mx, my = grid.shape
    influence, pn = result.normal.influence, result.normal.pressure
    px, py = result.traction_x.ravel(), result.traction_y.ravel()
    x, y = (v.ravel() for v in grid.mesh())
    dense = {name: _dense(getattr(influence, name), mx, my) for name in ("nn", "xx", "xy", "yy", "xn", "yn")}
    qx, qy, dn = _behind(result.traction_x).ravel(), _behind(result.traction_y).ravel(), _behind(pn).ravel()
    sx = grid.dx * (xi - spin * y) + dense["xx"] @ qx + dense["xy"] @ qy + dense["xn"] @ dn
    sy = grid.dx * (eta + spin * (x + grid.dx / 6)) + dense["xy"] @ qx + dense["yy"] @ qy + dense["yn"] @ dn
    contact = pn.ravel() > 0
    bound = MU * pn.ravel()
    stick, slip = result.stick.ravel(), contact & ~result.stick.ravel()
    rigid = grid.dx * np.hypot(xi, eta)
    assert stick.any() and slip.any()
    assert np.abs(np.hypot(sx, sy)[stick]).max() <= 1e-8 * rigid
    assert np.hypot(px, py)[slip] == pytest.approx(bound[slip], rel=1e-12)
    along = (px * sx + py * sy)[slip] / (np.hypot(px, py) * np.hypot(sx, sy))[slip]
    assert along.max() <= -1 + 1e-9  # the traction opposes the slip
    deformed = gap.ravel() + dense["nn"] @ pn.ravel() - dense["xn"] @ px - dense["yn"] @ py
    approach = deformed[contact].mean()
    scale = approach - gap.ravel()[contact].min()  # the pressure's deformation, about the approach
    assert np.abs(deformed[contact] - approach).max() <= 1e-7 * scale  # the last alternation's pressure
    assert (deformed[~contact] - approach).min() >= -1e-7 * scale


def test_different_materials_are_odd_in_the_difference_parameter_at_zero_creepage():
    # With Hertz's pressure prescribed and no creepage, the pressure's tangential displacements
    # (proportional to K) drive the tangential problem alone, and Coulomb's law is odd in the
    # tangential quantities: K -> -K reverses every traction. A positive K (body 1 the more
    # compressible, its surface drawn towards the contact's centre: u_x = -K X/(pi G r^2) per
    # unit force) acts like a positive creepage near the centre (S = -dx du_x/dx > 0): F_x < 0.
    a = _circle_radius(LOAD, 0.3, NU)
    grid = rolling.hertz_grid(a, 0.7 * a, elements=16)
    results = []
    for difference in (0.1, -0.1):
        normal = rolling.hertz_pressure(grid, a, 0.7 * a, LOAD, G, NU, difference=difference)
        results.append(rolling.solve_rolling(normal, (0.0, 0.0), 0.0, MU, tolerance=1e-12))
    positive, negative = results
    scale = float(np.hypot(positive.traction_x, positive.traction_y).max())
    assert np.abs(positive.traction_x + negative.traction_x).max() <= 1e-9 * scale
    assert np.abs(positive.traction_y + negative.traction_y).max() <= 1e-9 * scale
    np.testing.assert_array_equal(positive.stick, negative.stick)
    assert positive.force_x < -0.01 * MU * LOAD
    assert positive.alternations == 1  # a prescribed pressure is not solved again


def test_a_shift_of_different_materials_is_refused_with_the_reason():
    grid = rolling.hertz_grid(1e-3, 1e-3, elements=4)
    normal = rolling.hertz_pressure(grid, 1e-3, 1e-3, LOAD, G, NU, difference=0.1)
    with pytest.raises(ValueError, match="loading history"):
        rolling.solve_shift(normal, (1e-6, 0.0), MU)


def test_plane_rolling_of_different_materials_gives_the_closed_form_force():
    # Derived here for a strip (plane strain) in complete adhesion (friction = inf) with Hertz's
    # pressure p = p0 sqrt(1 - x^2/a^2). The pressure's kernel -K X/(pi G r^2) integrated over y
    # is -K sign(X)/G, so its slip gradient is -2 K p/G; the traction's is -(2 (1 - nu)/(pi G))
    # H[q] (H[q](x) = p.v. int q(s)/(x - s) ds), and adhesion, du_x/dx = xi, reads
    #   (1/pi) H[q] = f,   f = -G/(2 (1 - nu)) (xi + 2 K p / G),
    # with q bounded at the leading edge x = a. Its solution's total is int f(s) sqrt((a + s)/(a - s))
    # ds (the adjoint problem's solution for a constant: (1/pi) H[sqrt((a - s)/(a + s))] = 1), so
    #   F_x = -pi a G xi / (2 (1 - nu)) - 2 a K p0 / (1 - nu)   per unit width.
    # The creepage's part is Kalker's 2D linear theory; the K part, here at xi = 0, converges at
    # order 1/2 (the pressure's differences along x near its square-root edges): its error
    # shrinks by about 1/sqrt(2) as the elements halve, and the extrapolation of 50 and 100 elements
    # at that order is within 0.5 % of the closed form (the strip's finite width, 200 a, included).
    radius, a, difference = 0.5, 5e-3, 0.1
    width = 200 * a
    normal_per_width = np.pi * a * a * G / (4 * radius * (1 - NU))  # R section 4, 2D Hertz
    p0 = 2 * normal_per_width / (np.pi * a)
    expected = -2 * a * difference * p0 / (1 - NU)
    ratios = []
    for elements in (50, 100):
        grid = rolling.hertz_grid(a, a, elements=elements, strip_width=width)
        normal = rolling.hertz_pressure(grid, a, a, normal_per_width * width, G, NU, difference=difference)
        result = rolling.solve_rolling(normal, (0.0, 0.0), 0.0, np.inf, tolerance=1e-10)
        ratios.append(result.force_x / width / expected)
    errors = [1 - ratio for ratio in ratios]
    assert 0 < errors[1] < errors[0] < 0.04
    assert errors[1] / errors[0] == pytest.approx(1 / np.sqrt(2), abs=0.05)
    extrapolated = (ratios[1] * np.sqrt(2) - ratios[0]) / (np.sqrt(2) - 1)
    assert extrapolated == pytest.approx(1.0, abs=5e-3)
