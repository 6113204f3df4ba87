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

Engines: at constant speeds with no force other than a :class:`SealForce` (or none), the
whole loop runs in a numba kernel (``_integrate_kernels``; the seal is evaluated inline by
the seal kernels, and the Newton system is solved with the precomputed inverse of the
linear effective matrix plus a rank-8 Woodbury correction); otherwise, and on request
(``engine="python"``), in the readable Python loop below. The two agree to round-off
(``tests/test_integrate.py``). Both record the seal load when a SealForce is present.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol, cast

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits
from tqdm.auto import tqdm

from dualrotor_gym.dynamics.excitation import SpeedSchedule, Unbalance, unbalance_force
from dualrotor_gym.dynamics.reduction import ReducedModel
from dualrotor_gym.dynamics.results import SimulationResult
from dualrotor_gym.dynamics.seal import DOF_NAMES as SEAL_DOF_NAMES
from dualrotor_gym.dynamics.seal import SealForce, kernel_args, seal_load
from dualrotor_gym.errors import ParameterError, check_positive
from dualrotor_gym.fe.assembly import N_DOF_NODE, RotorSystem
from dualrotor_gym.kernels import newmark as _ik

Array = NDArray[np.float64]
GAMMA, BETA = _ik.GAMMA, _ik.BETA
ENGINES = ("auto", "python", "numba")
# numba's Dispatcher stub does not describe the kernel's signature
_newmark_kernel = cast(Callable[..., tuple[int, int, int]], _ik.newmark_constant_speed)


class NonlinearForce(Protocol):
    """A force acting on a few DOFs: ``evaluate`` returns ``(F, K_nl, C_nl)`` with
    ``K_nl = -dF/dq`` and ``C_nl = -dF/dq'`` on those DOFs."""

    @property
    def dofs(self) -> NDArray[np.intp]:
        """Physical DOFs the force acts on."""
        ...

    def evaluate(self, q: Array, v: Array, lp_speed: float, hp_speed: float
                 ) -> tuple[Array, Array, Array]: ...


def recorded_dofs(system: RotorSystem) -> tuple[NDArray[np.intp], list[str]]:
    """The DOFs a simulation records and their channel names: x, y at every support
    (``"2#.x"``), then the 8 seal DOFs (``"seal.xL"`` ..., if the file marks a seal)."""
    dofs, names = [], []
    for b in system.spec.bearings:
        ix, iy = system.bearing_dofs(b.name)
        dofs += [ix, iy]
        names += [f"{b.name}.x", f"{b.name}.y"]
    if system.spec.seal is not None:
        sd = system.seal_dofs()
        dofs += list(sd)
        names += [f"seal.{n}" for n in SEAL_DOF_NAMES]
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
    engine: str = "auto",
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
    engine : {"auto", "python", "numba"}
        ``"numba"``: the compiled loop, which needs a constant speed schedule
        (``speed.constant``, zero accelerations) and no force other than one
        :class:`SealForce`; ``"python"``: the readable loop (any schedule and force);
        ``"auto"`` (default): numba where it applies, else Python. Same results to round-off.

    Returns
    -------
    SimulationResult
        With the seal load history (``seal_load``) when ``forces`` holds a SealForce.

    Raises
    ------
    ParameterError
        On an invalid argument, or ``engine="numba"`` where the kernel does not apply.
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
    if engine not in ENGINES:
        raise ParameterError(f"engine must be one of {', '.join(map(repr, ENGINES))}, "
                             f"got {engine!r}")
    why_not = _numba_unsupported(speed, forces)
    if engine == "numba" and why_not is not None:
        raise ParameterError(f"engine='numba' needs {why_not}")
    use_numba = engine != "python" and why_not is None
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

    rec_dofs, rec_names = recorded_dofs(system)
    trans = np.concatenate([np.arange(0, n_phys, N_DOF_NODE), np.arange(1, n_phys, N_DOF_NODE)])
    seal = system.seal_dofs() if system.spec.seal is not None else None
    unb = [(u, system.dof(u.rotor, u.node, "x"), 0 if u.rotor == "LP" else 1)
           for u in unbalance]
    unb_x = np.array([ix for _, ix, _ in unb], dtype=np.intp)
    seal_forces = [fo for fo in forces if isinstance(fo, SealForce)]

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
    result = SimulationResult.start(rec_names, rec_dofs, record_all, dt * record_every,
                                    record_seal_load=bool(seal_forces))

    def record(t: float) -> None:
        q_all, v_all = ((q, v) if T is None else (T @ q, T @ v)) if record_all else (None, None)
        load = None
        if seal_forces:
            load = np.zeros(8)
            for fo in seal_forces:
                load += seal_load(phys(q, fo.dofs), phys(v, fo.dofs), w[0], w[1], fo.params)
        result.append(t, phys(q, rec_dofs), phys(v, rec_dofs), w, q_all, v_all, seal_load=load)

    record(0.0)
    if use_numba:
        J_lin = c0 * M + c1 * D + K_eff
        return _run_kernel(
            result, T, M, K, D, J_lin, q, v, a, h, n_steps, w, unb,
            seal_forces[0] if seal_forces else None, seal, trans, rec_dofs,
            record_every, record_all, divergence_limit, rub_clearance, newton_tol,
            max_newton, progress, t_end)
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
        code, value = _ik.OK, 0.0
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            code = _ik.NON_FINITE
        elif not converged:
            code = _ik.NO_CONVERGENCE
        else:
            value = float(np.max(np.abs(phys(q, trans))))
            if value > divergence_limit:
                code = _ik.DIVERGED
            elif rub_clearance is not None and seal is not None:
                qs = phys(q, seal)
                value = float(np.hypot(qs[0] - qs[4], qs[1] - qs[5]))
                if value > rub_clearance:
                    code = _ik.RUB
        if code != _ik.OK:
            status, message = _stop(code, t, value, max_newton, divergence_limit, rub_clearance)
            break
        if step % record_every == 0:
            record(t)
    return result.finish(status, message, t_end)


