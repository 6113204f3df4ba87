"""Numba kernel of one batched step at varying speeds: ``N`` rotors, one call a step.

Private; :class:`dualrotor_gym.envs.vector_speed_env.DualRotorSealSpeedVectorEnv` keeps the
states of ``N`` rotors in ``(N, ...)`` arrays and calls :func:`speed_step_batch` (serial)
or :func:`speed_step_batch_parallel` (``numba.prange`` over the rotors) once per control
step. Each rotor goes through the single env's kernels themselves, on its rows of the batch
arrays: :func:`dualrotor_gym.envs._kernels.speed_restart.restart_acceleration` where its
commanded rates changed, then :func:`dualrotor_gym.envs._kernels.speed.speed_env_step`, so
a rotor of the batch equals the single env bit for bit (their readable twins: the NumPy
formula in tests/naive.py and ``simulate()``, tests/test_env_speed.py). Unlike the
constant-speed batch kernel (``envs._kernels.vector``) there is no shared linear operator
to batch: the effective matrix depends on each rotor's speeds and is factorised per rotor
and substep; the gain is one Python call a step instead of ``N`` (restarts included) and
the rotors spread over numba's threads.

All arrays float64 C-contiguous unless stated (``active``, ``restart`` and ``lateral``
bool, ``codes``, ``n_uniform`` and ``unb_rotor`` int64, ``piv1`` int32).
"""

from __future__ import annotations

from numba import njit, prange

from dualrotor_gym.envs._kernels.speed import speed_env_step
from dualrotor_gym.envs._kernels.speed_restart import restart_acceleration

__all__ = ["speed_step_batch", "speed_step_batch_parallel"]


@njit(cache=True)
def _one(i, active, restart, codes, M, C, K, G_lp, G_hp, Ux, Uy, Ar, TsT, Ts, lu_t, piv1, h,
         w, wd, q, v, a, theta, g, n_sub, per_step, unb_mag, unb_phase, unb_rotor, f_act,
         u_cmd, lag, k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w,
         n_uniform, newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_yd, out_seal, z,
         mu_track, out_res, stats, info):
    """Rotor ``i`` of the batch through the single env's kernels (if active): the restart
    of its acceleration (if ``restart[i]``), then the control step."""
    if not active[i]:
        return
    if restart[i]:
        restart_acceleration(C, K, G_lp, G_hp, Ar, Ux, Uy, Ts, lu_t, piv1, w[i], wd[i], q[i],
                             v[i], a[i], theta[i], f_act[i], unb_mag[i], unb_phase, unb_rotor,
                             k_s[i], z0[i], mu[i], r_s[i], eps_v[i], face_sign[i],
                             face_offset[i], lateral[i], gl_x[i], gl_w[i], n_uniform[i])
    codes[i] = speed_env_step(
        M, C, K, G_lp, G_hp, Ux, Uy, Ar, TsT, Ts, h, w[i], wd[i], q[i], v[i], a[i], theta[i],
        g[i], n_sub, per_step, unb_mag[i], unb_phase, unb_rotor, f_act[i], u_cmd[i], lag,
        k_s[i], z0[i], mu[i], r_s[i], eps_v[i], face_sign[i], face_offset[i], lateral[i],
        gl_x[i], gl_w[i], n_uniform[i], newton_tol, max_newton, sens_rows, divergence_limit,
        out_y[i], out_yd[i], out_seal[i], z[i], mu_track, out_res[i], stats[i], info[i])


@njit(cache=True)
def speed_step_batch(active, restart, codes, M, C, K, G_lp, G_hp, Ux, Uy, Ar, TsT, Ts, lu_t,
                     piv1, h, w, wd, q, v, a, theta, g, n_sub, per_step, unb_mag, unb_phase,
                     unb_rotor, f_act, u_cmd, lag, k_s, z0, mu, r_s, eps_v, face_sign, face_offset,
                     lateral, gl_x, gl_w, n_uniform, newton_tol, max_newton, sens_rows,
                     divergence_limit, out_y, out_yd, out_seal, z, mu_track, out_res, stats,
                     info):
    """One control step of every active rotor (status codes into ``codes``).

    The arguments are :func:`~dualrotor_gym.envs._kernels.speed.speed_env_step`'s, the
    per-rotor ones (speeds ``w``, rates ``wd``, state, unbalance magnitudes, actuator
    state, seal parameters, outputs) with a leading axis of ``N`` rotors; ``active`` (N,)
    selects the rotors stepped, ``restart`` (N,) those whose acceleration is first made
    consistent with their new rates (:func:`~dualrotor_gym.envs._kernels.speed_restart.
    restart_acceleration`, with ``M``'s LU ``lu_t, piv1``); ``per_step`` (bool) is shared.
    """
    for i in range(active.shape[0]):
        _one(i, active, restart, codes, M, C, K, G_lp, G_hp, Ux, Uy, Ar, TsT, Ts, lu_t, piv1,
             h, w, wd, q, v, a, theta, g, n_sub, per_step, unb_mag, unb_phase, unb_rotor, f_act,
             u_cmd, lag, k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w,
             n_uniform, newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_yd,
             out_seal, z, mu_track, out_res, stats, info)


@njit(cache=True, parallel=True)
def speed_step_batch_parallel(active, restart, codes, M, C, K, G_lp, G_hp, Ux, Uy, Ar, TsT,
                              Ts, lu_t, piv1, h, w, wd, q, v, a, theta, g, n_sub, per_step,
                              unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag, k_s, z0, mu,
                              r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
                              newton_tol, max_newton, sens_rows, divergence_limit, out_y,
                              out_yd, out_seal, z, mu_track, out_res, stats, info):
    """:func:`speed_step_batch` with the rotors spread over numba's threads."""
    for i in prange(active.shape[0]):
        _one(i, active, restart, codes, M, C, K, G_lp, G_hp, Ux, Uy, Ar, TsT, Ts, lu_t, piv1,
             h, w, wd, q, v, a, theta, g, n_sub, per_step, unb_mag, unb_phase, unb_rotor, f_act,
             u_cmd, lag, k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w,
             n_uniform, newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_yd,
             out_seal, z, mu_track, out_res, stats, info)
