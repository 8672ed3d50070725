"""Creep tables of the exact theory: the normalisation, its similarity premise, the file and the command.

Sources: ``shared/reference/rolling-contact.md`` section 5 (R5: the normalised creepages of
CONTACT's table generator and the similarity of quasi-identical Hertzian contacts) and the
module docstring of ``contact_tables.creep_table`` (the compactified axes).
"""

from __future__ import annotations

import numpy as np
import pytest

from contact_tables import TableSchemaError, creep_table, rolling
from contact_tables.hertz import kalker_coefficients
from dynamics.cli import main

NU = 0.28


def test_the_compactified_size_runs_continuously_to_full_slip_at_2():
    # t = x up to 1 and 2 - 1/x beyond: continuous with slope 1 at x = 1, t = 2 at x = infinity
    # (stood for by FULL_SLIP), odd in x.
    x = np.array([0.0, 0.3, 1.0, 1.5, 4.0, 1e3, -0.3, -4.0])
    t = creep_table.t_from_normalised(x)
    np.testing.assert_allclose(t, [0.0, 0.3, 1.0, 2 - 1 / 1.5, 1.75, 2 - 1e-3, -0.3, -1.75], rtol=0, atol=1e-15)
    np.testing.assert_allclose(creep_table.normalised_from_t(t), x, rtol=1e-12)
    assert creep_table.normalised_from_t(np.array([2.0, -2.0])).tolist() == [creep_table.FULL_SLIP,
                                                                               -creep_table.FULL_SLIP]  # fmt: skip


def _normalised_forces(ratio, creepages, shear_modulus, load, friction, c, elements=10):
    """F/(mu N) (x, y) and M_z/(mu N c) of the normalised creepages (R5's definitions), solved directly."""
    a, b = c * np.sqrt(ratio), c / np.sqrt(ratio)
    coefficients = kalker_coefficients(np.array([a]), np.array([b]), NU)
    c11, c22, c23 = (float(coefficients[k][0]) for k in ("c11", "c22", "c23"))
    xi_hat, eta_hat, psi_hat = creepages
    saturation = friction * load
    xi = -3 * saturation * xi_hat / (shear_modulus * c * c * c11)
    eta = -3 * saturation * eta_hat / (shear_modulus * c * c * c22)
    spin = -saturation * psi_hat / (shear_modulus * c**3 * c23)
    grid = rolling.hertz_grid(a, b, elements=elements)
    normal = rolling.hertz_pressure(grid, a, b, load, shear_modulus, NU)
    result = rolling.solve_rolling(normal, (xi, eta), spin, friction, tolerance=1e-11)
    return np.array([result.force_x, result.force_y, result.moment_z / c]) / saturation, (c11, c22)


def test_normalised_forces_depend_on_the_normalised_creepages_alone():
    # R5 (similarity): F/(mu N) and M_z/(mu N c) depend only on a/b, nu and the normalised
    # creepages, not on G, N, mu or the size: two very different contacts agree to the
    # iteration's tolerance.
    for ratio, creepages in ((0.6, (0.4, 0.2, -0.5)), (2.0, (1.3, 0.0, 0.8))):
        steel, _ = _normalised_forces(ratio, creepages, 8e10, 1e5, 0.3, 5e-3)
        other, _ = _normalised_forces(ratio, creepages, 2e9, 30.0, 0.7, 4e-4)
        np.testing.assert_allclose(other, steel, rtol=0, atol=1e-8)


def test_a_table_holds_the_solvers_forces_at_its_nodes():
    # The module docstring's coordinates: size m compactified to t, direction theta =
    # atan2(eta^, xi^), spin share chi = asin(psi^ / m); the force along and across beta =
    # atan2(eta^ / C22, xi^ / C11), the direction a fully slipping contact's force takes.
    angles, spins = np.deg2rad([0.0, 30.0, 90.0]), np.deg2rad([-90.0, -40.0, 0.0, 40.0, 90.0])
    table = creep_table.build_creep_table(ratios=[0.5, 2.0], t_nodes=[0.0, 0.75, 2.0], angles=angles,
                                          spin_angles=spins, elements=10, tolerance=1e-11, workers=0,
                                          progress=False)  # fmt: skip
    assert dict(table.sizes) == {"ratio": 2, "t_size": 3, "angle": 3, "spin_angle": 5}
    for ratio, t, theta, chi in ((0.5, 0.75, 0, 2), (2.0, 0.75, 1, 1), (0.5, 2.0, 1, 3), (2.0, 2.0, 2, 4),
                                 (2.0, 0.75, 2, 0)):  # fmt: skip
        size = float(creep_table.normalised_from_t(t))
        creepages = size * np.array([np.cos(spins[chi]) * np.cos(angles[theta]),
                                     np.cos(spins[chi]) * np.sin(angles[theta]), np.sin(spins[chi])])  # fmt: skip
        (fx, fy, mz), (c11, c22) = _normalised_forces(ratio, creepages, 8e10, 1e5, 0.3, 5e-3)
        beta = np.arctan2(np.sin(angles[theta]) / c22, np.cos(angles[theta]) / c11)
        expected = [fx * np.cos(beta) + fy * np.sin(beta), -fx * np.sin(beta) + fy * np.cos(beta), mz]
        entry = table.isel(ratio=[0.5, 2.0].index(ratio), t_size=[0.0, 0.75, 2.0].index(t), angle=theta,
                           spin_angle=chi)  # fmt: skip
        got = [float(entry[name]) for name in ("force_along", "force_across", "moment_z")]
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-7)
    assert np.all(table[list(creep_table.VARIABLES)].isel(t_size=0).to_array().values == 0)  # at rest
    # R5's normalisation: F / (mu N) = 3 m in the linear limit, below it (saturating) past it
    assert 0 < float(table["force_along"].isel(ratio=0, t_size=1, angle=0, spin_angle=2)) < 3 * 0.75
    # full slip without spin: (1, 0) in every direction (solved at m = 1e6, where the elastic
    # slip turns the tractions by about 1e-8)
    full = table.isel(t_size=2, spin_angle=2)
    np.testing.assert_allclose(full["force_along"], 1.0, rtol=1e-9)
    np.testing.assert_allclose(full["force_across"], 0.0, atol=1e-7)


