"""Numba kernel of the Newmark loop at constant speeds (private; see :mod:`.integrate`).

:func:`newmark_constant_speed` runs steps ``step0 + 1 .. step1`` of the average-acceleration
Newmark scheme of ``integrate.py`` on a dense model (the full FE model or a reduced one) at
constant rotor speeds, with the inter-shaft seal evaluated inline by the seal kernels of
``kernels.seal`` and Newton's method on the seal DOFs. It mirrors the Python loop of
``integrate.simulate`` operation by operation where that is cheap (predictor, Newmark
updates, residual ``f - M a - D v - K q``, convergence rule, checks and their order), and
differs from it only in how the Newton system is solved: with the precomputed inverse
``J_lin^-1`` of the linear effective matrix and a rank-8 Woodbury correction for the seal
(the Python loop uses an LU solve, or on a reduced model a dense solve of the full Newton
matrix). The two engines therefore agree to round-off, not bitwise.

Nothing here validates input; ``integrate.py`` does, precomputes every matrix, allocates the
outputs and turns the returned status code into the run's status and message. All arrays
are float64 C-contiguous (index arrays int64) and writeable; scalars are float64, int64 or
bool, so that one compiled signature (cached on disk) serves every call.

Physical DOFs ``p`` of the state ``x`` (``x = q`` for the full model, ``x = eta`` for a
reduced one, ``q = T eta``) are read either by index (``use_rows = False``: ``x[idx]``) or
through basis rows (``use_rows = True``: ``rows @ x``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dualrotor_gym.kernels._jit import njit_noalloc
from dualrotor_gym.kernels.seal import seal_jacobian_kernel, seal_load_kernel

# status codes returned by newmark_constant_speed
OK = 0
NON_FINITE = 1  # a state is not finite
NO_CONVERGENCE = 2  # Newton did not converge in max_newton iterations
DIVERGED = 3  # a translation exceeds divergence_limit (info[0]: the peak, m)
RUB = 4  # relative seal displacement exceeds the clearance (info[0]: its value, m)

GAMMA = 0.5
BETA = 0.25


@njit(cache=True)
def _phys(x, rows, idx, use_rows, out):
    """Physical DOFs of the state ``x`` into ``out`` (``rows @ x`` or ``x[idx]``)."""
    if use_rows:
        np.dot(rows, x, out)
    else:
        for i in range(idx.shape[0]):
            out[i] = x[idx[i]]


@njit(cache=True)
def _add_phys_transpose(f, rows, idx, use_rows, r, tmp):
    """``r += rows.T @ f`` (or ``r[idx] += f``): a load on physical DOFs into state space.

    ``tmp`` (n,) is scratch space.
    """
    if use_rows:
        tmp[:] = 0.0
        for k in range(rows.shape[0]):
            fk = f[k]
            for j in range(rows.shape[1]):
                tmp[j] += rows[k, j] * fk
        for j in range(rows.shape[1]):
            r[j] += tmp[j]
    else:
        for k in range(idx.shape[0]):
            r[idx[k]] += f[k]


@njit_noalloc
def lu_small(A, piv):
    """LU factorisation with partial pivoting of a small square ``A``, in place (unit lower
    factor below the diagonal, upper factor on and above it; row ``k`` was swapped with row
    ``piv[k]`` at step ``k``). With :func:`lu_solve_small` it performs the arithmetic of
    plain Gaussian elimination with partial pivoting on ``[A | b]`` (the same pivots,
    multipliers and order of operations: bit for bit its solution), while one
    factorisation serves several right-hand sides. A zero pivot gives inf/NaN, which the
    callers' finiteness checks turn into a "non-finite state" stop."""
    n = A.shape[0]
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > big:
                big = abs(A[i, k])
                p = i
        piv[k] = p
        if p != k:
            for j in range(n):
                tmp = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = tmp
        for i in range(k + 1, n):
            m = A[i, k] / A[k, k]
            A[i, k] = m
            if m != 0.0:
                for j in range(k + 1, n):
                    A[i, j] -= m * A[k, j]


@njit_noalloc
def lu_solve_small(LU, piv, b):
    """Solve ``A x = b`` in place with the factors of :func:`lu_small` (b becomes x)."""
    n = LU.shape[0]
    for k in range(n):  # the row swaps, in order, then the unit lower solve
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for k in range(n):
        bk = b[k]
        for i in range(k + 1, n):
            m = LU[i, k]
            if m != 0.0:
                b[i] -= m * bk
    for k in range(n - 1, -1, -1):
        s = b[k]
        for j in range(k + 1, n):
            s -= LU[k, j] * b[j]
        b[k] = s / LU[k, k]


@njit_noalloc
def _all_finite(x):
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return False
    return True


