"""``dynamics.creep_curves`` and ``wheelrail creep-curves``: the laws' forces against creepage at a table's contact.

References: Kalker's linear theory (kalker-hertz.md: F = G a b C_jj xi, the spin's lateral
force G (a b)^1.5 C23 phi), which defines the saturation creepages the curves are drawn in;
Coulomb's bound mu N for the saturating laws; Hertz's N^(1/3) growth of the semi-axes.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

import contact_tables as ct
import dynamics
from dynamics.cli import main
from dynamics.creep import CREEP_LAWS

FRICTION = 0.3


@pytest.fixture(scope="module")
def table():
    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    y = np.round(np.arange(-20, 21) * 1e-4, 12)
    return dynamics.ContactTable.from_dataset(ct.build_table(assembly, y=y, psi=np.array([0.0]), progress=False))


def test_the_curves_are_drawn_in_saturation_creepages_of_kalkers_linear_theory(table):
    load = 60e3
    curves = dynamics.creep_curves(table, load, friction=FRICTION)
    mu_n = FRICTION * load
    linear = curves.sel(law="kalker_linear")
    for direction, name in (("longitudinal", "creep_force_x"), ("lateral", "creep_force_y"), ("spin", "creep_force_y")):
        np.testing.assert_allclose(-linear[name].sel(direction=direction) / mu_n, curves["saturation"], rtol=1e-12,
                                   atol=1e-15)  # fmt: skip
    # The contact: the table's centred touching contact, its semi-axes grown as N^(1/3).
    reference = json.loads(table.attrs["assembly"])["reference_load"]
    centred = table.touching(0.0, 0.0)
    size = np.cbrt(load / reference)
    assert curves.attrs["semi_axis_a"] == pytest.approx(centred["semi_axis_a"][0] * size, rel=1e-12)
    assert curves.attrs["semi_axis_b"] == pytest.approx(centred["semi_axis_b"][0] * size, rel=1e-12)


def test_the_saturating_laws_stay_within_mu_n_and_reach_it(table):
    # At 5 saturation creepages the laws have nearly reached mu N; the slowest is Polach's
    # (1999) 2/pi (eps / (1 + eps^2) + atan eps) with eps = pi/4 * 5 (his gradient at Kalker's
    # slope): 0.9938. Shen-Hedrick-Elkins and FASTSIM's closed form reach 1 at 3.
    load = 60e3
    curves = dynamics.creep_curves(table, load, friction=FRICTION)
    mu_n = FRICTION * load
    gradient = np.pi / 4 * 5.0
    polach_at_5 = 2 / np.pi * (gradient / (1 + gradient**2) + np.arctan(gradient))
    for law in set(CREEP_LAWS) - {"kalker_linear"}:
        one = curves.sel(law=law)
        resultant = np.hypot(one["creep_force_x"], one["creep_force_y"])
        assert float(resultant.max()) <= mu_n * (1 + 1e-9), law
        for direction, name in (("longitudinal", "creep_force_x"), ("lateral", "creep_force_y")):
            at_5 = -float(one[name].sel(direction=direction).isel(saturation=-1)) / mu_n
            assert at_5 >= polach_at_5 - 1e-9, (law, direction)
    polach = curves.sel(law="polach", direction="longitudinal").isel(saturation=-1)
    assert -float(polach["creep_force_x"]) / mu_n == pytest.approx(polach_at_5, rel=1e-9)


def test_unknown_laws_and_bad_loads_are_refused(table):
    with pytest.raises(ValueError, match=r"unknown creep law 'coulomb'; accepted: kalker_linear"):
        dynamics.creep_curves(table, 60e3, laws=["polach", "coulomb"])
    with pytest.raises(ValueError, match="normal_load > 0"):
        dynamics.creep_curves(table, -1.0)


CONFIG = """
[vehicle]
model = "wheelset"
preset = "manchester-1"

[contact]
creep = "polach"
friction = 0.3

[contact.assembly]
wheel = "S1002"
rail = "60E1"
inclination = 0.025

[contact.grid]
y = {min = -0.002, max = 0.002, step = 0.0005}
psi = {min = 0.0, max = 0.0, step = 0.001}
"""


def test_the_command_prints_writes_and_plots_the_curves(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("WHEELRAIL_CACHE", str(tmp_path / "cache"))
    config = tmp_path / "run.toml"
    config.write_text(CONFIG)
    output, plot = tmp_path / "curves.nc", tmp_path / "curves.png"
    laws = "kalker_linear,fastsim,fastsim:grid=10x10,polach:ka=1,ks=0.4,a=0.4,b=0.6,polach"
    assert main(["creep-curves", str(config), "--laws", laws, "-o", str(output), "--plot", str(plot),
                 "--no-progress"]) == 0  # fmt: skip
    curves = xr.open_dataset(output)
    assert curves["law"].values.tolist() == ["kalker_linear", "fastsim", "fastsim:grid=10x10",
                                             "polach:ka=1,ks=0.4,a=0.4,b=0.6", "polach"]  # fmt: skip
    assert plot.stat().st_size > 10_000
    out = capsys.readouterr().out
    assert "kalker_linear        longitudinal 1.000 / 3.000, lateral 1.000 / 3.000, spin 1.000 / 3.000" in out
    assert "fastsim" in out and "fastsim:grid=10x10" in out
    assert main(["creep-curves", str(config), "--laws", "coulomb", "--no-progress"]) == 2
