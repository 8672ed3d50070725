"""The creep law ``exact_table``: Kalker's exact theory interpolated from a creep table.

Sources: ``contact_tables.creep_table``'s module docstring (the normalised creepages of
``shared/reference/rolling-contact.md`` section 5, R5, the compactified axes, the symmetries)
and ``contact_tables.rolling`` (the exact solver, tested against closed forms in
``tests/contact_tables/test_rolling.py``).
"""

from __future__ import annotations

import numpy as np
import pytest

import dynamics
from contact_tables import creep_table, rolling
from contact_tables.hertz import kalker_coefficients
from dynamics.creep import CREEP_LAWS, CreepContact, creep_forces, creep_law, evaluate_batch

G, NU, MU, LOAD = 8e10, 0.28, 0.3, 1e5
C = 5e-3


ANGLES = np.deg2rad([0.0, 45.0, 90.0])
SPINS = np.deg2rad([-90.0, -45.0, 0.0, 45.0, 90.0])
#: At a node the law is the table's value to within two things. Its direction and spin share
#: come from Abramowitz & Stegun's arctangent (formula 4.4.49, within 2e-8 rad): an angle off by
#: 2e-8 rad moves that coordinate's weight by 2e-8 / 45 degrees, and the two neighbours'
#: normalised forces differ by at most 2 (each at most 1 in size), so with both angles at most
#: 2 * 2 * 2e-8 / (pi / 4) of mu N. And the law holds the values less the linear theory near
#: rest as float32 (half an ulp, 2^-24 of their size; at most 1 + 4.2 t_1 <= 4 of mu N).
NODE_ATOL = (2 * 2 * 2e-8 / (np.pi / 4) + 4 * 2.0**-24) * MU * LOAD


@pytest.fixture(scope="module")
def small_table(tmp_path_factory):
    """A small creep table file (3 ratios, 5 sizes, 3 directions, 5 spin shares, 8 elements across)."""
    table = creep_table.build_creep_table(ratios=[0.5, 1.0, 2.0], t_nodes=np.linspace(0.0, 2.0, 5), angles=ANGLES,
                                          spin_angles=SPINS, elements=8, workers=0, progress=False)  # fmt: skip
    path = tmp_path_factory.mktemp("creep") / "small.nc"
    creep_table.write_creep_table(table, path)
    return path, creep_table.open_creep_table(path)


def _contact(ratio: float) -> CreepContact:
    a, b = C * np.sqrt(ratio), C / np.sqrt(ratio)
    coefficients = {k: float(v[0]) for k, v in kalker_coefficients(np.array([a]), np.array([b]), NU).items()}
    return CreepContact(a, b, *coefficients.values(), G, MU, LOAD)


def _creepages(contact: CreepContact, xi_hat: float, eta_hat: float, psi_hat: float) -> tuple[float, float, float]:
    """R5's normalised creepages back to physical ones: xi = -3 mu N xi^ / (G c^2 C11), ..."""
    c2 = contact.a * contact.b
    saturation = MU * LOAD
    return (-3 * saturation * xi_hat / (G * c2 * contact.c11), -3 * saturation * eta_hat / (G * c2 * contact.c22),
            -saturation * psi_hat / (G * c2**1.5 * contact.c23))  # fmt: skip


def _node_creepages(contact: CreepContact, t: float, theta: float, chi: float) -> tuple[float, float, float]:
    """The physical creepages of a table node: size m from t, (xi^, eta^, psi^) = m (cos chi cos theta, ...)."""
    size = float(creep_table.normalised_from_t(t))
    return _creepages(contact, size * np.cos(chi) * np.cos(theta), size * np.cos(chi) * np.sin(theta),
                      size * np.sin(chi))  # fmt: skip


