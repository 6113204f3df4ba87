"""Newmark time integration of the rotor system with nonlinear forces (the paper's method).

Equation of motion with speeds ``w_r(t)`` and accelerations ``w_r'(t)`` (rad/s, rad/s^2)::

    M q'' + (C + sum_r w_r G_r) q' + (K + sum_r w_r' G_r) q = F_unb(t) + F_nl(q, q') + F_u(t)

The ``w_r' G_r q`` term is the time derivative of the gyroscopic angular momentum
``w_r G_r q`` at varying speed (for a disk, ``d/dt (Ip w thy) = Ip w thy' + Ip w' thy``).

Scheme: Newmark average acceleration (``gamma = 1/2``, ``beta = 1/4``: implicit,
unconditionally stable, no numerical damping, period error ``(w dt)^2 / 12``). Each step
solves the nonlinear residual by Newton's method with the forces' own Jacobians; the linear
part is factorized once (constant speeds) or once per step, and the nonlinear forces enter
through a low-rank (Woodbury) correction on their few DOFs. A step has converged when the
Newton increment is below ``newton_tol`` times the largest displacement (and the run stops
with a clear status if it does not within ``max_newton`` iterations). The initial
acceleration is consistent: ``a0 = M^-1 (F(0) - D v0 - K q0)``.

The run stops early, with ``status`` saying why, never with NaN output:

- ``"diverged"``: a state is non-finite, a displacement exceeds ``divergence_limit``, or
  Newton failed;
- ``"rub"``: the LP-HP relative radial displacement at the seal exceeds ``rub_clearance``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray
from tqdm.auto import tqdm

from dualrotor_gym.errors import ParameterError, check_positive
from dualrotor_gym.model.assembly import N_DOF_NODE, RotorSystem
from dualrotor_gym.model.excitation import SpeedSchedule, Unbalance, unbalance_force
from dualrotor_gym.model.reduction import ReducedModel
from dualrotor_gym.model.results import SimulationResult

Array = NDArray[np.float64]
GAMMA, BETA = 0.5, 0.25


class NonlinearForce(Protocol):
    """A force acting on a few DOFs: ``evaluate`` returns ``(F, K_nl, C_nl)`` with
    ``K_nl = -dF/dq`` and ``C_nl = -dF/dq'`` on those DOFs."""

    @property
    def dofs(self) -> NDArray[np.intp]:
        """Physical DOFs the force acts on."""
        ...

    def evaluate(self, q: Array, v: Array, lp_speed: float, hp_speed: float
                 ) -> tuple[Array, Array, Array]: ...


def _record_dofs(system: RotorSystem) -> tuple[NDArray[np.intp], list[str]]:
    """x, y at every support, then the 8 seal DOFs (if the file marks a seal)."""
    dofs, names = [], []
    for b in system.spec.bearings:
        ix, iy = system.bearing_dofs(b.name)
        dofs += [ix, iy]
        names += [f"{b.name}.x", f"{b.name}.y"]
    if system.spec.seal is not None:
        sd = system.seal_dofs()
        dofs += list(sd)
        names += [f"seal.{n}" for n in ("xL", "yL", "thxL", "thyL", "xH", "yH", "thxH", "thyH")]
    return np.array(dofs, dtype=np.intp), names


