"""Running a vehicle along a track: the track, the kernels' inputs, the run and its results.

:mod:`~dynamics.simulation.track` describes the track (straights, curves, irregularities);
:mod:`~dynamics.simulation.inputs` gathers a vehicle, its contact and creep law into what
the kernels take; :mod:`~dynamics.simulation.run` integrates the equations in time, watches
the events and writes the result as NetCDF. Integrators and events:
``dynamics._kernels.simulation``.
"""
