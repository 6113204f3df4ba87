"""What the benchmark's scripts share: the env version's cases, agents and env kwargs.

``run.py`` (tables) and ``figure.py`` (the figure) both import this module and not each
other. Two env versions are benchmarked: ``DualRotorSeal-v1`` (the default; artefacts in
``v1/``) and ``DualRotorSeal-v0`` (the published v0 numbers, artefacts in this folder,
reproduced with ``--env DualRotorSeal-v0``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
DEFAULT_ENV = "DualRotorSeal-v1"
ENVS = ("DualRotorSeal-v1", "DualRotorSeal-v0")
#: cases per env: the name of the default seal's case, then the two splits
CASES: dict[str, dict[str, dict[str, Any]]] = {
    "DualRotorSeal-v1": {"default": {}, "train": {"split": "train"},
                         "test": {"split": "test"}},
    "DualRotorSeal-v0": {"unstable": {}, "train": {"split": "train"},
                         "test": {"split": "test"}},
}
AGENTS = {"DualRotorSeal-v1": ("zero", "velocity", "static", "lqr", "lqg", "ppo"),
          "DualRotorSeal-v0": ("zero", "velocity", "lqr", "lqg", "ppo")}
PRIVILEGED = {"lqr"}
#: the agents of the figure, per env
FIGURE_AGENTS = {"DualRotorSeal-v1": ("zero", "static", "lqg", "ppo"),
                 "DualRotorSeal-v0": ("zero", "lqg", "ppo")}
FALLBACK_ENV_KWARGS: dict[str, Any] = {"DualRotorSeal-v0": {"observe_velocity": True},
                                       "DualRotorSeal-v1": {}}


def check_env(env_id: str) -> str:
    """``env_id`` if the benchmark knows it, else SystemExit with the known ones."""
    if env_id not in ENVS:
        raise SystemExit(f"--env must be one of {', '.join(ENVS)}, got {env_id!r}")
    return env_id


def out_dir(env_id: str) -> Path:
    """Where the env's committed artefacts live."""
    return HERE / "v1" if env_id == "DualRotorSeal-v1" else HERE


def default_env_kwargs(env_id: str) -> tuple[dict[str, Any], str]:
    """The env kwargs every agent of ``env_id``'s benchmark sees, and where they came from:
    the shipped PPO policy's training env kwargs without those that set the episode
    distribution (:data:`agents.evaluate.EPISODE_KWARGS`: the cases set those), i.e. the
    observation it was trained on; else :data:`FALLBACK_ENV_KWARGS`."""
    try:
        from agents.evaluate import EPISODE_KWARGS
        from agents.ppo import CONFIG_FILE, SHIPPED_POLICIES
    except ImportError as exc:
        return dict(FALLBACK_ENV_KWARGS[env_id]), f"fallback (agents.ppo: {exc})"
    policy = SHIPPED_POLICIES[env_id]
    cfg = policy / CONFIG_FILE
    if not cfg.is_file():
        return dict(FALLBACK_ENV_KWARGS[env_id]), f"fallback (no {cfg.name} in {policy.name})"
    trained = dict(json.loads(cfg.read_text()).get("env_kwargs", {}))
    kw = {k: v for k, v in trained.items() if k not in EPISODE_KWARGS}
    return kw, (f"the shipped PPO policy's ({policy.name}/{CONFIG_FILE}) without its "
                f"episode distribution {sorted(set(trained) - set(kw))}")
