"""The readable Python Newmark loop of :func:`~dualrotor_gym.dynamics.integrate.simulate`.

Any speed schedule and any :class:`~dualrotor_gym.dynamics.integrate.NonlinearForce`; it is
also the twin the numba engine (:mod:`dualrotor_gym.kernels.newmark`) is tested against.
The scheme and the stop statuses are described in :mod:`dualrotor_gym.dynamics.integrate`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, TypedDict

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray
from tqdm.auto import tqdm

from dualrotor_gym.dynamics.excitation import SpeedSchedule, Unbalance, unbalance_force
from dualrotor_gym.dynamics.reduction import ReducedModel
from dualrotor_gym.dynamics.results import SimulationResult
from dualrotor_gym.dynamics.seal import SealForce, seal_load
from dualrotor_gym.fe.assembly import N_DOF_NODE, RotorSystem
from dualrotor_gym.kernels import newmark as _ik

if TYPE_CHECKING:
    from dualrotor_gym.dynamics.integrate import NonlinearForce

Array = NDArray[np.float64]
GAMMA, BETA = _ik.GAMMA, _ik.BETA
Speeds = tuple[float, float]
NonlinearTerm = tuple[NDArray[np.intp], Array, Array, Array]


class LoopOptions(TypedDict):
    """The loops' shared keyword arguments (see :func:`~dualrotor_gym.dynamics.integrate.
    simulate`)."""

    record_every: int
    record_all: bool
    divergence_limit: float
    rub_clearance: float | None
    newton_tol: float
    max_newton: int
    progress: bool


@dataclass
class Plant:
    """The model as the loops see it: matrices in the integration coordinates (physical, or
    modal for a reduced model with basis ``T``) and the forces mapped onto them.

    Attributes
    ----------
    model : RotorSystem or ReducedModel
    system : RotorSystem
        The full model (DOF maps, seal, supports).
    T : ndarray or None
        Reduction basis (n_dof, n), None for the full model.
    forces : sequence of NonlinearForce
    unb : list of (Unbalance, int, int)
        Each unbalance with its x DOF and rotor index (0 LP, 1 HP).
    """

    model: RotorSystem | ReducedModel
    system: RotorSystem
    T: Array | None
    forces: Sequence[NonlinearForce]
    unb: list[tuple[Unbalance, int, int]]
    _row_cache: dict[bytes, Array] = field(default_factory=dict, repr=False)

    @classmethod
    def build(cls, model: RotorSystem | ReducedModel, unbalance: Sequence[Unbalance],
              forces: Sequence[NonlinearForce]) -> Plant:
        """The plant of ``model`` with its unbalances and nonlinear forces."""
        system = model.system if isinstance(model, ReducedModel) else model
        T = model.T if isinstance(model, ReducedModel) else None
        unb = [(u, system.dof(u.rotor, u.node, "x"), 0 if u.rotor == "LP" else 1)
               for u in unbalance]
        return cls(model, system, T, forces, unb)

    @property
    def n(self) -> int:
        """Number of integration coordinates."""
        return self.model.M.shape[0]

    @property
    def trans(self) -> NDArray[np.intp]:
        """The physical x and y translation DOFs of every node (divergence check)."""
        n_phys = self.system.n_dof
        return np.concatenate([np.arange(0, n_phys, N_DOF_NODE),
                               np.arange(1, n_phys, N_DOF_NODE)])

    @property
    def seal(self) -> NDArray[np.intp] | None:
        """The 8 seal DOFs, None without a seal in the rotor file."""
        return self.system.seal_dofs() if self.system.spec.seal is not None else None

    @property
    def seal_forces(self) -> list[SealForce]:
        """The forces that are seal forces (their load is recorded)."""
        return [fo for fo in self.forces if isinstance(fo, SealForce)]

    def rows(self, dofs: NDArray[np.intp]) -> Array:
        """Rows of T for physical DOFs ``dofs`` (cached: the same few sets every step)."""
        assert self.T is not None
        key = np.asarray(dofs, dtype=np.intp).tobytes()
        if key not in self._row_cache:
            self._row_cache[key] = np.ascontiguousarray(self.T[dofs])
        return self._row_cache[key]

    def phys(self, x: Array, dofs: NDArray[np.intp]) -> Array:
        """Physical values at ``dofs`` of the coordinates ``x``."""
        return x[dofs] if self.T is None else self.rows(dofs) @ x

    def external(self, theta: list[float], w: Speeds, wd: Speeds) -> Array:
        """Unbalance forces (N) at rotor angles ``theta`` (rad), speeds and accelerations."""
        unb, T = self.unb, self.T
        fx = np.zeros(len(unb))
        fy = np.zeros(len(unb))
        for i, (u, _, k) in enumerate(unb):
            fx[i], fy[i] = unbalance_force(u, theta[k], w[k], wd[k])
        if T is None:
            f = np.zeros(self.n)
            for i, (_, ix, _) in enumerate(unb):
                f[ix] += fx[i]
                f[ix + 1] += fy[i]
            return f
        if not unb:
            return np.zeros(self.n)
        unb_x = np.array([ix for _, ix, _ in unb], dtype=np.intp)
        return np.asarray(self.rows(unb_x).T @ fx + self.rows(unb_x + 1).T @ fy)

    def linear_parts(self, w: Speeds, wd: Speeds) -> tuple[Array, Array]:
        """Damping ``C + sum w_r G_r`` and stiffness ``K + sum w_r' G_r`` at these speeds."""
        m = self.model
        G_lp = m.G["LP"]
        G_hp = m.G.get("HP", np.zeros_like(G_lp))
        D = m.C + w[0] * G_lp + w[1] * G_hp
        K_eff = m.K + wd[0] * G_lp + wd[1] * G_hp if (wd[0] or wd[1]) else m.K
        return D, K_eff

    def nonlinear(self, q: Array, v: Array, w: Speeds) -> list[NonlinearTerm]:
        """Each force's DOFs, force, stiffness and damping at the state ``q``, ``v``."""
        return [(fo.dofs, *fo.evaluate(self.phys(q, fo.dofs), self.phys(v, fo.dofs), w[0], w[1]))
                for fo in self.forces]

    def initial_acceleration(self, q: Array, v: Array, w: Speeds, wd: Speeds) -> Array:
        """Consistent ``a0 = M^-1 (F(0) - D v0 - K q0)`` at rotor angles 0."""
        D, K_eff = self.linear_parts(w, wd)
        f_total = self.external([0.0, 0.0], w, wd)
        for dofs, fnl, _, _ in self.nonlinear(q, v, w):
            if self.T is None:
                f_total[dofs] += fnl
            else:
                f_total += self.rows(dofs).T @ fnl
        return np.asarray(sla.cho_solve(sla.cho_factor(self.model.M),
                                        f_total - D @ v - K_eff @ q))

    def record(self, result: SimulationResult, t: float, q: Array, v: Array, w: Speeds,
               record_all: bool) -> None:
        """Append the state at time ``t`` (s) to ``result``."""
        T = self.T
        q_all, v_all = ((q, v) if T is None else (T @ q, T @ v)) if record_all else (None, None)
        load = None
        if self.seal_forces:
            load = np.zeros(8)
            for fo in self.seal_forces:
                load += seal_load(self.phys(q, fo.dofs), self.phys(v, fo.dofs), w[0], w[1],
                                  fo.params)
        rec = result.dofs
        result.append(t, self.phys(q, rec), self.phys(v, rec), w, q_all, v_all, seal_load=load)


@dataclass
class LinearSolver:
    """The factorised linear effective matrix ``c0 M + c1 D + K_eff`` and what the Newton
    correction needs besides it (``Z = J_lin^-1 E`` on the nonlinear DOFs, full model)."""

    J_lin: Array
    lu: tuple[Array, NDArray[np.int32]]
    nl_dofs: NDArray[np.intp] | None
    Z: Array | None

    @classmethod
    def factor(cls, J_lin: Array, nl_dofs: NDArray[np.intp] | None) -> LinearSolver:
        lu = sla.lu_factor(J_lin)
        Z = (sla.lu_solve(lu, np.eye(J_lin.shape[0])[:, nl_dofs])
             if nl_dofs is not None else None)
        return cls(J_lin, lu, nl_dofs, Z)


def newton_increment(plant: Plant, solver: LinearSolver, r: Array, q: Array, v: Array,
                     w: Speeds, c1: float, pos: dict[int, int]) -> Array:
    """One Newton increment for the residual ``r`` (changed in place by the forces)."""
    if not plant.forces:
        return np.asarray(sla.lu_solve(solver.lu, r))
    if plant.T is not None:  # reduced: small dense Newton system
        J = solver.J_lin.copy()
        for dofs, fnl, k_nl, c_nl in plant.nonlinear(q, v, w):
            Td = plant.rows(dofs)
            r += Td.T @ fnl
            J += Td.T @ (k_nl + c1 * c_nl) @ Td
        return np.asarray(np.linalg.solve(J, r), dtype=np.float64)
    # full: LU of the linear part + Woodbury on the few nonlinear DOFs
    nl_dofs, Z = solver.nl_dofs, solver.Z
    assert nl_dofs is not None and Z is not None
    J_nl = np.zeros((nl_dofs.size, nl_dofs.size))
    for dofs, fnl, k_nl, c_nl in plant.nonlinear(q, v, w):
        r[dofs] += fnl
        ii = np.array([pos[int(d)] for d in dofs])
        J_nl[np.ix_(ii, ii)] += k_nl + c1 * c_nl
    y = sla.lu_solve(solver.lu, r)
    S = np.eye(nl_dofs.size) + J_nl @ Z[nl_dofs]
    return np.asarray(y - Z @ np.linalg.solve(S, J_nl @ y[nl_dofs]))


def stop_code(plant: Plant, q: Array, v: Array, converged: bool, divergence_limit: float,
              rub_clearance: float | None) -> tuple[int, float]:
    """The kernel's stop code of a finished step and the value that tripped it."""
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        return _ik.NON_FINITE, 0.0
    if not converged:
        return _ik.NO_CONVERGENCE, 0.0
    value = float(np.max(np.abs(plant.phys(q, plant.trans))))
    if value > divergence_limit:
        return _ik.DIVERGED, value
    seal = plant.seal
    if rub_clearance is not None and seal is not None:
        qs = plant.phys(q, seal)
        value = float(np.hypot(qs[0] - qs[4], qs[1] - qs[5]))
        if value > rub_clearance:
            return _ik.RUB, value
    return _ik.OK, value


def run_python(plant: Plant, speed: SpeedSchedule, result: SimulationResult, q: Array,
               v: Array, a: Array, h: float, n_steps: int, *, record_every: int,
               record_all: bool, divergence_limit: float, rub_clearance: float | None,
               newton_tol: float, max_newton: int, progress: bool
               ) -> tuple[int, float, float]:
    """Steps 1..n_steps of the Newmark loop, recording into ``result`` (which holds t = 0).

    Returns
    -------
    code : int
        Stop code (``kernels.newmark.OK`` when the run reached ``n_steps``).
    t, value : float
        Time of the stop (s) and the value that tripped it (m).
    """
    M = plant.model.M
    forces = plant.forces
    nl_dofs = (np.unique(np.concatenate([fo.dofs for fo in forces]))
               if forces and plant.T is None else None)
    pos = {int(d): i for i, d in enumerate(nl_dofs)} if nl_dofs is not None else {}
    c0, c1 = 1.0 / (BETA * h * h), GAMMA / (BETA * h)
    solver: LinearSolver | None = None
    theta = [0.0, 0.0]
    w = speed.speeds(0.0)
    for step in tqdm(range(1, n_steps + 1), disable=not progress, desc="Newmark", unit="step",
                     mininterval=0.5, leave=False):
        t = step * h
        w_old = w
        w, wd = speed.speeds(t), speed.accelerations(t)
        for k in range(2):
            theta[k] += 0.5 * h * (w_old[k] + w[k])
        if solver is None or not speed.constant:
            D, K_eff = plant.linear_parts(w, wd)
            solver = LinearSolver.factor(c0 * M + c1 * D + K_eff, nl_dofs)
        f_ext = plant.external(theta, w, wd)
        q_n, v_n, a_n = q, v, a
        q = q_n + h * v_n + 0.5 * h * h * a_n  # predictor (constant acceleration)
        converged = False
        for _ in range(max_newton):
            a = c0 * (q - q_n - h * v_n) - (0.5 / BETA - 1.0) * a_n
            v = v_n + h * ((1.0 - GAMMA) * a_n + GAMMA * a)
            r = f_ext - M @ a - D @ v - K_eff @ q
            dq = newton_increment(plant, solver, r, q, v, w, c1, pos)
            q = q + dq
            if not np.all(np.isfinite(q)):
                break
            if not forces or np.max(np.abs(dq)) <= newton_tol * max(np.max(np.abs(q)), 1e-12):
                converged = True
                break
        a = c0 * (q - q_n - h * v_n) - (0.5 / BETA - 1.0) * a_n
        v = v_n + h * ((1.0 - GAMMA) * a_n + GAMMA * a)
        code, value = stop_code(plant, q, v, converged, divergence_limit, rub_clearance)
        if code != _ik.OK:
            return code, t, value
        if step % record_every == 0:
            plant.record(result, t, q, v, w, record_all)
    return _ik.OK, n_steps * h, 0.0
