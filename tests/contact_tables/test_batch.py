"""Batches of tables on dask.distributed: the serial result, resumption, fault isolation.

The reference is the serial build (``contact_tables.build_table`` in this process): a
batch must write the same table bit for bit. The measured wheels are the real files of
../shared/profiles (bundled copies otherwise), on three standard rails.
"""

from __future__ import annotations

import os
import threading
import time

import numpy as np
import pytest
import xarray as xr

import contact_tables as ct
import profiles_db
from contact_tables.batch import build_many, read_pairs
from contact_tables.errors import AssemblyError
from dynamics.cli import main

GRID = {"y": np.round(np.arange(-16, 17) * 5e-4, 12), "psi": np.array([0.0])}
SPEC = ct.ScanSpec(geometry_wavelength=2e-3)  # measured profiles: a 2 mm noise filter
MEASURED_WHEELS = ("Car7216_0001r.whl", "Car7358_0001r.whl", "avg_wheel.whl", "whl_left_iter288.whl",
                   "worn_high_mileage.prw")  # fmt: skip
RAILS = ("60E1", "54E1", "60E2")


@pytest.fixture()
def fleet_csv(tmp_path, profile_dir):
    (tmp_path / "corrupt.whl").write_text("#MINIWHEELPROF\nthis is not a profile\n1.0;2.0\n")
    lines = ["id,wheel,rail"]
    for wheel in MEASURED_WHEELS:
        for rail in RAILS:
            lines.append(f"{wheel.split('.')[0]}_{rail},{profile_dir / wheel},{rail}")
    lines.append("corrupt,corrupt.whl,60E1")
    path = tmp_path / "fleet.csv"
    path.write_text("\n".join(lines) + "\n")
    return path


def _tables_equal(a: xr.Dataset, b: xr.Dataset) -> None:
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def test_a_fleet_batch_builds_every_good_row_reports_the_bad_one_and_resumes(dask_client, fleet_csv, tmp_path):
    rows = read_pairs(fleet_csv)
    out = tmp_path / "out"
    summary = build_many(rows, out, client=dask_client, spec=SPEC, progress=False, **GRID)
    status = dict(zip(summary["id"].values, summary["status"].values, strict=True))
    assert sum(value == "built" for value in status.values()) == len(MEASURED_WHEELS) * len(RAILS)
    assert status["corrupt"] == "failed"
    message = summary["message"].values[list(summary["id"].values).index("corrupt")]
    assert "corrupt.whl" in message and "a profile needs at least 5" in message
    built = {path.name: path.stat().st_mtime_ns for path in out.glob("*.nc") if path.name != "summary.nc"}
    assert len(built) == len(MEASURED_WHEELS) * len(RAILS)
    with xr.open_dataset(out / "summary.nc") as headline:  # the tables' own headline attributes
        for n, path in enumerate(headline["output"].values[:-1]):
            with xr.open_dataset(path) as table:
                for name in ("equivalent_conicity_3mm", "max_contact_angle", "flangeway_clearance"):
                    np.testing.assert_equal(float(headline[name].values[n]), table.attrs[name])
                assert headline["jump_y_left"].values[n] == table.attrs["jump_y_left"]
    assert (out / "summary.csv").read_text().splitlines()[0].startswith("id,status,message,output")
    # a second run skips every finished row and leaves its file alone
    again = build_many(rows, out, client=dask_client, spec=SPEC, progress=False, **GRID)
    status = dict(zip(again["id"].values, again["status"].values, strict=True))
    assert [value for key, value in status.items() if key != "corrupt"] == ["skipped"] * len(built)
    assert {name: (out / name).stat().st_mtime_ns for name in built} == built
    # another grid is another input: the rows are built again
    other = build_many(rows[:1], out, client=dask_client, spec=SPEC, progress=False, y=GRID["y"][::2], psi=GRID["psi"])
    assert other["status"].values[0] == "built"


def test_a_batch_table_is_the_serial_table(dask_client, tmp_path, profile_dir):
    rows = [ct.batch.BatchRow("car7216", {"wheel": str(profile_dir / "Car7216_0001r.whl"), "rail": "60E1"},
                              {"flange_back": 1.358})]  # fmt: skip
    build_many(rows, tmp_path, client=dask_client, spec=SPEC, progress=False, **GRID)

    assembly = ct.Assembly(wheel=profiles_db.resolve(str(profile_dir / "Car7216_0001r.whl")), rail="60E1",
                           flange_back=1.358)  # fmt: skip
    serial = ct.build_table(assembly, spec=SPEC, progress=False, **GRID)
    _tables_equal(ct.open_table(tmp_path / "car7216.nc"), serial)


