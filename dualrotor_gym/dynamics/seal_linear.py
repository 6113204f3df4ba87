"""Closed-form linearisation of the seal law about the centred state (used by the stability
analyses, the linear state space and the environments' linear models)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from dualrotor_gym.dynamics.seal_params import SealParams
from dualrotor_gym.errors import ParameterError, check_finite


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
    k_tot = np.zeros((8, 8))
    c_tot = np.zeros((8, 8))
    for face in params.faces:
        kf, cf = _face_matrices(float(face.normal), kappa, k_th, c, n0, w_l,
                                params.lateral_normal_load)
        t = _offset_matrix(face.offset)
        k_tot += t.T @ kf @ t
        c_tot += t.T @ cf @ t
    return k_tot, c_tot


def _face_matrices(s: float, kappa: float, k_th: float, c: float, n0: float, w_l: float,
                   lateral: bool) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``K = -dF/dq`` and ``C = -dF/dqdot`` of one face of normal ``s`` at zero offset.

    Parameters
    ----------
    s : float
        Face normal, +1 or -1.
    kappa, k_th, c, n0 : float
        Tilt-friction gain (N/rad), tilt stiffness (N m/rad), friction damping (N s/m) and
        preload (N), as in :func:`seal_linearisation`.
    w_l : float
        LP speed, rad/s.
    lateral : bool
        Include the lateral component of the normal load.
    """
    xl, yl, txl, tyl, xh, yh, txh, tyh = range(8)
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
    if lateral:  # FxL = -s*N0*thyL, FyL = s*N0*thxL
        kf[xl, tyl] += s * n0
        kf[yl, txl] -= s * n0
    kf[[xh, yh], :] = -kf[[xl, yl], :]
    cf[[xh, yh], :] = -cf[[xl, yl], :]
    return kf, cf


def _offset_matrix(d: float) -> NDArray[np.float64]:
    """``T(d)`` with ``q_face = T(d) q``: per rotor ``x + d*thy``, ``y - d*thx``."""
    t = np.eye(8)
    for b in (0, 4):
        t[b, b + 3] = d
        t[b + 1, b + 2] = -d
    return t
