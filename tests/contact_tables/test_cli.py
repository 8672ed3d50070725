"""``wheelrail build | inspect | jumps | conicity`` through the one entry point."""

from __future__ import annotations

import os

import numpy as np
import pytest
import xarray as xr

import contact_tables as ct
import profiles_db
from dynamics.cli import main


@pytest.fixture(scope="module")
def table_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("tables") / "s1002.nc"
    code = main(["build", "--wheel", "S1002", "--rail", "60E1", "--inclination", "1/40", "--y", "-8:8:0.5",
                 "--psi", "-10:10:10", "--no-progress", "-o", str(path)])  # fmt: skip
    assert code == 0
    return path


def test_build_writes_a_valid_table(table_path):
    table = ct.open_table(table_path)
    assert table["y"].size == 33 and table["psi"].size == 3
    assert "wheelrail build" in table.attrs["history"]


def test_inspect_summarises(table_path, capsys):
    assert main(["inspect", str(table_path)]) == 0
    out = capsys.readouterr().out
    for text in ("grid        y -8.00 .. 8.00 mm (33)", "S1002  sha256", "conicity    2 mm:", "jumps at psi = 0:",
                 "flangeway   5.00 mm"):  # fmt: skip
        assert text in out


def test_inspect_says_where_the_conicity_includes_flange_contact(table_path, tmp_path, capsys):
    # The wear-simulation pair (../shared/profiles) has a flangeway clearance of 1.13 mm: its
    # conicity at 2 to 4 mm comes from flange contact. S1002 / 60E1 flanges beyond 6 mm.
    path = tmp_path / "wear288.nc"
    assert main(["build", "--wheel", "wear-simulation-wheel-288", "--rail", "wear-simulation-rail-288",
                 "--inclination", "0", "--psi", "0:0:1", "--no-progress", "-o", str(path)]) == 0  # fmt: skip
    assert main(["inspect", str(path)]) == 0
    assert "at 2, 3, 4 mm: flange contact within the amplitude" in capsys.readouterr().out
    assert main(["inspect", str(table_path)]) == 0
    assert "flange contact within" not in capsys.readouterr().out


