"""The ``wheelrail profiles`` commands, run through the one entry point."""

from __future__ import annotations

import numpy as np
import pytest

from dynamics.cli import main
from profiles_db import load, load_file


def test_list(capsys):
    assert main(["profiles", "list", "--kind", "rail"]) == 0
    out = capsys.readouterr().out
    assert "60E1" in out and "S1002" not in out


def test_show_prints_wear_parameters(capsys):
    assert main(["profiles", "show", "S1002"]) == 0
    assert "Sh = 28.00 mm, Sd = 32.50 mm, qR = 10.79 mm, flange angle = 70.0 deg" in capsys.readouterr().out


def test_show_rail_with_options(capsys):
    assert main(["profiles", "show", "60E1:inclination=1/40"]) == 0
    out = capsys.readouterr().out
    assert "already inclined, tan = 0.025" in out and "gauge point s = -35.535 mm" in out


def test_check_reports_ok_and_refusals(tmp_path, profile_dir, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("# kind: rail\n1,2\n3,nan\n4,5\n6,7\n8,9\n")
    code = main(["profiles", "check", str(profile_dir / "Car7216_0001r.whl"), str(bad)])
    out = capsys.readouterr().out
    assert code == 1
    assert "OK      " in out and "REFUSED" in out and "line 3 (point 1)" in out
    assert "warning     the file's Sd/Sh/qR differ" in out


def test_check_passes_reader_options(profile_dir, capsys):
    assert main(["profiles", "check", "--inclination", "1/40", str(profile_dir / "MBench_UIC60_v3.prr")]) == 0
    assert main(["profiles", "check", str(profile_dir / "MBench_UIC60_v3.prr") + ":inclination=1/40"]) == 0
    capsys.readouterr()
    assert main(["profiles", "check", str(profile_dir / "MBench_UIC60_v3.prr")]) == 1
    refusal = capsys.readouterr().out
    # the refusal names the option in every form a user can give it
    assert "pass inclination=1/40 or 1/20 (--inclination 1/40, or FILE:inclination=1/40 where a profile" in refusal


def test_reader_options_reach_every_command_that_names_a_profile(profile_dir, tmp_path, capsys):
    # reference/rail-profiles.md 2.2: the Manchester benchmark's UIC60 file is already inclined 1:40
    rail = str(profile_dir / "MBench_UIC60_v3.prr") + ":inclination=1/40"
    assert main(["profiles", "show", rail]) == 0
    assert "already inclined, tan = 0.025" in capsys.readouterr().out
    assert main(["profiles", "plot", "S1002", rail, "-o", str(tmp_path / "p.png")]) == 0
    assert main(["profiles", "plot", "--inclination", "1/40", str(profile_dir / "MBench_UIC60_v3.prr"), "-o",
                 str(tmp_path / "q.png")]) == 0  # fmt: skip
    assert main(["build", "--wheel", "S1002", "--rail", rail, "--inclination", "as-given", "--y", "-2:2:1",
                 "--psi", "0:0:1", "--no-progress", "-o", str(tmp_path / "t.nc")]) == 0  # fmt: skip
    # and a missing path or a folder is said to be one, not an unknown registry name
    assert main(["profiles", "show", str(tmp_path / "missing.prr")]) == 2
    assert f"{tmp_path / 'missing.prr'}: no such file" in capsys.readouterr().err
    assert main(["profiles", "show", str(tmp_path)]) == 2
    assert f"{tmp_path}: a folder, not a profile file" in capsys.readouterr().err


@pytest.mark.parametrize("suffix", [".csv", ".prw"])
def test_convert_round_trips(tmp_path, suffix):
    out = tmp_path / f"s1002{suffix}"
    assert main(["profiles", "convert", "S1002", str(out)]) == 0
    np.testing.assert_allclose(load_file(out).points, load("S1002").points, rtol=0, atol=1e-9)


def test_convert_refuses_a_wrong_simpack_suffix(tmp_path, capsys):
    assert main(["profiles", "convert", "S1002", str(tmp_path / "x.prr")]) == 2
    assert "use .prw" in capsys.readouterr().err


def test_unknown_name_is_a_clear_error(capsys):
    assert main(["profiles", "show", "S1003"]) == 2
    assert "close matches: S1002" in capsys.readouterr().err


def test_plot_writes_a_png(tmp_path):
    out = tmp_path / "plot.png"
    assert main(["profiles", "plot", "S1002", "60E1:inclination=1/40", "-o", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
