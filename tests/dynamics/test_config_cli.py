"""``wheelrail simulate`` / ``critical-speed``: TOML configs, cached tables, outputs, clear errors."""

from __future__ import annotations

import os
import re
import signal
import sys
import textwrap
import threading

import numpy as np
import pytest
import xarray as xr

import contact_tables
from dynamics.cli import _stdout_reader_gone, main
from dynamics.config import load_config, simulate_options
from dynamics.errors import ConfigError

CONFIG = """
[vehicle]
model = "bogie"
preset = "manchester-1"

[contact]
creep = "polach"
friction = 0.3

[contact.assembly]
wheel = "S1002"
rail = "60E1"
inclination = 0.025

[contact.grid]
y = {min = -0.012, max = 0.012, step = 0.0002}
psi = {min = -0.005, max = 0.005, step = 0.0025}

[[track]]
type = "straight"
length = 30.0

[[track]]
type = "curve"
radius = 2000.0
length = 50.0
transition = 10.0

[run]
speed = 30.0
duration = 2.0
initial_lateral_displacement = 0.002

[critical_speed]
start_speed = 60.0
end_speed = 50.0
deceleration = 2.0
settle_time = 1.0
"""


@pytest.fixture()
def config(tmp_path, monkeypatch):
    monkeypatch.setenv("WHEELRAIL_CACHE", str(tmp_path / "cache"))
    path = tmp_path / "run.toml"
    path.write_text(CONFIG)
    return path


def test_simulate_writes_a_result_and_a_plot(config, tmp_path, capsys):
    assert main(["simulate", str(config), "-o", str(tmp_path / "run.nc"), "--plot", str(tmp_path / "run.png"),
                 "--no-progress"]) == 0  # fmt: skip
    result = xr.open_dataset(tmp_path / "run.nc")
    assert result.attrs["event"] == "none" and result.attrs["creep_law"] == "polach"
    assert result["lateral_displacement"].sizes == {"time": 201, "wheelset": 2}
    assert (tmp_path / "run.png").stat().st_size > 10_000
    assert "wheelset 1: max |y|" in capsys.readouterr().out
    assert len(list((tmp_path / "cache").glob("*.nc"))) == 1  # the table was built once and cached
    load_config(config)  # a second load reuses it
    assert len(list((tmp_path / "cache").glob("*.nc"))) == 1


def test_a_table_cached_by_other_building_code_is_built_again(config, tmp_path, monkeypatch):
    load_config(config, progress=False)
    monkeypatch.setattr(contact_tables, "builder_fingerprint", lambda: "code changed")
    load_config(config, progress=False)
    assert len(list((tmp_path / "cache").glob("*.nc"))) == 2


