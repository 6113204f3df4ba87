"""Benchmark: env-steps/s of the native speed-task vector env vs the single env.

Run: ``python experiments/bench_speed_env.py [--env DualRotorSealSpeed-v2] [--steps 400]
[--vec-envs 2 8 16] [--vec-steps 100] [--repeat 2] [--threading-layer workqueue]
[--actions random|max]`` (``experiments/bench_env.py`` runs the same measurement in its
rounds, ``--speed-envs``).

The style of ``experiments/bench_env.py``: the single env through ``gymnasium.make``
(default wrappers), the vector env through ``gymnasium.make_vec(...,
vectorization_mode="vector_entry_point")``, serial and ``parallel=True`` (numba ``prange``
over the rotors, numba's default thread count), random actions drawn beforehand, one BLAS
thread, resets excluded (the first reset before the clock; episodes are 4000 steps long).
Prints env-steps/s (wall) of each and the ratio to the single env, measured in one run
(``--repeat k``: best of ``k``, the kinds alternating so that they see the same load).
No timing is asserted anywhere; on the shared development machine say the load
(``os.getloadavg`` is printed).
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gymnasium as gym
import numpy as np
from threadpoolctl import threadpool_limits

import dualrotor_gym  # noqa: F401

ENV = "DualRotorSealSpeed-v2"


def _actions(kind: str, shape: tuple[int, ...]) -> np.ndarray:
    """Random actions in [-1, 1] (the rate changes every step, so every step restarts every
    env's acceleration), or ``"max"``: all +1 (the ramp's constant rate)."""
    if kind == "max":
        return np.ones(shape)
    return np.random.default_rng(0).uniform(-1, 1, shape)


def _rates(env: Any, acts: np.ndarray, n_envs: int) -> tuple[float, float]:
    """Env-steps per wall second and per CPU second of this process (all its threads) of
    ``env`` stepped through ``acts`` after one warm-up step (compilation, caches)."""
    env.step(acts[0].astype(np.float32))
    t0, c0 = time.perf_counter(), time.process_time()
    for a in acts:
        env.step(a.astype(np.float32))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return n_envs * len(acts) / wall, n_envs * len(acts) / cpu


def single_rate(n_steps: int, kind: str, env_id: str = ENV) -> tuple[float, float]:
    """Steps per wall and per CPU second of ``gymnasium.make(env_id)`` over ``n_steps``."""
    env = gym.make(env_id)
    env.reset(seed=0)
    return _rates(env, _actions(kind, (n_steps, *(env.action_space.shape or ()))), 1)


def vector_rate(n_envs: int, n_steps: int, parallel: bool | None, layer: str | None,
                kind: str, env_id: str = ENV) -> tuple[float, float]:
    """Env-steps per wall and per CPU second of the native vector env (``parallel``: the
    kernel forced serial / ``prange``, None: the env's own choice by measured time)."""
    kw: dict[str, Any] = {"parallel": parallel}
    if parallel is not False:
        kw["threading_layer"] = layer
    env = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **kw)
    env.reset(seed=0)
    return _rates(env, _actions(kind, (n_steps, *(env.action_space.shape or ()))), n_envs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default=ENV)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--vec-envs", type=int, nargs="*", default=[2, 8, 16])
    ap.add_argument("--vec-steps", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--threading-layer", default=None,
                    choices=(None, "workqueue", "omp", "tbb"))
    ap.add_argument("--actions", choices=("random", "max"), default="random")
    a = ap.parse_args()
    print(f"{a.env}, {a.actions} actions; load average before: {os.getloadavg()}", flush=True)
    with threadpool_limits(1):
        best: dict[str, float] = {}
        for _ in range(a.repeat):
            best["single"] = max(best.get("single", 0.0),
                                 single_rate(a.steps, a.actions, a.env)[0])
            for n in a.vec_envs:
                for par in (False, True):
                    k = f"vec{n}-{'parallel' if par else 'serial'}"
                    best[k] = max(best.get(k, 0.0),
                                  vector_rate(n, a.vec_steps, par, a.threading_layer,
                                              a.actions, a.env)[0])
    s = best["single"]
    for k, v in best.items():
        print(f"{k:20s} {v:9.0f} env-steps/s   {v / s:5.2f}x single", flush=True)
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
