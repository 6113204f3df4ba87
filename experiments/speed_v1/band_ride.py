"""What-if: can a speed schedule beat the ramp if the HP spool may ride near the LP speed?

``DualRotorSealSpeed-v1`` keeps HP >= 1.05 LP, where the seal's growth rate hardly depends
on the speeds (docs/speed_v1.md). The seal-linearised growth is lowest in a thin band just
below equal speeds (HP/LP ~ 0.98-0.995, ``W = wL - wH`` small and positive). This script
lowers the env's HP floor (``hp_floor``, an attribute, not a v1 argument: these runs are
NOT the released task), uses the adaptive seal quadrature (accurate near equal speeds,
docs/seal_faces.md), optionally raises the HP rate limit (so that the HP can leave the band
late and still arrive with the LP), and compares on the same episodes:

* ``ramp``: both spools at their maximum rate to the operating point;
``track`` is the return's tracking part (w_track = 1); ``unstable_time_s`` and
``mean_growth`` here are from the plant's eigenvalues along the
path (every 40th step), not the env's grid (which stops at HP/LP 1.05).

* ``band``: the planner's ``hp_late`` path with its floor at ``--band`` x LP: LP at the
  maximum rate; HP to the band at its maximum rate, riding it, leaving it at its maximum
  rate at the latest step that still arrives with the LP (with v1's HP rate limit,
  ratio x the LP's, that is at once: the ramp);
* ``band_first``: HP riding the band until the LP is on target, then at its maximum rate
  to its own (arriving late).

Run from the repository root (each episode ~10-30 s on a loaded 2-core machine)::

    python experiments/speed_v1/band_ride.py --seals 5e7,0.3 3e7,0.25 --hp-rate-factor 1 2
"""

from __future__ import annotations

import argparse
import os
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gymnasium as gym
import numpy as np

import dualrotor_gym  # noqa: F401
from agents.evaluate import episode_seeds
from agents.speed import PATHS, PlannerAgent, RampAgent
from agents.speed_metrics import speed_metrics, speed_rollout
from dualrotor_gym.envs.speed_rewards import track_distance


class BandAgent(PlannerAgent):
    """The planner forced onto ``hp_late`` with its floor at ``band`` x LP (module notes)."""

    name = "band"

    def __init__(self, env: Any, band: float) -> None:
        u = env.unwrapped
        super().__init__(env, grid=(np.asarray(u.grid_lp), np.asarray(u.grid_ratio),
                                    np.zeros((u.grid_lp.size, u.grid_ratio.size))))
        self.hp_floor = float(band)

    def initial_state(self, n_envs: int) -> Any:
        return np.full(n_envs, PATHS.index("hp_late"), dtype=np.int64)

    def reset_rows(self, state: Any, rows: Any) -> Any:
        s = np.array(state, copy=True)
        s[rows] = PATHS.index("hp_late")
        return s


class BandFirstAgent(BandAgent):
    """LP at the maximum rate; HP riding ``band`` x LP until the LP is on target, then to
    its own target at its maximum rate (arrives late: the price of the ride)."""

    name = "band_first"

    def _act(self, obs: Any, state: Any, deterministic: bool) -> tuple[Any, Any]:
        w, tgt = self.speeds(obs)
        a_l = self._lp_rate(w, tgt)
        wl_next = w[:, 0] + a_l * self.rate_step[0]
        lp_done = np.abs(tgt[:, 0] - wl_next) < 0.5 * self.rate_step[0]
        hp_des = np.where(lp_done, tgt[:, 1], self.hp_floor * wl_next)
        a_h = np.clip((hp_des - w[:, 1]) / self.rate_step[1], -1.0, 1.0)
        return self._pack(a_l, a_h), state


def path_growth(u: Any, lp_rpm: np.ndarray, hp_rpm: np.ndarray, every: int) -> np.ndarray:
    """The episode seal's linearised growth rate (1/s) at every ``every``-th step's speeds
    (the plant's eigenvalues, not the env's grid: that grid stops at HP/LP 1.05)."""
    p = u.plant
    saved = p.w
    out = []
    try:
        for n_l, n_h in zip(lp_rpm[::every], hp_rpm[::every], strict=True):
            p.w = (n_l * np.pi / 30, n_h * np.pi / 30)
            out.append(p.growth_rate()[0])
    finally:
        p.w = saved
    return np.array(out)


def run(k_s: float, mu: float, factor: float, band: float, seeds: list[int]
        ) -> dict[str, list[dict[str, float]]]:
    env = gym.make("DualRotorSealSpeed-v1", k_s=k_s, mu=mu, seal_quadrature="adaptive",
                   hp_rate_limit=factor * 1.299 * 600.0)
    u: Any = env.unwrapped
    u.hp_floor = min(band, u.hp_floor) - 0.01  # the env lets the HP into the band
    out: dict[str, list[dict[str, float]]] = {"ramp": [], "band": [], "band_first": []}
    for s in seeds:
        for name, agent in (("ramp", RampAgent(env)), ("band", BandAgent(env, band)),
                            ("band_first", BandFirstAgent(env, band))):
            tr = speed_rollout(env, agent, s)
            m = speed_metrics(tr)
            w = np.stack([tr.lp_rpm, tr.hp_rpm], axis=1) * np.pi / 30
            m["track"] = -float(np.sum(track_distance(w, u.target_speed[None, :],
                                                      u.start_speed[None, :])))
            ratio = tr.hp_rpm / tr.lp_rpm
            m["min_ratio"] = float(ratio.min())
            g = path_growth(u, tr.lp_rpm, tr.hp_rpm, 40)
            m["mean_growth"] = float(g.mean())
            m["unstable_time_s"] = float(np.mean(g > 0) * tr.t[-1])
            out[name].append(m)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seals", nargs="*", default=["5e7,0.3", "3e7,0.25"],
                    help="k_s,mu pairs (N/m, -)")
    ap.add_argument("--hp-rate-factor", nargs="*", type=float, default=[1.0, 2.0],
                    help="HP rate limit in units of v1's (ratio x the LP's 600 rad/s^2)")
    ap.add_argument("--band", type=float, default=0.995, help="HP/LP ratio of the band")
    ap.add_argument("--episodes", type=int, default=1)
    a = ap.parse_args()
    seeds = episode_seeds(0, a.episodes)
    keys = ("return", "track", "time_to_target_s", "unstable_time_s", "nonsync_rms_m",
            "crossing_peak_m", "min_ratio", "mean_growth")
    print("| k_s, mu | HP rate x | agent | " + " | ".join(keys) + " |")
    print("|---" * (len(keys) + 3) + "|")
    for pair in a.seals:
        k_s, mu = (float(x) for x in pair.split(","))
        for f in a.hp_rate_factor:
            res = run(k_s, mu, f, a.band, seeds)
            for name, rows in res.items():
                vals = [float(np.mean([r[k] for r in rows])) for k in keys]
                print(f"| {k_s:.0e}, {mu} | {f:g} | {name} | "
                      + " | ".join(f"{v:.4g}" for v in vals) + " |", flush=True)


if __name__ == "__main__":
    main()
