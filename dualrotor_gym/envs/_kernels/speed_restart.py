"""Numba kernel: the acceleration made consistent with new speed rates (one rotor).

Private; :meth:`dualrotor_gym.envs.speed_env.SpeedPlant.restart_acceleration` (the single
env) and the batched speed step (:mod:`dualrotor_gym.envs._kernels.speed_vector`, per
rotor) call :func:`restart_acceleration` when a control step's commanded rates differ from
the previous step's. It solves the equation of motion for the acceleration at the state,
speeds and spin angles now and the new rates ``wd``::

    M a = Ar' f_act + sum_u (Ux_u' Fx_u + Uy_u' Fy_u) + Ts' F_seal(Ts q, Ts v)
          - (C + wL G_LP + wH G_HP) v - (K + wL' G_LP + wH' G_HP) q

with the unbalance force ``Fx = m e (w^2 cos(th + ph) + w' sin(th + ph))``, ``Fy = m e
(w^2 sin(th + ph) - w' cos(th + ph))``. Its readable twin is ``tests/naive.py``'s
``restart_acceleration`` (the NumPy formula the single env ran before, term by term in the
same order). The matrix-vector products are BLAS ``dgemv`` calls on the same memory
layouts as NumPy's ``@`` of the twin, and the solve with ``M`` is LAPACK ``dgetrs`` on
SciPy's ``lu_factor(M)``, the call ``scipy.linalg.lu_solve`` makes: on the development
machine the kernel equals the twin bit for bit (tested), so the env's numbers did not move
when the formula left Python.

``dgetrs`` is SciPy's, bound by name (:mod:`.lapack`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from dualrotor_gym.envs._kernels.lapack import lu_solve_t
from dualrotor_gym.kernels.seal import seal_load_kernel

__all__ = ["restart_acceleration"]


@njit(cache=True)
def restart_acceleration(C, K, G_lp, G_hp, Ar, Ux, Uy, Ts, lu_t, piv1, w, wd, q, v, a, theta,
                         f_act, unb_mag, unb_phase, unb_rotor, k_s, z0, mu, r_s, eps_v,
                         face_sign, face_offset, lateral, gl_x, gl_w, n_uniform):
    """The acceleration ``a`` (n,), in place, of the module notes; LAPACK's ``info``.

    Parameters
    ----------
    C, K, G_lp, G_hp : (n, n)
        Damping, stiffness and the gyroscopic matrices per unit speed (state coordinates).
    Ar, Ux, Uy, Ts : (n_act, n), (n_unb, n), (n_unb, n), (8, n)
        Basis rows of the actuated, unbalance x / y and seal DOFs.
    lu_t, piv1 : (n, n), (n,) int32
        ``M``'s LU: the transpose of SciPy's (Fortran-order) ``lu_factor`` array, i.e. its
        memory as a C-order array, and its pivots + 1 (LAPACK's 1-based).
    w, wd : (2,)
        LP and HP speeds now (rad/s) and the new rates (rad/s^2).
    q, v, a, theta, f_act : (n,), (n,), (n,), (2,), (n_act,)
        State, spin angles (rad) and actuator forces (N) now; ``a`` is written.
    unb_mag, unb_phase, unb_rotor : (n_unb,)
        Unbalance ``m e`` (kg m), phases (rad), rotors (int64: 0 LP, 1 HP).
    k_s ... n_uniform
        The seal kernel's arguments after the speeds
        (:func:`dualrotor_gym.dynamics.seal.kernel_args`).
    """
    n = q.shape[0]
    f = np.dot(Ar.T, f_act)
    for i in range(unb_mag.shape[0]):
        k = unb_rotor[i]
        ang = theta[k] + unb_phase[i]
        c, s = np.cos(ang), np.sin(ang)
        wk, wdk = w[k], wd[k]
        fx = unb_mag[i] * (wk * wk * c + wdk * s)
        fy = unb_mag[i] * (wk * wk * s - wdk * c)
        for j in range(n):
            f[j] += Ux[i, j] * fx + Uy[i, j] * fy
    load = np.empty(8)
    seal_load_kernel(np.dot(Ts, q), np.dot(Ts, v), w[0], w[1], k_s, z0, mu, r_s, eps_v,
                     face_sign, face_offset, lateral, gl_x, gl_w, n_uniform, load)
    fs = np.dot(Ts.T, load)
    cv, glv, ghv = np.dot(C, v), np.dot(G_lp, v), np.dot(G_hp, v)
    kq, glq, ghq = np.dot(K, q), np.dot(G_lp, q), np.dot(G_hp, q)
    b = np.empty(n)
    for j in range(n):
        dv = cv[j] + w[0] * glv[j] + w[1] * ghv[j]
        kqj = kq[j] + wd[0] * glq[j] + wd[1] * ghq[j]
        b[j] = ((f[j] + fs[j]) - dv) - kqj
    info = lu_solve_t(lu_t, piv1, b, 1, False)  # M a = b with SciPy's LU of M
    for j in range(n):
        a[j] = b[j]
    return info

