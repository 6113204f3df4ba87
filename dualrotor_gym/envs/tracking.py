"""Causal order tracking of measured signals at control rate (``DualRotorSeal-v1``'s
residual observation), batched over environments.

The plant's kernel tracks the *true* support displacements for the reward (``nonsync``);
this module tracks what a real controller has: the *measured* (noisy) displacements and
velocities, once per control step. Per channel ``c`` and shaft order ``k`` (1x LP, 1x HP),
a complex phasor ``Z_kc`` models the synchronous part ``s_c = sum_k Re(Z_kc e^{i theta_k})``
at the known spin angles ``theta_k = w_k t`` (rad; a shaft encoder gives them), and an
adaptive notch (complex LMS) follows it:

    e_c  = y_c - s_c                      (the residual, observed)
    Z_kc += mu e_c e^{-i theta_k},        mu = 2 control_dt / track_tau

(the same law, written in real and imaginary parts, as the kernel's
:func:`~dualrotor_gym.envs._kernels.step.track_orders`). Its notches have a -3 dB
half-width of ``~1 / track_tau`` rad/s around each order, far from the seal's ~59 Hz mode
at the default ``track_tau`` = 0.02 s (1x LP 180 Hz, 1x HP 233 Hz).

The state is an array ``z`` of shape ``(n_env, 2, n_ch, 2)`` (env, order, channel, (re,
im)) owned by the caller (the env keeps it, the vector env stacks it), so that copying,
pickling and batching stay plain NumPy.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def tracker_gain(control_dt: float, track_tau: float) -> float:
    """LMS step ``mu = 2 control_dt / track_tau`` (-) of a tracker updated every
    ``control_dt`` s with time constant ``track_tau`` s."""
    return 2.0 * float(control_dt) / float(track_tau)


def track_residual(y: Array, theta: Array, z: Array, mu: float, out: Array) -> Array:
    """One tracker update of every env in the batch; returns ``out`` (the residuals).

    Parameters
    ----------
    y : ndarray (n_env, n_ch)
        Measured signals now (any unit; the phasors share it).
    theta : ndarray (n_env, 2)
        Spin angles of the LP and HP shafts now, rad.
    z : ndarray (n_env, 2, n_ch, 2)
        Phasors (re, im) per env, order and channel; updated in place.
    mu : float
        LMS step (:func:`tracker_gain`).
    out : ndarray (n_env, n_ch)
        Written with the residual ``e = y - s`` (before the update, as the kernel's).
    """
    c = np.cos(theta)[:, :, None]  # (n_env, 2, 1)
    s = np.sin(theta)[:, :, None]
    sync = np.sum(z[..., 0] * c - z[..., 1] * s, axis=1)  # (n_env, n_ch)
    np.subtract(y, sync, out=out)
    me = mu * out[:, None, :]
    z[..., 0] += me * c
    z[..., 1] -= me * s
    return out
