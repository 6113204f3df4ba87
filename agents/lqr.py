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
The true state includes the unbalance response, so this agent also acts on the synchronous
vibration (it has no model of the unbalance to leave it alone).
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
    the Riccati equation has a stabilising solution) in units of ``e_ref`` (J; the default
    1e-4 J is about 30 times the energy of the ~59 Hz fan mode at 1 um, so the energy term
    mostly regularises). ``a'Ra = r_weight |a|^2`` with ``a`` the action (force /
    force_limit): full force on one actuator costs as much as ``y_ref`` of displacement
    at one sensor when ``r_weight = 1``.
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
    """

    name = "lqr"

    def __init__(self, env: Any, dm: DesignModel, K: Array) -> None:
        u = seal_env(env)
        super().__init__(u.observation_space, u.action_space)
        self.env, self.design, self.K = u, dm, np.asarray(K, dtype=np.float64)

    @classmethod
    def for_env(cls, env: Any, *, n_modes: int | None = None, y_ref: float = Y_REF,
                e_ref: float = E_REF, r_weight: float = 1.0) -> FullStateLQRAgent:
        """The LQR of ``env``'s nominal design model (weights: :func:`lqr_weights`;
        ``n_modes``: :func:`agents._design.design_model`)."""
        dm = design_model(env, n_modes)
        Q, R = lqr_weights(dm, y_ref, e_ref, r_weight)
        K, _ = dlqr(dm.A, dm.B, Q, R)
        return cls(env, dm, K)

    def _act(self, obs: NDArray[np.float64], state: Any, deterministic: bool
             ) -> tuple[Array, Any]:
        if obs.shape[0] != 1:
            raise ValueError("FullStateLQRAgent reads the true state of the one env it was "
                             f"built for: batch size must be 1, got {obs.shape[0]}")
        p = self.env.plant
        q, v = p.physical_state()
        x = self.design.project(q, v, p.f_act)
        return -(self.K @ x)[None, :], state
