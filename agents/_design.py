"""Shared design helpers of the model-based controllers (velocity, LQR, LQG).

Everything a controller needs from an environment, at the *nominal* (prior) parameters
only, never an episode's true ones:

- :func:`nominal_seal`: the seal parameters the design assumes (a fixed value as it is, a
  ``(low, high)`` range by its midpoint, the geometric mean for ``k_s``, which is sampled
  log-uniformly);
- :func:`design_model`: the env's own model type (the reduced model, or the full FE model
  for ``model="full"``), seal-linearised at those parameters and the operating speeds,
  inputs in action units (force = action * ``force_limit`` N), outputs the sensed support
  displacements (m), discretised at the control rate with the env's hold: zero-order hold
  when ``actuator_tau == 0``; with a lag, the actuator force (action units) is appended
  to the state and the map is the exact composition of the env's substeps (the force
  closes ``1 - exp(-dt / tau)`` of its gap before each substep and is held over it);
- :func:`dlqr`, :func:`kalman`: discrete Riccati designs (scipy's ``solve_discrete_are``);
- :func:`energy_weight`: the modal (mechanical) energy as a quadratic form in the state.

The design model's state is ``x = [eta, eta', f]`` (``eta`` the reduced coordinates, or
``q`` for the full model; ``f`` the actuator forces in action units, only with a lag);
:meth:`DesignModel.project` maps a physical ``(q, v)`` onto it (``eta = T' M q``: ``T`` is
M-orthonormal).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from dualrotor_gym.analysis.linear import StateSpace, discretize, state_space
from dualrotor_gym.dynamics.reduction import ReducedModel, reduce_model
from dualrotor_gym.dynamics.seal import SealParams
from dualrotor_gym.errors import ParameterError
from dualrotor_gym.fe.assembly import RotorSystem

Array = NDArray[np.float64]


def seal_env(env: Any) -> Any:
    """``env.unwrapped``, checked to be a constant-speed ``DualRotorSeal-v0`` env.

    Raises
    ------
    TypeError
        Not a :class:`~dualrotor_gym.envs.seal_env.DualRotorSealEnv`.
    ValueError
        The speed-schedule env ``DualRotorSealSpeed-v0``: its speeds change within an
        episode and these linear designs are for one operating point (no gain schedule).
    """
    from dualrotor_gym.envs.seal_env import DualRotorSealEnv
    from dualrotor_gym.envs.speed_env import DualRotorSealSpeedEnv

    u = env.unwrapped if hasattr(env, "unwrapped") else env
    if isinstance(u, DualRotorSealSpeedEnv):
        raise ValueError("the model-based agents are designed at one operating point and "
                         "are not gain-scheduled: DualRotorSealSpeed-v0 is not supported")
    if not isinstance(u, DualRotorSealEnv):
        raise TypeError(f"expected a DualRotorSeal-v0 env, got {type(u).__name__}")
    return u


def nominal(value: Any, log: bool) -> float:
    """A fixed value itself; a ``(low, high)`` range's midpoint (geometric with ``log``)."""
    if isinstance(value, tuple):
        lo, hi = float(value[0]), float(value[1])
        return math.sqrt(lo * hi) if log else 0.5 * (lo + hi)
    return float(value)


def nominal_seal(env: Any) -> SealParams:
    """The seal parameters of the design: the env's fixed values, or the middle of its
    ranges (arithmetic for ``mu``, ``N0``; geometric for ``k_s``, N/m), with the contact
    radius (m) and quadrature the env uses."""
    u = seal_env(env)
    return SealParams(k_s=nominal(u.ranges["k_s"], True),
                      N0=nominal(u.ranges["N0"], False), mu=nominal(u.ranges["mu"], False),
                      r_s=u.seal_radius, n_uniform=u.seal_n_uniform)


