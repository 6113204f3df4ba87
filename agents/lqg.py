"""LQG: a steady-state Kalman filter on the agent's observations plus the LQR gain.

The estimator sees exactly what an RL agent sees: the sensed support displacements in the
observation (``obs[:n_s] * env.displacement_scale`` m, with the env's sensor noise). Its
model is the nominal design model (:func:`agents._design.design_model`, seal linearised
at the prior parameters) augmented with an **internal model of the unbalance**: per sensor
channel, a harmonic oscillator at each known spin frequency (``w_op`` LP and HP, rad/s)
added to the measurement, ``y = C x + d_LP + d_HP + v``. The 1x LP / 1x HP unbalance response is a
disturbance outside the linear model; without these states the filter would attribute it
to the rotor modes and the LQR would spend its force fighting the synchronous response
instead of the self-excited mode. With them the estimate ``x_hat`` is the non-synchronous
(deviation) state and ``a = -K x_hat`` leaves the unbalance alone.

Noise model (documented design choices, not the env's truth):

- measurement: white, std ``max(env.sensor_noise, noise_floor)`` m per channel; the floor
  (default 1e-8 m, the resolution class of an eddy-current probe) keeps the filter finite
  when the env is noise-free (its default);
- process: white forces, held over each step, of std ``force_std`` N (default 0.1) on the
  4 seal translation DOFs (the seal is the uncertain, nonlinear part of the model) and on
  the actuated DOFs. Smaller is a slower filter that lets less sensor noise into the
  forces: with 1e-8 m sensor noise an episode's non-synchronous RMS was 0.65x the
  uncontrolled one at 1 N, 0.29x at 0.1 N (noise-free: 0.17x both); the robustness to a
  mismatched seal (k_s 1e7..8e7, mu 0.3..0.5 against a 5e7 / 0.3 design) was the same;
- disturbance: a random walk of each harmonic's phasor, std ``harmonic_std`` m per step
  (lets the filter follow the unbalance response as the control shifts it).

Start-up: an episode starts from ``z = 0`` with the prior covariance of the env's documented
starting state (a perturbation of ``start_prior`` m in the lowest 20 modes,
:func:`agents._design.start_covariance`) and of unknown unbalance harmonics (std
``unbalance_prior`` m per phasor component) added to the steady-state one; the filter runs
the time-varying Kalman gains from there (precomputed, a few hundred steps) until they
reach the steady-state gain. Without this the first innovation (the whole unbalance
response) is split between the modes and the harmonics by the steady gain, and the
resulting kick costs as much non-synchronous vibration as the filter later removes.

Timing: the env's observation after step k is ``y(t_k)`` and the action is held over
``[t_k, t_k+1]``. This is the **current-estimator** form (no computation delay)::

    z_k|k-1 = A z_k-1|k-1 + B a_k-1          (a_k-1: the action actually sent, clipped)
    z_k|k   = z_k|k-1 + L (y_k - C z_k|k-1)
    a_k     = clip(-K x_k|k, -1, 1)

with ``z = [x, d]``. The agent's state per env row is ``(z_k|k, a_k, k)`` (``k`` selects
the start-up gain); an episode starts from ``z = 0``, ``a = 0``, ``k = 0``. Batches of
observations (vector envs) are supported. The speed env ``DualRotorSealSpeed-v0`` is not
(no gain schedule): ValueError.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from agents._design import (
    DesignModel,
    design_model,
    dlqr,
    kalman,
    kalman_transient,
    nominal,
    seal_env,
    start_covariance,
)
from agents.base import Agent, Array
from agents.lqr import E_REF, Y_REF, lqr_weights
from dualrotor_gym.analysis.linear import discretize, state_space
from dualrotor_gym.errors import ParameterError

#: default floor of the measurement-noise std, m
NOISE_FLOOR = 1e-8
#: default process force std (seal and actuator DOFs), N
FORCE_STD = 0.1
#: default random-walk std of the unbalance harmonics, m per control step
HARMONIC_STD = 1e-9
#: default prior std of each unbalance harmonic phasor component at an episode start, m
UNBALANCE_PRIOR = 1e-6


def harmonic_model(freqs: tuple[float, ...], n_ch: int, dt: float) -> tuple[Array, Array]:
    """Discrete harmonic disturbance ``d+ = Ad d``, ``y_d = Cd d``: per channel and
    frequency (rad/s) a phasor ``(c, s)`` rotated by ``w dt`` each step, ``y_d = c``."""
    blocks, rows = [], np.zeros((n_ch, 2 * len(freqs) * n_ch))
    for ch in range(n_ch):
        for j, w in enumerate(freqs):
            c, s = np.cos(w * dt), np.sin(w * dt)
            blocks.append(np.array([[c, -s], [s, c]]))
            rows[ch, 2 * (ch * len(freqs) + j)] = 1.0
    return sla.block_diag(*blocks), rows


class LQGAgent(Agent):
    """Kalman filter (with unbalance harmonics) + LQR; see the module docstring.

    Parameters
    ----------
    observation_space, action_space : gymnasium.spaces.Box
    A, B, C : ndarray
        Augmented discrete model of ``z = [x, d]`` (action in, displacement in m out).
    K : ndarray
        LQR gain on ``x`` (``(n_act, n_x)``); zero on ``d``.
    L : ndarray
        Steady-state current-estimator gain ``(n_z, n_s)``.
    n_x : int
        Number of rotor (design-model) states in ``z``.
    L_start : ndarray, optional
        Gains ``(n_k, n_z, n_s)`` of the first ``n_k`` steps of an episode (the filter
        started from its prior covariance), then ``L``.
    W, V : ndarray, optional
        The process and measurement noise covariances of the design (kept for reference:
        ``z+ = A z + B a + w``, ``w ~ N(0, W)``; ``y = C z + v``, ``v ~ N(0, V)``, m^2).
    """

    name = "lqg"

    def __init__(self, observation_space: Any, action_space: Any, A: Array, B: Array,
                 C: Array, K: Array, L: Array, n_x: int, L_start: Array | None = None,
                 W: Array | None = None, V: Array | None = None, y_scale: float = 1e-5
                 ) -> None:
        super().__init__(observation_space, action_space)
        self.y_scale = float(y_scale)  # m per displacement observation unit
        self.W, self.V = W, V
        self.A, self.B, self.C, self.L = A, B, C, L
        self.n_x, self.n_s = int(n_x), C.shape[0]
        self.K = np.hstack([K, np.zeros((K.shape[0], A.shape[0] - n_x))])
        # gains per step of an episode: the start-up ones, then the steady one (transposed
        # for row-batched products)
        gains = [] if L_start is None else list(L_start)
        self._Lk = np.array([*gains, L]).transpose(0, 2, 1)
        self._At, self._Bt, self._Ct, self._Kt = A.T, B.T, C.T, self.K.T

    @classmethod
    def for_env(cls, env: Any, *, n_modes: int | None = None, y_ref: float = Y_REF,
                e_ref: float = E_REF, r_weight: float = 1.0, noise_floor: float = NOISE_FLOOR,
                force_std: float = FORCE_STD, harmonic_std: float = HARMONIC_STD,
                unbalance_prior: float = UNBALANCE_PRIOR, start_prior: float | None = None,
                unbalance_states: bool = True) -> LQGAgent:
        """The LQG of ``env``'s nominal design.

        Parameters
        ----------
        n_modes : int, optional
            Normal modes of the design model (default: the env's model).
        y_ref, e_ref, r_weight
            LQR weights, m, J, - (:func:`agents.lqr.lqr_weights`).
        noise_floor, force_std, harmonic_std : float
            Measurement std floor (m), process force std (N), harmonic random-walk std
            (m per step); see the module docstring.
        unbalance_prior, start_prior : float
            Start-up prior std of each harmonic phasor component (m; default 1e-6) and the
            largest translation of the start perturbation (m; default: the env's nominal
            ``perturbation``).
        unbalance_states : bool
            False drops the harmonic disturbance states (for comparison).
        """
        u = seal_env(env)  # velocity observations, if any, are not used
        for name, val in (("noise_floor", noise_floor), ("force_std", force_std),
                          ("harmonic_std", harmonic_std)):
            if not (np.isfinite(val) and val > 0):
                raise ParameterError(f"{name} must be finite and > 0, got {val!r}")
        for name, opt in (("unbalance_prior", unbalance_prior), ("start_prior", start_prior)):
            if opt is not None and not (np.isfinite(opt) and opt >= 0):
                raise ParameterError(f"{name} must be finite and >= 0, got {opt!r}")
        dm = design_model(u, n_modes)
        Q, R = lqr_weights(dm, y_ref, e_ref, r_weight)
        K, _ = dlqr(dm.A, dm.B, Q, R)
        A, B, C, W = _augmented(u, dm, force_std, harmonic_std, unbalance_states)
        n_s = C.shape[0]
        V = max(u.sensor_noise, noise_floor) ** 2 * np.eye(n_s)
        L, P = kalman(A, C, W, V)
        n_x = dm.A.shape[0]
        P0 = P.copy()
        if start_prior is None:
            start_prior = nominal(u.ranges["perturbation"], False)
        P0[:n_x, :n_x] += start_covariance(dm, start_prior)
        if unbalance_states:
            P0[n_x:, n_x:] += unbalance_prior ** 2 * np.eye(A.shape[0] - n_x)
        L_start = kalman_transient(A, C, W, V, P0, L) if np.any(P0 != P) else None
        return cls(u.observation_space, u.action_space, A, B, C, K, L, n_x, L_start, W, V,
                   u.displacement_scale)

    # ------------------------------------------------------------------ state
    def initial_state(self, n_envs: int) -> tuple[Array, Array, NDArray[np.intp]]:
        """``(z, a, k)``: estimates ``(n_envs, n_z)``, last actions ``(n_envs, n_act)``,
        steps since the episode start ``(n_envs,)``."""
        return (np.zeros((n_envs, self.A.shape[0])), np.zeros((n_envs, self.n_act)),
                np.zeros(n_envs, dtype=np.intp))

    def reset_rows(self, state: Any, rows: NDArray[np.bool_]) -> Any:
        z, a, k = state[0].copy(), state[1].copy(), state[2].copy()
        z[rows], a[rows], k[rows] = 0.0, 0.0, 0
        return z, a, k

    def _act(self, obs: NDArray[np.float64], state: Any, deterministic: bool
             ) -> tuple[Array, Any]:
        z, a_prev, k = state
        y = obs[:, :self.n_s] * self.y_scale
        prior = z @ self._At + a_prev @ self._Bt
        innov = y - prior @ self._Ct
        i = np.minimum(k, self._Lk.shape[0] - 1)
        if np.all(i == i[0]):
            z = prior + innov @ self._Lk[i[0]]
        else:
            z = prior + np.einsum("np,npz->nz", innov, self._Lk[i])
        a = np.clip(-(z @ self._Kt), self.action_space.low, self.action_space.high)
        return a, (z, a, k + 1)


def _augmented(u: Any, dm: DesignModel, force_std: float, harmonic_std: float,
               unbalance_states: bool) -> tuple[Array, Array, Array, Array]:
    """Augmented ``A, B, C`` and process-noise covariance ``W`` of ``z = [x, d]``."""
    n_x, n_s = dm.A.shape[0], dm.C.shape[0]
    # process forces (N) at the seal and actuator DOFs, held over a step: their discrete
    # input map from the same design model with those DOFs as inputs (unit force)
    dofs = np.concatenate([u.system.seal_dofs()[[0, 1, 4, 5]], dm.ss.actuator_dofs])
    cont = state_space(dm.model, u.w_op[0], u.w_op[1], dofs, dm.ss.sensor_dofs,
                       seal=dm.seal)
    n = cont.A.shape[0]
    Gw = discretize(cont, u.control_dt).B
    Gw = np.vstack([Gw, np.zeros((n_x - n, dofs.size))])  # no noise on lag states
    Wx = force_std ** 2 * Gw @ Gw.T
    if not unbalance_states:
        return dm.A, dm.B, dm.C, 0.5 * (Wx + Wx.T)
    Ad, Cd = harmonic_model(tuple(u.w_op), n_s, u.control_dt)
    nd = Ad.shape[0]
    A = sla.block_diag(dm.A, Ad)
    B = np.vstack([dm.B, np.zeros((nd, dm.B.shape[1]))])
    C = np.hstack([dm.C, Cd])
    W = sla.block_diag(Wx, harmonic_std ** 2 * np.eye(nd))
    return A, B, C, 0.5 * (W + W.T)
