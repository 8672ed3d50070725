"""Creep laws: numba functions of one signature, chosen by name from :data:`CREEP_MODELS`.

Every law is ``law(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin)
-> (fx, fy, mz)``: semi-axes [m], Kalker coefficients [1], G [Pa], friction coefficient [1],
normal force [N], creepages [1, 1, m-1]; creep forces on the wheel in the contact plane [N]
and the spin moment about the contact normal [N m], Kalker's signs (the forces oppose the
creepages). The simulation kernels take a law as a :class:`CreepLaw` (its integer code and
its options, :func:`creep_law` of its spec) and call :func:`creep_forces`, which branches to
it: numba's on-disk cache does not find a kernel again in a new process when its arguments
hold a function (docs/simulation.md, "Compile time").

A spec is a name of :data:`CREEP_MODELS`, optionally with options after a colon:

- ``"fastsim:grid=20x30"``: FASTSIM on 20 strips across the ellipse, 30 elements along each
  (``"fastsim"`` is 40 x 40);
- ``"polach:ka=1,ks=0.4,a=0.4,b=0.6"``: Polach's 2005 extension for traction, any of its
  reduction factors k_A and k_S (``ka``, ``ks``, 0 < k_S <= k_A <= 1), the ratio A = mu_inf /
  mu0 (``a``, 0 < A <= 1) and the decay B of the friction with the slip velocity (``b``, in
  s/m, >= 0); the defaults ``ka=1,ks=1,a=1,b=0`` are the 1999 model.
"""

import math
import re
from typing import NamedTuple

from .._kernels.creep_laws import (
    FASTSIM,
    FASTSIM_ELEMENTS,
    FASTSIM_STRIPS,
    KALKER_LINEAR,
    MAX_FASTSIM_GRID,
    N_OPTIONS,
    POLACH,
    POLACH_DEFAULTS,
    POLACH_OPTIONS,
    SHEN_HEDRICK_ELKINS,
    creep_forces,
    evaluate_batch,
    fastsim,
    fastsim_on_grid,
    kalker_linear,
    polach,
    polach_extended,
    shen_hedrick_elkins,
)

#: Registry of creep laws by name.
CREEP_MODELS = {
    "kalker_linear": kalker_linear,
    "shen_hedrick_elkins": shen_hedrick_elkins,
    "polach": polach,
    "fastsim": fastsim,
}
#: The laws' integer codes (:class:`CreepLaw`).
CREEP_CODES = {
    "kalker_linear": KALKER_LINEAR,
    "shen_hedrick_elkins": SHEN_HEDRICK_ELKINS,
    "polach": POLACH,
    "fastsim": FASTSIM,
}
#: What a creep law spec may be, for error messages.
ACCEPTED_SPECS = (
    f"{', '.join(CREEP_MODELS)}, fastsim:grid=STRIPSxELEMENTS (default {FASTSIM_STRIPS}x{FASTSIM_ELEMENTS}) or "
    "polach:ka=..,ks=..,a=..,b=.. (any of them; default ka=1,ks=1,a=1,b=0)"
)

__all__ = [
    "ACCEPTED_SPECS",
    "MAX_FASTSIM_GRID",
    "CREEP_MODELS",
    "CREEP_CODES",
    "CreepLaw",
    "creep_law",
    "creep_forces",
    "kalker_linear",
    "shen_hedrick_elkins",
    "polach",
    "polach_extended",
    "fastsim",
    "fastsim_on_grid",
    "evaluate_batch",
]


class CreepLaw(NamedTuple):
    """A creep law as the kernels take it (``_kernels.creep_laws``): its code and its :data:`N_OPTIONS` options.

    The options are a tuple of floats, not an array: the kernels take them by value, without
    the reference counting an array would cost at every call.
    """

    code: int
    options: tuple[float, float, float, float]


def creep_law(spec: str) -> CreepLaw:
    """The kernels' :class:`CreepLaw` of a spec (module docstring).

    Raises ``ValueError`` naming the spec and what is accepted.
    """
    name, colon, text = str(spec).partition(":")
    if name not in CREEP_MODELS:
        raise ValueError(f"unknown creep law {spec!r}; accepted: {ACCEPTED_SPECS}")
    options = ()
    if name == "fastsim":
        options = _fastsim_grid(spec, text) if colon else (FASTSIM_STRIPS, FASTSIM_ELEMENTS)
    elif name == "polach":
        options = _polach_options(spec, text) if colon else POLACH_DEFAULTS
    elif colon:
        raise ValueError(f"creep law {spec!r}: {name} takes no options; accepted: {ACCEPTED_SPECS}")
    return CreepLaw(CREEP_CODES[name], tuple(float(v) for v in options) + (0.0,) * (N_OPTIONS - len(options)))


def _fastsim_grid(spec: str, text: str) -> tuple[int, int]:
    grid = re.fullmatch(r"grid=([0-9]+)x([0-9]+)", text)
    if grid is None:
        raise ValueError(
            f"creep law {spec!r}: fastsim takes grid=STRIPSxELEMENTS, two whole numbers (e.g. fastsim:grid=20x30)"
        )
    strips, elements = int(grid[1]), int(grid[2])
    if not (1 <= strips <= MAX_FASTSIM_GRID and 1 <= elements <= MAX_FASTSIM_GRID):
        raise ValueError(f"creep law {spec!r}: strips and elements must each be 1 to {MAX_FASTSIM_GRID}")
    return strips, elements


def _polach_options(spec: str, text: str) -> tuple[float, ...]:
    values = dict(zip(POLACH_OPTIONS, POLACH_DEFAULTS, strict=True))
    for item in text.split(","):
        key, equals, value = item.partition("=")
        if key not in values or not equals:
            raise ValueError(
                f"creep law {spec!r}: polach takes {', '.join(f'{k}=NUMBER' for k in POLACH_OPTIONS)}, separated by "
                "commas (e.g. polach:ka=1,ks=0.4,a=0.4,b=0.6)"
            )
        try:
            values[key] = float(value)
        except ValueError:
            raise ValueError(f"creep law {spec!r}: {key}={value!r} is not a number") from None
    k_adhesion, k_slip, ratio, decay = (values[key] for key in POLACH_OPTIONS)
    if not all(math.isfinite(v) for v in values.values()):
        raise ValueError(f"creep law {spec!r}: the options must be finite numbers")
    if not 0.0 < k_slip <= k_adhesion <= 1.0:
        raise ValueError(f"creep law {spec!r}: needs 0 < ks <= ka <= 1 (Polach 2005), got ka={k_adhesion}, ks={k_slip}")
    if not 0.0 < ratio <= 1.0 or decay < 0.0:
        raise ValueError(f"creep law {spec!r}: needs 0 < a <= 1 and b >= 0 [s/m], got a={ratio}, b={decay}")
    return k_adhesion, k_slip, ratio, decay
