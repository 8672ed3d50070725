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

from . import batch, fleet, rolling
from ._kernels.search import PackedAssembly
from .assembly import Assembly, BuiltAssembly
from .build import DEFAULT_PSI, DEFAULT_Y, ScanSpec, build_table, builder_fingerprint
from .conicity import ConicityResult, DeltaR, conicity_result, delta_r_function, equivalent_conicity
from .errors import AssemblyError, ContactSearchError, GridError, TableSchemaError
from .io import open_table, write_table
from .packing import pack
from .search import search_pose
from .single_wheel import DEFAULT_PHI, build_single_wheel_table

__all__ = [
    "batch",
    "fleet",
    "rolling",
    "Assembly",
    "BuiltAssembly",
    "ScanSpec",
    "build_table",
    "build_single_wheel_table",
    "builder_fingerprint",
    "write_table",
    "open_table",
    "equivalent_conicity",
    "conicity_result",
    "ConicityResult",
    "delta_r_function",
    "DeltaR",
    "pack",
    "PackedAssembly",
    "search_pose",
    "DEFAULT_Y",
    "DEFAULT_PSI",
    "DEFAULT_PHI",
    "AssemblyError",
    "ContactSearchError",
    "GridError",
    "TableSchemaError",
]
