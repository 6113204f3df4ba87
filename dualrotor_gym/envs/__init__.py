"""Gymnasium environments of the dual rotor with the inter-shaft seal.

``DualRotorSeal-v0`` (:class:`DualRotorSealEnv`): constant speeds, active dampers at
supports against the seal's self-excited vibration. ``import dualrotor_gym`` registers it
with ``max_episode_steps=2000`` (1 s at the default 2 kHz control rate).

Layers: this package imports :mod:`dualrotor_gym.model`; the model never imports Gymnasium.
The physics of a step lives in :mod:`dualrotor_gym.envs.plant` (no Gymnasium there) and the
numba kernel ``dualrotor_gym.model._env_kernels``.
"""

from __future__ import annotations

from dualrotor_gym.envs.seal_env import DualRotorSealEnv

__all__ = ["DualRotorSealEnv"]
