"""Contact kernels: table interpolation, the online contact search, and the kinematics at a contact point."""
