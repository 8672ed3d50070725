"""Creep laws against Kalker's linear theory, saturation and signs (kalker-hertz.md section 2)."""

from __future__ import annotations

import math
import re

import numba
import numpy as np
import pytest

from dynamics.creep import (
    CREEP_LAWS,
    MAX_FASTSIM_GRID,
    CreepContact,
    CreepLaw,
    creep_forces,
    creep_law,
    fastsim,
    fastsim_on_grid,
    kalker_linear,
    polach,
)

# A Hertzian tread contact: a = 6 mm, b = 4 mm (a/b = 1.5), C11/C22/C23/C33 for b/a = 0.67 at nu 0.28
# (kalker-hertz.md 1: about 4.7, 4.35, 2.1, 0.95), G = 8.2e10 Pa, mu = 0.3, N = 80 kN.
CONTACT = (6e-3, 4e-3, 4.7, 4.35, 2.1, 0.95, 8.2e10, 0.3, 80e3)
PATCH = CreepContact(*CONTACT)  # the same contact as the kernels' dispatch takes it
NONLINEAR = ["shen_hedrick_elkins", "polach", "fastsim"]
SMALL_CREEPAGES = [(1e-6, 0.0, 0.0), (0.0, 1e-6, 0.0), (0.0, 0.0, 1e-4), (0.0, -5e-7, 2e-5), (3e-7, -5e-7, 2e-5)]


@pytest.mark.parametrize(
    ("name", "creepage"),
    [
        (name, creepage)
        for name in NONLINEAR
        for creepage in SMALL_CREEPAGES
        if not (name == "polach" and creepage[0] != 0.0 and creepage[1:] != (0.0, 0.0))
    ],
)
def test_small_creepage_forces_equal_kalker_linear(name, creepage):
    # Shen-Hedrick-Elkins departs by u/3 (u = |F| / (mu N) ~ 4e-4 here). FASTSIM's flexibilities are
    # defined to reproduce the linear forces; its 40 x 40 midpoint grid does so to 3.6e-4 relative.
    # Polach's gradient eps reduces to the linear slope (its departure is O(eps^2)), except when
    # longitudinal and lateral creepage mix: then one blended coefficient C_jj serves both
    # directions (Polach 1999), which is his model, not an error: that case is left out here and
    # tested in test_polach_blends_kalker_coefficients_for_mixed_creepage.
    # The spin moment of both is the saturated one (laws.saturated_spin_moment), Kalker's linear
    # moment at small creepage (its departure: the saturated share, and u^1.3 / 1.3 for the
    # spin's own part). FASTSIM's spin moment is the simplified theory's own, about 25 % below
    # the linear one: not compared.
    compared = 3 if name != "fastsim" else 2
    linear = np.array(kalker_linear(*CONTACT, *creepage)[:compared])
    got = np.array(CREEP_LAWS[name].function(*CONTACT, *creepage)[:compared])
    scale = np.abs(linear[:2]).max()
    np.testing.assert_allclose(got[:2], linear[:2], rtol=0, atol=1e-3 * scale)
    if compared == 3:
        assert got[2] == pytest.approx(linear[2], rel=1e-3, abs=1e-9)


@pytest.mark.parametrize("name", NONLINEAR)
def test_forces_saturate_at_mu_n(name):
    mu_n = CONTACT[7] * CONTACT[8]
    rng = np.random.default_rng(0)
    for creepage in rng.normal(0, 0.01, size=(200, 3)) * np.array([1, 1, 20]):
        fx, fy, _ = CREEP_LAWS[name].function(*CONTACT, *creepage)
        assert np.hypot(fx, fy) <= mu_n * (1 + 1e-12)
    fx, _, _ = CREEP_LAWS[name].function(*CONTACT, 0.5, 0.0, 0.0)  # full sliding: the whole patch slips
    # Polach's resultant 2/pi (eps/(1+eps^2) + atan eps) approaches 1 as 1 - 4/(3 pi eps^3): 1.2e-7 here.
    assert fx == pytest.approx(-mu_n, rel=1e-6 if name == "polach" else 1e-9)


