"""The vehicle models, one description each: what the driver, config, command line and comparison read.

A built-in model's equations are in ``dynamics._kernels.vehicles.models`` under its code;
everything else about it (its state, wheelsets, the table it takes, its integrators and their
tolerances, whether it carries a car body) is its :class:`VehicleModel` in
:data:`VEHICLE_MODELS`. :func:`register_vehicle_model` adds a model with equations of its
own, a numba function the kernels call in place of the built-in ones.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .._kernels.vehicles import models

__all__ = ["VehicleModel", "VEHICLE_MODELS", "missing_tolerances", "register_vehicle_model", "vehicle_model"]

#: The ``tolerances`` an adaptive integrator takes, where not only its own: ``"switching"``
#: steps with both of its methods (``dynamics.simulate``).
_TOLERANCES_NEEDED = {"switching": ("rk23", "rosenbrock")}


@dataclass(frozen=True)
class VehicleModel:
    """One vehicle model.

    Attributes
    ----------
    name : str
        The model's name (``Vehicle.model``, ``[vehicle] model`` in TOML).
    code : int or None
        A built-in model's code in the kernels (``ModelParameters.model``); ``None`` for a
        registered one.
    summary : str
        One line: what the model is.
    wheelsets : int
        Wheelsets (wheel pairs) the kernels compute contacts for.
    table_kind : str
        The contact table it takes: ``"wheelset"`` or ``"single_wheel"`` (a table's
        ``table_kind``).
    unit : str
        What one of its wheelsets is called in messages: ``"wheelset"`` or ``"wheel pair"``.
    integrator : str
        The adaptive integrator ``integrator="auto"`` takes without ``dt``: the one with the
        fewest evaluations at RK4's accuracy over runs that settle (10 s on straight track from
        3 mm, a curve onto the flange, the tram comparison); docs/validation.md, "Integration".
        ``"switching"`` needs both the ``"rk23"`` and the ``"rosenbrock"`` tolerance.
    ramp_integrator : str
        The integrator of :func:`dynamics.critical_speed`'s runs, which hunt.
    tolerances : mapping of str to float
        Default tolerance per adaptive integrator: over the first 2 s on straight track from
        3 mm its runs stay about as close to RK4 at 0.25 ms as RK4 at its automatic step
        (docs/simulation.md and docs/validation.md, "Integration"). [1]
    car_body : bool
        It may carry a half car body on its secondary suspension (``Vehicle.car_body``).
    wheels_on_axles : bool
        Its wheels may share an axle; False: always independent wheels.
    dependent_state : callable or None
        ``dependent_state(x, half_wheelbase) -> x``: the state with its dependent entries set
        from the independent ones (the articulated bogie's wheel pairs follow its half-frames);
        ``None``: every entry is independent.
    pairs_at_centre : bool
        The kernels' state holds the wheelsets' lateral displacement and yaw relative to the
        track at the bogie's centre (results give them relative to the track at each).
    state : tuple of str
        A registered model's state entries, in the built-in models' naming
        (``lateral_displacement``, ..., suffixed ``_0``, ``_1`` with two wheelsets; results
        and error scales go by these names); the built-in models' come from their code.
    equations : numba function or None
        A registered model's ``equations(model, t, x, dx, s, speed, acceleration,
        out_candidates, out_wheels) -> EVENT_*``, as ``right_hand_side`` of
        ``dynamics._kernels.vehicles.models`` (whose contact kernels it may call).
    """

    name: str
    code: int | None
    summary: str
    wheelsets: int
    table_kind: str
    unit: str
    integrator: str
    ramp_integrator: str
    tolerances: Mapping[str, float]
    car_body: bool
    wheels_on_axles: bool
    dependent_state: Callable[[np.ndarray, float], np.ndarray] | None = None
    pairs_at_centre: bool = False
    state: tuple[str, ...] = ()
    equations: Callable | None = None

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the model's state entries (a wheelset's suffixed by its number when there are two)."""
        return self.state if self.code is None else models.state_names(self.code)


