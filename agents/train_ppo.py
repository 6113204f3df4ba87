"""Train a PPO policy (stable-baselines3) for the seal environments.

Run ``dualrotor-gym train --out DIR [--total-steps N] [--seed S] ...`` (or ``python -m
agents.train_ppo``; ``--help`` lists every hyper-parameter with its default), or call
:func:`train` with a :class:`PPOConfig` (``PPOConfig.tuned(env_id, **overrides)``: the
env's tuned defaults). The output directory holds what :meth:`agents.ppo.PPOAgent.load`
reads:

- ``model.zip``: the SB3 PPO model (MLP actor-critic);
- ``vecnormalize.pkl``: SB3's ``VecNormalize`` running statistics (observation mean and
  variance, return variance), pickled as SB3 saves them;
- ``config.json``: env id, env kwargs, hyper-parameters, total steps, seed, the spaces and
  the wall time (:meth:`PPOConfig.to_json` plus ``"result"``);
- ``train_log.csv``: one line per rollout (env steps, wall s, env-steps/s, mean episode
  return and length of the last 100 episodes, raw env rewards from ``VecMonitor``);
- ``checkpoints/step_<N>/``: policy directories (the three files above and ``state.json``,
  ``{"num_timesteps": N}``) every ``checkpoint_every`` env steps, saved after the update
  of the rollout that reached them; ``--resume DIR`` (or ``train(None, DIR, resume=True)``)
  continues from the latest one with the run's own config (the training log's wall time
  and rate then restart from the resume).

Pipeline: ``gymnasium.make_vec(env_id, num_envs, vectorization_mode="vector_entry_point",
**env_kwargs)`` (the native batched env) -> :class:`~dualrotor_gym.envs.sb3.
GymnasiumVecEnvAdapter` -> ``VecMonitor`` (raw episode returns) -> :class:`ActionScaleVecEnv`
(policy action times ``action_scale``) -> ``VecNormalize`` (observations always; rewards by
the running std of the discounted return when ``norm_reward``, the default).

Tuned defaults (:data:`TUNED`). ``DualRotorSeal-v1`` (the default env; the study behind
them is in ``docs/v1.md``): the train split (stable and unstable seals; the default case
lies in it), ``action_scale`` 1 with ``log_std_init`` -4.5 (exploration std 0.011, 2.2 N:
the static reference needs ~1 N RMS, and larger noise forcing drowns the self-excited mode
it is scored on), Adam step 1e-3 (a step 3e-4 reached the needed gains too slowly, 3e-3
diverged into rubbing policies), 16 envs x 256 steps per update, 10 epochs, gamma 0.995
(horizon ~0.1 s, six periods of the 59 Hz mode), GAE lambda 0.95. ``DualRotorSeal-v0``: the
defaults before v1 (train-split friction, k_s up to the unstable case, perturbations
1e-7 .. 1e-6 m, velocities observed, ``action_scale`` 0.1, ...); the shipped v0 policy's
``config.json`` holds its own.

Seeds: ``seed`` seeds SB3 (Python, NumPy, torch, the action space) and the envs (env ``i``
gets ``seed + i`` at the first reset). On CPU with one torch thread two runs with the same
config give identical parameters (tested); a resumed run is not bit-identical to an
uninterrupted one (the random streams restart from the checkpoint's seed).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import importlib.util
import json
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecMonitor, VecNormalize
from stable_baselines3.common.vec_env.base_vec_env import VecEnvStepReturn

import dualrotor_gym  # noqa: F401  (registers the envs)
from agents.ppo import CONFIG_FILE, MODEL_FILE, VECNORM_FILE
from dualrotor_gym.envs.sb3 import GymnasiumVecEnvAdapter

CHECKPOINT_DIR = "checkpoints"
LOG_FILE = "train_log.csv"
#: the env a run trains on unless told otherwise
DEFAULT_ENV_ID = "DualRotorSeal-v1"
#: DualRotorSeal-v1's training env kwargs: the train split
DEFAULT_ENV_KWARGS: dict[str, Any] = {"split": "train"}
#: DualRotorSeal-v0's training env kwargs (see the module notes and agents/ppo.py)
V0_ENV_KWARGS: dict[str, Any] = {"k_s": [2e7, 5e7], "mu": [0.2, 0.35],
                                 "perturbation": [1e-7, 1e-6], "observe_velocity": True}
#: tuned defaults per env id (:meth:`PPOConfig.tuned`); v1's come from the study in
#: docs/v1.md, v0's are the defaults before v1 (the shipped v0 policy's config.json holds
#: its own)
TUNED: dict[str, dict[str, Any]] = {
    "DualRotorSeal-v1": {"env_kwargs": DEFAULT_ENV_KWARGS, "action_scale": 1.0,
                         "learning_rate": 5e-4, "n_steps": 256, "batch_size": 1024,
                         "n_epochs": 10, "gamma": 0.995, "gae_lambda": 0.95,
                         "log_std_init": -4.5},
    "DualRotorSeal-v0": {"env_kwargs": V0_ENV_KWARGS, "action_scale": 0.1,
                         "learning_rate": 1e-4, "lr_schedule": "constant",
                         "n_steps": 512, "batch_size": 1024,
                         "n_epochs": 5, "gamma": 0.998, "gae_lambda": 0.99,
                         "log_std_init": -3.5},
}


@dataclass(frozen=True)
class PPOConfig:
    """Everything that defines a training run (written to ``config.json``).

    Parameters
    ----------
    env_id : str
        Registered env id (default ``"DualRotorSeal-v1"``; it must have a
        ``vector_entry_point``). The defaults below are v1's tuned ones
        (:meth:`tuned` gives another env's).
    env_kwargs : dict
        Keyword arguments of the env (JSON-serialisable), default
        :data:`DEFAULT_ENV_KWARGS` (v1's train split; see the module notes).
    total_timesteps : int
        Env steps to train for (over all envs), >= 1.
    seed : int
        Seed of SB3 and of the envs, >= 0.
    n_envs : int
        Parallel envs of the native vector env (default 16).
    action_scale : float
        Env action = policy action * ``action_scale``, in (0, 1] (default 1; v0: 0.1).
    learning_rate : float
        Adam step size (default 1e-3; v0: 1e-4), > 0: the initial one.
    lr_schedule : {"linear", "constant"}
        ``"linear"`` (default; v0: constant): the step decays linearly to 0 over
        ``total_timesteps`` (SB3's progress-remaining schedule), so that the policy at the end
        of a run is the settled one (at a constant 1e-3 a v1 run's policy at 1 M steps was
        worse than at 0.5 M).
    n_steps : int
        Rollout length per env per update (default 256; v0: 512); ``n_steps * n_envs``
        samples.
    batch_size : int
        Minibatch size (default 1024).
    n_epochs : int
        Passes over each rollout (default 10; v0: 5).
    gamma : float
        Discount per step (default 0.995: horizon ~200 steps = 0.1 s, six periods of the
        59 Hz mode; v0: 0.998), in (0, 1].
    gae_lambda : float
        GAE parameter (default 0.95; v0: 0.99), in [0, 1].
    clip_range : float
        PPO clip (default 0.2), > 0.
    ent_coef, vf_coef : float
        Entropy and value-loss weights (defaults 0, 0.5), >= 0.
    max_grad_norm : float
        Gradient clipping norm (default 0.5), > 0.
    log_std_init : float
        Initial log std of the Gaussian policy in policy action units (default -4.5: std
        0.011, i.e. 2.2 N at v1's scale; v0: -3.5 with scale 0.1, 0.6 N).
    net_arch : tuple of int
        Hidden layer sizes of the actor (default (64, 64), tanh; ``()``: a linear policy,
        a static output-feedback gain).
    vf_arch : tuple of int
        Hidden layer sizes of the critic, a separate net (default (64, 64)).
    norm_reward : bool
        Normalise rewards in ``VecNormalize`` (default True); observations always are.
    clip_obs : float
        Clip of the normalised observations (default 10).
    checkpoint_every : int
        Save a checkpoint every this many env steps (default 100,000; 0: never).
    torch_threads : int
        ``torch.set_num_threads`` (default 1), >= 1.
    device : str
        Torch device (default ``"cpu"``).
    """

    env_id: str = DEFAULT_ENV_ID
    env_kwargs: dict[str, Any] = field(default_factory=lambda: dict(DEFAULT_ENV_KWARGS))
    total_timesteps: int = 1_000_000
    seed: int = 0
    n_envs: int = 16
    action_scale: float = 1.0
    learning_rate: float = 5e-4
    lr_schedule: str = "linear"
    n_steps: int = 256
    batch_size: int = 1024
    n_epochs: int = 10
    gamma: float = 0.995
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    log_std_init: float = -4.5
    net_arch: tuple[int, ...] = (64, 64)
    vf_arch: tuple[int, ...] = (64, 64)
    norm_reward: bool = True
    clip_obs: float = 10.0
    checkpoint_every: int = 100_000
    torch_threads: int = 1
    device: str = "cpu"

    def __post_init__(self) -> None:
        ints = {"total_timesteps": 1, "seed": 0, "n_envs": 1, "n_steps": 2, "batch_size": 2,
                "n_epochs": 1, "checkpoint_every": 0, "torch_threads": 1}
        for name, lo in ints.items():
            ival = getattr(self, name)
            if isinstance(ival, bool) or not isinstance(ival, int) or ival < lo:
                raise ValueError(f"{name} must be an integer >= {lo}, got {ival!r}")
        for name in ("learning_rate", "clip_range", "max_grad_norm", "clip_obs"):
            val = float(getattr(self, name))
            if not (np.isfinite(val) and val > 0):
                raise ValueError(f"{name} must be finite and > 0, got {val!r}")
        for name, open_lo in (("gamma", True), ("gae_lambda", False), ("action_scale", True)):
            val = float(getattr(self, name))
            if not (np.isfinite(val) and (val > 0 if open_lo else val >= 0) and val <= 1):
                raise ValueError(f"{name} must be in {'(' if open_lo else '['}0, 1], "
                                 f"got {val!r}")
        for name in ("ent_coef", "vf_coef"):
            val = getattr(self, name)
            if not (np.isfinite(val) and val >= 0):
                raise ValueError(f"{name} must be finite and >= 0, got {val!r}")
        if not np.isfinite(self.log_std_init):
            raise ValueError(f"log_std_init must be finite, got {self.log_std_init!r}")
        for name in ("net_arch", "vf_arch"):
            arch = getattr(self, name)
            if any(isinstance(n, bool) or int(n) != n or n < 1 for n in arch):
                raise ValueError(f"{name} must be positive integer layer sizes, got {arch!r}")
            object.__setattr__(self, name, tuple(int(n) for n in arch))
        if self.lr_schedule not in ("linear", "constant"):
            raise ValueError(f"lr_schedule must be 'linear' or 'constant', got "
                             f"{self.lr_schedule!r}")
        if not isinstance(self.env_kwargs, dict):
            raise ValueError(f"env_kwargs must be a dict, got {self.env_kwargs!r}")
        try:
            json.dumps(self.env_kwargs)
        except TypeError as exc:
            raise ValueError(f"env_kwargs must be JSON-serialisable: {exc}") from None

    @classmethod
    def tuned(cls, env_id: str = DEFAULT_ENV_ID, **overrides: Any) -> PPOConfig:
        """The tuned defaults of ``env_id`` (:data:`TUNED`; an env without an entry gets
        the class defaults, v1's), then ``overrides``."""
        base = dict(TUNED.get(env_id, {}))
        base["env_kwargs"] = dict(base.get("env_kwargs", DEFAULT_ENV_KWARGS))
        base.update(overrides)
        return cls(env_id=env_id, **base)

    def to_json(self) -> dict[str, Any]:
        """The config as a JSON-ready dict (layer sizes as lists)."""
        d = dataclasses.asdict(self)
        d["net_arch"], d["vf_arch"] = list(self.net_arch), list(self.vf_arch)
        return d

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> PPOConfig:
        """The config of a ``config.json`` dict (extra keys such as ``"result"`` ignored;
        layer-size lists become tuples in :meth:`__post_init__`; a config without
        ``lr_schedule`` predates it and trained at a constant step)."""
        names = {f.name for f in dataclasses.fields(cls)}
        kw = {k: v for k, v in data.items() if k in names}
        kw.setdefault("lr_schedule", "constant")  # configs from before the option
        return cls(**kw)


class ActionScaleVecEnv(VecEnvWrapper):
    """Multiply the actions by ``scale`` (in (0, 1]) before the wrapped env steps.

    The wrapper's action space is the wrapped one's (Box in [-1, 1]); the env sees
    ``scale * action``.
    """

    def __init__(self, venv: VecEnv, scale: float) -> None:
        super().__init__(venv)
        self.scale = float(scale)

    def step_async(self, actions: np.ndarray) -> None:
        """Pass ``scale * actions`` on (float32)."""
        self.venv.step_async((np.asarray(actions) * self.scale).astype(np.float32))

    def step_wait(self) -> VecEnvStepReturn:
        """The wrapped env's step."""
        return self.venv.step_wait()

    def reset(self) -> Any:
        """The wrapped env's reset."""
        return self.venv.reset()


def _schedule(cfg: PPOConfig) -> float | Callable[[float], float]:
    """SB3's learning rate: a constant or ``lr * progress_remaining`` (1 -> 0)."""
    lr = float(cfg.learning_rate)
    if cfg.lr_schedule == "constant":
        return lr
    return lambda progress_remaining: lr * progress_remaining


def make_venv(cfg: PPOConfig) -> VecEnv:
    """The training ``VecEnv`` up to (not including) ``VecNormalize``: native vector env,
    SB3 adapter, ``VecMonitor``, action scaling."""
    venv = gym.make_vec(cfg.env_id, num_envs=cfg.n_envs, vectorization_mode="vector_entry_point",
                        **cfg.env_kwargs)
    return ActionScaleVecEnv(VecMonitor(GymnasiumVecEnvAdapter(venv)), cfg.action_scale)


def save_policy(model: PPO, out: Path, config: dict[str, Any]) -> None:
    """Write a policy directory: ``model.zip``, ``vecnormalize.pkl``, ``config.json``
    (``config``, e.g. :meth:`PPOConfig.to_json` plus the spaces) and ``state.json`` (the
    env-step count) into ``out``; :meth:`agents.ppo.PPOAgent.load` reads it."""
    out.mkdir(parents=True, exist_ok=True)
    model.save(out / MODEL_FILE)
    vn = model.get_env()
    if not isinstance(vn, VecNormalize):
        raise TypeError("the model's env must be a VecNormalize")
    vn.save(str(out / VECNORM_FILE))
    (out / CONFIG_FILE).write_text(json.dumps(config, indent=2) + "\n")
    (out / "state.json").write_text(json.dumps({"num_timesteps": int(model.num_timesteps)})
                                    + "\n")


def latest_checkpoint(run_dir: str | Path) -> Path | None:
    """The checkpoint of ``run_dir`` with the most env steps (None: none saved)."""
    root = Path(run_dir) / CHECKPOINT_DIR
    if not root.is_dir():
        return None
    found = []
    for d in root.iterdir():
        state = d / "state.json"
        if state.is_file() and (d / MODEL_FILE).is_file() and (d / VECNORM_FILE).is_file():
            found.append((int(json.loads(state.read_text())["num_timesteps"]), d))
    return max(found)[1] if found else None


class _Checkpoints(BaseCallback):
    """Save a checkpoint (a policy directory) every ``every`` env steps into
    ``root/step_<N>``."""

    def __init__(self, root: Path, every: int, config: dict[str, Any]) -> None:
        super().__init__()
        self.root, self.every, self.config = root, every, config
        self._next = 0

    def _on_training_start(self) -> None:
        self._next = (self.num_timesteps // self.every + 1) * self.every

    def _save_if_due(self) -> None:
        if self.num_timesteps >= self._next:
            save_policy(cast(PPO, self.model), self.root / f"step_{self.num_timesteps:010d}",
                        self.config)
            self._next = (self.num_timesteps // self.every + 1) * self.every

    # checked between rollouts (after the update of the last one) and at the end, so that
    # a checkpoint is the model trained on all the steps it counts
    def _on_rollout_start(self) -> None:
        self._save_if_due()

    def _on_training_end(self) -> None:
        self._save_if_due()

    def _on_step(self) -> bool:
        return True


class _Progress(BaseCallback):
    """A tqdm progress bar over env steps (SB3's own bar needs ``rich``)."""

    def __init__(self, total: int) -> None:
        super().__init__()
        self.total = total
        self._bar: Any = None

    def _on_training_start(self) -> None:
        from tqdm import tqdm
        self._bar = tqdm(total=self.total, initial=self.num_timesteps, unit="step",
                         unit_scale=True, smoothing=0.1)

    def _on_step(self) -> bool:
        self._bar.update(self.num_timesteps - self._bar.n)
        return True

    def _on_training_end(self) -> None:
        self._bar.close()


class _RolloutLog(BaseCallback):
    """Append one CSV row per rollout: steps, wall s, steps/s, mean return and length."""

    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path = path
        self._t0 = time.perf_counter()
        self._s0 = 0

    def _on_training_start(self) -> None:
        self._t0, self._s0 = time.perf_counter(), self.num_timesteps
        if not self.path.exists():
            self.path.write_text("num_timesteps,wall_s,steps_per_s,ep_return_mean,"
                                 "ep_len_mean,n_episodes\n")

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        wall = time.perf_counter() - self._t0
        buf = list(self.model.ep_info_buffer or [])
        ret = float(np.mean([e["r"] for e in buf])) if buf else float("nan")
        length = float(np.mean([e["l"] for e in buf])) if buf else float("nan")
        with self.path.open("a", newline="") as f:
            csv.writer(f).writerow([self.num_timesteps, f"{wall:.1f}",
                                    f"{(self.num_timesteps - self._s0) / max(wall, 1e-9):.0f}",
                                    f"{ret:.4g}", f"{length:.0f}", len(buf)])


def _tensorboard_dir(path: str | Path | None) -> str | None:
    if path is None:
        return None
    if importlib.util.find_spec("tensorboard") is None:
        raise RuntimeError("--tensorboard needs the tensorboard package, which is not "
                           "installed (pip install tensorboard), or leave --tensorboard out")
    return str(path)


def train(cfg: PPOConfig | None, out: str | Path, *, resume: bool = False,
          total_timesteps: int | None = None, progress: bool = True,
          tensorboard: str | Path | None = None, verbose: int = 0) -> PPO:
    """Train PPO with ``cfg`` and write the policy files into ``out`` (see the module).

    Parameters
    ----------
    cfg : PPOConfig or None
        The run's config (None: :class:`PPOConfig`'s defaults); ignored with ``resume``,
        which uses the run's own ``config.json``.
    out : path
        Output directory (created).
    resume : bool
        Continue from the latest checkpoint in ``out`` (ValueError if there is none).
    total_timesteps : int, optional
        Override of the config's ``total_timesteps`` (e.g. to extend a resumed run).
    progress : bool
        Show a tqdm progress bar.
    tensorboard : path, optional
        SB3 tensorboard log directory (RuntimeError if tensorboard is not installed).
    verbose : int
        SB3 verbosity.

    Returns
    -------
    PPO
        The trained model (its env is the ``VecNormalize``-wrapped training env, still open).
    """
    out = Path(out)
    tb = _tensorboard_dir(tensorboard)
    ckpt, prev_wall = None, 0.0
    if resume:
        ckpt = latest_checkpoint(out)
        if ckpt is None or not (out / CONFIG_FILE).is_file():
            raise ValueError(f"nothing to resume in {out}: no {CONFIG_FILE} or no checkpoint "
                             f"under {out / CHECKPOINT_DIR}")
        saved = json.loads((out / CONFIG_FILE).read_text())
        cfg = PPOConfig.from_json(saved)
        prev_wall = float(saved.get("result", {}).get("wall_s", 0.0))
    cfg = PPOConfig() if cfg is None else cfg
    if total_timesteps is not None:
        cfg = dataclasses.replace(cfg, total_timesteps=total_timesteps)
    torch.set_num_threads(cfg.torch_threads)
    out.mkdir(parents=True, exist_ok=True)
    venv = make_venv(cfg)
    if ckpt is not None:
        env = VecNormalize.load(str(ckpt / VECNORM_FILE), venv)
        env.training = True
        model = PPO.load(ckpt / MODEL_FILE, env=env, device=cfg.device,
                         tensorboard_log=tb, verbose=verbose)
        model.set_random_seed(cfg.seed + int(model.num_timesteps))
    else:
        env = VecNormalize(venv, norm_obs=True, norm_reward=cfg.norm_reward,
                           clip_obs=cfg.clip_obs, gamma=cfg.gamma)
        model = PPO("MlpPolicy", env, learning_rate=_schedule(cfg), n_steps=cfg.n_steps,
                    batch_size=cfg.batch_size, n_epochs=cfg.n_epochs, gamma=cfg.gamma,
                    gae_lambda=cfg.gae_lambda, clip_range=cfg.clip_range,
                    ent_coef=cfg.ent_coef, vf_coef=cfg.vf_coef,
                    max_grad_norm=cfg.max_grad_norm, seed=cfg.seed, device=cfg.device,
                    tensorboard_log=tb, verbose=verbose,
                    policy_kwargs={"net_arch": {"pi": list(cfg.net_arch),
                                                "vf": list(cfg.vf_arch)},
                                   "log_std_init": cfg.log_std_init})
    meta = {**cfg.to_json(), "observation_space": _space_json(env.observation_space),
            "action_space": _space_json(env.action_space)}
    (out / CONFIG_FILE).write_text(json.dumps(meta, indent=2) + "\n")
    callbacks: list[BaseCallback] = [_RolloutLog(out / LOG_FILE)]
    if cfg.checkpoint_every:
        callbacks.append(_Checkpoints(out / CHECKPOINT_DIR, cfg.checkpoint_every, meta))
    if progress:
        callbacks.append(_Progress(cfg.total_timesteps))
    remaining = cfg.total_timesteps - int(model.num_timesteps)
    t0 = time.perf_counter()
    if remaining > 0:
        model.learn(remaining, callback=CallbackList(callbacks), reset_num_timesteps=ckpt is None,
                    tb_log_name="ppo")
    wall = time.perf_counter() - t0
    meta["result"] = {"num_timesteps": int(model.num_timesteps),
                      "wall_s": round(wall + prev_wall, 1),
                      "steps_per_s": round(max(remaining, 0) / max(wall, 1e-9), 1)}
    save_policy(model, out, meta)
    return model


def _space_json(space: gym.Space[Any]) -> dict[str, Any]:
    if not isinstance(space, gym.spaces.Box):
        raise TypeError(f"only Box spaces are supported, got {space!r}")
    return {"shape": list(space.shape), "low": space.low.tolist(), "high": space.high.tolist()}


def _parser() -> argparse.ArgumentParser:
    d = PPOConfig()
    p = argparse.ArgumentParser(prog="dualrotor-gym train", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default=None, help="output directory (required unless --resume)")
    p.add_argument("--resume", default=None, metavar="DIR",
                   help="continue the run in DIR from its latest checkpoint, with its own "
                        "config (--total-steps may extend it)")
    p.add_argument("--env", default=d.env_id,
                   help="env id (default %(default)s); the hyper-parameters not given "
                        "default to the env's tuned ones (TUNED; the values shown are v1's)")
    p.add_argument("--env-kwargs", default=None,
                   help="env kwargs as a JSON object (default: the env's tuned ones, "
                        f"{json.dumps(d.env_kwargs)} for v1)")
    p.add_argument("--tensorboard", default=None, help="tensorboard log dir (needs tensorboard)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--verbose", type=int, default=0, help="SB3 verbosity (default 0)")
    for f in dataclasses.fields(PPOConfig):
        if f.name in ("env_id", "env_kwargs"):
            continue
        flag = "--" + ("total-steps" if f.name == "total_timesteps" else f.name.replace("_", "-"))
        val = getattr(d, f.name)
        if f.name == "total_timesteps":
            p.add_argument(flag, type=int, default=None, dest=f.name,
                           help=f"env steps (default {val}; with --resume: the run's own)")
        elif isinstance(val, bool):
            p.add_argument(flag, type=lambda s: s.lower() in ("1", "true", "yes"), default=None,
                           dest=f.name, help=f"true/false (default {val})")
        elif isinstance(val, tuple):
            p.add_argument(flag, type=int, nargs="*", default=None, dest=f.name,
                           help=f"(default {' '.join(map(str, val))})")
        else:
            p.add_argument(flag, type=type(val), default=None, dest=f.name,
                           help=f"(default {val})")
    return p


def main(argv: list[str] | None = None) -> int:
    """CLI entry point (``python -m agents.train_ppo --help``)."""
    args = _parser().parse_args(argv)
    names = {f.name for f in dataclasses.fields(PPOConfig)} - {"env_id", "env_kwargs"}
    kw = {k: getattr(args, k) for k in names if getattr(args, k) is not None}
    out = args.resume or args.out
    if out is None or (args.resume and args.out and Path(args.out) != Path(args.resume)):
        print("error: give --out DIR for a new run, or --resume DIR alone")
        return 2
    try:
        if args.env_kwargs is not None:
            env_kw = json.loads(args.env_kwargs)
            if not isinstance(env_kw, dict):
                raise ValueError(f"--env-kwargs must be a JSON object, got {args.env_kwargs}")
            kw["env_kwargs"] = env_kw
        cfg = None if args.resume else PPOConfig.tuned(args.env, **kw)
        model = train(cfg, out, resume=bool(args.resume), total_timesteps=args.total_timesteps,
                      progress=not args.no_progress, tensorboard=args.tensorboard,
                      verbose=args.verbose)
    except (ValueError, RuntimeError) as exc:  # json.JSONDecodeError is a ValueError
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(json.loads((Path(out) / CONFIG_FILE).read_text())["result"]))
    model.get_env().close()  # type: ignore[union-attr]
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
