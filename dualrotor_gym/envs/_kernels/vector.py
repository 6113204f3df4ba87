"""Numba kernel of one batched environment step: ``N`` rotors, one matrix product a substep.

Private; :class:`dualrotor_gym.envs.vector_env.DualRotorSealVectorEnv` keeps the state of
``N`` rotors in ``(N, ...)`` arrays and calls :func:`env_step_batch` (serial loop) or
:func:`env_step_batch_parallel` (``numba.prange``) once per control step. The scheme is the
single-env kernel's (:func:`envs._kernels.step.env_step`: the same Newmark substeps, the same
Newton on the seal DOFs, :func:`envs._kernels.newton.seal_newton` itself, the same order
tracker), but the rotors go through the substeps in lockstep, in blocks of rows given by
``bounds`` (:func:`block_bounds`), and the linear part of a substep is one matrix-matrix
product for the whole block::

    [q_lin, Ts q_lin, Ts beta] = [alpha, beta, fx, fy, f_act] @ CT

(one row per rotor; ``CT`` from :func:`linear_operator`: ``q_lin = J^-1 M alpha - J^-1 D
beta + J^-1 (Ux' fx + Uy' fy + Ua' f_act)``). The single env forms the same products as
matrix-vector products, each ``n x n`` matrix read from cache once per rotor and substep
(memory-bound); here it is read once per block and the product is compute-bound (BLAS
``dgemm``). The sums are formed in another order, so a rotor of the batch agrees with the
single env to round-off (observed ~1e-13 of the peak over an episode), not bit for bit;
the serial and parallel kernels give the same results (the same products on the same
blocks: a block's arithmetic does not depend on the thread that runs it).

Block size (:func:`block_bounds`): as many rows as keep the product at most
``SINGLE_THREAD_MNK`` multiply-adds, OpenBLAS's limit below which a ``dgemm`` runs on the
calling thread (``GEMM_MULTITHREAD_THRESHOLD * 65536``): a larger product would start
OpenBLAS's own threads inside numba's (or beside the other processes on a loaded
machine), and limiting those per step through threadpoolctl costs ~13-40 us. For the
default 60-mode model that is 16 rows; measured (thread CPU time, loaded 2-core machine)
the product runs at 12.9 GFLOP/s with 16 rows against 10.5 with the former chunks of 8
and 13.2 with 64 rows in one product. Blocks hold an even number of rows but the last:
OpenBLAS's kernels then give every row the same bits whatever the partition (an odd block
sends its last row through a one-row kernel that sums in another order).

The matrices that depend only on the model, the speeds and the substep are shared; the
seal parameters, the unbalance magnitudes, the state and the Jacobian cache are per rotor.
Rotors with ``active[i]`` false are skipped (their code is left as it was); a rotor whose
substep fails stops there, with its status code.

All arrays are float64 C-contiguous and writeable unless stated (``lateral`` bool,
``n_uniform`` int64, ``unb_rotor`` int64, ``active`` bool, ``codes`` int64, ``jpiv``
int64, ``bounds`` int64).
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
from dualrotor_gym.kernels._jit import njit_noalloc
from dualrotor_gym.kernels.seal import needs_scratch

__all__ = ["MAX_BLOCK_ROWS", "SINGLE_THREAD_MNK", "block_bounds", "env_step_batch",
           "env_step_batch_parallel", "linear_operator"]

#: OpenBLAS runs a dgemm of at most this many multiply-adds (m * n * k) on the calling thread
SINGLE_THREAD_MNK = 4 * 65536
#: most rotors in one block (X, Y and CT of the 60-mode model stay within a core's L2)
MAX_BLOCK_ROWS = 64


def block_bounds(n_env: int, n_in: int, n_out: int, n_tasks: int = 1) -> np.ndarray:
    """Row bounds ``(n_blocks + 1,)`` int64 of the batch's blocks (see the module notes).

    Each block has at most ``max(2, SINGLE_THREAD_MNK // (n_in * n_out))`` rows (even,
    <= ``MAX_BLOCK_ROWS``), all of that size but the last; with ``n_tasks`` > 1 the rows
    are split into at least ``n_tasks`` blocks where each keeps >= 8 rows (work for every
    thread of the parallel kernel). The partition depends on the sizes only, never on
    timing, so the serial and parallel kernels step the same blocks.
    """
    rows = min(MAX_BLOCK_ROWS, max(2, SINGLE_THREAD_MNK // max(1, n_in * n_out)))
    rows -= rows % 2
    if n_tasks > 1:
        per_task = -(-n_env // n_tasks)
        rows = min(rows, max(8, per_task + per_task % 2))
    edges = [*range(0, n_env, rows), n_env]
    return np.array(edges, dtype=np.int64)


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
def _check_bounds(bounds, n_env):
    """``bounds`` must run from 0 to ``n_env`` in increasing steps (every rotor in exactly
    one block)."""
    if bounds.shape[0] < 2 or bounds[0] != 0 or bounds[-1] != n_env:
        raise ValueError("block bounds must run from 0 to the number of rotors")
    for b in range(bounds.shape[0] - 1):
        if bounds[b + 1] <= bounds[b]:
            raise ValueError("block bounds must increase")


@njit(cache=True)
def _block(
    lo, hi, active, codes, CT, ZT, TsZ, h, w_lp, w_hp,
    q, v, a, theta, g, jac, jpiv, jrate, n_sub, unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_yd, out_seal,
    z, mu_track, out_res, stats, info,
):
    """One control step of the rotors ``lo <= i < hi`` (see :func:`env_step_batch`): its
    workspace, then per substep the inputs (:func:`_block_inputs`), the block's product and
    the seal (:func:`_block_seal`); the step's close (:func:`_block_close`). The per-rotor
    loops run without numba's reference counting (``kernels._jit.njit_noalloc``)."""
    m = hi - lo
    X = np.zeros((m, CT.shape[0]))  # inputs, one row per rotor
    Y = np.empty((m, CT.shape[1]))  # outputs
    alive = np.zeros(m, dtype=np.bool_)
    for r in range(m):
        alive[r] = active[lo + r]
    fx = np.empty(unb_mag.shape[1])
    fy = np.empty(unb_mag.shape[1])
    scratch = False
    for i in range(lo, hi):
        scratch |= needs_scratch(face_sign[i], face_offset[i], n_uniform[i])
    w8, m8 = seal_workspace(scratch)
    for _ in range(n_sub):
        _block_inputs(lo, alive, h, w_lp, w_hp, q, v, a, theta, unb_mag, unb_phase, unb_rotor,
                      f_act, u_cmd, lag, fx, fy, X)
        np.dot(X, CT, Y)  # the linear part of every rotor of the block
        _block_seal(lo, alive, codes, X, Y, ZT, TsZ, h, w_lp, w_hp, q, v, a, g, jac, jpiv,
                    jrate, k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w,
                    n_uniform, newton_tol, max_newton, sens_rows, divergence_limit, out_y,
                    out_seal, info, w8, m8)
    _block_close(lo, alive, codes, sens_rows, v, theta, z, mu_track, z0, r_s, face_sign,
                 face_offset, out_y, out_yd, out_seal, out_res, stats)


