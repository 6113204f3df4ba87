"""Behaviour-cloning warm start (agents.ppo_pretrain): the return arithmetic against closed
forms and SB3's own VecNormalize statistics, the labels, the fit, the policy directory."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.running_mean_std import RunningMeanStd

import dualrotor_gym  # noqa: F401  (registers the envs)
from agents import make_agent
from agents.ppo import CONFIG_FILE
from agents.ppo_config import PPOConfig
from agents.ppo_pretrain import collect, discounted_returns, pretrain, return_scale

# a cheap speed task: few modes, 2 rotors; the ramp teacher is a pure function of the
# observation, so its labels can be recomputed from the stored observations
SPEED_KW: dict[str, Any] = {"n_modes": 12}
TINY = PPOConfig(env_id="DualRotorSealSpeed-v1", env_kwargs=SPEED_KW, total_timesteps=64,
                 seed=5, n_envs=2, n_steps=32, batch_size=32, n_epochs=1, net_arch=(16, 16),
                 vf_arch=(16, 16), gamma=0.99, checkpoint_every=0, norm_obs=False)


def test_discounted_returns_closed_form() -> None:
    # two envs, gamma 0.5; env 0's episode ends at step 1 (done), env 1 runs on
    r = np.array([[1.0, 2.0], [1.0, 2.0], [1.0, 2.0]])
    d = np.array([[False, False], [True, False], [False, False]])
    got = discounted_returns(r, d, 0.5)
    want = np.array([[1 + 0.5, 2 + 1 + 0.5], [1.0, 2 + 1.0], [1.0, 2.0]])
    np.testing.assert_array_equal(got, want)  # exact: dyadic numbers


def test_return_scale_equals_vecnormalize_statistics() -> None:
    # independent reference: SB3's VecNormalize reward rule, replayed with its own
    # RunningMeanStd step by step (returns = returns * gamma + reward; update; zero on done)
    rng = np.random.default_rng(1)
    r = rng.normal(-1.0, 0.3, (300, 4))
    d = rng.random((300, 4)) < 0.02
    rms, run = RunningMeanStd(shape=()), np.zeros(4)
    for t in range(300):
        run = run * 0.99 + r[t]
        rms.update(run)
        run[d[t]] = 0.0
    # VecNormalize's running statistics start from count 1e-4 (a prior of weight 1e-4 on
    # var 1 among 1200 samples): 1e-6 relative covers it
    np.testing.assert_allclose(return_scale(r, d, 0.99), np.sqrt(rms.var + 1e-8), rtol=1e-6)


def test_labels_are_the_teachers_noise_free_actions() -> None:
    import gymnasium as gym

    noisy = collect(TINY, "ramp", 40, noise=0.5, noise_hold=8, seed=0, progress=False)
    clean = collect(TINY, "ramp", 40, noise=0.0, noise_hold=8, seed=0, progress=False)
    assert noisy.obs.shape[0] == 80 and noisy.labels.shape == (80, 2)
    want, _ = make_agent("ramp", gym.make(TINY.env_id, **SPEED_KW)).predict(
        noisy.obs, deterministic=True)
    np.testing.assert_array_equal(noisy.labels, np.asarray(want, dtype=np.float32))
    # same envs and seeds: the same first observations; then the offsets move the
    # executed speeds (the last three entries: LP, HP, target) off the teacher's path
    np.testing.assert_array_equal(noisy.obs[:2], clean.obs[:2])
    assert not np.array_equal(noisy.obs[-2:, -3:-1], clean.obs[-2:, -3:-1])
    np.testing.assert_array_equal(noisy.obs[-2:, -1], clean.obs[-2:, -1])  # same targets
    assert np.isfinite(noisy.returns).all() and noisy.reward_scale > 0


def test_pretrain_fits_the_teacher_and_warm_starts_a_run(tmp_path: Path) -> None:
    import gymnasium as gym

    from agents.ppo_pretrain import _forward
    from agents.train_ppo import _model, make_venv

    data = collect(TINY, "ramp", 40, noise=0.3, noise_hold=8, seed=TINY.seed, progress=False)
    fresh, env = _model(TINY, make_venv(TINY), None, None, 0)
    with torch.no_grad():
        before = float(((_forward(fresh, torch.as_tensor(data.obs))[0]
                         - torch.as_tensor(data.labels)) ** 2).mean())
    env.close()
    info = pretrain(TINY, "ramp", tmp_path / "bc", steps=40, noise=0.3, noise_hold=8,
                    epochs=60, batch=32, progress=False)
    assert info["samples"] == 80 and info["teacher"] == "ramp"
    # the fit must cut the actor's error on its own data well below the random start's
    # (a small net, 80 samples, 60 epochs: a factor 4 is a loose floor, not a tuned one)
    assert info["actor_mse"] < before / 4
    cfg = json.loads((tmp_path / "bc" / CONFIG_FILE).read_text())
    assert cfg["pretrain"]["steps_per_env"] == 40 and cfg["env_id"] == TINY.env_id
    # the directory is a policy (make_agent) and a warm start (init_from)
    agent = make_agent(f"ppo:{tmp_path / 'bc'}", gym.make(TINY.env_id, **SPEED_KW))
    act, _ = agent.predict(data.obs[:4], deterministic=True)
    assert np.asarray(act).shape == (4, 2)
    warm = dataclasses.replace(TINY, init_from=str(tmp_path / "bc"))
    model, env = _model(warm, make_venv(warm), None, None, 0)
    saved = PPO.load(tmp_path / "bc" / "model.zip", device="cpu")
    for a, b in zip(model.policy.parameters(), saved.policy.parameters(), strict=True):
        assert torch.equal(a, b)  # the run starts from the fitted parameters exactly
    env.close()


def test_bad_arguments_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="norm_obs=False"):
        pretrain(dataclasses.replace(TINY, norm_obs=True), "ramp", tmp_path, steps=2)
    with pytest.raises(ValueError, match="noise must be"):
        pretrain(TINY, "ramp", tmp_path, steps=2, noise=-1.0)
    with pytest.raises(ValueError, match="steps must be"):
        pretrain(TINY, "ramp", tmp_path, steps=0)
    with pytest.raises(ValueError, match="unknown agent"):
        pretrain(TINY, "nobody", tmp_path, steps=2, progress=False)


def test_critic_warmup_freezes_the_actor_only(tmp_path: Path) -> None:
    # 2 envs x 32 steps = 64 steps per rollout: with a warm-up of 64 steps the first
    # update changes the critic only; the second (steps 65-128) the actor too
    from agents.train_ppo import train

    def actor_and_critic(model: Any) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
        pol = model.policy
        act = [*pol.action_net.parameters(), *pol.mlp_extractor.policy_net.parameters(),
               pol.log_std]
        crit = [*pol.value_net.parameters(), *pol.mlp_extractor.value_net.parameters()]
        return [p.detach().clone() for p in act], [p.detach().clone() for p in crit]

    from agents.train_ppo import _model, make_venv

    # constant step: a linear schedule reaches 0 at the end of a one-rollout run
    cfg = dataclasses.replace(TINY, use_sde=False, critic_warmup=64, lr_schedule="constant")
    start, env = _model(cfg, make_venv(cfg), None, None, 0)
    a0, c0 = actor_and_critic(start)
    env.close()
    m1 = train(cfg, tmp_path / "one", progress=False)  # one rollout, inside the warm-up
    m1.get_env().close()  # type: ignore[union-attr]
    a1, c1 = actor_and_critic(m1)
    assert all(torch.equal(a, b) for a, b in zip(a0, a1, strict=True))
    assert not all(torch.equal(a, b) for a, b in zip(c0, c1, strict=True))
    m2 = train(dataclasses.replace(cfg, total_timesteps=128), tmp_path / "two", progress=False)
    m2.get_env().close()  # type: ignore[union-attr]
    a2, _ = actor_and_critic(m2)
    assert not all(torch.equal(a, b) for a, b in zip(a0, a2, strict=True))
    assert all(p.requires_grad for p in m2.policy.parameters())
    with pytest.raises(ValueError, match="critic_warmup"):
        PPOConfig(critic_warmup=-1)
