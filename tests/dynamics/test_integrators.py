"""The integrators of ``dynamics.simulate``: fixed-step RK4, the adaptive Bogacki-Shampine pair,
the adaptive Rosenbrock-W method ROS34PW2, and the switching between the last two.

Manchester benchmark vehicle 1 (reference/dynamics-parameters.md (b)) on S1002 / 60E1 1:40.
The reference solution of each case is RK4 at 0.25 ms, a quarter of its automatic step.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest
import scipy.integrate

import contact_tables as ct
import dynamics
from dynamics._kernels.simulation import integrate

START = {"lateral_displacement": 3e-3}


@pytest.fixture(scope="module")
def table():
    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    psi = np.round(np.arange(-6, 7) * 2.5e-3, 12)
    return dynamics.ContactTable.from_dataset(ct.build_table(assembly, psi=psi, progress=False))


@pytest.fixture(scope="module")
def wheelset(table):
    return dynamics.presets.wheelset("manchester-1", table)


def _lateral_error(run, reference):
    """Largest difference of the wheelsets' lateral displacement over the common rows. [m]"""
    np.testing.assert_allclose(run["time"].values, reference["time"].values, rtol=0, atol=1e-12)
    return float(np.abs(run["lateral_displacement"] - reference["lateral_displacement"]).max())


def _auto_against_rk4(vehicle, duration=1.0):
    """The default ("auto") and the RK4 run at 50 m/s, and each one's error against RK4 at 0.25 ms."""
    run = dict(speed=50.0, duration=duration, initial=START)
    reference = dynamics.simulate(vehicle, dt=2.5e-4, **run)
    adaptive = dynamics.simulate(vehicle, **run)
    fixed = dynamics.simulate(vehicle, integrator="rk4", **run)
    assert adaptive.attrs["integrator"] == vehicle.description.integrator
    assert fixed.attrs["integrator"] == "rk4"
    return adaptive, fixed, _lateral_error(adaptive, reference), _lateral_error(fixed, reference)


def test_the_lone_wheelset_runs_adaptive_closer_to_the_reference_with_fewer_evaluations(wheelset):
    # "auto" takes "switching" for the wheelset: measured here 690 evaluations against RK4's
    # 4 001 in this 1 s run, 0.017 against 0.029 um. What must hold is why: as close to the
    # reference, in under half the evaluations.
    adaptive, fixed, adaptive_error, fixed_error = _auto_against_rk4(wheelset)
    assert adaptive_error <= fixed_error
    assert adaptive.attrs["evaluations"] < 0.5 * fixed.attrs["evaluations"]
    assert adaptive.attrs["steps"] > 0 and adaptive.attrs["rejected_steps"] < 0.1 * adaptive.attrs["steps"]


def test_the_wheelset_takes_the_rosenbrock_method_as_its_spin_mode_bounds_rk23s_step(wheelset):
    # RK23's step is bounded by the spin mode's stability (-950 s-1 at 50 m/s: about 2.5 ms);
    # the linearly implicit ROS34PW2 is not, and once the first swing has settled its steps
    # grow past the 10 ms output step. Measured over these 4 s: 1 715 evaluations against
    # RK23's 4 821, errors 0.019 and 0.018 um (RK4: 0.029 um). Both must stay as close as
    # RK4, the Rosenbrock method with far fewer evaluations.
    run = dict(speed=50.0, duration=4.0, initial=START)
    reference = dynamics.simulate(wheelset, dt=2.5e-4, **run)
    rosenbrock, rk23, rk4 = (
        dynamics.simulate(wheelset, integrator=name, **run) for name in ("rosenbrock", "rk23", "rk4")
    )
    assert max(_lateral_error(rosenbrock, reference), _lateral_error(rk23, reference)) <= _lateral_error(rk4, reference)
    assert rosenbrock.attrs["evaluations"] < 0.6 * rk23.attrs["evaluations"]
    assert rosenbrock.attrs["time_step"] > 2.0 * rk23.attrs["time_step"]


def test_records_inside_long_steps_are_as_close_as_records_that_end_steps(wheelset, monkeypatch):
    # Over 4 s at 50 m/s the Rosenbrock steps outgrow the 10 ms output step; the rows they pass
    # take the Hermite interpolant of the step's ends and one evaluation of the contact there.
    # Those rows, state and forces, must be as close to the reference as when every step ends
    # on a row (the largest step cut to the output step). Measured: mean step 11.8 against
    # 6.3 ms, 1 832 against 2 673 evaluations; in both runs the largest errors are 0.0195 um
    # and 1.21 / 0.153 / 0.153 N in the normal force, the lateral creep force and Y.
    run = dict(speed=50.0, duration=4.0, initial=START)
    reference = dynamics.simulate(wheelset, dt=2.5e-4, **run)
    long_steps = dynamics.simulate(wheelset, integrator="rosenbrock", **run)
    monkeypatch.setattr(sys.modules["dynamics.simulation.run"], "ADAPTIVE_MAX_STEP", 0.01)  # the default output step
    ending_on_rows = dynamics.simulate(wheelset, integrator="rosenbrock", **run)
    assert long_steps.attrs["time_step"] > 0.01 > ending_on_rows.attrs["time_step"]
    for name in ("lateral_displacement", "normal_force", "creep_force_y", "lateral_force"):
        long_error, row_error = (float(np.abs(r[name] - reference[name]).max()) for r in (long_steps, ending_on_rows))
        assert long_error <= row_error, name