@njit_noalloc
def _block_inputs(lo, alive, h, w_lp, w_hp, q, v, a, theta, unb_mag, unb_phase, unb_rotor,
                  f_act, u_cmd, lag, fx, fy, X):
    """Start of a substep for the live rotors ``lo + r`` of a block: the forces
    (``step.substep_forces``) and the Newmark predictor into their row ``X[r]`` of the
    inputs ``[alpha, beta, fx, fy, f_act]``."""
    n = q.shape[1]
    n_unb = unb_mag.shape[1]
    n_act = f_act.shape[1]
    for r in range(alive.shape[0]):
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


@njit_noalloc
def _block_seal(lo, alive, codes, X, Y, ZT, TsZ, h, w_lp, w_hp, q, v, a, g, jac, jpiv, jrate,
                k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
                newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_seal, info,
                w8, m8):
    """End of a substep for the live rotors of a block, given the block's product ``Y``:
    Newton on the seal DOFs and the new state (``newton.seal_newton``); a rotor that fails
    stops with its code (``alive[r]`` false)."""
    n = q.shape[1]
    c0 = 1.0 / (BETA * h * h)
    c1 = GAMMA / (BETA * h)
    for r in range(alive.shape[0]):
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


@njit_noalloc
def _block_close(lo, alive, codes, sens_rows, v, theta, z, mu_track, z0, r_s, face_sign,
                 face_offset, out_y, out_yd, out_seal, out_res, stats):
    """End of the control step for the rotors of a block that stepped fine: the monitored
    rates, the order tracker and the statistics (``step.step_stats``), code ``OK``."""
    for r in range(alive.shape[0]):
        if not alive[r]:
            continue
        i = lo + r
        _gemv(sens_rows, v[i], out_yd[i], False)  # out_y: from seal_newton's last substep
        step_stats(out_y[i], theta[i], z[i], mu_track, out_res[i], out_seal[i], z0[i],
                   r_s[i], face_sign[i], face_offset[i], stats[i])
        codes[i] = OK


@njit(cache=True)
def env_step_batch(
    bounds, active, codes, CT, ZT, TsZ, h, w_lp, w_hp,
    q, v, a, theta, g, jac, jpiv, jrate, n_sub, unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_yd, out_seal,
    z, mu_track, out_res, stats, info,
):
    """One control step of every active rotor, block after block (status into ``codes``).

    Parameters
    ----------
    bounds : (n_blocks + 1,) int64
        Row bounds of the blocks (:func:`block_bounds`): block ``b`` holds the rotors
        ``bounds[b] <= i < bounds[b + 1]``.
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
    _check_bounds(bounds, active.shape[0])
    for b in range(bounds.shape[0] - 1):
        _block(bounds[b], bounds[b + 1], active, codes, CT, ZT, TsZ, h, w_lp,
               w_hp, q, v, a, theta, g, jac, jpiv, jrate, n_sub, unb_mag, unb_phase, unb_rotor,
               f_act, u_cmd, lag, k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral,
               gl_x, gl_w, n_uniform, newton_tol, max_newton, sens_rows, divergence_limit,
               out_y, out_yd, out_seal, z, mu_track, out_res, stats, info)


@njit(cache=True, parallel=True)
def env_step_batch_parallel(
    bounds, active, codes, CT, ZT, TsZ, h, w_lp, w_hp,
    q, v, a, theta, g, jac, jpiv, jrate, n_sub, unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_yd, out_seal,
    z, mu_track, out_res, stats, info,
):
    """:func:`env_step_batch` with the blocks spread over numba's threads (``prange``)."""
    _check_operator(CT, q, unb_mag, f_act)
    _check_bounds(bounds, active.shape[0])
    for b in prange(bounds.shape[0] - 1):
        _block(bounds[b], bounds[b + 1], active, codes, CT, ZT, TsZ, h, w_lp,
               w_hp, q, v, a, theta, g, jac, jpiv, jrate, n_sub, unb_mag, unb_phase, unb_rotor,
               f_act, u_cmd, lag, k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral,
               gl_x, gl_w, n_uniform, newton_tol, max_newton, sens_rows, divergence_limit,
               out_y, out_yd, out_seal, z, mu_track, out_res, stats, info)
