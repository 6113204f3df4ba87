"""Closed-loop growth rate of linear PPO policies on DualRotorSeal-v1's own discrete model,
at gain factors 0.5, 1 and 2 (docs/v1.md, "Result").

A policy trained with ``net_arch=()`` (the tuned defaults) acts ``a = W o + b``: a static
output-feedback gain ``W`` (action units per observation unit) and a constant bias. This
script puts ``g W`` into the env's exact five-substep Newmark model at the nominal seal
(:func:`agents.static.closed_loop_parts`, the model the static gain is designed on; the
order tracker is not in it) and prints the largest growth rate ``ln|lambda| / dt`` (1/s)
for ``g`` = 0.5, 1, 2, next to the open loop and the shipped static gain (designed with a
gain margin of 2). Run from the repository root::

    python experiments/v1_policy_gain_margin.py [POLICY_DIR ...]

(default: the shipped policy ``agents/policies/ppo_seal_v1``). Needs the ``rl`` extra.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np

import dualrotor_gym  # noqa: F401  (registers the envs)
from agents._design import growth_rate
from agents.static import closed_loop_parts, static_gain

SHIPPED = Path(__file__).resolve().parents[1] / "agents" / "policies" / "ppo_seal_v1"
FACTORS = (0.5, 1.0, 2.0)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("policies", nargs="*", default=[str(SHIPPED)],
                   help="policy directories with a model.zip of a linear policy")
    args = p.parse_args(argv)
    from stable_baselines3 import PPO

    env = gym.make("DualRotorSeal-v1")
    A, B, C = closed_loop_parts(env)
    dt = env.unwrapped.control_dt  # type: ignore[attr-defined]
    print("| controller | " + " | ".join(f"growth at x{g:g} (1/s)" for g in FACTORS)
          + " | max abs gain | max abs bias |")
    print("|---|" + "---|" * (len(FACTORS) + 2))
    print(f"| open loop | {growth_rate(A, dt):.2f} | | | | |")
    Ks = static_gain(env)[0]
    print("| static | " + " | ".join(f"{growth_rate(A + g * B @ Ks @ C, dt):.2f}"
                                     for g in FACTORS) + f" | {np.abs(Ks).max():.3f} | 0 |")
    for path in args.policies:
        model = PPO.load(Path(path) / "model.zip", device="cpu")
        params = dict(model.policy.action_net.named_parameters())
        W = params["weight"].detach().numpy().astype(np.float64)
        b = params["bias"].detach().numpy().astype(np.float64)
        if W.shape != (B.shape[1], C.shape[0]):
            p.error(f"{path}: not a linear policy on this env's observation (its action "
                    f"layer is {W.shape}, the gain must be {(B.shape[1], C.shape[0])})")
        print(f"| {path} | " + " | ".join(f"{growth_rate(A + g * B @ W @ C, dt):.2f}"
                                          for g in FACTORS)
              + f" | {np.abs(W).max():.3f} | {np.abs(b).max():.2g} |")
    env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
