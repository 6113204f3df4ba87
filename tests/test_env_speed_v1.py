"""``DualRotorSealSpeed-v1``: reward = sum of its terms, the native vector env equals the
``SyncVectorEnv`` of single envs, ``-v0`` unchanged by the new version."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import dualrotor_gym  # noqa: F401
from dualrotor_gym.envs.speed_env_v1 import grid_growth
from dualrotor_gym.envs.speed_rewards import TERMS, track_distance
from dualrotor_gym.envs.vector_speed_env import COMPARED_INFO
from dualrotor_gym.errors import ParameterError

STEPS = 12  # a short time limit: autoreset happens within the test


def _actions(rng: np.random.Generator, n: int, n_act: int) -> np.ndarray:
    # beyond +-1 at times (clipping is part of what is compared)
    return rng.uniform(-1.3, 1.3, (n, n_act)).astype(np.float32)


def test_reward_is_the_sum_of_its_terms_exactly() -> None:
    env = gym.make("DualRotorSealSpeed-v1", control_forces=True)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(5):
        _, r, _, _, info = env.step(_actions(rng, 1, env.action_space.shape[0])[0])
        terms = info["reward_terms"]
        assert tuple(terms) == TERMS
        assert r == sum(terms[k] for k in TERMS)  # left to right (0 + x is x): exact
        assert -1.0 <= terms["track"] <= 0.0 and -0.5 <= terms["vibration"] <= 0.0


def test_track_distance_closed_form() -> None:
    # d = mean_k |w - t| / |t - s|, capped at 1: (0.5 + 0.25) / 2 and the cap
    s, t = np.array([[100.0, 130.0]]), np.array([[200.0, 260.0]])
    assert track_distance(np.array([[150.0, 227.5]]), t, s)[0] == pytest.approx(0.375,
                                                                                 rel=1e-15)
    assert track_distance(np.array([[0.0, 0.0]]), t, s)[0] == 1.0


def test_grid_growth_bilinear_and_clamped() -> None:
    # a bilinear function is reproduced exactly (to round-off) inside, clamped outside
    lp, ratio = np.array([1.0, 2.0, 4.0]), np.array([1.0, 1.5])
    g = 3.0 * lp[:, None] + 2.0 * ratio[None, :] + lp[:, None] * ratio[None, :]
    assert grid_growth(lp, ratio, g, 3.0, 3.0 * 1.25) == pytest.approx(
        9.0 + 2.5 + 3.75, rel=1e-14)
    assert grid_growth(lp, ratio, g, 9.0, 90.0) == pytest.approx(g[-1, -1], rel=1e-14)


@pytest.mark.parametrize("env_id", ["DualRotorSealSpeed-v1", "DualRotorSealSpeed-v2",
                                    "DualRotorSealSpeed-v3"])
def test_vector_env_equals_sync_vector_env(env_id: str) -> None:
    # v2: the same machinery with v2's template (adaptive quadrature; its floor is not
    # reached in these 15 steps: tests/test_env_speed_v2.py covers it on the single env)
    n = 3
    kw = {"split": "train", "control_forces": True}
    vec = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point",
                       max_episode_steps=STEPS, **kw)
    ref = gym.vector.SyncVectorEnv([lambda: gym.make(env_id, max_episode_steps=STEPS, **kw)
                                    for _ in range(n)])
    o1, _ = vec.reset(seed=7)
    o2, _ = ref.reset(seed=7)
    np.testing.assert_array_equal(o1, o2)
    rng = np.random.default_rng(1)
    for _ in range(STEPS + 3):  # through one autoreset
        a = _actions(rng, n, vec.single_action_space.shape[0])
        o1, r1, te1, tr1, i1 = vec.step(a)
        o2, r2, te2, tr2, i2 = ref.step(a)
        # the same kernel per rotor and the same elementwise formulas: bit for bit
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        np.testing.assert_array_equal(te1, te2)
        np.testing.assert_array_equal(tr1, tr2)
        if "reward_terms" in i2:
            for k in TERMS:
                np.testing.assert_array_equal(i1["reward_terms"][k], i2["reward_terms"][k])
        for k in COMPARED_INFO:
            if k in i2:
                np.testing.assert_array_equal(np.asarray(i1[k]), np.asarray(i2[k]), err_msg=k)
    vec.close()
    ref.close()


@pytest.mark.parametrize("env_id", ["DualRotorSealSpeed-v1", "DualRotorSealSpeed-v3"])
def test_vector_env_parallel_equals_serial(env_id: str) -> None:
    kw = {"max_episode_steps": STEPS, "vectorization_mode": "vector_entry_point"}
    a_env = gym.make_vec(env_id, num_envs=2, **kw)
    b_env = gym.make_vec(env_id, num_envs=2, parallel=True, **kw)
    oa, _ = a_env.reset(seed=2)
    ob, _ = b_env.reset(seed=2)
    act = np.ones((2, 2), np.float32)
    for _ in range(4):
        oa, ra, *_ = a_env.step(act)
        ob, rb, *_ = b_env.step(act)
    np.testing.assert_array_equal(oa, ob)
    np.testing.assert_array_equal(ra, rb)


def test_bad_arguments_raise() -> None:
    with pytest.raises(ParameterError, match="w_track"):
        gym.make("DualRotorSealSpeed-v1", w_track=-1.0)
    with pytest.raises(ParameterError, match="horizon"):
        gym.make("DualRotorSealSpeed-v1", horizon=0)
    with pytest.raises(ParameterError, match="split"):
        gym.make("DualRotorSealSpeed-v1", split="train-v0")


def test_render_shows_the_speeds() -> None:
    env = gym.make("DualRotorSealSpeed-v1", render_mode="rgb_array", max_episode_steps=5)
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.ones(2, np.float32))
    img = env.render()
    # two 8 x 4 in panels at 60 dpi, stacked: (2 * 240, 480, 3)
    assert img.shape == (480, 480, 3) and img.dtype == np.uint8
    assert len(env.unwrapped._speed_history) == 4  # the reset's speeds and 3 steps
