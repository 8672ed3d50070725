"""Time simulation of a vehicle on a track: :func:`simulate` -> ``xarray.Dataset``.

The run integrates the model's equations (:mod:`dynamics._kernels.vehicles.models`) with fixed-step
RK4, the adaptive Bogacki-Shampine pair, the adaptive Rosenbrock-W method ROS34PW2 or the two
in turn (:mod:`dynamics._kernels.simulation.integrate`, which says when each) and records positions, contact
forces per wheel and candidate, creepages, Y/Q with its 2 m sliding mean and Nadal's limit,
the track-shift force, flange contact, wear number and dissipated power. It watches its
output rows for wheel unloading and flange climb (:mod:`dynamics._kernels.simulation.events`): each is
reported, and ends the run where asked (``stop_on``); leaving the table or a diverging state
always ends it. Everything up to that moment is in the result, the events too
(:func:`event_lines` describes them).
"""

from __future__ import annotations

import functools
import math
import threading
import warnings
from pathlib import Path

import numpy as np
import xarray as xr
from tqdm.auto import tqdm

from profiles_db.io import atomic_output, check_memory

from .._kernels.simulation import events, integrate
from .._kernels.vehicles import models
from .._kernels.vehicles.wheelset_forces import CANDIDATE_FIELDS, WHEEL_FIELDS
from ..contact.table import OUT_OF_RANGE
from ..errors import RunInterrupted
from ..vehicles.registry import missing_tolerances
from ..vehicles.vehicle import Vehicle
from .inputs import jacobian, kernel_inputs
from .track import Track

__all__ = [
    "simulate",
    "EVENTS",
    "STOP_EVENTS",
    "event_lines",
    "INTEGRATORS",
    "error_scales",
    "stable_step",
    "substep_map",
    "write_result",
    "nadal_limit",
]

#: Event codes of a run, by name.
EVENTS = {
    models.EVENT_NONE: "none",
    models.EVENT_LEFT_TABLE: "left_table",
    models.EVENT_DIVERGED: "diverged",
    models.EVENT_WHEEL_UNLOADING: "wheel_unloading",
    models.EVENT_FLANGE_CLIMB: "flange_climb",
    models.EVENT_INTERRUPTED: "interrupted",
}
#: The events :func:`simulate`'s ``stop_on`` takes. Leaving the table always ends a run (the
#: table holds no contact beyond its range), and so does a diverging state.
STOP_EVENTS = ("wheel_unloading", "flange_climb", "left_table")
#: Wheel unloading, by default: a wheel's load below this fraction of its static load ... [1]
UNLOADING_FRACTION = 0.1
#: ... over at least this time: longer than a flange impact's lift, a small part of a hunting cycle. [s]
UNLOADING_TIME = 0.05
#: Flange climb: Y/Q's sliding mean over this length of track above Nadal's limit (the 2 m
#: of EN 14363's Y/Q assessment). [m]
CLIMB_WINDOW = 2.0

#: RK4 stability reaches -2.78 on the negative real axis; the step keeps |lambda| dt within this.
_STABLE_FRACTION = 2.0
#: Upper bound of the automatic step (accuracy): against 0.25 ms steps, a bogie's limit cycle
#: at 60 m/s is within 0.005 mm at 1 ms (0.14 mm at 2 ms) and its lateral positions through
#: a 300 m curve's entry onto the flange within 0.24 um (220 um at 2 ms). [s]
MAX_STEP = 1e-3

#: The integrators of :func:`simulate`.
INTEGRATORS = ("auto", "rk4", "rk23", "rosenbrock", "switching")
#: The adaptive integrators' codes for :func:`dynamics._kernels.simulation.integrate.run_adaptive`.
_ADAPTIVE_METHODS = {"rk23": integrate.BOGACKI_SHAMPINE, "rosenbrock": integrate.ROSENBROCK,
                     "switching": integrate.SWITCHING}  # fmt: skip
#: The integrators that size their steps from ``tolerance`` (and refuse ``dt``).
ADAPTIVE_INTEGRATORS = tuple(_ADAPTIVE_METHODS)
#: Adaptive integrators: first and smallest step, and the largest. A step up to one output
#: step long ends on the next output row it reaches; a longer one (the Rosenbrock method's,
#: once the motion is smooth) runs past rows, which are interpolated. Measured with the
#: wheelset at 50 m/s over 10 s (docs/simulation.md, "Integration"): evaluations per
#: simulated second 505 / 281 / 242 at a largest step of 0.01 / 0.05 / 0.1 s, all within
#: 0.020 um of the reference. [s]
ADAPTIVE_FIRST_STEP = 1e-4
ADAPTIVE_MIN_STEP = 1e-7
ADAPTIVE_MAX_STEP = 5e-2
#: Adaptive integrators: a rate's error counts against this many times its state's unit (a
#: displacement's error in m against a velocity's in m s-1). [s-1]
_RATE_SCALE = 30.0
#: ``"rosenbrock"``: the finite-difference Jacobian perturbs each state by this fraction of
#: its error unit (0.1 um, 0.1 urad, 3 um s-1 ...): far below the table's 0.1 mm cells. [1]
_JACOBIAN_PERTURBATION = 1e-7

#: A run's records are held this many times at the peak: the kernel's arrays, the result
#: Dataset's (with the derived Y/Q, its sliding mean ...), and the copy writing NetCDF makes.
_RESULT_COPIES = 3