@dataclass(frozen=True, eq=False)
class DesignModel:
    """Discrete design model ``x+ = A x + B a``, ``y = C x`` of an env at its nominal seal.

    Attributes
    ----------
    ss : StateSpace
        Discrete (``dt`` = control interval, s); ``a`` the action (force / force_limit, -),
        ``y`` the sensed displacements (m), in the env's sensor order.
    model : RotorSystem or ReducedModel
        The structural model of the design.
    seal : SealParams
        The nominal seal parameters.
    force_limit : float
        N per unit action.
    n_lag : int
        Actuator force states appended to the state (0 without a lag).
    """

    ss: StateSpace
    model: RotorSystem | ReducedModel
    seal: SealParams
    force_limit: float
    n_lag: int

    @property
    def A(self) -> Array:
        return self.ss.A

    @property
    def B(self) -> Array:
        return self.ss.B

    @property
    def C(self) -> Array:
        return self.ss.C

    @property
    def n_q(self) -> int:
        """Generalised coordinates of the structural model."""
        return int(self.model.M.shape[0])

    @functools.cached_property
    def _projector(self) -> Array:
        """``T' M`` of a reduced design (physical to reduced coordinates)."""
        assert isinstance(self.model, ReducedModel)
        return np.ascontiguousarray(self.model.T.T @ self.model.system.M)

    def project(self, q: Array, v: Array, f_act: Array | None = None) -> Array:
        """Design state of a physical state: ``q`` (m, rad), ``v`` (m/s, rad/s) of the full
        FE model, ``f_act`` the actuator forces (N; needed with a lag)."""
        if isinstance(self.model, ReducedModel):
            TtM = self._projector
            parts = [TtM @ q, TtM @ v]
        else:
            parts = [np.asarray(q, float), np.asarray(v, float)]
        if self.n_lag:
            if f_act is None:
                raise ValueError("a design with an actuator lag needs the actuator forces")
            parts.append(np.asarray(f_act, float) / self.force_limit)
        return np.concatenate(parts)


def design_model(env: Any, n_modes: int | None = None, outputs: str = "displacement"
                 ) -> DesignModel:
    """The discrete design model of ``env`` at its nominal seal (see the module docstring).

    Parameters
    ----------
    env : gymnasium.Env
        A ``DualRotorSeal-v0`` env, wrapped or not.
    n_modes : int, optional
        Normal modes of the design's reduced model (default: the env's own model, reduced
        or full).
    outputs : {"displacement", "velocity"}
        What ``C`` maps to: sensed displacements (m) or their velocities (m/s).
    """
    u = seal_env(env)
    model: RotorSystem | ReducedModel = u.model
    if n_modes is not None:
        if not isinstance(n_modes, (int, np.integer)) or n_modes < 1:
            raise ParameterError(f"n_modes must be an integer >= 1, got {n_modes!r}")
        if not (isinstance(model, ReducedModel) and model.n_modes == n_modes):
            model = reduce_model(u.system, int(n_modes))
    seal = nominal_seal(u)
    act = np.array(u.actuator_dofs, dtype=np.intp)
    sen = np.array(u.sensor_dofs, dtype=np.intp)
    cont = state_space(model, u.w_op[0], u.w_op[1], act, sen, seal=seal, outputs=outputs)
    fl = float(u.force_limit)
    cont = StateSpace(cont.A, cont.B * fl, cont.C, act, sen, outputs)
    if u.actuator_tau == 0:
        return DesignModel(discretize(cont, u.control_dt), model, seal, fl, 0)
    # exact composition of the env's substeps: f <- f + lag (a - f), then x held-force ZOH
    n_sub = round(u.control_dt / u.dt)
    lag = float(-np.expm1(-u.dt / u.actuator_tau))
    sub = discretize(cont, u.dt)
    n, m = sub.B.shape
    phi = np.block([[sub.A, (1 - lag) * sub.B], [np.zeros((m, n)), (1 - lag) * np.eye(m)]])
    gam = np.vstack([lag * sub.B, lag * np.eye(m)])
    A, B = np.eye(n + m), np.zeros((n + m, m))
    for _ in range(n_sub):
        A, B = phi @ A, phi @ B + gam
    C = np.hstack([cont.C, np.zeros((cont.C.shape[0], m))])
    return DesignModel(StateSpace(A, B, C, act, sen, outputs, u.control_dt), model, seal,
                       fl, m)


def energy_weight(dm: DesignModel) -> Array:
    """``W`` with ``x' W x`` = twice the mechanical energy (J) of the structure,
    ``eta' K eta + eta'' M eta'`` (seal-free stiffness); zero on actuator states."""
    n = dm.n_q
    W = np.zeros((dm.A.shape[0],) * 2)
    W[:n, :n] = dm.model.K
    W[n:2 * n, n:2 * n] = dm.model.M
    return 0.5 * (W + W.T)


