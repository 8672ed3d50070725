"""Creep laws: numba functions of one signature, chosen by name from the registry :data:`CREEP_LAWS`.

Every law is ``law(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin)
-> (fx, fy, mz)``: semi-axes [m], Kalker coefficients [1], G [Pa], friction coefficient [1],
normal force [N], creepages [1, 1, m-1]; creep forces on the wheel in the contact plane [N]
and the spin moment about the contact normal [N m], Kalker's signs (the forces oppose the
creepages). The simulation kernels take a built-in law as a :class:`CreepLaw` (its integer code and
its options, :func:`creep_law` of its spec) and call :func:`creep_forces`, which branches to
it: numba's on-disk cache does not find a kernel again in a new process when its arguments
hold a function (docs/simulation.md, "Compile time"). A law added with
:func:`register_creep_law` is one entry and its numba function; the kernels call that
function directly (:class:`RegisteredCreepLaw`), compiled in each process that uses it.

A spec is a name of :data:`CREEP_LAWS`, optionally with options after a colon:

- ``"fastsim:grid=20x30"``: FASTSIM on 20 strips across the ellipse, 30 elements along each
  (``"fastsim"`` is 40 x 40);
- ``"exact_table"``: Kalker's exact theory interpolated from a creep table
  (``contact_tables.creep_table``; the bundled one is for nu = 0.28), ``"exact_table:file=PATH"``
  from one's own (``wheelrail creep-table``);
- ``"polach:ka=1,ks=0.4,a=0.4,b=0.6"``: Polach's 2005 extension for traction, any of its
  reduction factors k_A and k_S (``ka``, ``ks``, 0 < k_S <= k_A <= 1), the ratio A = mu_inf /
  mu0 (``a``, 0 < A <= 1) and the decay B of the friction with the slip velocity (``b``, in
  s/m, >= 0); the defaults ``ka=1,ks=1,a=1,b=0`` are the 1999 model.
"""

import functools
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .._kernels.creep.laws import (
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
    CreepContact,
    CreepTable,
    PolachTraction,
    RegisteredCreepLaw,
    creep_forces,
    evaluate_batch,
    fastsim,
    fastsim_on_grid,
    kalker_linear,
    polach,
    polach_extended,
    shen_hedrick_elkins,
    subtract_linear_near_rest,
    tabulated,
)

__all__ = [
    "CREEP_LAWS",
    "CreepLawEntry",
    "MAX_FASTSIM_GRID",
    "CreepLaw",
    "CreepContact",
    "PolachTraction",
    "RegisteredCreepLaw",
    "CreepTable",
    "DEFAULT_CREEP_TABLE",
    "tabulated_law",
    "exact_table",
    "accepted_specs",
    "creep_law",
    "creep_forces",
    "register_creep_law",
    "kalker_linear",
    "shen_hedrick_elkins",
    "polach",
    "polach_extended",
    "fastsim",
    "fastsim_on_grid",
    "evaluate_batch",
]


class CreepLaw(NamedTuple):
    """A built-in creep law as the kernels take it (``_kernels.creep.laws``): its code and its four options.

    The options are a tuple of floats, not an array: the kernels take them by value, without
    the reference counting an array would cost at every call.
    """

    code: int
    options: tuple[float, float, float, float]