#: Units and long names of the per-candidate and per-wheel variables a run records.
RECORD_UNITS = {
    "normal_force": ("N", "normal force"),
    "creep_force_x": ("N", "longitudinal creep force"),
    "creep_force_y": ("N", "lateral creep force (contact plane)"),
    "spin_moment": ("N m", "spin moment"),
    "creepage_x": ("1", "longitudinal creepage"),
    "creepage_y": ("1", "lateral creepage"),
    "spin_creepage": ("m-1", "spin creepage"),
    "rolling_radius": ("m", "rolling radius"),
    "s_wheel": ("m", "lateral contact position on the wheel profile"),
    "contact_angle": ("rad", "contact angle"),
    "lateral_force": ("N", "lateral wheel force on the rail, towards the field side (Y)"),
    "vertical_force": ("N", "vertical wheel force (Q)"),
    "flange_angle": ("rad", "largest contact angle of a loaded contact"),
    "wear_number": ("N", "wear number T gamma"),
    "dissipated_power": ("W", "power dissipated in the contacts"),
    "angle_of_attack": ("rad", "the wheel's yaw relative to the rails at it, + nose to the left"),
}


#: The records that describe a contact's geometry: NaN where the contact carries no load.
UNLOADED_NAN = ("rolling_radius", "s_wheel", "contact_angle", "flange_angle")


def _initial_state(vehicle: Vehicle, initial: dict | None) -> np.ndarray:
    names = vehicle.state_names
    x = np.zeros(len(names))
    for key, value in (initial or {}).items():
        if key in names:
            matched = [names.index(key)]
        elif vehicle.wheelsets > 1 and key in models.WHEELSET_STATE:
            matched = [names.index(f"{key}_{w}") for w in range(2)]  # both wheelsets ...
            for whole in (f"frame_{key}", f"articulation_{key}"):
                if whole in names:
                    matched.append(names.index(whole))  # ... and the frame: the whole bogie
        else:
            raise ValueError(f"unknown initial state {key!r}; the {vehicle.model} model has {', '.join(names)}")
        x[matched] = float(value)
    if vehicle.description.dependent_state is not None:  # e.g. the articulated bogie's pairs follow its half-frames
        x = vehicle.description.dependent_state(x, vehicle.parameters.half_wheelbase)
    return x


def error_scales(vehicle: Vehicle) -> np.ndarray:
    """Per state, what a local error of ``tolerance`` is a fraction of (adaptive integrators).

    1 m or 1 rad for displacements and angles, :data:`_RATE_SCALE` times that for their rates
    and for the wheels' spin perturbations.
    """
    return np.array([1.0 if name.endswith(("displacement", "angle")) else _RATE_SCALE for name in vehicle.state_names])


def stable_step(vehicle: Vehicle, speed: float, creep: str = "polach", friction: float = 0.3) -> float:
    """RK4 step for ``vehicle`` at ``speed`` [s].

    The fastest modes off the flange are the creep-damped ones of the linearisation about
    the centred state (real eigenvalues, ``|lambda| dt < 2.78`` needed; the spin
    perturbation's, ``sum f11 r^2 / (I_y V)``, is the largest: about 900 s-1 at 50 m/s): the
    step is ``2 / max|lambda|``, at most :data:`MAX_STEP` (accuracy). Stiff contact elsewhere
    in the table is left to sub-steps (:func:`substep_map`).
    """
    matrix = jacobian(vehicle, speed, creep=creep, friction=friction)
    radius = float(np.max(np.abs(np.linalg.eigvals(matrix))))
    return min(MAX_STEP, _STABLE_FRACTION / radius) if radius > 0 else MAX_STEP


#: Bins of lateral displacement for the sub-step map, and how far each bin's need spreads. [m]
_SUBSTEP_BIN = 1e-4
_SUBSTEP_REACH = 3e-4
#: Sub-steps keep omega h at most this where the contact's lateral stiffness gives omega (accuracy).
_SUBSTEP_OMEGA_H = 1.0


def substep_map(vehicle: Vehicle, speed: float, dt: float, creep: str = "polach", friction: float = 0.3):
    """Sub-steps per bin of lateral displacement: ``(substeps (int array), start [m], bin width [m])``.

    From a sweep of the lateral contact force over the table (yaw 0): where its gradient
    ``k`` is steep (two-point contact, the flange: up to 8e9 N/m on S1002/60E1) a wheelset
    oscillates at ``omega = sqrt(k / m)``, and a step of ``dt`` is split so that ``omega h <=
    1``; each bin takes the largest need within 0.3 mm of it.
    """
    omega = _lateral_frequencies(vehicle, float(speed), creep, float(friction))
    reach = int(round(_SUBSTEP_REACH / _SUBSTEP_BIN))
    padded = np.pad(omega, reach, mode="edge")
    spread = np.max(np.lib.stride_tricks.sliding_window_view(padded, 2 * reach + 1), axis=1)
    substeps = np.maximum(1, np.ceil(spread * dt / _SUBSTEP_OMEGA_H - 1e-9)).astype(np.int64)
    return substeps, float(vehicle.table.y[0]), _SUBSTEP_BIN


