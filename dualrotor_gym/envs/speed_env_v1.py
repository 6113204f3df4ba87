"""``DualRotorSealSpeed-v1``: the run-up task posed so that reaching the target is the goal."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, SupportsFloat, cast

import numpy as np
from numpy.typing import NDArray

from dualrotor_gym.envs._info import sum_terms
from dualrotor_gym.envs._kernels import speed_grid as _sg
from dualrotor_gym.envs.params import SPLITS_V1, Value, check_settings
from dualrotor_gym.envs.speed_env import HP_FLOOR_RATIO, DualRotorSealSpeedEnv, SpeedPlant
from dualrotor_gym.envs.speed_rewards import speed_reward_terms, track_distance
from dualrotor_gym.errors import ParameterError

_grid_kernel = cast(Callable[..., float], _sg.grid_growth)
#: HP / LP speed ratios of the per-episode stability grid (with the operating ratio)
GRID_RATIOS = (HP_FLOOR_RATIO, 1.6)
#: LP speeds of the per-episode stability grid across the LP envelope
GRID_LP_POINTS = 8


class DualRotorSealSpeedV1Env(DualRotorSealSpeedEnv):
    """Run both spools up to the operating point; vibration on the way is the cost.

    Description
    -----------
    The plant and integrator of ``DualRotorSealSpeed-v0`` (bit for bit: same kernel, same
    rate and envelope handling), with the task re-posed (docs/speed_v1.md has the
    measurements behind it):

    * both spools are commanded (``independent_hp=True``): the LP and HP speed rates,
      each in units of its rate limit; the operating point is the LP target and the
      operating ratio's HP speed (``info["hp_target_rpm"]``);
    * the reward (:mod:`dualrotor_gym.envs.speed_rewards`) pays ``track`` (distance to
      the operating point, normalised by the run-up span: 1 at the start, 0 there),
      ``vibration`` and ``nonsync`` (log levels of the support vibration and of its
      non-synchronous part, the seal's self-excitation), each in [-1, 0] a step at unit
      weight, plus the damper ``effort`` and a ``failure`` forfeit for an early end.
      Staying at the start speed is the worst non-failing policy; the best policies
      reach the target (measured: docs/speed_v1.md);
    * the default seal is the v1 seal task's (k_s 5e7 N/m, mu 0.3) and ``split`` names
      :data:`~dualrotor_gym.envs.params.SPLITS_V1` (stable and unstable seals);
    * ``info["growth_rate_now"]``: the seal-linearised growth rate (1/s) at the speeds
      now, interpolated on a per-episode grid over the (LP, HP/LP) plane
      (``reset``'s ``info["stability_grid"]``; privileged, never observed).

    Action and observation spaces, starting state and episode end are v0's with
    ``independent_hp=True``: action ``[LP rate, HP rate (, damper forces)]`` in [-1, 1];
    observation v0's (support displacements, speeds / operating speeds, target LP /
    operating LP). The HP speed is kept >= 1.05 x LP (``hp_floor``, v0's rule: the seal model is
    coarse near equal speeds, where its sliding speed vanishes; see docs/speed_v1.md).

    Arguments
    ---------
    w_track, w_vibration, w_nonsync, w_effort : float
        Reward weights (>= 0): 1, 0.5, 0.5, 0.05.
    reward_floor : float
        ``e0`` of the log levels, m (default 1e-7).
    band : str
        v0's path scan into ``info["band"]``, default "none" here (the grid above covers
        the plane).
    horizon : int
        Steps of an episode for the ``failure`` forfeit (default 4000, the registration's
        ``max_episode_steps``).
    k_s, mu, split
        As ``DualRotorSeal-v1``.
    **kwargs
        Every other argument of ``DualRotorSealSpeed-v0`` (start_rpm, target_rpm,
        envelopes, rate limits, control_forces, band, ...).

    Version History
    ---------------
    v1: both spools commanded, goal-shaped reward, v1 seals (this class).
    v0: :class:`~dualrotor_gym.envs.speed_env.DualRotorSealSpeedEnv`.
    """

    def __init__(self, *, k_s: Value | None = None, mu: Value | None = None,
                 split: str | None = None, independent_hp: bool = True,
                 w_track: float = 1.0, w_vibration: float = 0.5, w_nonsync: float = 0.5,
                 w_effort: float = 0.05, reward_floor: float = 1e-7, horizon: int = 4000,
                 band: str = "none", **kwargs: Any) -> None:
        if split is not None and split not in SPLITS_V1:
            raise ParameterError(f"split must be one of {sorted(SPLITS_V1)} or None, "
                                 f"got {split!r}")
        check_settings(positive={}, nonneg={"w_track": w_track, "w_vibration": w_vibration,
                                            "w_nonsync": w_nonsync, "w_effort": w_effort})
        if int(horizon) != horizon or horizon < 1:
            raise ParameterError(f"horizon must be an integer >= 1, got {horizon!r}")
        rng_k = SPLITS_V1[split].k_s if split else 5e7
        rng_m = SPLITS_V1[split].mu if split else 0.3
        super().__init__(k_s=rng_k if k_s is None else k_s, mu=rng_m if mu is None else mu,
                         independent_hp=independent_hp, band=band, **kwargs)
        if not (np.isfinite(reward_floor) and 0 < reward_floor < self.rub_clearance):
            raise ParameterError(f"reward_floor must be finite and in (0, rub_clearance = "
                                 f"{self.rub_clearance:g}) m, got {reward_floor!r}")
        self.split = split
        self.speed_weights = (float(w_track), float(w_vibration), float(w_nonsync),
                              float(w_effort))
        self.reward_floor, self.horizon = float(reward_floor), int(horizon)
        self.start_speed = np.zeros(2)
        self.target_speed = np.zeros(2)
        self._steps = 0
        self.grid_lp = np.linspace(self.envelope[0][0], self.envelope[0][1], GRID_LP_POINTS)
        self.grid_ratio = np.array(sorted({GRID_RATIOS[0], self.ratio, GRID_RATIOS[1]}))
        self.grid_growth = np.zeros((self.grid_lp.size, self.grid_ratio.size))
        self._speed_history: list[NDArray[np.float64]] = []

    # ------------------------------------------------------------------ episodes
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        obs, info = super().reset(seed=seed, options=options)
        p = cast(SpeedPlant, self.plant)
        self.start_speed[:] = p.speed
        self.target_speed[:] = (self.target, self.ratio * self.target)
        self._steps = 0
        self.grid_growth = self.stability_grid()
        info["stability_grid"] = {"lp_rpm": self.grid_lp * 30.0 / np.pi,
                                  "hp_ratio": self.grid_ratio.copy(),
                                  "growth_rate": self.grid_growth.copy()}
        info.update(self._speed_info())
        self._speed_history = [p.speed * 30.0 / np.pi]
        return obs, info

    def stability_grid(self) -> NDArray[np.float64]:
        """Growth rates (1/s) of the episode's seal-linearised model on the grid
        ``grid_lp`` (rad/s) x ``grid_ratio`` (HP / LP), the plant's reduced-model
        eigenvalues (remembered per seal parameters)."""
        p = self.plant
        out = np.empty((self.grid_lp.size, self.grid_ratio.size))
        w_saved = p.w
        try:
            for i, wl in enumerate(self.grid_lp):
                for j, r in enumerate(self.grid_ratio):
                    p.w = (float(wl), float(r * wl))
                    out[i, j] = p.growth_rate()[0]
        finally:
            p.w = w_saved
        return out

    def growth_at(self, lp: float, hp: float) -> float:
        """The grid's growth rate (1/s) at speeds ``lp``, ``hp`` (rad/s), bilinear,
        clamped to the grid's edges."""
        return grid_growth(self.grid_lp, self.grid_ratio, self.grid_growth, lp, hp)

    # ------------------------------------------------------------------ steps
    def step(self, action: Any) -> tuple[NDArray[np.float32], SupportsFloat, bool, bool,
                                         dict[str, Any]]:
        obs, _, terminated, truncated, info = super().step(action)
        self._steps += 1
        p = cast(SpeedPlant, self.plant)
        ok = not info["diverged"]
        ms = p.stats[:2] if ok else np.zeros(2)
        force = (np.clip(np.asarray(action, np.float64)[self.n_speed:], -1.0, 1.0)
                 if self.control_forces else np.zeros(0))
        d = track_distance(p.speed[None, :], self.target_speed[None, :],
                           self.start_speed[None, :])
        terms = speed_reward_terms(
            np.array([ok]), ms[:1], ms[1:2], force[None, :], d, np.array([terminated]),
            np.array([max(self.horizon - self._steps, 0)]), self.speed_weights,
            self.reward_floor, self.rub_clearance)
        info["reward_terms"] = {k: float(v[0]) for k, v in terms.items()}
        info.update(self._speed_info(float(d[0])))
        if self.render_mode is not None and ok:  # v0 keeps the displacements likewise
            self._speed_history.append(p.speed * 30.0 / np.pi)
        return obs, sum_terms(info["reward_terms"]), terminated, truncated, info

    def render(self) -> NDArray[np.uint8] | None:
        """``"rgb_array"``: the speeds and targets against time above v0's orbit and
        spectrum image (:mod:`dualrotor_gym.envs.speed_render`); ``"human"``: v0's
        window (orbits and spectrum)."""
        if self.render_mode != "rgb_array":
            return super().render()
        from dualrotor_gym.envs.speed_render import render_speeds_rgb
        return render_speeds_rgb(np.array(self._speed_history), self.target_speed * 30.0 / np.pi,
                                 np.array(self._history), self.sensors, self.control_dt)

    def _speed_info(self, distance: float | None = None) -> dict[str, Any]:
        """The speed entries of ``info``; ``distance``: the step's ``track_distance`` if
        computed already."""
        p = cast(SpeedPlant, self.plant)
        if distance is None:
            distance = float(track_distance(p.speed[None, :], self.target_speed[None, :],
                                            self.start_speed[None, :])[0])
        return {"hp_target_rpm": float(self.target_speed[1]) * 30.0 / np.pi,
                "track_distance": distance,
                "growth_rate_now": self.growth_at(float(p.speed[0]), float(p.speed[1]))}


def grid_growth(grid_lp: NDArray[np.float64], grid_ratio: NDArray[np.float64],
                growth: NDArray[np.float64], lp: float, hp: float) -> float:
    """Bilinear interpolation of ``growth`` (len(grid_lp), len(grid_ratio)) at LP speed
    ``lp`` (rad/s, same units as ``grid_lp``) and ratio ``hp / lp``, clamped to the grid
    (numba kernel :func:`dualrotor_gym.envs._kernels.speed_grid.grid_growth`: it runs
    every step)."""
    return float(_grid_kernel(_f64c(grid_lp), _f64c(grid_ratio), _f64c(growth), float(lp),
                              float(hp)))


def _f64c(x: Any) -> NDArray[np.float64]:
    return np.ascontiguousarray(x, dtype=np.float64)


__all__ = ["DualRotorSealSpeedV1Env", "grid_growth"]
