"""Numba step kernels of the environments (private to :mod:`dualrotor_gym.envs`).

- :mod:`~dualrotor_gym.envs._kernels.step`: one control step of ``DualRotorSeal-v0``
  (Newmark substeps with the seal inline, reduced model).
- :mod:`~dualrotor_gym.envs._kernels.newton`: Newton on the seal DOFs with a kept Jacobian.
- :mod:`~dualrotor_gym.envs._kernels.speed`: the speed-schedule env's step.
- :mod:`~dualrotor_gym.envs._kernels.vector`: the batched step of the native vector env.

Layer: imports only numpy, numba and :mod:`dualrotor_gym.kernels`.
"""
