"""Native batched ``DualRotorSealSpeed-v1``: ``N`` run-ups stepped by one numba call a step.

``gymnasium.make_vec("DualRotorSealSpeed-v1", num_envs=N,
vectorization_mode="vector_entry_point", **kwargs)`` builds
:class:`DualRotorSealSpeedVectorEnv`: the :class:`~gymnasium.vector.SyncVectorEnv` of
``N`` single envs (same seeds and random streams, ``NEXT_STEP`` autoreset, truncation
after ``max_episode_steps``), with the model built once and a step one call of
:func:`dualrotor_gym.envs._kernels.speed_vector.speed_step_batch` (``parallel=True``: its
``prange`` twin) over the per-rotor states. Each rotor runs the single env's kernels on its
rows (``parallel=None``: serial or parallel per step by measured time,
:class:`~dualrotor_gym.envs._threads.KernelChoice`, as the seal vector env), and the
rate/envelope rules, observation and reward are the single env's formulas
applied to the batch elementwise, so the results equal the single env's bit for bit
(tested against ``SyncVectorEnv``; infos: the entries of
:data:`COMPARED_INFO`, the reward terms and the seal). Resets run the single env's own
``reset`` on a template env with the env's generator (as
:class:`~dualrotor_gym.envs.vector_env.DualRotorSealVectorEnv`, whose reset and info
machinery this class reuses); a step whose commanded rate differs from the previous one
first restarts that env's acceleration inside the same kernel call (the single env's
:func:`~dualrotor_gym.envs._kernels.speed_restart.restart_acceleration` on its rows).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from dualrotor_gym.envs._info import checked_actions
from dualrotor_gym.envs._kernels import speed_grid as _sg
from dualrotor_gym.envs._kernels import speed_vector as _svk
from dualrotor_gym.envs._kernels import step as _ek
from dualrotor_gym.envs._threads import KernelChoice
from dualrotor_gym.envs.speed_env import SpeedPlant
from dualrotor_gym.envs.speed_env_v1 import DualRotorSealSpeedV1Env
from dualrotor_gym.envs.speed_env_v2 import DualRotorSealSpeedV2Env
from dualrotor_gym.envs.speed_env_v3 import DualRotorSealSpeedV3Env
from dualrotor_gym.envs.speed_rewards import speed_reward_terms, track_distance
from dualrotor_gym.envs.vector_env import DualRotorSealVectorEnv
from dualrotor_gym.errors import ParameterError

_batch = cast(Callable[..., None], _svk.speed_step_batch)
_batch_parallel = cast(Callable[..., None], _svk.speed_step_batch_parallel)
_grid_batch = cast(Callable[..., None], _sg.grid_growth_batch)
_SPEED_STATE = ("speed", "rate", "rate_prev")
#: per-step info entries equal to the single env's (besides reward_terms and seal)
COMPARED_INFO = ("t", "status", "clipped", "envelope_clipped", "lp_speed_rpm",
                 "hp_speed_rpm", "speed_rate", "support_displacement_m",
                 "nonsync_residual_m", "actuator_force_n", "track_distance",
                 "growth_rate_now", "target_rpm", "hp_target_rpm")


class DualRotorSealSpeedVectorEnv(DualRotorSealVectorEnv):
    """``num_envs`` copies of ``DualRotorSealSpeed-v1`` in batch arrays.

    Parameters, autoreset, seeding and info layout as
    :class:`~dualrotor_gym.envs.vector_env.DualRotorSealVectorEnv` (``num_envs``,
    ``max_episode_steps``, ``parallel``, ``threading_layer``); ``**kwargs`` are
    :class:`~dualrotor_gym.envs.speed_env_v1.DualRotorSealSpeedV1Env`'s (``render_mode``
    must be None).
    """

    env_class = DualRotorSealSpeedV1Env

    def __init__(self, num_envs: int = 1, *, max_episode_steps: int = 4000,
                 **kwargs: Any) -> None:
        if kwargs.get("observe_action"):
            raise ParameterError("the speed vector env does not support observe_action=True "
                                 "(use the single env)")
        super().__init__(num_envs, max_episode_steps=max_episode_steps, **kwargs)
        n = self.num_envs
        t = cast(DualRotorSealSpeedV1Env, self.template)
        self._speed = {k: np.zeros((n, 2)) for k in _SPEED_STATE}
        self._start = np.zeros((n, 2))
        self._target = np.zeros((n, 2))
        self._grid = np.zeros((n, *t.grid_growth.shape))
        self._target_rpm = np.zeros(n)

    # ------------------------------------------------------------------ resets
    def _reset_extra(self, i: int) -> None:
        t = cast(DualRotorSealSpeedV1Env, self.template)
        p = cast(SpeedPlant, t.plant)
        for k in _SPEED_STATE:
            self._speed[k][i] = getattr(p, k)
        self._start[i], self._target[i] = t.start_speed, t.target_speed
        self._grid[i] = t.grid_growth
        self._target_rpm[i] = t.episode["target_rpm"]

    # ------------------------------------------------------------------ stepping
    def _rates(self, a_speed: NDArray[np.float64], active: NDArray[np.bool_]
               ) -> NDArray[np.int64]:
        """The applied rates (the single env's rule, elementwise) into the rate state;
        the number of envelope-limited rotors per env."""
        t = cast(DualRotorSealSpeedV1Env, self.template)
        T = t.control_dt
        w = self._speed["speed"]
        (lo_l, hi_l), (lo_h, hi_h) = t.envelope
        rl, rh = t.rate_limits
        end_l = w[:, 0] + a_speed[:, 0] * rl * T
        end_lc = np.minimum(np.maximum(end_l, lo_l), hi_l)
        env_clip = (end_lc != end_l).astype(np.int64)
        rate_l = np.where(end_lc == end_l, a_speed[:, 0] * rl, (end_lc - w[:, 0]) / T)
        if t.independent_hp:
            end_h = w[:, 1] + a_speed[:, 1] * rh * T
            end_hc = np.minimum(np.maximum(np.maximum(end_h, lo_h), t.hp_floor * end_lc), hi_h)
            env_clip += end_hc != end_h
            rate_h = np.where(end_hc == end_h, a_speed[:, 1] * rh, (end_hc - w[:, 1]) / T)
        else:
            rate_h = t.ratio * rate_l
        rate = self._speed["rate"]
        rate[active, 0], rate[active, 1] = rate_l[active], rate_h[active]
        return env_clip

    def step(self, actions: Any) -> tuple[NDArray[np.float32], NDArray[np.float64],
                                          NDArray[np.bool_], NDArray[np.bool_],
                                          dict[str, Any]]:
        """One control step of every env (NEXT_STEP autoreset), the single env's rules."""
        if not self._ready:
            raise RuntimeError("call reset() before step()")
        t = cast(DualRotorSealSpeedV1Env, self.template)
        a = checked_actions(actions, cast(tuple[int, ...], self.action_space.shape))
        clipped = np.count_nonzero(np.abs(a) > 1.0, axis=1)
        a = np.clip(a, -1.0, 1.0)
        ns = t.n_speed
        force = a[:, ns:] if t.control_forces else np.zeros((self.num_envs, t._n_force))
        resetting = self._autoreset.copy()
        active = ~resetting
        env_clip = self._rates(a[:, :ns], active)
        sp = self._speed
        restart = active & np.any(sp["rate"] != sp["rate_prev"], axis=1)
        sp["rate_prev"][active] = sp["rate"][active]
        st = self._state
        st["u_cmd"][active] = force[active] * t.force_limit
        self._kernel(active, restart)
        self._t[active] += t.control_dt
        self._steps[active] += 1
        ok = active & (self._codes == _ek.OK)
        bad = active & ~ok
        rub = ok & (self._stats[:, 2] > t.rub_clearance)
        terminated = rub | bad
        dist = track_distance(sp["speed"], self._target, self._start)
        terms = speed_reward_terms(
            ok, self._stats[:, 0], self._stats[:, 1], force, dist, terminated,
            np.maximum(t.horizon - self._steps, 0).astype(float), t.speed_weights,
            t.reward_floor, t.rub_clearance)
        self._observe(ok, force)
        rewards = np.where(active, self._sum(terms), 0.0)
        truncated = active & (self._steps >= self.max_episode_steps)
        infos = self._infos(active, clipped, env_clip, ok, rub, bad, terms, dist)
        for i in np.flatnonzero(resetting):
            infos = self._add_info(infos, self._reset_one(int(i), None, None), int(i))
        self._autoreset = terminated | truncated
        return self._obs.copy(), rewards, terminated, truncated, infos

    @staticmethod
    def _sum(terms: dict[str, NDArray[np.float64]]) -> NDArray[np.float64]:
        """The terms added left to right (as :func:`dualrotor_gym.envs._info.sum_terms`)."""
        vals = iter(terms.values())
        total = next(vals).copy()
        for v in vals:
            total += v
        return total

    def _kernel(self, active: NDArray[np.bool_], restart: NDArray[np.bool_]) -> None:
        p = cast(SpeedPlant, self.template.plant)
        st, sp = self._state, self._speed
        assert self._seal is not None
        if self._choice is None:  # one unit of work per rotor
            self._choice = KernelChoice.for_batch(self.parallel, self.num_envs)
        self._choice.run(
            (_batch, _batch_parallel), active, restart, self._codes, *p.mats,
            p.unb_rows_x, p.unb_rows_y, p.act_rows, p.TsT, p.Ts, *p.M_lu, p.dt, sp["speed"],
            sp["rate"], st["q"], st["v"], st["a"], st["theta"], st["g"], p.n_sub, p.per_step,
            self._unb_mag, p.unb_phase, p.unb_rotor, st["f_act"], st["u_cmd"], p.lag,
            *self._seal, p.newton_tol, p.max_newton, p.sens_rows, p.divergence_limit,
            st["y"], st["yd"], st["ys"], st["z"], p.mu_track, st["resid"], self._stats,
            self._kinfo)

    def _observe(self, ok: NDArray[np.bool_], a: NDArray[np.float64]) -> None:
        """v0's observation of the envs that stepped fine, the speeds and target last."""
        t = cast(DualRotorSealSpeedV1Env, self.template)
        super()._observe(ok, a)  # displacements (velocities, noise) as the single env
        n_s = self._state["y"].shape[1]
        k = n_s * (2 if t.observe_velocity else 1)
        o = self._obs
        o[ok, k:k + 2] = self._speed["speed"][ok] / np.asarray(t.w_op)
        if t.observe_action:
            o[ok, k + 2:-1] = a[ok]
        o[ok, -1] = np.minimum(self._target[ok, 0] / t.w_op[0], 2.0)

    def _infos(self, active: NDArray[np.bool_], clipped: NDArray[np.int64],
               env_clip: NDArray[np.int64], ok: NDArray[np.bool_], rub: NDArray[np.bool_],
               bad: NDArray[np.bool_], terms: dict[str, NDArray[np.float64]],
               dist: NDArray[np.float64]) -> dict[str, Any]:
        sp = self._speed
        status, contact, message = self._status(rub, bad)
        zero = np.zeros(self.num_envs)
        info = self._step_info(active, clipped, status, rub, bad, message, contact,
                               zero, zero, zero)
        m = active.copy()
        t = cast(DualRotorSealSpeedV1Env, self.template)
        growth = np.empty(self.num_envs)
        _grid_batch(t.grid_lp, t.grid_ratio, self._grid, sp["speed"], growth)
        extra = {"envelope_clipped": np.where(active, env_clip, 0),
                 "lp_speed_rpm": sp["speed"][:, 0] * 30.0 / np.pi,
                 "hp_speed_rpm": sp["speed"][:, 1] * 30.0 / np.pi,
                 "speed_rate": sp["rate"].copy(),
                 "target_rpm": self._target_rpm.copy(),
                 "hp_target_rpm": self._target[:, 1] * 30.0 / np.pi,
                 "track_distance": dist,
                 "growth_rate_now": growth}
        for k, v in extra.items():
            info[k], info[f"_{k}"] = v, m.copy()
        if active.any():
            info["reward_terms"] = {**{k: np.where(active, v, 0.0) for k, v in terms.items()},
                                    **{f"_{k}": m.copy() for k in terms}}
        return info


class DualRotorSealSpeedV2VectorEnv(DualRotorSealSpeedVectorEnv):
    """``num_envs`` copies of ``DualRotorSealSpeed-v2`` (the same machinery: the template's
    ``hp_floor`` and seal quadrature are v2's)."""

    env_class = DualRotorSealSpeedV2Env


class DualRotorSealSpeedV3VectorEnv(DualRotorSealSpeedVectorEnv):
    """``num_envs`` copies of ``DualRotorSealSpeed-v3`` (the template's ``speed_matrices``,
    ``"step"``, reaches the kernel through its plant)."""

    env_class = DualRotorSealSpeedV3Env


__all__ = ["COMPARED_INFO", "DualRotorSealSpeedV2VectorEnv", "DualRotorSealSpeedV3VectorEnv",
           "DualRotorSealSpeedVectorEnv"]
