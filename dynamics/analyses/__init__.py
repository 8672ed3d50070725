"""Questions asked of a vehicle: each one built on the simulation, none imported by it.

Linear stability and critical speed (:mod:`~dynamics.analyses.stability`), the quasi-static
wheelset (:mod:`~dynamics.analyses.quasi_static`), creep curves at a table's contact
(:mod:`~dynamics.analyses.creep_curves`), sweeps over speeds, tables and parameters on dask
(:mod:`~dynamics.analyses.sweep`) and the bogie comparison on a tram route
(:mod:`~dynamics.analyses.compare`).
"""
