"""The evaluation protocol: fixed episode seeds, per-episode metrics, robust aggregates.

:func:`evaluate` runs one agent on one environment over a fixed, published list of episode
seeds and returns a JSON-ready dict (the contract of ``dualrotor-gym evaluate --json``)::

    {"env": ID, "agent": SPEC, "episodes": N,
     "metrics": {"return": {"mean", "std", "iqm", "ci95": [lo, hi], "n"}, "rms_m": {...},
                 "peak_m": {...}, "nonsync_rms_m": {...}, "effort": {...},
                 "growth_rate": {...}},
     "failure_rate": F, ...context (seeds, split, env kwargs, versions)...,
     "per_episode": {metric: [N values], "failure": [...], "status": [...], ...}}

Protocol (docs/evaluation.md)
-----------------------------
* Seeds: episode ``i`` is reset with ``seed_i = SeedSequence(seed).generate_state(N)[i]``
  (:func:`episode_seeds`; a prefix of a longer list: the first 5 seeds of a 20-episode run
  are those of a 5-episode run with the same ``seed``).
* One env, ``gymnasium.make(env_id, split=..., **env_kwargs)`` (time limit from the
  registration unless ``max_episode_steps`` is given), one agent
  ``agents.make_agent(agent_spec, env)``; each episode ``env.reset(seed=seed_i)`` then
  ``agent.predict(obs, state, episode_start=[first step], deterministic=True)`` until
  terminated or truncated. Episodes are independent tasks
  (:func:`dualrotor_gym.parallel.map_tasks`, ``backend``): a worker process or Ray task
  makes its own env and agent, and every episode depends on its seed alone, so the
  document is the same for every backend and worker count.
* Per-episode metrics over the steps (the post-action ``info`` of each step; reset's initial
  state is not scored): ``return`` (sum of rewards, -); ``rms_m`` (RMS over steps and sensor
  channels of the true support displacement ``info["support_displacement_m"]``, m);
  ``peak_m`` (largest radial amplitude ``hypot(x, y)`` of a sensed support, m);
  ``nonsync_rms_m`` (RMS of ``info["nonsync_residual_m"]``, m); ``effort`` (RMS actuator
  force over steps and channels, ``info["actuator_force_n"]``, N); ``growth_rate`` (1/s,
  :func:`growth_rate`); ``failure`` (terminated by rub or divergence). A failed episode
  keeps its metrics up to its end (non-finite rows of a diverged step are dropped).
  ``DualRotorSealSpeed-v1`` and ``-v2`` (the run-up task) report the run-up's metrics
  instead (:mod:`agents.speed_metrics`: ``return``, ``time_to_target_s``, ``overshoot``,
  ``unstable_time_s``, ``crossing_peak_m``, ``crossing_rms_m``, ``nonsync_rms_m``,
  ``effort``; :func:`metric_names`), with the same statistics and layout; ``units``
  names each metric's unit.
* Aggregates (:func:`aggregate`): mean, sample std (``ddof=1``), interquartile mean
  (``scipy.stats.trim_mean(x, 0.25)``, rliable's IQM), and a 95% percentile bootstrap
  confidence interval of the mean (2000 resamples, seeded by ``seed``); metrics that are not
  finite in an episode (a growth rate of a too-short episode) are left out (``n`` counts the
  episodes that enter). ``failure_rate`` is the fraction of failed episodes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from agents.metrics import (
    GROWTH_MIN_WINDOWS,
    GROWTH_WINDOW_S,
    METRIC_UNITS,
    METRICS,
    N_BOOT,
    EpisodeTrace,
    aggregate,
    bootstrap_ci,
    episode_metrics,
    growth_rate,
    rollout,
)
from agents.speed_metrics import (
    SPEED_INFO_KEYS,
    SPEED_METRICS,
    SPEED_RESET_KEYS,
    SPEED_UNITS,
    is_speed_task,
    speed_metrics,
    speed_trace,
)
from dualrotor_gym.parallel import SERIAL, Backend, map_tasks

__all__ = ["EPISODE_KWARGS", "GROWTH_MIN_WINDOWS", "GROWTH_WINDOW_S", "METRICS",
           "METRIC_UNITS", "N_BOOT", "PROTOCOL", "EpisodeTrace", "aggregate", "bootstrap_ci",
           "episode_metrics", "episode_seeds", "evaluate", "format_table", "growth_rate",
           "metric_names", "policy_env_kwargs", "rollout"]

PROTOCOL = "dualrotor-eval-v1"


# ---------------------------------------------------------------------- seeds
def episode_seeds(seed: int, episodes: int) -> list[int]:
    """The published evaluation seeds: ``SeedSequence(seed).generate_state(episodes)``.

    Parameters
    ----------
    seed : int
        Protocol seed, >= 0.
    episodes : int
        Number of episodes, >= 1.

    Returns
    -------
    list of int
        One ``reset`` seed per episode (uint32 values); a prefix of the list for any larger
        ``episodes``.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) \
            or episodes < 1:
        raise ValueError(f"episodes must be an integer >= 1, got {episodes!r}")
    return [int(s) for s in np.random.SeedSequence(int(seed)).generate_state(int(episodes))]