def test_hermite_interpolation_is_exact_for_a_cubic():
    # The interpolant of the values and slopes at both ends of a step reproduces a cubic.
    def cubic(t):
        return np.array([1.0 - 2.0 * t + 0.5 * t**2 + 3.0 * t**3, 4.0 * t**3 - t])

    def slope(t):
        return np.array([-2.0 + t + 9.0 * t**2, 12.0 * t**2 - 1.0])

    t, h = 0.3, 0.7
    out = np.empty(2)
    for theta in (0.0, 0.25, 0.5, 0.9, 1.0):
        integrate._hermite(cubic(t), slope(t), cubic(t + h), slope(t + h), h, theta, out)
        np.testing.assert_allclose(out, cubic(t + theta * h), rtol=1e-13, atol=1e-13)


def test_the_rosenbrock_tableau_is_a_w_method_of_order_3_with_an_order_2_embedding():
    # ROS34PW2 (Rang & Angermann 2005) keeps order 3 (its embedded solution order 2) for any
    # matrix in place of the Jacobian: integrate a damped, forced pendulum with the kernel's
    # coefficients, taking the Jacobian exactly, as zero and as an unrelated matrix; halving
    # the step must divide the global error by about 8 (4 for the embedded solution).
    def f(t, y):
        return np.array([y[1], -np.sin(y[0]) - 0.3 * y[1] + 0.1 * np.cos(t)])

    jacobians = {
        "exact": lambda t, y: np.array([[0.0, 1.0], [-np.cos(y[0]), -0.3]]),
        "zero": lambda t, y: np.zeros((2, 2)),
        "unrelated": lambda t, y: np.array([[-5.0, 2.0], [1.0, -3.0]]),
    }

    def solve(h, jacobian, weights):
        t, y = 0.0, np.array([1.0, 0.0])
        for _ in range(round(2.0 / h)):
            matrix = jacobian(t, y)
            system = np.eye(2) - h * integrate._RW_GAMMA * matrix
            ks = []
            for i in range(4):
                stage = y + sum(integrate._RW_ALPHA[i, j] * ks[j] for j in range(i))
                coupled = sum((integrate._RW_GAMMAS[i, j] * ks[j] for j in range(i)), np.zeros(2))
                rhs = h * f(t + integrate._RW_C[i] * h, stage) + h * matrix @ coupled
                ks.append(np.linalg.solve(system, rhs))
            y = y + sum(w * k for w, k in zip(weights, ks, strict=True))
            t += h
        return y

    exact = scipy.integrate.solve_ivp(f, (0.0, 2.0), [1.0, 0.0], method="DOP853", rtol=1e-13, atol=1e-13).y[:, -1]
    for name, jacobian in jacobians.items():
        for weights, order in ((integrate._RW_B, 3), (integrate._RW_B_HAT, 2)):
            errors = [np.abs(solve(h, jacobian, weights) - exact).max() for h in (0.025, 0.0125)]
            assert np.log2(errors[0] / errors[1]) == pytest.approx(order, abs=0.2), name


def test_the_bogie_runs_adaptive_as_close_to_the_reference_with_fewer_evaluations(table):
    # "auto" takes "switching" for the bogie: its ROS34PW2 steps at the Rosenbrock method's
    # 2e-7, chosen when it was the default: over 2 s at 30, 50 and 60 m/s that stayed within
    # half RK4's error of the reference (0.057, 0.46, 1.25 um against 0.107, 1.19, 2.71); 3e-7
    # and 4e-7 met RK4's error too, but not reliably: how close an adaptive run ends is
    # erratic in the tolerance (a change of rounding in the creep law moved 3e-7's 50 m/s
    # error from 0.66 to 1.35 um). Over these 10 s at 50 m/s, as the motion settles,
    # "switching" takes 8 558 evaluations against RK4's 40 001 (0.084 against 1.19 um). What
    # must hold is why "auto" picks it.
    bogie = dynamics.presets.bogie("manchester-1", table)
    adaptive, fixed, adaptive_error, fixed_error = _auto_against_rk4(bogie, duration=10.0)
    assert adaptive_error <= fixed_error
    assert adaptive.attrs["evaluations"] < 0.5 * fixed.attrs["evaluations"]


