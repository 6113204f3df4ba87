"""A trained stable-baselines3 PPO policy as an :class:`~agents.base.Agent`.

A policy directory (written by :func:`agents.train_ppo.train`) holds ``model.zip`` (the
SB3 model), ``vecnormalize.pkl`` (SB3's ``VecNormalize`` statistics, pickled by SB3) and
``config.json`` (env id and kwargs, hyper-parameters including ``action_scale``, the
spaces). :meth:`PPOAgent.load` reads one; ``None`` loads the policy shipped for the env
(:data:`SHIPPED_POLICIES`: ``agents/policies/ppo_seal_v1`` for ``DualRotorSeal-v1``, the
default; ``ppo_seal_v0`` for ``DualRotorSeal-v0``), each trained with the env kwargs in its
``config.json`` (:func:`agents.evaluate.evaluate` applies them: ``evaluate --agent ppo``
needs no ``--env-kwargs``).

``predict`` normalises the observation with the saved statistics (frozen: no update),
calls the SB3 model's ``predict`` (``deterministic`` passed through: the Gaussian's mean or
a sample), and multiplies by ``action_scale`` (env action = policy action * scale), as the
training env did. The policy is stateless (an MLP of the current observation).

Only load policy directories you trust: ``vecnormalize.pkl`` is a pickle.
"""

from __future__ import annotations

import json
import pickle
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from agents.base import Agent

MODEL_FILE = "model.zip"
VECNORM_FILE = "vecnormalize.pkl"
CONFIG_FILE = "config.json"
_POLICIES = Path(__file__).resolve().parent / "policies"
#: the policy shipped for each env id (``ppo`` without a path picks the env's)
SHIPPED_POLICIES = {"DualRotorSeal-v1": _POLICIES / "ppo_seal_v1",
                    "DualRotorSeal-v0": _POLICIES / "ppo_seal_v0",
                    # warm-started from a behaviour-cloned planner; see their READMEs
                    "DualRotorSealSpeed-v2": _POLICIES / "ppo_speed_v2",
                    "DualRotorSealSpeed-v3": _POLICIES / "ppo_speed_v3"}
#: the default shipped policy (the current env version's)
SHIPPED_POLICY = SHIPPED_POLICIES["DualRotorSeal-v1"]


def policy_dir(path: str | Path | None, env_id: str | None = None) -> Path:
    """The policy directory of ``ppo[:PATH]``: ``path``, else the policy shipped for
    ``env_id`` (default: the current version's, :data:`SHIPPED_POLICY`).

    Raises
    ------
    ValueError
        No policy is shipped for ``env_id``.
    """
    if path:
        return Path(path)
    if env_id is None:
        return SHIPPED_POLICY
    if env_id not in SHIPPED_POLICIES:
        raise ValueError(f"no PPO policy is shipped for {env_id} (shipped: "
                         f"{', '.join(SHIPPED_POLICIES)}); give one as ppo:PATH")
    return SHIPPED_POLICIES[env_id]


def policy_config(path: str | Path | None, env_id: str | None = None) -> dict[str, Any]:
    """The ``config.json`` of the policy :func:`policy_dir` names (env id and kwargs of
    its training, hyper-parameters, spaces)."""
    d = policy_dir(path, env_id)
    if not (d / CONFIG_FILE).is_file():
        raise FileNotFoundError(f"no PPO policy at {d} (no {CONFIG_FILE})")
    return _read_config(d / CONFIG_FILE)