# ---------------------------------------------------------------------- the protocol
def _make_env(env_id: str, split: str | None, env_kwargs: Mapping[str, Any] | None,
              max_episode_steps: int | None) -> tuple[Any, dict[str, Any], int]:
    """The env, its keyword arguments (``split`` included) and its time limit, steps."""
    import gymnasium as gym

    import dualrotor_gym  # noqa: F401  (registers the environments)

    if env_kwargs is None:
        kw: dict[str, Any] = {}
    elif isinstance(env_kwargs, Mapping) and all(isinstance(k, str) for k in env_kwargs):
        kw = dict(env_kwargs)
    else:
        raise ValueError(f"env_kwargs must be a JSON object (a mapping of argument names), "
                         f"got {env_kwargs!r}")
    if split is not None:  # the env itself checks the name
        if "split" in kw and kw["split"] != split:
            raise ValueError(f"split {split!r} conflicts with env_kwargs['split'] = "
                             f"{kw['split']!r}")
        kw["split"] = split
    if max_episode_steps is not None and (isinstance(max_episode_steps, bool)
                                          or int(max_episode_steps) < 1):
        raise ValueError(f"max_episode_steps must be an integer >= 1, got "
                         f"{max_episode_steps!r}")
    if env_id not in gym.registry:
        raise ValueError(f"unknown environment {env_id!r}; registered seal environments: "
                         + ", ".join(k for k in gym.registry if k.startswith("DualRotor")))
    limit = max_episode_steps or gym.registry[env_id].max_episode_steps
    if limit is None:
        raise ValueError(f"{env_id} has no time limit: give max_episode_steps")
    try:
        env = gym.make(env_id, max_episode_steps=int(limit), **kw)
    except TypeError as exc:  # an unknown keyword: the env's constructor says which
        raise ValueError(f"env_kwargs rejected by {env_id}: {exc}") from exc
    return env, kw, int(limit)


def policy_env_kwargs(agent_spec: str, env_id: str, env_kwargs: Mapping[str, Any] | None
                      ) -> Mapping[str, Any] | None:
    """``env_kwargs`` completed with a saved policy's training env kwargs.

    For ``ppo[:PATH]`` the policy's ``config.json`` says which env and kwargs it was trained
    with (its observation layout depends on them): those kwargs are added to the
    user's, except the episode distribution (``k_s``, ``mu``, ``N0``, ``split``,
    ``perturbation``, ``unbalance_scale``), which is the evaluation's to choose. Other
    agents: ``env_kwargs`` unchanged.

    Raises
    ------
    ValueError
        The policy was trained on another env id, or an explicit kwarg conflicts with the
        policy's value (the message names both).
    """
    name, _, path = str(agent_spec).partition(":")
    if name != "ppo":
        return env_kwargs
    from agents.ppo import SHIPPED_POLICIES, policy_config

    cfg = policy_config(path or None, env_id if env_id in SHIPPED_POLICIES else None)
    trained_on = cfg.get("env_id")
    if trained_on is not None and trained_on != env_id:
        raise ValueError(f"the policy {agent_spec!r} was trained on {trained_on}, not "
                         f"{env_id}; evaluate it with --env {trained_on}")
    kw = dict(env_kwargs or {})
    for key, val in dict(cfg.get("env_kwargs", {})).items():
        if key in EPISODE_KWARGS:
            continue
        if key in kw and kw[key] != val:
            raise ValueError(f"env kwarg {key}={kw[key]!r} conflicts with the policy's "
                             f"{key}={val!r} ({agent_spec!r} was trained with it)")
        kw[key] = val
    return kw