def test_at_the_nodes_the_law_is_the_table_and_the_symmetries_give_the_other_signs(small_table):
    # At a node (a ratio of the table, its coordinates on the nodes) the interpolation is the
    # stored value, turned from along/across beta = atan2(eta^/C22, xi^/C11) to x/y; F_x is odd in
    # xi, and (eta, phi) -> -(eta, phi) flips F_y and M_z. A force the symmetry makes 0 is in the
    # table to the solver's tolerance (1e-6 of mu N).
    path, table = small_table
    law = creep_law(f"exact_table:file={path}")
    for ratio, t, theta, chi in ((1.0, 0.5, 0, 2), (0.5, 1.0, 1, 1), (2.0, 1.5, 2, 3), (1.0, 1.0, 1, 4)):
        contact = _contact(ratio)
        creepages = _node_creepages(contact, t, ANGLES[theta], SPINS[chi])
        entry = table.sel(ratio=ratio, t_size=t).isel(angle=theta, spin_angle=chi)
        along, across, moment = (float(entry[n]) for n in ("force_along", "force_across", "moment_z"))
        beta = np.arctan2(np.sin(ANGLES[theta]) / contact.c22, np.cos(ANGLES[theta]) / contact.c11)
        expected = np.array([along * np.cos(beta) - across * np.sin(beta), along * np.sin(beta) + across * np.cos(beta),
                             moment * C]) * MU * LOAD  # fmt: skip
        np.testing.assert_allclose(creep_forces(law, contact, *creepages, 30.0), expected, rtol=1e-12, atol=NODE_ATOL)
        xi, eta, spin = creepages
        atol = 1e-6 * MU * LOAD + NODE_ATOL
        np.testing.assert_allclose(creep_forces(law, contact, -xi, eta, spin, 30.0), expected * [-1, 1, 1],
                                   rtol=1e-12, atol=atol)  # fmt: skip
        np.testing.assert_allclose(creep_forces(law, contact, xi, -eta, -spin, 30.0), expected * [1, -1, -1],
                                   rtol=1e-12, atol=atol)  # fmt: skip


def test_the_laws_arctangent_is_within_abramowitz_and_stegun_bound():
    # Formula 4.4.49 of Abramowitz & Stegun (1964): |error| <= 2e-8 on 0 <= x <= 1, so in every
    # direction of the first quadrant (the other octant by atan2(y, x) = pi/2 - atan2(x, y)).
    from dynamics._kernels.creep.laws import _first_quadrant_angle

    angles = np.linspace(0.0, 0.5 * np.pi, 20_001)
    for radius in (1e-300, 1.0, 1e300):
        y, x = radius * np.sin(angles), radius * np.cos(angles)
        error = [_first_quadrant_angle(yi, xi) - np.arctan2(yi, xi) for yi, xi in zip(y, x, strict=True)]
        assert np.max(np.abs(error)) <= 2e-8
    assert _first_quadrant_angle(0.0, 0.0) == 0.0


def test_near_rest_the_law_is_kalkers_linear_theory_to_first_order():
    # The law adds Kalker's linear theory near rest (kalker-hertz.md section 2, the law
    # kalker_linear) and weights what departs from it by (t / t_1)^2 in the first size cell, so
    # at a normalised size m < t_1 (between direction nodes too) it is within (m / t_1)^2 of the
    # departure at t_1 of the linear theory: |departure| <= |F| + |F_linear| <= 1 + 4.2 t_1 of
    # mu N (|(3 xi^, 3 eta^ + psi^)| <= 4.2 m). A table interpolated linearly from rest would be
    # (m / t_1) times that departure away: 5 % of mu N at t_1 makes 4e-4 at m = 1e-3.
    law, linear = creep_law("exact_table"), creep_law("kalker_linear")
    t1 = float(creep_table.DEFAULT_T[1])
    random = np.random.default_rng(11)
    for ratio in (0.3, 1.0, 3.7):
        contact = _contact(ratio)
        for _ in range(20):
            theta, chi = random.uniform(0.0, 2 * np.pi), random.uniform(-0.5 * np.pi, 0.5 * np.pi)
            creepages = _creepages(contact, *1e-3 * np.array([np.cos(chi) * np.cos(theta),
                                                              np.cos(chi) * np.sin(theta), np.sin(chi)]))  # fmt: skip
            got = np.array(creep_forces(law, contact, *creepages, 30.0)[:2])
            expected = np.array(creep_forces(linear, contact, *creepages, 30.0)[:2])
            assert np.hypot(*(got - expected)) <= (1e-3 / t1) ** 2 * (1 + 4.2 * t1) * MU * LOAD


def test_between_nodes_the_law_is_linear_in_the_compactified_size(small_table):
    # Multilinear interpolation, the directions held: half-way between two sizes the mean.
    path, _ = small_table
    law = creep_law(f"exact_table:file={path}")
    contact = _contact(2.0)
    forces = [np.array(creep_forces(law, contact, *_node_creepages(contact, t, ANGLES[1], SPINS[3]), 30.0))
              for t in (0.5, 0.75, 1.0)]  # fmt: skip
    np.testing.assert_allclose(forces[1], 0.5 * (forces[0] + forces[2]), rtol=1e-12, atol=NODE_ATOL)


