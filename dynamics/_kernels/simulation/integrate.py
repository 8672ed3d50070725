"""Integration of a vehicle model (numba kernels): fixed-step RK4 and two adaptive methods.

:func:`run`, the classical Runge-Kutta method at a fixed step: the creep forces make the
models stiff in a simple way: their fastest modes are real and damped, with rates of order
``f22 / (m V)`` and ``f11 r0^2 / (I_y V)`` (a few thousand s-1 at low speed), and no state
is algebraic. RK4's stability interval on the negative real axis (-2.78) covers them with a
step chosen from the model's linearisation (``dynamics.simulate`` picks it, capped at 1 ms:
the contact's kinks at jumps and two-point zones, not stability, set the accuracy), and
where the contact is laterally stiff a step is split into sub-steps. A fixed step gives
reproducible, evenly sampled output and no step-size chatter at contact jumps.

:func:`run_adaptive`, with error control and a PI step controller, by one of two methods or
by both in turn:

- the Bogacki-Shampine 3(2) pair (explicit; the articulated bogie's default in
  ``dynamics.simulate``, and the bogies' in the critical-speed ramps).
  A lone wheelset's step with it is bounded by its spin mode's stability, not by accuracy;
  a bogie's steps follow the accuracy its tolerance asks for;
- ROS34PW2 (Rang & Angermann 2005), a Rosenbrock-W method of order 3 with an embedded
  order-2 solution: each stage solves a
  linear system with ``I - gamma h J``, where ``J`` is a finite-difference Jacobian of the
  whole state kept for :data:`JACOBIAN_STEPS` steps. A W-method keeps its order for any
  ``J``; a rejected step is retried shorter with the same ``J``, and a second rejection
  running (where an old ``J`` no longer matches the model's stiffness) computes it again.
  The spin mode no longer bounds the step: over 10 s at 50 m/s a wheelset's mean step is
  23 ms, against 2.6 ms with RK23;
- :data:`SWITCHING` (the default of the lone wheelset and the bogie): Bogacki-Shampine steps
  where the step is short against the spin modes' time scale, ROS34PW2 steps where they
  would bound it (:data:`STIFF_LIMITS`), as codes for non-stiff and stiff problems switch
  (LSODA: Petzold 1983, SIAM J. Sci. Stat. Comput. 4, 136-148; the explicit steps' stiffness
  estimate: Hairer & Wanner, Solving ODEs II, IV.2). A transient through the contact jumps
  and a hunting cycle need steps of about 0.5 ms for accuracy, where an explicit step costs
  3 evaluations and ROS34PW2's 4 with a Jacobian every few steps; once the motion settles
  the implicit steps grow to tens of milliseconds.

:func:`run_adaptive` takes the method's code (:data:`BOGACKI_SHAMPINE`, :data:`ROSENBROCK`,
:data:`SWITCHING`) rather than its step function, which numba's on-disk cache could not key on.

Measurements: ``docs/validation.md``, "Integration".
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._jit import jit, jit_borrowing
from ..vehicles.models import EVENT_DIVERGED, EVENT_INTERRUPTED, EVENT_NONE, N_WHEELSET, right_hand_side
from .events import distance, watch_row


class AdaptiveControl(NamedTuple):
    """An adaptive method and its error control (:func:`run_adaptive`)."""

    method: int  # BOGACKI_SHAMPINE, ROSENBROCK or SWITCHING
    scale: np.ndarray  # (n,) the local error per step allowed in each state
    perturbation: np.ndarray  # (n,) the forward-difference step of each state in the Jacobian
    explicit_scale: np.ndarray  # (n,) the error allowed in Bogacki-Shampine steps (``scale`` but in SWITCHING)


class AdaptiveWork(NamedTuple):
    """Work arrays of the adaptive steps (:func:`rosenbrock_step` says what each holds)."""

    # vectors (8, n), matrices (2, n, n), pivots (n,) int64, jacobian_state (2,) int64,
    # stiffness (1,): the spectral radius of the last Jacobian [s-1] (0 before the first)

    vectors: np.ndarray
    matrices: np.ndarray
    pivots: np.ndarray
    jacobian_state: np.ndarray
    stiffness: np.ndarray


@jit_borrowing
def _stage(model, t, x, dx, ramp, out_candidates, out_wheels):
    """The right-hand side at time ``t`` of a run moving as ``ramp`` (``events.Ramp``)."""
    speed = ramp.v0 + ramp.acceleration * (t - ramp.t0)
    return right_hand_side(model, t, x, dx, distance(t, ramp), speed, ramp.acceleration, out_candidates, out_wheels)


@jit_borrowing
def _rk4_step(model, t, x, h, ramp, stages, candidates, wheels, k1_known):
    """One classical RK4 step of ``h`` from ``(t, x)``, ``x`` updated in place; returns an ``EVENT_*`` code.

    ``stages``: the work vectors ``(k1, k2, k3, k4, trial)``; ``k1_known``: ``k1`` already
    holds the derivative at ``(t, x)`` (a recorded row's).
    """
    k1, k2, k3, k4, trial = stages
    n = x.size
    # k_j = f(t + c_j h, x + a_j h k_(j-1)) with c = a = (0, 1/2, 1/2, 1)
    for stage, (fraction, previous, slope) in enumerate(((0.0, k1, k1), (0.5, k1, k2), (0.5, k2, k3), (1.0, k3, k4))):
        if stage == 0 and k1_known:
            continue
        for i in range(n):
            trial[i] = x[i] + fraction * h * previous[i] if stage > 0 else x[i]
        code = _stage(model, t + fraction * h, trial, slope, ramp, candidates, wheels)
        if code != EVENT_NONE:
            return code
    finite = True
    for i in range(n):
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        finite = finite and math.isfinite(x[i])
    return EVENT_NONE if finite else EVENT_DIVERGED


@jit_borrowing
def _substeps_needed(x, wheelsets, substeps, substeps_start, substeps_width):
    """Sub-steps a step needs at state ``x``, the largest over the wheelsets.

    ``substeps`` holds the need per bin of lateral displacement, from ``substeps_start`` [m]
    in bins ``substeps_width`` [m] wide.
    """
    needed = 1
    for w in range(wheelsets):
        index = int((x[w * N_WHEELSET] - substeps_start) / substeps_width)
        index = min(max(index, 0), substeps.size - 1)
        needed = max(needed, substeps[index])
    return needed


@jit
def run(model, x, ramp, dt, n_steps, substeps, substeps_start, substeps_width, record_every, watch, records):
    """Integrate ``n_steps`` RK4 steps of ``dt`` from state ``x`` (updated in place) at time ``ramp.t0``.

    ``model`` is the :class:`ModelInputs` :func:`dynamics._kernels.vehicles.models.right_hand_side`
    takes; the run moves as ``ramp`` (``events.Ramp``). Where the
    contact is laterally stiff (two-point contact, the flange) a step is taken as several
    sub-steps: ``substeps`` (int array) gives their number per bin of a wheelset's lateral
    displacement (:func:`_substeps_needed`); a step that ends where more are needed than it
    took is taken again with those. Every ``record_every`` steps (and at the start) the
    time, state and contact details go into the next row of ``records`` (``events.Records``),
    and the row is watched for wheel unloading and flange climb
    (:func:`dynamics._kernels.simulation.events.watch_row` with ``watch``); an event that
    ends the run keeps its row. ``watch.stop[0]`` set (by another thread) ends the run at the
    next row with ``EVENT_INTERRUPTED``. ``records.counts`` gains the right-hand side's
    evaluations and the steps taken (sub-steps counted; a step taken again counts again).

    Returns
    -------
    rows : int
        Rows written.
    event : int
        ``EVENT_*`` code that stopped the run (``EVENT_NONE`` if it ran to the end).
    event_time : float
        Time of the event [s] (NaN without one).
    """
    n = x.size
    out_time, out_state, out_candidates, out_wheels, out_counts = (records.time, records.state, records.candidates,
                                                                   records.wheels, records.counts)  # fmt: skip
    stages = (np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n))  # k1, k2, k3, k4, trial
    k1 = stages[0]
    candidates, wheels = np.empty_like(out_candidates[0]), np.empty_like(out_wheels[0])  # between records
    start = np.empty(n)  # the state at the start of a step, to take it again
    rows = 0
    wheelsets = out_wheels.shape[1]
    for step in range(n_steps + 1):
        t = ramp.t0 + step * dt
        if step % record_every == 0:
            code = _stage(model, t, x, k1, ramp, out_candidates[rows], out_wheels[rows])
            out_counts[0] += 1
            out_time[rows] = t
            out_state[rows] = x
            rows += 1
            if code != EVENT_NONE:
                return rows, code, t
            code = watch_row(rows - 1, records, ramp, watch)
            if code == EVENT_NONE and watch.stop[0] != 0:
                code = EVENT_INTERRUPTED
            if code != EVENT_NONE:
                return rows, code, t
            if rows == out_time.size:
                break
        if step == n_steps:
            break
        start[:] = x
        parts = _substeps_needed(x, wheelsets, substeps, substeps_start, substeps_width)
        recorded = step % record_every == 0  # the record's evaluation left the derivative at (t, x) in k1
        for attempt in range(2):  # a second time with more sub-steps if the step ended where they are needed
            h = dt / parts
            for part in range(parts):
                k1_known = recorded and attempt == 0 and part == 0
                code = _rk4_step(model, t + part * h, x, h, ramp, stages, candidates, wheels, k1_known)
                out_counts[0] += 3 if k1_known else 4
                out_counts[1] += 1
                if code != EVENT_NONE:
                    return rows, code, t + (part + 1) * h
            needed = _substeps_needed(x, wheelsets, substeps, substeps_start, substeps_width)
            if needed <= parts:
                break
            x[:] = start
            parts = needed
    return rows, EVENT_NONE, math.nan


# Bogacki-Shampine 3(2) pair: nodes, the third-order weights, and the weights of the error
# estimate (third- less second-order solution); its fourth stage is the next step's first.
_BS_C2, _BS_C3 = 0.5, 0.75
_BS_B1, _BS_B2, _BS_B3 = 2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0
_BS_E1, _BS_E2, _BS_E3, _BS_E4 = -5.0 / 72.0, 1.0 / 12.0, 1.0 / 9.0, -1.0 / 8.0
#: Step growth and shrink per step, and the safety factor on the error's estimate of the step.
_GROW, _SHRINK, _SAFETY = 5.0, 0.2, 0.9
#: PI controller exponents of this step's and the previous step's error (Gustafsson: 0.7/k
#: and 0.4/k, k = 3 for an error estimate of order 2).
_PI_ERROR, _PI_PREVIOUS = 0.7 / 3.0, 0.4 / 3.0


@jit_borrowing
def bs_step(model, t, x, h, ramp, scale, vectors, x_new, candidates, wheels):
    """One Bogacki-Shampine step of ``h`` from ``(t, x)`` into ``x_new`` (a step of :func:`run_adaptive`).

    ``vectors`` (8, n): row 0 holds f(t, x) on entry; row 1 receives f(t + h, x_new), with
    the contact details in ``candidates``, ``wheels``; rows 2-4 are work space.

    Returns
    -------
    code : int
        ``EVENT_*`` code of the first stage that did not evaluate (``EVENT_NONE`` if all did).
    error : float
        Largest estimated local error of a state relative to its ``scale`` (accept if <= 1;
        inf if a stage failed, NaN or inf if the stages were not finite).
    evaluations : int
        Right-hand sides evaluated (3, fewer if one failed).
    """
    n = x.size
    k1, k4, k2, k3, trial = vectors[0], vectors[1], vectors[2], vectors[3], vectors[4]
    for i in range(n):
        trial[i] = x[i] + _BS_C2 * h * k1[i]
    code = _stage(model, t + _BS_C2 * h, trial, k2, ramp, candidates, wheels)
    if code != EVENT_NONE:
        return code, math.inf, 1
    for i in range(n):
        trial[i] = x[i] + _BS_C3 * h * k2[i]
    code = _stage(model, t + _BS_C3 * h, trial, k3, ramp, candidates, wheels)
    if code != EVENT_NONE:
        return code, math.inf, 2
    for i in range(n):
        x_new[i] = x[i] + h * (_BS_B1 * k1[i] + _BS_B2 * k2[i] + _BS_B3 * k3[i])
    code = _stage(model, t + h, x_new, k4, ramp, candidates, wheels)
    if code != EVENT_NONE:
        return code, math.inf, 3
    error = 0.0
    for i in range(n):
        local = h * (_BS_E1 * k1[i] + _BS_E2 * k2[i] + _BS_E3 * k3[i] + _BS_E4 * k4[i])
        error = max(error, abs(local) / scale[i])
    return EVENT_NONE, error, 3


# ROS34PW2 (Rang & Angermann 2005, BIT 45, 761-787, table of ROS34PW2), in the form of Hairer
# & Wanner (Solving ODEs II, IV.7): stage i solves (I - gamma h J) k_i = h f(t + c_i h, x +
# sum_j alpha_ij k_j) + h J sum_j gamma_ij k_j; the step is sum_i b_i k_i, the error
# estimate sum_i (b_i - b_hat_i) k_i (b_hat: the embedded order-2 weights).
_RW_GAMMA = 4.3586652150845900e-1
_RW_ALPHA = np.array([
    [0.0, 0.0, 0.0, 0.0],
    [8.7173304301691801e-1, 0.0, 0.0, 0.0],
    [8.4457060015369423e-1, -1.1299064236484185e-1, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
])  # fmt: skip
_RW_GAMMAS = np.array([
    [0.0, 0.0, 0.0, 0.0],
    [-8.7173304301691801e-1, 0.0, 0.0, 0.0],
    [-9.0338057013044082e-1, 5.4180672388095326e-2, 0.0, 0.0],
    [2.4212380706095346e-1, -1.2232505839045147, 5.4526025533510214e-1, 0.0],
])  # fmt: skip
_RW_B = np.array([2.4212380706095346e-1, -1.2232505839045147, 1.5452602553351020, 4.3586652150845900e-1])
_RW_B_HAT = np.array([3.7810903145819369e-1, -9.6042292212423178e-2, 0.5, 2.1793326075422950e-1])
_RW_C = _RW_ALPHA.sum(axis=1)  # a W-method takes the time derivative's Jacobian column as 0

#: ROS34PW2 keeps its finite-difference Jacobian (one evaluation per state) for this many
#: steps, and through a first rejected step, not a second. Measured over 10 s from a 3 mm offset
#: (with a largest step of 10 ms, before it became 50 ms),
#: evaluations per simulated second at 10 / 20 / 50 / 100 steps: the wheelset at 50 m/s
#: 553 / 515 / 504 / 498, the bogie at 30 m/s 918 / 797 / 708 / 737. [1]
JACOBIAN_STEPS = 50


#: Power iterations of :func:`spectral_radius`. The models' fastest mode is the wheels' spin
#: (real): on the Manchester bogie linearised at 10 to 120 m/s it is 3.8 to 1.26 times the
#: next in magnitude, and 30 iterations find it within 0.1 % (against LAPACK's eigenvalues). [1]
POWER_ITERATIONS = 30


@jit_borrowing
def spectral_radius(a, v, w):
    """The largest eigenvalue magnitude of ``a`` (n, n) by power iteration (``v``, ``w`` (n,): work). [1/unit of a]"""
    n = a.shape[0]
    for i in range(n):
        v[i] = 1.0 / math.sqrt(n)  # a unit vector, as every iterate after it
    norm = 0.0
    for _ in range(POWER_ITERATIONS):
        norm = 0.0
        for i in range(n):
            total = 0.0
            for j in range(n):
                total += a[i, j] * v[j]
            w[i] = total
            norm += total * total
        norm = math.sqrt(norm)  # |a v| with |v| = 1
        if not norm > 0.0 or not math.isfinite(norm):
            return 0.0 if norm == 0.0 else math.inf
        for i in range(n):
            v[i] = w[i] / norm
    return norm


@jit_borrowing
def _bs_stiffness(x_new, h, vectors, scale):
    """``h`` times the local Lipschitz estimate of a Bogacki-Shampine step just taken (Hairer & Wanner II, IV.2).

    ``|f(x_new) - f(x_3)| / |x_new - x_3|`` (``k4``, ``k3``: :func:`bs_step`'s ``vectors[1]``
    and ``vectors[3]``; ``x_3``, the third stage's point, its ``vectors[4]``), in the norm of
    ``scale``: about the step's stiffness ``h rho`` where the stiff modes set the step, less
    where they are at rest.
    """
    k4, k3, x3 = vectors[1], vectors[3], vectors[4]
    rates = moves = 0.0
    for i in range(x_new.size):
        moved = x_new[i] - x3[i]
        rates += ((k4[i] - k3[i]) / scale[i]) ** 2
        moves += (moved / scale[i]) ** 2
    return h * math.sqrt(rates / moves) if moves > 0.0 else 0.0


@jit_borrowing
def _lu_factor(a, pivots):
    """LU factorisation of ``a`` (n, n) in place, with partial pivoting (row swaps in ``pivots``).

    Row by row, each row's multiplier held in a register: LLVM cannot tell the rows of one
    array apart, and indexed by ``a[i, k]`` inside the update loop it reloads the multiplier
    at every element.
    """
    n = a.shape[0]
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[p, k]):
                p = i
        pivots[k] = p
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        pivot_row = a[k]
        for i in range(k + 1, n):
            row = a[i]
            multiplier = row[k] / pivot_row[k]
            row[k] = multiplier
            for j in range(k + 1, n):
                row[j] -= multiplier * pivot_row[j]


@jit_borrowing
def _lu_solve(lu, pivots, b):
    """Solve ``A z = b`` in place in ``b``, with ``lu, pivots`` from :func:`_lu_factor` of ``A``.

    Each row's sum is kept in a register (the same order of operations as updating ``b[i]``
    in place, which LLVM stores and reloads at every term).
    """
    n = b.size
    for k in range(n):
        p = pivots[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for i in range(n):
        row, total = lu[i], b[i]
        for j in range(i):
            total -= row[j] * b[j]
        b[i] = total
    for i in range(n - 1, -1, -1):
        row, total = lu[i], b[i]
        for j in range(i + 1, n):
            total -= row[j] * b[j]
        b[i] = total / row[i]


@jit_borrowing
def rosenbrock_step(model, t, x, h, ramp, control, work, x_new, candidates, wheels):
    """One ROS34PW2 step of ``h`` from ``(t, x)`` into ``x_new`` (a step of :func:`run_adaptive`).

    ``work`` (:class:`AdaptiveWork`): ``vectors`` (8, n) as :func:`bs_step`'s (row 1 receives
    f(t + h, x_new) whenever the step evaluates to finite numbers); ``matrices`` (2, n, n):
    the Jacobian and work space; ``pivots`` (n,) int work space; ``jacobian_state``: the
    steps since the Jacobian was computed, and the steps rejected since the last one kept. It is
    computed first (``control.perturbation[j]``: the difference step of state ``j``) when
    the age reaches :data:`JACOBIAN_STEPS`, and marked for computing again when a stage
    fails or a second step running is rejected (a first rejection retries the step shorter
    with the same Jacobian); ``stiffness`` receives each new Jacobian's spectral radius.
    Returns ``(code, error, evaluations)`` as :func:`bs_step` (the Jacobian's evaluations
    included).
    """
    n = x.size
    vectors, pivots, state = work.vectors, work.pivots, work.jacobian_state
    scale, perturbation = control.scale, control.perturbation
    f, f_new, ks, trial, coupled = vectors[0], vectors[1], vectors[2:6], vectors[6], vectors[7]
    jacobian, lu = work.matrices[0], work.matrices[1]
    evaluations = 0
    if state[0] >= JACOBIAN_STEPS:  # forward differences, column j from x with state j moved by perturbation[j]
        for j in range(n):
            for i in range(n):
                trial[i] = x[i]
            trial[j] += perturbation[j]
            code = _stage(model, t, trial, f_new, ramp, candidates, wheels)
            evaluations += 1
            if code != EVENT_NONE:
                return code, math.inf, evaluations
            for i in range(n):
                jacobian[i, j] = (f_new[i] - f[i]) / perturbation[j]
        state[0] = 0
        work.stiffness[0] = spectral_radius(jacobian, trial, coupled)
    for i in range(n):
        for j in range(n):
            lu[i, j] = (1.0 if i == j else 0.0) - h * _RW_GAMMA * jacobian[i, j]
    _lu_factor(lu, pivots)
    code, error = EVENT_NONE, 0.0
    for stage in range(4):
        k = ks[stage]
        for i in range(n):
            trial[i] = x[i]
            coupled[i] = 0.0
        for j in range(stage):
            alpha, gamma = _RW_ALPHA[stage, j], _RW_GAMMAS[stage, j]
            for i in range(n):
                trial[i] += alpha * ks[j, i]
                coupled[i] += gamma * ks[j, i]
        if stage == 0:
            for i in range(n):
                k[i] = f[i]
        else:
            code = _stage(model, t + _RW_C[stage] * h, trial, k, ramp, candidates, wheels)
            evaluations += 1
            if code != EVENT_NONE:
                break
        for i in range(n):
            total = k[i]
            for j in range(n if stage > 0 else 0):  # the first stage has no coupling
                total += jacobian[i, j] * coupled[j]
            k[i] = h * total
        _lu_solve(lu, pivots, k)
    if code == EVENT_NONE:
        finite = True
        for i in range(n):
            step = local = 0.0
            for stage in range(4):
                step += _RW_B[stage] * ks[stage, i]
                local += (_RW_B[stage] - _RW_B_HAT[stage]) * ks[stage, i]
            x_new[i] = x[i] + step
            error = max(error, abs(local) / scale[i])
            finite = finite and math.isfinite(x_new[i]) and math.isfinite(local)
        if not finite:
            error = math.nan
        if error < math.inf:  # the next step's first stage, and the contact details at x_new
            code = _stage(model, t + h, x_new, f_new, ramp, candidates, wheels)
            evaluations += 1
    if code != EVENT_NONE or not error <= 1.0:
        first_rejection = code == EVENT_NONE and error < math.inf and state[1] == 0
        if state[0] > 0 and not first_rejection:
            state[0] = JACOBIAN_STEPS
        state[1] += 1
        return code, math.inf if code != EVENT_NONE else error, evaluations
    state[0] += 1
    state[1] = 0
    return EVENT_NONE, error, evaluations


@jit_borrowing
def _hermite(x0, f0, x1, f1, h, theta, out):
    """Cubic Hermite interpolation at ``t + theta h`` between ``(x0, f0)`` at t and ``(x1, f1)`` at t + h."""
    a1 = theta * theta * (3.0 - 2.0 * theta)  # weight of x1 (x0 has 1 - a1)
    b0 = theta * (1.0 - theta) * (1.0 - theta) * h
    b1 = -theta * theta * (1.0 - theta) * h
    for i in range(x0.size):
        out[i] = x0[i] + a1 * (x1[i] - x0[i]) + b0 * f0[i] + b1 * f1[i]


#: Codes of the adaptive methods, as :func:`run_adaptive` takes them.
BOGACKI_SHAMPINE, ROSENBROCK, SWITCHING = range(3)
#: :data:`SWITCHING` takes Bogacki-Shampine steps while ``h rho`` stays below
#: ``STIFF_LIMITS[1]`` (its stability interval on the negative real axis reaches 2.51) and
#: ROS34PW2 steps once it exceeds it; it goes back to Bogacki-Shampine once ROS34PW2's steps
#: fall below ``STIFF_LIMITS[0]``; each switch after :data:`SWITCH_STEPS` steps running on
#: the other side of its limit. ``rho``: the spectral radius of the last Jacobian, or the
#: Bogacki-Shampine step's own estimate (:func:`_bs_stiffness`) where larger. [1]
STIFF_LIMITS = (1.0, 2.0)
SWITCH_STEPS = 3


@jit_borrowing
def _adaptive_step(model, t, x, h, ramp, control, implicit, work, x_new, candidates, wheels):
    """:func:`rosenbrock_step` if ``implicit``, else :func:`bs_step` (to ``control.explicit_scale``)."""
    if implicit:
        return rosenbrock_step(model, t, x, h, ramp, control, work, x_new, candidates, wheels)
    return bs_step(model, t, x, h, ramp, control.explicit_scale, work.vectors, x_new, candidates, wheels)


@jit
def run_adaptive(model, x, ramp, h, control, min_step, max_step, record_step, n_records, watch, records):
    """Integrate ``n_records`` record steps of ``record_step`` [s] from ``(ramp.t0, x)`` with an adaptive step.

    ``control.method``: :data:`BOGACKI_SHAMPINE` (:func:`bs_step`), the explicit
    Bogacki-Shampine 3(2) pair, its third-order solution carried on (local extrapolation);
    :data:`ROSENBROCK` (:func:`rosenbrock_step`), ROS34PW2 with a forward-difference Jacobian
    (state ``j`` perturbed by ``control.perturbation[j]``); or :data:`SWITCHING`, the two in
    turn by :data:`STIFF_LIMITS`, starting with ROS34PW2 (its first Jacobian gives the
    stiffness). A step is kept when every state's estimated local error is within its
    ``control.scale`` (the same units as the state; ``control.explicit_scale`` in
    Bogacki-Shampine steps), and the next step is sized from that estimate. A
    step up to ``record_step`` long ends on the next record it reaches; a longer one runs
    past records, which take their
    state from the cubic Hermite interpolant of the step's end states and derivatives (its
    error is of the step's own order) and their contact details from one more evaluation
    there; the call's last step ends on its last record. A step whose stage leaves the table
    or does not evaluate to finite numbers is taken again four times shorter, down to
    ``min_step``; below that the event stops the run. ``h`` is the first step to try [s], at
    most ``max_step``. Records and events as in :func:`run` (row 0 is ``(ramp.t0, x)``);
    ``records.counts`` gains the evaluations (the Jacobian's and the passed records' too), the
    steps kept, the steps rejected and the explicit steps kept.

    Returns
    -------
    rows, event, event_time
        As :func:`run`.
    step : float
        The step to try next [s] (to carry on in another call).
    """
    n = x.size
    out_time, out_state, out_candidates, out_wheels, out_counts = (records.time, records.state, records.candidates,
                                                                   records.wheels, records.counts)  # fmt: skip
    t0 = ramp.t0
    vectors, x_new = np.empty((8, n)), np.empty(n)
    # the Jacobian is computed before the first step (its age starts at JACOBIAN_STEPS)
    work = AdaptiveWork(vectors, np.zeros((2, n, n)), np.empty(n, dtype=np.int64), np.array([JACOBIAN_STEPS, 0]),
                        np.zeros(1))  # fmt: skip
    implicit = control.method != BOGACKI_SHAMPINE  # SWITCHING starts with ROS34PW2: its Jacobian gives rho
    across = 0  # SWITCHING: steps running beyond the current method's limit
    candidates, wheels = np.empty_like(out_candidates[0]), np.empty_like(out_wheels[0])  # between records
    code = _stage(model, t0, x, vectors[0], ramp, out_candidates[0], out_wheels[0])
    out_counts[0] += 1
    out_time[0] = t0
    out_state[0] = x
    if code == EVENT_NONE:
        code = watch_row(0, records, ramp, watch)
    if code != EVENT_NONE:
        return 1, code, t0, h
    t = t0
    previous_error = 1.0
    row = 1  # the next row to record
    while row <= n_records:
        h = min(h, max_step)
        # A step up to a record step long ends on the next record if it reaches it; a longer
        # one runs past records (interpolated below) and ends on the call's last one.
        end_row = row if h <= record_step else n_records
        remaining = t0 + end_row * record_step - t
        ends_on_record = h >= remaining * (1.0 - 1e-9)
        h_step = remaining if ends_on_record else h
        into_c, into_w = (out_candidates[end_row], out_wheels[end_row]) if ends_on_record else (candidates, wheels)
        code, error, evaluations = _adaptive_step(model, t, x, h_step, ramp, control, implicit, work, x_new, into_c,
                                                  into_w)  # fmt: skip
        out_counts[0] += evaluations
        if code != EVENT_NONE or not error < math.inf:  # a stage left the table or did not evaluate
            if h_step <= min_step:
                return row, EVENT_DIVERGED if code == EVENT_NONE else code, t + h_step, h
            h = 0.25 * h_step
            out_counts[2] += 1
            continue
        error = max(error, 1e-10)
        if error > 1.0 and h_step > min_step:
            h = h_step * max(_SHRINK, _SAFETY * error ** (-1.0 / 3.0))
            out_counts[2] += 1
            continue
        # PI control (Gustafsson): the previous step's error damps the step's swings
        factor = min(_GROW, max(_SHRINK, _SAFETY * error**-_PI_ERROR * previous_error**_PI_PREVIOUS))
        previous_error = error
        out_counts[1] += 1
        if not implicit:
            out_counts[3] += 1
        h_next = max(h, h_step * factor) if ends_on_record else h_step * factor  # a step cut short keeps its size
        if control.method == SWITCHING:
            stiffness = min(h_next, max_step) * work.stiffness[0]
            if implicit:
                across = across + 1 if stiffness < STIFF_LIMITS[0] else 0
            else:
                stiffness = max(stiffness, _bs_stiffness(x_new, h_step, vectors, control.explicit_scale))
                across = across + 1 if stiffness > STIFF_LIMITS[1] else 0
            if across >= SWITCH_STEPS:
                implicit, across = not implicit, 0
                if implicit:  # a Jacobian of the state reached
                    work.jacobian_state[0] = JACOBIAN_STEPS
        t_next = t0 + end_row * record_step if ends_on_record else t + h_step
        # Records the step passed: the state from the step's cubic Hermite interpolant, the
        # contact details from one more evaluation there.
        last_passed = end_row - 1 if ends_on_record else n_records
        while row <= last_passed and t0 + row * record_step <= t_next:
            t_record = t0 + row * record_step
            _hermite(x, vectors[0], x_new, vectors[1], h_step, (t_record - t) / h_step, out_state[row])
            code = _stage(model, t_record, out_state[row], vectors[2], ramp, out_candidates[row], out_wheels[row])
            out_counts[0] += 1
            out_time[row] = t_record
            if code == EVENT_NONE:
                code = watch_row(row, records, ramp, watch)
            if code == EVENT_NONE and watch.stop[0] != 0:
                code = EVENT_INTERRUPTED
            row += 1
            if code != EVENT_NONE:
                return row, code, t_record, h
        t = t_next
        x[:] = x_new
        vectors[0] = vectors[1]
        h = h_next
        if ends_on_record:
            out_time[end_row] = t
            out_state[end_row] = x
            row = end_row + 1
            code = watch_row(end_row, records, ramp, watch)
            if code == EVENT_NONE and watch.stop[0] != 0:
                code = EVENT_INTERRUPTED
            if code != EVENT_NONE:
                return row, code, t, h
    return n_records + 1, EVENT_NONE, math.nan, h