def simulate(
    model: RotorSystem | ReducedModel,
    speed: SpeedSchedule,
    t_end: float,
    dt: float,
    *,
    unbalance: Sequence[Unbalance] = (),
    forces: Sequence[NonlinearForce] = (),
    q0: Array | None = None,
    v0: Array | None = None,
    record_every: int = 1,
    record_all: bool = False,
    divergence_limit: float = 0.01,
    rub_clearance: float | None = None,
    newton_tol: float = 1e-10,
    max_newton: int = 30,
    progress: bool = False,
) -> SimulationResult:
    """Integrate the equation of motion from ``t = 0`` to ``t_end``.

    Parameters
    ----------
    model : RotorSystem or ReducedModel
        The full finite-element model, or its reduced-order model (then every input and
        output is still physical: forces act on physical DOFs, histories are physical).
    speed : SpeedSchedule
        Rotor speeds over time (rad/s).
    t_end, dt : float
        Duration and time step, s.
    unbalance : sequence of Unbalance
    forces : sequence of NonlinearForce
        E.g. the seal force (acting on the 8 seal DOFs).
    q0, v0 : ndarray, optional
        Initial physical displacements (m, rad) and velocities (n_dof of the full system);
        zero by default. A reduced model starts from their M-orthogonal projection.
    record_every : int
        Keep every k-th step.
    record_all : bool
        Keep the full physical state (n_dof per kept step) besides the support and seal DOFs.
    divergence_limit : float
        Largest admissible translation at any node, m.
    rub_clearance : float, optional
        Radial clearance between the shafts at the seal, m (no rub check if None).
    newton_tol : float
        Newton increment tolerance relative to ``max |q|`` (dimensionless).
    max_newton : int
        Newton iterations allowed per step.
    progress : bool
        Show a progress bar.

    Returns
    -------
    SimulationResult
    """
    reduced = isinstance(model, ReducedModel)
    system = model.system if isinstance(model, ReducedModel) else model
    T = model.T if isinstance(model, ReducedModel) else None
    t_end = check_positive("t_end", t_end)
    dt = check_positive("dt", dt)
    if dt > t_end:
        raise ParameterError(f"dt must be <= t_end = {t_end:g} s, got {dt:g}")
    divergence_limit = check_positive("divergence_limit", divergence_limit)
    if rub_clearance is not None:
        rub_clearance = check_positive("rub_clearance", rub_clearance)
        if system.spec.seal is None:
            raise ParameterError("rub_clearance needs a seal node pair in the rotor file")
    if record_every < 1:
        raise ParameterError(f"record_every must be >= 1, got {record_every}")
    n_phys = system.n_dof
    q = _initial("q0", q0, n_phys)
    v = _initial("v0", v0, n_phys)
    if T is not None:  # M-orthogonal projection (T' M T = I)
        q, v = T.T @ (system.M @ q), T.T @ (system.M @ v)
    n = q.size

    row_cache: dict[bytes, Array] = {}

    def rows(dofs: NDArray[np.intp]) -> Array:
        """Rows of T for physical DOFs ``dofs`` (cached: the same few sets every step)."""
        assert T is not None
        key = np.asarray(dofs, dtype=np.intp).tobytes()
        if key not in row_cache:
            row_cache[key] = np.ascontiguousarray(T[dofs])
        return row_cache[key]

    def phys(x: Array, dofs: NDArray[np.intp]) -> Array:
        return x[dofs] if T is None else rows(dofs) @ x

    rec_dofs, rec_names = _record_dofs(system)
    trans = np.concatenate([np.arange(0, n_phys, N_DOF_NODE), np.arange(1, n_phys, N_DOF_NODE)])
    seal = system.seal_dofs() if system.spec.seal is not None else None
    unb = [(u, system.dof(u.rotor, u.node, "x"), 0 if u.rotor == "LP" else 1)
           for u in unbalance]
    unb_x = np.array([ix for _, ix, _ in unb], dtype=np.intp)

    n_steps = round(t_end / dt)
    h = dt
    M, K, C = model.M, model.K, model.C
    G_lp = model.G["LP"]
    G_hp = model.G.get("HP", np.zeros_like(G_lp))
    theta = [0.0, 0.0]

    def external(w: tuple[float, float], wd: tuple[float, float]) -> Array:
        fx = np.zeros(len(unb))
        fy = np.zeros(len(unb))
        for i, (u, _, k) in enumerate(unb):
            fx[i], fy[i] = unbalance_force(u, theta[k], w[k], wd[k])
        if T is None:
            f = np.zeros(n)
            for i, (_, ix, _) in enumerate(unb):
                f[ix] += fx[i]
                f[ix + 1] += fy[i]
            return f
        if not unb:
            return np.zeros(n)
        return np.asarray(rows(unb_x).T @ fx + rows(unb_x + 1).T @ fy)

    def linear_parts(w: tuple[float, float], wd: tuple[float, float]) -> tuple[Array, Array]:
        D = C + w[0] * G_lp + w[1] * G_hp
        K_eff = K + wd[0] * G_lp + wd[1] * G_hp if (wd[0] or wd[1]) else K
        return D, K_eff

    def nonlinear(q: Array, v: Array, w: tuple[float, float]
                  ) -> list[tuple[NDArray[np.intp], Array, Array, Array]]:
        return [(fo.dofs, *fo.evaluate(phys(q, fo.dofs), phys(v, fo.dofs), w[0], w[1]))
                for fo in forces]

    w, wd = speed.speeds(0.0), speed.accelerations(0.0)
    D, K_eff = linear_parts(w, wd)
    f_total = external(w, wd)
    for dofs, fnl, _, _ in nonlinear(q, v, w):
        if T is None:
            f_total[dofs] += fnl
        else:
            f_total += rows(dofs).T @ fnl
    a = sla.cho_solve(sla.cho_factor(M), f_total - D @ v - K_eff @ q)

    nl_dofs = (np.unique(np.concatenate([fo.dofs for fo in forces]))
               if forces and not reduced else None)
    pos = {int(d): i for i, d in enumerate(nl_dofs)} if nl_dofs is not None else {}
    c0, c1 = 1.0 / (BETA * h * h), GAMMA / (BETA * h)
    lu = None
    J_lin = np.zeros((n, n))
    Z = None
    result = SimulationResult.start(rec_names, rec_dofs, record_all, dt * record_every)

    def record(t: float) -> None:
        full = (q, v) if T is None else (T @ q, T @ v)
        result.append(t, phys(q, rec_dofs), phys(v, rec_dofs), w,
                      *(full if record_all else (None, None)))

    record(0.0)
    status, message = "ok", ""
    for step in tqdm(range(1, n_steps + 1), disable=not progress, desc="Newmark", unit="step",
                     mininterval=0.5, leave=False):
        t = step * h
        w_old = w
        w, wd = speed.speeds(t), speed.accelerations(t)
        for k in range(2):
            theta[k] += 0.5 * h * (w_old[k] + w[k])
        if lu is None or not speed.constant:
            D, K_eff = linear_parts(w, wd)
            J_lin = c0 * M + c1 * D + K_eff
            lu = sla.lu_factor(J_lin)
            Z = sla.lu_solve(lu, np.eye(n)[:, nl_dofs]) if nl_dofs is not None else None
        f_ext = external(w, wd)
        q_n, v_n, a_n = q, v, a
        q = q_n + h * v_n + 0.5 * h * h * a_n  # predictor (constant acceleration)
        converged = False
        for _ in range(max_newton):
            a = c0 * (q - q_n - h * v_n) - (0.5 / BETA - 1.0) * a_n
            v = v_n + h * ((1.0 - GAMMA) * a_n + GAMMA * a)
            r = f_ext - M @ a - D @ v - K_eff @ q
            if not forces:
                dq = sla.lu_solve(lu, r)
            elif T is not None:  # reduced: small dense Newton system
                J = J_lin.copy()
                for dofs, fnl, k_nl, c_nl in nonlinear(q, v, w):
                    Td = rows(dofs)
                    r += Td.T @ fnl
                    J += Td.T @ (k_nl + c1 * c_nl) @ Td
                dq = np.linalg.solve(J, r)
            else:  # full: LU of the linear part + Woodbury on the few nonlinear DOFs
                assert nl_dofs is not None and Z is not None
                J_nl = np.zeros((nl_dofs.size, nl_dofs.size))
                for dofs, fnl, k_nl, c_nl in nonlinear(q, v, w):
                    r[dofs] += fnl
                    ii = np.array([pos[int(d)] for d in dofs])
                    J_nl[np.ix_(ii, ii)] += k_nl + c1 * c_nl
                y = sla.lu_solve(lu, r)
                S = np.eye(nl_dofs.size) + J_nl @ Z[nl_dofs]
                dq = y - Z @ np.linalg.solve(S, J_nl @ y[nl_dofs])
            q = q + dq
            if not np.all(np.isfinite(q)):
                break
            if not forces or np.max(np.abs(dq)) <= newton_tol * max(np.max(np.abs(q)), 1e-12):
                converged = True
                break
        a = c0 * (q - q_n - h * v_n) - (0.5 / BETA - 1.0) * a_n
        v = v_n + h * ((1.0 - GAMMA) * a_n + GAMMA * a)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            status, message = "diverged", f"non-finite state at t = {t:.6g} s"
            break
        if not converged:
            status = "diverged"
            message = f"Newton did not converge in {max_newton} iterations at t = {t:.6g} s"
            break
        peak = float(np.max(np.abs(phys(q, trans))))
        if peak > divergence_limit:
            status = "diverged"
            message = (f"displacement {peak:.3g} m exceeds divergence_limit "
                       f"{divergence_limit:.3g} m at t = {t:.6g} s")
            break
        if rub_clearance is not None and seal is not None:
            qs = phys(q, seal)
            e = float(np.hypot(qs[0] - qs[4], qs[1] - qs[5]))
            if e > rub_clearance:
                status = "rub"
                message = (f"relative displacement {e:.3g} m at the seal exceeds the "
                           f"clearance {rub_clearance:.3g} m at t = {t:.6g} s")
                break
        if step % record_every == 0:
            record(t)
    return result.finish(status, message, t_end)


def _initial(name: str, x: Array | None, n: int) -> Array:
    if x is None:
        return np.zeros(n)
    arr = np.array(x, dtype=np.float64)
    if arr.shape != (n,):
        raise ParameterError(f"{name} must have shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite")
    return arr
