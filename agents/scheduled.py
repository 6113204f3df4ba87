"""Gain-scheduled dampers for ``DualRotorSealSpeed-v1`` with ``control_forces=True``.

Every agent here runs the speeds on the ``ramp`` schedule (:class:`agents.speed.RampAgent`:
maximum rate to the operating point) and designs its damper forces at ``n_points`` LP
speeds on the operating ratio, from the start to the largest target speed
(:func:`design_grid`), each design on a constant-speed view of the env at that point's
speeds (:func:`design_view`) with the nominal seal (the middle of the env's ranges; never
an episode's true seal):

==============  ============================================================================
lqg_sched       :class:`ScheduledLQGAgent`: LQG (:class:`agents.lqg.LQGAgent`), switched
velocity_sched  :class:`ScheduledVelocityAgent`: collocated damper, damping interpolated
lqr_sched       :class:`ScheduledLQRAgent`: full-state LQR (privileged), gain interpolated
==============  ============================================================================

``lqg_sched``: at each step the design whose LP speed is nearest the observed one supplies
the rotor model, the LQR gain and the Kalman gain (switched, not interpolated: the
Kalman start-up gains are a sequence per design); the estimate ``z = [x, d]`` carries over
a switch (every design has the same state coordinates: the env's reduced model and the
same harmonic layout). The harmonic (unbalance) states are rotated with the *observed*
spin speeds each step, not the design's, so the internal model of the 1x LP and 1x HP
response follows the run-up between the grid points. Design: each grid point's LQG is
:meth:`agents.lqg.LQGAgent.for_env` on its view.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from agents.base import Agent
from agents.lqg import LQGAgent
from agents.speed import RampAgent

Array = NDArray[np.float64]


def design_view(u: Any, lp: float, hp: float) -> Any:
    """A constant-speed ``DualRotorSeal-v0`` view of the speed env ``u`` at speeds ``lp``,
    ``hp`` (rad/s) for the linear designs: the same model, sensors, actuators, seal ranges
    and control interval, its operating speeds replaced, its action space the forces."""
    from gymnasium import spaces

    from dualrotor_gym.envs.seal_env import DualRotorSealEnv

    view = object.__new__(DualRotorSealEnv)
    view.__dict__.update(copy.copy(u.__dict__))
    view.w_op = (float(lp), float(hp))
    view.action_space = spaces.Box(-1.0, 1.0, (u._n_force,), dtype=np.float32)
    return view


def design_grid(u: Any, n_points: int) -> Array:
    """``n_points`` LP design speeds (rad/s), evenly spaced from the start speed to the
    largest target speed of the speed env ``u``."""
    if isinstance(n_points, bool) or int(n_points) != n_points or n_points < 2:
        raise ValueError(f"n_points must be an integer >= 2, got {n_points!r}")
    lo = float(u.start_speed[0]) if u.start_speed[0] > 0 else float(
        np.pi / 30 * u._start_rpm)
    hi = float(np.pi / 30 * np.max(u.target_range))
    return np.linspace(lo, hi, int(n_points))


def scheduled(grid: Array, values: Array, w: ArrayLike) -> Array:
    """``values`` (one row per design speed of ``grid``, rad/s, increasing) at speed(s)
    ``w``: linear between the two neighbouring design speeds, held beyond the grid's ends.
    The one interpolation rule of every scheduled agent (scalar or matrix rows; a scalar
    ``w`` gives one row, an array of speeds one row per speed)."""
    w = np.asarray(w, dtype=np.float64)
    i = np.clip(np.searchsorted(grid, w) - 1, 0, grid.size - 2)
    f = np.clip((w - grid[i]) / (grid[i + 1] - grid[i]), 0.0, 1.0)
    f = f.reshape(f.shape + (1,) * (np.ndim(values) - 1))
    return np.asarray((1.0 - f) * values[i] + f * values[i + 1])


class _ScheduledDampers(Agent):
    """Shared: the ramp's speed actions, the design speeds ``grid`` (rad/s, LP; HP on the
    operating ratio), a constant-speed view of the env at each, and the action
    ``[speed rates, damper forces]`` (subclasses give the forces: :meth:`_forces`)."""

    def __init__(self, env: Any, n_points: int) -> None:
        u = env.unwrapped if hasattr(env, "unwrapped") else env
        if not getattr(u, "control_forces", False) or not hasattr(u, "target_speed"):
            raise ValueError(f"{self.name} needs a DualRotorSealSpeed-v1 env with "
                             "control_forces=True")
        super().__init__(u.observation_space, u.action_space)
        self.ramp = RampAgent(u)
        self.grid = design_grid(u, n_points)
        self.views = [design_view(u, w, u.ratio * w) for w in self.grid]
        self.n_speed = int(u.n_speed)
        self.dt = float(u.control_dt)

    @classmethod
    def for_env(cls, env: Any, **kwargs: Any) -> Any:
        return cls(env, **kwargs)

    def _forces(self, obs: Array, w: Array, state: Any) -> tuple[Array, Any]:
        """Damper actions ``(n, n_force)`` at observed speeds ``w`` ``(n, 2)`` (rad/s)."""
        raise NotImplementedError

    def _act(self, obs: Array, state: Any, deterministic: bool) -> tuple[Array, Any]:
        speed_act, _ = self.ramp._act(obs, None, deterministic)
        w, _ = self.ramp.speeds(obs)
        forces, state = self._forces(obs, w, state)
        return np.concatenate([speed_act[:, :self.n_speed], forces], axis=1), state


class ScheduledLQGAgent(_ScheduledDampers):
    """Ramp schedule + switched LQG dampers (module notes).

    Parameters
    ----------
    env : DualRotorSealSpeed-v1 env with ``control_forces=True``
    n_points : int
        Design speeds (>= 2), default 6.
    **lqg_kwargs
        Passed to :meth:`agents.lqg.LQGAgent.for_env` at every grid point.
    """

    name = "lqg_sched"

    def __init__(self, env: Any, n_points: int = 6, **lqg_kwargs: Any) -> None:
        super().__init__(env, n_points)
        self.designs = [LQGAgent.for_env(v, **lqg_kwargs) for v in self.views]
        d0 = self.designs[0]
        self.n_x, self.n_s = d0.n_x, d0.n_s
        self.y_scale = d0.y_scale
        self.n_f = d0.n_act

    def initial_state(self, n_envs: int) -> tuple[Array, Array, NDArray[np.intp]]:
        d = self.designs[0]
        return (np.zeros((n_envs, d.A.shape[0])), np.zeros((n_envs, self.n_f)),
                np.zeros(n_envs, dtype=np.intp))

    def reset_rows(self, state: Any, rows: NDArray[np.bool_]) -> Any:
        z, a, k = state[0].copy(), state[1].copy(), state[2].copy()
        z[rows], a[rows], k[rows] = 0.0, 0.0, 0
        return z, a, k

    def _rotate(self, d: Array, w: Array) -> Array:
        """Harmonic phasors ``d`` (n, 2 n_freq n_s) rotated by ``w dt`` (``w`` (n, 2))."""
        out = d.copy().reshape(d.shape[0], self.n_s, 2, 2)  # (env, channel, freq, (c, s))
        ang = w[:, None, :] * self.dt
        c, s = np.cos(ang), np.sin(ang)
        dc, ds = out[..., 0].copy(), out[..., 1].copy()
        out[..., 0] = c * dc - s * ds
        out[..., 1] = s * dc + c * ds
        return out.reshape(d.shape)

    def _forces(self, obs: Array, w: Array, state: Any) -> tuple[Array, Any]:
        z, a_prev, k = state
        idx = np.abs(w[:, :1] - self.grid[None, :]).argmin(axis=1)
        nx = self.n_x
        y = obs[:, :self.n_s] * self.y_scale
        z_new = np.empty_like(z)
        a = np.empty((obs.shape[0], self.n_f))
        for g in np.unique(idx):
            r = idx == g
            dg = self.designs[g]
            prior = np.empty((int(r.sum()), z.shape[1]))
            prior[:, :nx] = z[r, :nx] @ dg.A[:nx, :nx].T + a_prev[r] @ dg.B[:nx].T
            prior[:, nx:] = self._rotate(z[r, nx:], w[r])
            innov = y[r] - prior @ dg.C.T
            i = np.minimum(k[r], dg._Lk.shape[0] - 1)
            z_new[r] = prior + np.einsum("np,npz->nz", innov, dg._Lk[i])
            a[r] = np.clip(-(z_new[r] @ dg.K.T), -1.0, 1.0)
        return a, (z_new, a, k + 1)


class ScheduledVelocityAgent(_ScheduledDampers):
    """Ramp schedule + collocated velocity feedback whose damping follows the speed.

    At each design speed the damping ``c`` (N s/m) is :func:`agents.velocity.margin_gain`
    of that speed's design model (the least closed-loop growth rate that keeps the gain
    margin: the rule of :data:`agents.velocity.DEFAULT_GAIN`, without its saturation cap:
    the actions are clipped at the force limit instead); between them ``c`` is linear in
    the observed LP speed (held beyond the grid's ends). The feedback itself is
    :class:`agents.velocity.VelocityFeedbackAgent` (observed or differentiated velocities).

    Parameters
    ----------
    env : DualRotorSealSpeed-v1 env with ``control_forces=True``
    n_points : int
        Design speeds (>= 2), default 6.
    gain_margin : float
        Factor (>= 1) on the gain the loop must tolerate at each design speed (default 2).
    n_modes : int, optional
        Normal modes of the design models (default: the env's model).
    """

    name = "velocity_sched"

    def __init__(self, env: Any, n_points: int = 6, gain_margin: float = 2.0,
                 n_modes: int | None = None) -> None:
        from agents._design import design_model
        from agents.velocity import VelocityFeedbackAgent, collocation, margin_gain

        if not (np.isfinite(gain_margin) and gain_margin >= 1):
            raise ValueError(f"gain_margin must be finite and >= 1, got {gain_margin!r}")
        super().__init__(env, n_points)
        ch = collocation(self.views[0])
        self.gains = np.array([margin_gain(design_model(v, n_modes), ch, self.dt,
                                           gain_margin=gain_margin)[0] for v in self.views])
        self.damper = VelocityFeedbackAgent.for_env(self.views[0], gain=1.0)

    def initial_state(self, n_envs: int) -> Any:
        return self.damper.initial_state(n_envs)

    def reset_rows(self, state: Any, rows: NDArray[np.bool_]) -> Any:
        return self.damper.reset_rows(state, rows)

    def gain(self, w_lp: Array) -> Array:
        """Damping (N s/m) at LP speeds ``w_lp`` (rad/s): linear between the design speeds."""
        return scheduled(self.grid, self.gains, w_lp)

    def _forces(self, obs: Array, w: Array, state: Any) -> tuple[Array, Any]:
        unit, state = self.damper._act(obs, state, True)  # the action of c = 1 N s/m
        return self.gain(w[:, 0])[:, None] * unit, state


class ScheduledLQRAgent(_ScheduledDampers):
    """Ramp schedule + full-state LQR with the gain interpolated in the speed; PRIVILEGED.

    Like :class:`agents.lqr.FullStateLQRAgent` it reads the true plant state of the one env
    it was built for (batch size 1) and projects it onto the design coordinates (the same
    at every design speed: the same structural model); the gain is the LQR
    (:func:`agents.lqr.lqr_weights`, :func:`agents._design.dlqr`) of each design speed's
    model, linear in the observed LP speed between them (held beyond the grid's ends).
    The raw state is fed back (``FullStateLQRAgent``'s ``subtract_unbalance=False``): during
    a run-up the unbalance response is not the harmonic steady state that agent removes.

    Parameters
    ----------
    env : DualRotorSealSpeed-v1 env with ``control_forces=True``
    n_points : int
        Design speeds (>= 2), default 6.
    n_modes : int, optional
        Normal modes of the design models (default: the env's model).
    y_ref, e_ref, r_weight : float
        LQR weights (:func:`agents.lqr.lqr_weights`).
    """

    name = "lqr_sched"

    def __init__(self, env: Any, n_points: int = 6, n_modes: int | None = None,
                 **weights: float) -> None:
        from agents._design import design_model, dlqr
        from agents.lqr import lqr_weights

        super().__init__(env, n_points)
        u = env.unwrapped if hasattr(env, "unwrapped") else env
        self.plant = u.plant
        self.designs = [design_model(v, n_modes) for v in self.views]
        self.K = np.array([dlqr(d.A, d.B, *lqr_weights(d, **weights))[0]
                           for d in self.designs])

    def gain(self, w_lp: float) -> Array:
        """LQR gain ``(n_force, n_x)`` at LP speed ``w_lp`` (rad/s): linear between the
        design speeds."""
        return scheduled(self.grid, self.K, w_lp)

    def _forces(self, obs: Array, w: Array, state: Any) -> tuple[Array, Any]:
        if obs.shape[0] != 1:
            raise ValueError("ScheduledLQRAgent reads the true state of the one env it was "
                             f"built for: batch size must be 1, got {obs.shape[0]}")
        p = self.plant
        q, v = p.physical_state()
        x = self.designs[0].project(q, v, p.f_act)
        return -(self.gain(float(w[0, 0])) @ x)[None, :], state


__all__ = ["ScheduledLQGAgent", "ScheduledLQRAgent", "ScheduledVelocityAgent", "design_grid",
           "design_view"]
