"""contact_tables: the offline stage, wheel/rail contact geometry tables over (y, psi) or (y, psi, phi).

::

    import contact_tables
    asm = contact_tables.Assembly(wheel="S1002", rail="60E1", inclination=1/40)
    table = contact_tables.build_table(asm)             # xarray.Dataset
    wheel = contact_tables.build_single_wheel_table(asm, phi=[-0.01, 0.0, 0.01])  # one wheel
    contact_tables.write_table(table, "s1002_60e1.nc")  # atomic
    contact_tables.equivalent_conicity(table, 0.003)    # EN 15302 method A
    contact_tables.conicity_result(table, [0.002, 0.003])  # with a status and reason per NaN
    contact_tables.batch.build_many(contact_tables.batch.read_pairs("pairs.csv"), "fleet/")  # dask
    contact_tables.fleet.fleet_summary("fleet/")        # headline numbers of every table
    contact_tables.rolling.solve_rolling(normal, (1e-3, 0.0), 0.0, 0.3)  # Kalker's exact theory

Frames and signs: ``docs/conventions.md``; schema: ``docs/contact_tables.md``.
"""

from profiles_db._lazy import lazy_attributes

#: Where each public name lives: imported on first use (``profiles_db._lazy``).
_WHERE = {
    "batch": ".batch",
    "fleet": ".fleet",
    "rolling": ".rolling",
    "Assembly": ".assembly",
    "BuiltAssembly": ".assembly",
    "ScanSpec": ".build",
    "build_table": ".build",
    "build_single_wheel_table": ".single_wheel",
    "builder_fingerprint": ".build",
    "write_table": ".io",
    "open_table": ".io",
    "equivalent_conicity": ".conicity",
    "conicity_result": ".conicity",
    "ConicityResult": ".conicity",
    "delta_r_function": ".conicity",
    "DeltaR": ".conicity",
    "pack": ".packing",
    "PackedAssembly": "._kernels.search",
    "search_pose": ".search",
    "DEFAULT_Y": ".build",
    "DEFAULT_PSI": ".build",
    "DEFAULT_PHI": ".single_wheel",
    "AssemblyError": ".errors",
    "ContactSearchError": ".errors",
    "GridError": ".errors",
    "TableSchemaError": ".errors",
}
__all__ = list(_WHERE)
__getattr__, __dir__ = lazy_attributes(__name__, _WHERE)