def test_a_killed_worker_loses_no_finished_table(dask_client, tmp_path):
    rows = [ct.batch.BatchRow(f"en13715_h{h}_e{e}", {"wheel": f"EN13715:h={h},e={e}", "rail": "60E1"})
            for h in (28, 29.5, 31, 32) for e in (32.5, 30.5)]  # fmt: skip
    grid = {"y": np.round(np.arange(-60, 61) * 1e-4, 12), "psi": np.array([-0.005, 0.0, 0.005])}
    outcome = {}
    worker = threading.Thread(target=lambda: outcome.update(
        summary=build_many(rows, tmp_path, client=dask_client, progress=False, **grid)))  # fmt: skip
    worker.start()
    deadline = time.monotonic() + 120
    while not list(tmp_path.glob("en13715_*.nc")) and time.monotonic() < deadline:
        time.sleep(0.05)
    first = {path.name: path.stat().st_mtime_ns for path in tmp_path.glob("en13715_*.nc")}
    assert first, "no table finished in time"
    victim = sorted(dask_client.scheduler_info()["workers"])[0]
    # the worker process dies mid-batch (it cannot answer: errors ignored); its nanny starts another
    dask_client.run(os._exit, 1, workers=[victim], on_error="ignore")
    worker.join(timeout=300)
    assert not worker.is_alive()
    # rows whose results died with the worker are run again: they find their finished table and skip it
    summary = outcome["summary"]
    assert set(summary["status"].values) <= {"built", "skipped"}, summary["message"].values
    for name, mtime in first.items():  # the tables finished before the kill are kept as they were
        assert (tmp_path / name).stat().st_mtime_ns == mtime
    assert len(list(tmp_path.glob("en13715_*.nc"))) == len(rows)


def test_pairs_csv_errors_name_the_line_and_the_column(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("id,wheel,rail,colour\na,S1002,60E1,red\n")
    with pytest.raises(AssemblyError, match="unknown column"):
        read_pairs(bad)
    bad.write_text("id,wheel,rail,flange_back\na,S1002,60E1,wide\n")
    with pytest.raises(AssemblyError, match=r"bad.csv:2: column flange_back = 'wide' is not a number"):
        read_pairs(bad)
    bad.write_text("id,wheel,rail\na,S1002,60E1\na,S1002,54E1\n")
    with pytest.raises(AssemblyError, match="duplicate id 'a'"):
        read_pairs(bad)


def test_pairs_csv_profiles_take_reader_options_beside_the_csv(tmp_path, profile_dir):
    # reference/rail-profiles.md 2.2: the Manchester benchmark's UIC60 file is already inclined 1:40
    (tmp_path / "rails").mkdir()
    (tmp_path / "rails" / "uic60.prr").write_bytes((profile_dir / "MBench_UIC60_v3.prr").read_bytes())
    pairs = tmp_path / "pairs.csv"
    pairs.write_text("id,wheel,rail,inclination\nmbench,S1002,rails/uic60.prr:inclination=1/40,1/40\n")
    (row,) = read_pairs(pairs)
    assert row.overrides == {"inclination": 0.025}
    rail = profiles_db.resolve(row.profiles["rail"])
    assert rail.inclination == 0.025 and rail.metadata["source"] == str(tmp_path / "rails" / "uic60.prr")


def test_batch_command_line(tmp_path, capsys):
    pairs = tmp_path / "pairs.csv"
    pairs.write_text("id,wheel,rail\nnew,S1002,60E1\nmissing,no_such_wheel.whl,60E1\n")
    code = main(["batch", str(pairs), "-o", str(tmp_path / "out"), "--workers", "1", "--y", "-4:4:1", "--psi", "0:0:1",
                 "--no-progress"])  # fmt: skip
    captured = capsys.readouterr()
    assert code == 1
    assert "2 rows in" in captured.out and "1 built, 0 skipped, 1 failed" in captured.out
    assert "failed missing:" in captured.err and "no_such_wheel" in captured.err
    assert (tmp_path / "out" / "new.nc").is_file()


def test_fleet_summary_reads_the_headlines_without_the_tables(dask_client, tmp_path, capsys):
    rows = [ct.batch.BatchRow(f"en13715_h{h}", {"wheel": f"EN13715:h={h},e=32.5", "rail": "60E1"}) for h in
            (28, 30, 32)]  # fmt: skip
    build_many(rows, tmp_path, client=dask_client, progress=False, **GRID)
    (tmp_path / "not_a_table.nc").write_text("not NetCDF")
    summary = ct.fleet.fleet_summary(tmp_path)
    assert summary.sizes["table"] == 3  # summary.nc and the broken file are not tables
    assert "not_a_table.nc" in summary.attrs["skipped"]
    for n, path in enumerate(summary["path"].values):
        table = ct.open_table(path)
        assert float(summary["equivalent_conicity_3mm"].values[n]) == table.attrs["equivalent_conicity_3mm"]
        jumps = table["jump_y"].sel(psi=0.0, side="left").values
        assert summary["jumps_left"].values[n] == np.isfinite(jumps).sum()
        ahead = jumps[jumps > 0]  # towards the left flange
        expected = ahead.min() if ahead.size else np.nan
        np.testing.assert_allclose(summary["first_jump_left"].values[n], expected, atol=1e-9)
    lazy = ct.fleet.open_fleet_table(summary, 0)
    assert lazy["gap"].chunks is not None  # dask-backed: read when computed
    lazy.close()
    plot = tmp_path / "hist.png"
    assert main(["fleet-summary", str(tmp_path), "--plot", str(plot), "--limit", "0.1", "-o",
                 str(tmp_path / "fleet.nc")]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "3 tables in" in out and "equivalent_conicity_3mm" in out and plot.is_file()
    assert main(["fleet-summary", str(tmp_path / "nothing_here")]) == 2
