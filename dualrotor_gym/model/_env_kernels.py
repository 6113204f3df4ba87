"""Numba kernel of one environment step: k Newmark substeps with seal, unbalance and actuators.

Private; the environments in :mod:`dualrotor_gym.envs` precompute every matrix and call
:func:`env_step` once per control step. The scheme is the average-acceleration Newmark of
``integrate.py`` / ``_integrate_kernels.newmark_constant_speed`` at constant speeds, with
the same unbalance force, the same seal kernels and the same status codes, plus a force on
a few physical DOFs (the actuators) held constant over each substep. Divergence is checked
on the monitored DOFs and the seal's translations only (every node would cost a product
with all translational rows per substep); the caller checks rub.

It solves each step's Newton system differently (same solution, to Newton's tolerance):
writing the Newmark updates as ``a = c0 q - alpha_n`` and ``v = c1 q + beta_n``, the step
equation is::

    J q = f + M alpha_n - D beta_n + Ts' F(Ts q, Ts v),       J = c0 M + c1 D + K

so ``q = q_lin + Z g`` with ``q_lin = J^-1 (f + M alpha_n - D beta_n)``, ``Z = J^-1 Ts'``
and ``g`` the seal load at the solution. Newton runs on the 8 seal DOFs ``y = Ts q`` only
(``y = Ts q_lin + TsZ F(y, c1 y + Ts beta_n)``), starting from the seal load extrapolated
from the two previous substeps, so the n-dimensional work is a few matrix-vector products
per substep (``J^-1 M``, ``J^-1 D`` and ``J^-1`` times the load rows are precomputed) and
Newton's iterations cost one seal evaluation plus an 8x8 solve each. The seal's Jacobian
and the LU factors of the 8x8 Newton matrix are kept from substep to substep and from
step to step (a chord method, :func:`seal_newton`; the caller holds the cache), and the
iteration stops when the increment, or the error it leaves by the contraction rate
measured on the kept Jacobian, is within Newton's tolerance. Over full contact the load
is nearly affine in the seal DOFs (rate ~1e-12): one Jacobian serves a whole episode and
a substep costs one load evaluation. When the kept Jacobian does not converge within a
few iterations the substep restarts with a fresh one, the iteration of a fresh Jacobian
every substep.

Cost (default 60-mode reduced model, n = 78, 5 substeps a step, full contact; measured on
the 2-core development machine): per substep one seal load (~0.6 us), two n x n BLAS
products (~1.7 us: memory-bound, each matrix read once per substep) and a few thin
products and loops (~1.5 us); ~26 us per control step in all (~36 us with a fresh
Jacobian and two loads per substep, before the chord). The vector env's kernel
(``_env_vector_kernels``) forms the two products for 8 rotors at once (~0.5 us per rotor)
and is otherwise this one. The thin products run over transposed, contiguous layouts
(``ZT``, ``TsT``, ...; column order, so every sum is formed in the order of the plain row
loops ``_gemv``: the same result bit for bit) and the 8x8 factorisation is
``_integrate_kernels.lu_small`` (bit for bit the integrator's elimination).

A substep is :func:`substep_forces`, :func:`newmark_predictor`, :func:`linear_part` (the
seal-free solution ``q_lin``) and :func:`seal_substep` (Newton, state update, divergence
check; its Newton part is :func:`seal_newton`); :func:`step_outputs` and
:func:`step_stats` close a control step. The varying-speed kernel (``_env_speed_kernels``)
uses the same pieces with its own ``q_lin``.

All arrays are float64 C-contiguous and writeable (``rows`` are dense basis rows, also for
the full model, where they are rows of the identity); scalars are float64, int64 or bool.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dualrotor_gym.model._integrate_kernels import (
    BETA,
    DIVERGED,
    GAMMA,
    NO_CONVERGENCE,
    NON_FINITE,
    OK,
    _all_finite,
    lu_small,
    lu_solve_small,
)
from dualrotor_gym.model._seal_kernels import seal_jacobian_kernel, seal_load_kernel

__all__ = ["BETA", "DIVERGED", "GAMMA", "JAC_FRESH", "JAC_KEPT", "JAC_NONE", "NON_FINITE",
           "NO_CONVERGENCE", "OK", "contact_state", "env_step", "env_substeps",
           "jacobian_cache", "linear_part", "newmark_predictor", "seal_newton", "seal_substep",
           "seal_workspace", "step_outputs", "step_stats", "substep_forces", "track_orders"]


@njit(cache=True)
def _gemv(A, x, out, add):
    """``out = A @ x`` (or ``out += A @ x`` with ``add``) as plain loops: for the thin
    matrices here (8 x n, n x 8, n x n_act) cheaper than a BLAS call. Every ``out[i]`` is
    summed along ``j`` in order; four rows at a time (four independent sums in registers,
    each in that order: the same results as one row at a time)."""
    m = A.shape[0]
    i = 0
    while i + 4 <= m:
        a0 = out[i] if add else 0.0
        a1 = out[i + 1] if add else 0.0
        a2 = out[i + 2] if add else 0.0
        a3 = out[i + 3] if add else 0.0
        for j in range(A.shape[1]):
            xj = x[j]
            a0 += A[i, j] * xj
            a1 += A[i + 1, j] * xj
            a2 += A[i + 2, j] * xj
            a3 += A[i + 3, j] * xj
        out[i], out[i + 1], out[i + 2], out[i + 3] = a0, a1, a2, a3
        i += 4
    for r in range(i, m):
        acc = out[r] if add else 0.0
        for j in range(A.shape[1]):
            acc += A[r, j] * x[j]
        out[r] = acc


@njit(cache=True)
def _add_cols(AT, x, out):
    """``out += A @ x`` with ``AT = A'`` (m, k): column by column, so the inner loop runs
    along a contiguous row of ``AT`` (vectorised) while every ``out[i]`` receives its terms
    in the order of ``_gemv`` with ``add``: the same result, bit for bit."""
    for u in range(AT.shape[0]):
        xu = x[u]
        for i in range(AT.shape[1]):
            out[i] += AT[u, i] * xu


@njit(cache=True)
def _seal_rows(TsT, x1, x2, out1, out2):
    """``out1 = Ts @ x1`` and ``out2 = Ts @ x2`` for the 8 seal rows, ``TsT = Ts'`` (n, 8):
    one pass over ``TsT`` with the 16 sums in registers, each summed in ``_gemv``'s order
    (bit for bit its result)."""
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = 0.0
    b0 = b1 = b2 = b3 = b4 = b5 = b6 = b7 = 0.0
    for j in range(TsT.shape[0]):
        u = x1[j]
        w = x2[j]
        a0 += TsT[j, 0] * u
        a1 += TsT[j, 1] * u
        a2 += TsT[j, 2] * u
        a3 += TsT[j, 3] * u
        a4 += TsT[j, 4] * u
        a5 += TsT[j, 5] * u
        a6 += TsT[j, 6] * u
        a7 += TsT[j, 7] * u
        b0 += TsT[j, 0] * w
        b1 += TsT[j, 1] * w
        b2 += TsT[j, 2] * w
        b3 += TsT[j, 3] * w
        b4 += TsT[j, 4] * w
        b5 += TsT[j, 5] * w
        b6 += TsT[j, 6] * w
        b7 += TsT[j, 7] * w
    out1[0], out1[1], out1[2], out1[3] = a0, a1, a2, a3
    out1[4], out1[5], out1[6], out1[7] = a4, a5, a6, a7
    out2[0], out2[1], out2[2], out2[3] = b0, b1, b2, b3
    out2[4], out2[5], out2[6], out2[7] = b4, b5, b6, b7


@njit(cache=True)
def env_substeps(
    JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, h, w_lp, w_hp,
    q, v, a, theta, g, jac, jpiv, jrate, n_sub,
    unb_mag, unb_phase, unb_rotor,
    f_act, u_cmd, lag,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton,
    sens_rows, divergence_limit, out_y, out_yd, out_seal, info,
):
    """Run ``n_sub`` Newmark substeps in place; returns a status code (``OK``, ...).

    Parameters
    ----------
    JiM, JiD : (n, n)
        ``J^-1 M`` and ``J^-1 D``, ``J = 4/h^2 M + 2/h D + K``, ``D = C + wL G_LP + wH G_HP``.
    ZuxT, ZuyT : (n_unb, n)
        Transposes of ``J^-1`` times the transposed basis rows of the unbalance x and y
        DOFs (``(J^-1 Ux')'``).
    ZaT : (n_act, n)
        Transpose of ``J^-1`` times the transposed basis rows of the actuated DOFs.
    ZT, TsZ, TsT : (8, n), (8, 8), (n, 8)
        ``(J^-1 Ts')'``, ``Ts J^-1 Ts'`` and ``Ts'``, with ``Ts`` the seal DOFs' basis rows.
        (Transposed layouts: the products run along contiguous rows.)
    h, w_lp, w_hp : float
        Substep (s) and rotor speeds (rad/s).
    q, v, a : (n,)
        State (m, m/s, m/s^2 in state coordinates), updated in place.
    theta : (2,)
        Spin angles of the LP and HP rotors (rad), updated in place.
    g : (2, 8)
        Seal load at the current and the previous substep (N, N m), extrapolated for
        Newton's starting guess; updated in place.
    jac, jpiv, jrate : (2, 8, 8), (11,) int64, (1,)
        Newton's Jacobian cache (:func:`seal_newton`), updated in place; from
        :func:`jacobian_cache` at an episode's start.
    n_sub : int
        Number of substeps.
    unb_mag, unb_phase, unb_rotor : (n_unb,)
        Unbalances: ``m*e`` (kg m), phase (rad), rotor (0 LP, 1 HP).
    f_act, u_cmd : (n_act,)
        Actuator forces now (N; updated in place) and commanded (N).
    lag : float
        Fraction of ``u_cmd - f_act`` the actuator closes per substep before the substep
        (1: no lag; ``1 - exp(-h / tau)`` for a first-order lag of time constant ``tau``);
        the force is then held over the substep.
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform
        Seal parameters, as for ``_seal_kernels.seal_jacobian_kernel``.
    newton_tol, max_newton
        Newton stops when the increment of the seal DOFs is at most ``newton_tol`` times
        their largest magnitude; ``max_newton`` iterations allowed.
    sens_rows : (n_s, n)
        Basis rows of the monitored physical DOFs (the sensors).
    divergence_limit : float
        Largest admissible magnitude of a monitored DOF (m).
    out_y, out_yd : (n_s,)
        Monitored DOFs and their rates after the last substep run.
    out_seal : (8,)
        The seal DOFs after the last substep run.
    info : (1,)
        The offending value when stopping on divergence (m).
    """
    n = q.shape[0]
    c0 = 1.0 / (BETA * h * h)
    c1 = GAMMA / (BETA * h)
    alpha = np.empty(n)
    beta = np.empty(n)
    q_lin = np.empty(n)
    tmp = np.empty(n)
    fx = np.empty(unb_mag.shape[0])
    fy = np.empty(unb_mag.shape[0])
    w8, m8 = seal_workspace()
    for _ in range(n_sub):
        substep_forces(h, w_lp, w_hp, theta, unb_mag, unb_phase, unb_rotor, fx, fy, f_act,
                       u_cmd, lag)
        newmark_predictor(h, q, v, a, alpha, beta)
        linear_part(JiM, JiD, ZuxT, ZuyT, ZaT, alpha, beta, fx, fy, f_act, q_lin, tmp)
        code = seal_substep(
            q_lin, alpha, beta, ZT, TsZ, TsT, c0, c1, w_lp, w_hp, q, v, a, g,
            k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
            newton_tol, max_newton, sens_rows, divergence_limit, out_y, info, w8, m8, jac, jpiv,
            jrate)
        if code != OK:
            return code
    step_outputs(sens_rows, q, v, w8, out_y, out_yd, out_seal)
    return OK


@njit(cache=True)
def seal_workspace():
    """Workspace ``(w8, m8)`` of :func:`seal_newton`."""
    return np.empty((7, 8)), np.empty((2, 8, 8))


@njit(cache=True)
def jacobian_cache():
    """An empty Jacobian cache ``(jac, jpiv, jrate)`` of :func:`seal_newton` (``JAC_NONE``)."""
    jpiv = np.zeros(11, dtype=np.int64)
    jpiv[8] = JAC_NONE
    return np.zeros((2, 8, 8)), jpiv, np.ones(1)


@njit(cache=True)
def step_outputs(sens_rows, q, v, w8, out_y, out_yd, out_seal):
    """After the last substep: monitored DOFs and rates into ``out_y, out_yd``, the seal
    DOFs (``w8[0]`` of :func:`seal_substep`) into ``out_seal``."""
    _gemv(sens_rows, q, out_y, False)
    _gemv(sens_rows, v, out_yd, False)
    for i in range(8):
        out_seal[i] = w8[0, i]


@njit(cache=True)
def substep_forces(h, w_lp, w_hp, theta, unb_mag, unb_phase, unb_rotor, fx, fy, f_act,
                   u_cmd, lag):
    """Start of a substep: spin angles ``theta += h w`` (rad), the unbalance forces at the
    substep's end into ``fx, fy`` (N), the actuator forces moved by the lag (N)."""
    w = (w_lp, w_hp)
    for k in range(2):
        theta[k] += h * w[k]
    for i in range(unb_mag.shape[0]):
        wk = w[unb_rotor[i]]
        ang = theta[unb_rotor[i]] + unb_phase[i]
        fx[i] = unb_mag[i] * wk * wk * math.cos(ang)
        fy[i] = unb_mag[i] * wk * wk * math.sin(ang)
    for i in range(f_act.shape[0]):
        f_act[i] += lag * (u_cmd[i] - f_act[i])


@njit(cache=True)
def linear_part(A, B, Px, Py, Pa, alpha, beta, fx, fy, f_act, out, tmp):
    """``out = A alpha - B beta + Px' fx + Py' fy + Pa' f_act`` (``tmp``: workspace (n,)):
    ``q_lin`` with ``A, B = J^-1 M, J^-1 D`` and the ``J^-1``-weighted load rows, or the
    right-hand side of the step equation with ``A, B = M, D`` and the load rows."""
    np.dot(A, alpha, out)
    np.dot(B, beta, tmp)
    for j in range(out.shape[0]):
        out[j] -= tmp[j]
    _add_cols(Px, fx, out)
    _add_cols(Py, fy, out)
    _add_cols(Pa, f_act, out)


@njit(cache=True)
def newmark_predictor(h, q, v, a, alpha, beta):
    """``alpha, beta`` of the Newmark updates ``a' = c0 q' - alpha``, ``v' = c1 q' + beta``."""
    c0 = 1.0 / (BETA * h * h)
    ka = 0.5 / BETA - 1.0
    for j in range(q.shape[0]):
        alpha[j] = c0 * (q[j] + h * v[j]) + ka * a[j]
        beta[j] = v[j] + h * (1.0 - GAMMA) * a[j] - h * GAMMA * alpha[j]


# Newton's Jacobian cache (``jpiv[8]``): none yet / evaluated in this substep / kept from an
# earlier substep (see :func:`seal_newton`)
JAC_NONE, JAC_FRESH, JAC_KEPT = 0, 1, 2
KEPT_ITERATIONS = 3  # iterations allowed on a kept Jacobian before restarting with a fresh one
RATE_SUBSTEPS = 8  # substeps accepted on one measured contraction rate before measuring again


@njit(cache=True)
def seal_substep(
    q_lin, alpha, beta, ZT, TsZ, TsT, c0, c1, w_lp, w_hp, q, v, a, g,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton, sens_rows, divergence_limit, out_y, info, w8, m8, jac, jpiv, jrate,
):
    """The seal part of one substep, given its linear solution ``q_lin`` (without the seal
    load): the seal rows ``Ts q_lin`` and ``Ts beta``, then :func:`seal_newton`; a status
    code. ``TsT = Ts'`` (n, 8); the other arguments are :func:`seal_newton`'s."""
    _seal_rows(TsT, q_lin, beta, w8[1], w8[2])
    return seal_newton(
        q_lin, alpha, beta, ZT, TsZ, c0, c1, w_lp, w_hp, q, v, a, g,
        k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
        newton_tol, max_newton, sens_rows, divergence_limit, out_y, info, w8, m8, jac, jpiv, jrate)


@njit(cache=True)
def seal_newton(
    q_lin, alpha, beta, ZT, TsZ, c0, c1, w_lp, w_hp, q, v, a, g,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton, sens_rows, divergence_limit, out_y, info, w8, m8, jac, jpiv, jrate,
):
    """Newton on the seal DOFs given ``q_lin`` and the seal rows ``ys = Ts q_lin``,
    ``sb = Ts beta`` (in ``w8[1]``, ``w8[2]``), the new state ``q, v, a`` (in place), the
    monitored DOFs into ``out_y`` and the divergence check; a status code.

    ``ZT, TsZ``, ``c0 = 1/(beta h^2)``, ``c1 = gamma/(beta h)``: as for
    :func:`env_substeps`; ``g`` (2, 8): the seal loads of the two previous substeps
    (extrapolated for the starting guess, updated in place). ``w8`` (7, 8) and ``m8``
    (2, 8, 8): workspace (:func:`seal_workspace`); ``w8[0]`` holds the seal DOFs afterwards.

    ``jac`` (2, 8, 8), ``jpiv`` (11,) int64 and ``jrate`` (1,) are Newton's cache, kept by
    the caller between substeps and control steps (:func:`jacobian_cache` at an episode's
    start): the seal's load Jacobian ``J_nl = K_nl + c1 C_nl`` and the LU factors of
    ``I + TsZ J_nl`` (``jac``) with their pivots (``jpiv[:8]``); in ``jpiv[8]``
    ``JAC_NONE`` (nothing yet), ``JAC_FRESH`` or ``JAC_KEPT``; the contraction rate last
    measured on the kept Jacobian (``jrate[0]``; 1 while unknown), the contact state
    (:func:`contact_state`) where it was measured (``jpiv[9]``) and the substeps accepted
    on it since (``jpiv[10]``).

    The iteration is a chord method: it runs on the kept Jacobian (one load evaluation per
    iteration) as long as that converges within ``KEPT_ITERATIONS`` iterations, steadily
    and finitely; otherwise it restarts from the starting guess with the Jacobian evaluated
    there, the iteration of a fresh Jacobian every substep (kept for the substep's remaining
    iterations). Over full contact the load is nearly affine in the seal DOFs and one
    Jacobian serves many substeps.

    Convergence: the increment ``dy`` is at most ``newton_tol`` times the largest seal DOF,
    or, after the first iteration on a kept Jacobian, the error that remains by the
    measured rate ``rho``, ``rho / (1 - rho) |dy|`` (the standard estimate for a linearly
    convergent iteration, as in SUNDIALS' Newton test) is. The rate is the ratio of the
    second increment to the first in the last substep that ran two iterations on this
    Jacobian; it is trusted for ``RATE_SUBSTEPS`` substeps and only in the contact state
    it was measured in, then measured again; a new Jacobian forgets it. Over full contact
    it is ~1e-12 (the second iteration's increment is round-off), so a substep costs one
    load evaluation; over partial contact ~3e-3, too slow to stop after one iteration.
    """
    y, ys, sb, vs, fnl, res, y0 = w8[0], w8[1], w8[2], w8[3], w8[4], w8[5], w8[6]
    k_nl, c_nl = m8[0], m8[1]
    J_nl, S0 = jac[0], jac[1]
    piv = jpiv[:8]
    n = q.shape[0]
    for i in range(8):  # starting guess: the load extrapolated linearly in time
        gg = g[0, i]
        g[0, i] = 2.0 * gg - g[1, i]
        g[1, i] = gg
    for i in range(8):
        y0[i] = ys[i]
    _gemv(TsZ, g[0], y0, True)
    for i in range(8):
        y[i] = y0[i]
    if jpiv[8] == JAC_FRESH:
        jpiv[8] = JAC_KEPT
    converged = False
    dy_prev = math.inf
    dy_first = 0.0
    kept_its = 0  # iterations on a kept Jacobian (at most KEPT_ITERATIONS)
    fresh_its = 0  # iterations on a fresh one (at most max_newton)
    while True:
        for i in range(8):
            vs[i] = c1 * y[i] + sb[i]
        if jpiv[8] == JAC_NONE:  # Jacobian at this iterate, kept from now on (chord)
            seal_jacobian_kernel(y, vs, w_lp, w_hp, k_s, z0, mu, r_s, eps_v, face_sign,
                                 face_offset, lateral, gl_x, gl_w, n_uniform, fnl, k_nl,
                                 c_nl)
            # dR/dy = I + TsZ J_nl,  J_nl = K_nl + c1 C_nl
            for i in range(8):
                for j in range(8):
                    J_nl[i, j] = k_nl[i, j] + c1 * c_nl[i, j]
            _newton_matrix(TsZ, J_nl, S0)
            lu_small(S0, piv)
            jpiv[8] = JAC_FRESH
            jrate[0] = 1.0  # the rate of the new Jacobian is not known yet
            jpiv[10] = RATE_SUBSTEPS
        else:
            seal_load_kernel(y, vs, w_lp, w_hp, k_s, z0, mu, r_s, eps_v, face_sign,
                             face_offset, lateral, gl_x, gl_w, n_uniform, fnl)
        # R(y) = y - ys - TsZ F
        for i in range(8):
            acc = y[i] - ys[i]
            for j in range(8):
                acc -= TsZ[i, j] * fnl[j]
            res[i] = -acc
        lu_solve_small(S0, piv, res)  # res: the increment dy
        dy_max = 0.0
        y_max = 0.0
        for i in range(8):
            y[i] += res[i]
            dy_max = max(dy_max, abs(res[i]))
            y_max = max(y_max, abs(y[i]))
        # load at the new y to first order (the error is of second order in dy)
        for i in range(8):
            acc = fnl[i]
            for j in range(8):
                acc -= J_nl[i, j] * res[j]
            g[0, i] = acc
        finite = _all_finite(y)
        done = finite and dy_max <= newton_tol * max(y_max, 1e-12)
        if jpiv[8] == JAC_KEPT:
            kept_its += 1
            tol = newton_tol * max(y_max, 1e-12)
            rho = jrate[0]
            if (kept_its == 1 and not done and finite and jpiv[10] < RATE_SUBSTEPS
                    and rho < 1.0 and rho * dy_max <= (1.0 - rho) * tol
                    and contact_state(y, z0, r_s, face_sign, face_offset) == jpiv[9]):
                done = True  # converged by the measured rate
                jpiv[10] += 1
            elif kept_its == 1:
                dy_first = dy_max
            elif kept_its == 2:  # measure the rate
                jrate[0] = dy_max / dy_first if dy_first > 0.0 else 0.0
                jpiv[9] = contact_state(y, z0, r_s, face_sign, face_offset)
                jpiv[10] = 0
            if not done and (not finite or dy_max > 0.5 * dy_prev
                             or kept_its == KEPT_ITERATIONS):
                # the kept Jacobian does not serve: restart at the guess with a fresh one
                jpiv[8] = JAC_NONE
                for i in range(8):
                    y[i] = y0[i]
                continue
        else:
            fresh_its += 1
        if done:
            converged = True
            break
        if not finite or fresh_its >= max_newton:
            break
        dy_prev = dy_max
    _add_cols(ZT, g[0], q_lin)
    for j in range(n):
        q[j] = q_lin[j]
        a[j] = c0 * q[j] - alpha[j]
        v[j] = c1 * q[j] + beta[j]
    if not (_all_finite(q) and _all_finite(v)):
        return NON_FINITE
    if not converged:
        return NO_CONVERGENCE
    _gemv(sens_rows, q, out_y, False)
    peak = 0.0
    for i in range(out_y.shape[0]):
        peak = max(peak, abs(out_y[i]))
    for i in range(8):
        if i % 4 < 2:
            peak = max(peak, abs(y[i]))
    if peak > divergence_limit:
        info[0] = peak
        return DIVERGED
    return OK


@njit(cache=True)
def _newton_matrix(TsZ, J_nl, S0):
    """``S0 = I + TsZ J_nl`` (8x8), each entry summed over ``u`` in order (in registers)."""
    for i in range(8):
        s0 = 1.0 if i == 0 else 0.0
        s1 = 1.0 if i == 1 else 0.0
        s2 = 1.0 if i == 2 else 0.0
        s3 = 1.0 if i == 3 else 0.0
        s4 = 1.0 if i == 4 else 0.0
        s5 = 1.0 if i == 5 else 0.0
        s6 = 1.0 if i == 6 else 0.0
        s7 = 1.0 if i == 7 else 0.0
        for u in range(8):
            t = TsZ[i, u]
            s0 += t * J_nl[u, 0]
            s1 += t * J_nl[u, 1]
            s2 += t * J_nl[u, 2]
            s3 += t * J_nl[u, 3]
            s4 += t * J_nl[u, 4]
            s5 += t * J_nl[u, 5]
            s6 += t * J_nl[u, 6]
            s7 += t * J_nl[u, 7]
        S0[i, 0], S0[i, 1], S0[i, 2], S0[i, 3] = s0, s1, s2, s3
        S0[i, 4], S0[i, 5], S0[i, 6], S0[i, 7] = s4, s5, s6, s7


@njit(cache=True)
def track_orders(y, theta, z, mu, out_res):
    """One update of the 1x LP / 1x HP order tracker; the residual into ``out_res``.

    Per channel ``c`` the synchronous part is ``s = sum_k Re(z_k e^{i theta_k})``
    (``z[k, c] = (re, im)``, k = 0 LP, 1 HP); the residual ``e = y - s`` is written out and
    each phasor moves by ``mu * e * e^{-i theta_k}`` (least-mean-squares on the regressors
    ``cos, -sin``: an adaptive notch at each order, time constant ``2 / mu`` samples, exact
    at convergence for pure tones, and non-synchronous content passes into ``e``).
    """
    c_l = math.cos(theta[0])
    s_l = math.sin(theta[0])
    c_h = math.cos(theta[1])
    s_h = math.sin(theta[1])
    for c in range(y.shape[0]):
        s = z[0, c, 0] * c_l - z[0, c, 1] * s_l + z[1, c, 0] * c_h - z[1, c, 1] * s_h
        e = y[c] - s
        out_res[c] = e
        z[0, c, 0] += mu * e * c_l
        z[0, c, 1] -= mu * e * s_l
        z[1, c, 0] += mu * e * c_h
        z[1, c, 1] -= mu * e * s_h


@njit(cache=True)
def contact_state(y, z0, r_s, face_sign, face_offset):
    """Worst contact state over the faces at seal DOFs ``y``: 0 full, 1 partial, 2 lost."""
    worst = 0
    for i in range(face_sign.shape[0]):
        d = face_offset[i]
        ex = (y[0] + d * y[3]) - (y[4] + d * y[7])
        ey = (y[1] - d * y[2]) - (y[5] - d * y[6])
        c0 = -y[2] * ey + y[3] * ex
        R = r_s * math.hypot(y[2] - y[6], y[3] - y[7])
        m = z0 + face_sign[i] * c0
        state = 2 if m <= -R else (0 if m >= R else 1)
        worst = max(worst, state)
    return worst


@njit(cache=True)
def env_step(
    JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, h, w_lp, w_hp,
    q, v, a, theta, g, jac, jpiv, jrate, n_sub,
    unb_mag, unb_phase, unb_rotor,
    f_act, u_cmd, lag,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton,
    sens_rows, divergence_limit, out_y, out_yd, out_seal, z, mu_track, out_res, stats, info,
):
    """One control step: :func:`env_substeps`, then (if it succeeded) :func:`track_orders`
    on the monitored displacements; returns the status code.

    ``stats`` (4,) receives the mean squared residual and the mean squared displacement
    over the monitored channels (m^2), the largest radial amplitude over consecutive (x, y)
    channel pairs (m), and the seal's :func:`contact_state`.
    """
    code = env_substeps(
        JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, h, w_lp, w_hp, q, v, a, theta, g, jac, jpiv, jrate,
        n_sub, unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag,
        k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
        newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_yd, out_seal, info)
    if code == OK:
        step_stats(out_y, theta, z, mu_track, out_res, out_seal, z0, r_s, face_sign,
                   face_offset, stats)
    return code


@njit(cache=True)
def step_stats(out_y, theta, z, mu_track, out_res, out_seal, z0, r_s, face_sign,
               face_offset, stats):
    """End of a successful control step: :func:`track_orders`, then ``stats`` (see
    :func:`env_step`)."""
    track_orders(out_y, theta, z, mu_track, out_res)
    n_s = out_y.shape[0]
    s_res = 0.0
    s_y = 0.0
    amp = 0.0
    for c in range(n_s):
        s_res += out_res[c] * out_res[c]
        s_y += out_y[c] * out_y[c]
    for c in range(0, n_s - 1, 2):
        amp = max(amp, math.hypot(out_y[c], out_y[c + 1]))
    stats[0] = s_res / n_s
    stats[1] = s_y / n_s
    stats[2] = amp
    stats[3] = contact_state(out_seal, z0, r_s, face_sign, face_offset)
