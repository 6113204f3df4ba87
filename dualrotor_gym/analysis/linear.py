"""Linear state-space model of the (seal-linearised) rotor for control design.

With the seal linearised about the centred state (:func:`~dualrotor_gym.dynamics.seal.
seal_linearisation`, full contact) and constant speeds, the full or reduced model reads

    x' = A x + B u,    y = C x,    x = [eta, eta'] (eta = q for the full model, q = T eta)

    A = [[0, I], [-M^-1 (K + K_s), -M^-1 (C + wL G_LP + wH G_HP + C_s)]]
    B = [[0], [M^-1 T_a']]        (u: forces in N on the actuator DOFs)
    C = [[T_s, 0]] or [[0, T_s]]  (y: displacements in m or velocities in m/s)

where ``T_a``, ``T_s`` are the rows of the basis at the actuator and sensor DOFs (rows of
the identity for the full model). Unbalance is a disturbance outside this model.
:func:`discretize` gives the zero-order-hold discrete model for a sampled controller.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from dualrotor_gym.dynamics.reduction import ReducedModel
from dualrotor_gym.dynamics.seal import SealParams, seal_linearisation
from dualrotor_gym.errors import ParameterError, check_positive
from dualrotor_gym.fe.assembly import RotorSystem

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class StateSpace:
    """``x' = A x + B u``, ``y = C x`` (continuous) or ``x+ = A x + B u`` (discrete, ``dt``).

    Attributes
    ----------
    A, B, C : ndarray
        System matrices (n x n, n x m, p x n).
    actuator_dofs, sensor_dofs : ndarray of int
        Physical DOFs of the inputs (forces, N) and outputs.
    outputs : str
        "displacement" (m) or "velocity" (m/s).
    dt : float or None
        Sample time of a discrete model, s.
    """

    A: Array
    B: Array
    C: Array
    actuator_dofs: NDArray[np.intp]
    sensor_dofs: NDArray[np.intp]
    outputs: str
    dt: float | None = None

    @property
    def poles(self) -> NDArray[np.complex128]:
        """Eigenvalues of A (1/s; for a discrete model, multipliers per step)."""
        return np.asarray(np.linalg.eigvals(self.A), dtype=np.complex128)


def state_space(model: RotorSystem | ReducedModel, lp_speed: float, hp_speed: float,
                actuator_dofs: NDArray[np.intp], sensor_dofs: NDArray[np.intp],
                seal: SealParams | None = None, outputs: str = "displacement") -> StateSpace:
    """Continuous-time state space at constant speeds (rad/s); see the module docstring."""
    if outputs not in ("displacement", "velocity"):
        raise ParameterError(f"outputs must be 'displacement' or 'velocity', got {outputs!r}")
    system = model.system if isinstance(model, ReducedModel) else model
    act = np.asarray(actuator_dofs, dtype=np.intp)
    sen = np.asarray(sensor_dofs, dtype=np.intp)
    for name, d in (("actuator_dofs", act), ("sensor_dofs", sen)):
        if d.ndim != 1 or d.size == 0 or d.min() < 0 or d.max() >= system.n_dof:
            raise ParameterError(f"{name} must be a non-empty list of DOFs in "
                                 f"[0, {system.n_dof - 1}]")
    T = model.T if isinstance(model, ReducedModel) else np.eye(system.n_dof)
    K = np.array(model.K)
    D = np.array(model.damping(lp_speed, hp_speed))
    if seal is not None:
        k_s, c_s = seal_linearisation(lp_speed, hp_speed, seal)
        Ts = T[system.seal_dofs()]
        K += Ts.T @ k_s @ Ts
        D += Ts.T @ c_s @ Ts
    n = K.shape[0]
    cho = sla.cho_factor(model.M)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -sla.cho_solve(cho, K)
    A[n:, n:] = -sla.cho_solve(cho, D)
    B = np.zeros((2 * n, act.size))
    B[n:] = sla.cho_solve(cho, T[act].T)
    C = np.zeros((sen.size, 2 * n))
    if outputs == "displacement":
        C[:, :n] = T[sen]
    else:
        C[:, n:] = T[sen]
    return StateSpace(A, B, C, act, sen, outputs)


def discretize(ss: StateSpace, dt: float) -> StateSpace:
    """Zero-order-hold discretisation (exact for inputs held over each step of ``dt`` s)."""
    dt = check_positive("dt", dt)
    if ss.dt is not None:
        raise ParameterError("the model is already discrete")
    n, m = ss.B.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n] = ss.A
    big[:n, n:] = ss.B
    e = sla.expm(big * dt)
    return StateSpace(e[:n, :n], e[:n, n:], ss.C, ss.actuator_dofs, ss.sensor_dofs,
                      ss.outputs, dt)
