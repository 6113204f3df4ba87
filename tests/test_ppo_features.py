"""The speed task's observation features (agents.ppo_features): the values against a
NumPy twin of the formula, the errors, and a policy with them saved, loaded and warm
started."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO

import dualrotor_gym  # noqa: F401  (registers the envs)
from agents import make_agent
from agents.ppo_config import PPOConfig
from agents.ppo_features import ERROR_SCALES, RATIO_SCALE, SpeedErrorFeatures, features_kwargs
from agents.speed import RampAgent

SPEED_KW: dict[str, Any] = {"n_modes": 12}
TINY = PPOConfig(env_id="DualRotorSealSpeed-v2", env_kwargs=SPEED_KW, total_timesteps=64,
                 seed=3, n_envs=2, n_steps=32, batch_size=32, n_epochs=1, net_arch=(8,),
                 vf_arch=(8,), checkpoint_every=0, norm_obs=False, features="speed_errors",
                 lr_schedule="constant")


def _twin(obs: np.ndarray, agent: RampAgent) -> np.ndarray:
    """The module notes' formula, in NumPy, through the baselines' own speed reading."""
    w, t = agent.speeds(obs.astype(np.float64))
    e = (t - w) / t
    cols = [np.tanh(e[:, k] / s) for k in range(2) for s in ERROR_SCALES]
    cols.append(np.tanh((w[:, 1] / w[:, 0] - 1.0) / RATIO_SCALE))
    return np.concatenate([obs, np.stack(cols, axis=1)], axis=1)


def test_features_equal_the_formula_on_observed_states() -> None:
    env = gym.make("DualRotorSealSpeed-v2", **SPEED_KW)
    ramp = RampAgent(env)
    kw = features_kwargs("speed_errors", env)["features_extractor_kwargs"]
    ext = SpeedErrorFeatures(env.observation_space, **kw)
    obs, _ = env.reset(seed=0)
    rows = [obs]
    for _ in range(30):  # the ramp moves the speeds: errors and ratio change
        obs, *_ = env.step(ramp.predict(obs, deterministic=True)[0])
        rows.append(obs)
    # states on both sides of the target and of equal speeds, built from a real row
    lo, hi = rows[-1].copy(), rows[-1].copy()
    i = kw["i_speed"]
    lo[i:i + 2] = lo[-1] * np.array([0.999, 0.998]) * np.array([1.0, ramp.ratio])
    hi[i] = hi[-1] * 1.004
    hi[i + 1] = 0.99 * hi[i] * ramp.w_op[0] / ramp.w_op[1]
    o = np.stack([*rows, lo, hi]).astype(np.float32)
    got = ext(torch.as_tensor(o)).numpy()
    assert got.shape == (o.shape[0], o.shape[1] + 2 * len(ERROR_SCALES) + 1)
    np.testing.assert_array_equal(got[:, :o.shape[1]], o)  # the observation passes as it is
    # float32 arithmetic on O(1) values against float64: ~1e-7 relative per operation; the
    # tanh slopes (1 / 0.003) amplify the error of e ~1e-7 to ~3e-5 at most
    np.testing.assert_allclose(got, _twin(o, ramp), rtol=0, atol=1e-4)
    feats = got[:, o.shape[1]:]
    assert feats[-2, 0] > 0 and feats[-1, 0] < 0  # below / above the LP target
    assert feats[-1, -1] < 0 < feats[0, -1]  # HP below / above the LP speed


def test_bad_settings_are_clear_errors() -> None:
    env = gym.make("DualRotorSealSpeed-v2", **SPEED_KW)
    kw = features_kwargs("speed_errors", env)["features_extractor_kwargs"]
    space = env.observation_space
    with pytest.raises(ValueError, match="i_speed must be in"):
        SpeedErrorFeatures(space, **{**kw, "i_speed": space.shape[0]})
    with pytest.raises(ValueError, match="error_scales must be finite and > 0"):
        SpeedErrorFeatures(space, **kw, error_scales=(0.01, 0.0))
    with pytest.raises(ValueError, match="w_op must be finite"):
        SpeedErrorFeatures(space, **{**kw, "w_op": (np.nan, 1.0)})
    with pytest.raises(ValueError, match="1-D observation"):
        SpeedErrorFeatures(gym.spaces.Box(-1, 1, (2, 3)), **kw)
    with pytest.raises(ValueError, match="features must be one of"):
        PPOConfig(features="velocity")
    with pytest.raises(ValueError, match="needs a DualRotorSealSpeed env"):
        features_kwargs("speed_errors", gym.make("DualRotorSeal-v1", n_modes=12))
    assert features_kwargs("none", env) == {}


def test_a_policy_with_features_trains_loads_and_warm_starts(tmp_path: Path) -> None:
    from agents.train_ppo import _model, make_venv, train

    model = train(TINY, tmp_path / "run", progress=False)
    model.get_env().close()  # type: ignore[union-attr]
    assert isinstance(model.policy.features_extractor, SpeedErrorFeatures)
    env = gym.make("DualRotorSealSpeed-v2", **SPEED_KW)
    obs, _ = env.reset(seed=1)
    agent = make_agent(f"ppo:{tmp_path / 'run'}", env)
    want = model.policy.predict(obs[None], deterministic=True)[0]
    np.testing.assert_array_equal(agent.predict(obs[None], deterministic=True)[0], want)
    warm = dataclasses.replace(TINY, init_from=str(tmp_path / "run"))
    started, venv = _model(warm, make_venv(warm), None, None, 0)
    venv.close()
    saved = PPO.load(tmp_path / "run" / "model.zip", device="cpu")
    for a, b in zip(started.policy.state_dict().values(), saved.policy.state_dict().values(),
                    strict=True):
        assert torch.equal(a, b)
    # a run without the features cannot start from it (the first layer's size differs)
    with pytest.raises(ValueError, match="does not fit"):
        plain = dataclasses.replace(warm, features="none")
        _model(plain, make_venv(plain), None, None, 0)