def start_covariance(dm: DesignModel, amplitude: float, n_modes: int = 20) -> Array:
    """Prior covariance of the design state at an episode start, from the env's documented
    starting state: a random displacement and velocity in the lowest ``n_modes`` undamped
    modes (standard normal modal amplitudes, velocities times the modal frequency) scaled so
    that the largest translation is about ``amplitude`` m (the scale is set on the rms of
    the most-moving translation DOF). Zero on actuator states."""
    m = dm.model
    n = dm.n_q
    k = min(n_modes, n - 1)
    lam, phi = sla.eigh(m.K, m.M, subset_by_index=[0, k - 1])
    om2 = np.maximum(lam, 0.0)
    system = m.system if isinstance(m, ReducedModel) else m
    T = m.T if isinstance(m, ReducedModel) else np.eye(n)
    trans = np.r_[0:system.n_dof:4, 1:system.n_dof:4]
    rms = np.sqrt(np.max(np.sum((T[trans] @ phi) ** 2, axis=1)))
    s2 = (amplitude / rms) ** 2 if rms > 0 else 0.0
    P0 = np.zeros((dm.A.shape[0],) * 2)
    P0[:n, :n] = s2 * phi @ phi.T
    P0[n:2 * n, n:2 * n] = s2 * (phi * om2) @ phi.T
    return P0


def dlqr(A: Array, B: Array, Q: Array, R: Array) -> tuple[Array, Array]:
    """Discrete LQR: ``K`` of ``u = -K x`` minimising ``sum x'Qx + u'Ru`` and the Riccati
    solution ``P`` (``P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q``)."""
    P = sla.solve_discrete_are(A, B, Q, R)
    K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    return K, 0.5 * (P + P.T)


def kalman(A: Array, C: Array, W: Array, V: Array) -> tuple[Array, Array]:
    """Steady-state Kalman filter of ``x+ = A x + w``, ``y = C x + v`` (cov ``W``, ``V``).

    Returns the current-estimator gain ``L`` (``x_k|k = x_k|k-1 + L (y_k - C x_k|k-1)``)
    and the prior (one-step prediction) error covariance ``P`` of ``x_k|k-1``.
    """
    # solved in coordinates scaled to unit process and measurement noise (states of very
    # different units, e.g. modal sqrt(kg) m and harmonic m, defeat the pencil otherwise)
    d = np.sqrt(np.diag(W)).copy()
    d[d <= 0] = 1.0 if not np.any(d > 0) else float(np.min(d[d > 0]))
    r = np.sqrt(np.diag(V))
    As = A / d[:, None] * d[None, :]
    Cs = C / r[:, None] * d[None, :]
    Ws = W / d[:, None] / d[None, :]
    Vs = V / r[:, None] / r[None, :]
    Ps = sla.solve_discrete_are(As.T, Cs.T, 0.5 * (Ws + Ws.T), 0.5 * (Vs + Vs.T))
    P = Ps * d[:, None] * d[None, :]
    P = 0.5 * (P + P.T)
    L = np.linalg.solve(C @ P @ C.T + V, C @ P).T
    return L, P


def kalman_transient(A: Array, C: Array, W: Array, V: Array, P0: Array, L_ss: Array,
                     max_steps: int = 1000, rtol: float = 1e-3) -> Array:
    """Time-varying current-estimator gains ``L_k`` (``(n_k, n, p)``) of the Kalman filter
    started from the prior covariance ``P0`` of ``x_0``, until they are within ``rtol``
    (relative Frobenius norm) of the steady-state gain ``L_ss`` or ``max_steps`` gains; the
    filter uses ``L_ss`` after the last one."""
    gains = []
    P = 0.5 * (P0 + P0.T)
    scale = np.linalg.norm(L_ss)
    for _ in range(max_steps):
        S = C @ P @ C.T + V
        L = np.linalg.solve(S, C @ P).T
        gains.append(L)
        if np.linalg.norm(L - L_ss) <= rtol * scale:
            break
        P = A @ (P - L @ (C @ P)) @ A.T + W
        P = 0.5 * (P + P.T)
    return np.array(gains)


def spectral_radius(A: Array) -> float:
    """Largest eigenvalue modulus (a discrete closed loop is stable below 1)."""
    return float(np.max(np.abs(np.linalg.eigvals(A))))


def growth_rate(A: Array, dt: float) -> float:
    """Continuous-equivalent growth rate ``ln(rho) / dt`` (1/s) of a discrete map."""
    return math.log(spectral_radius(A)) / dt