def test_critical_speed_ramps_take_rk23_where_a_bogie_hunts(table):
    # On the hunting cycle at 60 m/s RK23 takes fewer evaluations per simulated second than the
    # Rosenbrock method (docs/validation.md, "Integration"): the ramps, which hunt, run
    # with RK23. Checked here over 1 s of hunting from 3 mm.
    bogie = dynamics.presets.bogie("manchester-1", table)
    run = dict(speed=60.0, duration=1.0, initial=START)
    rk23, rosenbrock = (dynamics.simulate(bogie, integrator=name, **run) for name in ("rk23", "rosenbrock"))
    assert rk23.attrs["evaluations"] < rosenbrock.attrs["evaluations"]
    assert bogie.description.ramp_integrator == "rk23"


def test_the_bogie_switches_from_rk23_in_its_transient_to_rosenbrock_once_it_settles(table):
    # From 3 mm at 50 m/s the wheelsets swing through the contact jumps near 0.23 mm for about
    # 2 s; steps there are set by accuracy at well under RK23's stability limit for the spin
    # modes (about 2.5 / 950 s-1), where its explicit steps cost 3 evaluations and ROS34PW2's 4
    # and a Jacobian. Once the motion settles the steps grow until the spin modes would bound
    # RK23's. "switching" must take each where it is cheaper: fewer evaluations than either
    # alone, with both kinds of step, and as close to RK4 at 0.25 ms as RK4 at its own step.
    # Measured over these 4 s: 7 418 evaluations (1 898 of 2 097 steps explicit) against
    # RK23's 9 430 and ROS34PW2's 14 703; 0.084 um from the reference, RK4 at its step 1.19 um.
    bogie = dynamics.presets.bogie("manchester-1", table)
    run = dict(speed=50.0, duration=4.0, initial=START)
    reference = dynamics.simulate(bogie, dt=2.5e-4, **run)
    switching, rk23, rosenbrock, rk4 = (
        dynamics.simulate(bogie, integrator=name, **run) for name in ("switching", "rk23", "rosenbrock", "rk4")
    )
    assert 0 < switching.attrs["explicit_steps"] < switching.attrs["steps"]
    assert switching.attrs["evaluations"] < min(rk23.attrs["evaluations"], rosenbrock.attrs["evaluations"])
    assert _lateral_error(switching, reference) <= _lateral_error(rk4, reference)
    assert rk23.attrs["explicit_steps"] == rk23.attrs["steps"] and rosenbrock.attrs["explicit_steps"] == 0


@pytest.mark.parametrize("speed", [50.0, 120.0])
def test_the_spectral_radius_of_the_bogies_linearisation_is_its_spin_modes_rate(table, speed):
    # At 120 m/s the spin mode (rates fall as 1 / V) is only 1.26 times the hunting mode's
    # magnitude: power iteration converges slowest there.
    matrix = dynamics.jacobian(dynamics.presets.bogie("manchester-1", table), speed)
    expected = np.abs(np.linalg.eigvals(matrix)).max()
    n = matrix.shape[0]
    assert integrate.spectral_radius(matrix, np.empty(n), np.empty(n)) == pytest.approx(expected, rel=1e-3)


def test_the_spectral_radius_is_the_largest_eigenvalue_magnitude():
    # Power iteration against LAPACK's eigenvalues, on a matrix shaped like a model's Jacobian:
    # a fast real mode (the spin) well apart from slower complex pairs.
    rng = np.random.default_rng(1)
    basis = rng.normal(size=(6, 6))
    blocks = np.zeros((6, 6))
    blocks[0, 0] = -950.0
    blocks[1:3, 1:3] = [[-79.0, 277.0], [-277.0, -79.0]]
    blocks[3:5, 3:5] = [[-20.0, 60.0], [-60.0, -20.0]]
    blocks[5, 5] = -5.0
    matrix = basis @ blocks @ np.linalg.inv(basis)
    expected = np.abs(np.linalg.eigvals(matrix)).max()
    assert integrate.spectral_radius(matrix, np.empty(6), np.empty(6)) == pytest.approx(expected, rel=1e-6)


def test_the_explicit_steps_stiffness_estimate_is_h_times_the_rate_of_a_linear_mode():
    # For x' = lambda x the stages' derivatives are lambda times their points, so the estimate
    # |f(x_new) - f(x_3)| / |x_new - x_3| is |lambda| whatever the step.
    rate, h, x = -950.0, 1e-3, np.array([2e-3])
    vectors = np.zeros((8, 1))
    k1 = rate * x
    k2 = rate * (x + 0.5 * h * k1)
    x3 = x + 0.75 * h * k2
    k3 = rate * x3
    x_new = x + h * (2 / 9 * k1 + 1 / 3 * k2 + 4 / 9 * k3)
    vectors[0], vectors[2], vectors[3], vectors[4], vectors[1] = k1, k2, k3, x3, rate * x_new
    assert integrate._bs_stiffness(x_new, h, vectors, np.ones(1)) == pytest.approx(h * abs(rate), rel=1e-12)


