"""dynamics: the online stage (table interpolation, creep laws, vehicle models, simulation).

``dynamics.ContactTable`` packs a contact table for the numba kernels and interpolates it
without ever crossing a contact jump; :func:`simulate` runs a wheelset or bogie model
(:mod:`dynamics.vehicle`) on a :class:`Track`; :func:`linear_stability` gives eigenvalues
against speed; :func:`sweep` runs an analysis over a grid of speeds, tables and parameters
on dask; :func:`quasi_static` holds a wheelset at a series of lateral displacements and
gives its contact forces and Y/Q; :func:`creep_curves` puts every creep law through each
creepage at a table's contact. The ``wheelrail`` command line lives in :mod:`dynamics.cli`.
"""

from . import presets
from .creep_curves import creep_curves
from .errors import OutOfTableRangeError, TableMismatchError
from .quasi_static import quasi_static
from .simulate import simulate, write_result
from .stability import critical_speed, jacobian, least_damping, limit_cycle_amplitudes, linear_stability
from .sweep import sweep
from .table import FIELDS, ContactTable
from .track import Curve, Irregularities, Straight, Track, erri_b176_alignment_psd, rational_psd
from .vehicle import Vehicle, VehicleParameters

__all__ = [
    "ContactTable",
    "FIELDS",
    "OutOfTableRangeError",
    "TableMismatchError",
    "simulate",
    "quasi_static",
    "creep_curves",
    "write_result",
    "jacobian",
    "least_damping",
    "sweep",
    "linear_stability",
    "critical_speed",
    "limit_cycle_amplitudes",
    "Track",
    "Straight",
    "Curve",
    "Irregularities",
    "rational_psd",
    "erri_b176_alignment_psd",
    "Vehicle",
    "VehicleParameters",
    "presets",
]
