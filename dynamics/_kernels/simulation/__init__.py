"""Time-integration kernels: fixed-step and adaptive integrators, and the events watched at each output row."""
