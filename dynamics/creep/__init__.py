"""Creep laws: numba functions of one signature, chosen by name from :data:`CREEP_MODELS`.

Every law is ``law(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin)
-> (fx, fy, mz)``: semi-axes [m], Kalker coefficients [1], G [Pa], friction coefficient [1],
normal force [N], creepages [1, 1, m-1]; creep forces on the wheel in the contact plane [N]
and the spin moment about the contact normal [N m], Kalker's signs (the forces oppose the
creepages). The simulation kernels take a law's integer code (:data:`CREEP_CODES`) and call
:func:`creep_forces`, which branches to it: numba's on-disk cache does not find a kernel
again in a new process when its arguments hold a function (docs/simulation.md, "Compile
time").
"""

from .laws import (
    FASTSIM,
    KALKER_LINEAR,
    POLACH,
    SHEN_HEDRICK_ELKINS,
    creep_forces,
    evaluate_batch,
    fastsim,
    kalker_linear,
    polach,
    shen_hedrick_elkins,
)

#: Registry of creep laws by name.
CREEP_MODELS = {
    "kalker_linear": kalker_linear,
    "shen_hedrick_elkins": shen_hedrick_elkins,
    "polach": polach,
    "fastsim": fastsim,
}
#: The laws' integer codes, as the simulation kernels take them (:func:`creep_forces`).
CREEP_CODES = {
    "kalker_linear": KALKER_LINEAR,
    "shen_hedrick_elkins": SHEN_HEDRICK_ELKINS,
    "polach": POLACH,
    "fastsim": FASTSIM,
}

__all__ = [
    "CREEP_MODELS",
    "CREEP_CODES",
    "creep_forces",
    "kalker_linear",
    "shen_hedrick_elkins",
    "polach",
    "fastsim",
    "evaluate_batch",
]
