"""Track geometry (clothoids, cant signs), measured irregularities and the 2 m sliding mean."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dynamics
from dynamics._kernels.vehicles.models import track_point
from dynamics.simulation.run import _sliding_mean


def test_curve_ramps_curvature_and_cant_linearly_over_the_clothoids():
    track = dynamics.Track([dynamics.Straight(100.0), dynamics.Curve(radius=-500.0, length=200.0, cant=0.12,
                                                                     transition=60.0)])  # fmt: skip
    s = np.array([50.0, 100.0, 130.0, 160.0, 260.0, 390.0, 420.0, 500.0])
    curvature, cant = track.design(s)
    # A right curve (radius < 0): curvature -1/500; the outer rail is the left one, lifted.
    np.testing.assert_allclose(curvature, [0, 0, -0.5 / 500, -1 / 500, -1 / 500, -0.5 / 500, 0, 0], atol=1e-15)
    np.testing.assert_allclose(cant, [0, 0, 0.06, 0.12, 0.12, 0.06, 0, 0], atol=1e-15)
    samples, start, step = track.sampled(step=0.5)
    assert start == -10.0 and step == 0.5
    roll = samples[np.searchsorted(np.arange(samples.shape[0]) * step + start, 260.0), 1]
    assert roll == pytest.approx(math.asin(0.12 / 1.5))  # positive: lifts the left rail (Rx sense)
    assert track.length == pytest.approx(420.0)


def test_track_point_differentiates_the_sampled_columns_over_one_sample():
    # Samples h apart of curvature k0 + k1 s, roll c s^2 and alignment a s: the linear
    # interpolant's error is h-periodic, so it cancels in the central differences over one
    # sample, which give the exact k1, 2 c s, a and 2 c between the samples as at them.
    # Beyond the ends the values are held: no slope.
    h, start = 0.5, -10.0
    s_nodes = start + h * np.arange(200)
    k0, k1, c, a = 1e-3, 2e-6, 3e-5, 4e-4
    track = np.column_stack([k0 + k1 * s_nodes, c * s_nodes**2, a * s_nodes])
    for s in (0.0, 13.37, 41.2):
        point = track_point(track, start, h, s)
        assert point.curvature == pytest.approx(k0 + k1 * s, rel=1e-12)
        assert point.alignment == pytest.approx(a * s, rel=1e-12)
        assert point.curvature_slope == pytest.approx(k1, rel=1e-9)
        assert point.roll_slope == pytest.approx(2 * c * s, rel=1e-9, abs=1e-15)
        assert point.alignment_slope == pytest.approx(a, rel=1e-9)
        assert point.roll_second_derivative == pytest.approx(2 * c, rel=1e-7)
    beyond = track_point(track, start, h, s_nodes[-1] + 5.0)
    assert beyond.roll == track[-1, 1] and beyond.roll_slope == 0.0 and beyond.roll_second_derivative == 0.0


def test_bad_track_sections_are_refused_with_the_field_named():
    with pytest.raises(ValueError, match="radius"):
        dynamics.Curve(radius=0.0, length=10.0)
    with pytest.raises(ValueError, match="cant"):
        dynamics.Curve(radius=300.0, length=10.0, cant=-0.1)
    with pytest.raises(ValueError, match="length"):
        dynamics.Straight(-5.0)


def test_measured_irregularities_are_read_and_added(tmp_path):
    path = tmp_path / "measured.csv"
    distance = np.arange(0.0, 200.0, 0.5)
    alignment = 2e-3 * np.sin(2 * np.pi * distance / 40.0)
    cross_level = 1e-3 * np.cos(2 * np.pi * distance / 25.0)
    np.savetxt(path, np.column_stack([distance, alignment, cross_level]), delimiter=",",
               header="distance,alignment,cross_level", comments="")  # fmt: skip
    irregularities = dynamics.Irregularities.from_csv(path)
    samples, start, step = dynamics.Track([dynamics.Straight(200.0)], irregularities=irregularities).sampled(step=0.5)
    s = start + step * np.arange(samples.shape[0])
    inside = (s >= 0) & (s < 199.5)
    np.testing.assert_allclose(samples[inside, 2], np.interp(s[inside], distance, alignment), atol=1e-15)
    np.testing.assert_allclose(np.sin(samples[inside, 1]) * 1.5, np.interp(s[inside], distance, cross_level),
                               atol=1e-15)  # fmt: skip
    bad = tmp_path / "bad.csv"
    bad.write_text("s,y\n0,0\n1,0\n")
    with pytest.raises(ValueError, match="distance,alignment,cross_level"):
        dynamics.Irregularities.from_csv(bad)


def test_sliding_mean_over_2_m():
    # Constant 1 before 10 m, 3 after: the 2 m mean ramps linearly from 1 to 3 over 10 to 12 m.
    distance = np.arange(0.0, 20.0, 0.01)
    mean = _sliding_mean(np.where(distance < 10.0, 1.0, 3.0), distance, 2.0)
    np.testing.assert_allclose(mean[distance < 10.0], 1.0)
    at = np.searchsorted(distance, 11.0)
    assert mean[at] == pytest.approx(2.0, abs=0.02)
    np.testing.assert_allclose(mean[distance > 12.01], 3.0)


def test_a_wheelset_follows_a_lateral_alignment_shift(tmp_path):
    # Both rails shifted 2 mm to the left over a smooth 40 m ramp. The wheelset's frame follows
    # the design centreline, so its primary springs pull it back while the contact pulls it to
    # the rails: it must settle to the left of the centreline and not beyond the rails' shift.
    import contact_tables as ct

    distance = np.arange(0.0, 400.0, 0.5)
    alignment = 2e-3 * np.clip((distance - 20.0) / 40.0, 0.0, 1.0)
    irregularities = dynamics.Irregularities(distance, alignment, np.zeros_like(distance))
    track = dynamics.Track([dynamics.Straight(400.0)], irregularities=irregularities)
    table = dynamics.ContactTable.from_dataset(
        ct.build_table(
            ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40),
            psi=np.array([-5e-3, 0.0, 5e-3]),
            progress=False,
        )  # fmt: skip
    )
    result = dynamics.simulate(dynamics.presets.wheelset("manchester-1", table), track, speed=20.0, duration=15.0)
    y = float(result["lateral_displacement"][-1, 0])
    assert 0.0 < y <= 2e-3 + 1e-6


def test_irregularities_from_a_psd_have_its_mean_square_and_are_seeded():
    from scipy.integrate import quad

    psd = dynamics.rational_psd(2e-7, 0.82, 0.02)  # the rational form with illustrative constants
    band = (2 * np.pi / 150.0, 2 * np.pi / 3.0)
    expected = quad(psd, *band)[0]  # one-sided: the mean square is the integral over the band
    generated = dynamics.Irregularities.from_psd(5000.0, psd, psd, seed=7)
    # Periodic over the record, so by Parseval the mean square is exactly the sum over the
    # frequency bins Omega_k = k dOmega inside the band ...
    length = generated.distance.size * 0.25
    spacing = 2 * np.pi / length
    omega = spacing * np.arange(1, generated.distance.size // 2)
    bins = omega[(omega >= band[0]) & (omega <= band[1])]
    for signal in (generated.alignment, generated.cross_level):
        assert np.mean(signal**2) == pytest.approx(psd(bins).sum() * spacing, rel=1e-9)
    # ... which is the integral up to the partial bin at each band edge, at most S(Omega) dOmega there.
    edge = (psd(band[0]) + psd(band[1])) * spacing
    assert abs(psd(bins).sum() * spacing - expected) < edge
    again = dynamics.Irregularities.from_psd(5000.0, psd, psd, seed=7)
    np.testing.assert_array_equal(again.alignment, generated.alignment)
    other = dynamics.Irregularities.from_psd(5000.0, psd, seed=8)
    assert not np.allclose(other.alignment, generated.alignment)
    assert not other.cross_level.any()


def test_ore_b176_high_level_alignment_matches_the_gensys_table():
    # GENSYS track manual, program TRC_IPSD, "ORE B176 high level" PSD_LAT
    # (http://www.gensys.se/doc_html/trc_ipsd.html): m2/(1/m) against wavenumber f [1/m].
    gensys = {0.02: 2.3194e-4, 0.1: 6.1608e-6, 0.2: 7.3333e-7, 100.0: 1.6790e-17}
    psd = dynamics.erri_b176_alignment_psd("high")
    for wavenumber, value in gensys.items():
        # S_f df = S_Omega dOmega with Omega = 2 pi f; the table's 5 digits round at 1e-4.
        assert 2 * np.pi * psd(2 * np.pi * wavenumber) == pytest.approx(value, rel=1e-4)
    with pytest.raises(ValueError, match="'low' is not bundled.*rational_psd"):
        dynamics.erri_b176_alignment_psd("low")
