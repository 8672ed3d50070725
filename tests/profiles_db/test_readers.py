"""Every real profile file parses into the right kind and orientation.

Source of the files and of what each one is: ../shared/profiles/README.md (CONTACT
project, Apache-2.0). The orientation checks use facts independent of the reader's own
rules where possible (the same rail in two formats, the rail-axis position, table values of
reference/rail-profiles.md), so that a reader that mirrors wrongly fails.
"""

from __future__ import annotations

import numpy as np
import pytest

from profiles_db import ProfileFormatError, ProfileOrientationError, load, load_file, parameters
from profiles_db.io import read_raw

WHEEL_FILES = [
    "MBench_S1002_v3.prw",
    "worn_high_mileage.prw",
    "Car7216_0001r.whl",
    "Car7358_0001r.whl",
    "avg_wheel.whl",
    "whl_left_iter288.whl",
]
FLANGELESS_WHEEL_FILES = ["circ_r100.prw", "circ_r50.prw", "flat_plane.prw"]
RAIL_FILES = [
    "MBench_UIC60_v3.prr",
    "MBench_UIC60_v3.ban",
    "uic60_true.prr",
    "r300_wide.prr",
    "site_b_hr.prr",
    "avg_HR.BAN",
    "rail_left_iter288.ban",
    "circ_r100.prr",
    "circ_r300.prr",
    "flat_plane.prr",
]
ALREADY_INCLINED = {"MBench_UIC60_v3.prr": 1 / 40, "MBench_UIC60_v3.ban": 1 / 40}


def _load(profile_dir, name):
    return load_file(profile_dir / name, inclination=ALREADY_INCLINED.get(name))


def test_every_shared_file_is_covered(profile_dir):
    profile_files = {p.name for p in profile_dir.iterdir() if p.suffix.lower() in {".prw", ".prr", ".whl", ".ban"}}
    assert profile_files == set(WHEEL_FILES + FLANGELESS_WHEEL_FILES + RAIL_FILES)


@pytest.mark.parametrize("name", WHEEL_FILES)
def test_wheel_files_have_flange_at_negative_s_and_tape_circle_at_origin(profile_dir, name):
    wheel = _load(profile_dir, name)
    assert wheel.kind == "wheel"
    tip = parameters.wheel_parameters(wheel).flange_tip
    # EN 13715: the flange tip of a standard wheel lies 15 mm from the back face (s = -55 mm);
    # worn and heavy-haul flanges stay within 10 mm of it. Mirrored, it would be at +55 mm.
    assert -0.065 < tip < -0.045
    # The back face (innermost point) lies at -70 mm: the flange-back reference of the frame.
    assert -0.0715 < wheel.s.min() < -0.065
    # The profile frame puts the tape circle at z = 0 (docs/conventions.md).
    crossing = np.flatnonzero(np.diff(np.sign(wheel.s)) != 0)[-1]
    z0 = np.interp(0.0, wheel.s[crossing : crossing + 2], wheel.z[crossing : crossing + 2])
    assert abs(z0) < 1e-9
    # Points run from the flange side to the field side.
    assert wheel.s[0] < wheel.s[-1]


@pytest.mark.parametrize("name", FLANGELESS_WHEEL_FILES)
def test_flangeless_wheels_keep_the_file_frame_and_say_so(profile_dir, name):
    wheel = _load(profile_dir, name)
    assert wheel.kind == "wheel"
    assert "no flange found: flange side assumed at negative s as in the file" in wheel.transforms
    # Analytic shapes centred on the file origin: the highest point (crown) is at s = 0.
    assert wheel.z.max() == pytest.approx(0.0, abs=1e-9)


def test_circular_wheel_file_is_the_stated_circle(profile_dir):
    # circ_r100.prw: 'circular wheel, R_wy=100.00'; convex towards the rail, so the radius
    # increase is -(R - sqrt(R^2 - s^2)). Tolerance 0.1 um: the file's own values depart from
    # the exact circle by up to 0.05 um (its generator is not stated); a wrong sign, mirror or
    # unit would be off by millimetres.
    wheel = _load(profile_dir, "circ_r100.prw")
    expected = -(0.1 - np.sqrt(0.1**2 - wheel.s**2))
    np.testing.assert_allclose(wheel.z, expected, rtol=0, atol=1e-7)


@pytest.mark.parametrize("name", RAIL_FILES)
def test_rail_files_have_head_top_highest(profile_dir, name):
    rail = _load(profile_dir, name)
    assert rail.kind == "rail"
    top = int(np.argmax(rail.z))
    # Head top is the highest point, and the profile falls away from it to both ends
    # (flat_plane: flat; the fall is zero there).
    assert rail.z[top] >= rail.z[0] and rail.z[top] >= rail.z[-1]
    assert rail.s[0] < rail.s[-1]


