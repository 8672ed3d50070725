"""Vehicle-model kernels: the forces on a wheelset from its contacts, and each model's right-hand side."""