def test_a_written_table_opens_and_other_files_are_refused(tmp_path):
    table = creep_table.build_creep_table(ratios=[0.8, 1.25], t_nodes=[0.0, 2.0], angles=[0.0, np.pi / 2],
                                          spin_angles=[-np.pi / 2, 0.0, np.pi / 2], elements=6, workers=0,
                                          progress=False)  # fmt: skip
    path = creep_table.write_creep_table(table, tmp_path / "creep.nc")
    opened = creep_table.open_creep_table(path)
    np.testing.assert_allclose(opened["force_along"].values, table["force_along"].values, rtol=1e-6, atol=1e-7)
    assert opened.attrs["elements"] == 6 and opened.attrs["poisson_ratio"] == NU
    other = table.copy()
    other.attrs["table_kind"] = "wheelset"
    with pytest.raises(TableSchemaError, match="not a creep table"):
        creep_table.write_creep_table(other, tmp_path / "other.nc")
    with pytest.raises(FileNotFoundError, match="no such creep table"):
        creep_table.open_creep_table(tmp_path / "missing.nc")
    with pytest.raises(ValueError, match="increase from 0 to 2"):
        creep_table.build_creep_table(ratios=[1.0, 2.0], t_nodes=[0.0, 1.0], workers=0, progress=False)
    with pytest.raises(ValueError, match="increasing positive"):
        creep_table.build_creep_table(ratios=[2.0, 1.0], workers=0, progress=False)
    with pytest.raises(ValueError, match="spin_angles must increase from -1.5708 to pi/2"):
        creep_table.build_creep_table(ratios=[1.0, 2.0], spin_angles=[0.0, np.pi / 2], workers=0, progress=False)


def test_the_command_writes_a_creep_table(tmp_path, capsys):
    out = tmp_path / "creep.nc"
    code = main(["creep-table", "-o", str(out), "--ratios", "0.5", "2", "--nodes", "3", "--angle-step", "45",
                 "--elements", "6", "--workers", "0", "--no-progress"])  # fmt: skip
    assert code == 0
    assert "90 cases" in capsys.readouterr().out  # 2 ratios x 3 sizes x 3 directions x 5 spin shares
    assert creep_table.open_creep_table(out).sizes["spin_angle"] == 5
    assert not (tmp_path / "creep.nc.parts").exists()  # the ratios kept while building are removed once written
    assert main(["creep-table", "-o", str(tmp_path / "y.nc"), "--angle-step", "7", "--workers", "0"]) == 2
    assert "--angle-step must divide 90 degrees" in capsys.readouterr().err
    assert main(["creep-table", "-o", str(tmp_path / "x.nc"), "--nodes", "1", "--workers", "0"]) == 2
    assert "--nodes and --elements must be at least 2" in capsys.readouterr().err


def test_an_interrupted_build_keeps_its_solved_ratios_and_continues(tmp_path, monkeypatch):
    # Ctrl-C during the third ratio: the two solved are kept in the parts folder; the same call
    # again solves only the third, and the table is the one an uninterrupted build gives.
    settings = dict(ratios=[0.5, 1.0, 2.0], t_nodes=[0.0, 1.0, 2.0], angles=[0.0, np.pi / 2],
                    spin_angles=[-np.pi / 2, 0.0, np.pi / 2], elements=6, workers=0, progress=False)  # fmt: skip
    whole = creep_table.build_creep_table(**settings)
    solve, solved = creep_table._ratio_slab, []

    def interrupted_at_the_third(ratio, *arguments):
        if len(solved) == 2:
            raise KeyboardInterrupt
        solved.append(ratio)
        return solve(ratio, *arguments)

    monkeypatch.setattr(creep_table, "_ratio_slab", interrupted_at_the_third)
    parts = tmp_path / "creep.nc.parts"
    with pytest.raises(KeyboardInterrupt):
        creep_table.build_creep_table(**settings, parts=parts)
    assert len(list(parts.glob("ratio-*.npy"))) == 2
    solved.clear()
    monkeypatch.setattr(creep_table, "_ratio_slab", lambda ratio, *arguments: solved.append(ratio) or
                        solve(ratio, *arguments))  # fmt: skip
    continued = creep_table.build_creep_table(**settings, parts=parts)
    assert solved == [2.0]
    for name in creep_table.VARIABLES:
        np.testing.assert_array_equal(continued[name].values, whole[name].values)
    solved.clear()
    creep_table.build_creep_table(**{**settings, "elements": 8, "ratios": [0.5, 1.0]}, parts=parts)
    assert solved == [0.5, 1.0]  # other settings: nothing of the kept ratios is theirs
