"""dynamics: the online stage (table interpolation, creep laws, vehicle models, simulation).

The package is in wings, each importing only those listed before it (numba kernels mirrored
in ``dynamics._kernels``):

- :mod:`dynamics.contact`: :class:`ContactTable` packs a contact table for the kernels and
  interpolates it without ever crossing a contact jump; the online search is its reference;
- :mod:`dynamics.creep`: the creep laws, chosen by name;
- :mod:`dynamics.vehicles`: :class:`Vehicle`, its parameters and the bundled presets;
- :mod:`dynamics.simulation`: the :class:`Track`, the kernels' inputs and :func:`simulate`;
- :mod:`dynamics.analyses`: :func:`linear_stability` and :func:`critical_speed`,
  :func:`quasi_static`, :func:`creep_curves`, :func:`sweep` on dask, the bogie comparison;
- on top, :mod:`dynamics.config` (the TOML run files), :mod:`dynamics.plots` and the
  ``wheelrail`` command line (:mod:`dynamics.cli`).
"""

from .analyses.creep_curves import creep_curves
from .analyses.quasi_static import quasi_static
from .analyses.stability import critical_speed, jacobian, least_damping, limit_cycle_amplitudes, linear_stability
from .analyses.sweep import sweep
from .contact.table import FIELDS, ContactTable
from .errors import OutOfTableRangeError, TableMismatchError
from .simulation.run import event_lines, simulate, write_result
from .simulation.track import Curve, Irregularities, Straight, Track, erri_b176_alignment_psd, rational_psd
from .vehicles import presets
from .vehicles.vehicle import Vehicle, VehicleParameters

__all__ = [
    "ContactTable",
    "FIELDS",
    "OutOfTableRangeError",
    "TableMismatchError",
    "simulate",
    "quasi_static",
    "creep_curves",
    "write_result",
    "event_lines",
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