#: env kwargs that set the episode distribution: the evaluation's, never a policy's
EPISODE_KWARGS = frozenset({"k_s", "mu", "N0", "split", "perturbation", "unbalance_scale"})


def _jsonable(v: Any) -> Any:
    """Floats with NaN/inf as None, numpy scalars and arrays as Python values."""
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple, np.ndarray)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    return v


def evaluate(env_id: str, agent_spec: str, episodes: int, seed: int = 0,
             split: str | None = None, env_kwargs: Mapping[str, Any] | None = None,
             progress: bool = True, max_episode_steps: int | None = None,
             agent_kwargs: Mapping[str, Any] | None = None, *,
             backend: Backend = SERIAL) -> dict[str, Any]:
    """Evaluate an agent with the published protocol (module notes, docs/evaluation.md).

    Parameters
    ----------
    env_id : str
        A registered environment (``"DualRotorSeal-v0"``, ``"DualRotorSealSpeed-v1"``...).
    agent_spec : str
        ``"zero"``, ``"velocity"``, ``"lqr"``, ``"lqg"``, ``"ppo"`` or ``"ppo:PATH"``;
        the speed task's ``"ramp"``, ``"planner"``, ``"*_sched"`` (:func:`agents.make_agent`).
    episodes : int
        Number of episodes, >= 1.
    seed : int
        Protocol seed, >= 0 (episode seeds: :func:`episode_seeds`; also the bootstrap's).
    split : {"train", "test"}, optional
        The env's parameter split.
    env_kwargs : mapping, optional
        Further keyword arguments of the env (a JSON object on the CLI); the env rejects
        unknown ones.
    progress : bool
        tqdm progress bar over the episodes (stderr).
    max_episode_steps : int, optional
        Time limit, steps (default: the registration's, 2000 = 1 s for DualRotorSeal-v0).
    agent_kwargs : mapping, optional
        Keyword arguments of the agent's constructor.
    backend : Backend
        Where the episodes run (:mod:`dualrotor_gym.parallel`: serial, local processes,
        Ray); the document does not depend on it.

    Returns
    -------
    dict
        The JSON contract (module notes); every float finite or None.

    Raises
    ------
    ValueError
        Bad ``episodes``, ``seed``, ``split``, ``env_kwargs``, ``max_episode_steps``, an
        unknown env or agent.
    ImportError
        The agent's module (or its dependencies) is not available.
    dualrotor_gym.parallel.TaskError
        An episode raised (its seed named; the finished episodes' records on the error).
    """
    import dualrotor_gym
    from agents import make_agent

    seeds = episode_seeds(seed, episodes)
    env_kwargs = policy_env_kwargs(agent_spec, env_id, env_kwargs)
    with threadpool_limits(1):  # as in the workers: the env's and agent's design matrices
        env, kw, limit = _make_env(env_id, split, env_kwargs, max_episode_steps)
    setup = _Setup(env_id, kw, limit, agent_spec, dict(agent_kwargs or {}))
    global _EPISODE_WORKER
    try:
        with threadpool_limits(1):
            agent = make_agent(agent_spec, env, **setup.agent_kwargs)
        agent_name = getattr(agent, "name", type(agent).__name__)
        names, units = metric_names(env)
        _EPISODE_WORKER = (setup, env, agent)  # the serial path reuses them
        records = map_tasks(_episode, seeds, backend=backend, shared=setup,
                            progress=progress, desc=f"evaluate {agent_spec}", unit="ep")
    finally:
        _EPISODE_WORKER = None
        env.close()
    per, extra = _collect(records, names)
    per["failure"] = [bool(f) for f in per["failure"]]
    doc = {"env": env_id, "agent": agent_spec, "episodes": int(episodes),
           "metrics": {k: aggregate(per[k], seed=seed) for k in names},
           "failure_rate": float(np.mean(per["failure"])),
           "seed": int(seed), "split": kw.get("split"), "env_kwargs": kw,
           "max_episode_steps": limit, "deterministic": True,
           "agent_name": agent_name,
           "episode_seeds": seeds, "protocol": PROTOCOL,
           "version": dualrotor_gym.__version__,
           "units": units,
           "per_episode": {**per, **extra}}
    out: dict[str, Any] = _jsonable(doc)
    return out