#: The vehicle models by name: the three built in, then any :func:`register_vehicle_model` added.
VEHICLE_MODELS: dict[str, VehicleModel] = {
    model.name: model
    for model in (
        VehicleModel(
            "wheelset",
            models.MODEL_WHEELSET,
            "one wheelset on its primary suspension to a frame that follows the track",
            wheelsets=1,
            table_kind="wheelset",
            unit="wheelset",
            integrator="switching",
            ramp_integrator="rosenbrock",
            tolerances=MappingProxyType({"rk23": 3e-7, "rosenbrock": 1e-7}),
            car_body=False,
            wheels_on_axles=True,
        ),
        VehicleModel(
            "bogie",
            models.MODEL_BOGIE,
            "two wheelsets and a bogie frame, optionally under a half car body",
            wheelsets=2,
            table_kind="wheelset",
            unit="wheelset",
            integrator="switching",
            ramp_integrator="rk23",
            tolerances=MappingProxyType({"rk23": 4e-7, "rosenbrock": 2e-7}),
            car_body=True,
            wheels_on_axles=True,
        ),
        # The articulated bogie keeps the bogie's tolerances of before the candidates' sharing weights.
        VehicleModel(
            "articulated",
            models.MODEL_ARTICULATED,
            "the seed paper's articulated bogie BA: two half-frames "
            "with a yaw joint and a steering linkage, four independent wheels",
            wheelsets=2,
            table_kind="single_wheel",
            unit="wheel pair",
            integrator="rk23",
            ramp_integrator="rk23",
            tolerances=MappingProxyType({"rk23": 3e-6, "rosenbrock": 1e-6}),
            car_body=True,
            wheels_on_axles=False,
            dependent_state=models.consistent_articulated_state,
            pairs_at_centre=True,
        ),
    )
}


def vehicle_model(name: str) -> VehicleModel:
    """The :class:`VehicleModel` named ``name``; ``ValueError`` naming the models if there is none."""
    try:
        return VEHICLE_MODELS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown vehicle model {name!r}; choose one of {', '.join(VEHICLE_MODELS)}") from None


def missing_tolerances(model: VehicleModel, integrator: str) -> list[str]:
    """The default tolerances ``integrator`` takes that ``model.tolerances`` lacks (empty: none)."""
    return [name for name in _TOLERANCES_NEEDED.get(integrator, (integrator,)) if name not in model.tolerances]


def register_vehicle_model(model: VehicleModel) -> VehicleModel:
    """Add a model with equations of its own to :data:`VEHICLE_MODELS`; usable by name from then on.

    ``model.code`` is ``None``, ``model.equations`` a ``numba.njit`` function and
    ``model.state`` its state entries (:class:`VehicleModel`). The kernels call the
    equations directly, so the ones that take them are compiled in each process that uses the
    model (numba's cache cannot key on a function). Raises ``ValueError`` naming what is wrong.
    """
    problems = []
    if not re.fullmatch(r"[a-z][a-z0-9_]*", str(model.name)):
        problems.append(f"name {model.name!r}: lower-case letters, digits and underscores, starting with a letter")
    elif model.name in VEHICLE_MODELS:
        problems.append(f"{model.name!r} is registered already; choose another name")
    if model.code is not None:
        problems.append("code must be None: codes belong to the built-in models")
    if getattr(model.equations, "py_func", None) is None:
        problems.append("equations must be a numba.njit function (the kernels call it)")
    if not model.state or model.wheelsets < 1:
        problems.append("give its state entries (state) and at least one wheelset")
    if model.table_kind not in ("wheelset", "single_wheel"):
        problems.append(f"table_kind {model.table_kind!r}: 'wheelset' or 'single_wheel'")
    for integrator in (model.integrator, model.ramp_integrator):
        missing = missing_tolerances(model, integrator)
        if missing:
            whose = "its tolerance" if missing == [integrator] else f"the {' and '.join(missing)} tolerance"
            whose += "s" if len(missing) > 1 else ""
            problems.append(f"integrator {integrator!r} needs {whose} in tolerances (rk23, rosenbrock)")
    if problems:
        raise ValueError(f"vehicle model {model.name!r}: " + "; ".join(problems))
    VEHICLE_MODELS[model.name] = model
    return model