@pytest.mark.parametrize("name", list(CREEP_LAWS))
def test_spin_gives_lateral_force_of_kalkers_sign(name):
    # Kalker's convention (kalker-hertz.md 2): fy = -G a b sqrt(ab) C23 spin for spin alone.
    _, fy, _ = CREEP_LAWS[name].function(*CONTACT, 0.0, 0.0, 0.1)
    assert fy < 0.0


@numba.njit
def _driver(law, creepages):
    total = 0.0
    for k in range(creepages.shape[0]):
        fx, fy, mz = law(*(6e-3, 4e-3, 4.7, 4.35, 2.1, 0.95, 8.2e10, 0.3, 80e3), creepages[k, 0], creepages[k, 1],
                         creepages[k, 2])  # fmt: skip
        total += fx
    return total


def test_laws_pass_to_a_jitted_driver_as_arguments():
    creepages = np.full((3, 3), 1e-6)
    # (a tabulated law reaches the kernels as its table, through creep_law: its function is plain Python)
    for law in (entry.function for entry in CREEP_LAWS.values() if entry.tabulated is None):
        assert _driver(law, creepages) == pytest.approx(3 * law(*CONTACT, 1e-6, 1e-6, 1e-6)[0], rel=1e-12)


def test_linear_law_dissipates_exactly_the_quadratic_form():
    # With Kalker's linear law the C23 coupling terms cancel in fx xi_x + fy xi_y + mz spin (C32 = -C23),
    # so the dissipated power is V G [a b C11 xi_x^2 + a b C22 xi_y^2 + (a b)^2 C33 spin^2] >= 0.
    from dynamics._kernels.contact.kinematics import dissipated_power, wear_number

    a, b, c11, c22, c23, c33, g = CONTACT[:7]
    rng = np.random.default_rng(5)
    for xi_x, xi_y, spin in rng.normal(0, 1e-3, size=(50, 3)) * np.array([1, 1, 50]):
        fx, fy, mz = kalker_linear(*CONTACT, xi_x, xi_y, spin)
        expected = 30.0 * g * (a * b * c11 * xi_x**2 + a * b * c22 * xi_y**2 + (a * b) ** 2 * c33 * spin**2)
        assert dissipated_power(30.0, fx, fy, mz, xi_x, xi_y, spin) == pytest.approx(expected, rel=1e-12)
    # Wear number of a hand-worked case: fx xi_x + fy xi_y = -2 * 1e-3 + 3 * (-2e-3) = -0.008 N, mz spin = 0.5 N.
    assert wear_number(-2.0, 3.0, -5.0, 1e-3, -2e-3, -0.1, False) == pytest.approx(0.008, rel=1e-14)
    assert wear_number(-2.0, 3.0, -5.0, 1e-3, -2e-3, -0.1, True) == pytest.approx(0.508, rel=1e-14)


def _simplified_theory_longitudinal_force(creepage):
    """Kalker's simplified theory for pure longitudinal creepage, strip by strip in closed form.

    Each strip at y (half-length l = a sqrt(1 - y^2/b^2)) builds traction s (l - x) from its
    leading edge, s = xi / L1 with L1 = 8a / (3 C11 G) (kalker-hertz.md section 2), until it
    meets the bound k (l^2 - x^2) of the parabolic pressure, k = 2 mu N / (pi a^3 b), at
    x_s = s / k - l; behind that it slides (all of it once x_s >= l). The strip forces are integrated over y by
    quadrature. Returns |Fx| [N].
    """
    from scipy.integrate import quad

    a, b, c11, _, _, _, shear_modulus, friction, normal = CONTACT
    slope = creepage * 3.0 * c11 * shear_modulus / (8.0 * a)
    k = 2.0 * friction * normal / (np.pi * a**3 * b)

    def strip(y):
        half = a * np.sqrt(max(1.0 - (y / b) ** 2, 0.0))
        x_s = slope / k - half
        if x_s >= half:  # no adhesion left: the whole strip slides
            return 4.0 * k * half**3 / 3.0
        return slope * (half - x_s) ** 2 / 2.0 + k * (half**2 * x_s - x_s**3 / 3.0 + 2.0 * half**3 / 3.0)

    return quad(strip, -b, b, limit=200)[0]


