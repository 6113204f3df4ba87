"""SHA-256 fingerprints of rollouts that ``layout_hash.py`` does not cover, to compare two
trees (a speed-up must not move a bit): ``DualRotorSeal-v1`` (single env, 300 steps, and its
native vector env, 4 envs, 100 steps), ``DualRotorSealSpeed-v1`` (150 steps) and
``DualRotorSeal-v0`` with sensor noise, velocities, the previous action and clipped
actions (300 steps of seeded random actions times 1.5). Observations, rewards and reward
terms go into the hashes.

Usage: ``python experiments/rollout_digests.py`` in each tree (fresh processes, no
``OPENBLAS_NUM_THREADS``), then compare the lines. No reference values are stored: the bits
depend on the machine's BLAS. Issue 16's second pass: the same lines on ``main`` and on the
branch (2026-12-17, the 2-core development machine).
"""

from __future__ import annotations

import hashlib
import warnings
from typing import Any

import gymnasium as gym
import numpy as np

import dualrotor_gym  # noqa: F401  (registers the env ids)


def _digest(arrays: list[Any]) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return h.hexdigest()


def single(env_id: str, steps: int, scale: float = 1.0, **kwargs: Any) -> str:
    """Hash of a seeded rollout of one env (resets on episode end)."""
    env = gym.make(env_id, **kwargs)
    obs, _ = env.reset(seed=11)
    env.action_space.seed(3)
    out: list[Any] = [obs]
    for _ in range(steps):
        obs, reward, term, trunc, info = env.step(env.action_space.sample() * scale)
        out += [obs, [reward], list(info["reward_terms"].values())]
        if term or trunc:
            obs, _ = env.reset()
    return _digest(out)


def vector(env_id: str, n_envs: int, steps: int) -> str:
    """Hash of a seeded rollout of the native vector env."""
    env = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point")
    obs, _ = env.reset(seed=5)
    env.action_space.seed(2)
    out: list[Any] = [obs]
    for _ in range(steps):
        obs, reward, *_ = env.step(env.action_space.sample())
        out += [obs, reward]
    return _digest(out)


def main() -> None:
    warnings.simplefilter("ignore", DeprecationWarning)  # v0 is out of date (on purpose)
    print("seal_v1        ", single("DualRotorSeal-v1", 300))
    print("seal_v1_vector ", vector("DualRotorSeal-v1", 4, 100))
    print("speed_v1       ", single("DualRotorSealSpeed-v1", 150))
    print("seal_v0_options", single("DualRotorSeal-v0", 300, scale=1.5, sensor_noise=1e-7,
                                    observe_velocity=True, observe_action=True,
                                    k_s=(2e7, 6e7)))


if __name__ == "__main__":
    main()
