"""dualrotor-gym: an aero-engine dual rotor with an inter-shaft graphite seal.

Physics lives in :mod:`dualrotor_gym.fe`, :mod:`~dualrotor_gym.dynamics`,
:mod:`~dualrotor_gym.analysis` and :mod:`~dualrotor_gym.kernels` (numpy, scipy, numba only);
the Gymnasium environments in :mod:`dualrotor_gym.envs`. Importing the package registers
``DualRotorSeal-v1`` (the benchmark task), ``DualRotorSeal-v0`` (kept unchanged for the
published numbers) and ``DualRotorSealSpeed-v0`` (the registration imports nothing heavy:
Gymnasium loads the environment module on ``gymnasium.make``).
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]


def _register() -> None:
    try:
        import gymnasium as gym
    except ImportError:  # the physics is usable without Gymnasium
        return
    if "DualRotorSeal-v0" not in gym.registry:
        gym.register(id="DualRotorSeal-v0",
                     entry_point="dualrotor_gym.envs.seal_env:DualRotorSealEnv",
                     vector_entry_point="dualrotor_gym.envs.vector_env:DualRotorSealVectorEnv",
                     max_episode_steps=2000)
    if "DualRotorSeal-v1" not in gym.registry:
        gym.register(id="DualRotorSeal-v1",
                     entry_point="dualrotor_gym.envs.seal_env_v1:DualRotorSealV1Env",
                     vector_entry_point="dualrotor_gym.envs.vector_env_v1:"
                                        "DualRotorSealV1VectorEnv",
                     max_episode_steps=2000)
    if "DualRotorSealSpeed-v0" not in gym.registry:
        gym.register(id="DualRotorSealSpeed-v0",
                     entry_point="dualrotor_gym.envs.speed_env:DualRotorSealSpeedEnv",
                     max_episode_steps=4000)
    if "DualRotorSealSpeed-v1" not in gym.registry:
        gym.register(id="DualRotorSealSpeed-v1",
                     entry_point="dualrotor_gym.envs.speed_env_v1:DualRotorSealSpeedV1Env",
                     vector_entry_point="dualrotor_gym.envs.vector_speed_env:"
                                        "DualRotorSealSpeedVectorEnv",
                     max_episode_steps=4000)
    if "DualRotorSealSpeed-v2" not in gym.registry:
        gym.register(id="DualRotorSealSpeed-v2",
                     entry_point="dualrotor_gym.envs.speed_env_v2:DualRotorSealSpeedV2Env",
                     vector_entry_point="dualrotor_gym.envs.vector_speed_env:"
                                        "DualRotorSealSpeedV2VectorEnv",
                     max_episode_steps=4000)
    if "DualRotorSealSpeed-v3" not in gym.registry:
        gym.register(id="DualRotorSealSpeed-v3",
                     entry_point="dualrotor_gym.envs.speed_env_v3:DualRotorSealSpeedV3Env",
                     vector_entry_point="dualrotor_gym.envs.vector_speed_env:"
                                        "DualRotorSealSpeedV3VectorEnv",
                     max_episode_steps=4000)


_register()
