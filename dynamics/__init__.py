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

from profiles_db._lazy import lazy_attributes

#: Where each public name lives: imported on first use (``profiles_db._lazy``).
_WHERE = {
    "ContactTable": ".contact.table",
    "FIELDS": ".contact.table",
    "OutOfTableRangeError": ".errors",
    "TableMismatchError": ".errors",
    "simulate": ".simulation.run",
    "quasi_static": ".analyses.quasi_static",
    "creep_curves": ".analyses.creep_curves",
    "write_result": ".simulation.run",
    "event_lines": ".simulation.run",
    "jacobian": ".analyses.stability",
    "least_damping": ".analyses.stability",
    "sweep": ".analyses.sweep",
    "linear_stability": ".analyses.stability",
    "critical_speed": ".analyses.stability",
    "limit_cycle_amplitudes": ".analyses.stability",
    "Track": ".simulation.track",
    "Straight": ".simulation.track",
    "Curve": ".simulation.track",
    "Irregularities": ".simulation.track",
    "rational_psd": ".simulation.track",
    "erri_b176_alignment_psd": ".simulation.track",
    "Vehicle": ".vehicles.vehicle",
    "VehicleParameters": ".vehicles.vehicle",
    "presets": ".vehicles.presets",
}
__all__ = list(_WHERE)
__getattr__, __dir__ = lazy_attributes(__name__, _WHERE)