@pytest.mark.parametrize("saturation", [0.01, 0.1, 0.5, 1.0, 2.0, 3.0])
def test_fastsim_follows_the_simplified_theory_in_closed_form(saturation):
    # FASTSIM is the discretised simplified theory: for pure longitudinal creepage its force must
    # converge to the strip-wise closed form above. The creepage is set as a multiple of mu N over
    # Kalker's linear slope G a b C11 (1 = the linear force would reach mu N). Measured with the
    # 40 x 40 grid: +3.8e-3 relative at 0.01, +1.8e-3 at 0.1, +1.8e-4 at 1, -1.3e-6 at 3 (where
    # F = 0.9994 mu N); 1 % allowed.
    a, b, c11, _, _, _, shear_modulus, friction, normal = CONTACT
    creepage = saturation * friction * normal / (shear_modulus * a * b * c11)
    reference = _simplified_theory_longitudinal_force(creepage)
    fx = CREEP_LAWS["fastsim"].function(*CONTACT, creepage, 0.0, 0.0)[0]
    assert fx < 0.0  # opposes the creepage
    assert abs(fx) == pytest.approx(reference, rel=1e-2)


def test_polach_blends_kalker_coefficients_for_mixed_creepage():
    # Polach (1999): at small creepage the resultant is G a b C_jj s along the creepage, with
    # C_jj = hypot(C11 xi_x / s, C22 xi_y / s), s = hypot(xi_x, xi_y).
    a, b, c11, c22, _, _, shear_modulus, _, _ = CONTACT
    xi_x, xi_y = 3e-7, -5e-7
    s = np.hypot(xi_x, xi_y)
    blended = np.hypot(c11 * xi_x / s, c22 * xi_y / s)
    fx, fy, mz = polach(*CONTACT, xi_x, xi_y, 0.0)
    np.testing.assert_allclose([fx, fy], -shear_modulus * a * b * blended * np.array([xi_x, xi_y]), rtol=1e-6)
    c, c23 = np.sqrt(a * b), CONTACT[4]
    assert mz == pytest.approx(shear_modulus * c**3 * c23 * xi_y, rel=1e-3)  # Kalker's linear coupling


@pytest.mark.parametrize("direction", [0, 1])
def test_polach_stays_within_a_few_per_cent_of_fastsim(direction):
    # Both are closed-form/discretised versions of a parabolic traction bound over the Hertz ellipse,
    # so their creep curves for pure longitudinal or lateral creepage should lie within "a few per
    # cent" of mu N (the issue's tolerance for FASTSIM against published numbers). Measured largest
    # difference 0.037 mu N (near the knee, linear force ~ mu N); 5 % allowed.
    a, b, c11, c22, _, _, shear_modulus, friction, normal = CONTACT
    mu_n = friction * normal
    coefficient = (c11, c22)[direction]
    for saturation in np.linspace(0.05, 5.0, 40):
        creepage = np.zeros(3)
        creepage[direction] = saturation * mu_n / (shear_modulus * a * b * coefficient)
        reference = fastsim(*CONTACT, *creepage)[direction]
        assert polach(*CONTACT, *creepage)[direction] == pytest.approx(reference, abs=0.05 * mu_n)


@pytest.mark.parametrize("name", sorted(CREEP_LAWS))
def test_each_code_runs_its_own_law(name):
    # The simulation kernels call a law by its code and options (creep_forces): every law's
    # spec must give exactly the named law's forces, at a creepage where the four laws differ.
    creepage = (2e-3, -1.5e-3, 0.3)
    assert creep_forces(creep_law(name), PATCH, *creepage, 30.0) == CREEP_LAWS[name].function(*CONTACT, *creepage)


