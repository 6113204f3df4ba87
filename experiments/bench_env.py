"""Benchmark: steps per second of ``DualRotorSeal-v0`` against Gymnasium's ``Pendulum-v1``.

Run: ``python experiments/bench_env.py [--steps 20000] [--model reduced|full]``.

Both environments are made with ``gymnasium.make`` (so both carry the same default
wrappers: TimeLimit, OrderEnforcing, PassiveEnvChecker), stepped with random actions drawn
beforehand (seeded), reset whenever an episode ends (resets are included in the time), in
one process with one BLAS thread. Prints steps/s of each, the ratio (target: >= 0.2), and
simulated seconds per wall second of ours. No timing is asserted anywhere.
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium as gym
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--model", choices=("reduced", "full"), default="reduced")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    with threadpool_limits(1):
        ours_env = gym.make("DualRotorSeal-v0", model=args.model, k_s=1e7)
        ours = steps_per_second(ours_env, args.steps)
        pend = steps_per_second(gym.make("Pendulum-v1"), args.steps)
    control_dt = ours_env.unwrapped.control_dt  # type: ignore[attr-defined]
    out = {"DualRotorSeal-v0_steps_per_s": ours, "Pendulum-v1_steps_per_s": pend,
           "ratio": ours / pend, "target_ratio": 0.2, "model": args.model,
           "simulated_s_per_wall_s": ours * control_dt}
    if args.json:
        print(json.dumps(out))
        return
    print(f"DualRotorSeal-v0 ({args.model} model): {ours:9.0f} steps/s "
          f"({ours * control_dt:.2f} simulated s per wall s)")
    print(f"Pendulum-v1:                        {pend:9.0f} steps/s")
    print(f"ratio: {ours / pend:.3f} (target >= 0.2)")


if __name__ == "__main__":
    main()