@dataclass(frozen=True)
class _Setup:
    """What a worker needs to make the evaluation's env and agent (picklable)."""

    env_id: str
    env_kwargs: dict[str, Any]  # split included
    limit: int
    agent_spec: str
    agent_kwargs: dict[str, Any]


# this process's env and agent of one set-up (a worker runs many episodes of one evaluation)
_EPISODE_WORKER: tuple[_Setup, Any, Any] | None = None


def _episode(setup: _Setup, seed: int) -> dict[str, Any]:
    """One deterministic episode's task: its metrics, failure, status, length, true seal and
    linear growth rate."""
    global _EPISODE_WORKER
    if _EPISODE_WORKER is None or _EPISODE_WORKER[0] != setup:
        from agents import make_agent

        if _EPISODE_WORKER is not None:
            _EPISODE_WORKER[1].close()
        env, _, _ = _make_env(setup.env_id, None, setup.env_kwargs, setup.limit)
        _EPISODE_WORKER = (setup, env, make_agent(setup.agent_spec, env,
                                                  **setup.agent_kwargs))
    _, env, agent = _EPISODE_WORKER
    if is_speed_task(env):
        tr = rollout(env, agent, seed, True, SPEED_INFO_KEYS, SPEED_RESET_KEYS)
        metrics = speed_metrics(speed_trace(tr))
    else:
        tr = rollout(env, agent, seed, deterministic=True)
        metrics = episode_metrics(tr)
    return {**metrics, "status": tr.status, "steps": int(tr.t.size),
            "seal": tr.episode_info.get("seal"),
            "linear_growth_rate": tr.episode_info.get("growth_rate")}


def metric_names(env: Any) -> tuple[tuple[str, ...], dict[str, str]]:
    """The metrics :func:`evaluate` reports for ``env`` and their units: the run-up's
    (:mod:`agents.speed_metrics`) for ``DualRotorSealSpeed-v1`` / ``-v2``, else
    :data:`METRICS`."""
    if is_speed_task(env):
        return tuple(m for m in SPEED_METRICS if m != "failure"), dict(SPEED_UNITS)
    return METRICS, dict(METRIC_UNITS)


def _collect(records: list[dict[str, Any]], names: tuple[str, ...]
             ) -> tuple[dict[str, list[Any]], dict[str, list[Any]]]:
    """The episodes' records as lists: the metrics ``names`` (and ``failure``), and the
    status, length, true seal and linear growth rate of each episode."""
    per = {k: [r[k] for r in records] for k in (*names, "failure")}
    extra = {k: [r[k] for r in records]
             for k in ("status", "steps", "seal", "linear_growth_rate")}
    return per, extra


# ---------------------------------------------------------------------- text report
def format_table(result: Mapping[str, Any]) -> str:
    """A readable table of an :func:`evaluate` result (what the CLI prints)."""
    def num(v: Any) -> str:
        return "-" if v is None else f"{v:.4g}"

    head = (f"{result['env']}  agent {result['agent']}  split {result['split'] or '-'}  "
            f"{result['episodes']} episodes, seed {result['seed']}")
    lines = [head, f"{'metric':<16}{'unit':>5}{'mean':>12}{'std':>12}{'IQM':>12}"
             f"{'95% CI of mean':>26}"]
    for name, m in result["metrics"].items():
        ci = f"[{num(m['ci95'][0])}, {num(m['ci95'][1])}]"
        lines.append(f"{name:<17}{result['units'][name]:>4}{num(m['mean']):>12}"
                     f"{num(m['std']):>12}{num(m['iqm']):>12}{ci:>26}")
    lines.append(f"failure rate (rub or divergence): {result['failure_rate']:.3g}")
    return "\n".join(lines)