@pytest.mark.parametrize("integrator", ["rk23", "rosenbrock", "switching"])
def test_the_adaptive_error_falls_with_the_tolerance(wheelset, integrator):
    # At 20 m/s the step is set by accuracy, not stability: a tighter tolerance costs more
    # evaluations and must give a closer solution (measured from 1e-6 to 1e-7: 0.035 to
    # 0.0067 um with rk23, 0.156 to 0.012 um with rosenbrock).
    run = dict(speed=20.0, duration=1.0, initial=START)
    reference = dynamics.simulate(wheelset, dt=2.5e-4, **run)
    loose, tight = (dynamics.simulate(wheelset, integrator=integrator, tolerance=tol, **run) for tol in (1e-6, 1e-7))
    assert _lateral_error(tight, reference) < _lateral_error(loose, reference)
    assert tight.attrs["evaluations"] > loose.attrs["evaluations"]


@pytest.mark.parametrize("integrator", ["rk23", "rosenbrock", "switching"])
def test_the_adaptive_run_of_a_bogie_keeps_its_rows_and_stops_where_it_leaves_the_table(table, integrator):
    # The left-table case of test_bogie (a leading wheelset thrown at its flange at 2 m/s),
    # adaptive: the steps shorten onto the flange, the rows stay on the output times, and the
    # run stops with the event and everything before it.
    bogie = dynamics.presets.bogie("manchester-1", table)
    initial = {"lateral_displacement_0": 0.008, "lateral_velocity_0": 2.0}
    result = dynamics.simulate(bogie, speed=30.0, duration=2.0, initial=initial, integrator=integrator,
                               output_step=0.005)  # fmt: skip
    assert result.attrs["event"] == "left_table" and 0.0 <= result.attrs["event_time"] < 2.0
    times = result["time"].values
    np.testing.assert_allclose(times, 0.005 * np.arange(times.size), rtol=0, atol=1e-12)
    assert times[-1] <= result.attrs["event_time"]
    assert np.isfinite(result["lateral_displacement"]).all() and np.isfinite(result["normal_force"]).all()


def test_integrator_options_are_checked(wheelset):
    run = dict(speed=30.0, duration=0.1)
    with pytest.raises(ValueError, match="unknown integrator 'euler'; choose one of auto, rk4, rk23, rosenbrock"):
        dynamics.simulate(wheelset, integrator="euler", **run)
    for integrator in ("rk23", "rosenbrock", "switching"):
        with pytest.raises(ValueError, match=f"dt is the rk4 step; the {integrator} integrator sizes its steps"):
            dynamics.simulate(wheelset, integrator=integrator, dt=1e-3, **run)
        with pytest.raises(ValueError, match="tolerance must be > 0, got 0.0"):
            dynamics.simulate(wheelset, integrator=integrator, tolerance=0.0, **run)
    # dt given: "auto" takes RK4 at that step
    assert dynamics.simulate(wheelset, dt=1e-3, **run).attrs["integrator"] == "rk4"


@pytest.mark.parametrize("integrator", ["rk4", "rk23", "rosenbrock", "switching"])
def test_a_run_is_the_same_bit_for_bit_with_and_without_its_progress_bar(table, integrator, capsys):
    # The bar follows the rows the kernel writes from another thread; the integration itself is
    # one kernel call either way (it used to run in chunks with the bar, each restarting the
    # adaptive step: Y/Q 10.508 against 10.841 on a derailing run).
    bogie = dynamics.presets.bogie("manchester-1", table)
    track = dynamics.Track([dynamics.Straight(20.0), dynamics.Curve(radius=300.0, length=100.0, cant=0.1,
                                                                    transition=30.0)])  # fmt: skip
    run = dict(speed=20.0, duration=4.0, integrator=integrator, initial=START)
    quiet, shown = (dynamics.simulate(bogie, track, progress=bar, **run) for bar in (False, True))
    assert "simulated" in capsys.readouterr().err  # the bar was drawn
    for name in quiet.data_vars:
        np.testing.assert_array_equal(shown[name].values, quiet[name].values, err_msg=name)
    assert shown.attrs.keys() == quiet.attrs.keys()
    for key, value in quiet.attrs.items():  # NaN where there was no event
        assert shown.attrs[key] == value or (value != value and shown.attrs[key] != shown.attrs[key]), key