def _numba_unsupported(speed: SpeedSchedule, forces: Sequence[NonlinearForce]) -> str | None:
    """Why the numba kernel cannot run this case (None when it can)."""
    if not speed.constant or tuple(speed.accelerations(0.0)) != (0.0, 0.0):
        return f"a constant speed schedule, got {type(speed).__name__}"
    if len(forces) > 1 or any(not isinstance(fo, SealForce) for fo in forces):
        return ("no nonlinear force other than one SealForce, got "
                f"[{', '.join(type(fo).__name__ for fo in forces)}]")
    return None


def _stop(code: int, t: float, value: float, max_newton: int, divergence_limit: float,
          rub_clearance: float | None) -> tuple[str, str]:
    """Status and message of a run stopped at time ``t`` (s) with stop code ``code``."""
    if code == _ik.NON_FINITE:
        return "diverged", f"non-finite state at t = {t:.6g} s"
    if code == _ik.NO_CONVERGENCE:
        return "diverged", f"Newton did not converge in {max_newton} iterations at t = {t:.6g} s"
    if code == _ik.DIVERGED:
        return "diverged", (f"displacement {value:.3g} m exceeds divergence_limit "
                            f"{divergence_limit:.3g} m at t = {t:.6g} s")
    assert code == _ik.RUB and rub_clearance is not None
    return "rub", (f"relative displacement {value:.3g} m at the seal exceeds the "
                   f"clearance {rub_clearance:.3g} m at t = {t:.6g} s")


def _f64(x: NDArray[np.generic]) -> Array:
    """A writeable float64 C-contiguous copy (one compiled kernel signature)."""
    return np.array(x, dtype=np.float64, order="C")


