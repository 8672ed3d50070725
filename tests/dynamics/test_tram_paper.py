"""The seed paper's curving claim on its own case (examples/tram_paper.toml).

Reference: Fisette et al. (reference/001_fe11229b8cb67006.txt): the articulated bogie "in curve
correctly deforms, leading to a noticeable reduction of the wheel/rail angle of attack and
thus of wear" (abstract), and its figure 11: the bogie with rigid wheelsets "dissipates quite a
lot in curve" while the versions with independent wheels dissipate less. Checked in the
middle 10 m of each curve (25 m right, 13 m left), with the large wheels leading: every wheel
of each articulated bogie meets the rail at a smaller angle than the wheelset bogie's leading
wheelset, and the articulated bogies dissipate less power in the curve.

On straight track (its figures 9-10 and section 3.2): the original bogie needs its flanges on
every straight, while "with the modified design ... the tread contact is sufficient to keep
the tramway centered on the track, even after the curve": the modified bogie's least damping
is negative with its large wheels leading, as the tram's front bogie always runs. Turned round
(small wheels leading) it is not: the bogie is front/rear asymmetric.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dynamics.analyses.compare import bogie_vehicle, compare_bogies, section_spans, summarise, turned_round
from dynamics.analyses.stability import least_damping
from dynamics.config import load_config

EXAMPLE = Path(__file__).parents[2] / "examples" / "tram_paper.toml"


@pytest.fixture(scope="module")
def paper_case(tmp_path_factory):
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("WHEELRAIL_CACHE", str(tmp_path_factory.mktemp("tables")))
        config = load_config(EXAMPLE, progress=False)
    results = compare_bogies(config, bogies=["BW", "BA", "BA-modified"], directions=["go"])
    return config, results, summarise(results, config.track)


def test_the_articulated_bogies_curve_with_smaller_angles_of_attack_and_less_power(paper_case):
    config, results, summary = paper_case
    curves = [(label, start, end) for label, start, end in section_spans(config.track) if label[:2] in ("RC", "LC")]
    assert [label for label, _, _ in curves] == ["RC1", "LC1"]
    for label, start, end in curves:
        middle = 0.5 * (start + end)
        attack = {}
        for bogie in ("BW", "BA", "BA-modified"):
            result = results[(bogie, "go")]
            inside = np.abs(result["track_distance"].values - middle) < 5.0
            attack[bogie] = np.abs(result["angle_of_attack"].values[inside]).mean(axis=0)  # (wheelset, side)
        leading = attack["BW"][0].max()
        power = summary["mean_dissipated_power"].sel(direction="go", section=label)
        for bogie in ("BA", "BA-modified"):
            assert attack[bogie].max() < leading, (label, bogie)
            assert float(power.sel(bogie=bogie)) < float(power.sel(bogie="BW")), (label, bogie)
        # over the whole section, transitions included, as the summary gives it
        section = summary["mean_angle_of_attack"].sel(direction="go", section=label)
        expected = np.abs(results[("BA", "go")]["angle_of_attack"].values[_inside(results[("BA", "go")], start, end)])
        np.testing.assert_allclose(section.sel(bogie="BA").values, expected.mean(axis=0), rtol=1e-12)
        for bogie in ("BA", "BA-modified"):
            assert float(section.sel(bogie=bogie).max()) < float(section.sel(bogie="BW", wheelset=0).max()), bogie


def test_on_straight_track_the_original_bogie_flanges_and_the_modified_one_runs_on_its_treads(paper_case):
    config, _, summary = paper_case
    straights = [label for label, _, _ in section_spans(config.track) if label.startswith("ST")]
    assert straights == ["ST1", "ST2", "ST3"]
    flanging = summary["flange_time_fraction"].sel(direction="go", section=straights)
    assert np.all(flanging.sel(bogie="BA") > 0.5), flanging.sel(bogie="BA").values  # most of every straight
    for bogie in ("BA-modified", "BW"):
        assert np.all(flanging.sel(bogie=bogie) < 0.25), (bogie, flanging.sel(bogie=bogie).values)

    def damping(vehicle):  # at the case's speed
        return least_damping(vehicle, config.run["speed"], creep=config.creep, friction=config.friction)

    assert damping(bogie_vehicle(config, "BW")) < 0.0
    modified = bogie_vehicle(config, "BA-modified")
    assert damping(modified) < 0.0 < damping(turned_round(modified))


def _inside(result, start, end):
    """The rows of ``result`` whose track distance lies in the section from ``start`` to ``end`` [m]."""
    along = result["track_distance"].values
    return (along >= min(start, end)) & (along < max(start, end))
