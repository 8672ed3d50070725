"""``wheelrail build | inspect | jumps | conicity`` through the one entry point."""

from __future__ import annotations

import pytest

import contact_tables as ct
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
