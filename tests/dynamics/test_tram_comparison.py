"""The seed paper's bogie comparison on the frozen tram case (examples/tram_comparison.toml).

Fisette et al. (shared/reference, section 3 and figure 11) find that the bogie with rigid
wheelsets runs centred on straight track but dissipates clearly more contact power in the
curves, while the independent-wheel bogies rely on the flanges to be guided and dissipate
less in curves; the articulated one deforms in curves (less angle of attack, less wear) but
is unstable on straight track, where its flanges guide it. The paper gives no numbers for
these, so the assertions are its qualitative findings on the numbers this case produces; the
case (vehicle preset with its linkage, trajectory, speed, irregularity, initial offset) was
frozen in its files before they were written. Measured (docs/validation.md): in either
curve BW 7.1 kW, BI 4.6 kW, BA 3.6-3.7 kW; on the straights no BW flange contact, BI flanging
up to 2.4 % of a straight after a curve, BA flanging 82-85 % of every straight.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import dynamics
from dynamics.analyses.compare import compare_bogies, reverse_track, section_spans, summarise
from dynamics.cli import main
from dynamics.config import load_config

CASE = Path(__file__).resolve().parents[2] / "examples" / "tram_comparison.toml"


@pytest.fixture(scope="module")
def comparison(tmp_path_factory, monkeypatch_module):
    monkeypatch_module.setenv("WHEELRAIL_CACHE", str(tmp_path_factory.mktemp("tables")))
    config = load_config(CASE, progress=False)
    results = compare_bogies(config)
    return config, results, summarise(results, config.track)


@pytest.fixture(scope="module")
def monkeypatch_module():
    with pytest.MonkeyPatch.context() as patch:
        yield patch


def _straights_after_curves(summary, direction):
    """Straight sections (track-frame labels) that the vehicle enters from a curve."""
    labels = list(summary["section"].values)
    order = labels if direction == "go" else labels[::-1]
    return [b for a, b in zip(order[:-1], order[1:], strict=True) if not a.startswith("ST") and b.startswith("ST")]


def test_every_run_covers_the_trajectory(comparison):
    config, results, _ = comparison
    assert set(results) == {(bogie, way) for bogie in ("BW", "BI", "BA") for way in ("go", "back")}
    for result in results.values():
        assert result.attrs["event"] == "none"
        assert float(result["distance"][-1]) > config.track.length - 10.0


def test_wheelset_bogie_runs_on_the_tread_on_straight_track(comparison):
    _, _, summary = comparison
    straights = [label for label in summary["section"].values if label.startswith("ST")]
    flanging = summary["flange_time_fraction"].sel(bogie="BW", section=straights)
    assert float(flanging.max()) == 0.0


def test_independent_wheel_bogie_is_guided_by_the_flanges_after_the_curves(comparison):
    _, _, summary = comparison
    for direction in ("go", "back"):
        after = _straights_after_curves(summary, direction)
        assert len(after) == 2
        flanging = summary["flange_time_fraction"].sel(bogie="BI", direction=direction, section=after)
        assert float(flanging.min()) > 0.0, direction
    straights = [label for label in summary["section"].values if label.startswith("ST")]
    rms = summary["lateral_rms"].sel(section=straights).mean(("direction", "section"))
    assert float(rms.sel(bogie="BI")) > 1.2 * float(rms.sel(bogie="BW"))


def test_articulated_bogie_is_guided_by_its_flanges_on_every_straight(comparison):
    _, _, summary = comparison
    straights = [label for label in summary["section"].values if label.startswith("ST")]
    assert float(summary["flange_time_fraction"].sel(bogie="BA", section=straights).min()) > 0.5


def test_wheelset_bogie_dissipates_clearly_more_in_the_curves(comparison):
    _, _, summary = comparison
    curves = [label for label in summary["section"].values if not label.startswith("ST")]
    power = summary["mean_dissipated_power"].sel(section=curves)
    assert float((power.sel(bogie="BW") / power.sel(bogie="BI")).min()) > 1.2
    # the articulated bogie, deformed in the curves, least of all
    assert float((power.sel(bogie="BI") / power.sel(bogie="BA")).min()) > 1.2
    # and on the straights the wheelset and the independent-wheel bogie dissipate little: under 2 %
    # of their curving power (measured 1.1 %; half of it is what four centred treads' spin costs,
    # 4 V G c^4 C33 (sin(delta0) / r0)^2 = 23 W at 8 m/s, which the creep laws' spin moments resist)
    straights = [label for label in summary["section"].values if label.startswith("ST")]
    on_straights = summary["mean_dissipated_power"].sel(section=straights, bogie=["BW", "BI"])
    assert float(on_straights.max()) < 0.02 * float(power.sel(bogie=["BW", "BI"]).min())


def test_reverse_track_mirrors_the_curves_and_the_irregularities():
    from dynamics.simulation.track import Irregularities, rational_psd

    sections = [dynamics.Straight(30.0), dynamics.Curve(radius=-50.0, length=20.0, cant=0.05, transition=10.0),
                dynamics.Straight(40.0)]  # fmt: skip
    irregularities = Irregularities.from_psd(120.0, rational_psd(1e-7, 0.8, 0.02), seed=3)
    track = dynamics.Track(sections, irregularities=irregularities)
    back = reverse_track(track)
    assert back.length == track.length
    s = np.linspace(1.0, track.length - 1.0, 200)
    curvature, cant = track.design(s)
    curvature_back, cant_back = back.design(track.length - s)
    np.testing.assert_allclose(curvature_back, -curvature, atol=1e-12)
    np.testing.assert_allclose(cant_back, -cant, atol=1e-12)  # the outer rail stays the high one
    distance = np.linspace(1.0, track.length - 1.0, 300)
    alignment = np.interp(distance, irregularities.distance, irregularities.alignment)
    mirrored = np.interp(track.length - distance, back.irregularities.distance, back.irregularities.alignment)
    np.testing.assert_allclose(mirrored, -alignment, atol=1e-12)
    assert [label for label, _, _ in section_spans(back)] == ["ST1", "LC1", "ST2"]


def test_compare_bogies_cli_writes_runs_summary_and_plots(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("WHEELRAIL_CACHE", str(tmp_path / "tables"))
    config = tmp_path / "short.toml"
    text = CASE.read_text()
    short = text.split("[[track]]")[0] + (
        "[[track]]\ntype = \"straight\"\nlength = 30.0\n\n[[track]]\ntype = \"curve\"\nradius = 50.0\nlength = 10.0\n"
        "cant = 0.05\ntransition = 10.0\n\n[run]\nspeed = 8.0\noutput_step = 0.01\n\n[comparison]\n"
        "bogies = [\"BW\", \"BI\", \"BA\"]\ndirections = [\"go\"]\n"
    )  # fmt: skip
    config.write_text(short)
    assert main(["compare-bogies", str(config), "-o", str(tmp_path / "out"), "--no-progress", "--sweep",
                 "steering_gain=0,-0.5"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "wrote 3 runs and summary.nc" in out and "BA    go   LC1" in out and "against steering_gain" in out
    for name in ("BW_go.nc", "BI_go.nc", "BA_go.nc", "summary.nc", "rolling_radius.png", "lateral.png", "power.png",
                 "sweep.nc", "sweep.png"):  # fmt: skip
        assert (tmp_path / "out" / name).is_file(), name
    sweep = xr.open_dataset(tmp_path / "out" / "sweep.nc")
    assert sweep["least_damping"].sel(value=0.0) > sweep["least_damping"].sel(value=-0.5)
    sweep.close()
    assert main(["compare-bogies", str(config), "-o", str(tmp_path / "out"), "--sweep", "steering_gain=a"]) == 2
    assert "expected PARAMETER=V1,V2" in capsys.readouterr().err
    config.write_text(short.replace('model = "bogie"', 'model = "wheelset"'))
    assert main(["compare-bogies", str(config), "-o", str(tmp_path / "out2"), "--no-progress"]) == 2
    assert "needs [vehicle] model = 'bogie'" in capsys.readouterr().err