def _read_config(f: Path) -> dict[str, Any]:
    """A policy's ``config.json`` as a dict; ValueError naming ``f`` if it is not one."""
    try:
        data = json.loads(f.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{f} is not a readable JSON file: {exc}") from exc
    if not isinstance(data, dict):
        raise ValueError(f"the policy config {f} is not a JSON object")
    return data


def _box(spec: dict[str, Any]) -> gym.spaces.Box:
    return gym.spaces.Box(np.asarray(spec["low"], np.float32),
                          np.asarray(spec["high"], np.float32),
                          tuple(spec["shape"]), dtype=np.float32)


def _same_box(a: gym.spaces.Box, b: gym.spaces.Box) -> bool:
    return (a.shape == b.shape and np.allclose(a.low, b.low, rtol=1e-6, atol=0)
            and np.allclose(a.high, b.high, rtol=1e-6, atol=0))


class PPOAgent(Agent):
    """A saved PPO policy (stateless).

    Parameters
    ----------
    model : stable_baselines3.PPO
        The SB3 model (its spaces are the policy's: the env's observation space, actions
        in [-1, 1]).
    obs_norm : VecNormalize
        The training run's ``VecNormalize`` (only its statistics are used, never updated).
    config : dict
        The run's ``config.json`` (``action_scale``, ``env_id``, ``env_kwargs``, ...).
    obs_norm_file : bytes, optional
        The ``vecnormalize.pkl`` it was loaded from (:meth:`save` writes it back as it is:
        an unpickled ``VecNormalize`` without its env cannot be saved again by SB3).
    """

    name = "ppo"

    def __init__(self, model: Any, obs_norm: Any, config: dict[str, Any],
                 obs_norm_file: bytes | None = None) -> None:
        super().__init__(model.observation_space, model.action_space)
        self.model = model
        self.obs_norm = obs_norm
        self.obs_norm.training = False
        self._obs_norm_file = obs_norm_file
        self.config = dict(config)
        self.action_scale = float(self.config.get("action_scale", 1.0))
        if not (np.isfinite(self.action_scale) and 0 < self.action_scale <= 1):
            raise ValueError(f"config action_scale must be in (0, 1], got {self.action_scale}")

    @property
    def env_kwargs(self) -> dict[str, Any]:
        """The env kwargs the policy was trained with (use them to evaluate it)."""
        return dict(self.config.get("env_kwargs", {}))

    @classmethod
    def load(cls, path: str | Path | None = None, env: Any = None, device: str = "cpu"
             ) -> PPOAgent:
        """Load a policy directory (None: the shipped one) and check it fits ``env``.

        Parameters
        ----------
        path : path or None
            A directory with ``model.zip``, ``vecnormalize.pkl``, ``config.json``.
        env : gymnasium.Env, optional
            The env it will act in (wrapped or not): its observation and action spaces
            must be the policy's.
        device : str
            Torch device (default ``"cpu"``).

        Raises
        ------
        FileNotFoundError
            The directory or one of its files does not exist.
        ValueError
            ``env``'s spaces differ from the policy's (the message says how, and which env
            kwargs the policy was trained with), or one of the files is corrupt (the
            message names it).
        """
        from stable_baselines3 import PPO

        u = None if env is None else (env.unwrapped if hasattr(env, "unwrapped") else env)
        env_id = getattr(getattr(u, "spec", None), "id", None)
        d = policy_dir(path, env_id if env_id in SHIPPED_POLICIES else None)
        if not d.is_dir():
            raise FileNotFoundError(f"no PPO policy directory at {d}")
        missing = [f for f in (MODEL_FILE, VECNORM_FILE, CONFIG_FILE) if not (d / f).is_file()]
        if missing:
            raise FileNotFoundError(f"PPO policy directory {d} lacks {', '.join(missing)}")
        config = _read_config(d / CONFIG_FILE)
        if env is not None:
            cls._check_spaces(config, env, d)
        try:
            model = PPO.load(d / MODEL_FILE, device=device)
        except Exception as exc:  # zipfile, torch and pickle errors: any means unreadable
            raise ValueError(f"{d / MODEL_FILE} is not a readable SB3 PPO model "
                             f"({type(exc).__name__}: {exc})") from exc
        blob = (d / VECNORM_FILE).read_bytes()
        try:
            obs_norm = pickle.loads(blob)  # SB3's own format: trusted files only
        except Exception as exc:  # corrupt or truncated: UnpicklingError, EOFError, ...
            raise ValueError(f"{d / VECNORM_FILE} is not a readable VecNormalize pickle "
                             f"({type(exc).__name__}: {exc})") from exc
        if not hasattr(obs_norm, "normalize_obs"):
            raise ValueError(f"{d / VECNORM_FILE} holds a {type(obs_norm).__name__}, not "
                             "SB3's VecNormalize statistics")
        return cls(model, obs_norm, config, obs_norm_file=blob)

    @staticmethod
    def _check_spaces(config: dict[str, Any], env: Any, where: Path) -> None:
        u = env.unwrapped if hasattr(env, "unwrapped") else env
        hint = (f" (the policy in {where} was trained on {config.get('env_id')} with env "
                f"kwargs {json.dumps(config.get('env_kwargs', {}))})")
        obs, act = _box(config["observation_space"]), _box(config["action_space"])
        if not isinstance(u.observation_space, gym.spaces.Box) or not _same_box(
                u.observation_space, obs):
            raise ValueError(f"env observation space {u.observation_space} does not match the "
                             f"policy's {obs}{hint}")
        if not isinstance(u.action_space, gym.spaces.Box) or u.action_space.shape != act.shape:
            raise ValueError(f"env action space {u.action_space} does not match the policy's "
                             f"{act}{hint}")

    def _act(self, obs: NDArray[np.float64], state: Any, deterministic: bool
             ) -> tuple[NDArray[np.float64], Any]:
        x = self.obs_norm.normalize_obs(obs.astype(np.float32))
        a, _ = self.model.predict(x, deterministic=deterministic)
        return np.asarray(a, dtype=np.float64) * self.action_scale, state

    def save(self, path: str | Path) -> None:
        """Write the policy directory (model, statistics, config) to ``path``."""
        d = Path(path)
        d.mkdir(parents=True, exist_ok=True)
        self.model.save(d / MODEL_FILE)
        if self._obs_norm_file is not None:
            (d / VECNORM_FILE).write_bytes(self._obs_norm_file)
        else:
            self.obs_norm.save(str(d / VECNORM_FILE))
        (d / CONFIG_FILE).write_text(json.dumps(self.config, indent=2) + "\n")
