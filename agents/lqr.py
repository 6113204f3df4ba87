"""Full-state LQR: the PRIVILEGED upper reference (reads the plant's true state).

**Privileged.** :class:`FullStateLQRAgent` ignores the observation except for its batch
size: at every :meth:`~agents.base.Agent.predict` it reads the true Newmark state of the one
environment it was built for (``env.unwrapped.plant.physical_state()``), projects it onto
the design model's coordinates (``eta = T' M q``, ``eta' = T' M v`` for a reduced design,
whatever model the env itself runs) and applies ``a = -K x``. No real controller can do
this: it bounds what a state-feedback design on the nominal model achieves, and it works
only with the single env it was built for (a batch of observations of several envs raises
ValueError; a different env instance is not checked, so do not pass one).

The gain is the discrete LQR (:func:`agents._design.dlqr`) of the nominal design model
(:func:`agents._design.design_model`: seal linearised at the prior parameters, never the
episode's, zero-order hold at the control rate) with the weights of :func:`lqr_weights`.
The true state includes the 1x LP / 1x HP unbalance response, a disturbance outside the
linear model. By default (``subtract_unbalance=True``) the agent removes it, also from
privileged knowledge: the plant's harmonic unbalance response of the episode
(``plant.steady_state(rotor)`` at t = 0, rotated by the true spin angles), so ``a = -K
(x - x_sync)`` acts on the self-excited deviation only and leaves the synchronous response
alone (as the LQG's harmonic states do). ``subtract_unbalance=False`` feeds back the raw
state: the LQR then also fights the unbalance, and the order tracker's re-convergence to
the changed synchronous response shows up as non-synchronous residual for ~0.1 s.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents._design import DesignModel, design_model, dlqr, energy_weight, seal_env
from agents.base import Agent, Array
from dualrotor_gym.errors import ParameterError

#: default displacement scale of the state weight, m (the reward's scale)
Y_REF = 1e-6
#: default energy scale of the state weight, J
E_REF = 1e-4


def lqr_weights(dm: DesignModel, y_ref: float = Y_REF, e_ref: float = E_REF,
                r_weight: float = 1.0) -> tuple[Array, Array]:
    """The LQR weights ``Q``, ``R`` of the stage cost ``x'Qx + a'Ra`` (dimensionless).

    ``x'Qx = |y|^2 / y_ref^2 + 2 E / e_ref``: the sensed support displacements ``y`` (m)
    in units of ``y_ref`` (m), plus the structure's mechanical energy ``E`` (J,
    :func:`agents._design.energy_weight`; positive definite, so every mode is weighted and
    the Riccati equation has a stabilising solution) in units of ``e_ref`` (J). The
    seal's ~59 Hz fan mode at 1 um peak sensed amplitude holds ~6.4e-4 J, so with the
    defaults its energy term is ~10x its displacement term: the energy sets the weight
    of every mode, the sensed displacement adds emphasis on what the sensors (and the
    reward) see. A 10x smaller ``y_ref`` made the LQG worse than no control in the
    nonlinear env (16x the non-synchronous RMS, 5 % of the actions saturated).
    ``a'Ra = r_weight |a|^2`` with ``a`` the action (force / force_limit): full force on
    one actuator costs as much as ``y_ref`` of displacement at one sensor when
    ``r_weight = 1``.
    """
    for name, val in (("y_ref", y_ref), ("e_ref", e_ref), ("r_weight", r_weight)):
        if not (np.isfinite(val) and val > 0):
            raise ParameterError(f"{name} must be finite and > 0, got {val!r}")
    C = dm.C
    Q = C.T @ C / y_ref ** 2 + energy_weight(dm) / e_ref
    return 0.5 * (Q + Q.T), r_weight * np.eye(dm.B.shape[1])


class FullStateLQRAgent(Agent):
    """``a = -K x`` on the TRUE plant state (privileged; one env only, see the module).

    Parameters
    ----------
    env : gymnasium.Env
        The (single) ``DualRotorSeal-v0`` env whose plant state is read.
    dm : DesignModel
        The design model.
    K : ndarray
        Gain ``(n_act, n_x)`` in action units per design-state unit.
    subtract_unbalance : bool
        Feed back the deviation from the episode's unbalance response (see the module).
    """

    name = "lqr"

    def __init__(self, env: Any, dm: DesignModel, K: Array, subtract_unbalance: bool = True
                 ) -> None:
        u = seal_env(env)
        super().__init__(u.observation_space, u.action_space)
        self.env, self.design, self.K = u, dm, np.asarray(K, dtype=np.float64)
        self.subtract_unbalance = bool(subtract_unbalance)
        self._sync_key: Any = None
        self._sync: list[tuple[Array, Array, int]] = []

    def _unbalance_state(self) -> Array:
        """Design state of the episode's harmonic unbalance response now (privileged)."""
        p = self.env.plant
        key = (id(p.params), p.unbalance)
        if key != self._sync_key:  # a new episode: its seal and unbalances
            self._sync = []
            zero = np.zeros(self.n_act)
            for k, rotor in enumerate(("LP", "HP")):
                if any(ub.rotor == rotor for ub in p.unbalance):
                    # q(t) = q0 cos(th) + v0/wn sin(th), v(t) = wn (v0/wn cos(th) - q0 sin(th))
                    q0, v0 = p.steady_state(rotor)
                    wn = 2.0 / p.dt * np.tan(0.5 * p.w[k] * p.dt)  # Newmark's frequency
                    x_cos = self.design.project(q0, v0, zero)
                    x_sin = self.design.project(v0 / wn, -wn * q0, zero)
                    self._sync.append((x_cos, x_sin, k))
            self._sync_key = key
        x = np.zeros(self.K.shape[1])
        for x_cos, x_sin, k in self._sync:
            th = float(p.theta[k])  # the true spin angle, w t
            x += x_cos * np.cos(th) + x_sin * np.sin(th)
        return x

    @classmethod
    def for_env(cls, env: Any, *, n_modes: int | None = None, y_ref: float = Y_REF,
                e_ref: float = E_REF, r_weight: float = 1.0, subtract_unbalance: bool = True
                ) -> FullStateLQRAgent:
        """The LQR of ``env``'s nominal design model (weights: :func:`lqr_weights`;
        ``n_modes``: :func:`agents._design.design_model`; ``subtract_unbalance``: the
        module docstring)."""
        dm = design_model(env, n_modes)
        Q, R = lqr_weights(dm, y_ref, e_ref, r_weight)
        K, _ = dlqr(dm.A, dm.B, Q, R)
        return cls(env, dm, K, subtract_unbalance)

    def _act(self, obs: NDArray[np.float64], state: Any, deterministic: bool
             ) -> tuple[Array, Any]:
        if obs.shape[0] != 1:
            raise ValueError("FullStateLQRAgent reads the true state of the one env it was "
                             f"built for: batch size must be 1, got {obs.shape[0]}")
        p = self.env.plant
        q, v = p.physical_state()
        x = self.design.project(q, v, p.f_act)
        if self.subtract_unbalance:
            x = x - self._unbalance_state()
        return -(self.K @ x)[None, :], state
