"""Numba kernels of the single seal env's step around the plant: the action in, the
observation out.

Private; :class:`dualrotor_gym.envs.seal_env.DualRotorSealEnv` calls :func:`apply_action`
before and :func:`observe_sensors` after each plant step. Each replaces a handful of NumPy
calls on arrays of 2-8 entries (each ~1-2 us of call overhead on the development machine,
more than its arithmetic) by one call, with the very same arithmetic: every value is the
one NumPy's element-wise operations give (one IEEE operation per element, in the same
order), so the rollouts do not change by a bit.

All float arrays are float64 except ``obs`` (float32); C-contiguous, writeable.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["apply_action", "observe_sensors"]


@njit(cache=True)
def apply_action(action, force_limit, a_out, u_cmd):
    """Check, clip and scale a single env's action; the number of clipped entries.

    Returns -1 and writes nothing if an entry of ``action`` (n,) is not finite; otherwise
    writes the action clipped to [-1, 1] into ``a_out`` (n,) and ``a_out * force_limit``
    (N) into ``u_cmd`` (n,) and returns how many entries were outside [-1, 1].
    """
    n = action.shape[0]
    for i in range(n):
        if not math.isfinite(action[i]):
            return -1
    clipped = 0
    for i in range(n):
        x = action[i]
        if x > 1.0:
            x = 1.0
            clipped += 1
        elif x < -1.0:
            x = -1.0
            clipped += 1
        a_out[i] = x
        u_cmd[i] = x * force_limit
    return clipped


@njit(cache=True)
def observe_sensors(y, yd, noise_y, noise_yd, y_gain, yd_gain, bound, speeds, action, obs):
    """The v0 observation into ``obs`` (float32): ``clip(y * y_gain + noise_y)``, then (if
    ``yd`` is not empty) ``clip(yd * yd_gain + noise_yd)``, each clipped to
    ``[-bound, bound]``, then ``speeds`` (2,), then ``action`` (may be empty).

    ``noise_y`` / ``noise_yd`` are the sensor noise already in observation units (empty:
    none). The gains are the reciprocal scales (1/m, s/m).
    """
    n_s = y.shape[0]
    has_noise = noise_y.shape[0] > 0
    for c in range(n_s):
        x = y[c] * y_gain
        if has_noise:
            x += noise_y[c]
        obs[c] = max(min(x, bound), -bound)
    i = n_s
    if yd.shape[0] > 0:
        for c in range(n_s):
            x = yd[c] * yd_gain
            if has_noise:
                x += noise_yd[c]
            obs[i + c] = max(min(x, bound), -bound)
        i += n_s
    obs[i] = speeds[0]
    obs[i + 1] = speeds[1]
    for k in range(action.shape[0]):
        obs[i + 2 + k] = action[k]
