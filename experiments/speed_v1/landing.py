"""How a speed-task policy lands on its target: speeds and actions along one episode.

Run from the repository root::

    python experiments/speed_v1/landing.py ppo:agents/policies/ppo_speed_v2
    python experiments/speed_v1/landing.py planner --every 500 --after 2800 --fine 50

Prints, every ``--every`` steps (every ``--fine`` steps after step ``--after``), the LP
speed over its target, the HP speed over its own target, HP / LP (the seal's coupling
depends on which side of 1 it is) and the policy's deterministic action (LP rate, HP
rate, in units of the rate limits), read from the observation as the baselines read it.
Episode seed ``--seed`` (default the first protocol episode's, 2968811710).
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
from policy_ride import episode  # (experiments/speed_v1/, beside this)

import dualrotor_gym  # noqa: F401
from agents import make_agent
from agents.speed import RampAgent


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("agent", help="agent spec, e.g. ppo:DIR or planner")
    p.add_argument("--env", default="DualRotorSealSpeed-v2")
    p.add_argument("--seed", type=int, default=2968811710)
    p.add_argument("--every", type=int, default=250)
    p.add_argument("--after", type=int, default=3000)
    p.add_argument("--fine", type=int, default=100)
    a = p.parse_args(argv)
    if min(a.every, a.fine) < 1 or a.after < 0:
        p.error("--every and --fine must be >= 1, --after >= 0")
    env = gym.make(a.env)
    agent, reader = make_agent(a.agent, env), RampAgent(env)
    print("step  LP/target  HP/target  HP/LP   action (LP, HP rate)")
    for n, obs, act, *_ in episode(env, agent, a.seed):
        if n % (a.fine if n > a.after else a.every) == 0:
            w, t = reader.speeds(obs[None].astype(np.float64))
            print(f"{n:4d}  {w[0, 0] / t[0, 0]:9.4f}  {w[0, 1] / t[0, 1]:9.4f}  "
                  f"{w[0, 1] / w[0, 0]:6.4f}  {np.array2string(act[:2], precision=3)}")
    env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
