"""The finite-element model: rotor files (TOML) -> validated specs -> element matrices ->
the assembled :class:`~dualrotor_gym.fe.assembly.RotorSystem`.

Layer: imports only :mod:`dualrotor_gym.errors` (and numpy, scipy).
"""
