"""A contact table per wheelset (wheel pair): wheels that differ from axle to axle.

References: the run with one table for every wheelset, of which the same table given per axle
is the same model (a guard of the refactor, compared exactly); and a law of rolling: a wheel
that spins freely on its bearing has no moment about its axle, so without spin creepage (whose
spin moment has a share sin(delta) about the axle) it carries no longitudinal creep force: on
straight track, centred, each wheel rolls without longitudinal creepage at its own radius. The seed paper's
articulated bogie has 300 mm wheels at the tram's ends and 195 mm inner wheels
(reference/001_fe11229b8cb67006.txt, section 1.1): were the 195 mm wheels spun at the rate of
the 300 mm ones, their creepage would be 195 / 300 - 1 = -0.35.
"""

from __future__ import annotations

import numpy as np
import pytest

import contact_tables as ct
import dynamics
from dynamics.errors import TableMismatchError

WHEELSET_Y = np.round(np.arange(-32, 33) * 2.5e-4, 12)
WHEELSET_PSI = np.round(np.arange(-3, 4) * 2.5e-3, 12)
WHEEL_Y = np.round(np.arange(-40, 41) * 2.5e-4, 12)
WHEEL_PSI = np.round(np.arange(-4, 5) * 1e-2, 12)
#: The tram's wheels (S1002 on 60E1, 1:40): large at the ends, small inside. [m]
LARGE, SMALL = 0.30, 0.195


@pytest.fixture(scope="module")
def wheelset_table():
    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    return dynamics.ContactTable.from_dataset(ct.build_table(assembly, WHEELSET_Y, WHEELSET_PSI, progress=False))


@pytest.fixture(scope="module")
def tram_datasets():
    """The single-wheel tables of the tram's large and small wheels, as built."""
    built = []
    for radius in (LARGE, SMALL):
        assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40, nominal_radius=radius)
        built.append(ct.build_single_wheel_table(assembly, WHEEL_Y, WHEEL_PSI, [0.0], progress=False))
    return tuple(built)


@pytest.fixture(scope="module")
def tram_tables(tram_datasets):
    return tuple(dynamics.ContactTable.from_dataset(dataset) for dataset in tram_datasets)


def test_the_same_table_per_axle_is_the_one_table_model(wheelset_table):
    track = dynamics.Track([dynamics.Straight(30.0), dynamics.Curve(radius=600.0, length=200.0, transition=30.0)])
    run = {"speed": 20.0, "duration": 3.0, "initial": {"lateral_displacement": 2e-3}, "creep": "polach"}
    one = dynamics.simulate(dynamics.presets.bogie("manchester-1", wheelset_table), track, **run)
    vehicle = dynamics.presets.bogie("manchester-1", (wheelset_table, wheelset_table))
    assert vehicle.table is wheelset_table and len(vehicle.tables) == 2
    per_axle = dynamics.simulate(vehicle, track, **run)
    for name, variable in one.data_vars.items():
        np.testing.assert_array_equal(per_axle[name].values, variable.values, err_msg=name)


@pytest.mark.parametrize("order", ["large_leading", "small_leading"])
def test_each_free_wheel_rolls_at_its_own_radius(tram_tables, order):
    tables = tram_tables if order == "large_leading" else tram_tables[::-1]
    vehicle = dynamics.presets.articulated("tram-bogie", tables, with_spin=False)
    result = dynamics.simulate(vehicle, dynamics.Track([dynamics.Straight(100.0)]), speed=10.0, duration=2.0,
                               creep="polach")  # fmt: skip
    assert result.attrs["event"] == "none"
    loaded = result["normal_force"].values > 0.0  # a candidate that does not touch has a creepage, but no force
    assert loaded.any(axis=-1).all()
    assert np.abs(result["creepage_x"].values[loaded]).max() < 1e-12
    for pair, table in enumerate(tables):
        geometry = vehicle.wheelset_geometry(pair)
        assert geometry.rolling_radius == pytest.approx(float(np.mean(table.touching(0.0, 0.0)["rolling_radius"])))
        nominal = LARGE if table is tram_tables[0] else SMALL
        assert geometry.rolling_radius == pytest.approx(nominal, abs=2e-3)  # the tape circle's, near the centre
        for side in ("left", "right"):
            spin = result[f"spin_perturbation_{side}"].isel(wheelset=pair).values
            assert np.abs(spin).max() < 1e-12  # rolling at V / r0 of its own wheels


