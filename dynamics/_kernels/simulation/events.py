"""Wheel unloading and flange climb, watched at a run's output rows (numba kernels).

The integrators (:mod:`dynamics._kernels.simulation.integrate`) call :func:`watch_row` on every output
row they write, in order:

- **wheel unloading**: a wheel's vertical force Q below ``limits[UNLOADING_LOAD]`` [N] at
  every row over at least ``limits[UNLOADING_TIME]`` [s];
- **flange climb**: a wheel's mean Y/Q over the rows of the last ``limits[CLIMB_WINDOW]``
  metres of track above Nadal's limit of its side (``limits[NADAL_LEFT + side]``), once the
  run has covered that length; a row where the wheel carries no load counts 0, as in the
  result's ``y_over_q_2m``.

The first occurrence of each per wheel goes into ``out_events``; one whose ``stop_on`` entry
is set ends the run there.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._jit import jit_borrowing
from ..vehicles.models import EVENT_FLANGE_CLIMB, EVENT_NONE, EVENT_WHEEL_UNLOADING
from ..vehicles.wheelset_forces import W_LATERAL, W_VERTICAL

#: Entries of :func:`watch_row`'s ``limits``: the unloading load [N] and time [s], the climb
#: window [m], Nadal's limit of the left and the right wheels [1].
UNLOADING_LOAD, UNLOADING_TIME, CLIMB_WINDOW, NADAL_LEFT, NADAL_RIGHT = range(5)
#: The watched events, in the order of ``out_events``' and ``stop_on``'s first axis.
WATCHED = (EVENT_WHEEL_UNLOADING, EVENT_FLANGE_CLIMB)
#: Fields of an event in ``out_events``: when its criterion was met [s], when the unloading
#: or the climb window began [s], its value (the lowest Q [N], the mean Y/Q [1]) and its limit.
E_TIME, E_START, E_VALUE, E_LIMIT = range(4)
N_EVENT_FIELDS = 4


class Ramp(NamedTuple):
    """A run's motion along the track: at time ``t0`` [s] it is at ``s0`` [m] at speed ``v0`` [m s-1].

    The speed changes at ``acceleration`` [m s-2]: ``v0 + acceleration (t - t0)``.
    """

    t0: float
    s0: float
    v0: float
    acceleration: float


class Watch(NamedTuple):
    """What :func:`watch_row` watches for, and the flag that stops a run."""

    limits: np.ndarray  # (5,) UNLOADING_LOAD ... NADAL_RIGHT
    stop_on: np.ndarray  # (2,) which of WATCHED end the run
    unloading: np.ndarray  # (W, 2, 2) per wheel: when its current unloading began (NaN while loaded), its lowest load
    stop: np.ndarray  # (1,) int64, set (by another thread) to end the run at its next row


class Records(NamedTuple):
    """A run's output rows, filled in order by the integrators."""

    time: np.ndarray  # (rows,) [s]
    state: np.ndarray  # (rows, n)
    candidates: np.ndarray  # (rows, W, 2, K, N_CANDIDATE_FIELDS)
    wheels: np.ndarray  # (rows, W, 2, N_WHEEL_FIELDS)
    events: np.ndarray  # (2, W, 2, N_EVENT_FIELDS): each watched event's first occurrence per wheel, NaN before
    counts: np.ndarray  # (3,) int64: right-hand-side evaluations, steps kept, steps rejected


@jit_borrowing
def distance(t, ramp):
    """Distance along the track at time ``t`` [s] of a run moving as ``ramp`` (:class:`Ramp`). [m]"""
    tau = t - ramp.t0
    return ramp.s0 + ramp.v0 * tau + 0.5 * ramp.acceleration * tau * tau


@jit_borrowing
def _record(out_event, t, start, value, limit):
    if math.isnan(out_event[E_TIME]):
        out_event[E_TIME], out_event[E_START], out_event[E_VALUE], out_event[E_LIMIT] = t, start, value, limit


@jit_borrowing
def watch_row(row, records, ramp, watch):
    """Watch output row ``row`` of ``records`` (all rows before it written and watched) for the two events.

    ``records``: the run's :class:`Records` (its time and wheel rows are read, its ``events``
    receive each event's first occurrence per wheel); ``ramp``: the run's :class:`Ramp`;
    ``watch``: the :class:`Watch` (its ``unloading`` keeps each wheel's current unloading).

    Returns
    -------
    int
        The ``EVENT_*`` code that ends the run at this row, else ``EVENT_NONE``.
    """
    out_time, out_wheels, out_events = records.time, records.wheels, records.events
    limits, stop_on, unloading = watch.limits, watch.stop_on, watch.unloading
    t = out_time[row]
    here = distance(t, ramp)
    window_start = here - limits[CLIMB_WINDOW]
    window_full = distance(out_time[0], ramp) <= window_start  # the run covered a window
    ends = EVENT_NONE
    for w in range(out_wheels.shape[1]):
        for side in range(2):
            load = out_wheels[row, w, side, W_VERTICAL]
            since = unloading[w, side]
            if load < limits[UNLOADING_LOAD]:
                if math.isnan(since[0]):
                    since[0], since[1] = t, load
                since[1] = min(since[1], load)
                if t - since[0] >= limits[UNLOADING_TIME] * (1.0 - 1e-9):
                    _record(out_events[0, w, side], t, since[0], since[1], limits[UNLOADING_LOAD])
                    if stop_on[0] and ends == EVENT_NONE:
                        ends = EVENT_WHEEL_UNLOADING
            else:
                since[0] = math.nan
            total, count, first = 0.0, 0, row
            for j in range(row, -1, -1):
                if distance(out_time[j], ramp) < window_start:
                    break
                vertical = out_wheels[j, w, side, W_VERTICAL]
                if vertical > 0.0:
                    total += out_wheels[j, w, side, W_LATERAL] / vertical
                count += 1
                first = j
            mean = total / count
            limit = limits[NADAL_LEFT + side]
            if window_full and mean > limit:
                _record(out_events[1, w, side], t, out_time[first], mean, limit)
                if stop_on[1] and ends == EVENT_NONE:
                    ends = EVENT_FLANGE_CLIMB
    return ends
