"""Reader/writer round trips and robustness (hypothesis).

Round trips: a profile written as CSV or SIMPACK and read back gives the same points to
1e-9 m (both writers print 13 significant digits in mm). A CSV carries the profile frame
and is read as written; a SIMPACK wheel is read relative to its own tape circle (the
reader sets z = 0 there, see profiles_db/io/frame.py step 6), which moves a wheel
hollowed at the tape circle by its depth. Robustness: random bytes,
truncated real files, swapped columns and mm/m confusion end in a Profile or a
ProfileError whose message names the file, never in another exception.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from profiles_db import ProfileError, ProfileOrientationError, load, load_file, wear
from profiles_db.io import write_profile
from profiles_db.io.frame import TAPE_HEIGHT_TOLERANCE

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@st.composite
def profiles(draw):
    """Realistic profiles: standard wheels and rails, with parameters, inclination and wear."""
    choice = draw(st.sampled_from(["EN13715", "rail", "EN15302", "worn"]))
    if choice == "EN13715":
        return load(
            "EN13715", h=draw(st.floats(28, 32)), e=draw(st.floats(28.5, 32.5)), slope=draw(st.floats(0.067, 0.15))
        )
    if choice == "rail":
        inclination = draw(st.sampled_from([None, 1 / 40, 1 / 20]))
        return load(draw(st.sampled_from(["60E1", "54E1", "60E2"])), inclination=inclination)
    if choice == "EN15302":
        return load(draw(st.sampled_from(["EN15302-A", "EN15302-B", "EN15302-C", "EN15302-H", "EN15302-I"])))
    return wear.hollow_tread(load("S1002"), draw(st.floats(0.1e-3, 3e-3)), width=draw(st.floats(0.01, 0.05)))


@SETTINGS
@given(profile=profiles(), suffix=st.sampled_from([".csv", "simpack"]))
def test_write_then_read_round_trip(tmp_path, profile, suffix):
    if suffix == "simpack":
        suffix = ".prw" if profile.kind == "wheel" else ".prr"
    path = tmp_path / f"roundtrip{suffix}"
    write_profile(profile, path)
    back = load_file(path, name=profile.name, inclination=profile.inclination)
    assert back.kind == profile.kind
    assert back.inclination == profile.inclination
    expected = profile.points
    tape_height = np.interp(0.0, profile.s, profile.z)
    if profile.kind == "wheel" and suffix == ".prw" and abs(tape_height) > TAPE_HEIGHT_TOLERANCE:
        expected[:, 1] -= tape_height
    np.testing.assert_allclose(back.points, expected, rtol=0, atol=1e-9)
    # The mm -> m -> mm trip is exact to the printed digits: a second trip changes nothing.
    write_profile(back, path)
    again = load_file(path, name=profile.name, inclination=profile.inclination)
    np.testing.assert_allclose(again.points, back.points, rtol=0, atol=1e-12)


def _expect_profile_or_profile_error(path, **options):
    try:
        return load_file(path, **options)
    except ProfileError as error:
        assert str(path) in str(error)
        return None


@SETTINGS
@given(data=st.binary(max_size=2000), suffix=st.sampled_from([".csv", ".txt", ".prr", ".prw", ".whl", ".ban", ".dat"]))
def test_random_bytes_never_crash(tmp_path, data, suffix):
    path = tmp_path / f"garbage{suffix}"
    path.write_bytes(data)
    _expect_profile_or_profile_error(path)


@SETTINGS
@given(
    text=st.text(alphabet='0123456789.-+eE ,;\t\n#%!"=:abcXYZ', max_size=1500),
    suffix=st.sampled_from([".csv", ".prr", ".whl", ".ban"]),
)
def test_random_profile_like_text_never_crashes(tmp_path, text, suffix):
    path = tmp_path / f"text{suffix}"
    path.write_text(text)
    _expect_profile_or_profile_error(path)


REAL_FILES = ["MBench_S1002_v3.prw", "site_b_hr.prr", "Car7216_0001r.whl", "avg_HR.BAN", "rail_left_iter288.ban"]


@SETTINGS
@given(name=st.sampled_from(REAL_FILES), fraction=st.floats(0.0, 1.0))
def test_truncated_real_files_never_crash(tmp_path, profile_dir, name, fraction):
    data = (profile_dir / name).read_bytes()
    path = tmp_path / name
    path.write_bytes(data[: int(len(data) * fraction)])
    _expect_profile_or_profile_error(path)


def test_swapped_named_columns_are_read_by_name(tmp_path):
    rail = load("60E1", inclination=1 / 40)
    rows = "\n".join(f"{z * 1e3:.9f},{s * 1e3:.9f}" for s, z in rail.points)
    path = tmp_path / "swapped.csv"
    path.write_text("# kind: rail\nz_mm,s_mm\n" + rows + "\n")
    np.testing.assert_allclose(load_file(path).points, rail.points, rtol=0, atol=1e-11)


@SETTINGS
@given(name=st.sampled_from(["S1002", "60E1", "EN15302-C"]))
def test_swapped_unnamed_columns_never_crash(tmp_path, name):
    profile = load(name)
    path = tmp_path / "swapped.txt"
    path.write_text("\n".join(f"{z * 1e3:.6f} {s * 1e3:.6f}" for s, z in profile.points) + "\n")
    _expect_profile_or_profile_error(path)


@pytest.mark.parametrize("scale,unit", [(1e3, "mm"), (1.0, "m")])
def test_units_are_inferred_from_the_width(tmp_path, scale, unit):
    wheel = load("S1002")
    path = tmp_path / "wheel.txt"
    path.write_text("\n".join(f"{s * scale:.12g} {z * scale:.12g}" for s, z in wheel.points) + "\n")
    back = load_file(path)
    assert back.kind == "wheel"
    assert f"lengths inferred as {unit}" in back.transforms[0]
    np.testing.assert_allclose(back.points, wheel.points, rtol=0, atol=1e-12)


def test_implausible_width_names_the_units_option(tmp_path):
    wheel = load("S1002")
    path = tmp_path / "micrometres.txt"
    path.write_text("\n".join(f"{s * 1e6:.3f} {z * 1e6:.3f}" for s, z in wheel.points) + "\n")
    with pytest.raises(ProfileOrientationError, match=r"pass units=mm or m \(--units mm, or FILE:units=mm where"):
        load_file(path)


def test_simpack_file_declaring_metres_with_millimetre_numbers_is_refused(tmp_path, profile_dir):
    text = (profile_dir / "circ_r100.prr").read_text().replace("units.len.f   = 1000.", "units.len.f   = 1.")
    path = tmp_path / "wrong_units.prr"
    path.write_text(text)
    with pytest.raises(ProfileOrientationError, match="199.8 m wide"):
        load_file(path)
