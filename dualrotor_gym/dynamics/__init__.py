"""The time domain: the seal law, excitation (speeds, unbalance), the reduced-order model,
Newmark integration and its :class:`~dualrotor_gym.dynamics.results.SimulationResult`.

Layer: imports :mod:`dualrotor_gym.fe`, :mod:`dualrotor_gym.kernels` and
:mod:`dualrotor_gym.errors`; never :mod:`dualrotor_gym.analysis` or the envs.
"""
