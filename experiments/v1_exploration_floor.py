"""What PPO's exploration noise costs on DualRotorSeal-v1: the static gain's episodes with
and without the noise a training policy adds (docs/v1.md, "What the fixed-std exploration
cost, and gSDE").

Three ways of acting around the shipped static gain ``a = K o`` (agents/static.py), on the
same episodes of the default case:

- ``none``: the deterministic gain (what evaluation sees);
- ``gaussian``: plus a fixed-std Gaussian, ``std`` policy units per actuator and step (the
  tuned defaults' exploration before gSDE: ``log_std_init`` -4.5, std 0.011);
- ``gsde``: plus the observation times a random gain matrix of entries N(0, std^2), drawn
  anew every ``n_steps`` steps (gSDE on a linear policy: its features are the observation).

Prints the non-synchronous RMS (um), return and final growth (1/s) of each, averaged over
the episodes. Run from the repository root::

    python experiments/v1_exploration_floor.py [--episodes 3] [--std 0.011]
"""

from __future__ import annotations

import argparse
from typing import Any

import gymnasium as gym
import numpy as np

import dualrotor_gym  # noqa: F401  (registers the envs)
from agents import make_agent
from agents.metrics import episode_metrics, rollout


class NoisyAgent:
    """``base``'s deterministic action plus exploration noise of kind ``mode``."""

    def __init__(self, base: Any, mode: str, std: float, n_steps: int,
                 rng: np.random.Generator) -> None:
        self.base, self.mode, self.std, self.n_steps, self.rng = base, mode, std, n_steps, rng
        self.step = 0
        self.gain: np.ndarray | None = None

    def predict(self, obs: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        a, _ = self.base.predict(obs, deterministic=True)
        a = np.asarray(a, dtype=np.float64)
        if self.mode == "gaussian":
            a = a + self.rng.normal(0.0, self.std, a.shape)
        elif self.mode == "gsde":
            if self.gain is None or self.step % self.n_steps == 0:
                self.gain = self.rng.normal(0.0, self.std, (np.size(obs), a.size))
            a = a + (np.ravel(obs) @ self.gain).reshape(a.shape)
        self.step += 1
        return np.clip(a, -1.0, 1.0).astype(np.float32), state


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=3, help="episodes per mode (default 3)")
    p.add_argument("--seed", type=int, default=100, help="first episode seed (default 100)")
    p.add_argument("--std", type=float, default=0.011,
                   help="noise std, policy units (default 0.011 = exp(-4.5))")
    p.add_argument("--n-steps", type=int, default=256,
                   help="steps between gSDE gain draws (default 256: one rollout)")
    args = p.parse_args(argv)
    if args.episodes < 1 or not args.std > 0 or args.n_steps < 1:
        p.error("--episodes and --n-steps must be >= 1 and --std > 0")
    env = gym.make("DualRotorSeal-v1")
    base = make_agent("static", env)
    print("| exploration | non-sync RMS (um) | return | final growth (1/s) |")
    print("|---|---|---|---|")
    for mode in ("none", "gaussian", "gsde"):
        agent = NoisyAgent(base, mode, args.std, args.n_steps, np.random.default_rng(0))
        ms = [episode_metrics(rollout(env, agent, args.seed + i))
              for i in range(args.episodes)]
        print(f"| {mode} | {1e6 * np.mean([m['nonsync_rms_m'] for m in ms]):.4f} | "
              f"{np.mean([m['return'] for m in ms]):.0f} | "
              f"{np.mean([m['growth_rate'] for m in ms]):.2f} |")
    env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
