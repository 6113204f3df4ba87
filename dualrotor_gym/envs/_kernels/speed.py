"""Numba kernel of one environment step at varying rotor speeds.

Private; :class:`dualrotor_gym.envs.speed_env.SpeedPlant` calls :func:`speed_env_step` once
per control step. Within the step the speeds ramp linearly at the given rates ``wd``
(rad/s^2), and every substep solves the same equation as the Python loop of
:func:`dualrotor_gym.dynamics.integrate.simulate` (its readable twin) at the substep's end::

    M q'' + (C + wL G_LP + wH G_HP) q' + (K + wL' G_LP + wH' G_HP) q = F_unb + F_seal + F_act

with the unbalance force ``u (w^2 cos th + w' sin th, w^2 sin th - w' cos th)`` and the
spin angles integrated by the trapezoidal rule (exact for a linear ramp).

Each substep forms the effective matrix ``J = 4/h^2 M + 2/h D + K_eff`` at its own speeds
(end of the substep), solves ``J [q_lin, Z] = [M alpha - D beta + F_unb + F_act, Ts']`` by
one LU factorisation (LAPACK ``gesv``; 9 right-hand sides) and hands the rest of the
substep (Newton on the 8 seal DOFs, the state update, the divergence check) to the
constant-speed kernel's :func:`~dualrotor_gym.envs._kernels.step.seal_substep` (with a
Jacobian cache of its own for the step: evaluated in the first substep, kept by the chord
iteration over the others while it serves, as the speeds change little); the order
tracker and the reward statistics follow the last substep
(:func:`~dualrotor_gym.envs._kernels.step.step_stats`), as in ``env_step``. It uses

- the end speeds of the substep (gyroscopic damping, unbalance, seal sliding speeds);
- the unbalance written as one rotating force of magnitude ``u sqrt(w^4 + w'^2)`` lagging
  the spin angle by ``atan2(w', w^2)`` (the same force, exactly: the constant-speed force
  routine computes ``u_eff w^2 (cos, sin)(th + phase_eff)``);
- the spin angles pre-shifted by ``h (w_old - w_new) / 2``, so that the routine's
  ``th += h w_new`` gives the trapezoidal ``th += h (w_old + w_new) / 2``.

With ``per_step`` (``speed_matrices="step"``, ``DualRotorSealSpeed-v3``) ``D`` and ``J``
are formed once per control step instead, at the mean of its substeps' end speeds
(``w + (n_sub + 1) / 2 h wd``: the gyroscopic terms then carry the substeps' mean speed,
off by at most ``(n_sub - 1) / 2 h |wd|`` in any substep), factorised once (LAPACK
``getrf``, :mod:`.lapack`) with ``Z = J^-1 Ts'`` and ``Ts Z`` once, and each substep solves
only ``J q_lin = M alpha - D beta + F_unb + F_act`` (``getrs``, one right-hand side). The
unbalance force, the spin angles, the seal's sliding speeds and the Newmark recurrences
keep each substep's own speeds. One factorisation a control step instead of ``n_sub``:
the step ~2.5x cheaper (docs/speed_v1.md, "v3").

Cost: one n x n LU factorisation with 9 solves per substep (~65 us for n = 78, the
default 60-mode reduced model; the constant-speed kernel precomputes ``J^-1`` products
once instead): ~1,000-2,000 control steps/s on the shared 2-core development machine.
Before, each substep inverted ``J`` and formed ``J^-1 M`` and ``J^-1 D`` (~850 steps/s
when quiet, 70-190 when loaded). The results agree with that version to ~1e-10 relative
(Newton's tolerance), and with ``simulate()`` as before (tests/test_env_speed.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dualrotor_gym.envs._kernels.lapack import lu_factor_t, lu_solve_t
from dualrotor_gym.envs._kernels.newton import jacobian_cache, seal_workspace
from dualrotor_gym.envs._kernels.step import (
    BETA,
    GAMMA,
    NON_FINITE,
    OK,
    linear_part,
    newmark_predictor,
    seal_substep,
    step_outputs,
    step_stats,
    substep_forces,
)
from dualrotor_gym.kernels.seal import needs_scratch

__all__ = ["speed_env_step"]


@njit(cache=True)
def _speed_matrices(M, C, K, G_lp, G_hp, c0, c1, w_lp, w_hp, wd, D, J):
    """``D = C + wL G_LP + wH G_HP`` and ``J = c0 M + c1 D + K + wL' G_LP + wH' G_HP`` at
    the speeds ``w_lp, w_hp`` (rad/s) and rates ``wd`` (rad/s^2), into ``D``, ``J``."""
    n = M.shape[0]
    for i in range(n):
        for j in range(n):
            d = C[i, j] + w_lp * G_lp[i, j] + w_hp * G_hp[i, j]
            D[i, j] = d
            J[i, j] = (c0 * M[i, j] + c1 * d + K[i, j] + wd[0] * G_lp[i, j]
                       + wd[1] * G_hp[i, j])


@njit(cache=True)
def _seal_columns(Ts, ZT, TsZ):
    """``TsZ = Ts Z`` (8, 8) from ``ZT = Z'`` (8, n), each entry summed over the DOFs in
    order."""
    n = Ts.shape[1]
    for i in range(8):
        for j in range(8):
            acc = 0.0
            for u in range(n):
                acc += Ts[i, u] * ZT[j, u]
            TsZ[i, j] = acc


# Long on purpose (issue 10): the substep loop of one control step at varying speed
# (matrices re-formed per substep or per step, then the seal Newton); the pieces share the
# state and the matrices, and the numbers must stay bit-identical to the hashed rollouts
# (experiments/layout_hash.py). _speed_matrices, linear_part, newmark_predictor and
# seal_substep are helpers.
@njit(cache=True)
def speed_env_step(
    M, C, K, G_lp, G_hp, Ux, Uy, Ar, TsT, Ts, h, w, wd,
    q, v, a, theta, g, n_sub, per_step,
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
    Ux, Uy, Ar : (n_unb, n), (n_unb, n), (n_act, n)
        Basis rows of the unbalance x / y DOFs and of the actuated DOFs.
    TsT, Ts : (n, 8), (8, n)
        The seal DOFs' basis rows ``Ts`` and their transpose.
    h : float
        Substep, s.
    w : (2,)
        LP and HP speeds now (rad/s), updated in place (must stay nonzero).
    wd : (2,)
        Their rates over the step (rad/s^2).
    per_step : bool
        Form and factorise the effective matrix once for the step, at the mean of the
        substeps' end speeds (see the module notes), instead of in every substep.
    The remaining arguments are those of :func:`~dualrotor_gym.envs._kernels.step.env_step`
    (state, unbalance, actuators, seal, Newton, sensors, tracker, ``stats``, ``info``).
    """
    n = q.shape[0]
    c0 = 1.0 / (BETA * h * h)
    c1 = GAMMA / (BETA * h)
    n_unb = unb_mag.shape[0]
    mag_eff = np.empty(n_unb)
    phase_eff = np.empty(n_unb)
    fx = np.empty(n_unb)
    fy = np.empty(n_unb)
    D = np.empty((n, n))
    J = np.empty((n, n))
    B = np.empty((n, 9))  # [rhs, Ts']: Ts' once (np.linalg.solve leaves B as it is)
    if not per_step:  # (the per-step path solves with J's factors, not with B)
        for i in range(n):
            for j in range(8):
                B[i, j + 1] = TsT[i, j]
    alpha = np.empty(n)
    beta = np.empty(n)
    rhs = np.empty(n)
    tmp = np.empty(n)
    q_lin = np.empty(n)
    ZT = np.empty((8, n))
    TsZ = np.empty((8, 8))
    w8, m8 = seal_workspace(needs_scratch(face_sign, face_offset, n_uniform))
    jac, jpiv, jrate = jacobian_cache()  # Newton's Jacobian kept over this step's substeps
    piv = np.empty(n, dtype=np.int32)
    if per_step:  # J's transpose in LU form, Z' = (J^-1 Ts')' and Ts Z, once for the step
        mid = 0.5 * (n_sub + 1) * h
        _speed_matrices(M, C, K, G_lp, G_hp, c0, c1, w[0] + mid * wd[0], w[1] + mid * wd[1],
                        wd, D, J)
        for j in range(8):
            for i in range(n):
                ZT[j, i] = TsT[i, j]
        if lu_factor_t(J, piv) != 0 or lu_solve_t(J, piv, ZT, 8, True) != 0:
            return NON_FINITE  # J exactly singular (never for a physical model)
        _seal_columns(Ts, ZT, TsZ)
    for _ in range(n_sub):
        w_lp = w[0] + h * wd[0]
        w_hp = w[1] + h * wd[1]
        if not per_step:
            _speed_matrices(M, C, K, G_lp, G_hp, c0, c1, w_lp, w_hp, wd, D, J)
        for i in range(n_unb):
            k = unb_rotor[i]
            wk = w_lp if k == 0 else w_hp
            w2 = wk * wk
            mag_eff[i] = unb_mag[i] * math.hypot(w2, wd[k]) / w2
            phase_eff[i] = unb_phase[i] - math.atan2(wd[k], w2)
        theta[0] += 0.5 * h * (w[0] - w_lp)
        theta[1] += 0.5 * h * (w[1] - w_hp)
        substep_forces(h, w_lp, w_hp, theta, mag_eff, phase_eff, unb_rotor, fx, fy, f_act,
                       u_cmd, lag)
        newmark_predictor(h, q, v, a, alpha, beta)
        linear_part(M, D, Ux, Uy, Ar, alpha, beta, fx, fy, f_act, rhs, tmp)
        if per_step:
            lu_solve_t(J, piv, rhs, 1, True)  # (info 0: J's factors passed above)
            for i in range(n):
                q_lin[i] = rhs[i]
        else:
            for i in range(n):
                B[i, 0] = rhs[i]
            X = np.linalg.solve(J, B)
            for i in range(n):
                q_lin[i] = X[i, 0]
                for j in range(8):
                    ZT[j, i] = X[i, j + 1]
            _seal_columns(Ts, ZT, TsZ)
        code = seal_substep(
            q_lin, alpha, beta, ZT, TsZ, TsT, c0, c1, w_lp, w_hp, q, v, a, g,
            k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
            newton_tol, max_newton, sens_rows, divergence_limit, out_y, info, w8, m8, jac, jpiv,
            jrate)
        w[0] = w_lp
        w[1] = w_hp
        if code != OK:
            return code
    step_outputs(sens_rows, v, w8, out_yd, out_seal)
    step_stats(out_y, theta, z, mu_track, out_res, out_seal, z0, r_s, face_sign, face_offset,
               stats)
    return OK
