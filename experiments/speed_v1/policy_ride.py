"""Where a speed-task policy rides the HP against the LP, and how much an HP offset costs.

Run from the repository root::

    python experiments/speed_v1/policy_ride.py ppo:RUN --episodes 2 --stochastic
    python experiments/speed_v1/policy_ride.py ppo:BC --offsets 0 0.01 0.03 -0.03

For each HP-action offset (added to the policy's HP rate command, units of the rate
limit, clipped to [-1, 1]) and episode: the return, the episode's end status, the range of
HP / LP speed over the run-up (from step 200 until the LP is within 3 % of its target;
the seal's growth depends on which side of 1 this is: docs/speed_v1.md) and the largest
observed support displacement (units of 1e-5 m; the rub clearance is 5). Episode ``i`` is
seeded ``seed + i`` (default the first protocol episode's seed, 2968811710).
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from typing import Any

import gymnasium as gym
import numpy as np

import dualrotor_gym  # noqa: F401
from agents import make_agent
from agents.speed import RampAgent


def episode(env: gym.Env, agent: Any, seed: int, stochastic: bool = False,
            offset: float = 0.0) -> Iterator[tuple[int, Any, np.ndarray, Any, float, dict]]:
    """Step ``agent`` through one episode of ``env`` (seed ``seed``; ``offset`` added to
    its HP rate command, clipped to [-1, 1]); per step ``(n, obs, action, next_obs,
    reward, info)``, ``obs`` the observation the action was chosen on."""
    obs, _ = env.reset(seed=seed)
    state, n, done = None, 0, False
    while not done:
        a, state = agent.predict(obs, state=state, episode_start=np.array([n == 0]),
                                 deterministic=not stochastic)
        a = np.array(a, dtype=np.float32).reshape(-1)
        a[1] = np.clip(a[1] + offset, -1.0, 1.0)
        nxt, r, term, trunc, info = env.step(a)
        yield n, obs, a, nxt, float(r), info
        obs, n, done = nxt, n + 1, bool(term or trunc)


def ride(spec: str, env_id: str, offset: float, seed: int, stochastic: bool
         ) -> dict[str, float | str]:
    """One episode of ``spec`` with ``offset`` on its HP action (module notes)."""
    env = gym.make(env_id)
    agent, speeds = make_agent(spec, env), RampAgent(env)
    ret, n = 0.0, 0
    info: dict[str, Any] = {}
    lo, hi, peak = np.inf, 0.0, 0.0
    for k, _, _, obs, r, step_info in episode(env, agent, seed, stochastic, offset):
        ret, n, info = ret + r, k + 1, step_info
        w, t = speeds.speeds(obs[None].astype(np.float64))
        peak = max(peak, float(np.abs(obs[:4]).max()))
        if n > 200 and w[0, 0] < 0.97 * t[0, 0]:
            lo, hi = min(lo, w[0, 1] / w[0, 0]), max(hi, w[0, 1] / w[0, 0])
    env.close()
    return {"return": ret, "steps": n, "status": str(info.get("status")),
            "ratio_min": lo, "ratio_max": hi, "peak": peak}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("agent", help="agent spec, e.g. ppo:DIR or planner")
    p.add_argument("--env", default="DualRotorSealSpeed-v2")
    p.add_argument("--offsets", type=float, nargs="+", default=[0.0])
    p.add_argument("--episodes", type=int, default=1)
    p.add_argument("--seed", type=int, default=2968811710)
    p.add_argument("--stochastic", action="store_true", help="sample the policy's actions")
    args = p.parse_args(argv)
    for off in args.offsets:
        for i in range(args.episodes):
            r = ride(args.agent, args.env, off, args.seed + i, args.stochastic)
            print(f"{args.agent} offset {off:+.3f} episode {i}: return {r['return']:.1f}, "
                  f"{r['steps']} steps, {r['status']}; HP/LP over the run-up "
                  f"{r['ratio_min']:.4f} .. {r['ratio_max']:.4f}; peak |x| {r['peak']:.2f}e-5 m",
                  flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