def newmark_model(env: Any) -> tuple[Array, Array, Array, Array]:
    """The env's own discrete linear model: its substeps composed exactly.

    The seal-linearised structure (the env's model at the nominal seal) stepped as the env
    steps it: ``n_sub`` average-acceleration Newmark substeps of ``dt`` per control step,
    the actuator force (zero-order hold, no lag) applied from the first substep, the
    acceleration at a step's start the one consistent with the previous step's force. State
    ``x = [q, v, a_prev]`` (the model's coordinates and rates, and the previous action);
    unlike :func:`design_model`'s exact zero-order hold of the continuous model, it has the
    integrator's frequency error (period elongation ~(w dt)^2 / 12: 2 % at 800 Hz), which
    decides the stability of high-gain loops on the fast modes.

    Returns
    -------
    A, B : ndarray
        ``x+ = A x + B a`` (``a`` in action units: force / ``force_limit``).
    C_d, C_v : ndarray
        Sensed displacements (m) and velocities (m/s) of ``x``.
    """
    from dualrotor_gym.dynamics.seal_linear import seal_linearisation
    from dualrotor_gym.envs._kernels import step as _ek

    u = seal_env(env)
    if u.actuator_tau != 0:
        raise ValueError("newmark_model models the zero-order hold only (actuator_tau = 0)")
    model = u.model
    T = model.T if isinstance(model, ReducedModel) else np.eye(u.system.n_dof)
    seal = nominal_seal(u)
    k_s, c_s = seal_linearisation(u.w_op[0], u.w_op[1], seal)
    Ts = T[u.system.seal_dofs()]
    M = np.asarray(model.M)
    K = np.asarray(model.K) + Ts.T @ k_s @ Ts
    D = np.asarray(model.damping(*u.w_op)) + Ts.T @ c_s @ Ts
    Bf = T[np.asarray(u.actuator_dofs)].T * u.force_limit
    n, m = M.shape[0], Bf.shape[1]
    h, beta, gamma = u.dt, _ek.BETA, _ek.GAMMA
    c0, c1, c2 = 1 / (beta * h * h), gamma / (beta * h), 1 / (beta * h)
    c3, c4, c5 = 1 / (2 * beta) - 1, gamma / beta - 1, h * (gamma / (2 * beta) - 1)
    Ji = np.linalg.inv(c0 * M + c1 * D + K)
    eye, zero = np.eye(n), np.zeros((n, n))
    # one substep on z = [q, v, a, f]
    Q = np.hstack([Ji @ (c0 * M + c1 * D), Ji @ (c2 * M + c4 * D), Ji @ (c3 * M + c5 * D),
                   Ji @ Bf])
    Acc = c0 * (Q - np.hstack([eye, zero, zero, np.zeros((n, m))]))
    Acc[:, n:2 * n] -= c2 * eye
    Acc[:, 2 * n:3 * n] -= c3 * eye
    V = np.hstack([zero, eye, h * (1 - gamma) * eye, np.zeros((n, m))]) + h * gamma * Acc
    S = np.vstack([Q, V, Acc, np.hstack([np.zeros((m, 3 * n)), np.eye(m)])])
    Minv = np.linalg.inv(M)
    # [q, v, a_prev, a_new] -> z at the step's start
    P = np.zeros((3 * n + m, 2 * n + 2 * m))
    P[:n, :n], P[n:2 * n, n:2 * n] = eye, eye
    P[2 * n:3 * n, :n], P[2 * n:3 * n, n:2 * n] = -Minv @ K, -Minv @ D
    P[2 * n:3 * n, 2 * n:2 * n + m] = Minv @ Bf
    P[3 * n:, 2 * n + m:] = np.eye(m)
    Z = np.linalg.matrix_power(S, round(u.control_dt / u.dt)) @ P
    E = np.vstack([Z[:2 * n], Z[3 * n:]])  # keep q, v and the (new) force
    A, B = E[:, :2 * n + m], E[:, 2 * n + m:]
    sens = T[np.asarray(u.sensor_dofs)]
    C_d = np.hstack([sens, np.zeros((sens.shape[0], n + m))])
    C_v = np.hstack([np.zeros((sens.shape[0], n)), sens, np.zeros((sens.shape[0], m))])
    return A, B, C_d, C_v