@dataclass(frozen=True)
class CreepLawEntry:
    """One creep law of :data:`CREEP_LAWS`.

    Attributes
    ----------
    name : str
        The law's name in specs, TOML files and the command line.
    function : numba function
        ``law(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin)
        -> (fx, fy, mz)`` (module docstring), with the default options if the law has any; for
        a tabulated law a Python function on its default table (the kernels take its table).
    summary : str
        One line for listings and error messages.
    code : int or None
        A built-in law's code in the kernels' dispatch (:class:`CreepLaw`); ``None`` for a
        registered law, which the kernels call as :class:`RegisteredCreepLaw`.
    options : callable or None
        ``options(spec, text) -> tuple of floats`` parses the text after the colon of a spec;
        ``None``: the law takes no options.
    defaults : tuple of float
        The options of a spec without a colon.
    accepted : str
        How the law's specs are written, for error messages.
    tabulated : callable or None
        ``tabulated(spec, text) -> CreepTable``: a tabulated law's table from the text after the
        colon (``None``: no colon).
    """

    name: str
    function: Callable
    summary: str
    code: int | None = None
    options: Callable[[str, str], tuple[float, ...]] | None = None
    defaults: tuple[float, ...] = ()
    accepted: str = ""
    tabulated: Callable[[str, str | None], CreepTable] | None = None

    def law(self, spec: str, text: str | None) -> CreepLaw | RegisteredCreepLaw | CreepTable:
        """The kernels' law of this entry, ``text`` the options after the colon (``None``: no colon)."""
        if self.tabulated is not None:
            return self.tabulated(spec, text)
        if text is not None and self.options is None:
            raise ValueError(f"creep law {spec!r}: {self.name} takes no options; accepted: {accepted_specs()}")
        if self.code is None:
            return RegisteredCreepLaw(self.function)
        options = self.defaults if text is None else self.options(spec, text)
        return CreepLaw(self.code, tuple(float(v) for v in options) + (0.0,) * (N_OPTIONS - len(options)))


#: The creep laws by name: the four built in, then any :func:`register_creep_law` added.
CREEP_LAWS: dict[str, CreepLawEntry] = {}


def accepted_specs() -> str:
    """What a creep law spec may be, for error messages: every name, then the forms with options."""
    forms = " or ".join(sorted(entry.accepted for entry in CREEP_LAWS.values() if entry.accepted))
    return ", ".join([*CREEP_LAWS, forms] if forms else CREEP_LAWS)


def creep_law(spec: str) -> CreepLaw | RegisteredCreepLaw | CreepTable:
    """The kernels' law of a spec (module docstring).

    Raises ``ValueError`` naming the spec and what is accepted.
    """
    name, colon, text = str(spec).partition(":")
    if name not in CREEP_LAWS:
        raise ValueError(f"unknown creep law {spec!r}; accepted: {accepted_specs()}")
    return CREEP_LAWS[name].law(str(spec), text if colon else None)


def register_creep_law(name: str, function: Callable, summary: str) -> CreepLawEntry:
    """Add a creep law to :data:`CREEP_LAWS`: usable by name wherever a law is named from then on.

    Parameters
    ----------
    name : str
        Lower-case letters, digits and underscores, starting with a letter; not a law's already.
    function : numba function
        ``numba.njit``-compiled ``law(a, b, c11, c22, c23, c33, shear_modulus, friction, normal,
        xi_x, xi_y, spin) -> (fx, fy, mz)``, in the units and signs of the module docstring. A
        registered law takes no options.
    summary : str
        One line saying what the law is.

    Returns
    -------
    CreepLawEntry
        The new entry. The kernels that take the law are compiled in each process that uses
        it (numba's cache cannot key on a function, so each such process also adds a few MB of
        kernels to numba's cache folder that no later one finds); the built-in laws' stay cached.
    """
    if not re.fullmatch(r"[a-z][a-z0-9_]*", str(name)):
        raise ValueError(f"creep law name {name!r}: lower-case letters, digits and underscores, starting with a letter")
    if name in CREEP_LAWS:
        raise ValueError(f"creep law {name!r} is registered already; choose another name")
    if getattr(function, "py_func", None) is None:
        raise TypeError(f"creep law {name!r}: compile the function with numba.njit (the kernels call it directly)")
    entry = CreepLawEntry(name, function, summary)
    CREEP_LAWS[name] = entry
    return entry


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


#: The creep table ``exact_table`` interpolates by default: nu = 0.28 (``contact_tables.creep_table``'s defaults).
DEFAULT_CREEP_TABLE = Path(__file__).parents[1] / "data" / "creep" / "exact_nu028.nc"


