"""Collocated velocity feedback: a passive damper at every actuated support.

``F = -c v`` at each actuated support that is also sensed, per direction (x, y), with
``c`` the damping coefficient (N s/m) and ``v`` the support velocity (m/s) from the
observation: its velocity entries when the env has ``observe_velocity`` (unscaled by the
env's ``velocity_scale``; displacements by its ``displacement_scale``), else the backward
difference of the displacement observations, ``(y_k - y_k-1) / control_dt`` (the state is
the previous displacement observation; the first step of an episode has zero velocity).
The action is ``F / force_limit``, clipped to [-1, 1] (saturation at ``force_limit`` N).

The default gain :data:`DEFAULT_GAIN` comes from :func:`tune_gain` (run
``python -m agents.velocity``): a sweep of ``c`` on the default unstable seal (k_s 5e7 N/m,
mu 0.3, N0 50 N) by the growth rate of the discrete closed loop of the nominal design model
with the differentiator (:func:`closed_loop`), keeping a gain margin of 2 against the
sampling-delay instability of a ~670 Hz mode and capped so that the unbalance response
alone does not saturate the actuators. Collocated velocity feedback at 2# and 3# barely
reaches the seal's ~59 Hz fan mode: the best it does on the default unstable seal is to
slow its growth (+4.02 -> +3.43 1/s), not to stabilise it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents._design import DesignModel, design_model, growth_rate, seal_env
from agents.base import Agent, Array
from dualrotor_gym.errors import ParameterError

#: tuned damping coefficient, N s/m: the output of ``python -m agents.velocity``
#: (tune_gain on k_s 5e7, mu 0.3, N0 50, 60-mode model): best with a gain margin of 2 is the
#: grid point 10**3.7 = 5012 N s/m, closed-loop growth +3.43 1/s (uncontrolled +4.02 1/s;
#: the nominal optimum 8913 N s/m, +2.98 1/s, sits 7 % below a 670 Hz instability and
#: diverges in the nonlinear env); saturation cap 3.2e5 N s/m
DEFAULT_GAIN = 5012.0


def collocation(env: Any) -> NDArray[np.intp]:
    """For each action entry, the index of the displacement observation at the same
    support and direction.

    Raises
    ------
    ValueError
        An actuated support is not sensed (velocity feedback needs collocation).
    """
    u = seal_env(env)
    missing = [b for b in u.actuators if b not in u.sensors]
    if missing:
        raise ValueError(f"velocity feedback needs a sensor at every actuated support; "
                         f"not sensed: {missing} (sensors {list(u.sensors)})")
    return np.array([2 * u.sensors.index(b) + k for b in u.actuators for k in (0, 1)],
                    dtype=np.intp)


class VelocityFeedbackAgent(Agent):
    """``F = -c v`` at the collocated supports (see the module docstring).

    Parameters
    ----------
    observation_space, action_space : gymnasium.spaces.Box
    gain : float
        Damping coefficient ``c``, N s/m (>= 0).
    force_limit : float
        N per unit action.
    control_dt : float
        Control interval, s (the differentiator's step).
    channels : ndarray of int
        Displacement observation index of each action entry (:func:`collocation`).
    n_s : int
        Number of displacement observations.
    velocity_scale : float or None
        m/s per velocity observation unit when the env observes velocities (they follow
        the displacements), None to differentiate the displacements.
    """

    name = "velocity"

    def __init__(self, observation_space: Any, action_space: Any, gain: float,
                 force_limit: float, control_dt: float, channels: NDArray[np.intp], n_s: int,
                 velocity_scale: float | None = None, displacement_scale: float = 1e-5
                 ) -> None:
        super().__init__(observation_space, action_space)
        self.displacement_scale = float(displacement_scale)  # m per observation unit
        if not (np.isfinite(gain) and gain >= 0):
            raise ParameterError(f"gain (N s/m) must be finite and >= 0, got {gain!r}")
        self.gain, self.force_limit = float(gain), float(force_limit)
        self.control_dt, self.channels, self.n_s = float(control_dt), channels, int(n_s)
        self.velocity_scale = velocity_scale

    @classmethod
    def for_env(cls, env: Any, *, gain: float = DEFAULT_GAIN) -> VelocityFeedbackAgent:
        """Velocity feedback of gain ``gain`` (N s/m; default: the tuned
        :data:`DEFAULT_GAIN`) at ``env``'s collocated supports."""
        u = seal_env(env)
        ch = collocation(u)
        scale = u.velocity_scale if u.observe_velocity else None
        return cls(u.observation_space, u.action_space, gain, u.force_limit, u.control_dt,
                   ch, 2 * len(u.sensors), scale, u.displacement_scale)

    def initial_state(self, n_envs: int) -> tuple[Array, NDArray[np.bool_]]:
        """Previous displacement observations (m) and whether they exist, per row."""
        return np.zeros((n_envs, self.n_s)), np.zeros(n_envs, dtype=bool)

    def reset_rows(self, state: Any, rows: NDArray[np.bool_]) -> Any:
        prev, valid = state[0].copy(), state[1].copy()
        prev[rows], valid[rows] = 0.0, False
        return prev, valid

    def _act(self, obs: NDArray[np.float64], state: Any, deterministic: bool
             ) -> tuple[Array, Any]:
        y = obs[:, :self.n_s] * self.displacement_scale
        if self.velocity_scale is not None:
            v = obs[:, self.n_s:2 * self.n_s] * self.velocity_scale
            new_state = state
        else:
            prev, valid = state
            v = np.where(valid[:, None], (y - prev) / self.control_dt, 0.0)
            new_state = (y, np.ones_like(valid))
        return -self.gain / self.force_limit * v[:, self.channels], new_state


def closed_loop(dm: DesignModel, gain: float, channels: NDArray[np.intp]) -> Array:
    """Discrete closed loop of the design model with the differentiating damper:
    state ``[x_k, y_k-1]``, ``a_k = -g S (C x_k - y_k-1)``, ``g = c / (force_limit dt)``
    (``S`` selects the collocated channels; saturation not modelled)."""
    A, B, C = dm.A, dm.B, dm.C
    dt = dm.ss.dt or 1.0
    g = gain / (dm.force_limit * dt)
    S = np.zeros((B.shape[1], C.shape[0]))
    S[np.arange(channels.size), channels] = 1.0
    BS = g * B @ S
    return np.block([[A - BS @ C, BS], [C, np.zeros((C.shape[0],) * 2)]])


def _keeps_margin(dm: DesignModel, channels: NDArray[np.intp], dt: float, gain: float,
                  gain_margin: float, open_loop: float) -> bool:
    """Whether the loop at ``gain_margin * gain`` grows no faster than the open loop."""
    return growth_rate(closed_loop(dm, gain_margin * gain, channels), dt) <= open_loop + 1e-9


def gain_sweep(dm: DesignModel, channels: NDArray[np.intp], dt: float, gains: Array,
               gain_margin: float = 2.0) -> tuple[Array, NDArray[np.bool_]]:
    """Closed-loop growth rates (1/s) of the design model ``dm`` with the damper at each
    of ``gains`` (N s/m), and whether each keeps the gain margin (:func:`tune_gain`)."""
    open_loop = growth_rate(closed_loop(dm, 0.0, channels), dt)
    rates = np.array([growth_rate(closed_loop(dm, c, channels), dt) for c in gains])
    margin_ok = np.array([_keeps_margin(dm, channels, dt, c, gain_margin, open_loop)
                          for c in gains])
    return rates, margin_ok


def margin_gain(dm: DesignModel, channels: NDArray[np.intp], dt: float,
                gains: Array | None = None, gain_margin: float = 2.0, iters: int = 10
                ) -> tuple[float, float]:
    """The least-growth gain (N s/m) that keeps the gain margin, and its growth rate (1/s).

    The pick of :func:`tune_gain` on the grid ``gains`` (default: its 81 log-spaced from
    1e2 to 1e6) without its saturation cap, refined, when the margin binds (the pick is
    the last grid gain with the margin and the rate still falls there), by ``iters``
    bisections in log c of the margin's edge between it and the next grid gain (the
    margin is taken to hold below its edge and fail above it, as on the sweep). The
    design rule of the gain-scheduled damper
    (:class:`agents.scheduled.ScheduledVelocityAgent`) at each of its speeds.
    """
    gains = np.logspace(2, 6, 81) if gains is None else np.asarray(gains, dtype=float)
    rates, ok = gain_sweep(dm, channels, dt, gains, gain_margin)
    if not ok.any():
        return 0.0, growth_rate(closed_loop(dm, 0.0, channels), dt)
    i = int(np.flatnonzero(ok)[np.argmin(rates[ok])])
    best, rate = float(gains[i]), float(rates[i])
    if i + 1 < gains.size and not ok[i + 1] and (i == 0 or rates[i] < rates[i - 1]):
        open_loop = growth_rate(closed_loop(dm, 0.0, channels), dt)
        lo, hi = float(np.log(gains[i])), float(np.log(gains[i + 1]))
        for _ in range(int(iters)):
            mid = 0.5 * (lo + hi)
            if _keeps_margin(dm, channels, dt, float(np.exp(mid)), gain_margin, open_loop):
                lo = mid
            else:
                hi = mid
        r_lo = growth_rate(closed_loop(dm, float(np.exp(lo)), channels), dt)
        if r_lo <= rate:
            best, rate = float(np.exp(lo)), r_lo
    return best, rate


def tune_gain(env: Any | None = None, gains: Array | None = None, gain_margin: float = 2.0
              ) -> tuple[float, Array, Array, float]:
    """Sweep the damping ``c`` (N s/m) by the closed-loop growth rate (1/s).

    The sampled damper (backward difference + zero-order hold: about one step of delay)
    destabilises a ~670 Hz mode near c = 1e4 N s/m, a cliff so steep that the nominally
    best gain (8.9e3, +2.98 1/s) loses stability in the nonlinear env (Newmark's frequency
    error there is ~1.5 %). So the pick keeps a gain margin: the closed loop at
    ``gain_margin * c`` must not grow faster than the uncontrolled one.

    Parameters
    ----------
    env : gymnasium.Env, optional
        Default: ``DualRotorSeal-v0`` at k_s 5e7 N/m, mu 0.3, N0 50 N.
    gains : ndarray, optional
        Gains to try, N s/m (default 81 log-spaced from 1e2 to 1e6, 20 per decade).
    gain_margin : float
        Factor (>= 1) on the gain the closed loop must tolerate (default 2: 6 dB).

    Returns
    -------
    best : float
        The gain of the least growth rate among those that keep the margin and whose force
        on the uncontrolled unbalance response stays below ``force_limit``.
    gains, rates : ndarray
        The sweep: gains (N s/m) and growth rates (1/s).
    c_max : float
        That saturation cap, N s/m: ``force_limit`` over the largest differentiated sensed
        velocity of one uncontrolled episode's first 0.1 s (m/s).
    """
    import gymnasium as gym

    import dualrotor_gym  # noqa: F401  (registers the ids)

    if env is None:
        env = gym.make("DualRotorSeal-v0", k_s=5e7, mu=0.3, N0=50.0)
    if not (np.isfinite(gain_margin) and gain_margin >= 1):
        raise ParameterError(f"gain_margin must be finite and >= 1, got {gain_margin!r}")
    u = seal_env(env)
    gains = np.logspace(2, 6, 81) if gains is None else np.asarray(gains, dtype=float)
    ch = collocation(u)
    rates, margin_ok = gain_sweep(design_model(u), ch, u.control_dt, gains, gain_margin)
    dt = u.control_dt
    obs, _ = u.reset(seed=0)
    ys = [obs[:2 * len(u.sensors)] * u.displacement_scale]
    for _ in range(round(0.1 / dt)):
        obs = u.step(np.zeros(u.action_space.shape, dtype=np.float32))[0]
        ys.append(obs[:2 * len(u.sensors)] * u.displacement_scale)
    v_max = float(np.max(np.abs(np.diff(np.array(ys)[:, ch], axis=0)))) / dt
    c_max = u.force_limit / v_max
    ok = (gains <= c_max) & margin_ok
    best = float(gains[ok][np.argmin(rates[ok])]) if ok.any() else 0.0
    return best, gains, rates, c_max


def _main(argv: list[str] | None = None) -> int:
    """``python -m agents.velocity``: the gain sweep of :func:`tune_gain`, printed."""
    import argparse

    argparse.ArgumentParser(
        prog="python -m agents.velocity",
        description="Sweep the velocity-feedback gain on DualRotorSeal-v0 (k_s 5e7 N/m, "
                    "mu 0.3, N0 50 N) and print the growth rate per gain, the saturation "
                    "cap and the best gain with a gain margin of 2.").parse_args(argv)
    best, gs, rs, cap = tune_gain()
    for c, r in zip(gs, rs, strict=True):
        flag = "" if c <= cap else "  (saturates)"
        print(f"c = {c:10.4g} N s/m   growth rate {r:+9.4f} 1/s{flag}")
    print(f"saturation cap {cap:.4g} N s/m; best with gain margin 2: {best:.4g} N s/m")
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
