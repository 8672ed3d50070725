"""Curation refusals, the smoothing filter and kink preservation."""

from __future__ import annotations

import numpy as np
import pytest

from profiles_db import ProfileGeometryError, load, load_file
from profiles_db.curation import (
    check_geometry,
    curvature,
    drop_duplicates,
    find_kinks,
    resample,
    smooth,
    smooth_curve,
)
from profiles_db.profile import Profile


def _write(tmp_path, rows, name="bad.csv", header="# kind: rail\n# units: mm\ns_mm,z_mm\n"):
    path = tmp_path / name
    path.write_text(header + "\n".join(rows) + "\n")
    return path


def _head_rows(n=60):
    s = np.linspace(-35, 35, n)
    z = -(s**2) / 80.0
    return [f"{a:.6f},{b:.6f}" for a, b in zip(s, z, strict=True)]


def test_nan_is_refused_with_its_line(tmp_path):
    rows = _head_rows()
    rows[10] = "nan,1.0"
    with pytest.raises(ProfileGeometryError, match=r"bad.csv: line 14 \(point 10\).*not finite"):
        load_file(_write(tmp_path, rows))


def test_too_few_points_are_refused(tmp_path):
    with pytest.raises(ProfileGeometryError, match="only 3 point"):
        load_file(_write(tmp_path, ["-30,-10", "0,0", "30,-10"]), kind="rail", units="mm")


def test_repeated_points_are_dropped_and_recorded(tmp_path, profile_dir):
    # A real MiniProf wheel with its data rows of file lines 11 and 400 each written three times
    # (the copies land on lines 12, 13 and 403, 404): read as the original, the drop recorded.
    original = profile_dir / "Car7216_0001r.whl"
    lines = original.read_text().splitlines()
    for number in (400, 11):  # the later line first, so the earlier line keeps its number
        lines[number:number] = [lines[number - 1]] * 2
    path = tmp_path / "Car7216_repeats.whl"
    path.write_text("\n".join(lines) + "\n")
    profile = load_file(path)
    np.testing.assert_array_equal(profile.points, load_file(original).points)
    assert "dropped 4 repeated point(s) (within 1 nm of the point before) at file line(s) 12, 13, 403, 404" in (
        profile.transforms
    )


def test_repeated_points_in_a_csv_in_the_profile_frame_are_dropped(tmp_path):
    rows = _head_rows()
    rows.insert(20, rows[20])
    header = "# kind: rail\n# units: mm\n# frame: profiles_db profile frame\ns_mm,z_mm\n"
    profile = load_file(_write(tmp_path, rows, header=header))
    assert len(profile) == 60  # _head_rows() holds 60 distinct points
    # Line 26: the header's 4 lines, then point 21 (0-based 20) repeated.
    assert profile.transforms[-1] == "dropped 1 repeated point(s) (within 1 nm of the point before) at file line(s) 26"


def test_drop_duplicates_compares_with_the_last_point_kept():
    # 0.4 nm after a repeat is still within 1 nm of the point kept; 10 nm is a distinct point.
    s = np.array([0.0, 1e-3, 1e-3, 1e-3 + 0.4e-9, 2e-3, 2e-3 + 10e-9, 3e-3])
    kept_s, kept_z, lines, note = drop_duplicates(s, np.zeros_like(s))
    np.testing.assert_array_equal(kept_s, s[[0, 1, 4, 5, 6]])
    assert lines is None
    assert note == "dropped 2 repeated point(s) (within 1 nm of the point before) at point(s) 2, 3"
    assert drop_duplicates(s[[0, 1, 4, 5, 6]], np.zeros(5))[3] is None


def test_repeats_are_dropped_but_a_backward_step_is_still_refused():
    # test_backward_step_is_refused's curve with a point repeated: the repeat goes, the 7 mm
    # backward run stays and is refused.
    s = np.concatenate([np.linspace(0, 10, 11), np.linspace(9, 3, 7), np.linspace(3.5, 20, 10)]) * 1e-3
    z = np.concatenate([np.zeros(11), np.linspace(-1, -7, 7), np.linspace(-7.5, -20, 10)]) * 1e-3
    s, z = np.insert(s, 5, s[5]), np.insert(z, 5, z[5])
    with pytest.raises(ProfileGeometryError, match="duplicates the point before it"):
        check_geometry(s, z, "backstep")  # the check alone still refuses a repeat
    s, z, _, note = drop_duplicates(s, z)
    assert note is not None and s.size == 28
    with pytest.raises(ProfileGeometryError, match="runs back laterally by 7.00 mm"):
        check_geometry(s, z, "backstep")


def test_zigzag_is_refused():
    s = np.array([0.0, 1.0, 2.0, 3.0, 1.5, 4.0, 5.0, 6.0]) * 1e-3
    z = np.array([0.0, 0.1, 0.2, 0.3, 0.2, 0.4, 0.5, 0.6]) * 1e-3
    with pytest.raises(ProfileGeometryError, match="turns back on itself"):
        check_geometry(s, z, "zigzag")


def test_small_measurement_reversal_is_tolerated(profile_dir):
    # Car7216_0001r.whl line 222 steps back 0.6 mm at the flange top (a real MiniProf file):
    # shorter than MAX_ZIGZAG (1 mm), so it is noise, not a zig-zag.
    assert load_file(profile_dir / "Car7216_0001r.whl").kind == "wheel"


