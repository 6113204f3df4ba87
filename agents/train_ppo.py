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
them is in ``docs/v1.md``): episodes from the train split (k_s 1e7-6e7 N/m, mu 0.15-0.36:
stable and unstable seals; policies trained on the default case alone made stable seals
unstable), 500k env steps, a *linear* policy (``net_arch`` ``()``: the memoryless output
feedback the static reference shows suffices) with gSDE exploration (``use_sde``: the noise
is the observed residual times a random gain, so it shrinks as the residual does; a
fixed-std Gaussian's 2.2 N forcing raises the residual's floor threefold around the static
gain, ``experiments/v1_exploration_floor.py``, and every policy trained with it ended with
a growing residual), ``action_scale`` 1 with ``log_std_init`` -4.5, Adam step 1e-3 decaying
linearly to 0 (3e-4 reached the needed gains too slowly, a constant 1e-3 learnt and then
unlearnt, 3e-3 diverged into rubbing policies), no running observation normalisation (the
env's residuals are O(1) already; running statistics drift as the rotor quietens), rewards
normalised, 16 envs x 256 steps per update, 10 epochs, gamma 0.995 (horizon ~0.1 s, six
periods of the 59 Hz mode), GAE lambda 0.95. ``DualRotorSeal-v0``: the defaults before v1
(train-split friction, k_s up to the unstable case, perturbations 1e-7 .. 1e-6 m,
velocities observed, ``action_scale`` 0.1, an MLP (64, 64) without gSDE, ...); the shipped
v0 policy's ``config.json`` holds its own.

Seeds: ``seed`` seeds SB3 (Python, NumPy, torch, the action space) and the envs (env ``i``
gets ``seed + i`` at the first reset). On CPU with one torch thread two runs with the same
config give identical parameters (tested); a resumed run is not bit-identical to an
uninterrupted one (the random streams restart from the checkpoint's seed).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import re
import shutil
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecMonitor, VecNormalize
from stable_baselines3.common.vec_env.base_vec_env import VecEnvStepReturn

import dualrotor_gym  # noqa: F401  (registers the envs)
from agents.ppo import CONFIG_FILE, MODEL_FILE, VECNORM_FILE, _read_config
from agents.ppo_callbacks import (
    CHECKPOINT_DIR,
    LOG_FILE,
    Checkpoints,
    CriticWarmup,
    ProgressBar,
    RolloutLog,
    latest_checkpoint,
    save_policy,
)
from agents.ppo_config import (
    DEFAULT_ENV_ID,
    DEFAULT_ENV_KWARGS,
    FEATURES,
    TUNED,
    V0_ENV_KWARGS,
    PPOConfig,
)
from agents.ppo_features import features_kwargs
from dualrotor_gym.envs.sb3 import GymnasiumVecEnvAdapter

__all__ = ["CHECKPOINT_DIR", "DEFAULT_ENV_ID", "DEFAULT_ENV_KWARGS", "LOG_FILE", "TUNED",
           "V0_ENV_KWARGS", "ActionScaleVecEnv", "PPOConfig", "check_env_kwargs",
           "latest_checkpoint", "main",
           "make_venv", "save_policy", "train"]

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
    cfg, ckpt, prev_wall = _run_config(cfg, out, resume, total_timesteps)
    torch.set_num_threads(cfg.torch_threads)
    out.mkdir(parents=True, exist_ok=True)
    model, env = _model(cfg, make_venv(cfg), ckpt, tb, verbose)
    meta = {**cfg.to_json(), "observation_space": _space_json(env.observation_space),
            "action_space": _space_json(env.action_space)}
    (out / CONFIG_FILE).write_text(json.dumps(meta, indent=2) + "\n")
    remaining = cfg.total_timesteps - int(model.num_timesteps)
    t0 = time.perf_counter()
    if remaining > 0:
        model.learn(remaining, callback=_callbacks(cfg, out, meta, progress),
                    reset_num_timesteps=ckpt is None, tb_log_name="ppo")
    wall = time.perf_counter() - t0
    meta["result"] = {"num_timesteps": int(model.num_timesteps),
                      "wall_s": round(wall + prev_wall, 1),
                      "steps_per_s": round(max(remaining, 0) / max(wall, 1e-9), 1)}
    save_policy(model, out, meta)
    return model


def _run_config(cfg: PPOConfig | None, out: Path, resume: bool, total_timesteps: int | None
                ) -> tuple[PPOConfig, Path | None, float]:
    """The run's config (with ``resume``: its own ``config.json``), the checkpoint to
    continue from (None: a new run) and the wall time already spent."""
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
    return cfg, ckpt, prev_wall


def _model(cfg: PPOConfig, venv: VecEnv, ckpt: Path | None, tb: str | None, verbose: int
           ) -> tuple[PPO, VecNormalize]:
    """The PPO model and its env ``VecNormalize(venv)``: loaded from ``ckpt`` (the
    normalisation statistics too), else new from ``cfg``."""
    if ckpt is not None:
        env = VecNormalize.load(str(ckpt / VECNORM_FILE), venv)
        env.training = True
        model = PPO.load(ckpt / MODEL_FILE, env=env, device=cfg.device,
                         tensorboard_log=tb, verbose=verbose)
        model.set_random_seed(cfg.seed + int(model.num_timesteps))
        return model, env
    env = VecNormalize(venv, norm_obs=cfg.norm_obs, norm_reward=cfg.norm_reward,
                       clip_obs=cfg.clip_obs, gamma=cfg.gamma)
    model = PPO("MlpPolicy", env, learning_rate=_schedule(cfg), n_steps=cfg.n_steps,
                batch_size=cfg.batch_size, n_epochs=cfg.n_epochs, gamma=cfg.gamma,
                gae_lambda=cfg.gae_lambda, clip_range=cfg.clip_range,
                ent_coef=cfg.ent_coef, vf_coef=cfg.vf_coef,
                max_grad_norm=cfg.max_grad_norm, use_sde=cfg.use_sde,
                sde_sample_freq=cfg.sde_sample_freq, seed=cfg.seed, device=cfg.device,
                tensorboard_log=tb, verbose=verbose,
                policy_kwargs={"net_arch": {"pi": list(cfg.net_arch),
                                            "vf": list(cfg.vf_arch)},
                               "log_std_init": cfg.log_std_init, **_features(cfg)})
    if cfg.init_from is not None:
        _warm_start(model, Path(cfg.init_from), cfg)
    return model, env


def _features(cfg: PPOConfig) -> dict[str, Any]:
    """The ``policy_kwargs`` of ``cfg.features`` (read off one env of the run's kind)."""
    if cfg.features == "none":
        return {}
    probe = gym.make(cfg.env_id, **cfg.env_kwargs)
    try:
        return features_kwargs(cfg.features, probe)
    finally:
        probe.close()


def _warm_start(model: PPO, src: Path, cfg: PPOConfig) -> None:
    """Start ``model`` from the actor-critic parameters of the policy in ``src``
    (``PPOConfig.init_from``); its Adam state is not carried over."""
    if not (src / MODEL_FILE).is_file():
        raise ValueError(f"init_from: no {MODEL_FILE} in {src}")
    # the source's own reading of its config (a config from before the norm_obs option
    # trained with running normalisation)
    src_norm = (PPOConfig.from_json(_read_config(src / CONFIG_FILE)).norm_obs
                if (src / CONFIG_FILE).is_file() else False)
    if cfg.norm_obs or src_norm:
        raise ValueError(f"init_from needs norm_obs=False for this run and for the policy in "
                         f"{src} (norm_obs={cfg.norm_obs} and {src_norm}): running "
                         "observation statistics are not carried over")
    src_model = PPO.load(src / MODEL_FILE, device=cfg.device)
    try:
        model.policy.load_state_dict(src_model.policy.state_dict())
    except RuntimeError as exc:  # different spaces or layer sizes
        raise ValueError(f"init_from: the policy in {src} does not fit this run's spaces "
                         f"and layer sizes: {exc}") from None


def _callbacks(cfg: PPOConfig, out: Path, meta: dict[str, Any], progress: bool
               ) -> CallbackList:
    """The training log, the checkpoints (``checkpoint_every``) and the progress bar."""
    callbacks: list[BaseCallback] = [RolloutLog(out / LOG_FILE)]
    if cfg.critic_warmup:
        callbacks.append(CriticWarmup(cfg.critic_warmup))
    if cfg.checkpoint_every:
        callbacks.append(Checkpoints(out / CHECKPOINT_DIR, cfg.checkpoint_every, meta))
    if progress:
        callbacks.append(ProgressBar(cfg.total_timesteps))
    return CallbackList(callbacks)


def _space_json(space: gym.Space[Any]) -> dict[str, Any]:
    if not isinstance(space, gym.spaces.Box):
        raise TypeError(f"only Box spaces are supported, got {space!r}")
    return {"shape": list(space.shape), "low": space.low.tolist(), "high": space.high.tolist()}


def _parser() -> argparse.ArgumentParser:
    d = PPOConfig()
    p = argparse.ArgumentParser(prog="dualrotor-gym train", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default=None, help="output directory (required unless --resume; "
                                               "an existing non-empty one needs --force)")
    p.add_argument("--force", action="store_true",
                   help="start a new run in a non-empty --out folder: the previous run's "
                        "files there (model, statistics, config, log, checkpoints) are "
                        "deleted first")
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
    p.add_argument("--init-from", default=None, metavar="DIR", dest="init_from",
                   help="warm start: the actor-critic parameters of the policy in DIR "
                        "(same spaces and layer sizes; default: random initialisation)")
    for f in dataclasses.fields(PPOConfig):
        if f.name in ("env_id", "env_kwargs", "init_from"):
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
        elif f.name == "features":
            p.add_argument(flag, choices=FEATURES, default=None, dest=f.name,
                           help="what the networks see besides the observation (default "
                                "none; speed_errors: speed envs only, agents/ppo_features.py)")
        else:
            p.add_argument(flag, type=type(val), default=None, dest=f.name,
                           help=f"(default {val})")
    return p


_RUN_FILES = (MODEL_FILE, VECNORM_FILE, CONFIG_FILE, LOG_FILE)


def _new_run_folder(out: Path, force: bool) -> None:
    """Refuse a new run in a non-empty folder (two runs' checkpoints would mix) unless
    ``force``, which deletes the previous run's files there (and nothing else)."""
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} exists and is not a folder")
    if not out.is_dir() or not any(out.iterdir()):
        return
    if not force:
        raise ValueError(f"--out {out} is not empty (a previous run?): give another folder, "
                         f"--resume {out} to continue it, or --force to replace it")
    for name in _RUN_FILES:
        (out / name).unlink(missing_ok=True)
    if (out / CHECKPOINT_DIR).is_dir():
        shutil.rmtree(out / CHECKPOINT_DIR)


def check_env_kwargs(env_id: str, env_kwargs: dict[str, Any]) -> None:
    """Build ``env_id`` with ``env_kwargs`` once, so that an unknown id, an argument the env
    does not take or a bad value fails now, as ValueError naming ``--env-kwargs``."""
    try:
        gym.make(env_id, **env_kwargs).close()
    except gym.error.Error as exc:
        raise ValueError(f"--env: {exc}") from None
    except TypeError as exc:
        bad = re.findall(r"unexpected keyword argument '(\w+)'", str(exc))
        what = f"the argument {', '.join(bad)}" if bad else "these arguments"
        raise ValueError(f"--env-kwargs: {env_id} does not take {what} ({exc})") from None
    except ValueError as exc:
        raise ValueError(f"--env-kwargs: {exc}") from None


def main(argv: list[str] | None = None) -> int:
    """CLI entry point (``python -m agents.train_ppo --help``)."""
    args = _parser().parse_args(argv)
    names = {f.name for f in dataclasses.fields(PPOConfig)} - {"env_id", "env_kwargs"}
    kw = {k: getattr(args, k) for k in names if getattr(args, k) is not None}
    out = args.resume or args.out
    if out is None or (args.resume and args.out and Path(args.out) != Path(args.resume)):
        print("error: give --out DIR for a new run, or --resume DIR alone", file=sys.stderr)
        return 2
    try:
        if args.env_kwargs is not None:
            env_kw = json.loads(args.env_kwargs)
            if not isinstance(env_kw, dict):
                raise ValueError(f"--env-kwargs must be a JSON object, got {args.env_kwargs}")
            kw["env_kwargs"] = env_kw
        cfg = None if args.resume else PPOConfig.tuned(args.env, **kw)
        if cfg is not None:
            _new_run_folder(Path(out), args.force)
            check_env_kwargs(cfg.env_id, cfg.env_kwargs)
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
