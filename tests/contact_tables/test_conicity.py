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


def _restoring_then_not(g: float, a: float, b: float) -> DeltaR:
    """delta_r = 2 g y for |y| < a and 2 g (y - b sign(y)) beyond: with b > a it jumps down at +-a
    to 2 g (a - b) < 0 and does not restore again until |y| = b. Nodes 1 um apart, the jumps as
    two nodes 1 um apart (as delta_r_function makes them)."""
    inner = np.linspace(-a + 0.5e-6, a - 0.5e-6, 4000)
    outer = np.linspace(a + 0.5e-6, 0.012, 10000)
    y = np.concatenate([-outer[::-1], inner, outer])
    delta_r = np.where(np.abs(y) < a, 2 * g * y, 2 * g * (y - b * np.sign(y)))
    return DeltaR(y, delta_r)


def test_delta_r_that_stops_restoring_leaves_amplitudes_without_a_motion():
    # conicity-method.md, method A: a motion of energy C turns at y1 < y0 < y2 with S(y1) = S(y2) = C
    # and C > S between them. Here (e r0 = 1) S = g y^2 for |y| < a and g a^2 + g ((|y| - b)^2 -
    # (a - b)^2) beyond: it peaks at |y| = a, falls until |y| = b and regains g a^2 at |y| = 2 b - a.
    # So no motion turns in a < |y| < 2 b - a: the amplitudes a .. 2 b - a (2 to 4 mm) have no
    # wavelength and no conicity. Below a the motion is the cone's (Klingel: tan(gamma_e) = g); above
    # 2 b - a it is two harmonic arcs: from the turning point A, y - b = (A - b) cos(w t) (w^2 = 2 g)
    # reaches a after t1 = acos((a - b) / (A - b)) / w at speed v = w sqrt((A - b)^2 - (a - b)^2),
    # then y = A' sin(w t) with A'^2 = a^2 + v^2 / w^2 reaches 0 after t2 = asin(a / A') / w; a
    # quarter period is t1 + t2 and tan(gamma_e) = 2 pi^2 / period^2.
    g, a, b = 0.05, 2e-3, 3e-3
    dr = _restoring_then_not(g, a, b)
    w = np.sqrt(2 * g)
    amplitude = 5e-3
    t1 = np.arccos((a - b) / (amplitude - b)) / w
    t2 = np.arcsin(a / np.sqrt(a**2 + (amplitude - b) ** 2 - (a - b) ** 2)) / w
    beyond = 2 * np.pi**2 / (4 * (t1 + t2)) ** 2

    result = ct.conicity_result(dr, [1.5e-3, 2.2e-3, 3e-3, 3.8e-3, amplitude])
    assert result.status.tolist() == [0, 3, 3, 3, 0]
    np.testing.assert_allclose(result.conicity[[0, 4]], [g, beyond], rtol=1e-6)
    assert np.isnan(result.conicity[1:4]).all()
    assert np.isnan(ct.equivalent_conicity(dr, 3e-3))
    reason = result.reason[2]
    assert reason.startswith("no oscillation of this amplitude (EN 15302 method A)")
    # The band where delta_r does not restore is a .. b on each side; the gap is a .. 2 b - a.
    assert "y = -3.000..-2.000 mm (delta_r >= 0) and y = 2.000..3.000 mm (delta_r <= 0)" in reason
    assert "amplitudes 2.000 to 4.000 mm have no kinematic wavelength" in reason
    assert result.reason[0] == result.reason[4] == ""
    (gap,) = dr.gaps
    assert (gap.low, gap.high) == (pytest.approx(a, abs=1e-6), pytest.approx(2 * b - a, abs=1e-6))


def test_nan_reasons_are_one_line_each_and_summarised_per_run():
    dr = _restoring_then_not(0.05, 2e-3, 3e-3)
    result = ct.conicity_result(dr, np.array([1e-3, 2.2e-3, 3e-3, 20e-3, -1e-3]))
    assert result.status.tolist() == [0, 3, 3, 2, 1]
    assert result.reason[3] == (
        "amplitude 20.000 mm is beyond what the table supports (12.000 mm: the motion must stay inside "
        "y = -12.000..12.000 mm); widen the y grid"
    )
    assert result.reason[4] == "amplitude -1 mm is not positive; give amplitudes > 0"
    summary = result.nan_summary()
    assert summary.startswith("NaN at 2.2 to 3 mm: no oscillation of this amplitude")
    assert "; NaN at 20 mm: amplitude 20.000 mm is beyond" in summary
    assert summary.endswith("; NaN at -1 mm: amplitude -1 mm is not positive; give amplitudes > 0")
    for text in (*result.reason, summary):
        assert "\n" not in text and "np." not in text and "float64" not in text
    b = ct.conicity_result(dr, [20e-3], method="B")
    assert b.reason == (
        "y0 +- amplitude = -20.000..20.000 mm leaves the table's y = -12.000..12.000 mm; widen the y grid",
    )
    with pytest.raises(ValueError, match=r"^method='D'; use one of A, B, C$"):
        ct.conicity_result(dr, 3e-3, method=np.str_("D"))