# Long on purpose (issue 10): the time loop, the Newton iteration with the inline seal,
# the stop checks and the recording share the state vectors and ~15 scratch arrays
# allocated once before the loop; the small pieces (_phys, _add_phys_transpose, lu_small,
# _all_finite, the seal kernels) are already helpers. Its readable twin is the Python loop in
# dynamics/_newmark_python.py (tests/test_integrate.py compares them).
@njit(cache=True)
def newmark_constant_speed(
    M, K, D, J_inv, h, w_lp, w_hp,
    q, v, a, theta, step0, step1,
    use_rows,
    unb_mag, unb_phase, unb_rotor, unb_idx, unb_rows_x, unb_rows_y,
    seal_on, seal_idx, seal_rows, Z, TsZ,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    tr_idx, tr_rows, divergence_limit,
    rub_on, rub_idx, rub_rows, rub_clearance,
    newton_tol, max_newton,
    record_every, rec_idx, rec_rows, record_all, n_rec,
    out_t, out_q, out_v, out_load, out_q_all, out_v_all, info,
):
    """Steps ``step0 + 1 .. step1`` of constant-speed Newmark; returns ``(status, step, n_rec)``.

    Parameters
    ----------
    M, K, D : (n, n)
        Mass, stiffness and velocity matrices (``D = C + wL G_LP + wH G_HP``), SI units.
    J_inv : (n, n)
        Inverse of ``4/h^2 M + 2/h D + K``.
    h, w_lp, w_hp : float
        Time step (s) and rotor speeds (rad/s).
    q, v, a : (n,)
        State at ``step0`` (m, m/s, m/s^2 in state coordinates); updated in place to the last
        accepted step.
    theta : (2,)
        Spin angles of the LP and HP rotors at ``step0`` (rad, without unbalance phases);
        updated in place.
    step0, step1 : int
        Last completed step and last step to run.
    use_rows : bool
        Physical DOFs through basis rows (reduced model) or by index (full model).
    unb_mag, unb_phase, unb_rotor, unb_idx, unb_rows_x, unb_rows_y
        Unbalances: ``m*e`` (kg m), phase (rad), rotor (0 LP, 1 HP), x DOF (full model) and
        the basis rows of their x and y DOFs (reduced model, (n_unb, n)).
    seal_on : bool
        Whether the seal acts; then ``seal_idx`` / ``seal_rows`` address its 8 DOFs,
        ``Z = J_inv @ Ts^T`` (n, 8) and ``TsZ = Ts @ Z`` (8, 8), with ``Ts`` the seal rows.
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform
        Seal parameters, as for ``kernels.seal.seal_jacobian_kernel``.
    tr_idx, tr_rows, divergence_limit
        Translational DOFs checked against ``divergence_limit`` (m).
    rub_on, rub_idx, rub_rows, rub_clearance
        Rub check on the system's seal node pair (clearance in m).
    newton_tol, max_newton
        Newton increment tolerance (relative to ``max |x|``) and iterations allowed.
    record_every, rec_idx, rec_rows, record_all, n_rec
        Keep every k-th step: the recorded channels, the seal load (when ``seal_on``) and,
        with ``record_all``, the state ``x`` and its rate; ``n_rec`` rows are filled already.
    out_t, out_q, out_v, out_load, out_q_all, out_v_all
        Output histories, written from row ``n_rec`` on.
    info : (1,)
        The offending value when the run stops on divergence or rub (m).
    """
    n = q.shape[0]
    c0 = 1.0 / (BETA * h * h)
    c1 = GAMMA / (BETA * h)
    w = (w_lp, w_hp)
    n_unb = unb_mag.shape[0]
    q_n = np.empty(n)
    v_n = np.empty(n)
    a_n = np.empty(n)
    f_ext = np.empty(n)
    r = np.empty(n)
    tmp = np.empty(n)
    y = np.empty(n)
    fx = np.empty(n_unb)
    fy = np.empty(n_unb)
    qs = np.empty(8)
    vs = np.empty(8)
    fnl = np.empty(8)
    k_nl = np.empty((8, 8))
    c_nl = np.empty((8, 8))
    J_nl = np.empty((8, 8))
    S = np.empty((8, 8))
    piv = np.empty(8, dtype=np.int64)
    ys = np.empty(8)
    rhs = np.empty(8)
    e_rub = np.empty(8)
    tr = np.empty(tr_idx.shape[0] if not use_rows else tr_rows.shape[0])
    rec = np.empty(out_q.shape[1])
    for step in range(step0 + 1, step1 + 1):
        t = step * h
        for k in range(2):
            theta[k] += 0.5 * h * (w[k] + w[k])
        # unbalance (constant speed: no tangential term; kept as in unbalance_force)
        for i in range(n_unb):
            wk = w[unb_rotor[i]]
            ang = theta[unb_rotor[i]] + unb_phase[i]
            c = math.cos(ang)
            s = math.sin(ang)
            fx[i] = unb_mag[i] * (wk * wk * c + 0.0 * s)
            fy[i] = unb_mag[i] * (wk * wk * s - 0.0 * c)
        f_ext[:] = 0.0
        if use_rows:  # rows_x' fx + rows_y' fy
            for i in range(n_unb):
                for j in range(n):
                    f_ext[j] += unb_rows_x[i, j] * fx[i]
            tmp[:] = 0.0
            for i in range(n_unb):
                for j in range(n):
                    tmp[j] += unb_rows_y[i, j] * fy[i]
            for j in range(n):
                f_ext[j] += tmp[j]
        else:
            for i in range(n_unb):
                f_ext[unb_idx[i]] += fx[i]
                f_ext[unb_idx[i] + 1] += fy[i]
        q_n[:] = q
        v_n[:] = v
        a_n[:] = a
        for j in range(n):  # predictor (constant acceleration)
            q[j] = q_n[j] + h * v_n[j] + 0.5 * h * h * a_n[j]
        converged = False
        for _ in range(max_newton):
            for j in range(n):
                a[j] = c0 * (q[j] - q_n[j] - h * v_n[j]) - (0.5 / BETA - 1.0) * a_n[j]
                v[j] = v_n[j] + h * ((1.0 - GAMMA) * a_n[j] + GAMMA * a[j])
            np.dot(M, a, tmp)
            for j in range(n):
                r[j] = f_ext[j] - tmp[j]
            np.dot(D, v, tmp)
            for j in range(n):
                r[j] -= tmp[j]
            np.dot(K, q, tmp)
            for j in range(n):
                r[j] -= tmp[j]
            if seal_on:
                _phys(q, seal_rows, seal_idx, use_rows, qs)
                _phys(v, seal_rows, seal_idx, use_rows, vs)
                seal_jacobian_kernel(qs, vs, w_lp, w_hp, k_s, z0, mu, r_s, eps_v, face_sign,
                                     face_offset, lateral, gl_x, gl_w, n_uniform, fnl, k_nl,
                                     c_nl)
                _add_phys_transpose(fnl, seal_rows, seal_idx, use_rows, r, tmp)
                np.dot(J_inv, r, y)
                # Woodbury: (J + Ts' J_nl Ts)^-1 r = y - Z (I + J_nl TsZ)^-1 J_nl Ts y
                for i in range(8):
                    for j in range(8):
                        J_nl[i, j] = k_nl[i, j] + c1 * c_nl[i, j]
                _phys(y, seal_rows, seal_idx, use_rows, ys)
                for i in range(8):
                    acc = 0.0
                    for j in range(8):
                        acc += J_nl[i, j] * ys[j]
                    rhs[i] = acc
                    for j in range(8):
                        acc_s = 1.0 if i == j else 0.0
                        for u in range(8):
                            acc_s += J_nl[i, u] * TsZ[u, j]
                        S[i, j] = acc_s
                lu_small(S, piv)
                lu_solve_small(S, piv, rhs)
                np.dot(Z, rhs, tmp)
                for j in range(n):
                    y[j] -= tmp[j]
            else:
                np.dot(J_inv, r, y)
            dq_max = 0.0
            q_max = 0.0
            for j in range(n):
                q[j] = q[j] + y[j]
                dq_max = max(dq_max, abs(y[j]))
                q_max = max(q_max, abs(q[j]))
            if not _all_finite(q):
                break
            if not seal_on or dq_max <= newton_tol * max(q_max, 1e-12):
                converged = True
                break
        for j in range(n):
            a[j] = c0 * (q[j] - q_n[j] - h * v_n[j]) - (0.5 / BETA - 1.0) * a_n[j]
            v[j] = v_n[j] + h * ((1.0 - GAMMA) * a_n[j] + GAMMA * a[j])
        if not (_all_finite(q) and _all_finite(v)):
            return NON_FINITE, step, n_rec
        if not converged:
            return NO_CONVERGENCE, step, n_rec
        _phys(q, tr_rows, tr_idx, use_rows, tr)
        peak = 0.0
        for i in range(tr.shape[0]):
            peak = max(peak, abs(tr[i]))
        if peak > divergence_limit:
            info[0] = peak
            return DIVERGED, step, n_rec
        if rub_on:
            _phys(q, rub_rows, rub_idx, use_rows, e_rub)
            e = math.hypot(e_rub[0] - e_rub[4], e_rub[1] - e_rub[5])
            if e > rub_clearance:
                info[0] = e
                return RUB, step, n_rec
        if step % record_every == 0:
            out_t[n_rec] = t
            _phys(q, rec_rows, rec_idx, use_rows, rec)
            out_q[n_rec, :] = rec
            _phys(v, rec_rows, rec_idx, use_rows, rec)
            out_v[n_rec, :] = rec
            if seal_on:
                _phys(q, seal_rows, seal_idx, use_rows, qs)
                _phys(v, seal_rows, seal_idx, use_rows, vs)
                seal_load_kernel(qs, vs, w_lp, w_hp, k_s, z0, mu, r_s, eps_v, face_sign,
                                 face_offset, lateral, gl_x, gl_w, n_uniform, fnl)
                out_load[n_rec, :] = fnl
            if record_all:
                out_q_all[n_rec, :] = q
                out_v_all[n_rec, :] = v
            n_rec += 1
    return OK, step1, n_rec
