"""What defines a PPO training run: :class:`PPOConfig` (written to ``config.json``), the
default env and its kwargs, and the tuned defaults per env (:data:`TUNED`; the study behind
v1's is in ``docs/v1.md``, the notes in :mod:`agents.train_ppo`). No torch or SB3 here:
the config is read without them."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: the observation features a policy can add (:mod:`agents.ppo_features`)
FEATURES = ("none", "speed_errors")
#: the env a run trains on unless told otherwise
DEFAULT_ENV_ID = "DualRotorSeal-v1"
#: DualRotorSeal-v1's training env kwargs: the train split (stable and unstable seals; the
#: policies trained on the default case alone destabilised stable train-split seals)
DEFAULT_ENV_KWARGS: dict[str, Any] = {"split": "train"}
#: DualRotorSeal-v0's training env kwargs (see the module notes and agents/ppo.py)
V0_ENV_KWARGS: dict[str, Any] = {"k_s": [2e7, 5e7], "mu": [0.2, 0.35],
                                 "perturbation": [1e-7, 1e-6], "observe_velocity": True}
#: tuned defaults per env id (:meth:`PPOConfig.tuned`); v1's come from the study in
#: docs/v1.md, v0's are the defaults before v1 (the shipped v0 policy's config.json holds
#: its own)
TUNED: dict[str, dict[str, Any]] = {
    "DualRotorSeal-v1": {"env_kwargs": DEFAULT_ENV_KWARGS, "action_scale": 1.0,
                         "learning_rate": 1e-3, "n_steps": 256, "batch_size": 1024,
                         "n_epochs": 10, "gamma": 0.995, "gae_lambda": 0.95,
                         "log_std_init": -4.5, "norm_obs": False, "net_arch": (),
                         "use_sde": True, "total_timesteps": 500_000},
    "DualRotorSeal-v0": {"env_kwargs": V0_ENV_KWARGS, "action_scale": 0.1,
                         "learning_rate": 1e-4, "lr_schedule": "constant",
                         "n_steps": 512, "batch_size": 1024,
                         "n_epochs": 5, "gamma": 0.998, "gae_lambda": 0.99,
                         "log_std_init": -3.5, "norm_obs": True, "net_arch": (64, 64),
                         "use_sde": False, "total_timesteps": 1_000_000},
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
        :data:`DEFAULT_ENV_KWARGS` (v1: ``{"split": "train"}``; see docs/v1.md).
    total_timesteps : int
        Env steps to train for (over all envs), >= 1 (default 500,000; v0: 1,000,000).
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
        Hidden layer sizes of the actor (default ``()``: a linear policy, a static
        output-feedback gain on the observation; ``(64, 64)``: an MLP, tanh; v0: (64, 64)).
        With ``use_sde`` and ``()`` the exploration noise is the observation times a
        random gain.
    vf_arch : tuple of int
        Hidden layer sizes of the critic, a separate net (default (64, 64)).
    norm_obs : bool
        Normalise observations by their running mean and std in ``VecNormalize``
        (default True). False feeds the env's own scaled observation (v1's residuals in
        units of 1e-6 m are O(0.01-10) already): running statistics shift as the policy
        quietens the rotor, which changes the gain the policy applies to a given residual.
    norm_reward : bool
        Normalise rewards in ``VecNormalize`` (default True).
    clip_obs : float
        Clip of the normalised observations (default 10).
    checkpoint_every : int
        Save a checkpoint every this many env steps (default 100,000; 0: never).
    torch_threads : int
        ``torch.set_num_threads`` (default 1), >= 1.
    device : str
        Torch device (default ``"cpu"``).
    use_sde : bool
        Generalised state-dependent exploration (SB3's gSDE, Raffin et al. 2022; default
        True; v0: False): the exploration noise is the policy's last latent features times
        a random matrix of std ``exp(log_std_init)``, resampled every ``sde_sample_freq``
        steps; for a linear policy the features are the observation, so the noise shrinks
        with the residual instead of forcing the rotor at a fixed level.
    sde_sample_freq : int
        Steps between new gSDE noise matrices (-1, the default: once per rollout), >= -1,
        != 0.
    init_from : str or None
        A policy directory (``model.zip``) whose actor-critic parameters start this run (a
        warm start: the policy's state dict; same spaces and layer sizes; both without
        running observation normalisation), or None
        (default: random initialisation). Everything else is this config's: the env and
        its kwargs, the step schedule from ``learning_rate``, the exploration std from the
        loaded ``log_std``, fresh reward statistics.
    critic_warmup : int
        Env steps at the start of the run during which the actor (its layers and
        ``log_std``) is frozen and only the critic learns (default 0), >= 0: for a warm
        start whose critic was fitted under other reward statistics
        (:class:`agents.ppo_callbacks.CriticWarmup`).
    features : str
        What the actor and critic see (:data:`FEATURES`): ``"none"`` (default) the
        observation; ``"speed_errors"`` (speed envs only) the observation and the spools'
        scaled tracking errors and speed ratio
        (:class:`agents.ppo_features.SpeedErrorFeatures`). A config without it predates
        the option: ``"none"``.
    """

    env_id: str = DEFAULT_ENV_ID
    env_kwargs: dict[str, Any] = field(default_factory=lambda: dict(DEFAULT_ENV_KWARGS))
    total_timesteps: int = 500_000
    seed: int = 0
    n_envs: int = 16
    action_scale: float = 1.0
    learning_rate: float = 1e-3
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
    net_arch: tuple[int, ...] = ()
    vf_arch: tuple[int, ...] = (64, 64)
    norm_reward: bool = True
    norm_obs: bool = False
    clip_obs: float = 10.0
    checkpoint_every: int = 100_000
    torch_threads: int = 1
    device: str = "cpu"
    use_sde: bool = True
    sde_sample_freq: int = -1
    init_from: str | None = None
    critic_warmup: int = 0
    features: str = "none"

    def __post_init__(self) -> None:
        ints = {"total_timesteps": 1, "seed": 0, "n_envs": 1, "n_steps": 2, "batch_size": 2,
                "n_epochs": 1, "checkpoint_every": 0, "torch_threads": 1, "critic_warmup": 0}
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
        if not isinstance(self.use_sde, bool):
            raise ValueError(f"use_sde must be true or false, got {self.use_sde!r}")
        if (isinstance(self.sde_sample_freq, bool) or not isinstance(self.sde_sample_freq, int)
                or self.sde_sample_freq < -1 or self.sde_sample_freq == 0):
            raise ValueError(f"sde_sample_freq must be -1 (once per rollout) or an integer "
                             f">= 1, got {self.sde_sample_freq!r}")
        if self.lr_schedule not in ("linear", "constant"):
            raise ValueError(f"lr_schedule must be 'linear' or 'constant', got "
                             f"{self.lr_schedule!r}")
        if self.features not in FEATURES:
            raise ValueError(f"features must be one of {FEATURES}, got {self.features!r}")
        if self.init_from is not None and not (isinstance(self.init_from, str)
                                               and self.init_from):
            raise ValueError(f"init_from must be a policy directory or None, got "
                             f"{self.init_from!r}")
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
        ``lr_schedule``, ``norm_obs`` or ``use_sde`` predates the option: it trained at a
        constant step, with running observation normalisation, without gSDE)."""
        names = {f.name for f in dataclasses.fields(cls)}
        kw = {k: v for k, v in data.items() if k in names}
        kw.setdefault("lr_schedule", "constant")  # configs from before the options
        kw.setdefault("norm_obs", True)
        kw.setdefault("use_sde", False)
        return cls(**kw)
