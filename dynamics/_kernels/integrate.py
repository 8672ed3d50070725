"""Fixed-step classical Runge-Kutta (RK4) integration of a vehicle model (numba kernel).

Why RK4 with a fixed step: the creep forces make the models stiff in a simple way: their
fastest modes are real and damped, with rates of order ``f22 / (m V)`` and ``f11 r0^2 /
(I_y V)`` (a few thousand s-1 at low speed), and no state is algebraic. RK4's stability
interval on the negative real axis (-2.78) covers them with a step chosen from the model's
linearisation (``dynamics.simulate`` picks it, capped at 1 ms: the contact's kinks at jumps
and two-point zones, not stability, set the accuracy), and where the contact is laterally
stiff a step is split into sub-steps. A fixed step also gives reproducible, evenly sampled
output and no step-size chatter at contact jumps.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit, jit_borrowing
from .models import EVENT_DIVERGED, EVENT_NADAL, EVENT_NONE, N_WHEELSET, right_hand_side
from .wheelset_forces import W_FLANGE_ANGLE, W_LATERAL, W_VERTICAL


@jit_borrowing
def _stage(model, t, x, dx, s0, v0, t0, acceleration, out_candidates, out_wheels):
    tau = t - t0
    speed = v0 + acceleration * tau
    s = s0 + v0 * tau + 0.5 * acceleration * tau * tau
    return right_hand_side(model, t, x, dx, s, speed, acceleration, out_candidates, out_wheels)


@jit_borrowing
def _rk4_step(model, t, x, h, s0, v0, t0, acceleration, k1, k2, k3, k4, trial, candidates, wheels, k1_known):
    """One classical RK4 step of ``h`` from ``(t, x)``, ``x`` updated in place; returns an ``EVENT_*`` code.

    ``k1_known``: ``k1`` already holds the derivative at ``(t, x)`` (a recorded row's).
    """
    n = x.size
    # k_j = f(t + c_j h, x + a_j h k_(j-1)) with c = a = (0, 1/2, 1/2, 1)
    for stage, (fraction, previous, slope) in enumerate(((0.0, k1, k1), (0.5, k1, k2), (0.5, k2, k3), (1.0, k3, k4))):
        if stage == 0 and k1_known:
            continue
        for i in range(n):
            trial[i] = x[i] + fraction * h * previous[i] if stage > 0 else x[i]
        code = _stage(model, t + fraction * h, trial, slope, s0, v0, t0, acceleration, candidates, wheels)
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
def run(
    model, x, t0, s0, v0, acceleration, dt, n_steps, substeps, substeps_start, substeps_width, record_every,
    flange_angle, nadal_limits, stop_at_nadal, out_time, out_state, out_candidates, out_wheels, out_nadal_time,
):  # fmt: skip
    """Integrate ``n_steps`` RK4 steps of ``dt`` from state ``x`` (updated in place) at time ``t0``.

    ``model`` is the tuple :func:`dynamics._kernels.models.right_hand_side` takes. The speed
    is ``v0 + acceleration (t - t0)`` and the distance ``s0 + ...`` accordingly. Where the
    contact is laterally stiff (two-point contact, the flange) a step is taken as several
    sub-steps: ``substeps`` (int array) gives their number per bin of a wheelset's lateral
    displacement (:func:`_substeps_needed`); a step that ends where more are needed than it
    took is taken again with those. Every ``record_every`` steps (and at the start) the
    time, state and contact details go into the next row of the ``out_*`` arrays. A wheel
    whose loaded contact is steeper than ``flange_angle`` flanges; its Y/Q above Nadal's limit
    ``nadal_limits[side]`` (checked at the recorded rows) sets ``out_nadal_time[0]`` the first
    time (if it is NaN) and stops the run when ``stop_at_nadal`` (the row is kept).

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
    k1, k2, k3, k4, trial = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    candidates, wheels = np.empty_like(out_candidates[0]), np.empty_like(out_wheels[0])  # between records
    start = np.empty(n)  # the state at the start of a step, to take it again
    rows = 0
    wheelsets = out_wheels.shape[1]
    for step in range(n_steps + 1):
        t = t0 + step * dt
        if step % record_every == 0:
            code = _stage(model, t, x, k1, s0, v0, t0, acceleration, out_candidates[rows], out_wheels[rows])
            out_time[rows] = t
            out_state[rows] = x
            rows += 1
            if code != EVENT_NONE:
                return rows, code, t
            for w in range(wheelsets):
                for side in range(2):
                    wheel = out_wheels[rows - 1, w, side]
                    if wheel[W_FLANGE_ANGLE] > flange_angle and wheel[W_VERTICAL] > 0.0:
                        ratio = wheel[W_LATERAL] / wheel[W_VERTICAL]
                        if ratio > nadal_limits[side]:
                            if math.isnan(out_nadal_time[0]):
                                out_nadal_time[0] = t
                            if stop_at_nadal:
                                return rows, EVENT_NADAL, t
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
                code = _rk4_step(model, t + part * h, x, h, s0, v0, t0, acceleration, k1, k2, k3, k4, trial,
                                 candidates, wheels, recorded and attempt == 0 and part == 0)  # fmt: skip
                if code != EVENT_NONE:
                    return rows, code, t + (part + 1) * h
            needed = _substeps_needed(x, wheelsets, substeps, substeps_start, substeps_width)
            if needed <= parts:
                break
            x[:] = start
            parts = needed
    return rows, EVENT_NONE, math.nan
