"""Equivalent conicity (EN 15302 method A) against closed forms.

conicity-method.md: tan(gamma_e) = 2 pi^2 r0 e / lambda^2 from the nonlinear kinematic
equation y'' + delta_r(y) / (e r0) = 0; with e r0 = 1 the wavelength is the period in x.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from scipy.special import ellipk

import contact_tables as ct
from contact_tables.conicity import DeltaR


def test_cone_gives_its_slope_at_every_amplitude():
    # Klingel: delta_r = 2 tan(gamma) y is harmonic, tan(gamma_e) = tan(gamma) for all amplitudes.
    y = np.linspace(-0.01, 0.01, 401)
    values = ct.equivalent_conicity(DeltaR(y, 2 * 0.05 * y), np.array([1e-3, 3e-3, 7e-3]))
    np.testing.assert_allclose(values, 0.05, rtol=1e-9)


@pytest.mark.parametrize("amplitude", [0.001, 0.002, 0.005, 0.007])
def test_duffing_delta_r_matches_the_elliptic_period(amplitude):
    # delta_r = 2 l y + b y^3 makes y'' + a y + b y^3 = 0 (a = 2 l, e r0 = 1), a Duffing
    # oscillator of amplitude A and period T = 4 K(m) / sqrt(a + b A^2), m = b A^2 / (2 (a + b A^2)).
    # delta_r is sampled every 1 um and taken piecewise linear: agreement to 1e-7 relative.
    lam, b = 0.15, 4000.0
    y = np.linspace(-0.012, 0.012, 24001)
    a = 2 * lam
    m = b * amplitude**2 / (2 * (a + b * amplitude**2))
    period = 4 * ellipk(m) / np.sqrt(a + b * amplitude**2)
    expected = 2 * np.pi**2 / period**2
    assert ct.equivalent_conicity(DeltaR(y, 2 * lam * y + b * y**3), amplitude) == pytest.approx(expected, rel=1e-7)


def test_asymmetric_delta_r_oscillates_about_its_zero():
    # A shifted cone, delta_r = 2 g (y - y0): same conicity, about y0 (the asymmetric EN 15302 cases).
    y = np.linspace(-0.012, 0.012, 2401)
    d = DeltaR(y, 2 * 0.1 * (y - 0.0013))
    assert d.y0 == pytest.approx(0.0013, abs=1e-12)
    assert ct.equivalent_conicity(d, 0.004) == pytest.approx(0.1, rel=1e-9)


def test_step_in_delta_r_is_resolved_not_smeared():
    # delta_r = 2 g y + c sign(y) (a jump at y = 0), e r0 = 1. By symmetry the turning points
    # are +-A; from A, y'' = -(w^2 y + c) with w^2 = 2 g gives y = (A + c/w^2) cos(w t) - c/w^2,
    # which reaches 0 after a quarter period t = acos((c/w^2) / (A + c/w^2)) / w.
    g, c, amplitude = 0.05, 2e-4, 0.004
    w = np.sqrt(2 * g)
    quarter = np.arccos((c / w**2) / (amplitude + c / w**2)) / w
    expected = 2 * np.pi**2 / (4 * quarter) ** 2
    y = np.concatenate([np.linspace(-0.01, -0.5e-6, 2000), np.linspace(0.5e-6, 0.01, 2000)])
    delta_r = 2 * g * y + c * np.sign(y)
    assert ct.equivalent_conicity(DeltaR(y, delta_r), amplitude) == pytest.approx(expected, rel=1e-6)


def test_methods_b_and_c_agree_on_a_cone():
    y = np.linspace(-0.01, 0.01, 401)
    d = DeltaR(y, 2 * 0.07 * y)
    assert ct.equivalent_conicity(d, 0.003, method="B") == pytest.approx(0.07, rel=1e-9)
    assert ct.equivalent_conicity(d, 0.003, method="C") == pytest.approx(0.07, rel=1e-6)


def test_amplitude_beyond_the_table_is_nan():
    y = np.linspace(-0.005, 0.005, 101)
    assert np.isnan(ct.equivalent_conicity(DeltaR(y, 0.1 * y), 0.006))


def _cone_column(y_jump: float, step: float) -> xr.Dataset:
    """A psi = 0 column of a 1:20 cone, r = r0 +- 0.05 y, whose two wheels jump together at ``y_jump``.

    Both wheels' rolling radii step up by ``step`` [m] there (a jump of one wheel rolls the
    wheelset, and the other wheel's contact may jump at the same y).
    """
    y = np.round(np.arange(-100, 101) * 1e-4, 12)
    up = np.where(y > y_jump, step, 0.0)
    left, right = 0.46 + 0.05 * y + up, 0.46 - 0.05 * y + up
    radius = np.stack([left, right], axis=-1)[:, None, :, None]  # (y, psi, side, candidate)
    jump = np.full((1, 2, 1), y_jump)
    r_before = np.stack([0.46 + 0.05 * y_jump, 0.46 - 0.05 * y_jump])[None, :, None]
    return xr.Dataset(
        {
            "delta_r": (("y", "psi"), (left - right)[:, None]),
            "active": (("y", "psi", "side"), np.zeros((y.size, 1, 2), dtype=np.int32)),
            "rolling_radius": (("y", "psi", "side", "candidate"), radius),
            "jump_y": (("psi", "side", "jump"), jump),
            "jump_rolling_radius_before": (("psi", "side", "jump"), r_before),
            "jump_rolling_radius_after": (("psi", "side", "jump"), r_before + step),
        },
        coords={"y": y, "psi": [0.0], "side": ["left", "right"]},
    )


def test_both_wheels_jumping_at_one_y_are_one_event():
    # A jump record on each wheel at the same y (within 2 um): the samples either side of it
    # take both wheels' recorded radii. Without a step this is the plain cone (Klingel:
    # tan(gamma_e) = 0.05 at every amplitude, to the quadrature's 1e-7 of the Duffing test, here
    # with samples 1 um apart inside the oscillation); with equal steps on both wheels delta_r
    # has none.
    for y_jump in (3.05e-3, -0.25e-3):
        values = ct.equivalent_conicity(_cone_column(y_jump, 0.0), np.array([2e-3, 4e-3]))
        np.testing.assert_allclose(values, 0.05, rtol=1e-7)
        stepped = ct.delta_r_function(_cone_column(y_jump, 1e-4))
        either_side = stepped(np.array([y_jump - 0.5e-6, y_jump + 0.5e-6]))  # the jump records' values
        np.testing.assert_allclose(either_side, 2 * 0.05 * y_jump, rtol=0, atol=1e-15)