@pytest.mark.parametrize("saturation", [0.1, 0.5, 1.0, 2.0])
def test_fastsim_converges_to_the_simplified_theory_as_its_grid_is_refined(saturation):
    # The closed form of test_fastsim_follows_the_simplified_theory_in_closed_form is the limit of
    # FASTSIM's grid: each doubling of strips and elements must bring the force closer to it, and
    # 160 x 160 within 1e-4 (measured: 9e-5 at 0.1, 3e-6 at 2).
    a, b, c11, _, _, _, shear_modulus, friction, normal = CONTACT
    creepage = saturation * friction * normal / (shear_modulus * a * b * c11)
    reference = _simplified_theory_longitudinal_force(creepage)
    errors = [abs(abs(fastsim_on_grid(n, n, PATCH, creepage, 0.0, 0.0)[0]) - reference) / reference
              for n in (5, 10, 20, 40, 80, 160)]  # fmt: skip
    assert all(finer < coarser for coarser, finer in zip(errors, errors[1:], strict=False))
    assert errors[-1] < 1e-4


def test_a_creep_spec_can_give_fastsim_its_grid():
    creepage = (2e-3, -1.5e-3, 0.3)
    on_grid = creep_forces(creep_law("fastsim:grid=20x30"), PATCH, *creepage, 30.0)
    assert on_grid == fastsim_on_grid(20, 30, PATCH, *creepage)
    assert on_grid != fastsim(*CONTACT, *creepage)  # another grid, another discretisation
    assert creep_forces(creep_law("fastsim:grid=40x40"), PATCH, *creepage, 30.0) == fastsim(*CONTACT, *creepage)
    assert creep_forces(creep_law(f"fastsim:grid={MAX_FASTSIM_GRID}x1"), PATCH, *creepage, 30.0) == fastsim_on_grid(
        MAX_FASTSIM_GRID, 1, PATCH, *creepage
    )


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        (
            "coulomb",
            "unknown creep law 'coulomb'; accepted: kalker_linear, shen_hedrick_elkins, polach, fastsim, exact_table, "
            "exact_table:file=PATH",
        ),
        ("polach:grid=20x20", "polach takes ka=NUMBER, ks=NUMBER, a=NUMBER, b=NUMBER, separated by commas"),
        ("kalker_linear:grid=20x20", "kalker_linear takes no options"),
        ("fastsim:strips=20", "fastsim takes grid=STRIPSxELEMENTS, two whole numbers"),
        ("fastsim:grid=20", "fastsim takes grid=STRIPSxELEMENTS, two whole numbers"),
        ("fastsim:grid=20xten", "fastsim takes grid=STRIPSxELEMENTS, two whole numbers"),
        ("fastsim:grid=0x20", "strips and elements must each be 1 to 999"),
        ("polach:", "polach takes ka=NUMBER"),
        ("fastsim:grid= 10x20", "fastsim takes grid=STRIPSxELEMENTS, two whole numbers"),
        ("fastsim:grid=1_0x20", "fastsim takes grid=STRIPSxELEMENTS, two whole numbers"),
        ("polach:ka=one", "ka='one' is not a number"),
        ("polach:ka=0.5,ks=0.8", "needs 0 < ks <= ka <= 1 (Polach 2005), got ka=0.5, ks=0.8"),
        ("polach:a=1.5", "needs 0 < a <= 1 and b >= 0 [s/m], got a=1.5, b=0.0"),
        ("polach:b=-1", "needs 0 < a <= 1 and b >= 0 [s/m], got a=1.0, b=-1.0"),
        ("polach:b=nan", "the options must be finite numbers"),
    ],
)
def test_a_bad_creep_spec_is_named_with_what_is_accepted(spec, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        creep_law(spec)


def test_a_law_code_of_no_law_gives_non_finite_forces():
    # The kernels take raw codes: one that names no law, or FASTSIM without a grid, must not
    # pass for a law without forces.
    options = (0.0, 0.0, 0.0, 0.0)
    for code in (4, 5, 7, -1):
        assert all(np.isnan(creep_forces(CreepLaw(code, options), PATCH, 1e-3, 0.0, 0.0, 30.0)))
    assert all(np.isnan(creep_forces(creep_law("fastsim")._replace(options=options), PATCH, 1e-3, 0.0, 0.0, 30.0)))


def _polach_2005(spec, creepage, speed=30.0):
    return np.array(creep_forces(creep_law(spec), PATCH, *creepage, speed))


@pytest.mark.parametrize("creepage", [(2e-3, 0.0, 0.0), (1e-3, -1.5e-3, 0.3), (0.0, 5e-4, -0.8), (0.02, 0.01, 0.0)])
def test_polach_2005_with_no_reduction_and_constant_friction_is_the_1999_model(creepage):
    # Polach (2005), Wear 258: k_A = k_S = 1 and A = mu_inf / mu0 = 1 give the 1999 formula
    # exactly, whatever the decay B and the speed.
    expected = np.array(polach(*CONTACT, *creepage))
    for spec in ("polach", "polach:ka=1,ks=1,a=1,b=0", "polach:a=1,b=3.5"):
        for speed in (5.0, 80.0):
            np.testing.assert_array_equal(_polach_2005(spec, creepage, speed), expected)


def test_polach_2005_reduction_factors_scale_the_initial_slope():
    # Polach (2005): F = 2 mu N / pi (k_A eps / (1 + (k_A eps)^2) + atan(k_S eps)). At small eps
    # that is 2 mu N / pi (k_A + k_S) eps against 1999's 2 mu N / pi 2 eps: (k_A + k_S) / 2 of the
    # slope. At large eps it is mu N (1 + 2 / pi (1 / k_A - 1 / k_S) / eps) to first order in 1 / eps.
    a, b, c11, _, _, _, shear_modulus, friction, normal = CONTACT
    small, large = (1e-7, 0.0, 0.0), (5.0, 0.0, 0.0)
    linear = polach(*CONTACT, *small)[0]
    gradient = math.pi * shear_modulus * a * b * c11 * large[0] / (4 * friction * normal)
    for k_adhesion, k_slip in ((1.0, 0.4), (0.6, 0.3), (0.8, 0.8)):
        spec = f"polach:ka={k_adhesion},ks={k_slip}"
        assert _polach_2005(spec, small)[0] == pytest.approx(0.5 * (k_adhesion + k_slip) * linear, rel=1e-6)
        saturated = friction * normal * (1 + 2 / math.pi * (1 / k_adhesion - 1 / k_slip) / gradient)
        assert -_polach_2005(spec, large)[0] == pytest.approx(saturated, rel=1e-6)


def test_polach_2005_falling_friction_lowers_the_force_past_its_peak():
    # mu = mu0 ((1 - A) exp(-B w) + A), w = V s the slip velocity: past the peak the force falls
    # towards A mu0 N (Polach 2005, figure 4's shape), where the 1999 model keeps rising to mu0 N.
    spec, speed, mu_n = "polach:ka=1,ks=0.4,a=0.4,b=0.6", 30.0, CONTACT[7] * CONTACT[8]
    creepages = np.linspace(1e-4, 0.2, 400)
    force = np.array([-_polach_2005(spec, (s, 0.0, 0.0), speed)[0] for s in creepages])
    peak = int(np.argmax(force))
    assert 0 < peak < creepages.size - 1
    assert np.all(np.diff(force[peak:]) < 0.0)  # falls past the peak
    assert force[peak] < mu_n
    # at the end (w = 6 m/s) saturated at mu(w) N, less 2 / pi (1 / k_S - 1 / k_A) / eps of it
    a, b, c11, _, _, _, shear_modulus, friction, normal = CONTACT
    mu = friction * (0.6 * np.exp(-0.6 * speed * creepages[-1]) + 0.4)
    gradient = math.pi * shear_modulus * a * b * c11 * creepages[-1] / (4 * mu * normal)
    assert force[-1] == pytest.approx(mu * normal * (1 + 2 / math.pi * (1 - 1 / 0.4) / gradient), rel=1e-4)
    rising = np.array([-polach(*CONTACT, s, 0.0, 0.0)[0] for s in creepages])
    assert np.all(np.diff(rising) > 0.0)
