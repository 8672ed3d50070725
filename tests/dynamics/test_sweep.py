"""Sweeps on dask: the same numbers as the serial analyses, labelled by the grid.

Reference: the serial ``dynamics.least_damping`` and ``dynamics.simulate`` in this process
(deterministic kernels: a worker process computes the same floating-point numbers).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import contact_tables as ct
import dynamics
from dynamics.cli import main


@pytest.fixture(scope="module")
def bogie():
    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    table = dynamics.ContactTable.from_dataset(
        ct.build_table(assembly, psi=np.round(np.arange(-4, 5) * 2.5e-3, 12), progress=False)
    )
    return dynamics.presets.bogie("manchester-1", table)


def test_least_damping_sweep_equals_the_serial_analysis(dask_client, bogie):
    stiffness = [15.0e6, 31.391e6]
    result = dynamics.sweep(bogie, speeds=[60.0, 90.0], parameters={"primary_longitudinal_stiffness": stiffness},
                            client=dask_client, progress=False)  # fmt: skip
    assert result["least_damping"].dims == ("speed", "table", "primary_longitudinal_stiffness")
    for i, speed in enumerate((60.0, 90.0)):
        for k, value in enumerate(stiffness):
            variant = dataclasses.replace(
                bogie, parameters=dataclasses.replace(bogie.parameters, primary_longitudinal_stiffness=value)
            )
            assert result["least_damping"].values[i, 0, k] == dynamics.least_damping(variant, speed)
    # Manchester bogie: stable at 60 m/s, hunting at 90 m/s (linear critical speed 89.0 m/s)
    assert result["least_damping"].sel(primary_longitudinal_stiffness=31.391e6, table="table").values[0] < 0


def test_simulation_sweep_gives_the_run_figures(dask_client, bogie):
    result = dynamics.sweep(bogie, speeds=[30.0], tables={"new": bogie.table}, analysis="simulate", duration=1.0,
                            initial={"lateral_displacement": 2e-3}, client=dask_client, progress=False)  # fmt: skip
    run = dynamics.simulate(bogie, speed=30.0, duration=1.0, initial={"lateral_displacement": 2e-3}, progress=False)
    point = result.sel(speed=30.0, table="new")
    assert float(point["max_lateral_displacement"]) == float(np.abs(run["lateral_displacement"].isel(wheelset=0)).max())
    assert float(point["mean_dissipated_power"]) == float(run["dissipated_power"].sum(("wheelset", "side")).mean())
    assert point["event"].item() == "none" and point["event_detail"].item() == "" and point["events"].item() == ""


def test_bad_sweeps_are_refused(bogie):
    with pytest.raises(ValueError, match="unknown analysis 'hunting'"):
        dynamics.sweep(bogie, speeds=[10.0], analysis="hunting")
    with pytest.raises(ValueError, match=r"unknown vehicle parameter\(s\) \['stiffness'\]"):
        dynamics.sweep(bogie, speeds=[10.0], parameters={"stiffness": [1.0]})
    with pytest.raises(ValueError, match="speeds must be positive"):
        dynamics.sweep(bogie, speeds=[-1.0])


def test_sweep_command_line(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("WHEELRAIL_CACHE", str(tmp_path / "tables"))
    config = tmp_path / "sweep.toml"
    config.write_text(
        '[vehicle]\nmodel = "wheelset"\npreset = "manchester-1"\n\n[contact]\ncreep = "kalker_linear"\n\n'
        '[contact.assembly]\nwheel = "S1002"\nrail = "60E1"\n\n[contact.grid]\n'
        "y = {min = -0.006, max = 0.006, step = 0.0005}\npsi = [-0.005, 0.0, 0.005]\n\n"
        '[sweep]\nanalysis = "least_damping"\nspeeds = [20.0, 40.0]\n'
        "parameters = {primary_lateral_stiffness = [1e6, 3.884e6]}\n"
    )
    out = tmp_path / "sweep.nc"
    assert main(["sweep", str(config), "-o", str(out), "--workers", "1", "--no-progress"]) == 0
    assert "least_damping over" in capsys.readouterr().out
    import xarray as xr

    with xr.open_dataset(out) as result:
        assert result["least_damping"].shape == (2, 1, 2)
    config.write_text(config.read_text().replace("speeds = [20.0, 40.0]\n", ""))
    assert main(["sweep", str(config), "-o", str(out), "--workers", "1"]) == 2
    assert "[sweep] speeds is required" in capsys.readouterr().err


def test_critical_speed_sweep_equals_the_serial_analysis(dask_client, bogie):
    # a short ramp (60 to 45 m/s at 1.5 m/s2, one ramp rate) to keep the test quick
    ramp = {"deceleration": 1.5, "check_ramp": False}
    result = dynamics.sweep(bogie, speeds=[45.0, 60.0], analysis="critical_speed", ramp=ramp, client=dask_client,
                            progress=False)  # fmt: skip
    assert result["nonlinear_critical_speed"].dims == ("table",)
    serial = dynamics.critical_speed(bogie, start_speed=60.0, end_speed=45.0, progress=False, **ramp)
    assert float(result["nonlinear_critical_speed"][0]) == serial.attrs["nonlinear_critical_speed"]
    linear = dynamics.linear_stability(bogie, [45.0, 60.0])
    np.testing.assert_equal(float(result["linear_critical_speed"][0]), linear.attrs["linear_critical_speed"])
