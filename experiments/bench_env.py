"""Benchmark: steps per second of ``DualRotorSeal-v0`` against Gymnasium's ``Pendulum-v1``.

Run: ``python experiments/bench_env.py [--steps 20000] [--model reduced|full]
[--vec-envs 16 64 256] [--vec-steps 200] [--speed-steps 2000]``.

Both environments are made with ``gymnasium.make`` (so both carry the same default
wrappers: TimeLimit, OrderEnforcing, PassiveEnvChecker), stepped with random actions drawn
beforehand (seeded), reset whenever an episode ends (resets are included in the time), in
one process with one BLAS (and OpenMP) thread. Prints steps/s of each, the ratio (target:
>= 0.2), and simulated seconds per wall second of ours. No timing is asserted anywhere.
On a shared, loaded machine ``--repeat k`` reports the best of ``k`` runs of every figure
(ours and Pendulum-v1 alternating, so both see the same load). There the ``parallel``
figures depend on numba's threading layer: with OpenMP (``omp``, numba's first choice)
every parallel launch waited ~8 ms for its second thread when both cores were busy with
other processes (a fixed cost per step: ~2,000 env-steps/s at 16 envs), ``workqueue``
did not (``--threading-layer workqueue``; the layer is process-wide, so the env sets it
only when asked: ``DualRotorSealVectorEnv(..., parallel=True, threading_layer=...)``).
With both cores busy, ``parallel`` is no faster than ``serial`` (there is no idle core).

The native vector env (``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``,
:class:`dualrotor_gym.envs.vector_env.DualRotorSealVectorEnv`) is timed in the same run at
each ``--vec-envs`` size, with the numba ``prange`` kernel (``parallel``: numba's default
thread count, BLAS still at one thread) and the serial one: total env-steps
(``num_envs * steps``) per wall second over ``--vec-steps`` steps with random actions (after
20 warm-up steps), and the same rate with the resets amortised (``num_envs`` resets per
``max_episode_steps`` steps, each at the measured cost per env of the initial
``reset(seed=...)``), both against Pendulum-v1's single-env rate (target: >= 1x).

``DualRotorSealSpeed-v0`` (varying speeds: one LU factorisation per substep) is timed the
same way as the single env over ``--speed-steps`` steps (0: skipped), with ``band="none"``
so that its resets (every 4000 steps, else a 9-speed eigenvalue scan) do not dominate.
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import gymnasium as gym
import numba
import numpy as np
from threadpoolctl import threadpool_limits

import dualrotor_gym  # noqa: F401  (registers DualRotorSeal-v0)


def steps_per_second(env: gym.Env, n_steps: int, seed: int = 0) -> float:
    """Steps per wall second over ``n_steps`` random steps (after 200 warm-up steps)."""
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(n_steps + 200)]
    for a in actions[:200]:  # warm-up: compiled kernels loaded, caches filled
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    t0 = time.perf_counter()
    for a in actions[200:]:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return n_steps / (time.perf_counter() - t0)


def vector_steps_per_second(n_envs: int, n_steps: int, parallel: bool, model: str,
                            seed: int = 0, threading_layer: str | None = None
                            ) -> dict[str, float]:
    """Env-steps per wall second of the native vector env (see the module notes)."""
    layer: dict[str, Any] = ({"threading_layer": threading_layer}
                             if parallel and threading_layer else {})
    env = gym.make_vec("DualRotorSeal-v0", num_envs=n_envs,
                       vectorization_mode="vector_entry_point", model=model, k_s=1e7,
                       parallel=parallel, **layer)
    t0 = time.perf_counter()
    env.reset(seed=seed)
    t_reset = (time.perf_counter() - t0) / n_envs
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(n_steps + 20)]
    for a in actions[:20]:
        env.step(a)
    t0 = time.perf_counter()
    for a in actions[20:]:
        env.step(a)
    t_step = (time.perf_counter() - t0) / (n_envs * n_steps)
    max_steps = env.unwrapped.max_episode_steps  # type: ignore[attr-defined]
    env.close()
    return {"steps_per_s": 1.0 / t_step,
            "steps_per_s_with_resets": 1.0 / (t_step + t_reset / max_steps),
            "reset_s_per_env": t_reset}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--model", choices=("reduced", "full"), default="reduced")
    ap.add_argument("--vec-envs", type=int, nargs="*", default=[16, 64, 256])
    ap.add_argument("--vec-steps", type=int, default=200)
    ap.add_argument("--speed-steps", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=1,
                    help="best of this many runs of every measurement (interleaved)")
    ap.add_argument("--threading-layer", choices=("default", "omp", "tbb", "workqueue"),
                    default="default",
                    help="numba's threading layer for 'parallel' (see the module notes)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    layer = None if args.threading_layer == "default" else args.threading_layer
    vec: dict[str, dict[str, float]] = {}
    ours = pend = speed = 0.0
    with threadpool_limits(1):
        ours_env = gym.make("DualRotorSeal-v0", model=args.model, k_s=1e7)
        pend_env = gym.make("Pendulum-v1")
        speed_env = gym.make("DualRotorSealSpeed-v0", model=args.model, k_s=1e7, band="none")
        for _ in range(args.repeat):  # ours and the yardstick alternate: same load on both
            ours = max(ours, steps_per_second(ours_env, args.steps))
            pend = max(pend, steps_per_second(pend_env, args.steps))
            if args.speed_steps > 0:
                speed = max(speed, steps_per_second(speed_env, args.speed_steps))
    speed = speed if args.speed_steps > 0 else float("nan")
    # one BLAS thread here too, but numba's (OpenMP) threads left to prange
    with threadpool_limits(1, user_api="blas"):
        for n in args.vec_envs:
            for par in (True, False):
                r = max((vector_steps_per_second(n, args.vec_steps, par, args.model,
                                                 threading_layer=layer)
                         for _ in range(args.repeat)), key=lambda d: d["steps_per_s"])
                r["ratio_to_pendulum"] = r["steps_per_s"] / pend
                r["ratio_to_single"] = r["steps_per_s"] / ours
                vec[f"{n}_{'parallel' if par else 'serial'}"] = r
    control_dt = ours_env.unwrapped.control_dt  # type: ignore[attr-defined]
    out = {"threading_layer": numba.threading_layer() if vec else "unused",
           "DualRotorSeal-v0_steps_per_s": ours, "Pendulum-v1_steps_per_s": pend,
           "ratio": ours / pend, "target_ratio": 0.2, "model": args.model,
           "simulated_s_per_wall_s": ours * control_dt,
           "numba_threads": numba.get_num_threads(), "vector": vec,
           "DualRotorSealSpeed-v0_steps_per_s": speed}
    if args.json:
        print(json.dumps(out))
        return
    print(f"DualRotorSeal-v0 ({args.model} model): {ours:9.0f} steps/s "
          f"({ours * control_dt:.2f} simulated s per wall s)")
    print(f"Pendulum-v1:                        {pend:9.0f} steps/s")
    print(f"ratio: {ours / pend:.3f} (target >= 0.2)")
    print(f"DualRotorSealSpeed-v0:              {speed:9.0f} steps/s "
          f"(x{speed / pend:.3f} Pendulum-v1)")
    print(f"vector env ({numba.get_num_threads()} numba threads for 'parallel', layer "
          f"{out['threading_layer']}; env-steps/s, "
          "ratios to Pendulum-v1 and to the single env; resets amortised in the last column)")
    for key, r in vec.items():
        n, mode = key.split("_")
        print(f"  {int(n):4d} envs {mode:8s}: {r['steps_per_s']:9.0f} steps/s "
              f"x{r['ratio_to_pendulum']:5.2f} Pendulum  x{r['ratio_to_single']:5.2f} single"
              f"  ({r['steps_per_s_with_resets']:7.0f} with resets, "
              f"{r['reset_s_per_env'] * 1e3:.0f} ms per reset)")
    best = max((r["steps_per_s"] for r in vec.values()), default=float(np.nan))
    print(f"best vector rate / Pendulum-v1: {best / pend:.2f} (target >= 1)")


if __name__ == "__main__":
    main()
