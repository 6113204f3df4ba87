"""Native batched ``DualRotorSeal-v1``: the v0 vector env's kernel with v1's observation and
reward (``gymnasium.make_vec("DualRotorSeal-v1", num_envs=N,
vectorization_mode="vector_entry_point", **kwargs)``).

The physics step is :class:`~dualrotor_gym.envs.vector_env.DualRotorSealVectorEnv`'s (one
numba call per step); the measured-signal tracker (:mod:`dualrotor_gym.envs.tracking`)
and the reward (:mod:`dualrotor_gym.envs.rewards`) are the single env's functions applied
to the batch, the noise drawn per env from its own generator in the single env's order,
so the vector env equals the ``SyncVectorEnv`` of single ``DualRotorSeal-v1`` envs to the
v0 vector kernel's round-off (tested).
"""

from __future__ import annotations

from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from dualrotor_gym.envs.rewards import v1_reward_terms
from dualrotor_gym.envs.seal_env_v1 import DualRotorSealV1Env
from dualrotor_gym.envs.tracking import track_residual
from dualrotor_gym.envs.vector_env import DualRotorSealVectorEnv


class DualRotorSealV1VectorEnv(DualRotorSealVectorEnv):
    """``num_envs`` copies of ``DualRotorSeal-v1`` stepped by one kernel call a step.

    Arguments, spaces, autoreset and infos as
    :class:`~dualrotor_gym.envs.vector_env.DualRotorSealVectorEnv`; ``**kwargs`` are
    :class:`~dualrotor_gym.envs.seal_env_v1.DualRotorSealV1Env`'s.
    """

    env_class = DualRotorSealV1Env

    def __init__(self, num_envs: int = 1, **kwargs: Any) -> None:
        super().__init__(num_envs, **kwargs)
        t = cast(DualRotorSealV1Env, self.template)
        self._z_meas = np.zeros((self.num_envs, *t._z_meas.shape[1:]))
        self._resid_meas = np.zeros((self.num_envs, t._z_meas.shape[2]))

    def _reset_extra(self, i: int) -> None:
        t = cast(DualRotorSealV1Env, self.template)
        self._z_meas[i] = t._z_meas[0]

    def _reward_terms(self, ok: NDArray[np.bool_], a: NDArray[np.float64]
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                 NDArray[np.float64]]:
        t = cast(DualRotorSealV1Env, self.template)
        terms = v1_reward_terms(ok, self._stats[:, 0], self._stats[:, 1], a, t.weights,
                                t.reward_floor, t.rub_clearance)
        return terms["nonsync"], terms["total"], terms["effort"]

    def _observe(self, ok: NDArray[np.bool_], a: NDArray[np.float64]) -> None:
        t = cast(DualRotorSealV1Env, self.template)
        if t.observation == "raw":
            super()._observe(ok, a)
            return
        st = self._state
        n_s = st["y"].shape[1]
        rows = np.flatnonzero(ok)
        m = np.concatenate([st["y"][rows], st["yd"][rows]], axis=1)
        noise = t.sensor_noise
        if noise:  # per env, in the single env's order: displacements, then velocities
            wl = t.w_op[0]
            for j, i in enumerate(rows):
                rng = cast(np.random.Generator, self._rngs[i])
                m[j, :n_s] += rng.normal(0.0, noise, n_s)
                m[j, n_s:] += rng.normal(0.0, noise * wl, n_s)
        z = self._z_meas[rows]
        e = track_residual(m, st["theta"][rows], z, t._mu_meas, np.empty_like(m))
        self._z_meas[rows] = z
        b = t.obs_bound
        o = self._obs
        o[rows, :n_s] = np.clip(e[:, :n_s] / t.displacement_scale, -b, b)
        o[rows, n_s:2 * n_s] = np.clip(e[:, n_s:] / t.velocity_scale, -b, b)
        if t.observe_action:
            o[rows, 2 * n_s:] = a[rows]
