"""Gymnasium environments of the dual rotor with the inter-shaft seal.

``DualRotorSeal-v0`` (:class:`DualRotorSealEnv`): constant speeds, active dampers at
supports against the seal's self-excited vibration (``max_episode_steps=2000``, 1 s at the
default 2 kHz control rate; native vector env :class:`~dualrotor_gym.envs.vector_env.
DualRotorSealVectorEnv` through ``gymnasium.make_vec``). ``DualRotorSealSpeed-v0``
(:class:`DualRotorSealSpeedEnv`): speed-schedule commands to reach a target operating point
across critical speeds (``max_episode_steps=4000``). ``DualRotorSeal-v1``
(:class:`~dualrotor_gym.envs.seal_env_v1.DualRotorSealV1Env`, native vector env
:class:`~dualrotor_gym.envs.vector_env_v1.DualRotorSealV1VectorEnv`): the v0 plant with the
task re-posed to be learnable (residual observation of the measured signals, log-scale
score, least-stable-mode start; docs/v1.md). ``import dualrotor_gym`` registers all three.

Layers: this package imports fe, dynamics, analysis and kernels; none of them imports
Gymnasium or the envs.
The physics of a step lives in :mod:`dualrotor_gym.envs.plant` (no Gymnasium there) and the
numba kernel ``dualrotor_gym.envs._kernels.step``.
"""

from __future__ import annotations

from dualrotor_gym.envs.seal_env import DualRotorSealEnv
from dualrotor_gym.envs.speed_env import DualRotorSealSpeedEnv

__all__ = ["DualRotorSealEnv", "DualRotorSealSpeedEnv"]