def test_backward_step_is_refused():
    s = np.concatenate([np.linspace(0, 10, 11), np.linspace(9, 3, 7), np.linspace(3.5, 20, 10)]) * 1e-3
    z = np.concatenate([np.zeros(11), np.linspace(-1, -7, 7), np.linspace(-7.5, -20, 10)]) * 1e-3
    with pytest.raises(ProfileGeometryError, match="runs back laterally by 7.00 mm"):
        check_geometry(s, z, "backstep")


def test_loop_is_refused_with_the_crossing_segments():
    # (5, 5) -> (5, -3) crosses (0, 0) -> (10, 0) at (5, 0); every turn is 90 deg.
    s = np.array([0.0, 10.0, 10.0, 5.0, 5.0, 15.0, 20.0]) * 1e-3
    z = np.array([0.0, 0.0, 5.0, 5.0, -3.0, -3.0, 0.0]) * 1e-3
    with pytest.raises(
        ProfileGeometryError, match=r"crosses itself \(segment after point 0 meets segment after point 3\)"
    ):
        check_geometry(s, z, "loop", max_backstep=1.0)


def test_smoothing_filter_halves_a_ripple_of_the_filter_wavelength():
    # The filter's definition (curation._penalty_for_wavelength): gain 1 / (1 + (L_c / L)^4) for a
    # ripple of wavelength L, so 1/2 at the filter wavelength L_c, 1/(1 + 4^-4) for a ripple 4 times
    # longer and 1/(1 + 4^4) for one 4 times shorter (within 1-2 %: the discrete filter departs
    # from the continuous k^4 law by (k h)^2 / 12).
    wavelength = 2e-3
    s = np.arange(-0.04, 0.04 + 1e-12, 0.05e-3)
    for ripple, expected, tolerance in [
        (wavelength, 0.5, 0.02),
        (4 * wavelength, 1 / (1 + 4**-4), 0.01),
        (wavelength / 4, 1 / (1 + 4**4), 0.01),
    ]:
        amplitude = 1e-6
        profile = Profile(name="ripple", kind="rail", s=s, z=amplitude * np.sin(2 * np.pi * s / ripple))
        smoothed = smooth(profile, wavelength, spacing=0.05e-3)
        middle = np.abs(smoothed.s) < 0.02
        gain = np.abs(smoothed.z[middle]).max() / amplitude
        assert gain == pytest.approx(expected, abs=tolerance)


def test_genuine_kink_survives_smoothing():
    # EN 15302 wheel H: the 1:5 line meets the 1:40 cone at s = -10.2297 mm (a 9.9 deg corner,
    # wheel-profiles.md section 4). Smoothing at 2 mm wavelength must keep it within 0.01 mm.
    wheel = load("EN15302-H")
    corner = np.argmin(np.abs(wheel.s + 10.2297e-3))
    assert corner in set(find_kinks(wheel.s, wheel.z).tolist())
    smoothed = smooth(wheel, 2e-3)
    distance = np.hypot(smoothed.s - wheel.s[corner], smoothed.z - wheel.z[corner]).min()
    assert distance < 1e-5


def test_flange_root_survives_smoothing():
    # S1002 flange root (R13 arc, section D, -38.43 to -35 mm): smoothing at 1 mm wavelength
    # moves it by less than 0.01 mm (issue 2: genuine flange-root geometry within 0.01 mm).
    wheel = load("S1002")
    smoothed = smooth(wheel, 1e-3)
    root = (wheel.s > -38.4e-3) & (wheel.s < -35.0e-3)
    height = np.interp(wheel.s[root], smoothed.s, smoothed.z)
    assert np.abs(height - wheel.z[root]).max() < 1e-5


def test_resample_is_uniform_and_stays_on_the_curve():
    # Resampling follows the interpolating spline: the chords come out 0.05 mm long (to the chord
    # versus arc difference, below 1e-3 relative on these radii) and on the crown (R300) the
    # points lie on the original curve to within its own chord sagitta, h^2 / (8 R) = 4 nm.
    rail = load("60E1")
    fine = resample(rail, 0.05e-3)
    chords = np.hypot(np.diff(fine.s), np.diff(fine.z))
    np.testing.assert_allclose(chords, 0.05e-3, rtol=1e-3)
    crown = np.abs(fine.s) < 0.009
    assert np.abs(np.interp(fine.s[crown], rail.s, rail.z) - fine.z[crown]).max() < 5e-9


def test_curvature_of_a_circle():
    # A circular rail head of radius R has curvature 1/R (convex from above: positive). The filter
    # leaves a circle's curvature alone but for the end effects and the (k h)^2 discretisation:
    # measured 1.4e-7 relative away from the ends; asserted to 1e-5.
    rail = load("circular-rail", radius=0.08, half_width=0.03)
    s, _, kappa = curvature(rail, 1e-3)
    middle = np.abs(s) < 0.02
    np.testing.assert_allclose(kappa[middle], 1 / 0.08, rtol=1e-5)


def test_curve_normal_points_up_on_a_crown():
    curve = smooth_curve(load("60E1"), 0.0)
    ns, nz = curve.normal(np.array([curve.length / 2]))
    assert nz[0] > 0.99
