"""The plant of the seal environments: rotor + seal + unbalance + actuators at constant speed.

:class:`SealPlant` precomputes, once per speed pair and substep, every matrix the numba
kernel :func:`dualrotor_gym.envs._kernels.step.env_step` needs, and keeps the Newmark state
``(q, v, a)`` (state coordinates: physical for the full model, modal ``eta`` for a reduced
one), the spin angles, the actuator forces and the order tracker between control steps.
Each :meth:`SealPlant.advance` is one kernel call. No Gymnasium here: the plant is plain
physics and can be driven on its own.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import Any, cast

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from dualrotor_gym.analysis.harmonic import unbalance_steady_state
from dualrotor_gym.analysis.stability import growth_rate, seal_modes
from dualrotor_gym.dynamics.excitation import Unbalance, unbalance_force
from dualrotor_gym.dynamics.reduction import ReducedModel
from dualrotor_gym.dynamics.seal import SealParams, kernel_args, seal_linearisation, seal_load
from dualrotor_gym.envs._kernels import newton as _enk
from dualrotor_gym.envs._kernels import step as _ek
from dualrotor_gym.fe.assembly import RotorSystem

Array = NDArray[np.float64]
_packed_kernel = cast(Callable[..., int], _ek.env_step_packed)
STATUS = {_ek.OK: "ok", _ek.NON_FINITE: "non-finite state",
          _ek.NO_CONVERGENCE: "Newton did not converge", _ek.DIVERGED: "divergence_limit"}
CONTACT = ("full", "partial", "lost")
CACHE_SIZE = 64  # remembered growth rates / harmonic responses per plant (SealPlant._cached)


def _f64(x: Any) -> Array:
    return np.array(x, dtype=np.float64, order="C")


def packed_views(buf: Array, n: int, n_act: int, n_s: int) -> dict[str, Array]:
    """The plant's float state arrays as views of ``buf`` (``packed_size(n, n_act, n_s)``
    entries), in :data:`~dualrotor_gym.envs._kernels.step.PACKED`'s order and shapes:
    what :func:`~dualrotor_gym.envs._kernels.step.env_step_packed` slices off it."""
    shapes = {"q": (n,), "v": (n,), "a": (n,), "theta": (2,), "g": (2, 8),
              "jac": (2, 8, 8), "jrate": (1,), "f_act": (n_act,), "u_cmd": (n_act,),
              "y": (n_s,), "yd": (n_s,), "ys": (8,), "z": (2, n_s, 2), "resid": (n_s,),
              "stats": (4,), "info": (1,)}
    out, o = {}, 0
    for k in _ek.PACKED:
        size = int(np.prod(shapes[k]))
        out[k] = buf[o:o + size].reshape(shapes[k])
        o += size
    if o != buf.size:
        raise ValueError(f"state buffer of {buf.size} entries, {o} needed")
    return out


class SealPlant:
    """Constant-speed rotor-seal dynamics stepped in control intervals.

    Parameters
    ----------
    model : RotorSystem or ReducedModel
        Full FE model or its reduced-order model; the rotor file must mark a seal.
    lp_speed, hp_speed : float
        Rotor speeds, rad/s (must differ: the seal's friction needs sliding).
    dt : float
        Newmark substep, s.
    n_sub : int
        Substeps per control step.
    actuator_dofs : sequence of int
        Physical DOFs the actuator forces act on.
    sensor_dofs : sequence of int
        Physical DOFs monitored (the observations and the reward).
    track_tau : float
        Time constant of the order tracker, s.
    divergence_limit : float
        Largest admissible |displacement| of a sensor or seal translation, m.
    newton_tol, max_newton
        Newton tolerance (relative, on the seal DOFs) and iterations allowed per substep.
    """

    def __init__(self, model: RotorSystem | ReducedModel, lp_speed: float, hp_speed: float,
                 dt: float, n_sub: int, actuator_dofs: Sequence[int],
                 sensor_dofs: Sequence[int], track_tau: float = 0.02,
                 divergence_limit: float = 0.01, newton_tol: float = 1e-10,
                 max_newton: int = 30) -> None:
        self._kargs: tuple[Callable[..., int], tuple[Any, ...]] | None = None  # _kernel_call
        self.model = model
        system = model.system if isinstance(model, ReducedModel) else model
        self.system = system
        self.w = (float(lp_speed), float(hp_speed))
        self.dt, self.n_sub = float(dt), int(n_sub)
        n_phys = system.n_dof
        self.T = model.T if isinstance(model, ReducedModel) else None
        n = model.M.shape[0]
        h = self.dt
        c0, c1 = 1.0 / (_ek.BETA * h * h), _ek.GAMMA / (_ek.BETA * h)
        self.D = _f64(model.damping(*self.w))
        J = c0 * model.M + c1 * self.D + model.K
        J_inv = sla.lu_solve(sla.lu_factor(J), np.eye(n))

        def rows(dofs: Sequence[int] | NDArray[np.intp]) -> Array:
            d = np.asarray(dofs, dtype=np.intp)
            return _f64(self.T[d] if self.T is not None else np.eye(n_phys)[d])

        self.rows = rows
        self.seal_dofs = system.seal_dofs()
        self.Ts = rows(self.seal_dofs)
        self.act_rows = rows(actuator_dofs)
        self.sens_rows = rows(sensor_dofs)
        self.J_inv = J_inv
        self.JiM, self.JiD = _f64(J_inv @ model.M), _f64(J_inv @ self.D)
        Z = _f64(J_inv @ self.Ts.T)
        self.TsZ = _f64(self.Ts @ Z)
        # the kernel's transposed layouts (see envs._kernels.step.env_substeps)
        self.ZT, self.TsT = _f64(Z.T), _f64(self.Ts.T)
        self.ZaT = _f64((J_inv @ self.act_rows.T).T)
        self.divergence_limit = float(divergence_limit)
        self.newton_tol, self.max_newton = float(newton_tol), int(max_newton)
        n_s = len(sensor_dofs)
        self.mu_track = 2.0 / (float(track_tau) / (h * self.n_sub))
        # state (allocated once; reset() fills it): q, v, a, theta, g (seal loads), Newton's
        # Jacobian cache jac / jpiv / jrate (envs._kernels.newton.seal_newton), f_act,
        # u_cmd, y, yd, ys, z (tracker phasors [rotor, channel, (re, im)]), resid, stats
        # (see envs._kernels.step.env_step), info: the float ones views of one buffer
        self._packed = np.zeros(_ek.packed_size(n, len(actuator_dofs), n_s))
        self._views = w = packed_views(self._packed, n, len(actuator_dofs), n_s)
        self.q, self.v, self.a, self.theta, self.g = w["q"], w["v"], w["a"], w["theta"], w["g"]
        self.jac, self.jrate, self.f_act, self.u_cmd = w["jac"], w["jrate"], w["f_act"], w["u_cmd"]
        self.y, self.yd, self.ys, self.z = w["y"], w["yd"], w["ys"], w["z"]
        self.resid, self.stats, self.info = w["resid"], w["stats"], w["info"]
        jac, self.jpiv, jrate = _enk.jacobian_cache()
        self.jac[...], self.jrate[...] = jac, jrate
        self.lag = 1.0
        self._cache: dict[tuple[Any, ...], Any] = {}
        self._unb_dofs: NDArray[np.intp] | None = None  # of the matrices set_unbalance made
        self.set_unbalance(())

    # ------------------------------------------------------------------ episode set-up
    def set_unbalance(self, unbalance: Sequence[Unbalance]) -> None:
        """Unbalances of the coming episode."""
        self.unbalance = tuple(unbalance)
        sysm = self.system
        ix = np.array([sysm.dof(u.rotor, u.node, "x") for u in self.unbalance], dtype=np.intp)
        n = self.q.size
        self.unb_mag = _f64([u.magnitude for u in self.unbalance])
        self.unb_phase = _f64([u.phase for u in self.unbalance])
        self.unb_rotor = np.array([0 if u.rotor == "LP" else 1 for u in self.unbalance],
                                  dtype=np.int64)
        if self._unb_dofs is not None and np.array_equal(ix, self._unb_dofs):
            return  # same DOFs as before (every episode of an env): the same matrices
        self._unb_dofs = ix
        self.unb_rows_x = self.rows(ix) if ix.size else np.zeros((0, n))
        self.unb_rows_y = self.rows(ix + 1) if ix.size else np.zeros((0, n))
        # the kernel's (J^-1 Ux')' and (J^-1 Uy')'
        self.ZuxT = _f64((self.J_inv @ self.unb_rows_x.T).T)
        self.ZuyT = _f64((self.J_inv @ self.unb_rows_y.T).T)

    def kernel_matrices(self) -> tuple[Array, ...]:
        """The matrices of :func:`~dualrotor_gym.envs._kernels.step.env_step` that depend
        only on the model, the speeds, the substep and the unbalance locations, in the
        kernel's order: ``JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT``."""
        return (self.JiM, self.JiD, self.ZuxT, self.ZuyT, self.ZaT, self.ZT, self.TsZ,
                self.TsT)

    def set_seal(self, params: SealParams) -> None:
        """Seal parameters of the coming episode."""
        self.params = params
        # writeable copies of the arrays: one compiled kernel signature, also after pickling
        self.seal_args = tuple(_f64(x) if isinstance(x, np.ndarray) else x
                               for x in kernel_args(self.w[0], self.w[1], params)[2:])

    def linear_seal_model(self) -> RotorSystem | ReducedModel:
        """The model with the seal linearised about the centred state added."""
        k_lin, c_lin = seal_linearisation(self.w[0], self.w[1], self.params)
        if self.T is None:
            from dualrotor_gym.analysis.stability import with_seal
            return with_seal(self.system, self.w[0], self.w[1], self.params)
        Ts = self.Ts
        model = cast(ReducedModel, self.model)
        return dataclasses.replace(model, K=model.K + Ts.T @ k_lin @ Ts,
                                   C=model.C + Ts.T @ c_lin @ Ts)

    def _cached(self, key: tuple[Any, ...], compute: Callable[[], Any]) -> Any:
        """``compute()``, remembered under ``key`` (which must hold everything the result
        depends on besides the plant's fixed model and substep): the same episode
        parameters give the very same result without recomputing it. At most
        ``CACHE_SIZE`` entries (oldest dropped first)."""
        cache = self._cache
        if key not in cache:
            if len(cache) >= CACHE_SIZE:
                del cache[next(iter(cache))]
            cache[key] = compute()
        return cache[key]

    def growth_rate(self) -> tuple[float, float]:
        """Largest ``Re(lambda)`` (1/s) of the seal-linearised model and its frequency (Hz).

        The full model goes through :func:`dualrotor_gym.model.stability.seal_modes` (lowest
        40 modes); a reduced one through the eigenvalues of its own seal-linearised state
        matrix (the same linearisation, projected; milliseconds instead of a second).
        Remembered per (seal parameters, speeds): fixed seal parameters pay it once.
        """
        return cast(tuple[float, float], self._cached(("growth", self.params, self.w),
                                                      self._growth_rate))

    def _growth_rate(self) -> tuple[float, float]:
        if self.T is None:
            m = seal_modes(self.system, self.w[0], self.w[1], self.params, n_modes=40)
            sigma, i = growth_rate(m)
            return sigma, float(m.frequency_hz[i])
        lam = np.linalg.eigvals(self._linear_state_matrix())
        i = int(np.argmax(lam.real))
        return float(lam[i].real), float(abs(lam[i].imag) / (2 * np.pi))

    def _linear_state_matrix(self) -> Array:
        """``A`` of ``x' = A x``, ``x = [q, q']``, of :meth:`linear_seal_model` (1/s)."""
        lin = self.linear_seal_model()
        n = lin.M.shape[0]
        Minv = np.linalg.inv(lin.M)
        return np.block([[np.zeros((n, n)), np.eye(n)],
                         [-Minv @ lin.K, -Minv @ lin.damping(*self.w)]])

    def least_stable_mode(self) -> tuple[complex, NDArray[np.complex128]]:
        """The eigenvalue ``lambda`` (1/s) of largest real part of the seal-linearised model
        and its physical mode shape (complex, ``n_dof``; displacement part, so that
        ``Re(z e^{lambda t})`` and ``Re(lambda z e^{lambda t})`` are a free motion's
        displacements and velocities). Remembered per (seal parameters, speeds)."""
        return cast(tuple[complex, NDArray[np.complex128]],
                    self._cached(("mode", self.params, self.w), self._least_stable_mode))

    def _least_stable_mode(self) -> tuple[complex, NDArray[np.complex128]]:
        A = self._linear_state_matrix()
        n = A.shape[0] // 2
        lam, vec = np.linalg.eig(A)
        i = int(np.argmax(lam.real))
        if lam[i].imag < 0:  # the conjugate pair's positive-frequency member
            j = int(np.argmin(np.abs(lam - np.conj(lam[i]))))
            i = j
        shape = vec[:n, i]
        if self.T is not None:
            shape = self.T @ shape
        # a canonical phase: the largest entry real and positive (machine-independent draw)
        k = int(np.argmax(np.abs(shape)))
        shape = shape * (abs(shape[k]) / shape[k])
        return complex(lam[i]), np.ascontiguousarray(shape)

    def steady_state(self, rotor: str | None = None) -> tuple[Array, Array]:
        """Physical (q, v) of the seal-linearised harmonic unbalance response at t = 0
        (Newmark's discrete frequency), of one rotor's unbalances or (None) of all."""
        unb = [u for u in self.unbalance if rotor is None or u.rotor == rotor]
        q, v = self._cached(("steady", self.params, self.w, tuple(unb)),
                            lambda: unbalance_steady_state(self.linear_seal_model(),
                                                           self.w[0], self.w[1], unb,
                                                           dt=self.dt))
        return q.copy(), v.copy()

    def start(self, q0: Array, v0: Array) -> None:
        """Start at physical ``q0, v0`` (t = 0): project, consistent acceleration, tracker
        phasors from the harmonic response, actuators at zero force."""
        system, T = self.system, self.T
        q = T.T @ (system.M @ q0) if T is not None else _f64(q0)
        v = T.T @ (system.M @ v0) if T is not None else _f64(v0)
        f = np.zeros(q.size)
        for u, rx, ry in zip(self.unbalance, self.unb_rows_x, self.unb_rows_y, strict=True):
            k = 0 if u.rotor == "LP" else 1
            fx, fy = unbalance_force(u, 0.0, self.w[k], 0.0)
            f += rx * fx + ry * fy
        load = seal_load(self.Ts @ q, self.Ts @ v, self.w[0], self.w[1], self.params)
        f += self.Ts.T @ load
        M = self.model.M
        self.a[:] = sla.cho_solve(sla.cho_factor(M), f - self.D @ v - self.model.K @ q)
        self.q[:], self.v[:] = q, v
        self.g[:] = load  # both rows: no extrapolation on the first substep
        self.jpiv[8] = _enk.JAC_NONE  # the first substep evaluates the seal's Jacobian
        self.theta[:] = 0.0
        self.f_act[:] = 0.0
        self.u_cmd[:] = 0.0
        self.y[:] = self.sens_rows @ q
        self.yd[:] = self.sens_rows @ v
        self.ys[:] = self.Ts @ q
        self.resid[:] = 0.0
        for k, rotor in enumerate(("LP", "HP")):
            qk, vk = self.steady_state(rotor)
            wn = 2.0 / self.dt * np.tan(0.5 * self.w[k] * self.dt)
            sq = self.sens_rows @ (T.T @ (system.M @ qk) if T is not None else qk)
            sv = self.sens_rows @ (T.T @ (system.M @ vk) if T is not None else vk)
            self.z[k, :, 0] = sq  # q = Re(Z e^{i w t}): Z = q(0) - i v(0) / wn
            self.z[k, :, 1] = -sv / wn if wn else 0.0

    # ------------------------------------------------------------------ stepping
    def advance(self) -> int:
        """One control step with the commanded forces ``self.u_cmd`` (N); a status code."""
        call = self._kargs
        if call is None:
            call = self._kargs = self._kernel_call()
        return int(call[0](*call[1]))

    def _kernel_call(self) -> tuple[Callable[..., int], tuple[Any, ...]]:
        """The kernel and its arguments, gathered once (:meth:`__setattr__` drops them
        whenever an attribute is set): :func:`~dualrotor_gym.envs._kernels.step.
        env_step_packed` with the state buffer, whose views the state attributes are."""
        return _packed_kernel, (*self.kernel_matrices(), self.sens_rows, self._packed,
                                self.jpiv, self.dt, self.w[0], self.w[1], self.n_sub,
                                self.unb_mag, self.unb_phase, self.unb_rotor, self.lag,
                                *self.seal_args, self.newton_tol, self.max_newton,
                                self.divergence_limit, self.mu_track)

    def __setattr__(self, name: str, value: Any) -> None:
        """Set an attribute; any but ``_kargs`` drops the gathered kernel arguments (the
        state arrays are written in place, so stepping keeps them). The state arrays
        (``q``, ``v``, ``a``, ...) are views of one buffer that the kernel steps: they are
        written into (``plant.q[:] = ...``), never rebound (AttributeError)."""
        views = self.__dict__.get("_views")
        if views is not None and name in views and value is not views[name]:
            raise AttributeError(f"SealPlant.{name} is a view of the plant's state buffer: "
                                 f"write into it (plant.{name}[...] = ...), do not rebind it")
        object.__setattr__(self, name, value)
        if name != "_kargs":
            object.__setattr__(self, "_kargs", None)

    def __setstate__(self, state: dict[str, Any]) -> None:
        """``copy.deepcopy`` (and unpickling): the state attributes made views of the copied
        buffer again (a copy copies each array on its own)."""
        self.__dict__.update(state)
        views = packed_views(self._packed, self.q.size, self.f_act.size, self.y.size)
        self.__dict__.update(views, _views=views, _kargs=None)

    def physical_state(self) -> tuple[Array, Array]:
        """Physical displacements and velocities now (m, rad; m/s, rad/s)."""
        if self.T is None:
            return self.q.copy(), self.v.copy()
        return self.T @ self.q, self.T @ self.v

    def contact(self) -> str:
        """Contact state of the seal faces now: "full", "partial" or "lost" (worst face)."""
        p = self.params
        code = _enk.contact_state(self.ys, p.z0, p.r_s, p._face_sign, p._face_offset)
        return CONTACT[int(code)]