def test_inspect_plots_the_table_at_a_yaw_angle(table_path, tmp_path, capsys):
    assert main(["inspect", str(table_path), "--plot", str(tmp_path / "table.png"), "--psi", "10"]) == 0
    assert (tmp_path / "table.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "table.png").stat().st_size > 30_000
    assert main(["inspect", str(table_path), "--plot", str(tmp_path / "other.png"), "--psi", "3"]) == 2
    assert "--psi 3: " in capsys.readouterr().err and not (tmp_path / "other.png").exists()
    assert main(["inspect", str(table_path), "--psi", "10"]) == 2  # a yaw angle without a plot
    assert "give --plot PNG too" in capsys.readouterr().err


def test_jumps_lists_both_sides(table_path, capsys):
    assert main(["jumps", str(table_path), "--psi", "0"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 6 and sum(line.startswith("left") for line in lines) == 3


def test_conicity_from_a_table_and_from_profiles(table_path, capsys):
    table = ct.open_table(table_path)
    assert main(["conicity", str(table_path), "--amplitude", "3"]) == 0
    assert f"tan(gamma_e) = {ct.equivalent_conicity(table, 0.003):.4f}" in capsys.readouterr().out
    # From the profiles: a psi = 0 scan on the default y grid (0.1 mm steps).
    assert main(["conicity", "--wheel", "S1002", "--rail", "60E1", "--amplitude", "3"]) == 0
    column = ct.build_table(ct.Assembly(wheel="S1002", rail="60E1"), psi=[0.0], progress=False)
    assert f"tan(gamma_e) = {ct.equivalent_conicity(column, 0.003):.4f}" in capsys.readouterr().out


def test_spec_file(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text(
        '[assembly]\nwheel = "cone:tan_gamma=0.05"\nrail = "60E1"\ninclination = 0.0\n'
        "[grid]\ny = {min = -0.002, max = 0.002, step = 0.001}\npsi = [0.0]\n[scan]\ncandidates = 2\n"
    )
    out = tmp_path / "cone.nc"
    assert main(["build", "--spec", str(spec), "--no-progress", "-o", str(out)]) == 0
    table = ct.open_table(out)
    assert table["candidate"].size == 2 and table["y"].size == 5


@pytest.mark.parametrize(
    ("argv", "message"),
    [(["build", "--wheel", "S1002", "--rail", "S1002", "-o", "x.nc"], "is a wheel profile, expected a rail"),
     (["build", "--wheel", "S1002", "--rail", "60E1", "--y", "1:2", "-o", "x.nc"], "expected MIN:MAX:STEP"),
     (["inspect", "missing.nc"], "no such contact table")],
)  # fmt: skip
def test_errors_are_one_line_messages(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.nc").exists()


_HUGE = ["--y", "-12:12:0.0001", "--psi", "-30:30:0.01"]  # 240001 x 6001 poses: hours of work if it started


@pytest.mark.parametrize(
    ("output", "message"),
    [("missing/t.nc", "--output missing/t.nc: the folder missing does not exist; create it first"),
     (".", "--output . is a folder; give a file name in it")],
)  # fmt: skip
def test_build_checks_its_output_before_any_work(output, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["build", "--wheel", "S1002", "--rail", "60E1", *_HUGE, "--no-progress", "-o", output]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_build_refuses_a_read_only_folder_before_any_work(capsys, tmp_path):
    folder = tmp_path / "read-only"
    folder.mkdir(mode=0o500)
    assert main(["build", "--wheel", "S1002", "--rail", "60E1", *_HUGE, "-o", str(folder / "t.nc")]) == 2
    assert f"cannot write in {folder} (Permission denied)" in capsys.readouterr().err


def test_a_grid_the_memory_cannot_hold_is_refused_before_the_scan(capsys, tmp_path, monkeypatch):
    # 240001 x 6001 poses x 3 slots x 1500 B = 6.5 TB against the 16 GiB said to be available
    monkeypatch.setattr("profiles_db.io._memory.available_memory", lambda: 16 * 2**30)
    assert main(["build", "--wheel", "S1002", "--rail", "60E1", *_HUGE, "-o", str(tmp_path / "t.nc")]) == 2
    err = capsys.readouterr().err
    needed = 240001 * 6001 * 3 * ct.build.PEAK_BYTES_PER_SLOT / 2**30  # the build's measured peak per slot
    assert f"a table of 240001 x 6001 poses needs about {needed:.1f} GiB of memory and 16.0 GiB is available" in err
    assert "use a coarser or narrower grid" in err and not list(tmp_path.iterdir())


def test_grids_and_inclinations_out_of_any_wheelset_s_reach_are_refused(capsys, tmp_path):
    assembly = ct.Assembly(wheel="S1002", rail="60E1")
    with pytest.raises(ct.GridError, match=r"y grid reaches 12 m, beyond any wheelset's 0.1 m: the grid is in m \(SI"):
        ct.build_table(assembly, y=np.linspace(-12.0, 12.0, 49), psi=[0.0], progress=False)  # millimetres
    with pytest.raises(ct.GridError, match=r"psi grid reaches 0.5 rad, beyond any wheelset's 0.2 rad"):
        ct.build_table(assembly, psi=np.linspace(-0.5, 0.5, 11), progress=False)  # --psi -500:500:100 (mrad)
    # 1/4 for 1/40: reference/rail-profiles.md lists the inclinations in use, 1:20 and 1:40
    assert main(["build", "--wheel", "S1002", "--rail", "60E1", "--inclination", "1/4", "-o",
                 str(tmp_path / "t.nc")]) == 2  # fmt: skip
    assert "inclination=0.25 (1:4) is steeper than any rail's inclination" in capsys.readouterr().err
    with pytest.raises(ValueError, match=r"inclination=0.25 \(1:4\) is steeper"):
        profiles_db.load("60E1", inclination=0.25)


def test_build_prints_the_table_s_warnings(capsys, tmp_path):
    # The measured wheel of car 7216 (../shared/profiles) has more gap minima than one slot
    # holds: the build says so, as inspect does.
    path = tmp_path / "one.nc"
    assert main(["build", "--wheel", "measured-wheel-car7216", "--rail", "60E1", "--inclination", "1/40",
                 "--psi", "0:0:1", "--candidates", "1", "--no-progress", "-o", str(path)]) == 0  # fmt: skip
    built = capsys.readouterr().out
    assert "warning     overflow: " in built
    assert main(["inspect", str(path)]) == 0
    inspected = capsys.readouterr().out
    assert [line for line in built.splitlines() if line.startswith("warning")] == [
        line for line in inspected.splitlines() if line.startswith("warning")
    ]


def test_inspect_fails_on_a_table_with_holes(table_path, capsys, tmp_path):
    table = ct.open_table(table_path)
    table["rolling_radius"][5, 1] = np.nan  # a touching contact without its radius
    table.attrs["history"] += "; a hole punched by the test"
    path = tmp_path / "holed.nc"
    table.to_netcdf(path)
    assert main(["inspect", str(path)]) == 1
    assert "warning     holes: " in capsys.readouterr().out


def test_a_netcdf_that_is_not_a_table_is_named_as_such(capsys, tmp_path):
    path = tmp_path / "data.nc"
    xr.Dataset({"x": ("t", np.arange(3.0))}).to_netcdf(path)
    assert main(["inspect", str(path)]) == 2
    assert f"{path}: not a contact table (no schema_version attribute); build one with" in capsys.readouterr().err
    assert main(["inspect", str(tmp_path)]) == 2
    assert f"{tmp_path}: a folder, not a contact table file" in capsys.readouterr().err
