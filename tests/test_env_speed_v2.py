"""``DualRotorSealSpeed-v2``: the HP may run below the LP down to its floor; v1's reward."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import dualrotor_gym  # noqa: F401
from dualrotor_gym.envs.speed_env_v2 import BAND_RATIO
from dualrotor_gym.envs.speed_rewards import TERMS


def test_hp_runs_below_the_lp_down_to_the_floor() -> None:
    """HP at full deceleration, LP held: 779 rad/s^2 x 0.5 ms = 0.39 rad/s a step from
    HP 2600 rpm (272 rad/s) to the floor 0.95 x 2000 rpm (199 rad/s), ~190 steps; 300
    steps end on the floor (v1 would stop at 1.05 x LP)."""
    env = gym.make("DualRotorSealSpeed-v2", max_episode_steps=300)
    u = env.unwrapped
    _, info = env.reset(seed=0)
    assert u.seal_quadrature == "adaptive"
    assert {0.95, BAND_RATIO} <= set(info["stability_grid"]["hp_ratio"].tolist())
    a = np.array([0.0, -1.0], dtype=np.float32)
    for _ in range(300):
        _, r, term, trunc, info = env.step(a)
        assert r == sum(info["reward_terms"][k] for k in TERMS)  # v1's reward, exactly
    assert not term and trunc and info["status"] == "ok"
    # the floor's product, float64 rpm: exact up to the rad/s <-> rpm round trip
    assert info["hp_speed_rpm"] == pytest.approx(0.95 * info["lp_speed_rpm"], rel=1e-12)


def test_v2_passes_gymnasiums_checker() -> None:
    check_env(gym.make("DualRotorSealSpeed-v2", max_episode_steps=5).unwrapped,
              skip_render_check=True)