def test_mbench_rail_in_two_formats_reads_to_the_same_points(profile_dir):
    # The README: MBench_UIC60_v3.ban holds the same rail as the .prr, mirrored and in the
    # MiniProf format. Read, both must give the same points; a reader that mirrors wrongly fails.
    prr = _load(profile_dir, "MBench_UIC60_v3.prr")
    ban = _load(profile_dir, "MBench_UIC60_v3.ban")
    np.testing.assert_allclose(ban.points, prr.points, rtol=0, atol=1e-9)
    assert any("mirrored" in step for step in ban.transforms)
    assert not any("mirrored" in step for step in prr.transforms)


def test_mbench_rail_gauge_point_matches_60e1_at_1_in_40(profile_dir):
    # reference/rail-profiles.md 2.2/2.3: the file's origin is the top of the inclined head, and
    # for 60E1 at 1:40 the gauge point 14 mm below the top lies 43.034 mm from the top on the
    # gauge side (mirrored it would be ~28.5 mm on the other side). Tolerance 0.03 mm: the file
    # fits 60E1 at 1:40 with rms 0.015 mm, max 0.024 mm (same section).
    rail = _load(profile_dir, "MBench_UIC60_v3.prr")
    assert parameters.gauge_point(rail) == pytest.approx(-0.043034, abs=0.03e-3)


@pytest.mark.parametrize("name", ["site_b_hr.prr", "rail_left_iter288.ban"])
def test_worn_rails_have_the_worn_gauge_face_at_negative_s(profile_dir, name):
    # Measured high/left rails with gauge-face wear: 14 mm below the top, the gauge flank lies
    # nearer the rail axis (the file origin) than the unworn field flank.
    rail = _load(profile_dir, name)
    assert abs(parameters.flank_position(rail, 0.014, "gauge")) < abs(parameters.flank_position(rail, 0.014, "field"))


def test_one_flank_rail_is_read_with_its_gauge_flank_and_says_so(profile_dir):
    rail = _load(profile_dir, "avg_HR.BAN")
    assert any("taken as gauge side" in step for step in rail.transforms)
    # The lone flank lies on the negative side after reading.
    assert rail.s[np.argmin(rail.z)] < parameters.head_top(rail)[0]


def test_symmetric_rail_records_the_assumed_gauge_side(profile_dir):
    rail = _load(profile_dir, "uic60_true.prr")
    assert "symmetric head: gauge side assumed at negative s as in the file" in rail.transforms


def test_inclined_rail_without_an_amount_is_refused_with_the_option_named(profile_dir):
    with pytest.raises(ProfileOrientationError, match="inclination="):
        load_file(profile_dir / "MBench_UIC60_v3.prr")


def test_headers_are_kept_verbatim(profile_dir):
    raw = read_raw(profile_dir / "whl_left_iter288.whl")
    assert raw.header["ColumnDef"] == "X,Y,A,C"
    assert (raw.header["Sd"], raw.header["Sh"], raw.header["qR"]) == (36.4023, 28.3512, 5.4454)
    old = read_raw(profile_dir / "avg_wheel.whl")
    assert old.header["format_line"].startswith("MINIPROF 101")
    assert (old.header["Sd"], old.header["Sh"], old.header["qR"]) == (32.58, 37.11, 14.71)
    new = read_raw(profile_dir / "Car7216_0001r.whl")
    assert (new.header["format_line"], new.header["program"]) == ("#MINIWHEELPROF", "MINIPROF 2020")
    assert new.header["Sd"] == 32.58
    simpack = load_file(profile_dir / "MBench_S1002_v3.prw")
    assert simpack.metadata["comment"] == "S1002 wheel profile v3 for Manchester Contact Benchmark"
    assert simpack.metadata["header"]["mirror.y"] == 1.0
    assert simpack.metadata["original_units"] == "mm"


def test_mbench_wheel_reader_applies_mirror_and_inversion(profile_dir):
    wheel = _load(profile_dir, "MBench_S1002_v3.prw")
    assert wheel.transforms[:2] == ("mirrored in y (mirror.y = 1)", "point order inverted (inversion = 1)")


def test_registry_names_for_the_bundled_files_load():
    # The registry names bundled copies of the same files (sha256 in data/manifest.toml).
    assert load("MBench-UIC60").inclination == pytest.approx(1 / 40)
    assert load("measured-wheel-car7216").kind == "wheel"
    assert load("worn-heavy-haul-high-rail").kind == "rail"


def test_miniprof_remarks_after_the_numbers_are_kept_apart(tmp_path, profile_dir):
    # whl_left_iter288.whl (ColumnDef=X,Y,A,C: four numbers a row) with '" remark' after the
    # numbers of three rows, the first data row among them (the row after the file's one blank
    # line), as in '-52.77 -27.86 1.5735 -0.036 " zig-zag pattern'.
    original = profile_dir / "whl_left_iter288.whl"
    lines = original.read_text().splitlines()
    first = lines.index("") + 1  # 0-based index of the first data row
    remarks = {first: "zig-zag pattern", first + 100: '"measured twice"', len(lines) - 1: "last point"}
    for index, remark in remarks.items():
        lines[index] += f' " {remark}'
    path = tmp_path / "whl_remarks.whl"
    path.write_text("\n".join(lines) + "\n")
    raw = read_raw(path)
    assert raw.header["data_remarks"] == [
        f"line {first + 1}: zig-zag pattern",
        f"line {first + 101}: measured twice",
        f"line {len(lines)}: last point",
    ]
    x, y = (float(value) for value in lines[first].split()[:2])  # X, Y: the first two of its columns
    assert (raw.lateral[0], raw.vertical[0], raw.line_of(0)) == (x, y, first + 1)
    np.testing.assert_array_equal(load_file(path).points, load_file(original).points)


