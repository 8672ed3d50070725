"""The vehicles: their parameters in SI, the bundled presets, and how a vehicle becomes the kernels' record.

:class:`~dynamics.vehicles.vehicle.Vehicle` pairs a model (a wheelset, a bogie, an
articulated bogie) and its :class:`~dynamics.vehicles.vehicle.VehicleParameters` with a
contact table; :mod:`dynamics.vehicles.presets` reads the TOML presets in
``dynamics/data/vehicles/``; :mod:`dynamics.vehicles.linkage` is the articulated bogie's
wheel-alignment linkage and its curve inscription. The models' equations:
``dynamics._kernels.vehicles``.
"""