def quasi_static_rows(
    vehicle: Vehicle, ys: np.ndarray, yaw: float = 0.0, speed: float = 50.0, creep: str = "polach",
    friction: float = 0.3,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The first wheelset's contact at rest at each lateral displacement ``ys`` [m], yaw ``yaw`` [rad].

    The wheelset at rest relative to the frame moving at ``speed`` [m s-1] on straight track,
    its wheels spinning at rolling speed (:func:`dynamics._kernels.vehicles.models.quasi_static_sweep`).
    Returns the lookup statuses (n,), the lateral contact force (n,) [N], and the candidates'
    (n, 2, K, len(CANDIDATE_FIELDS)) and wheels' (n, 2, len(WHEEL_FIELDS)) records; NaN rows
    where a pose is outside the table.
    """
    model = kernel_inputs(vehicle, Track(), creep, friction, 100.0)
    ys = np.ascontiguousarray(ys, dtype=np.float64)
    status = np.zeros(ys.size, dtype=np.int64)
    force = np.empty(ys.size)
    candidates = np.zeros((ys.size, 2, vehicle.table.candidates, len(CANDIDATE_FIELDS)))
    wheels = np.zeros((ys.size, 2, len(WHEEL_FIELDS)))
    models.quasi_static_sweep(model, ys, float(yaw), float(speed), status, force, candidates, wheels)
    return status, force, candidates, wheels


def lateral_contact_force(
    vehicle: Vehicle, ys: np.ndarray, yaw: float = 0.0, speed: float = 50.0, creep: str = "polach",
    friction: float = 0.3,
) -> np.ndarray:  # fmt: skip
    """Quasi-static lateral contact force on the first wheelset at each ``ys`` [m] (:func:`quasi_static_rows`). [N]"""
    return quasi_static_rows(vehicle, ys, yaw, speed, creep, friction)[1]


@functools.lru_cache(maxsize=64)
def _lateral_frequencies(vehicle: Vehicle, speed: float, creep: str, friction: float) -> np.ndarray:
    """``sqrt(k / m)`` per 0.1 mm bin of the table's y range, ``k`` its steepest lateral contact stiffness. [rad s-1]"""
    ys = np.arange(vehicle.table.y[0], vehicle.table.y[-1], 2e-6)
    force = lateral_contact_force(vehicle, ys, 0.0, speed, creep, friction)
    stiffness = np.nan_to_num(-np.diff(force) / np.diff(ys), nan=0.0)
    bins = ((ys[:-1] - ys[0]) / _SUBSTEP_BIN).astype(np.int64)
    steepest = np.zeros(int(bins[-1]) + 1)
    np.maximum.at(steepest, bins, stiffness)
    return np.sqrt(np.maximum(steepest, 0.0) / vehicle.parameters.wheelset_mass)


def simulate(
    vehicle: Vehicle,
    track: Track | None = None,
    *,
    speed: float,
    duration: float,
    initial: dict | None = None,
    creep: str = "polach",
    friction: float = 0.3,
    acceleration: float = 0.0,
    integrator: str = "auto",
    dt: float | None = None,
    tolerance: float | None = None,
    output_step: float = 0.01,
    stop_on: tuple[str, ...] | list[str] = ("left_table",),
    unloading_fraction: float = UNLOADING_FRACTION,
    unloading_time: float = UNLOADING_TIME,
    progress: bool | None = None,
) -> xr.Dataset:
    """Simulate ``vehicle`` running on ``track``.

    Parameters
    ----------
    vehicle : Vehicle
    track : Track, optional
        Default: straight.
    speed : float
        Speed at the start. [m s-1]
    duration : float
        Simulated time. [s]
    initial : dict, optional
        Initial state by name (``"lateral_displacement"`` [m], ``"yaw_angle"`` [rad], or any
        name of ``vehicle.state_names``); for the bogie, the first two displace the whole bogie.
    creep : str
        Creep law: a name of :data:`dynamics.creep.CREEP_LAWS`, with options if it has any
        (``"fastsim:grid=20x30"``, ``"polach:ka=1,ks=0.4,a=0.4,b=0.6"``: :func:`dynamics.creep.creep_law`).
    friction : float
        Wheel/rail friction coefficient.
    acceleration : float
        Constant change of speed (a ramp; < 0 slows down). [m s-2]
    integrator : {"auto", "rk4", "rk23", "rosenbrock", "switching"}
        ``"rk4"``: the classical Runge-Kutta method at a fixed step (``dt``); ``"rk23"``:
        the Bogacki-Shampine 3(2) pair with error control (``tolerance``);
        ``"rosenbrock"``: the Rosenbrock-W method ROS34PW2 with error control, linearly
        implicit, so that the stiff spin modes do not bound its step; ``"switching"``: the
        first two, each where the steps' stiffness makes it the cheaper; ``"auto"``:
        ``"rk4"`` with ``dt``, else the ``integrator`` of the vehicle's model (fewest
        evaluations for the same accuracy, measured: :mod:`dynamics._kernels.simulation.integrate`).
    dt : float, optional
        RK4 step [s]: the classical RK4 at this step, no sub-steps; default
        :func:`stable_step` at the lowest speed of the run (shortened so that
        ``output_step`` is a whole number of steps), with sub-steps where the contact is
        stiff (:func:`substep_map`).
    tolerance : float, optional
        ``"rk23"``, ``"rosenbrock"``: the largest local error per step, as a fraction of
        each state's :func:`error_scales` (1 m, 1 rad, ...); default
        the ``tolerances`` of the vehicle's model (``vehicle.description``); ``"switching"``:
        its ROS34PW2 steps' (default the ``"rosenbrock"`` one), its explicit steps' the same
        times the model's ``"rk23"`` over ``"rosenbrock"`` defaults. [1]
    output_step : float
        Time between output rows [s] (``"rk4"``: rounded to whole steps). The events are
        watched at these rows: the 2 m climb window wants several (with ``"flange_climb"`` in
        ``stop_on``, a warning says when it holds fewer than four).
    stop_on : sequence of str
        The events that end the run (of :data:`STOP_EVENTS`); the others are reported only.
        ``"wheel_unloading"``: a wheel's load below ``unloading_fraction`` of its static load
        for at least ``unloading_time``; ``"flange_climb"``: a wheel's Y/Q, as a sliding mean
        over :data:`CLIMB_WINDOW` of track, above Nadal's limit of its side;
        ``"left_table"`` always ends it.
    unloading_fraction : float
        Wheel unloading's load, as a fraction of the static wheel load. [1]
    unloading_time : float
        Wheel unloading's shortest duration. [s]
    progress : bool, optional
        Progress bar; default on for runs of more than 20 s simulated.

    Returns
    -------
    xarray.Dataset
        Over ``time``: see the variables' ``long_name`` and ``units``. Over ``events``: every
        event of the run (the first of each kind per wheel, then what ended the run) with
        its ``events_kind``, ``events_time``, ``events_start`` (when the unloading or the
        climb window began), ``events_distance``, ``events_wheelset``, ``events_side``,
        ``events_value``, ``events_limit`` and ``events_unit``; in words:
        :func:`event_lines`. Attrs ``event`` (what ended the run: a name of :data:`EVENTS`,
        ``"none"`` if it ran to the end), ``event_time``, ``event_distance``,
        ``event_detail`` (that event in words: for ``"left_table"`` which wheelset, the
        coordinate outside the table, its value and the table's range; "" without one);
        and the integration's ``integrator``, ``time_step`` (adaptive: the mean step),
        ``max_substeps``, ``evaluations`` of the right-hand side, ``steps``,
        ``rejected_steps`` and ``explicit_steps`` (the steps without a linear solve: every
        step of ``"rk4"`` and ``"rk23"``, none of ``"rosenbrock"``).
    """
    track = Track() if track is None else track
    if not speed > 0.0 or not duration > 0.0:
        raise ValueError(f"speed and duration must be > 0 (got speed={speed} m/s, duration={duration} s)")
    final_speed = speed + acceleration * duration
    if not final_speed > 0.0:
        raise ValueError(f"the speed ramp reaches {final_speed:.3g} m/s before the end: shorten the duration")
    end = speed * duration + 0.5 * acceleration * duration**2
    inputs = kernel_inputs(vehicle, track, creep, friction, end + 10.0)
    if integrator not in INTEGRATORS:
        raise ValueError(f"unknown integrator {integrator!r}; choose one of {', '.join(INTEGRATORS)}")
    if integrator == "auto":
        integrator = vehicle.description.integrator if dt is None else "rk4"
    if integrator in _ADAPTIVE_METHODS and dt is not None:
        raise ValueError(
            f"dt is the rk4 step; the {integrator} integrator sizes its steps from tolerance: give one of the two"
        )
    x = _initial_state(vehicle, initial)
    watch = _watch_settings(vehicle, friction, speed, final_speed, output_step, stop_on, unloading_fraction,
                            unloading_time)  # fmt: skip
    run = _Run(vehicle, inputs, x, speed, acceleration, duration, output_step, watch, progress)
    if integrator in _ADAPTIVE_METHODS:
        settings = run.adaptive(integrator, *_tolerance(vehicle, integrator, tolerance))
    else:
        settings = run.rk4(dt, creep, friction)
    settings.update(creep_law=creep, friction=friction)
    result = _dataset(vehicle, *run.recorded(), run.events(), settings, track)
    if run.event == models.EVENT_INTERRUPTED:
        raise RunInterrupted(result)
    return result


def _tolerance(vehicle: Vehicle, integrator: str, tolerance: float | None) -> tuple[float, float]:
    """An adaptive integrator's tolerance (default: the model's), and ``"switching"``'s explicit-step ratio.

    ``"switching"`` takes the ``"rosenbrock"`` tolerance in its ROS34PW2 steps and, in its
    Bogacki-Shampine steps, that times the model's ``"rk23"`` over ``"rosenbrock"`` defaults.
    """
    defaults = vehicle.description.tolerances
    missing = missing_tolerances(vehicle.description, integrator)
    if missing and (tolerance is None or integrator == "switching"):
        raise ValueError(
            f"the {vehicle.description.name} model has no default {' or '.join(missing)} tolerance for integrator "
            f"{integrator!r}: choose another integrator, or give the model its tolerances"
        )
    if integrator != "switching":
        return (defaults[integrator] if tolerance is None else tolerance), 1.0
    ratio = defaults["rk23"] / defaults["rosenbrock"]
    return (defaults["rosenbrock"] if tolerance is None else tolerance), ratio


def _watch_settings(vehicle, friction, speed, final_speed, output_step, stop_on, unloading_fraction, unloading_time):
    """The events' ``limits`` and ``stop_on`` arrays for the kernels (:mod:`dynamics._kernels.simulation.events`)."""
    if isinstance(stop_on, str):
        stop_on = (stop_on,)
    unknown = [name for name in stop_on if name not in STOP_EVENTS]
    if unknown:
        raise ValueError(f"stop_on: unknown event {unknown[0]!r}; choose from {', '.join(STOP_EVENTS)}")
    if not 0.0 <= unloading_fraction < 1.0:
        raise ValueError(f"unloading_fraction is of the static wheel load, in [0, 1); got {unloading_fraction}")
    if not unloading_time >= 0.0:
        raise ValueError(f"unloading_time must be >= 0 s, got {unloading_time}")
    fastest = max(speed, final_speed)
    rows_per_window = CLIMB_WINDOW / (fastest * output_step)
    if "flange_climb" in stop_on and rows_per_window < 4.0:
        warnings.warn(
            f"output_step {output_step:g} s is {fastest * output_step:.3g} m of track at {fastest:g} m/s: the "
            f"{CLIMB_WINDOW:g} m flange-climb window holds {rows_per_window:.1f} rows; use output_step <= "
            f"{CLIMB_WINDOW / (4.0 * fastest):.2g} s",
            RuntimeWarning, stacklevel=3,
        )  # fmt: skip
    nadal = nadal_limit(vehicle.flange_angles(), friction)
    limits = np.empty(5)
    limits[events.UNLOADING_LOAD] = unloading_fraction * vehicle.parameters.wheel_load()
    limits[events.UNLOADING_TIME] = unloading_time
    limits[events.CLIMB_WINDOW] = CLIMB_WINDOW
    limits[events.NADAL_LEFT], limits[events.NADAL_RIGHT] = nadal
    stops = np.array([EVENTS[code] in stop_on for code in events.WATCHED])
    return {"limits": limits, "stop_on": stops, "nadal_limits": nadal, "unloading_fraction": unloading_fraction}


class _Run:
    """A run's output arrays and the two integrators that fill them, each in one kernel call (:meth:`_call`)."""

    def __init__(self, vehicle, inputs, x, speed, acceleration, duration, output_step, watch, progress):
        self.vehicle, self.inputs, self.x = vehicle, inputs, x
        self.speed, self.acceleration, self.duration, self.output_step = speed, acceleration, duration, output_step
        self.watch = watch
        self.unloading = np.full((vehicle.wheelsets, 2, 2), np.nan)  # per wheel: since when, lowest load
        self.out_events = np.full((len(events.WATCHED), vehicle.wheelsets, 2, events.N_EVENT_FIELDS), np.nan)
        self.show = duration > 20.0 if progress is None else progress
        self.counts = np.zeros(4, dtype=np.int64)  # right-hand sides evaluated, steps, steps rejected, explicit steps
        self.stop = np.zeros(1, dtype=np.int64)  # set to end the run at its next row (Ctrl-C)
        self.written = 0

    def _allocate(self, rows: int) -> None:
        k, w = self.vehicle.table.candidates, self.vehicle.wheelsets
        row_bytes = 8 * (1 + self.x.size + w * 2 * (k * len(CANDIDATE_FIELDS) + len(WHEEL_FIELDS)))
        check_memory(_RESULT_COPIES * rows * row_bytes, f"a run of {rows} output rows",
                     "use a longer output_step or a shorter duration")  # fmt: skip
        self.out_time = np.full(rows, np.nan)
        self.out_state = np.full((rows, self.x.size), np.nan)
        self.out_candidates = np.zeros((rows, w, 2, k, len(CANDIDATE_FIELDS)))
        self.out_wheels = np.zeros((rows, w, 2, len(WHEEL_FIELDS)))

    def _call(self, kernel, *args):
        """``kernel(*args)`` in a worker thread, while this thread shows its progress and takes Ctrl-C.

        The bar follows the rows the kernel writes (the kernels release the GIL), so that the
        integration is the same with and without it. Ctrl-C sets the kernel's stop flag: the
        run ends at its next row, with the event ``"interrupted"``.
        """
        outcome: list = []
        finished = threading.Event()  # not Thread.join: a join that Ctrl-C interrupts can lose the thread's state

        def work():
            try:
                outcome.append(kernel(*args))
            except BaseException as error:  # noqa: BLE001 - handed to the calling thread
                outcome.append(error)
            finally:
                finished.set()

        bar = None
        if self.show:
            bar_format = "{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} s simulated [{elapsed}<{remaining}]"
            bar = tqdm(total=self.duration, desc="simulate", bar_format=bar_format)
        worker = threading.Thread(target=work, name="simulate", daemon=True)
        worker.start()
        while not finished.is_set():
            try:
                finished.wait(0.25)
            except KeyboardInterrupt:
                self.stop[0] = 1
            if bar is not None:
                bar.update(self._simulated() - bar.n)
        if bar is not None:
            bar.close()
        if isinstance(outcome[0], BaseException):
            raise outcome[0]
        return outcome[0]

    def _simulated(self) -> float:
        """Simulated time up to the last row the kernel has written (rows fill in order), at most the duration. [s]"""
        written = np.isfinite(self.out_time)
        rows = written.size if written.all() else int(np.argmin(written))
        return min(float(self.out_time[rows - 1] - self.out_time[0]), self.duration) if rows > 0 else 0.0

    def rk4(self, dt: float | None, creep: str, friction: float) -> dict:
        """Fixed-step RK4 (:func:`dynamics._kernels.simulation.integrate.run`); returns the run's settings."""
        vehicle, speed = self.vehicle, self.speed
        final_speed = speed + self.acceleration * self.duration
        if dt is None:  # the stable step, shortened to divide the output step, sub-steps where the contact is stiff
            step = stable_step(vehicle, min(speed, final_speed), creep, friction)
            record_every = math.ceil(self.output_step / step)
            dt = self.output_step / record_every
            substeps, substeps_start, substeps_width = substep_map(vehicle, min(speed, final_speed), dt, creep,
                                                                   friction)  # fmt: skip
        else:  # the classical RK4 at the given step
            record_every = max(1, round(self.output_step / float(dt)))
            dt, substeps, substeps_start, substeps_width = float(dt), np.ones(1, dtype=np.int64), 0.0, 1.0
        n_steps = math.ceil(self.duration / dt - 1e-9)
        self._allocate(n_steps // record_every + 1)
        self.written, self.event, self.event_time = self._call(
            integrate.run, self.inputs, self.x, self._ramp(), dt, n_steps, substeps, substeps_start, substeps_width,
            record_every, self._watched(), self._records(),
        )  # fmt: skip
        return self._settings("rk4", dt, int(substeps.max()))

    def adaptive(self, integrator: str, tolerance: float, explicit_ratio: float) -> dict:
        """``"rk23"``, ``"rosenbrock"`` or ``"switching"`` (``integrate.run_adaptive``); returns the settings.

        Bogacki-Shampine steps take ``explicit_ratio`` times ``tolerance`` (1 but in ``"switching"``).
        """
        if not tolerance > 0.0:
            raise ValueError(f"tolerance must be > 0, got {tolerance}")
        n_records = math.ceil(self.duration / self.output_step - 1e-9)
        self._allocate(n_records + 1)
        units = error_scales(self.vehicle)
        scale, perturbation = tolerance * units, _JACOBIAN_PERTURBATION * units
        control = integrate.AdaptiveControl(_ADAPTIVE_METHODS[integrator], scale, perturbation, scale * explicit_ratio)
        self.written, self.event, self.event_time, _ = self._call(
            integrate.run_adaptive, self.inputs, self.x, self._ramp(), ADAPTIVE_FIRST_STEP, control, ADAPTIVE_MIN_STEP,
            ADAPTIVE_MAX_STEP, self.output_step, n_records, self._watched(), self._records(),
        )  # fmt: skip
        elapsed = self.out_time[self.written - 1] - self.out_time[0]  # to the last row (an event may end it early)
        return self._settings(integrator, elapsed / max(1, self.counts[1]), 1)

    def _ramp(self) -> events.Ramp:
        """The run's motion as the integrators take it: from t = 0 at s = 0."""
        return events.Ramp(0.0, 0.0, self.speed, self.acceleration)

    def _watched(self) -> events.Watch:
        """What the integrators watch at each row, and the stop flag."""
        return events.Watch(self.watch["limits"], self.watch["stop_on"], self.unloading, self.stop)

    def _records(self) -> events.Records:
        """The run's output rows (:meth:`_allocate`)."""
        return events.Records(self.out_time, self.out_state, self.out_candidates, self.out_wheels, self.out_events,
                              self.counts)  # fmt: skip

    def _settings(self, integrator: str, time_step: float, max_substeps: int) -> dict:
        return {
            "speed": self.speed, "acceleration": self.acceleration, "integrator": integrator, "time_step": time_step,
            "max_substeps": max_substeps, "evaluations": int(self.counts[0]), "steps": int(self.counts[1]),
            "rejected_steps": int(self.counts[2]),
            "explicit_steps": int(self.counts[1] if integrator == "rk4" else self.counts[3]),
            "event": self.event, "event_time": self.event_time,
        }  # fmt: skip

    def events(self) -> list[dict]:
        """Every event of the run: the first of each watched kind per wheel, in time order, then the run's end.

        The end is added where a wheelset left its table, the state diverged or Ctrl-C stopped it.
        """
        limits = self.watch["limits"]
        found = []
        for kind, code in enumerate(events.WATCHED):
            for w in range(self.vehicle.wheelsets):
                for side in range(2):
                    record = self.out_events[kind, w, side]
                    if np.isfinite(record[events.E_TIME]):
                        found.append({
                            "kind": EVENTS[code], "time": record[events.E_TIME], "start": record[events.E_START],
                            "wheelset": w, "side": ("left", "right")[side], "value": record[events.E_VALUE],
                            "limit": record[events.E_LIMIT],
                            "unit": "N" if code == models.EVENT_WHEEL_UNLOADING else "1",
                        })  # fmt: skip
        found.sort(key=lambda event: event["time"])
        if self.event in (models.EVENT_LEFT_TABLE, models.EVENT_DIVERGED, models.EVENT_INTERRUPTED):
            found.append(self._end_event())
        for event in found:
            event["detail"] = _describe(event, self.vehicle, limits, self.watch["unloading_fraction"])
        return found

    def _end_event(self) -> dict:
        """The event that ended the run: a wheelset left its table (the run's last failed lookup), diverged, Ctrl-C."""
        event = {"kind": EVENTS[self.event], "time": self.event_time, "start": self.event_time, "wheelset": -1,
                 "side": "", "value": math.nan, "limit": math.nan, "unit": "", "problem": ""}  # fmt: skip
        wheelset, y, psi, status = self.inputs.scratch[0].failed_query  # shared by the wheelsets' scratch
        if self.event == models.EVENT_LEFT_TABLE and math.isfinite(status):
            table = self.vehicle.tables[int(wheelset)]
            event["wheelset"], event["problem"] = int(wheelset), table.query_problem(int(status), y, psi)
            if int(status) in OUT_OF_RANGE:
                coordinate = OUT_OF_RANGE[int(status)]
                grid, value = (table.y, y) if coordinate == "y" else (table.psi, psi)
                event["value"], event["unit"] = value, "m" if coordinate == "y" else "rad"
                event["limit"] = grid[0] if value < grid[0] else grid[-1]
        return event

    def recorded(self):
        """The rows written: time, state, candidates, wheels."""
        n = self.written
        return self.out_time[:n], self.out_state[:n], self.out_candidates[:n], self.out_wheels[:n]


def nadal_limit(flange_angle, friction):
    """Nadal's flange-climb limit ``(tan d - mu) / (1 + mu tan d)`` (dynamics-parameters.md (d)). [1]"""
    tangent = np.tan(flange_angle)
    return (tangent - friction) / (1.0 + friction * tangent)


def _describe(event: dict, vehicle: Vehicle, limits: np.ndarray, unloading_fraction: float) -> str:
    """An event in words: which wheel, when, its value against its limit (unloading: the lowest load)."""
    unit = vehicle.description.unit
    wheel = f"{unit} {event['wheelset']} {event['side']}".rstrip()
    when = f"t = {event['time']:.3f} s"
    if event["kind"] == "wheel_unloading":
        return (f"{wheel} at {when}: Q {event['value'] / 1e3:.2f} kN, below {event['limit'] / 1e3:.2f} kN "
                f"({unloading_fraction:.0%} of static) since t = {event['start']:.3f} s")  # fmt: skip
    if event["kind"] == "flange_climb":
        return (f"{wheel} at {when}: Y/Q {event['value']:.3f} over the last {limits[events.CLIMB_WINDOW]:g} m, "
                f"above Nadal's limit {event['limit']:.3f}")  # fmt: skip
    if event["kind"] == "left_table":
        return f"{wheel} at {when}: {event['problem']}" if event["wheelset"] >= 0 else f"at {when}"
    if event["kind"] == "interrupted":
        return f"at {when}: stopped by Ctrl-C; the rows up to then are kept"
    return f"at {when}: the state does not evaluate to finite numbers"


def event_lines(result: xr.Dataset) -> list[str]:
    """Every event of a :func:`simulate` result in words, one line each (none: an empty list)."""
    kinds, details = result["events_kind"].values, result["events_detail"].values
    return [f"{kind.replace('_', ' ')}: {detail}" for kind, detail in zip(kinds, details, strict=True)]


def _dataset(vehicle, time, state, candidates, wheels, run_events, run, track):
    """The result Dataset of a run (``run``: its settings and events, see :func:`simulate`).

    The articulated bogie's state holds its wheel pairs' lateral displacement and yaw
    relative to the track at the articulation point; they are reported relative to the
    track at each pair, like a bogie's wheelsets.
    """
    speed, acceleration = run["speed"], run["acceleration"]
    speeds = speed + acceleration * time
    distance = speed * time + 0.5 * acceleration * time**2
    wheelset = np.arange(vehicle.wheelsets)
    coords = {"time": ("time", time, {"units": "s"}), "wheelset": wheelset, "side": ["left", "right"],
              "candidate": np.arange(candidates.shape[3])}  # fmt: skip
    data = {
        "distance": ("time", distance, {"units": "m", "long_name": "distance along the track"}),
        "speed": ("time", speeds, {"units": "m s-1", "long_name": "forward speed"}),
    }
    names = vehicle.state_names
    per_wheelset = [names[n :: models.N_WHEELSET][: vehicle.wheelsets] for n in range(models.N_WHEELSET)]
    state_units = {"lateral_displacement": "m", "yaw_angle": "rad", "lateral_velocity": "m s-1",
                   "yaw_rate": "rad s-1", "spin_perturbation_left": "rad s-1",
                   "spin_perturbation_right": "rad s-1"}  # fmt: skip
    for n, name in enumerate(models.WHEELSET_STATE):
        columns = [names.index(c) for c in per_wheelset[n]]
        data[name] = (("time", "wheelset"), state[:, columns], {"units": state_units[name]})
    if vehicle.description.pairs_at_centre:
        a = vehicle.parameters.half_wheelbase
        for w, x_w in enumerate((a, -a)):
            curvature = track.design(distance + x_w)[0]
            data["lateral_displacement"][1][:, w] -= 0.5 * curvature * x_w**2
            data["yaw_angle"][1][:, w] -= curvature * x_w
    for name in names[vehicle.wheelsets * models.N_WHEELSET :]:
        if vehicle.description.car_body and (vehicle.car_body or not name.startswith("body")):
            unit = "rad" if name.endswith("angle") else ("rad s-1" if name.endswith("rate") else "m")
            unit = "m s-1" if "velocity" in name else unit
            data[name] = ("time", state[:, names.index(name)], {"units": unit})
    per_wheel = ("time", "wheelset", "side")
    data.update(record_variables(candidates, wheels, per_wheel))
    # The derived per-wheel quantities, in NumPy (one Dataset built at the end is much faster).
    checks = wheel_checks(vehicle, wheels, nadal_limit(vehicle.flange_angles(), run["friction"]), per_wheel)
    data["y_over_q"] = checks.pop("y_over_q")
    data["y_over_q_2m"] = (per_wheel, _sliding_mean(data["y_over_q"][1], distance, 2.0),
                           {"units": "1", "long_name": "Y/Q, sliding mean over 2 m of track"})  # fmt: skip
    data.update(checks)
    data.update(_event_variables(run_events, speed, acceleration))
    ended = next((event for event in run_events if event["kind"] == EVENTS[run["event"]]), None)
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(
        model=vehicle.model,
        vehicle=vehicle.parameters.name,
        creep_law=run["creep_law"],
        friction=run["friction"],
        integrator=run["integrator"],
        time_step=run["time_step"],
        max_substeps=run["max_substeps"],
        evaluations=run["evaluations"],
        steps=run["steps"],
        rejected_steps=run["rejected_steps"],
        explicit_steps=run["explicit_steps"],
        event=EVENTS[run["event"]],
        event_time=run["event_time"],
        event_distance=speed * run["event_time"] + 0.5 * acceleration * run["event_time"] ** 2,
        event_detail=ended["detail"] if ended is not None and run["event"] != models.EVENT_NONE else "",
        table=" | ".join(dict.fromkeys(table.attrs.get("title", "") for table in vehicle.tables)),
        conventions="docs/conventions.md (track frame, signs)",
    )
    return ds


def _event_variables(run_events: list[dict], speed: float, acceleration: float) -> dict:
    """The events of a run as variables over ``events`` (see :func:`simulate`)."""

    def column(key, dtype):
        return np.array([event[key] for event in run_events], dtype=dtype)

    time = column("time", float)
    return {
        "events_kind": ("events", column("kind", str), {"long_name": "event"}),
        "events_time": ("events", time, {"units": "s", "long_name": "time its criterion was met"}),
        "events_start": ("events", column("start", float), {
            "units": "s", "long_name": "time the wheel's unloading or the climb's window began"}),
        "events_distance": ("events", speed * time + 0.5 * acceleration * time**2, {"units": "m"}),
        "events_wheelset": ("events", column("wheelset", np.int64), {"long_name": "wheelset (-1: none)"}),
        "events_side": ("events", column("side", str), {"long_name": "wheel"}),
        "events_value": ("events", column("value", float), {
            "long_name": "lowest load (unloading), mean Y/Q (climb), coordinate (left_table)"}),
        "events_limit": ("events", column("limit", float), {"long_name": "the limit the value passed"}),
        "events_unit": ("events", column("unit", str), {"long_name": "unit of value and limit"}),
        "events_detail": ("events", column("detail", str), {"long_name": "the event in words"}),
    }  # fmt: skip


def record_variables(candidates: np.ndarray, wheels: np.ndarray, dims: tuple[str, ...]) -> dict:
    """The per-candidate and per-wheel records as xarray variable tuples by name, with units.

    ``candidates`` (..., 2, K, len(CANDIDATE_FIELDS)) and ``wheels`` (..., 2, len(WHEEL_FIELDS))
    over ``dims`` (their leading dimensions, ending in ``"side"``; the candidates add
    ``"candidate"``). Where a candidate or a wheel carries no load, its contact geometry
    (:data:`UNLOADED_NAN`) is NaN: there is no contact to describe.
    """
    data = {}
    unloaded = {"candidate": candidates[..., CANDIDATE_FIELDS.index("normal_force")] <= 0.0,
                "wheel": wheels[..., WHEEL_FIELDS.index("vertical_force")] <= 0.0}  # fmt: skip
    for level, fields, records, level_dims in (("candidate", CANDIDATE_FIELDS, candidates, (*dims, "candidate")),
                                               ("wheel", WHEEL_FIELDS, wheels, dims)):  # fmt: skip
        for n, name in enumerate(fields):
            unit, long_name = RECORD_UNITS[name]
            values = np.where(unloaded[level], np.nan, records[..., n]) if name in UNLOADED_NAN else records[..., n]
            data[name] = (level_dims, values, {"units": unit, "long_name": long_name})
    return data


def wheel_checks(vehicle: Vehicle, wheels: np.ndarray, nadal_limits, dims: tuple[str, ...]) -> dict:
    """Y/Q, Nadal's limit while flanging, flange contact and the track-shift force of wheel records.

    ``wheels`` (..., 2, len(WHEEL_FIELDS)) over ``dims`` (its leading dimensions, ending in
    ``"side"``); ``nadal_limits`` (2,) per side [1]. Returns xarray variable tuples by name.
    """
    lateral, vertical = (
        wheels[..., WHEEL_FIELDS.index("lateral_force")],
        wheels[..., WHEEL_FIELDS.index("vertical_force")],
    )
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(vertical > 0, lateral / np.where(vertical > 0, vertical, 1.0), np.nan)
    flanging = wheels[..., WHEEL_FIELDS.index("flange_angle")] > vehicle.flange_angle
    shift = {"units": "N", "long_name": "track-shift force sum Y, + pushes to the left"}
    return {
        "y_over_q": (dims, ratio, {"units": "1", "long_name": "Y/Q"}),
        "nadal_limit": (dims, np.where(flanging, np.asarray(nadal_limits), np.nan), {
            "units": "1",
            "long_name": "Nadal's Y/Q limit at the wheel's flange angle while it flanges (NaN without flange contact)",
        }),
        "flange_contact": (dims, flanging, {"long_name": f"a loaded contact steeper than {vehicle.flange_angle} rad"}),
        "track_shift_force": (dims[:-1], lateral[..., 0] - lateral[..., 1], shift),
    }  # fmt: skip


def _sliding_mean(values: np.ndarray, distance: np.ndarray, window: float) -> np.ndarray:
    """Mean of ``values`` (along axis 0, NaN counted as 0) over the last ``window`` metres of ``distance``."""
    array = np.nan_to_num(values)
    cumulative = np.concatenate([np.zeros((1, *array.shape[1:])), np.cumsum(array, axis=0)])
    start = np.searchsorted(distance, distance - window, side="left")
    count = (np.arange(distance.size) + 1 - start).reshape(-1, *([1] * (array.ndim - 1)))
    return (cumulative[1:] - cumulative[start]) / count


def write_result(result: xr.Dataset, path: str | Path) -> Path:
    """Write a simulation result to NetCDF atomically (a temporary file renamed into place)."""
    path = Path(path)
    with atomic_output(path) as temporary:
        result.to_netcdf(temporary, engine="netcdf4")
    return path
