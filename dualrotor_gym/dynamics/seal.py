"""Inter-shaft graphite seal: load on the LP and HP seal nodes.

The model is Sec. 2.2 of the seed paper as written out in ``shared/design/seal-model.md``,
whose sign convention is the project's. In short, with ``W = wL - wH``, relative motion
``ex = xL - xH``, ``ey = yL - yH``, ``dthx = thxL - thxH``, ``dthy = thyL - thyH``:

====================  =====================================================================
compression (m)       ``dz(a) = c0 + r_s*dthx*sin a - r_s*dthy*cos a``,
                      ``c0 = -thxL*ey + thyL*ex``
pressure (N/rad)      ``p(a) = k_s/(2 pi) * max(0, z0 + dz(a))``, ``z0 = N0/k_s``
sliding (m/s)         ``vx = ex' - W*r_s*sin a + wL*ey``, ``vy = ey' + W*r_s*cos a - wL*ex``
friction (N)          ``FxL = -mu*int p*vx/|v| da``, ``FyL = -mu*int p*vy/|v| da``,
                      ``FxH = -FxL``, ``FyH = -FyL``
moments (N m)         ``MxL = -int YL*p da``, ``MyL = int XL*p da``,
                      ``MxH = int r_s*sin(a)*p da``, ``MyH = -int r_s*cos(a)*p da``,
                      ``XL = r_s*cos a - ex``, ``YL = r_s*sin a - ey``
====================  =====================================================================

``v/|v|`` is regularised as ``v/sqrt(|v|^2 + eps_v^2)``. DOFs and loads are ordered
``q = [xL, yL, thxL, thyL, xH, yH, thxH, thyH]`` (m, rad) and
``F = [FxL, FyL, MxL, MyL, FxH, FyH, MxH, MyH]`` (N, N m); both rotors spin about +z.

Options, off by default (see :class:`SealParams`): several faces, each with its normal sign
and axial offset (:class:`SealFace`), and the lateral component of the normal load on the
tilted face. Not modelled: the friction drag torque about z (no spin DOF among the eight).
Each face's contact arc is found in closed form and integrated with Gauss-Legendre or the
uniform periodic rule (details in ``_seal_kernels``).

Jacobian sign convention: ``seal_jacobian`` and ``seal_linearisation`` return ``(K_s, C_s)``
with ``dF = -K_s dq - C_s dqdot``, i.e. ``K_s = -dF/dq``, ``C_s = -dF/dqdot``: they add to the
rotor's stiffness and damping matrices as ``M q'' + (C + C_s) q' + (K + K_s) q = ...``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dualrotor_gym.errors import ParameterError, check_finite, check_positive
from dualrotor_gym.kernels import seal as _k

__all__ = [
    "SealFace",
    "SealForce",
    "SealParams",
    "kernel_args",
    "seal_jacobian",
    "seal_linearisation",
    "seal_load",
]

DOF_NAMES = ("xL", "yL", "thxL", "thyL", "xH", "yH", "thxH", "thyH")
LOAD_NAMES = ("FxL", "FyL", "MxL", "MyL", "FxH", "FyH", "MxH", "MyH")

# numba's Dispatcher stub does not describe the kernels' signatures
_load_kernel = cast(Callable[..., None], _k.seal_load_kernel)
_jacobian_kernel = cast(Callable[..., None], _k.seal_jacobian_kernel)

_N_GAUSS_RANGE = (2, 512)
_N_UNIFORM_RANGE = (4, 8192)


@dataclass(frozen=True)
class SealFace:
    """One contact face of the seal.

    Parameters
    ----------
    normal : int
        Sign of the face normal, +1 or -1. +1 is the paper's face: its compression grows
        (``dz > 0``) when the LP sealing ring moves towards +z relative to the HP graphite ring.
        -1 is the opposite face, whose compression is ``-dz``; the normal load on the LP ring
        is along ``-normal * z``.
    offset : float
        Axial position of the face relative to the LP and HP seal nodes (m, along +z). A face
        at ``d`` sees the lateral displacements ``x + d*thy``, ``y - d*thx`` of each rotor, and
        its lateral force ``(Fx, Fy)`` adds the moment ``(-d*Fy, d*Fx)`` about each node.
    """

    normal: int = 1
    offset: float = 0.0

    def __post_init__(self) -> None:
        if isinstance(self.normal, bool) or self.normal not in (1, -1):
            raise ParameterError(
                f"SealFace.normal must be +1 or -1 (sign of the face normal), got {self.normal!r}"
            )
        object.__setattr__(self, "normal", int(self.normal))
        object.__setattr__(self, "offset", check_finite("SealFace.offset", self.offset))


@dataclass(frozen=True)
class SealParams:
    """Parameters of the inter-shaft graphite seal (SI units).

    Parameters
    ----------
    k_s : float
        Total axial stiffness of the distributed spring element of one face (N/m, > 0): the
        paper's ``k_s``, twice the physical spring.
    N0 : float
        Axial preload of one face (N, >= 0); ``z0 = N0/k_s`` is the preload compression (m).
    mu : float
        Coulomb friction coefficient (-, >= 0).
    r_s : float
        Contact radius (m, > 0).
    eps_v : float
        Velocity of the friction regularisation ``v/sqrt(|v|^2 + eps_v^2)`` (m/s, > 0).
        Default 1e-4 m/s: far below the sliding speed ``|wL - wH|*r_s`` (m/s) and below the
        relative lateral velocity of a 10 um whirl at 100 rad/s (1e-3 m/s). Below ``eps_v``
        friction acts as a viscous damper of ``mu*N0/eps_v`` (N s/m), which sets the stiffness
        an integrator sees when ``wL == wH``.
    n_gauss : int
        Gauss-Legendre points (2..512) when contact is partly lost: on the contact arc when
        it spans at most half the circle, else on the gap, subtracted from the whole-circle
        rule (the same integral; Gauss-Legendre over a near-full arc converges far more
        slowly than the periodic rule, and this way the rule tends continuously to the
        full-contact one as the gap closes).
    n_uniform : int
        Points of the uniform periodic rule over the whole circle (4..8192), used when
        contact is full or the arc is longer than half the circle. The pressure is a
        first-degree trigonometric polynomial there, so the error comes from the friction
        direction ``v/|v|`` alone and falls like ``rho**n_uniform``, with ``rho`` the ratio
        of the uniform sliding ``u = (ex' + wL*ey, ey' - wL*ex)`` to the spin sliding
        ``|W|*r_s``. Defaults (24, 32): < 1e-14 relative for ``rho <= 0.3``, ~5e-10 at 0.5;
        raise both when the lateral sliding approaches the spin sliding (near ``wL == wH``;
        at exactly ``wL == wH`` the sliding is uniform and any rule is exact).
    faces : tuple of SealFace
        Contact faces; default one face of normal +1 at zero offset (the paper's model). Each
        face carries the full ``k_s`` and ``N0``. ``(normal, offset)`` pairs are accepted.
    lateral_normal_load : bool
        Add the lateral component of the normal load on the tilted LP face, ``-normal*p*n_L``
        with ``n_L = (thyL, -thxL, 1)`` (left out by the paper; default False). With it the
        normal-load part of the model is exactly the gradient of the spring energy.
    """

    k_s: float
    N0: float
    mu: float
    r_s: float
    eps_v: float = 1e-4
    n_gauss: int = 24
    n_uniform: int = 32
    faces: tuple[SealFace, ...] = (SealFace(),)
    lateral_normal_load: bool = False
    _face_sign: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    _face_offset: NDArray[np.float64] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "k_s", check_positive("SealParams.k_s (N/m)", self.k_s))
        set_(self, "N0", check_positive("SealParams.N0 (N)", self.N0, allow_zero=True))
        set_(self, "mu", check_positive("SealParams.mu", self.mu, allow_zero=True))
        set_(self, "r_s", check_positive("SealParams.r_s (m)", self.r_s))
        set_(self, "eps_v", check_positive("SealParams.eps_v (m/s)", self.eps_v))
        set_(self, "n_gauss", _check_int("SealParams.n_gauss", self.n_gauss, _N_GAUSS_RANGE))
        set_(self, "n_uniform",
             _check_int("SealParams.n_uniform", self.n_uniform, _N_UNIFORM_RANGE))
        if not isinstance(self.lateral_normal_load, (bool, np.bool_)):
            raise ParameterError(
                f"SealParams.lateral_normal_load must be True or False, "
                f"got {self.lateral_normal_load!r}"
            )
        set_(self, "lateral_normal_load", bool(self.lateral_normal_load))
        faces = self.faces
        if isinstance(faces, SealFace) or not isinstance(faces, (tuple, list)) or not faces:
            raise ParameterError(
                f"SealParams.faces must be a non-empty tuple of SealFace, got {faces!r}"
            )
        parsed = []
        for i, fc in enumerate(faces):
            if isinstance(fc, SealFace):
                parsed.append(fc)
            elif isinstance(fc, (tuple, list)) and len(fc) == 2:
                try:
                    parsed.append(SealFace(*fc))
                except ParameterError as exc:
                    raise ParameterError(f"SealParams.faces[{i}]: {exc}") from None
            else:
                raise ParameterError(
                    f"SealParams.faces[{i}] must be a SealFace or a (normal, offset) pair, "
                    f"got {fc!r}"
                )
        set_(self, "faces", tuple(parsed))
        sign = np.array([fc.normal for fc in parsed], dtype=np.float64)
        offset = np.array([fc.offset for fc in parsed], dtype=np.float64)
        sign.flags.writeable = False
        offset.flags.writeable = False
        set_(self, "_face_sign", sign)
        set_(self, "_face_offset", offset)

    @property
    def z0(self) -> float:
        """Preload compression ``N0/k_s`` (m)."""
        return self.N0 / self.k_s


def _check_int(name: str, value: object, bounds: tuple[int, int]) -> int:
    lo, hi = bounds
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    if not lo <= int(value) <= hi:
        raise ParameterError(f"{name} must be in [{lo}, {hi}], got {value!r}")
    return int(value)


@lru_cache(maxsize=16)
def _gauss_legendre(n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Gauss-Legendre nodes and weights on [-1, 1] (read-only, cached)."""
    x, w = np.polynomial.legendre.leggauss(n)
    x = np.ascontiguousarray(x, dtype=np.float64)
    w = np.ascontiguousarray(w, dtype=np.float64)
    x.flags.writeable = False
    w.flags.writeable = False
    return x, w


def _as_state(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """Validate an (8,) real finite vector and return it as float64 C-contiguous."""
    arr = np.asarray(value)
    if arr.shape != (8,):
        raise ParameterError(
            f"{name} must have shape (8,) ordered [{', '.join(DOF_NAMES)}], got shape {arr.shape}"
        )
    if arr.dtype == np.bool_ or not (
        np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)
    ):
        raise ParameterError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    bad = ~np.isfinite(arr)
    if bad.any():
        which = ", ".join(f"{DOF_NAMES[i]}={arr[i]}" for i in np.flatnonzero(bad))
        raise ParameterError(f"{name} must be finite, got {which}")
    return arr


def kernel_args(omega_lp: float, omega_hp: float, params: SealParams) -> tuple[Any, ...]:
    """The numba seal kernels' scalar and array arguments after ``q, qdot``, in order:
    speeds (rad/s), ``k_s, z0, mu, r_s, eps_v``, face signs and offsets, the lateral-load
    flag, Gauss-Legendre nodes and weights, ``n_uniform``. For callers that run the
    kernels inside their own numba code (the integrator and the environments)."""
    if not isinstance(params, SealParams):
        raise ParameterError(f"params must be a SealParams, got {type(params).__name__}")
    w_l = check_finite("omega_lp (rad/s)", omega_lp)
    w_h = check_finite("omega_hp (rad/s)", omega_hp)
    gl_x, gl_w = _gauss_legendre(params.n_gauss)
    return (w_l, w_h, params.k_s, params.z0, params.mu, params.r_s, params.eps_v,
            params._face_sign, params._face_offset, params.lateral_normal_load,
            gl_x, gl_w, params.n_uniform)


def seal_load(
    q: ArrayLike, qdot: ArrayLike, omega_lp: float, omega_hp: float, params: SealParams
) -> NDArray[np.float64]:
    """Generalised load of the seal on the LP and HP seal nodes.

    Parameters
    ----------
    q : array_like, shape (8,)
        ``[xL, yL, thxL, thyL, xH, yH, thxH, thyH]`` at the LP and HP seal nodes (m, rad).
    qdot : array_like, shape (8,)
        Time derivative of ``q`` (m/s, rad/s).
    omega_lp, omega_hp : float
        Spin speeds of the LP and HP rotors about +z (rad/s).
    params : SealParams
        Seal parameters.

    Returns
    -------
    numpy.ndarray, shape (8,)
        ``[FxL, FyL, MxL, MyL, FxH, FyH, MxH, MyH]`` (N, N m), the load acting on the nodes.

    Raises
    ------
    ParameterError
        If q or qdot is not a finite real vector of shape (8,), or a speed is not finite.
    """
    qa = _as_state("q", q)
    qda = _as_state("qdot", qdot)
    args = kernel_args(omega_lp, omega_hp, params)
    out = np.empty(8)
    _load_kernel(qa, qda, *args, out)
    return out


def seal_jacobian(
    q: ArrayLike, qdot: ArrayLike, omega_lp: float, omega_hp: float, params: SealParams
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Tangent stiffness and damping of the seal load at a state, analytically.

    The load integrals run over the contact arc, at whose ends the pressure vanishes, so
    their derivatives are the integrals of the integrand's derivatives over the same arc
    (Leibniz' rule without boundary terms); the kernel evaluates them with the same nodes
    as :func:`seal_load`. The result is the derivative of the exact load to quadrature
    accuracy (the nodes of a partial arc move with ``q``, so it is not the bitwise
    derivative of the discrete sum; the difference is of the size of the quadrature error).
    The load is C1 but not C2 where contact starts or stops being full.

    Parameters
    ----------
    q, qdot, omega_lp, omega_hp, params
        As for :func:`seal_load`.

    Returns
    -------
    K_s : numpy.ndarray, shape (8, 8)
        ``-dF/dq`` (N/m, N/rad, N m/m, N m/rad by block).
    C_s : numpy.ndarray, shape (8, 8)
        ``-dF/dqdot`` (N s/m, ...). With these, ``dF = -K_s dq - C_s dqdot``.
    """
    qa = _as_state("q", q)
    qda = _as_state("qdot", qdot)
    args = kernel_args(omega_lp, omega_hp, params)
    out = np.empty(8)
    k_s = np.empty((8, 8))
    c_s = np.empty((8, 8))
    _jacobian_kernel(qa, qda, *args, out, k_s, c_s)
    return k_s, c_s


def seal_linearisation(
    omega_lp: float, omega_hp: float, params: SealParams
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Closed-form linearisation of the seal about the centred state ``q = qdot = 0``.

    For one face of normal +1 at zero offset (the paper's model), with ``W = wL - wH``::

        kappa = mu*sign(W)*k_s*r_s/2   (N/rad)     k_th = k_s*r_s**2/2   (N m/rad)
        c     = mu*N0/(2*|W|*r_s)      (N s/m)

        FxL =  kappa*dthx - c*(ex' + wL*ey)     FxH = -FxL
        FyL =  kappa*dthy - c*(ey' - wL*ex)     FyH = -FyL
        MxL = -k_th*dthx + N0*ey                MxH = +k_th*dthx
        MyL = -k_th*dthy - N0*ex                MyH = +k_th*dthy

    A face of normal ``s = -1`` flips the sign of the ``kappa`` and ``N0`` terms (its
    compression is ``-dz``); ``lateral_normal_load`` adds ``FxL = -s*N0*thyL``,
    ``FyL = s*N0*thxL`` (and minus these on the HP); a face at offset ``d`` enters as
    ``T(d)^T K T(d)``, ``T(d)^T C T(d)`` (see :class:`SealFace`); faces add.

    ``K_lin`` is not symmetric. Its skew (circulatory) part has three sources: ``kappa``
    (friction turned by the tilt), ``c*wL`` (friction damping of the relative motion seen
    from the spinning LP ring, i.e. rotating damping, which feeds forward whirl slower than
    ``wL``), and, in the paper's model, ``N0*ey``, ``-N0*ex`` in ``MxL``, ``MyL`` without
    their symmetric partners in ``FxL``, ``FyL`` (``lateral_normal_load=True`` supplies them
    and makes that part symmetric).

    Valid while contact is full, ``r_s*|dth| + |c0| < z0`` (beyond it the tilt terms fall
    by the secant gain of ``shared/design/seal-model.md``), and for ``|W|*r_s >> eps_v``: the
    derivative of the regularised :func:`seal_load` has ``kappa`` times ``1 - e/2`` and ``c``
    times ``1 + e/2`` to first order in ``e = (eps_v/(|W|*r_s))**2``. ``c`` grows without
    bound as ``W -> 0``.

    Parameters
    ----------
    omega_lp, omega_hp : float
        Spin speeds of the LP and HP rotors about +z (rad/s); must differ.
    params : SealParams
        Seal parameters; ``N0`` must be > 0.

    Returns
    -------
    K_lin, C_lin : numpy.ndarray, shape (8, 8)
        ``dF = -K_lin q - C_lin qdot`` (same units as :func:`seal_jacobian`).

    Raises
    ------
    ParameterError
        If ``omega_lp == omega_hp`` (friction is not differentiable at zero sliding) or
        ``N0 == 0`` (the centred state is on the edge of contact loss).
    """
    if not isinstance(params, SealParams):
        raise ParameterError(f"params must be a SealParams, got {type(params).__name__}")
    w_l = check_finite("omega_lp (rad/s)", omega_lp)
    w_h = check_finite("omega_hp (rad/s)", omega_hp)
    big_w = w_l - w_h
    if big_w == 0.0:
        raise ParameterError(
            "seal_linearisation needs omega_lp != omega_hp (W = omega_lp - omega_hp != 0): "
            "Coulomb friction has no linearisation at zero sliding speed"
        )
    if params.N0 == 0.0:
        raise ParameterError(
            "seal_linearisation needs SealParams.N0 > 0: with no preload the centred state is "
            "on the edge of contact loss and the load is not differentiable there"
        )
    k_s, n0, mu, r = params.k_s, params.N0, params.mu, params.r_s
    kappa = mu * math.copysign(1.0, big_w) * k_s * r / 2.0
    k_th = k_s * r * r / 2.0
    c = mu * n0 / (2.0 * abs(big_w) * r)
    xl, yl, txl, tyl, xh, yh, txh, tyh = range(8)
    k_tot = np.zeros((8, 8))
    c_tot = np.zeros((8, 8))
    for face in params.faces:
        s = float(face.normal)
        kf = np.zeros((8, 8))  # K = -dF/dq, row = load, column = DOF
        cf = np.zeros((8, 8))
        # FxL = s*kappa*dthx - c*(ex' + wL*ey);  FyL = s*kappa*dthy - c*(ey' - wL*ex)
        kf[xl, [txl, txh]] = [-s * kappa, s * kappa]
        kf[xl, [yl, yh]] = [c * w_l, -c * w_l]
        kf[yl, [tyl, tyh]] = [-s * kappa, s * kappa]
        kf[yl, [xl, xh]] = [-c * w_l, c * w_l]
        cf[xl, [xl, xh]] = [c, -c]
        cf[yl, [yl, yh]] = [c, -c]
        # MxL = -k_th*dthx + s*N0*ey;  MyL = -k_th*dthy - s*N0*ex
        kf[txl, [txl, txh]] = [k_th, -k_th]
        kf[txl, [yl, yh]] = [-s * n0, s * n0]
        kf[tyl, [tyl, tyh]] = [k_th, -k_th]
        kf[tyl, [xl, xh]] = [s * n0, -s * n0]
        # MxH = k_th*dthx;  MyH = k_th*dthy
        kf[txh, [txl, txh]] = [-k_th, k_th]
        kf[tyh, [tyl, tyh]] = [-k_th, k_th]
        if params.lateral_normal_load:  # FxL = -s*N0*thyL, FyL = s*N0*thxL
            kf[xl, tyl] += s * n0
            kf[yl, txl] -= s * n0
        kf[[xh, yh], :] = -kf[[xl, yl], :]
        cf[[xh, yh], :] = -cf[[xl, yl], :]
        t = _offset_matrix(face.offset)
        k_tot += t.T @ kf @ t
        c_tot += t.T @ cf @ t
    return k_tot, c_tot


@dataclass(frozen=True, eq=False)
class SealForce:
    """The seal as a nonlinear force of :func:`dualrotor_gym.dynamics.integrate.simulate`.

    Parameters
    ----------
    params : SealParams
        Seal parameters.
    dofs : array_like of int, shape (8,)
        Global indices of ``[xL, yL, thxL, thyL, xH, yH, thxH, thyH]``, e.g.
        ``RotorSystem.seal_dofs()``.
    """

    params: SealParams
    dofs: NDArray[np.intp]

    def __post_init__(self) -> None:
        if not isinstance(self.params, SealParams):
            raise ParameterError(
                f"SealForce.params must be a SealParams, got {type(self.params).__name__}"
            )
        d = np.asarray(self.dofs)
        if d.shape != (8,) or not np.issubdtype(d.dtype, np.integer) or d.min() < 0 \
                or np.unique(d).size != 8:
            raise ParameterError(
                f"SealForce.dofs must be 8 distinct non-negative DOF indices, got {self.dofs!r}"
            )
        d = d.astype(np.intp)
        d.flags.writeable = False
        object.__setattr__(self, "dofs", d)

    def evaluate(self, q: ArrayLike, v: ArrayLike, lp_speed: float, hp_speed: float
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Load and tangent matrices on the 8 seal DOFs, in one kernel call.

        Parameters
        ----------
        q, v : array_like, shape (8,)
            Seal DOFs (m, rad) and their rates (m/s, rad/s), ordered as ``dofs``.
        lp_speed, hp_speed : float
            Spin speeds (rad/s).

        Returns
        -------
        F, K_s, C_s : numpy.ndarray
            As :func:`seal_load` (8,) and :func:`seal_jacobian` (8x8; ``K_s = -dF/dq``,
            ``C_s = -dF/dv``).
        """
        qa = _as_state("q", q)
        qda = _as_state("qdot", v)
        args = kernel_args(lp_speed, hp_speed, self.params)
        out = np.empty(8)
        k_s = np.empty((8, 8))
        c_s = np.empty((8, 8))
        _jacobian_kernel(qa, qda, *args, out, k_s, c_s)
        return out, k_s, c_s


def _offset_matrix(d: float) -> NDArray[np.float64]:
    """``T(d)`` with ``q_face = T(d) q``: per rotor ``x + d*thy``, ``y - d*thx``."""
    t = np.eye(8)
    for b in (0, 4):
        t[b, b + 3] = d
        t[b + 1, b + 2] = -d
    return t
