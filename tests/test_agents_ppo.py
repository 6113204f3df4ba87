"""PPO: tiny smoke training, determinism, checkpoints and resume, save/load, shipped policy."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch

import dualrotor_gym  # noqa: F401  (registers the envs)
from agents import make_agent
from agents.ppo import CONFIG_FILE, MODEL_FILE, VECNORM_FILE, PPOAgent
from agents.train_ppo import CHECKPOINT_DIR, PPOConfig, latest_checkpoint, main, train

# a tiny run: 2 envs x 64 steps per rollout, 4 rollouts = 512 env steps, a checkpoint each
# 256 steps; few modes keep the env's reset and step cheap
ENV_KWARGS: dict[str, Any] = {"k_s": 5e7, "mu": 0.3, "n_modes": 12, "observe_velocity": True}
TINY = PPOConfig(env_id="DualRotorSeal-v0", env_kwargs=ENV_KWARGS, total_timesteps=512,
                 seed=3, n_envs=2, n_steps=64, batch_size=64, n_epochs=2, net_arch=(16, 16),
                 vf_arch=(16, 16), checkpoint_every=256, norm_obs=True)


def _params(model: object) -> list[torch.Tensor]:
    return [p.detach().clone() for p in model.policy.parameters()]  # type: ignore[attr-defined]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[torch.Tensor]]:
    out = tmp_path_factory.mktemp("ppo") / "run"
    model = train(TINY, out, progress=False)
    model.get_env().close()  # type: ignore[union-attr]
    return out, _params(model)


def _obs_batch(kwargs: dict[str, Any], n: int = 5) -> np.ndarray:
    env = gym.make("DualRotorSeal-v0", **kwargs)
    obs, _ = env.reset(seed=11)
    out = [obs]
    for _ in range(n - 1):
        obs, *_ = env.step(env.action_space.sample() * 0.01)
        out.append(obs)
    env.close()
    return np.array(out)


def test_smoke_training_writes_the_policy_files(tiny_run: tuple[Path, list[torch.Tensor]]
                                                ) -> None:
    out, _ = tiny_run
    for f in (MODEL_FILE, VECNORM_FILE, CONFIG_FILE, "train_log.csv"):
        assert (out / f).is_file(), f
    cfg = json.loads((out / CONFIG_FILE).read_text())
    assert cfg["env_kwargs"] == ENV_KWARGS and cfg["seed"] == 3
    assert cfg["result"]["num_timesteps"] == 512
    assert PPOConfig.from_json(cfg) == TINY
    ck = latest_checkpoint(out)
    assert ck is not None and json.loads((ck / "state.json").read_text())["num_timesteps"] == 512
    steps = sorted(int(p.name.split("_")[1]) for p in (out / CHECKPOINT_DIR).iterdir())
    assert steps == [256, 512]
    rows = (out / "train_log.csv").read_text().splitlines()
    assert len(rows) == 1 + 4  # header + one row per rollout


def test_seeded_training_is_deterministic(tiny_run: tuple[Path, list[torch.Tensor]],
                                          tmp_path: Path) -> None:
    _, first = tiny_run
    model = train(TINY, tmp_path / "again", progress=False)
    model.get_env().close()  # type: ignore[union-attr]
    again = _params(model)
    # exact equality: same seed, CPU, one torch thread
    assert all(torch.equal(a, b) for a, b in zip(first, again, strict=True))


def test_resume_continues_the_step_count(tiny_run: tuple[Path, list[torch.Tensor]],
                                         tmp_path: Path) -> None:
    src, _ = tiny_run
    run = tmp_path / "run"
    shutil.copytree(src, run)
    shutil.rmtree(run / CHECKPOINT_DIR / "step_0000000512")  # "interrupted" after 256 steps
    model = train(None, run, resume=True, total_timesteps=768, progress=False)
    model.get_env().close()  # type: ignore[union-attr]
    assert model.num_timesteps == 768
    cfg = json.loads((run / CONFIG_FILE).read_text())
    assert cfg["result"]["num_timesteps"] == 768 and cfg["total_timesteps"] == 768
    assert cfg["n_steps"] == TINY.n_steps  # the run's own config, not the defaults
    steps = sorted(int(p.name.split("_")[1]) for p in (run / CHECKPOINT_DIR).iterdir())
    assert steps == [256, 512, 768]  # resumed at 256, then 4 rollouts of 128 steps


def test_resume_without_checkpoint_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="nothing to resume"):
        train(None, tmp_path, resume=True, progress=False)
    assert main(["--resume", str(tmp_path), "--no-progress"]) == 2
    assert main(["--no-progress"]) == 2  # neither --out nor --resume


def test_save_load_round_trip_gives_the_same_actions(
        tiny_run: tuple[Path, list[torch.Tensor]], tmp_path: Path) -> None:
    out, _ = tiny_run
    env = gym.make("DualRotorSeal-v0", **ENV_KWARGS)
    agent = PPOAgent.load(out, env=env)
    obs = _obs_batch(ENV_KWARGS)
    a1, state = agent.predict(obs, deterministic=True)
    assert state is None and a1.shape == (5, 4) and a1.dtype == np.float32
    assert np.all(np.abs(a1) <= TINY.action_scale)
    agent.save(tmp_path / "copy")
    a2, _ = PPOAgent.load(tmp_path / "copy", env=env).predict(obs, deterministic=True)
    np.testing.assert_array_equal(a1, a2)
    # the agent normalises with the frozen statistics, as the SB3 model saw them in training
    x = agent.obs_norm.normalize_obs(obs.astype(np.float32))
    direct, _ = agent.model.predict(x, deterministic=True)
    np.testing.assert_array_equal(
        a1, (direct.astype(np.float64) * TINY.action_scale).astype(np.float32))
    # the last checkpoint is the final model (saved after the last update)
    ck = latest_checkpoint(out)
    assert ck is not None
    a3, _ = PPOAgent.load(ck, env=env).predict(obs, deterministic=True)
    np.testing.assert_array_equal(a1, a3)
    before = agent.obs_norm.obs_rms.mean.copy()
    agent.predict(obs * 3.0, deterministic=True)
    np.testing.assert_array_equal(agent.obs_norm.obs_rms.mean, before)
    env.close()


def test_mismatched_spaces_and_missing_paths_are_clear_errors(
        tiny_run: tuple[Path, list[torch.Tensor]], tmp_path: Path) -> None:
    out, _ = tiny_run
    no_vel = gym.make("DualRotorSeal-v0", **{**ENV_KWARGS, "observe_velocity": False})
    with pytest.raises(ValueError, match=r"observation space .* does not match"):
        PPOAgent.load(out, env=no_vel)
    one_act = gym.make("DualRotorSeal-v0", **{**ENV_KWARGS, "actuators": ("2#",)})
    with pytest.raises(ValueError, match=r"action space .* does not match"):
        PPOAgent.load(out, env=one_act)
    with pytest.raises(FileNotFoundError, match="no PPO policy directory"):
        PPOAgent.load(tmp_path / "nowhere")
    (tmp_path / "partial").mkdir()
    shutil.copy(out / MODEL_FILE, tmp_path / "partial")
    with pytest.raises(FileNotFoundError, match=r"lacks vecnormalize\.pkl, config\.json"):
        PPOAgent.load(tmp_path / "partial")


def test_config_rejects_bad_values() -> None:
    with pytest.raises(ValueError, match="gamma must be in"):
        PPOConfig(gamma=1.5)
    with pytest.raises(ValueError, match="n_envs must be an integer >= 1"):
        PPOConfig(n_envs=0)
    with pytest.raises(ValueError, match="action_scale must be in"):
        PPOConfig(action_scale=0.0)
    with pytest.raises(ValueError, match="use_sde must be true or false"):
        PPOConfig(use_sde=1)  # type: ignore[arg-type]
    for bad in (0, -2, 1.5):
        with pytest.raises(ValueError, match=r"sde_sample_freq must be -1 \(once per rollout\)"):
            PPOConfig(sde_sample_freq=bad)  # type: ignore[arg-type]


def test_tensorboard_missing_is_a_clear_error(tmp_path: Path) -> None:
    import importlib.util
    if importlib.util.find_spec("tensorboard") is not None:
        pytest.skip("tensorboard is installed")
    with pytest.raises(RuntimeError, match="needs the tensorboard package"):
        train(TINY, tmp_path, tensorboard=tmp_path / "tb", progress=False)


@pytest.mark.parametrize("env_id", ["DualRotorSeal-v1", "DualRotorSeal-v0",
                                    "DualRotorSealSpeed-v2", "DualRotorSealSpeed-v3"])
def test_shipped_policy_acts_in_its_env(env_id: str) -> None:
    from agents.ppo import SHIPPED_POLICIES

    cfg = json.loads((SHIPPED_POLICIES[env_id] / CONFIG_FILE).read_text())
    assert cfg["env_id"] == env_id
    env = gym.make(cfg["env_id"], **cfg["env_kwargs"])
    agent = make_agent("ppo", env)
    assert isinstance(agent, PPOAgent) and agent.env_kwargs == cfg["env_kwargs"]
    obs, _ = env.reset(seed=0)
    for _ in range(3):
        action, _ = agent.predict(obs, deterministic=True)
        assert env.action_space.contains(action)
        obs, *_ = env.step(action)
    env.close()


def test_cli_trains_and_resumes(tmp_path: Path) -> None:
    run = tmp_path / "cli"
    common = ["--no-progress", "--n-envs", "2", "--n-steps", "64", "--batch-size", "64",
              "--n-epochs", "1", "--net-arch", "8", "--vf-arch", "8"]
    assert main(["--out", str(run), "--total-steps", "128", "--checkpoint-every", "128",
                 "--env", "DualRotorSeal-v0", "--env-kwargs", json.dumps(ENV_KWARGS),
                 *common]) == 0
    cfg = json.loads((run / CONFIG_FILE).read_text())
    assert cfg["net_arch"] == [8] and cfg["env_kwargs"] == ENV_KWARGS
    assert main(["--resume", str(run), "--total-steps", "256", "--no-progress"]) == 0
    cfg = json.loads((run / CONFIG_FILE).read_text())
    assert cfg["result"]["num_timesteps"] == 256 and cfg["net_arch"] == [8]


# ---------------------------------------------------------------------- DualRotorSeal-v1
V1_TINY = PPOConfig.tuned("DualRotorSeal-v1", env_kwargs={"n_modes": 12, "split": "train"},
                          total_timesteps=256, seed=1, n_envs=2, n_steps=64, batch_size=64,
                          n_epochs=1, net_arch=(8,), vf_arch=(8,), checkpoint_every=0)


@pytest.fixture(scope="module")
def v1_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("ppo_v1") / "run"
    model = train(V1_TINY, out, progress=False)
    model.get_env().close()  # type: ignore[union-attr]
    return out


def test_v1_smoke_training_and_evaluation_without_env_kwargs(v1_run: Path) -> None:
    from agents.evaluate import evaluate

    cfg = json.loads((v1_run / CONFIG_FILE).read_text())
    assert cfg["env_id"] == "DualRotorSeal-v1" and cfg["result"]["num_timesteps"] == 256
    assert cfg["learning_rate"] == 1e-3 and cfg["lr_schedule"] == "linear"
    assert cfg["norm_obs"] is False
    # the policy brings its own (non-episode) env kwargs: n_modes=12 here
    res = evaluate("DualRotorSeal-v1", f"ppo:{v1_run}", 1, progress=False,
                   max_episode_steps=20)
    assert res["env_kwargs"] == {"n_modes": 12} and res["episodes"] == 1
    assert np.isfinite(res["metrics"]["return"]["mean"])


def test_v1_conflicting_env_kwarg_is_a_clear_error(v1_run: Path) -> None:
    from agents.evaluate import evaluate

    with pytest.raises(ValueError, match="n_modes=20 conflicts with the policy's n_modes=12"):
        evaluate("DualRotorSeal-v1", f"ppo:{v1_run}", 1, progress=False,
                 env_kwargs={"n_modes": 20}, max_episode_steps=5)
    with pytest.raises(ValueError, match="trained on DualRotorSeal-v1, not DualRotorSeal-v0"):
        evaluate("DualRotorSeal-v0", f"ppo:{v1_run}", 1, progress=False, max_episode_steps=5)


def test_tuned_defaults_per_env() -> None:
    v1, v0 = PPOConfig.tuned("DualRotorSeal-v1"), PPOConfig.tuned("DualRotorSeal-v0")
    assert v1 == PPOConfig() and v1.env_kwargs == {"split": "train"}
    assert v1.total_timesteps == 500_000 and v1.net_arch == () and v1.use_sde is True
    assert v0.env_kwargs["observe_velocity"] is True and v0.lr_schedule == "constant"
    assert v0.net_arch == (64, 64) and v0.use_sde is False
    assert PPOConfig.tuned("DualRotorSeal-v1", seed=4).seed == 4
    with pytest.raises(ValueError, match="lr_schedule"):
        PPOConfig(lr_schedule="cosine")


def test_old_configs_read_with_their_own_settings() -> None:
    from agents.ppo import SHIPPED_POLICIES
    cfg = json.loads((SHIPPED_POLICIES["DualRotorSeal-v0"] / CONFIG_FILE).read_text())
    old = PPOConfig.from_json(cfg)  # written before lr_schedule and norm_obs existed
    assert old.lr_schedule == "constant" and old.norm_obs is True and old.use_sde is False
    assert old.learning_rate == 1e-4 and old.env_id == "DualRotorSeal-v0"


def test_warm_start_begins_from_the_source_policy(v1_run: Path) -> None:
    # init_from: the new run's model starts with the source's actor-critic parameters
    # exactly (copied tensors), then trains with its own config; a source that does not fit
    # the run's layer sizes, or a missing one, is a clear error
    from stable_baselines3 import PPO

    from agents.train_ppo import _model, make_venv

    src = PPO.load(v1_run / MODEL_FILE, device="cpu")
    cfg = dataclasses.replace(V1_TINY, init_from=str(v1_run), seed=7)
    model, env = _model(cfg, make_venv(cfg), None, None, 0)
    for a, b in zip(_params(model), _params(src), strict=True):
        assert torch.equal(a, b)
    env.close()
    wide = dataclasses.replace(cfg, net_arch=(16,))
    with pytest.raises(ValueError, match="does not fit"):
        _model(wide, make_venv(wide), None, None, 0)
    normed = dataclasses.replace(cfg, norm_obs=True)  # running statistics: not carried over
    with pytest.raises(ValueError, match="norm_obs=False"):
        _model(normed, make_venv(normed), None, None, 0)
    with pytest.raises(ValueError, match=r"no model\.zip"):
        _model(dataclasses.replace(cfg, init_from=str(v1_run / "nothing")),
               make_venv(cfg), None, None, 0)
