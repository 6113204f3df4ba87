"""Newton on the 8 seal DOFs for the environment kernels: a chord iteration with its cache.

Private; :func:`seal_newton` is the Newton part of a substep of
:func:`dualrotor_gym.envs._kernels.step.env_substeps` (constant speeds, through
``seal_substep``), of :func:`dualrotor_gym.envs._kernels.vector.env_step_batch` (the
batched kernel, which forms the seal rows in its matrix product) and of
:func:`dualrotor_gym.envs._kernels.speed.speed_env_step`. With the step equation
written as in ``envs._kernels.step`` (``q = q_lin + Z g``), it solves
``y = Ts q_lin + TsZ F(y, c1 y + Ts beta)`` for the seal DOFs ``y`` from the load
extrapolated from the two previous substeps, then writes the new state and checks it.

The seal's Jacobian and the LU factors of the 8x8 Newton matrix are kept from substep to
substep and from step to step in a cache the caller holds (:func:`jacobian_cache`): a
chord method that restarts with a fresh Jacobian when the kept one does not serve, and
stops when the increment, or the error it leaves by the contraction rate measured on the
kept Jacobian, is within Newton's tolerance (:func:`seal_newton` has the rules). Over full
contact the load is nearly affine in the seal DOFs (rate ~1e-12): one Jacobian serves a
whole episode and a substep costs one load evaluation (~0.6 us; the Jacobian ~0.9 us, its
factorisation ~0.3 us).

Also here: the small products the kernels share (:func:`_gemv`, :func:`_add_cols`; every
sum in the order of the plain row loops) and the seal's :func:`contact_state`.

All arrays are float64 C-contiguous and writeable (``jpiv`` int64).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dualrotor_gym.kernels._jit import njit_noalloc
from dualrotor_gym.kernels.newmark import (
    DIVERGED,
    NO_CONVERGENCE,
    NON_FINITE,
    OK,
    _all_finite,
    lu_small,
    lu_solve_small,
)
from dualrotor_gym.kernels.seal import SCRATCH_SIZE, _seal_eval

__all__ = ["JAC_FRESH", "JAC_KEPT", "JAC_NONE", "KEPT_ITERATIONS", "RATE_SUBSTEPS",
           "contact_state", "jacobian_cache", "seal_newton", "seal_workspace"]

# Newton's Jacobian cache (``jpiv[8]``): none yet / evaluated in this substep / kept from an
# earlier substep (see :func:`seal_newton`)
JAC_NONE, JAC_FRESH, JAC_KEPT = 0, 1, 2
KEPT_ITERATIONS = 3  # iterations allowed on a kept Jacobian before restarting with a fresh one
RATE_SUBSTEPS = 8  # substeps accepted on one measured contraction rate before measuring again


@njit_noalloc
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


@njit_noalloc
def _add_cols(AT, x, out):
    """``out += A @ x`` with ``AT = A'`` (m, k): column by column, so the inner loop runs
    along a contiguous row of ``AT`` (vectorised) while every ``out[i]`` receives its terms
    in the order of ``_gemv`` with ``add``: the same result, bit for bit."""
    for u in range(AT.shape[0]):
        xu = x[u]
        for i in range(AT.shape[1]):
            out[i] += AT[u, i] * xu


@njit(cache=True)
def seal_workspace(scratch):
    """Workspace ``(w8, m8)`` of :func:`seal_newton`: ``w8`` (7, 8), ``m8`` (2, 8, 8), or,
    with ``scratch`` (``kernels.seal.needs_scratch`` of the seal), (2 + k, 8, 8), the seal
    kernel's scratch (``kernels.seal.SCRATCH_SIZE``) in ``m8[2:]``."""
    k = -(-SCRATCH_SIZE // 64) if scratch else 0
    return np.empty((7, 8)), np.empty((2 + k, 8, 8))


@njit(cache=True)
def jacobian_cache():
    """An empty Jacobian cache ``(jac, jpiv, jrate)`` of :func:`seal_newton` (``JAC_NONE``)."""
    jpiv = np.zeros(11, dtype=np.int64)
    jpiv[8] = JAC_NONE
    return np.zeros((2, 8, 8)), jpiv, np.ones(1)


# Long on purpose (issue 10): Newton on the 8 seal DOFs with a kept (chord) Jacobian runs
# once per substep in the env's hot loop; its cache bookkeeping (jac, jpiv, jrate), the
# iteration and the fallback to a fresh Jacobian share locals, and the per-call cost is a
# few hundred flops, so helper calls that numba does not inline would show in
# experiments/bench_env.py. _newton_matrix, _add_cols, lu_small and _gemv are already
# factored out.
@njit_noalloc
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
    (2 + k, 8, 8): workspace (:func:`seal_workspace`); ``w8[0]`` holds the seal DOFs
    afterwards.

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
    scratch = m8[2:].reshape(-1)  # the seal kernel's (empty where it needs none)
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
            # kernels.seal.seal_jacobian_kernel, in this workspace
            _seal_eval(y, vs, w_lp, w_hp, k_s, z0, mu, r_s, eps_v, face_sign, face_offset,
                       lateral, gl_x, gl_w, n_uniform, fnl, k_nl, c_nl, True, scratch)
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
            # kernels.seal.seal_load_kernel (k_nl: its untouched Jacobian arguments)
            _seal_eval(y, vs, w_lp, w_hp, k_s, z0, mu, r_s, eps_v, face_sign, face_offset,
                       lateral, gl_x, gl_w, n_uniform, fnl, k_nl, k_nl, False, scratch)
        # R(y) = y - ys - TsZ F
        for i in range(8):
            res[i] = y[i] - ys[i]
        _sub_rows8(TsZ, fnl, res)
        for i in range(8):
            res[i] = -res[i]
        lu_solve_small(S0, piv, res)  # res: the increment dy
        dy_max = 0.0
        y_max = 0.0
        for i in range(8):
            y[i] += res[i]
            dy_max = max(dy_max, abs(res[i]))
            y_max = max(y_max, abs(y[i]))
        # load at the new y to first order (the error is of second order in dy)
        g0 = g[0]
        for i in range(8):
            g0[i] = fnl[i]
        _sub_rows8(J_nl, res, g0)
        finite = _all_finite(y)
        tol = newton_tol * max(y_max, 1e-12)
        done = finite and dy_max <= tol
        if jpiv[8] == JAC_KEPT:
            kept_its += 1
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


@njit_noalloc
def _sub_rows8(A, x, out):
    """``out -= A @ x`` for 8 rows (``A`` (8, 8)): every ``out[i]`` less its terms
    ``A[i, j] * x[j]`` in the order of ``j``, the 8 rows' sums side by side in registers
    (the plain row loops' results, bit for bit, without their chain of dependent
    subtractions from row to row)."""
    a0, a1, a2, a3 = out[0], out[1], out[2], out[3]
    a4, a5, a6, a7 = out[4], out[5], out[6], out[7]
    for j in range(8):
        xj = x[j]
        a0 -= A[0, j] * xj
        a1 -= A[1, j] * xj
        a2 -= A[2, j] * xj
        a3 -= A[3, j] * xj
        a4 -= A[4, j] * xj
        a5 -= A[5, j] * xj
        a6 -= A[6, j] * xj
        a7 -= A[7, j] * xj
    out[0], out[1], out[2], out[3] = a0, a1, a2, a3
    out[4], out[5], out[6], out[7] = a4, a5, a6, a7


@njit_noalloc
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


@njit_noalloc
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
