"""Benchmark: env-steps/s of the native speed-task vector env vs the single env.

Run: ``python experiments/bench_speed_env.py [--env DualRotorSealSpeed-v3] [--steps 400]
[--vec-envs 2 8 16 64] [--vec-steps 100] [--repeat 2] [--threading-layer workqueue]
[--actions random|max] [--breakdown 16]`` (``experiments/bench_env.py`` runs the same
measurement in its rounds, ``--speed-envs``). ``--breakdown N`` also splits the single
and the ``N``-env serial vector step into the kernel call and the rest, and prints what
that split allows (:func:`ceiling`): the best ratio the vector env can reach on this
machine's threads, and the kernel cost the 4x of issue 12 would need.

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
import math
import os
import time
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gymnasium as gym
import numba
import numpy as np
from threadpoolctl import threadpool_limits

import dualrotor_gym  # noqa: F401

ENV = "DualRotorSealSpeed-v3"


def _actions(kind: str, shape: tuple[int, ...]) -> np.ndarray:
    """Random actions in [-1, 1] (the rate changes every step, so every step restarts every
    env's acceleration), or ``"max"``: all +1 (the ramp's constant rate)."""
    if kind == "max":
        return np.ones(shape)
    return np.random.default_rng(0).uniform(-1, 1, shape)


def _timed_steps(env: Any, acts: np.ndarray, spent: list[float] | None = None
                 ) -> tuple[float, float]:
    """Wall and CPU seconds (this process, all its threads) of stepping ``env`` through
    ``acts`` after one warm-up step (compilation, caches); ``spent[0]``, if given, is
    zeroed after the warm-up (the timed part's own counter)."""
    env.step(acts[0].astype(np.float32))
    if spent is not None:
        spent[0] = 0.0
    t0, c0 = time.perf_counter(), time.process_time()
    for a in acts:
        env.step(a.astype(np.float32))
    return time.perf_counter() - t0, time.process_time() - c0


def _rates(env: Any, acts: np.ndarray, n_envs: int) -> tuple[float, float]:
    """Env-steps per wall second and per CPU second of ``env`` through ``acts``."""
    wall, cpu = _timed_steps(env, acts)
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


def breakdown(n_envs: int, n_steps: int, env_id: str = ENV, vec_steps: int = 100
              ) -> dict[str, float]:
    """Wall us per env-step of the whole step and of its kernel call: the single env
    (``plant.advance``: restart + kernel; ``n_steps`` steps) and the serial vector env (its
    batched kernel call; ``vec_steps`` steps), random actions, after one warm-up step."""
    spent = [0.0]
    env = gym.make(env_id)
    env.reset(seed=0)
    plant = env.unwrapped.plant  # type: ignore[attr-defined]
    advance = plant.advance
    plant.advance = lambda: _timed_call(advance, (), spent)
    single = _split(env, _actions("random", (n_steps, *(env.action_space.shape or ()))),
                    spent, 1)
    venv = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point",
                        parallel=False)
    venv.reset(seed=0)
    u = venv.unwrapped
    kernel = u._kernel  # type: ignore[attr-defined]
    u._kernel = lambda *a: _timed_call(kernel, a, spent)  # type: ignore[attr-defined]
    shape = (vec_steps, n_envs, *(venv.single_action_space.shape or ()))
    vec = _split(venv, _actions("random", shape), spent, n_envs)
    return {"single_step_us": single[0], "single_kernel_us": single[1],
            "vec_step_us": vec[0], "vec_kernel_us": vec[1]}


def ceiling(b: dict[str, float], threads: int, target: float = 4.0) -> dict[str, float]:
    """What the split :func:`breakdown` measured allows: the vector env's best ratio to the
    single env and the kernel cost a ``target`` ratio needs.

    With ``K_s, P_s`` the single env's kernel and the rest of its step and ``K_v, P_v`` the
    serial vector env's (us per env-step), ``threads`` cores at best divide ``K_v`` and
    leave ``P_v`` (serial Python), so the ratio is at most
    ``R_max = (K_s + P_s) / (K_v / threads + P_v)``. A cheaper kernel shrinks ``K_s`` and
    ``K_v`` alike (the same kernel per rotor): ``target`` needs ``K_v <= (P_s - target
    P_v) / (target / threads - K_s / K_v)`` (``inf`` where the denominator is <= 0: any
    kernel would do). Returns ``r_max``, ``k_needed_us`` and ``cut`` (``K_v /
    k_needed_us``, the factor the kernel would have to shrink by).
    """
    k_s, k_v = b["single_kernel_us"], b["vec_kernel_us"]
    p_s, p_v = b["single_step_us"] - k_s, b["vec_step_us"] - k_v
    r_max = (k_s + p_s) / (k_v / threads + p_v)
    den = target / threads - k_s / k_v
    need = (p_s - target * p_v) / den if den > 0 else float("inf")
    need = max(need, 0.0)
    return {"r_max": r_max, "k_needed_us": need,
            "cut": k_v / need if need > 0 else float("inf")}


def _timed_call(f: Any, args: tuple[Any, ...], spent: list[float]) -> Any:
    """``f(*args)``, its wall time added to ``spent[0]``."""
    t0 = time.perf_counter()
    out = f(*args)
    spent[0] += time.perf_counter() - t0
    return out


def _split(env: Any, acts: np.ndarray, spent: list[float], n_envs: int
           ) -> tuple[float, float]:
    """Wall us per env-step of the steps through ``acts`` and of the part ``spent`` counts."""
    wall, _ = _timed_steps(env, acts, spent)
    n = len(acts) * n_envs
    return 1e6 * wall / n, 1e6 * spent[0] / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default=ENV)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--vec-envs", type=int, nargs="*", default=[2, 8, 16, 64])
    ap.add_argument("--vec-steps", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--threading-layer", default=None,
                    choices=(None, "workqueue", "omp", "tbb"))
    ap.add_argument("--actions", choices=("random", "max"), default="random")
    ap.add_argument("--breakdown", type=int, default=0, metavar="N",
                    help="also split the single and the N-env vector step into kernel / rest")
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
    if a.breakdown:
        with threadpool_limits(1):
            b = breakdown(a.breakdown, a.steps, a.env, a.vec_steps)
        print(f"us per env-step (wall): single {b['single_step_us']:.0f}, of which the "
              f"plant's advance {b['single_kernel_us']:.0f}; vector ({a.breakdown} envs, "
              f"serial) {b['vec_step_us']:.0f}, of which the kernel call "
              f"{b['vec_kernel_us']:.0f}")
        threads = numba.get_num_threads()
        c = ceiling(b, threads)
        if math.isinf(c["k_needed_us"]):
            need = "any kernel would do"
        elif math.isinf(c["cut"]):
            need = "no kernel would do (the vector env's Python alone is too slow)"
        else:
            need = (f"it would need the kernel (both envs') at <= {c['k_needed_us']:.0f} us "
                    f"per env-step, {c['cut']:.1f}x cheaper than now")
        print(f"ceiling: with the kernel split perfectly over {threads} threads the vector "
              f"env reaches at most {c['r_max']:.2f}x its single env; for 4x {need}")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
