"""Numba kernel of one batched environment step: ``N`` rotors, one matrix product a substep.

Private; :class:`dualrotor_gym.envs.vector_env.DualRotorSealVectorEnv` keeps the state of
``N`` rotors in ``(N, ...)`` arrays and calls :func:`env_step_batch` (serial loop) or
:func:`env_step_batch_parallel` (``numba.prange``) once per control step. The scheme is the
single-env kernel's (:func:`envs._kernels.step.env_step`: the same Newmark substeps, the same
Newton on the seal DOFs, :func:`envs._kernels.newton.seal_newton` itself, the same order
tracker), but the rotors go through the substeps in lockstep, in chunks of :data:`CHUNK`, and the
linear part of a substep is one matrix-matrix product for the whole chunk::

    [q_lin, Ts q_lin, Ts beta] = [alpha, beta, fx, fy, f_act] @ CT

(one row per rotor; ``CT`` from :func:`linear_operator`: ``q_lin = J^-1 M alpha - J^-1 D
beta + J^-1 (Ux' fx + Uy' fy + Ua' f_act)``). The single env forms the same products as
matrix-vector products, each ``n x n`` matrix read from cache once per rotor and substep
(memory-bound: ~1.7 us for the two at n = 78); here it is read once per chunk and the
product is compute-bound (BLAS ``dgemm``, ~0.5 us per rotor and substep on the 2-core
development machine). The sums are formed in another order, so a rotor of the batch agrees
with the single env to round-off (observed ~1e-13 of the peak over an episode), not bit for
bit; the serial and parallel kernels give the same results (the same products on the same
chunks: each chunk's arithmetic does not depend on the thread that runs it).

``CHUNK = 8``: 8 rotors a product run at about the rate per rotor of 16 or 32 (0.56, 0.54,
0.50 us; 4 rotors: 0.75 us), keep each product far below OpenBLAS's multithreading
threshold (it would otherwise start its own threads inside numba's) and give the parallel
kernel two chunks to share out already at 16 rotors.

The matrices that depend only on the model, the speeds and the substep are shared; the
seal parameters, the unbalance magnitudes, the state and the Jacobian cache are per rotor.
Rotors with ``active[i]`` false are skipped (their code is left as it was); a rotor whose
substep fails stops there, with its status code.

All arrays are float64 C-contiguous and writeable unless stated (``lateral`` bool,
``n_uniform`` int64, ``unb_rotor`` int64, ``active`` bool, ``codes`` int64, ``jpiv``
int64).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from dualrotor_gym.envs._kernels.newton import _gemv, seal_newton, seal_workspace
from dualrotor_gym.envs._kernels.step import (
    BETA,
    GAMMA,
    OK,
    newmark_predictor,
    step_stats,
    substep_forces,
)

__all__ = ["CHUNK", "env_step_batch", "env_step_batch_parallel", "linear_operator"]

CHUNK = 8


def linear_operator(JiM: np.ndarray, JiD: np.ndarray, ZuxT: np.ndarray, ZuyT: np.ndarray,
                    ZaT: np.ndarray, Ts: np.ndarray) -> np.ndarray:
    """``CT`` (n_in, n + 16) of the batched linear part (see the module notes).

    Rows: the inputs ``alpha (n), beta (n), fx (n_unb), fy (n_unb), f_act (n_act)``;
    columns: ``q_lin (n)``, ``Ts q_lin (8)``, ``Ts beta (8)``. The arguments are the
    single-env kernel's matrices (:meth:`dualrotor_gym.envs.plant.SealPlant.kernel_matrices`)
    and the seal DOFs' basis rows ``Ts`` (8, n).
    """
    n = JiM.shape[0]
    C = np.hstack([JiM, -JiD, ZuxT.T, ZuyT.T, ZaT.T])  # q_lin = C @ inputs
    sel_beta = np.zeros((8, C.shape[1]))
    sel_beta[:, n:2 * n] = Ts
    return np.ascontiguousarray(np.vstack([C, Ts @ C, sel_beta]).T)


@njit(cache=True)
def _check_operator(CT, q, unb_mag, f_act):
    """``CT`` must have a row per input and a column per output of the batch's sizes (the
    kernel writes the inputs unchecked)."""
    n = q.shape[1]
    if CT.shape[0] != 2 * n + 2 * unb_mag.shape[1] + f_act.shape[1] or CT.shape[1] != n + 16:
        raise ValueError("linear operator CT does not match the state, unbalance and "
                         "actuator sizes (rebuild it with linear_operator)")


@njit(cache=True)
def _chunk(
    lo, hi, active, codes, CT, ZT, TsZ, h, w_lp, w_hp,
    q, v, a, theta, g, jac, jpiv, jrate, n_sub, unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_yd, out_seal,
    z, mu_track, out_res, stats, info,
):
    """One control step of the rotors ``lo <= i < hi`` (see :func:`env_step_batch`)."""
    m = hi - lo
    n = q.shape[1]
    n_unb = unb_mag.shape[1]
    n_act = f_act.shape[1]
    c0 = 1.0 / (BETA * h * h)
    c1 = GAMMA / (BETA * h)
    X = np.zeros((m, CT.shape[0]))  # inputs, one row per rotor
    Y = np.empty((m, CT.shape[1]))  # outputs
    alive = np.zeros(m, dtype=np.bool_)
    for r in range(m):
        alive[r] = active[lo + r]
    fx = np.empty(n_unb)
    fy = np.empty(n_unb)
    w8, m8 = seal_workspace()
    for _ in range(n_sub):
        for r in range(m):
            if not alive[r]:
                continue
            i = lo + r
            substep_forces(h, w_lp, w_hp, theta[i], unb_mag[i], unb_phase, unb_rotor, fx, fy,
                           f_act[i], u_cmd[i], lag)
            x = X[r]
            newmark_predictor(h, q[i], v[i], a[i], x[:n], x[n:2 * n])
            for k in range(n_unb):
                x[2 * n + k] = fx[k]
                x[2 * n + n_unb + k] = fy[k]
            for k in range(n_act):
                x[2 * n + 2 * n_unb + k] = f_act[i, k]
        np.dot(X, CT, Y)  # the linear part of every rotor of the chunk
        for r in range(m):
            if not alive[r]:
                continue
            i = lo + r
            x = X[r]
            y = Y[r]
            for k in range(8):
                w8[1, k] = y[n + k]
                w8[2, k] = y[n + 8 + k]
            code = seal_newton(
                y[:n], x[:n], x[n:2 * n], ZT, TsZ, c0, c1, w_lp, w_hp, q[i], v[i], a[i],
                g[i], k_s[i], z0[i], mu[i], r_s[i], eps_v[i], face_sign[i], face_offset[i],
                lateral[i], gl_x[i], gl_w[i], n_uniform[i], newton_tol, max_newton,
                sens_rows, divergence_limit, out_y[i], info[i], w8, m8, jac[i], jpiv[i], jrate[i])
            if code != OK:
                codes[i] = code
                alive[r] = False
                continue
            for k in range(8):
                out_seal[i, k] = w8[0, k]
    for r in range(m):
        if not alive[r]:
            continue
        i = lo + r
        _gemv(sens_rows, v[i], out_yd[i], False)  # out_y: from seal_newton's last substep
        step_stats(out_y[i], theta[i], z[i], mu_track, out_res[i], out_seal[i], z0[i],
                   r_s[i], face_sign[i], face_offset[i], stats[i])
        codes[i] = OK


@njit(cache=True)
def env_step_batch(
    active, codes, CT, ZT, TsZ, h, w_lp, w_hp,
    q, v, a, theta, g, jac, jpiv, jrate, n_sub, unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_yd, out_seal,
    z, mu_track, out_res, stats, info,
):
    """One control step of every active rotor, chunk after chunk (status into ``codes``).

    Parameters
    ----------
    active : (N,) bool
        Rotors to step.
    codes : (N,) int64
        Status codes of :func:`envs._kernels.step.env_step` (``OK``, ...), written for the active
        rotors.
    CT : (n_in, n + 16)
        The linear operator of :func:`linear_operator`.
    ZT, TsZ, h, w_lp, w_hp, n_sub, unb_phase, unb_rotor, lag
        Shared by all rotors, as for :func:`envs._kernels.step.env_step` (matrices in state
        coordinates, ``h`` in s, speeds in rad/s).
    q, v, a, theta, g, jac, jpiv, jrate, f_act, u_cmd, out_y, out_yd, out_seal, z, out_res, stats,
    info
        Per-rotor state and outputs, shape ``(N, *single_shape)``, updated in place.
    unb_mag : (N, n_unb)
        Unbalance ``m * e`` per rotor (kg m).
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform
        Seal parameters per rotor, shape ``(N, *single_shape)``.
    newton_tol, max_newton, sens_rows, divergence_limit, mu_track
        Shared, as for :func:`envs._kernels.step.env_step`.
    """
    _check_operator(CT, q, unb_mag, f_act)
    n_env = active.shape[0]
    for c in range((n_env + CHUNK - 1) // CHUNK):
        _chunk(c * CHUNK, min(n_env, (c + 1) * CHUNK), active, codes, CT, ZT, TsZ, h, w_lp,
               w_hp, q, v, a, theta, g, jac, jpiv, jrate, n_sub, unb_mag, unb_phase, unb_rotor,
               f_act, u_cmd, lag, k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral,
               gl_x, gl_w, n_uniform, newton_tol, max_newton, sens_rows, divergence_limit,
               out_y, out_yd, out_seal, z, mu_track, out_res, stats, info)


@njit(cache=True, parallel=True)
def env_step_batch_parallel(
    active, codes, CT, ZT, TsZ, h, w_lp, w_hp,
    q, v, a, theta, g, jac, jpiv, jrate, n_sub, unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_yd, out_seal,
    z, mu_track, out_res, stats, info,
):
    """:func:`env_step_batch` with the chunks spread over numba's threads (``prange``)."""
    _check_operator(CT, q, unb_mag, f_act)
    n_env = active.shape[0]
    for c in prange((n_env + CHUNK - 1) // CHUNK):
        _chunk(c * CHUNK, min(n_env, (c + 1) * CHUNK), active, codes, CT, ZT, TsZ, h, w_lp,
               w_hp, q, v, a, theta, g, jac, jpiv, jrate, n_sub, unb_mag, unb_phase, unb_rotor,
               f_act, u_cmd, lag, k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral,
               gl_x, gl_w, n_uniform, newton_tol, max_newton, sens_rows, divergence_limit,
               out_y, out_yd, out_seal, z, mu_track, out_res, stats, info)
