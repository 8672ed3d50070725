"""What the model kernels take for a vehicle: the inputs of a run, and the linearisation from them.

:func:`kernel_inputs` packs a :class:`~dynamics.vehicles.vehicle.Vehicle`, a track, a creep law and the
friction into the ``model`` tuple of :func:`dynamics._kernels.vehicles.models.right_hand_side`;
:func:`jacobian` linearises the model about a state by central differences. Both the
simulation driver (:mod:`dynamics.simulation.run`, which sizes RK4 steps from the linearisation)
and the stability analyses (:mod:`dynamics.analyses.stability`) use them.
"""

from __future__ import annotations

import numpy as np

from .._kernels.vehicles import models
from .._kernels.vehicles.wheelset_forces import CANDIDATE_FIELDS, WHEEL_FIELDS, new_scratch
from ..creep import creep_law
from ..vehicles.vehicle import Vehicle
from .track import Straight, Track

__all__ = ["kernel_inputs", "jacobian", "STEP"]


def kernel_inputs(vehicle: Vehicle, track: Track, creep: str, friction: float, end: float) -> models.ModelInputs:
    """The :class:`~dynamics._kernels.vehicles.models.ModelInputs` of a run: what the model kernels take."""
    law = creep_law(creep)
    if not 0.0 < friction < 2.0:
        raise ValueError(f"friction coefficient must be in (0, 2), got {friction}")
    p = vehicle.kernel_parameters(friction)
    if vehicle.online is None:
        sources = tuple(table.packed for table in vehicle.tables)
    else:  # the same contact searched at every call (for comparisons)
        from ..contact.online import online_source

        sources = tuple(
            online_source(vehicle.online, pose_slopes=vehicle.online_pose_slopes) for _ in range(vehicle.wheelsets)
        )
    failed_query = np.full(4, np.nan)  # shared: the run's last failed lookup
    scratch = tuple(new_scratch(table.candidates, failed_query) for table in vehicle.tables)
    geometry = tuple(vehicle.wheelset_geometry(w) for w in range(vehicle.wheelsets))
    samples, start, step = track.sampled(end=end)
    bump_x = np.asarray(vehicle.parameters.bump_travel, dtype=float)
    bump_f = np.asarray(vehicle.parameters.bump_force, dtype=float)
    return models.ModelInputs(
        parameters=p, sources=sources, geometry=geometry, scratch=scratch, creep_law=law, track=samples,
        track_start=start, track_step=step, bump_travel=bump_x, bump_force=bump_f,
        equations=0 if vehicle.description.equations is None else vehicle.description.equations,
    )  # fmt: skip


#: Default central-difference step of every state entry: positions [m, rad] and rates [m s-1, rad s-1].
STEP = 1e-7


def jacobian(vehicle: Vehicle, speed: float, *, creep: str = "polach", friction: float = 0.3,
             state: np.ndarray | None = None, step: float = STEP) -> np.ndarray:  # fmt: skip
    """d(dx/dt)/dx of ``vehicle`` at ``speed`` on straight track, by central differences.

    ``state`` defaults to the centred equilibrium (all zero); ``step`` is the perturbation of
    each entry [m, rad, m s-1, rad s-1]. Raises ``ValueError`` if the perturbed states leave
    the contact table.
    """
    if not (np.isfinite(step) and step > 0.0):
        raise ValueError(f"step = {step}: the central-difference step must be a positive number (SI units)")
    inputs = kernel_inputs(vehicle, Track([Straight(100.0)]), creep, friction, 100.0)
    names = vehicle.state_names
    x0 = np.zeros(len(names)) if state is None else np.asarray(state, dtype=float)
    candidates = np.zeros((vehicle.wheelsets, 2, vehicle.table.candidates, len(CANDIDATE_FIELDS)))
    wheels = np.zeros((vehicle.wheelsets, 2, len(WHEEL_FIELDS)))
    matrix = np.zeros((x0.size, x0.size))
    code, entry = models.jacobian(inputs, x0, float(speed), float(step), matrix, candidates, wheels)
    if code != models.EVENT_NONE:
        raise ValueError(f"the linearisation about {names[entry]} left the contact table")
    return matrix