def test_miniprof_two_column_marked_row_with_a_remark(tmp_path, profile_dir):
    # MBench_UIC60_v3.ban: ColumnDef=X,Y, rows opened with MiniProf's '"' edit mark; one of them
    # also carries a remark. It stays a marked row, and its X, Y are its two numbers.
    original = profile_dir / "MBench_UIC60_v3.ban"
    lines = original.read_text().splitlines()
    index = next(i for i, line in enumerate(lines) if line.startswith('" '))
    lines[index] += ' " zig-zag pattern'
    path = tmp_path / "uic60_remark.ban"
    path.write_text("\n".join(lines) + "\n")
    raw, plain = read_raw(path), read_raw(original)
    assert raw.header["data_remarks"] == [f"line {index + 1}: zig-zag pattern"]
    assert raw.header["note.marked_rows"] == plain.header["note.marked_rows"]
    k = list(raw.lines).index(index + 1)
    assert (raw.lateral[k], raw.vertical[k]) == tuple(float(v) for v in lines[index].lstrip('" ').split()[:2])
    np.testing.assert_array_equal(raw.lateral, plain.lateral)
    np.testing.assert_array_equal(raw.vertical, plain.vertical)


def test_miniprof_text_after_the_numbers_without_a_remark_mark_is_refused(tmp_path, profile_dir):
    lines = (profile_dir / "whl_left_iter288.whl").read_text().splitlines()
    row = lines.index("") + 101  # a data row, 0-based: the hundredth after the first
    lines[row] += " zig-zag"
    path = tmp_path / "unmarked.whl"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ProfileFormatError) as error:
        read_raw(path)
    message = str(error.value)
    assert message.startswith(f"{path}: line {row + 1}: 'zig-zag' is not a number")
    assert message.endswith('fix or remove the line (a remark after the numbers opens with " or %)')


def _cut_simpack(tmp_path, profile_dir, keep_lines, last_line_text=None):
    """MBench_S1002_v3.prw cut after its first ``keep_lines`` lines (the last one replaced)."""
    lines = (profile_dir / "MBench_S1002_v3.prw").read_text().splitlines()[:keep_lines]
    if last_line_text is not None:
        lines[-1] = last_line_text
    path = tmp_path / "cut.prw"
    path.write_text("\n".join(lines) + "\n")
    return path, lines


def test_simpack_file_cut_inside_its_points_is_refused_as_truncated(tmp_path, profile_dir):
    text = (profile_dir / "MBench_S1002_v3.prw").read_text().splitlines()
    begin = next(i for i, line in enumerate(text) if line.strip() == "point.begin") + 1  # its 1-based line
    path, _ = _cut_simpack(tmp_path, profile_dir, begin + 150)
    with pytest.raises(ProfileFormatError) as error:
        load_file(path)
    assert str(error.value) == (
        f"{path}: the file ends (line {begin + 150}) before 'point.end' and 'spline.end': the 'point.begin' "
        f"block of line {begin} is never closed, so the file looks truncated; download or copy it again"
    )


def test_simpack_file_cut_inside_a_row_names_the_row(tmp_path, profile_dir):
    text = (profile_dir / "MBench_S1002_v3.prw").read_text().splitlines()
    row = next(i for i, line in enumerate(text) if line.strip() == "point.begin") + 100  # a point row, 0-based
    path, lines = _cut_simpack(tmp_path, profile_dir, row + 1, last_line_text=text[row].split()[0])
    with pytest.raises(ProfileFormatError, match=rf"its last row \(line {row + 1}\) cut short, so the file looks"):
        load_file(path)


def test_simpack_file_cut_after_point_end_is_refused_as_truncated(tmp_path, profile_dir):
    text = (profile_dir / "MBench_S1002_v3.prw").read_text().splitlines()
    end = next(i for i, line in enumerate(text) if line.strip() == "point.end") + 1
    path, _ = _cut_simpack(tmp_path, profile_dir, end)
    with pytest.raises(ProfileFormatError) as error:
        load_file(path)
    message = str(error.value)
    assert message.startswith(f"{path}: the file ends (line {end}) before 'spline.end': the 'spline.begin' block")
    assert "looks truncated" in message and "\n" not in message
    # The complete file still reads.
    assert load_file(profile_dir / "MBench_S1002_v3.prw").kind == "wheel"
