"""Creep curves: each creep law's force against creepage at one contact of a table.

:func:`creep_curves` takes the touching contact of a table's centred wheelset (its semi-axes
scaled to the normal load as N^(1/3), its Kalker coefficients, the assembly's shear modulus)
and sweeps pure longitudinal creepage, pure lateral creepage and pure spin through every law
of :data:`dynamics.creep.CREEP_LAWS`. The creepages are given in units of each direction's
*saturation creepage*, where Kalker's linear force reaches mu N (longitudinal
``mu N / (G a b C11)``, lateral ``mu N / (G a b C22)``, spin ``mu N / (G (a b)^1.5 C23)``),
so that the laws' knees and limits compare at a glance. ``wheelrail creep-curves`` is its
command line.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from contact_tables import BuiltAssembly

from ..contact.table import ContactTable
from ..creep import CREEP_LAWS, CreepContact, creep_law, evaluate_batch

__all__ = ["creep_curves", "DIRECTIONS"]

#: The three sweeps, in the order of the creep laws' creepage arguments, and the force each drives.
DIRECTIONS = {"longitudinal": "creep_force_x", "lateral": "creep_force_y", "spin": "creep_force_y"}


def creep_curves(table: ContactTable, normal_load: float, *, friction: float = 0.3, laws=None, points: int = 121,
                 up_to: float = 5.0, speed: float = 20.0) -> xr.Dataset:  # fmt: skip
    """Every law's creep forces against pure longitudinal, lateral and spin creepage.

    Parameters
    ----------
    table : dynamics.ContactTable
        Its touching contact of the left wheel at ``y = psi = 0`` is the contact.
    normal_load : float
        Normal force of the contact. [N]
    friction : float
        Friction coefficient mu. [1]
    laws : sequence of str, optional
        Creep law specs (names in :data:`dynamics.creep.CREEP_LAWS`, or
        ``"fastsim:grid=20x30"``: :func:`dynamics.creep.creep_law`); default every law.
    points : int
        Creepages per sweep, from 0 to ``up_to`` saturation creepages.
    up_to : float
        The sweeps' end, in saturation creepages. [1]
    speed : float
        Rolling speed; the slip velocity is it times the creepage (only Polach's falling
        friction depends on it). [m s-1]

    Returns
    -------
    xarray.Dataset
        Dims ``law``, ``direction`` (longitudinal, lateral, spin) and ``saturation``
        (creepage over the saturation creepage, 0 to ``up_to``): ``creepage`` [1, 1,
        m-1], ``creep_force_x``, ``creep_force_y`` [N] and ``spin_moment`` [N m] (Kalker's signs:
        the forces oppose the creepages); attrs: the contact (semi-axes, Kalker coefficients,
        shear modulus, normal load, friction).
    """
    laws = list(CREEP_LAWS) if laws is None else list(laws)
    codes = [creep_law(name) for name in laws]
    if not normal_load > 0.0 or not 0.0 < friction < 2.0:
        raise ValueError(f"need normal_load > 0 N and friction in (0, 2), got {normal_load} N, {friction}")
    assembly = BuiltAssembly.of(table)
    shear_modulus = assembly.shear_modulus
    contact = table.touching(0.0, 0.0)
    size = np.cbrt(normal_load / assembly.reference_load)  # Hertz: the semi-axes grow as N^(1/3)
    a, b = float(contact["semi_axis_a"][0]) * size, float(contact["semi_axis_b"][0]) * size
    c11, c22, c23, c33 = (float(contact[f"kalker_{name}"][0]) for name in ("c11", "c22", "c23", "c33"))
    mu_n = friction * normal_load
    saturation = np.array([mu_n / (shear_modulus * a * b * c11), mu_n / (shear_modulus * a * b * c22),
                           mu_n / (shear_modulus * (a * b) ** 1.5 * c23)])  # fmt: skip
    saturations = np.linspace(0.0, up_to, points)
    creepage = saturation[:, None] * saturations[None, :]  # (direction, point)
    forces = np.zeros((len(laws), len(DIRECTIONS), points, 3))
    contact_of_law = CreepContact(a, b, c11, c22, c23, c33, shear_modulus, friction, normal_load)
    for n, code in enumerate(codes):
        for column in range(len(DIRECTIONS)):
            inputs = np.zeros((points, 3))
            inputs[:, column] = creepage[column]
            evaluate_batch(code, contact_of_law, float(speed), inputs, forces[n, column])
    dims = ("law", "direction", "saturation")
    result = xr.Dataset(
        {
            "creepage": (dims[1:], creepage, {"units": "1 (spin: m-1)", "long_name": "creepage"}),
            "creep_force_x": (dims, forces[..., 0], {"units": "N", "long_name": "longitudinal creep force"}),
            "creep_force_y": (dims, forces[..., 1], {"units": "N", "long_name": "lateral creep force"}),
            "spin_moment": (dims, forces[..., 2], {"units": "N m", "long_name": "spin moment"}),
        },
        coords={"law": laws, "direction": list(DIRECTIONS),
                "saturation": ("saturation", saturations, {"units": "1",
                                                           "long_name": "creepage / saturation creepage"})},
    )  # fmt: skip
    result.attrs.update(semi_axis_a=a, semi_axis_b=b, kalker_c11=c11, kalker_c22=c22, kalker_c23=c23,
                        kalker_c33=c33, shear_modulus=shear_modulus, normal_load=float(normal_load),
                        friction=float(friction), speed=float(speed), table=table.attrs.get("title", ""))  # fmt: skip
    return result
