"""Creep laws: numba functions of one signature, chosen by name from :data:`CREEP_MODELS`.

Every law is ``law(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin)
-> (fx, fy, mz)``: semi-axes [m], Kalker coefficients [1], G [Pa], friction coefficient [1],
normal force [N], creepages [1, 1, m-1]; creep forces on the wheel in the contact plane [N]
and the spin moment about the contact normal [N m], Kalker's signs (the forces oppose the
creepages). Pass the jitted law to a jitted driver as an argument (a first-class function):
numba compiles one driver per law. Found wrong: numba's on-disk cache does not find such a
driver again in a new process (docs/simulation.md, "Compile time").
"""

from .laws import evaluate_batch, fastsim, kalker_linear, polach, shen_hedrick_elkins

#: Registry of creep laws by name.
CREEP_MODELS = {
    "kalker_linear": kalker_linear,
    "shen_hedrick_elkins": shen_hedrick_elkins,
    "polach": polach,
    "fastsim": fastsim,
}

__all__ = ["CREEP_MODELS", "kalker_linear", "shen_hedrick_elkins", "polach", "fastsim", "evaluate_batch"]