def _run_kernel(result: SimulationResult, T: Array | None, M: Array, K: Array, D: Array,
                J_lin: Array, q: Array, v: Array, a: Array, h: float, n_steps: int,
                w: tuple[float, float], unb: list[tuple[Unbalance, int, int]],
                seal_force: SealForce | None, seal: NDArray[np.intp] | None,
                trans: NDArray[np.intp], rec_dofs: NDArray[np.intp], record_every: int,
                record_all: bool, divergence_limit: float, rub_clearance: float | None,
                newton_tol: float, max_newton: int, progress: bool, t_end: float
                ) -> SimulationResult:
    """Steps 1..n_steps in the numba kernel; ``result`` holds the record of t = 0."""
    n = q.size
    use_rows = T is not None

    def addr(dofs: NDArray[np.intp]) -> tuple[NDArray[np.int64], Array]:
        """Index (full model) or basis rows (reduced) of physical DOFs."""
        idx = np.array(dofs, dtype=np.int64)
        return idx, (_f64(T[dofs]) if T is not None else np.zeros((0, n)))

    J_inv = _f64(sla.lu_solve(sla.lu_factor(J_lin), np.eye(n)))
    unb_idx, unb_rows_x = addr(np.array([ix for _, ix, _ in unb], dtype=np.intp))
    _, unb_rows_y = addr(unb_idx + 1)
    unb_mag = np.array([u.magnitude for u, _, _ in unb], dtype=np.float64)
    unb_phase = np.array([u.phase for u, _, _ in unb], dtype=np.float64)
    unb_rotor = np.array([k for _, _, k in unb], dtype=np.int64)
    if seal_force is not None:
        seal_idx, seal_rows = addr(seal_force.dofs)
        ts = seal_rows if T is not None else np.eye(n)[seal_force.dofs]
        Z = _f64(J_inv @ ts.T)
        TsZ = _f64(ts @ Z)
        # as seal.py passes them (read-only arrays): the seal kernels' compiled signature
        seal_args = kernel_args(w[0], w[1], seal_force.params)[2:]
    else:
        seal_idx, seal_rows = np.zeros(0, dtype=np.int64), np.zeros((0, n))
        Z, TsZ = np.zeros((n, 8)), np.zeros((8, 8))
        one = np.ones(1)
        one.flags.writeable = False
        seal_args = (1.0, 0.0, 0.0, 1.0, 1.0, one, one, False, one, one, 4)
    tr_idx, tr_rows = addr(trans)
    rub_on = rub_clearance is not None and seal is not None
    rub_idx, rub_rows = addr(seal) if seal is not None else addr(np.zeros(0, dtype=np.intp))
    rec_idx, rec_rows = addr(rec_dofs)
    n_max = n_steps // record_every + 1
    out_t = np.zeros(n_max)
    out_q = np.zeros((n_max, rec_dofs.size))
    out_v = np.zeros((n_max, rec_dofs.size))
    out_load = np.zeros((n_max if seal_force is not None else 0, 8))
    out_qa = np.zeros((n_max if record_all else 0, n))
    out_va = np.zeros_like(out_qa)
    first = result.finish("ok", "", t_end)  # the record of t = 0
    out_q[0], out_v[0] = first.q[0], first.v[0]
    if first.seal_load is not None and seal_force is not None:
        out_load[0] = first.seal_load[0]
    if record_all:
        out_qa[0], out_va[0] = q, v
    mats = (_f64(M), _f64(K), _f64(D), J_inv)
    state = [_f64(q), _f64(v), _f64(a), np.zeros(2)]
    info = np.zeros(1)
    chunk = max(1, -(-n_steps // 200)) if progress else n_steps
    code, stop, n_rec, done = _ik.OK, n_steps, 1, 0
    # one BLAS thread: the kernel's many small products run 2-8x slower with threads on a
    # 2-core machine (and other work keeps its own setting after the run)
    with threadpool_limits(1), tqdm(total=n_steps, disable=not progress, desc="Newmark",
                                    unit="step", mininterval=0.5, leave=False) as bar:
        while done < n_steps and code == _ik.OK:
            end = min(done + chunk, n_steps)
            code, stop, n_rec = _newmark_kernel(
                *mats, float(h), float(w[0]), float(w[1]),
                *state, done, end, use_rows,
                unb_mag, unb_phase, unb_rotor, unb_idx, unb_rows_x, unb_rows_y,
                seal_force is not None, seal_idx, seal_rows, Z, TsZ, *seal_args,
                tr_idx, tr_rows, float(divergence_limit),
                rub_on, rub_idx, rub_rows, float(rub_clearance or 0.0),
                float(newton_tol), int(max_newton), int(record_every), rec_idx, rec_rows,
                bool(record_all), n_rec, out_t, out_q, out_v, out_load, out_qa, out_va, info)
            bar.update(stop - done)
            done = end
    status, message = "ok", ""
    if code != _ik.OK:
        status, message = _stop(code, stop * h, float(info[0]), max_newton, divergence_limit,
                                rub_clearance)
    q_all = v_all = None
    if record_all:
        q_all, v_all = out_qa[:n_rec], out_va[:n_rec]
        if T is not None:
            q_all, v_all = q_all @ T.T, v_all @ T.T
    return SimulationResult.from_arrays(
        list(first.channels), first.dofs, first.dt, t=out_t[:n_rec], q=out_q[:n_rec],
        v=out_v[:n_rec], speeds=np.tile(np.array(w, dtype=np.float64), (n_rec, 1)),
        q_all=q_all, v_all=v_all,
        seal_load=out_load[:n_rec] if seal_force is not None else None,
        status=status, message=message, t_end=t_end)


def _initial(name: str, x: Array | None, n: int) -> Array:
    if x is None:
        return np.zeros(n)
    arr = np.array(x, dtype=np.float64)
    if arr.shape != (n,):
        raise ParameterError(f"{name} must have shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite")
    return arr