def test_no_creepage_gives_no_force_and_full_slip_gives_mu_n():
    # The bundled table: at rest the rigid slip is 0, so are the tractions; far beyond
    # saturation every element slips and |F| = mu N against the creepage: the table's full-slip
    # force is (1, 0) along beta in every direction (stored as float32: 1e-7; the size reaches
    # t = 2 like 1/m, 1e-9 away at these creepages).
    law = creep_law("exact_table")
    for ratio in (0.3, 1.0, 4.0):
        contact = _contact(ratio)
        assert creep_forces(law, contact, 0.0, 0.0, 0.0, 30.0) == (0.0, 0.0, 0.0)
        for direction in ((1.0, 0.0), (0.0, -1.0), (0.6, 0.8)):
            fx, fy, _ = creep_forces(law, contact, 1e9 * direction[0], 1e9 * direction[1], 0.0, 30.0)
            assert np.hypot(fx, fy) == pytest.approx(MU * LOAD, rel=1e-6)
            assert fx * direction[1] - fy * direction[0] == pytest.approx(0.0, abs=1e-6 * MU * LOAD)  # along it,
            assert np.dot([fx, fy], direction) < 0  # against it
    assert np.isnan(creep_forces(law, _contact(1.0), np.nan, 0.0, 0.0, 30.0)).all()


def test_the_bundled_table_is_closer_to_the_exact_theory_than_fastsim():
    # Against the solver itself (40 elements across, finer than the table's 28) on random
    # off-node cases over the table's range: the interpolated exact theory must beat FASTSIM,
    # the best of the approximate laws, in its median and largest force error.
    rng = np.random.default_rng(3)
    table_law, fastsim = creep_law("exact_table"), creep_law("fastsim")
    errors = {"exact_table": [], "fastsim": []}
    for _ in range(12):
        ratio = float(np.exp(rng.uniform(np.log(0.3), np.log(3.0))))
        contact = _contact(ratio)
        normalised = (*rng.uniform(-1.2, 1.2, 2), rng.uniform(-1.5, 1.5))
        creepages = _creepages(contact, *normalised)
        grid = rolling.hertz_grid(contact.a, contact.b, elements=40)
        exact = rolling.solve_rolling(rolling.hertz_pressure(grid, contact.a, contact.b, LOAD, G, NU), creepages[:2],
                                      creepages[2], MU, tolerance=1e-7)  # fmt: skip
        for name, law in (("exact_table", table_law), ("fastsim", fastsim)):
            fx, fy, _ = creep_forces(law, contact, *creepages, 30.0)
            errors[name].append(np.hypot(fx - exact.force_x, fy - exact.force_y) / (MU * LOAD))
    assert np.median(errors["exact_table"]) < np.median(errors["fastsim"])
    assert max(errors["exact_table"]) < max(errors["fastsim"])


def test_the_law_runs_wherever_a_law_is_named(small_table):
    # By name in the registry, in the batch evaluation and in a simulation; a bad spec is refused.
    path, _ = small_table
    assert "exact_table" in CREEP_LAWS
    law = creep_law(f"exact_table:file={path}")
    out = np.zeros((2, 3))
    evaluate_batch(law, _contact(1.0), 30.0, np.array([[1e-3, 0.0, 0.0], [0.0, 5e-4, 1.0]]), out)
    assert np.all(np.isfinite(out)) and out[0, 0] < 0
    with pytest.raises(ValueError, match="file=PATH"):
        creep_law("exact_table:grid=2")
    with pytest.raises(FileNotFoundError, match="no such creep table"):
        creep_law("exact_table:file=/nonexistent/creep.nc")
    table = dynamics.ContactTable.from_dataset(_wheelset_table())
    vehicle = dynamics.presets.wheelset("manchester-1", table)
    result = dynamics.simulate(vehicle, speed=30.0, duration=0.2, initial={"lateral_displacement": 2e-3},
                               creep="exact_table", progress=False)  # fmt: skip
    assert np.all(np.isfinite(result["lateral_displacement"].values))


def _wheelset_table():
    import contact_tables as ct

    y = np.round(np.arange(-40, 41) * 1e-4, 12)
    psi = np.round(np.arange(-2, 3) * 2.5e-3, 12)
    return ct.build_table(ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40), y=y, psi=psi, progress=False)