@pytest.fixture(scope="module")
def worn_rail_288_column():
    """S1002 on the worn rail after 288 wear iterations (bundled, wear-simulation-rail-288), psi = 0.

    The assembly's defaults, as ``wheelrail conicity --wheel S1002 --rail wear-simulation-rail-288``.
    """
    return ct.build_table(
        ct.Assembly(wheel="S1002", rail="wear-simulation-rail-288"), ct.DEFAULT_Y, np.array([0.0]), progress=False
    )


def test_worn_rail_288_has_no_conicity_where_delta_r_stops_restoring(worn_rail_288_column):
    # Method A (conicity-method.md): the same wheel on the same rail both sides makes delta_r odd
    # (y0 = 0, S even), so a motion of amplitude A turns at +-A, and exists only if S(A) > S(y)
    # for every 0 < y < A. The table's own delta_r, integrated by the trapezoid rule over its
    # 0.1 mm nodes, says where that fails: 3 and 4 mm (delta_r < 0 from 2.8 to 3.6 mm, where the
    # contact has jumped inwards), not 2 or 5 mm.
    column = worn_rail_288_column.sel(psi=0.0)
    y, delta_r = column["y"].values, column["delta_r"].values
    assert np.allclose(delta_r, -delta_r[::-1], rtol=0, atol=1e-12)  # odd: y0 = 0
    right = y >= -1e-12
    s = np.concatenate([[0.0], np.cumsum(0.5 * (delta_r[right][1:] + delta_r[right][:-1]) * np.diff(y[right]))])

    def has_motion(amplitude):
        inside = y[right] < amplitude - 1e-12
        return bool(np.interp(amplitude, y[right], s) > s[inside].max())

    assert [has_motion(a) for a in (2e-3, 3e-3, 4e-3, 5e-3)] == [True, False, False, True]
    result = ct.conicity_result(worn_rail_288_column, [2e-3, 3e-3, 4e-3, 5e-3])
    assert result.status.tolist() == [0, 3, 3, 0]
    assert np.isnan(result.conicity[1:3]).all() and (result.conicity[[0, 3]] > 0).all()
    assert "delta_r <= 0" in result.reason[1] and "np." not in result.reason[1]
    # The table built with the default amplitudes carries the reason where it stores NaN.
    stored = worn_rail_288_column["equivalent_conicity"]
    assert np.isnan(stored.sel(amplitude=[3e-3, 4e-3], method="nearest").values).all()
    assert "mm: no oscillation of this amplitude (EN 15302 method A)" in stored.attrs["comment"]


def test_the_conicity_command_prints_why_an_amplitude_has_none(worn_rail_288_column, capsys):
    from dynamics.cli import main

    assert main(["conicity", "--wheel", "S1002", "--rail", "wear-simulation-rail-288", "--amplitude", "2", "3"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    reason = ct.conicity_result(worn_rail_288_column, [3e-3]).reason[0]  # the same column, built the same way
    assert lines[0].startswith("amplitude  2.00 mm   tan(gamma_e) = 0.") and not lines[0].endswith(")")
    assert lines[1] == f"amplitude  3.00 mm   tan(gamma_e) = nan   ({reason})" and "delta_r <= 0" in reason


def test_an_amplitude_that_no_energy_resolves_has_no_conicity():
    # delta_r falls linearly to 1e-20 m at |y| = 1.5 mm, stays there to 1.6 mm and restores
    # again. Across that band S rises by 1e-20 * 1e-4 = 1e-24 m2 over C = S(1.5 mm) = 7.5e-8 m2
    # (0.5 * 1e-4 * 1e-3 + 0.5 * 1e-4 * 0.5e-3), 1.3e-17 relative, below float64's 2.2e-16:
    # the energies that round to C give amplitudes up to 1.6 mm and none strictly between, so
    # 1.55 mm has no motion. At 1.4 mm delta_r is 2e-5 m: one rounding step of C (1.7e-23 m2)
    # moves the amplitude by 1.7e-23 / 2e-5 = 8e-19 m (dA/dC = 1 / delta_r on a symmetric
    # delta_r), resolved.
    nodes = np.array([0.0, 1.0e-3, 1.5e-3, 1.6e-3, 2.0e-3, 12e-3])
    values = np.array([0.0, 1e-4, 1e-20, 1e-20, 2e-4, 2e-3])
    y = np.concatenate([-nodes[:0:-1], nodes])
    delta_r = np.concatenate([-values[:0:-1], values])
    result = ct.conicity_result(DeltaR(y, delta_r), np.array([1.0e-3, 1.4e-3, 1.55e-3]))
    assert result.status.tolist() == [0, 0, 3]
    assert result.conicity[0] == pytest.approx(0.05, rel=1e-9)  # inside the cone delta_r = 2 * 0.05 * y
    assert np.isfinite(result.conicity[1]) and np.isnan(result.conicity[2])
    assert "resolved" in result.reason[2] and "1.550000" in result.reason[2]