def test_axle_tables_are_checked(wheelset_table, tram_tables):
    with pytest.raises(TableMismatchError, match="2 wheelsets and takes one table each"):
        dynamics.presets.bogie("manchester-1", (wheelset_table,) * 3)
    with pytest.raises(TableMismatchError, match="single-wheel"):
        dynamics.presets.articulated("tram-bogie", (tram_tables[0], wheelset_table))
    fewer = dynamics.ContactTable.from_dataset(
        ct.build_table(ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40), WHEELSET_Y, WHEELSET_PSI,
                       candidates=2, progress=False)
    )  # fmt: skip
    with pytest.raises(TableMismatchError, match="same --candidates"):
        dynamics.presets.bogie("manchester-1", (wheelset_table, fewer))


def test_a_configuration_gives_a_table_per_axle_and_the_way_back_turns_the_bogie(tmp_path, tram_datasets):
    from dynamics.analyses.compare import turned_round
    from dynamics.config import load_config
    from dynamics.errors import ConfigError

    files = []
    for name, dataset in zip(("large", "small"), tram_datasets, strict=True):
        path = tmp_path / f"{name}.nc"
        ct.write_table(dataset, path)
        files.append(path.name)
    config_file = tmp_path / "tram.toml"
    config_file.write_text(
        '[vehicle]\nmodel = "articulated"\npreset = "tram-bogie"\n'
        f"[contact]\nsingle_wheel_axle_tables = {files!r}\n".replace("'", '"')
    )
    vehicle = load_config(config_file).vehicle
    radii = [vehicle.wheelset_geometry(pair).rolling_radius for pair in range(2)]
    assert radii == pytest.approx([LARGE, SMALL], abs=2e-3)
    back = turned_round(vehicle)
    assert [back.wheelset_geometry(pair).rolling_radius for pair in range(2)] == radii[::-1]
    config_file.write_text(config_file.read_text().replace(f'"{files[1]}"', f'"{files[1]}", "{files[1]}"'))
    with pytest.raises(ConfigError, match="takes one table each"):
        load_config(config_file)


def test_the_paper_case_builds_a_table_per_axle_from_its_radii(tmp_path, monkeypatch):
    # examples/tram_paper.toml: the 300 mm end wheels lead, the 195 mm inner wheels trail
    # (reference/001_fe11229b8cb67006.txt, section 1.1), for the wheelset and the articulated bogies.
    from pathlib import Path

    from dynamics.analyses.compare import bogie_vehicle
    from dynamics.config import load_config
    from dynamics.errors import ConfigError

    monkeypatch.setenv("WHEELRAIL_CACHE", str(tmp_path / "tables"))
    example = Path(__file__).parents[2] / "examples" / "tram_paper.toml"
    text = example.read_text().replace("step = 1e-4}", "step = 4e-4}").replace("step = 0.005}", "step = 0.05}")
    config_file = tmp_path / "tram_paper.toml"
    config_file.write_text(text)  # the example on a coarse grid: this test checks the radii, not the contact
    config = load_config(config_file)
    for name in ("BW", "BA"):
        vehicle = bogie_vehicle(config, name)
        radii = [vehicle.wheelset_geometry(w).rolling_radius for w in range(2)]
        assert radii == pytest.approx([LARGE, SMALL], abs=2e-3), name
    config_file.write_text(text.replace("axle_radii = [0.30, 0.195]", "axle_radii = [0.30, 195]"))
    with pytest.raises(ConfigError, match="axle_radii"):
        load_config(config_file)
