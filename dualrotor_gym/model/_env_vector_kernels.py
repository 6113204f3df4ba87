"""Numba kernel of one batched environment step: :func:`_env_kernels.env_step` per rotor.

Private; :class:`dualrotor_gym.envs.vector_env.DualRotorSealVectorEnv` keeps the state of
``N`` rotors in ``(N, ...)`` arrays and calls :func:`env_step_batch` (serial loop) or
:func:`env_step_batch_parallel` (``numba.prange`` over the rotors) once per control step.
Each rotor is advanced by the unchanged single-env kernel :func:`_env_kernels.env_step` on
row views of the batch arrays, so a rotor of the batch follows the same arithmetic as a
single environment. The matrices that depend only on the model, the speeds and the
substep (``J^-1 M``, ``J^-1 D``, ``ZT``, ...) are shared; the seal parameters, the unbalance
magnitudes and the state are per rotor. Rotors with ``active[i]`` false are skipped (their
code is left as it was).

All arrays are float64 C-contiguous and writeable unless stated (``lateral`` bool,
``n_uniform`` int64, ``unb_rotor`` int64, ``active`` bool, ``codes`` int64).
"""

from __future__ import annotations

from numba import njit, prange

from dualrotor_gym.model._env_kernels import env_step

__all__ = ["env_step_batch", "env_step_batch_parallel"]


@njit(cache=True)
def _one(
    i, JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, h, w_lp, w_hp,
    q, v, a, theta, g, n_sub, unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_yd, out_seal,
    z, mu_track, out_res, stats, info,
):
    """:func:`env_step` of rotor ``i`` on the rows ``[i]`` of the batch arrays."""
    return env_step(
        JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, h, w_lp, w_hp,
        q[i], v[i], a[i], theta[i], g[i], n_sub, unb_mag[i], unb_phase, unb_rotor,
        f_act[i], u_cmd[i], lag,
        k_s[i], z0[i], mu[i], r_s[i], eps_v[i], face_sign[i], face_offset[i], lateral[i],
        gl_x[i], gl_w[i], n_uniform[i], newton_tol, max_newton,
        sens_rows, divergence_limit, out_y[i], out_yd[i], out_seal[i],
        z[i], mu_track, out_res[i], stats[i], info[i])


@njit(cache=True)
def env_step_batch(
    active, codes, JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, h, w_lp, w_hp,
    q, v, a, theta, g, n_sub, unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_yd, out_seal,
    z, mu_track, out_res, stats, info,
):
    """One control step of every active rotor, one after the other (status into ``codes``).

    Parameters
    ----------
    active : (N,) bool
        Rotors to step.
    codes : (N,) int64
        Status codes of :func:`env_step` (``OK``, ...), written for the active rotors.
    JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, h, w_lp, w_hp, n_sub, unb_phase, unb_rotor, lag
        Shared by all rotors, as for :func:`env_step` (matrices in state coordinates,
        ``h`` in s, speeds in rad/s).
    q, v, a, theta, g, f_act, u_cmd, out_y, out_yd, out_seal, z, out_res, stats, info
        Per-rotor state and outputs, shape ``(N, *single_shape)``, updated in place.
    unb_mag : (N, n_unb)
        Unbalance ``m * e`` per rotor (kg m).
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform
        Seal parameters per rotor, shape ``(N, *single_shape)``.
    newton_tol, max_newton, sens_rows, divergence_limit, mu_track
        Shared, as for :func:`env_step`.
    """
    for i in range(active.shape[0]):
        if active[i]:
            codes[i] = _one(
                i, JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, h, w_lp, w_hp,
                q, v, a, theta, g, n_sub, unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag,
                k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w,
                n_uniform, newton_tol, max_newton, sens_rows, divergence_limit,
                out_y, out_yd, out_seal, z, mu_track, out_res, stats, info)


@njit(cache=True, parallel=True)
def env_step_batch_parallel(
    active, codes, JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, h, w_lp, w_hp,
    q, v, a, theta, g, n_sub, unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag,
    k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w, n_uniform,
    newton_tol, max_newton, sens_rows, divergence_limit, out_y, out_yd, out_seal,
    z, mu_track, out_res, stats, info,
):
    """:func:`env_step_batch` with the rotors spread over numba's threads (``prange``).

    The rotors are independent, so the result is the same as the serial loop's (each
    rotor's arithmetic does not depend on the thread that runs it).
    """
    for i in prange(active.shape[0]):
        if active[i]:
            codes[i] = _one(
                i, JiM, JiD, ZuxT, ZuyT, ZaT, ZT, TsZ, TsT, h, w_lp, w_hp,
                q, v, a, theta, g, n_sub, unb_mag, unb_phase, unb_rotor, f_act, u_cmd, lag,
                k_s, z0, mu, r_s, eps_v, face_sign, face_offset, lateral, gl_x, gl_w,
                n_uniform, newton_tol, max_newton, sens_rows, divergence_limit,
                out_y, out_yd, out_seal, z, mu_track, out_res, stats, info)
