"""Numba kernel of one environment step at varying rotor speeds.

Private; :class:`dualrotor_gym.envs.speed_env.SpeedPlant` calls :func:`speed_env_step` once
per control step. Within the step the speeds ramp linearly at the given rates ``wd``
(rad/s^2), and every substep solves the same equation as the Python loop of
:func:`dualrotor_gym.model.integrate.simulate` (its readable twin) at the substep's end::

    M q'' + (C + wL G_LP + wH G_HP) q' + (K + wL' G_LP + wH' G_HP) q = F_unb + F_seal + F_act

with the unbalance force ``u (w^2 cos th + w' sin th, w^2 sin th - w' cos th)`` and the
spin angles integrated by the trapezoidal rule (exact for a linear ramp).

It does not re-implement the substep: each substep forms the effective matrix
``J = 4/h^2 M + 2/h D + K_eff`` at its own speeds, inverts it, and runs one substep of the
constant-speed kernel :func:`dualrotor_gym.model._env_kernels.env_substeps` (the last one
through :func:`~dualrotor_gym.model._env_kernels.env_step`, which adds the order tracker and
the reward statistics) with

- the end speeds of the substep (gyroscopic damping, unbalance, seal sliding speeds);
- the unbalance written as one rotating force of magnitude ``u sqrt(w^4 + w'^2)`` lagging
  the spin angle by ``atan2(w', w^2)`` (the same force, exactly: the constant-speed kernel
  computes ``u_eff w^2 (cos, sin)(th + phase_eff)``);
- the spin angles pre-shifted by ``h (w_old - w_new) / 2``, so that the kernel's
  ``th += h w_new`` gives the trapezoidal ``th += h (w_old + w_new) / 2``.

Cost: one n x n inversion and two n x n products per substep, where the constant-speed
kernel precomputes them once (n = 78 for the default 60-mode reduced model: ~0.2 ms per
substep, ~850 control steps/s on a 2-core machine against ~15k at constant speed).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dualrotor_gym.model._env_kernels import BETA, GAMMA, OK, env_step, env_substeps

__all__ = ["speed_env_step"]


@njit(cache=True)
def speed_env_step(
    M, C, K, G_lp, G_hp, UxT, UyT, AT, TsT, Ts, h, w, wd,
    q, v, a, theta, g, n_sub,
    unb_mag, unb_phase, unb_rotor,
    f_act, u_cmd, lag,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton,
    sens_rows, divergence_limit, out_y, out_yd, out_seal, z, mu_track, out_res, stats, info,
):
    """One control step of ``n_sub`` substeps with speeds ramping at ``wd``; a status code.

    Parameters
    ----------
    M, C, K, G_lp, G_hp : (n, n)
        Model matrices in state coordinates (gyroscopic matrices per unit speed).
    UxT, UyT, AT, TsT : (n, n_unb), (n, n_unb), (n, n_act), (n, 8)
        Transposed basis rows of the unbalance x / y DOFs, the actuated DOFs, the seal DOFs.
    Ts : (8, n)
        Basis rows of the seal DOFs.
    h : float
        Substep, s.
    w : (2,)
        LP and HP speeds now (rad/s), updated in place (must stay nonzero).
    wd : (2,)
        Their rates over the step (rad/s^2).
    The remaining arguments are those of :func:`~dualrotor_gym.model._env_kernels.env_step`
    (state, unbalance, actuators, seal, Newton, sensors, tracker, ``stats``, ``info``).
    """
    c0 = 1.0 / (BETA * h * h)
    c1 = GAMMA / (BETA * h)
    n_unb = unb_mag.shape[0]
    mag_eff = np.empty(n_unb)
    phase_eff = np.empty(n_unb)
    code = OK
    for step in range(n_sub):
        w_lp = w[0] + h * wd[0]
        w_hp = w[1] + h * wd[1]
        D = C + w_lp * G_lp + w_hp * G_hp
        J = c0 * M + c1 * D + K + wd[0] * G_lp + wd[1] * G_hp
        Ji = np.linalg.inv(J)
        JiM = Ji @ M
        JiD = Ji @ D
        ZuxT = np.ascontiguousarray((Ji @ UxT).T)
        ZuyT = np.ascontiguousarray((Ji @ UyT).T)
        ZaT = np.ascontiguousarray((Ji @ AT).T)
        Z = Ji @ TsT
        TsZ = Ts @ Z
        ZT = np.ascontiguousarray(Z.T)
        for i in range(n_unb):
            k = unb_rotor[i]
            wk = w_lp if k == 0 else w_hp
            w2 = wk * wk
            mag_eff[i] = unb_mag[i] * math.hypot(w2, wd[k]) / w2
            phase_eff[i] = unb_phase[i] - math.atan2(wd[k], w2)
        theta[0] += 0.5 * h * (w[0] - w_lp)
        theta[1] += 0.5 * h * (w[1] - w_hp)
        if step == n_sub - 1:
            code = env_step(
                JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, h, w_lp, w_hp, q, v, a, theta, g, 1,
                mag_eff, phase_eff, unb_rotor, f_act, u_cmd, lag,
                k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w,
                n_uniform, newton_tol, max_newton, sens_rows, divergence_limit, out_y,
                out_yd, out_seal, z, mu_track, out_res, stats, info)
        else:
            code = env_substeps(
                JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, h, w_lp, w_hp, q, v, a, theta, g, 1,
                mag_eff, phase_eff, unb_rotor, f_act, u_cmd, lag,
                k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w,
                n_uniform, newton_tol, max_newton, sens_rows, divergence_limit, out_y,
                out_yd, out_seal, info)
        w[0] = w_lp
        w[1] = w_hp
        if code != OK:
            return code
    return code
