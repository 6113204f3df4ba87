"""Numba kernels of the physics (private: call them through their validating wrappers).

- :mod:`~dualrotor_gym.kernels.seal`: seal load and Jacobian (wrapped by
  :mod:`dualrotor_gym.dynamics.seal`; NumPy twin ``tests/seal_reference.py``).
- :mod:`~dualrotor_gym.kernels.newmark`: small dense LU and the constant-speed Newmark engine
  with the seal inline (wrapped by :func:`dualrotor_gym.dynamics.integrate.simulate`, whose
  Python loop is its twin).
- :mod:`~dualrotor_gym.kernels._jit`: ``njit_noalloc``, the compile flags of the kernels that
  allocate nothing (no reference counting on their arrays; the hot per-rotor chain).

Float64 arrays and scalars in, arrays out. Layer: imports only numpy, numba and other
kernels; the envs' step kernels live beside the envs in :mod:`dualrotor_gym.envs._kernels`.
"""