def test_critical_speed_command(config, tmp_path, capsys):
    assert main(["critical-speed", str(config), "-o", str(tmp_path / "cs.nc"), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "nonlinear critical speed" in out
    assert set(xr.open_dataset(tmp_path / "cs.nc")["ramp"].values) == {2.0, 0.5}


def test_critical_speed_command_says_what_to_change_when_a_ramp_finds_none(config, capsys):
    # From 45 to 40 m/s, below this bogie's nonlinear critical speed (51.20 m/s on a 0.2 mm table:
    # docs/simulation.md, "Table spacing and small motions").
    ramp_below = CONFIG.replace("start_speed = 60.0", "start_speed = 45.0").replace(
        "end_speed = 50.0", "end_speed = 40.0"
    )
    config.write_text(ramp_below)
    assert main(["critical-speed", str(config), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert out.count("none found") == 2 and "raise start_speed in [critical_speed]" in out
    assert "nan" not in out


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (('model = "bogie"', 'model = "tram"'), "[vehicle] model = 'tram'; accepted: articulated, bogie, wheelset"),
        (
            ('creep = "polach"', 'creep = "coulomb"'),
            "[contact] creep = 'coulomb'; accepted: kalker_linear",
        ),
        (("speed = 30.0", "sped = 30.0"), "[run]: unknown key(s) sped; accepted: duration"),
        (('type = "straight"', 'type = "spiral"'), "section 1: type = 'spiral'; accepted: straight, curve"),
        (('preset = "manchester-1"', 'preset = "ice3"'), "preset = 'ice3'; accepted: cooperrider, manchester-1"),
    ],
)
def test_a_malformed_config_names_the_key_and_the_accepted_values(config, tmp_path, capsys, change, message):
    config.write_text(CONFIG.replace(*change))
    with pytest.raises(ConfigError) as error:
        load_config(config, progress=False)
    assert message in str(error.value)
    assert main(["simulate", str(config), "-o", str(tmp_path / "x.nc"), "--no-progress"]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.nc").exists()


def test_a_profile_file_in_the_config_takes_reader_options(config, profile_dir):
    # reference/rail-profiles.md 2.2: the Manchester benchmark's UIC60 file is already inclined 1:40
    (config.parent / "uic60.prr").write_bytes((profile_dir / "MBench_UIC60_v3.prr").read_bytes())
    text = CONFIG.replace(
        'rail = "60E1"\ninclination = 0.025', 'rail = "uic60.prr:inclination=1/40"\ninclination = "as-given"'
    )
    config.write_text(text)
    table = load_config(config, progress=False).vehicle.table
    assert "uic60" in table.attrs["rail_profile_left"]


def test_a_missing_table_file_is_named(tmp_path):
    path = tmp_path / "run.toml"
    path.write_text(
        textwrap.dedent("""
        [contact]
        table = "nowhere.nc"
    """)
    )
    with pytest.raises(ConfigError, match="table = 'nowhere.nc': no such file"):
        load_config(path)


def test_config_generates_irregularities_from_a_spectrum(config):
    text = (
        CONFIG
        + """
[irregularities]
seed = 3
alignment_psd = {amplitude = 2e-7, omega_c = 0.82, omega_r = 0.02}
"""
    )
    config.write_text(text)
    first = load_config(config, progress=False).track
    assert first.irregularities is not None and first.irregularities.alignment.std() > 0
    assert not first.irregularities.cross_level.any()
    np.testing.assert_array_equal(load_config(config, progress=False).track.irregularities.alignment,
                                  first.irregularities.alignment)  # fmt: skip


def test_config_names_the_standard_alignment_spectrum(config):
    config.write_text(CONFIG + '\n[irregularities]\nseed = 3\nalignment_psd = "ore-b176-high"\n')
    named = load_config(config, progress=False).track.irregularities
    # The same track as the ORE B176 high level's constants given by hand
    # (dynamics.simulation.track.ERRI_B176_ALIGNMENT).
    config.write_text(CONFIG + "\n[irregularities]\nseed = 3\n"
                      "alignment_psd = {amplitude = 6.125e-7, omega_c = 0.8246, omega_r = 0.0206}\n")  # fmt: skip
    np.testing.assert_array_equal(named.alignment, load_config(config, progress=False).track.irregularities.alignment)
    for line, message in [
        ('alignment_psd = "ore-b176-low"', "alignment_psd = 'ore-b176-low': give {amplitude, omega_c, omega_r} "
                                           "or one of ore-b176-high"),
        ('alignment_psd = 2e-7', "alignment_psd = 2e-07: give"),
        ('alignment_psd = "ore-b176-high"\ncross_level_psd = "ore-b176-high"',
         "cross_level_psd = 'ore-b176-high': give {amplitude, omega_c, omega_r}"),  # named: alignment only
    ]:  # fmt: skip
        config.write_text(CONFIG + f"\n[irregularities]\n{line}\n")
        with pytest.raises(ConfigError, match=re.escape(message)):
            load_config(config, progress=False)


def test_the_irregular_track_example_loads_the_standard_spectrum(tmp_path, monkeypatch):
    # examples/bogie_irregular.toml: its track is the ORE B176 high level's realisation for its
    # seed over the track's length (plus the 50 m run-out the loader adds), as built by hand.
    from pathlib import Path

    import dynamics

    monkeypatch.setenv("WHEELRAIL_CACHE", str(tmp_path / "cache"))
    example = Path(__file__).resolve().parents[2] / "examples" / "bogie_irregular.toml"
    irregularities = load_config(example, progress=False).track.irregularities
    by_hand = dynamics.Irregularities.from_psd(850.0, dynamics.erri_b176_alignment_psd("high"), seed=1)
    np.testing.assert_array_equal(irregularities.alignment, by_hand.alignment)


@pytest.mark.parametrize(
    ("lines", "message"),
    [
        ('integrator = "euler"', "[run] integrator = 'euler'; accepted: auto, rk4, rk23, rosenbrock"),
        ('integrator = "rk23"\ntime_step = 0.001', "[run]: time_step is the rk4 step; integrator = 'rk23'"),
        ('integrator = "rosenbrock"\ntime_step = 0.001', "[run]: time_step is the rk4 step; integrator = 'rosenbrock'"),
        ("stop_at_nadal = true", '[run] stop_at_nadal is now stop_on = ["flange_climb"]'),
        ('stop_on = ["derailment"]', "[run] stop_on = ['derailment']: give a list of wheel_unloading, flange_climb"),
        ("unloading_time = -1.0", "unloading_time must be >= 0 s, got -1.0"),
    ],
)
def test_the_integrator_and_events_options_are_checked(config, tmp_path, capsys, lines, message):
    config.write_text(CONFIG.replace("[run]\n", f"[run]\n{lines}\n"))
    assert main(["simulate", str(config), "-o", str(tmp_path / "x.nc"), "--no-progress"]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.nc").exists()


def test_the_integrator_and_tolerance_reach_the_run(config):
    config.write_text(CONFIG.replace("[run]\n", '[run]\nintegrator = "rk23"\ntolerance = 1e-6\n'))
    options = simulate_options(load_config(config, progress=False))
    assert options["integrator"] == "rk23" and options["tolerance"] == 1e-6


def test_simulate_prints_every_event_and_stops_where_the_config_says(config, tmp_path, capsys):
    # The 2000 m curve at 150 m/s without cant: 11 m/s2 uncompensated, twice what unloads the
    # inner wheels (a h / (g b) = 1 at about 5 m/s2 for h = 1.44 m, b = 0.75 m).
    fast = CONFIG.replace("speed = 30.0", "speed = 150.0").replace("length = 30.0", "length = 3.0")
    config.write_text(fast.replace("[run]\n", '[run]\nstop_on = ["wheel_unloading"]\nunloading_time = 0.02\n'))
    assert main(["simulate", str(config), "-o", str(tmp_path / "run.nc"), "--no-progress"]) == 0
    out = capsys.readouterr().out
    result = xr.open_dataset(tmp_path / "run.nc")
    assert result.attrs["event"] == "wheel_unloading" and result.sizes["events"] >= 1
    end = result.attrs["event_time"]
    assert f"{float(result['time'][-1]):.2f} s simulated, ended by wheel unloading" in out
    assert f"events: {result.sizes['events']}\n" in out
    for i in range(result.sizes["events"]):  # each with its time, wheel, value and limit
        kind, wheelset, side = (str(result[f"events_{n}"].values[i]) for n in ("kind", "wheelset", "side"))
        value, limit, start = (float(result[f"events_{n}"][i]) for n in ("value", "limit", "start"))
        assert kind == "wheel_unloading" and side == "left"  # the inner wheel of a left curve
        assert (f"  wheel unloading: wheelset {wheelset} left at t = {end:.3f} s: Q {value / 1e3:.2f} kN, below "
                f"{limit / 1e3:.2f} kN (10% of static) since t = {start:.3f} s\n") in out  # fmt: skip
        assert end - start == pytest.approx(0.02, abs=0.01 + 1e-9)  # at least 0.02 s, on 0.01 s rows


def test_output_into_a_reader_that_stopped_ends_quietly(monkeypatch, capsys):
    # `wheelrail profiles list | head -1`: the reader closes the pipe; that is no error.
    read, write = os.pipe()
    os.close(read)
    monkeypatch.setattr(sys, "stdout", os.fdopen(write, "w", buffering=1))
    assert main(["profiles", "list"]) == 0
    assert capsys.readouterr().err == ""


def test_only_a_broken_standard_output_counts_as_a_stopped_reader(monkeypatch):
    # A broken pipe from anything else (a socket, a worker) stays an error: the check looks
    # at standard output itself.
    read, write = os.pipe()
    with os.fdopen(read, "r") as reader, os.fdopen(write, "w") as writer:
        monkeypatch.setattr(sys, "stdout", writer)
        assert not _stdout_reader_gone()
        reader.close()
        assert _stdout_reader_gone()


def test_simulate_checks_its_outputs_before_building_the_table(config, tmp_path, capsys):
    assert main(["simulate", str(config), "-o", str(tmp_path / "missing" / "run.nc"), "--no-progress"]) == 2
    assert f"--output {tmp_path / 'missing' / 'run.nc'}: the folder {tmp_path / 'missing'} does not exist" in (
        capsys.readouterr().err
    )
    assert main(["simulate", str(config), "-o", str(tmp_path / "run.nc"), "--plot", str(tmp_path / "no" / "p.png"),
                 "--no-progress"]) == 2  # fmt: skip
    assert "--plot" in capsys.readouterr().err
    assert not (tmp_path / "cache").exists()  # no table was built, nothing was simulated


@pytest.fixture
def interrupt_after():
    """Send this process SIGINT after a given time, as a terminal's Ctrl-C does.

    SIGINT takes Python's own handler for the test (a ``wheelrail`` process has it; a library
    an earlier test loaded may have set another), and gets back the one it had.
    """
    handler = signal.signal(signal.SIGINT, signal.default_int_handler)
    timers = []

    def start(seconds: float) -> None:
        timers.append(threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT)))
        timers[-1].start()

    yield start
    for timer in timers:
        timer.cancel()
    signal.signal(signal.SIGINT, handler)


def test_ctrl_c_keeps_the_rows_simulated_so_far(config, tmp_path, capsys, interrupt_after):
    # A long fixed-step run interrupted after 1.5 s of wall time: the result up to then is kept
    # and written, the command says so and exits 130 (128 + SIGINT). Its small steps make it
    # take minutes on any machine, and its output rows few.
    rk4 = 'integrator = "rk4"\ntime_step = 2e-5'
    config.write_text(CONFIG.replace("duration = 2.0", f"duration = 0.01\n{rk4}"))
    assert main(["simulate", str(config), "-o", str(tmp_path / "warm.nc"), "--no-progress"]) == 0  # table, kernels
    config.write_text(CONFIG.replace("duration = 2.0", f"duration = 400.0\n{rk4}"))
    interrupt_after(1.5)
    assert main(["simulate", str(config), "-o", str(tmp_path / "run.nc"), "--no-progress"]) == 130
    out = capsys.readouterr().out
    result = xr.open_dataset(tmp_path / "run.nc")
    end = result.attrs["event_time"]
    assert result.attrs["event"] == "interrupted" and 0.0 < end < 400.0
    assert float(result["time"][-1]) == pytest.approx(end, abs=1e-12)
    assert "ended by interrupted" in out and f"interrupted: at t = {end:.3f} s: stopped by Ctrl-C" in out
    # the rows are those of a run that was not interrupted (fixed steps: the same steps)
    config.write_text(CONFIG.replace("duration = 2.0", f"duration = {end}\n{rk4}"))
    assert main(["simulate", str(config), "-o", str(tmp_path / "whole.nc"), "--no-progress"]) == 0
    whole = xr.open_dataset(tmp_path / "whole.nc")
    np.testing.assert_array_equal(result["lateral_displacement"].values, whole["lateral_displacement"].values)
