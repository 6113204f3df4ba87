"""Numba kernel of one environment step: k Newmark substeps with seal, unbalance and actuators.

Private; the environments in :mod:`dualrotor_gym.envs` precompute every matrix and call
:func:`env_step` once per control step. The scheme is the average-acceleration Newmark of
``dynamics/integrate.py`` / ``kernels/newmark.py::newmark_constant_speed`` at constant speeds, with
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
Newton's iterations cost one seal evaluation plus an 8x8 solve each: a chord iteration on
a Jacobian kept across substeps and steps, in ``envs._kernels.newton`` (:func:`seal_newton`;
the caller holds its cache), which over full contact stops after one load evaluation.

Cost (default 60-mode reduced model, n = 78, 5 substeps a step, full contact; measured on
the 2-core development machine): per substep one seal load (~0.6 us), two n x n BLAS
products (~1.7 us: memory-bound, each matrix read once per substep) and a few thin
products and loops (~1.5 us); ~26 us per control step in all (~36 us with a fresh
Jacobian and two loads per substep, before the chord). The vector env's kernel
(``envs._kernels.vector``) forms the two products for 8 rotors at once (~0.5 us per rotor)
and is otherwise this one. The thin products run over transposed, contiguous layouts
(``ZT``, ``TsT``, ...; column order, so every sum is formed in the order of the plain row
loops ``_gemv``: the same result bit for bit).

A substep is :func:`substep_forces`, :func:`newmark_predictor`, :func:`linear_part` (the
seal-free solution ``q_lin``) and :func:`seal_substep` (the seal rows, then
``envs._kernels.newton.seal_newton``: Newton, state update, divergence check);
:func:`step_outputs` and :func:`step_stats` close a control step. The varying-speed kernel
(``envs._kernels.speed``) uses the same pieces with its own ``q_lin``.

All arrays are float64 C-contiguous and writeable (``rows`` are dense basis rows, also for
the full model, where they are rows of the identity); scalars are float64, int64 or bool.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dualrotor_gym.envs._kernels.newton import (
    _add_cols,
    _gemv,
    contact_state,
    seal_newton,
    seal_workspace,
)
from dualrotor_gym.kernels._jit import njit_noalloc
from dualrotor_gym.kernels.newmark import (
    BETA,
    DIVERGED,
    GAMMA,
    NO_CONVERGENCE,
    NON_FINITE,
    OK,
)
from dualrotor_gym.kernels.seal import needs_scratch

__all__ = ["BETA", "DIVERGED", "GAMMA", "NON_FINITE", "NO_CONVERGENCE", "OK", "PACKED",
           "env_step", "env_step_packed", "env_substeps", "linear_part", "newmark_predictor",
           "packed_size", "seal_substep", "step_outputs", "step_stats", "substep_forces",
           "track_orders"]


@njit_noalloc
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


# Long on purpose (issue 10): the substep loop of the env's hot path, written as
# matrix-vector products on precomputed operators; the pieces share the state vectors
# and scratch arrays; the stages (linear_part, newmark_predictor, seal_substep,
# substep_forces, step_outputs) are already helpers, what stays is their sequencing.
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
        Newton's Jacobian cache (``envs._kernels.newton.seal_newton``), updated in place;
        from ``envs._kernels.newton.jacobian_cache`` at an episode's start.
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
        Seal parameters, as for ``kernels.seal.seal_jacobian_kernel``.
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
    w8, m8 = seal_workspace(needs_scratch(face_sign, face_offset, n_uniform))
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
    step_outputs(sens_rows, v, w8, out_yd, out_seal)
    return OK


@njit_noalloc
def step_outputs(sens_rows, v, w8, out_yd, out_seal):
    """After the last substep: the monitored DOFs' rates into ``out_yd``, the seal DOFs
    (``w8[0]`` of :func:`seal_substep`) into ``out_seal``. The monitored DOFs themselves
    are in ``out_y`` already (every successful substep's divergence check writes them)."""
    _gemv(sens_rows, v, out_yd, False)
    for i in range(8):
        out_seal[i] = w8[0, i]


@njit_noalloc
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


@njit_noalloc
def newmark_predictor(h, q, v, a, alpha, beta):
    """``alpha, beta`` of the Newmark updates ``a' = c0 q' - alpha``, ``v' = c1 q' + beta``."""
    c0 = 1.0 / (BETA * h * h)
    ka = 0.5 / BETA - 1.0
    for j in range(q.shape[0]):
        alpha[j] = c0 * (q[j] + h * v[j]) + ka * a[j]
        beta[j] = v[j] + h * (1.0 - GAMMA) * a[j] - h * GAMMA * alpha[j]


@njit_noalloc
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


@njit_noalloc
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


@njit_noalloc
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


#: the float state arrays of :func:`env_step`, in the order :func:`env_step_packed` finds
#: them in its buffer (shapes: n, n, n, 2, (2, 8), (2, 8, 8), 1, n_act, n_act, n_s, n_s, 8,
#: (2, n_s, 2), n_s, 4, 1)
PACKED = ("q", "v", "a", "theta", "g", "jac", "jrate", "f_act", "u_cmd", "y", "yd", "ys",
          "z", "resid", "stats", "info")


@njit(cache=True)
def packed_size(n, n_act, n_s):
    """Entries of :func:`env_step_packed`'s state buffer."""
    return 3 * n + 2 + 16 + 128 + 1 + 2 * n_act + 2 * n_s + 8 + 4 * n_s + n_s + 4 + 1


@njit(cache=True)
def env_step_packed(
    JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, sens_rows, state, jpiv, h, w_lp, w_hp, n_sub,
    unb_mag, unb_phase, unb_rotor, lag,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton, divergence_limit, mu_track,
):
    """:func:`env_step` with its float state arrays as consecutive views of one buffer
    ``state`` (``packed_size(n, n_act, n_s)``, the arrays of :data:`PACKED` in that order):
    the same call with 15 fewer arrays to pass from Python (each costs the dispatcher a type
    check and a conversion); the same arithmetic on the same values."""
    n = JiM.shape[0]
    n_act = ZaT.shape[0]
    n_s = sens_rows.shape[0]
    if state.shape[0] != packed_size(n, n_act, n_s):
        raise ValueError("state buffer of the wrong size")
    q = state[:n]
    v = state[n:2 * n]
    a = state[2 * n:3 * n]
    o = 3 * n
    theta = state[o:o + 2]
    g = state[o + 2:o + 18].reshape((2, 8))
    jac = state[o + 18:o + 146].reshape((2, 8, 8))
    jrate = state[o + 146:o + 147]
    o += 147
    f_act = state[o:o + n_act]
    u_cmd = state[o + n_act:o + 2 * n_act]
    o += 2 * n_act
    y = state[o:o + n_s]
    yd = state[o + n_s:o + 2 * n_s]
    ys = state[o + 2 * n_s:o + 2 * n_s + 8]
    o += 2 * n_s + 8
    z = state[o:o + 4 * n_s].reshape((2, n_s, 2))
    resid = state[o + 4 * n_s:o + 5 * n_s]
    o += 5 * n_s
    stats = state[o:o + 4]
    info = state[o + 4:o + 5]
    return env_step(
        JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, h, w_lp, w_hp, q, v, a, theta, g, jac, jpiv,
        jrate, n_sub, unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag,
        k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
        newton_tol, max_newton, sens_rows, divergence_limit, y, yd, ys, z, mu_track, resid,
        stats, info)
