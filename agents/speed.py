"""Speed-schedule baselines for ``DualRotorSealSpeed-v1``: ``ramp`` and ``planner``.

Both read only the observation (speeds / operating speeds and the target LP speed) and
the env's configuration (rate limits, control interval, operating ratio, envelope); the
damper-force actions (``control_forces=True``) are left at zero.

``ramp``: every commanded spool at its maximum rate straight to the operating point (the
naive operator): ``a_k = clip((t_k - w_k) / (r_k T), -1, 1)``, which lands on the target
within one step and holds it.

``planner``: model-based, from the seal-linearised growth rates of the *nominal* seal
(the split's centre, or the env's fixed seal) over the (LP speed, HP/LP ratio) grid of the
env (:meth:`~dualrotor_gym.envs.speed_env_v1.DualRotorSealSpeedV1Env.stability_grid`).
The rule:

1. the LP spool always runs at its maximum rate to its target: it crosses the LP critical
   speeds as fast as the rate limit allows (a slower LP is never cheaper: it both dwells
   at the resonances and delays the operating point);
2. the HP spool follows one of three paths (a fourth in rule 4), each crossing the HP
   criticals at the HP maximum rate or while tied to the LP's: ``ratio`` (HP = operating
   ratio x LP), ``hp_first`` (HP at its maximum rate to its target) and ``hp_late`` (HP
   held at the env's ``hp_floor`` (1.05) x LP, the lowest ratio it allows, until it must
   leave at its maximum rate to arrive with the LP);
3. at the episode start the planner predicts the cost of each of these three paths by
   running the rule kinematically (no dynamics) on the grid: ``track`` as the env scores
   it plus the growth of the self-excited level, ``w_nonsync * min(1, L0 + 2 int sigma^+
   dt / ln(1 + c^2/e0^2))`` per step (``L0 = 0``: the level's rise, in the units of the
   env's log level, if the seal's mode grew at the grid's rate), and takes the cheapest;
4. where the env lets the HP below the LP (``DualRotorSealSpeed-v2``: ``hp_floor`` <=
   :data:`~dualrotor_gym.envs.speed_env_v2.BAND_RATIO`), a fourth path, ``band``: HP
   riding ``BAND_RATIO`` (0.995) x LP until the LP is on target, then at its maximum
   rate to its own target (it arrives late). The planner takes it instead of rule 3's
   pick when its integrated positive growth rate ``int sigma^+ dt`` over the episode is
   smaller in the worst case over the corners of the env's seal ranges (the episode's
   seal is unknown; a fixed seal is its own corner): the seal may be unstable on the
   pick's path and the band is less so. It is a stability rule, not rule 3's cost:
   rule 3's level model under-predicts the band's gain (default seal: the band's mean
   growth is 3.4 vs 4.3 1/s, but its self-excited vibration stays ~50x smaller over the
   run-up, the crossings exciting it far less; docs/speed_v1.md).

On v1 (HP >= 1.05 LP) the unstable regions are avoided only where a cheaper path exists;
where the whole plane is unstable or stable (most seals: docs/speed_v1.md), the planner
runs ``ratio`` or ``hp_first``, which with the default rate limits (HP's = ratio x LP's)
are the same path (their predicted costs differ by round-off) and the ramp's.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.base import Agent
from dualrotor_gym.envs.speed_env_v1 import grid_growth
from dualrotor_gym.envs.speed_env_v2 import BAND_RATIO
from dualrotor_gym.envs.speed_rewards import track_distance

Array = NDArray[np.float64]
PATHS = ("ratio", "hp_first", "hp_late", "band")
#: the paths chosen by their predicted cost (rule 3); ``band`` by rule 4
COST_PATHS = PATHS[:3]


class _SpeedAgent(Agent):
    """Shared: the env's configuration and the observation's speed entries."""

    def __init__(self, env: Any) -> None:
        u = env.unwrapped if hasattr(env, "unwrapped") else env
        if not hasattr(u, "target_speed"):
            raise ValueError("speed agents need a DualRotorSealSpeed-v1 env")
        super().__init__(u.observation_space, u.action_space)
        self.w_op = np.asarray(u.w_op, dtype=np.float64)
        self.rate_step = np.asarray(u.rate_limits, dtype=np.float64) * u.control_dt
        self.ratio = float(u.ratio)
        self.n_speed = int(u.n_speed)
        n_s = len(u.sensor_dofs)
        self.i_speed = n_s * (2 if u.observe_velocity else 1)
        self.control_dt = float(u.control_dt)
        self.hp_floor = float(u.hp_floor)

    def speeds(self, obs: Array) -> tuple[Array, Array]:
        """Speeds ``(n, 2)`` and operating-point targets ``(n, 2)``, rad/s."""
        w = obs[:, self.i_speed:self.i_speed + 2] * self.w_op
        t_l = obs[:, -1] * self.w_op[0]
        return w, np.stack([t_l, self.ratio * t_l], axis=1)

    def _lp_rate(self, w: Array, tgt: Array) -> Array:
        return np.clip((tgt[:, 0] - w[:, 0]) / self.rate_step[0], -1.0, 1.0)

    def _pack(self, a_l: Array, a_h: Array) -> Array:
        out = np.zeros((a_l.size, self.n_act))
        out[:, 0] = a_l
        if self.n_speed == 2:
            out[:, 1] = a_h
        return out


class RampAgent(_SpeedAgent):
    """Maximum rate to the operating point (module notes)."""

    name = "ramp"

    @classmethod
    def for_env(cls, env: Any) -> RampAgent:
        return cls(env)

    def _act(self, obs: Array, state: Any, deterministic: bool) -> tuple[Array, Any]:
        w, tgt = self.speeds(obs)
        a_h = np.clip((tgt[:, 1] - w[:, 1]) / self.rate_step[1], -1.0, 1.0)
        return self._pack(self._lp_rate(w, tgt), a_h), state


class PlannerAgent(_SpeedAgent):
    """The stability- and resonance-aware schedule of the module notes.

    Parameters
    ----------
    env : DualRotorSealSpeed-v1 env
    grid : (lp (rad/s), ratio, growth (1/s)), optional
        The nominal stability grid (default: the env's grid for the nominal seal).
    """

    name = "planner"

    def __init__(self, env: Any, grid: tuple[Array, Array, Array] | None = None) -> None:
        super().__init__(env)
        u = env.unwrapped if hasattr(env, "unwrapped") else env
        self.grid = grid if grid is not None else nominal_grid(u)
        #: rule 4's grids: the corners of the env's seal ranges (where the band is allowed)
        self.corner_grids = corner_grids(u) if self.hp_floor <= BAND_RATIO else []
        self.weights = u.speed_weights
        self.level_scale = float(np.log1p((u.rub_clearance / u.reward_floor) ** 2))
        self.envelope_h = u.envelope[1]

    @classmethod
    def for_env(cls, env: Any) -> PlannerAgent:
        return cls(env)

    def initial_state(self, n_envs: int) -> Any:
        return np.full(n_envs, -1, dtype=np.int64)  # path index, chosen at the first step

    def reset_rows(self, state: Any, rows: NDArray[np.bool_]) -> Any:
        s = np.array(state, copy=True)
        s[rows] = -1
        return s

    def hp_rate(self, path: int, w: Array, tgt: Array, a_l: Array) -> Array:
        """HP rate commands (units of the limit) of path ``path`` for rows ``w``, ``tgt``."""
        wl_next = w[:, 0] + a_l * self.rate_step[0]
        if PATHS[path] == "band":
            lp_done = np.abs(tgt[:, 0] - wl_next) < 0.5 * self.rate_step[0]
            hp_des = np.where(lp_done, tgt[:, 1], BAND_RATIO * wl_next)
        elif PATHS[path] == "ratio":
            hp_des = self.ratio * wl_next
        elif PATHS[path] == "hp_first":
            hp_des = tgt[:, 1]
        else:
            steps_to_go = np.abs(tgt[:, 0] - wl_next) / self.rate_step[0]
            hp_des = np.maximum(self.hp_floor * wl_next,
                                tgt[:, 1] - self.rate_step[1] * steps_to_go)
            hp_des = np.minimum(hp_des, tgt[:, 1])
        return np.clip((hp_des - w[:, 1]) / self.rate_step[1], -1.0, 1.0)

    def kinematic_path(self, path: int, w0: Array, tgt: Array, horizon: int = 4000
                       ) -> tuple[Array, Array]:
        """Path ``path`` run kinematically (the env's rate, floor and envelope rules, no
        dynamics) from speeds ``w0`` to ``tgt`` ((2,), rad/s): per step the speeds
        ``(horizon, 2)`` (rad/s) and the tracking distance ``d``."""
        w, t = w0[None, :].astype(np.float64).copy(), tgt[None, :]
        start = w0[None, :].astype(np.float64)
        ws, d = np.empty((horizon, 2)), np.empty(horizon)
        for k in range(horizon):
            a_l = self._lp_rate(w, t)
            a_h = self.hp_rate(path, w, t, a_l)
            w[0, 0] += a_l[0] * self.rate_step[0]
            w[0, 1] = max(w[0, 1] + a_h[0] * self.rate_step[1], self.hp_floor * w[0, 0])
            w[0, 1] = min(max(w[0, 1], self.envelope_h[0]), self.envelope_h[1])
            ws[k] = w[0]
            d[k] = float(track_distance(w, t, start)[0])
        return ws, d

    @staticmethod
    def path_growth(ws: Array, grid: tuple[Array, Array, Array]) -> Array:
        """The growth rate (1/s) of ``grid`` at each row of speeds ``ws`` (rad/s)."""
        lp, ratio, growth = grid
        return np.array([grid_growth(lp, ratio, growth, float(a), float(b)) for a, b in ws])

    def predicted_cost(self, path: int, w0: Array, tgt: Array, horizon: int = 4000) -> float:
        """The kinematic cost of the module notes for one env (``w0``, ``tgt``: (2,))."""
        w_tr, _, w_ns, _ = self.weights
        cost, rise = 0.0, 0.0
        ws, dist = self.kinematic_path(path, w0, tgt, horizon)
        for d, g in zip(dist, self.path_growth(ws, self.grid), strict=True):
            rise += 2.0 * max(float(g), 0.0) * self.control_dt / self.level_scale
            cost += w_tr * float(d) + w_ns * min(1.0, rise)
        return cost

    def choose(self, w0: Array, tgt: Array) -> int:
        """The path of rules 3 and 4 for one env (``w0``, ``tgt``: (2,), rad/s)."""
        k = int(np.argmin([self.predicted_cost(i, w0, tgt) for i in range(len(COST_PATHS))]))
        if self.hp_floor > BAND_RATIO:  # the env does not allow the band (v1)
            return k
        band = PATHS.index("band")
        paths = [self.kinematic_path(i, w0, tgt)[0] for i in (k, band)]
        unstable = [max(float(np.sum(np.maximum(self.path_growth(ws, g), 0.0)))
                        for g in self.corner_grids) for ws in paths]
        return band if unstable[1] < unstable[0] else k

    def _act(self, obs: Array, state: Any, deterministic: bool) -> tuple[Array, Any]:
        w, tgt = self.speeds(obs)
        state = np.array(state, copy=True)
        for i in np.flatnonzero(state < 0):
            state[i] = self.choose(w[i], tgt[i])
        a_l = self._lp_rate(w, tgt)
        a_h = np.empty_like(a_l)
        for k in range(len(PATHS)):
            rows = state == k
            if rows.any():
                a_h[rows] = self.hp_rate(k, w[rows], tgt[rows], a_l[rows])
        return self._pack(a_l, a_h), state


def seal_grid(u: Any, k_s: float, mu: float, N0: float) -> tuple[Array, Array, Array]:
    """The env's stability grid (``grid_lp`` rad/s, ``grid_ratio``, growth 1/s) for the
    seal ``k_s`` (N/m), ``mu``, ``N0`` (N) with the env's contact radius."""
    from dualrotor_gym.dynamics.seal import SealParams

    p = u.plant
    saved = getattr(p, "params", None)
    try:
        p.params = SealParams(k_s=k_s, N0=N0, mu=mu, r_s=u.seal_radius,
                              n_uniform=u.seal_n_uniform)
        g = u.stability_grid()
    finally:
        if saved is not None:
            p.params = saved
    return np.asarray(u.grid_lp), np.asarray(u.grid_ratio), g


def _ends(v: Any) -> tuple[float, ...]:
    return (float(v[0]), float(v[1])) if isinstance(v, tuple) else (float(v),)


def _centre(v: Any, log: bool = False) -> float:
    if isinstance(v, tuple):
        return float(np.sqrt(v[0] * v[1]) if log else 0.5 * (v[0] + v[1]))
    return float(v)


def nominal_grid(u: Any) -> tuple[Array, Array, Array]:
    """The env's stability grid for the nominal seal: the centre of its k_s (geometric)
    and mu ranges at the env's N0 (an episode's true seal is never read)."""
    r = u.ranges
    return seal_grid(u, _centre(r["k_s"], True), _centre(r["mu"]), _centre(r["N0"]))


def corner_grids(u: Any) -> list[tuple[Array, Array, Array]]:
    """The env's stability grids at the corners of its k_s x mu ranges (N0 its centre;
    a fixed value is its own corner): rule 4's worst case over the seals it may meet."""
    k, m = _ends(u.ranges["k_s"]), _ends(u.ranges["mu"])
    return [seal_grid(u, ki, mi, _centre(u.ranges["N0"])) for ki in k for mi in m]


__all__ = ["PATHS", "PlannerAgent", "RampAgent", "nominal_grid"]


