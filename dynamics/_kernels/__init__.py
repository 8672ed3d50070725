"""numba kernels of the online stage: plain floats and contiguous float64 arrays, SI units.

One subpackage per wing of ``dynamics``, each importing only those before it: ``contact``
(table lookup, online search, contact kinematics), ``creep`` (the laws), ``vehicles``
(wheelset forces, the models' right-hand sides), ``simulation`` (integrators, events);
``_jit`` sets the numba options for all of them.
"""