@functools.cache
def tabulated_law(path: str | Path = DEFAULT_CREEP_TABLE) -> CreepTable:
    """A creep table file (``contact_tables.creep_table``) as the kernels take it, read once per file and process.

    Read with netCDF4 (this wing stays free of xarray). Raises ``FileNotFoundError``, or
    ``ValueError`` naming the file and what is wrong, for a file that is not a creep table.
    """
    import netCDF4

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such creep table")
    names = ("ratio", "t_size", "angle", "spin_angle", "c11", "c22", "c23", "c33", "force_along", "force_across",
             "moment_z")  # fmt: skip
    try:
        with netCDF4.Dataset(path) as table:
            kind = getattr(table, "table_kind", None)
            full_slip = float(getattr(table, "full_slip", 1e6))
            found = {name: np.asarray(table.variables[name][:], dtype=np.float64) for name in names
                     if name in table.variables}  # fmt: skip
    except OSError as error:
        raise ValueError(f"{path}: not a readable NetCDF creep table ({error})") from None
    missing = [name for name in names if name not in found]
    if kind != "creep_forces" or missing:
        raise ValueError(f"{path}: not a creep table of this version (table_kind {kind!r}, missing {missing}); "
                         "build one with 'wheelrail creep-table'")  # fmt: skip
    t = found["t_size"]
    with np.errstate(divide="ignore"):
        sizes = np.where(t <= 1.0, t, np.minimum(1.0 / (2.0 - t), full_slip))  # the nodes' m (creep_table)
    values = np.stack([found[name] for name in names[8:]], axis=-1)
    coefficients = (found[name] for name in ("c11", "c22", "c23", "c33"))
    subtract_linear_near_rest(t, sizes, found["angle"], found["spin_angle"], *coefficients, values)
    axes = [np.ascontiguousarray(axis) for axis in (np.log(found["ratio"]), t, found["angle"], found["spin_angle"])]
    return CreepTable(*axes, _cache_line_aligned(values.ravel()))


def _cache_line_aligned(values: np.ndarray) -> np.ndarray:
    """``values`` as float32 (the builder's precision), starting on a 64-byte boundary.

    The law reads six neighbouring values per corner; where such runs straddle cache lines
    the law ran up to 1.4 times slower (``tools/bench_compare.py --what creep``).
    """
    buffer = np.empty(values.size + 16, dtype=np.float32)
    start = (-buffer.ctypes.data // 4) % 16
    aligned = buffer[start : start + values.size]
    aligned[:] = values
    return aligned


def _exact_table(spec: str, text: str | None) -> CreepTable:
    if text is None:
        return tabulated_law()
    if not text.startswith("file="):
        raise ValueError(f"creep law {spec!r}: exact_table takes file=PATH (a creep table, 'wheelrail creep-table')")
    return tabulated_law(Path(text[len("file=") :]).expanduser().resolve())


def exact_table(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin):
    """The law ``exact_table`` on the default creep table, with every law's arguments."""
    return tabulated(tabulated_law(), a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin)


CREEP_LAWS.update(
    (entry.name, entry)
    for entry in (
        CreepLawEntry("kalker_linear", kalker_linear, "Kalker's linear theory, unsaturated", KALKER_LINEAR),
        CreepLawEntry(
            "shen_hedrick_elkins",
            shen_hedrick_elkins,
            "Kalker's linear forces saturated after Shen, Hedrick and Elkins (1983)",
            SHEN_HEDRICK_ELKINS,
        ),
        CreepLawEntry(
            "polach",
            polach,
            "Polach's law (1999), with his 2005 options for traction",
            POLACH,
            _polach_options,
            POLACH_DEFAULTS,
            "polach:ka=..,ks=..,a=..,b=.. (any of them; default ka=1,ks=1,a=1,b=0)",
        ),
        CreepLawEntry(
            "fastsim",
            fastsim,
            "Kalker's FASTSIM on a grid of strips and elements",
            FASTSIM,
            _fastsim_grid,
            (FASTSIM_STRIPS, FASTSIM_ELEMENTS),
            f"fastsim:grid=STRIPSxELEMENTS (default {FASTSIM_STRIPS}x{FASTSIM_ELEMENTS})",
        ),
        CreepLawEntry(
            "exact_table",
            exact_table,
            "Kalker's exact theory interpolated from a creep table (contact_tables.creep_table)",
            accepted="exact_table:file=PATH (default: the bundled table, nu = 0.28)",
            tabulated=_exact_table,
        ),
    )
)
