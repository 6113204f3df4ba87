"""Slow, readable NumPy twins of the small numba kernels (as stumpy keeps ``tests/naive.py``).

Each twin states what its kernel computes in array notation, not how the kernel loops; the
comparisons are in ``tests/test_kernel_twins.py``. The big kernels have their own twins:
the seal (``tests/seal_reference.py``), the constant-speed Newmark engine (the Python loop
``dualrotor_gym/dynamics/_newmark_python.py``), the env steps (``simulate`` itself, see
``TWINS`` in ``tests/test_kernel_twins.py``).
"""

from __future__ import annotations

import bisect
from typing import Any

import numpy as np
import scipy.linalg as sla
from seal_reference import compression, face_state

from dualrotor_gym.dynamics.excitation import unbalance_force
from dualrotor_gym.dynamics.seal import seal_load
from dualrotor_gym.kernels.newmark import BETA, GAMMA


def phys(x: np.ndarray, rows: np.ndarray, idx: np.ndarray, use_rows: bool) -> np.ndarray:
    """Physical DOFs of the state ``x``: ``rows @ x`` (reduced model) or ``x[idx]``."""
    return rows @ x if use_rows else x[idx]


def add_phys_transpose(f: np.ndarray, rows: np.ndarray, idx: np.ndarray, use_rows: bool,
                       r: np.ndarray) -> np.ndarray:
    """``r + rows' f`` (reduced) or ``r`` with ``f`` added at ``idx`` (repeats add up)."""
    if use_rows:
        return r + rows.T @ f
    out = r.copy()
    np.add.at(out, idx, f)
    return out


def contact_integral(m: float, R: float, phi: float, h: np.ndarray, n: int = 200_000
                     ) -> float:
    """``int_0^2pi max(0, m + R cos(a - phi)) h(a) da`` by the midpoint rule on ``n`` nodes
    (``h`` given as a callable of the angle array): brute force over the whole circle."""
    a = (np.arange(n) + 0.5) * (2.0 * np.pi / n)
    return float(np.sum(np.maximum(0.0, m + R * np.cos(a - phi)) * h(a)) * 2.0 * np.pi / n)


def contact_state(y: np.ndarray, z0: float, r_s: float, face_sign: np.ndarray,
                  face_offset: np.ndarray, n_grid: int = 4096) -> int:
    """Worst contact state over the faces (0 full, 1 partial, 2 lost), by sampling each
    face's compression ``z0 + s*dz(a)`` (``seal_reference.compression``) around the ring."""
    a = np.linspace(0.0, 2.0 * np.pi, n_grid, endpoint=False)
    worst = 0
    for s, d in zip(face_sign, face_offset, strict=True):
        gap = z0 + s * compression(a, face_state(y, d), r_s)
        state = 2 if np.all(gap <= 0.0) else (0 if np.all(gap >= 0.0) else 1)
        worst = max(worst, state)
    return worst


def newmark_predictor(h: float, q: np.ndarray, v: np.ndarray, a: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
    """``alpha, beta`` with ``a' = c0 q' - alpha`` and ``v' = c1 q' + beta``: Newmark's
    ``a' = c0 (q' - q - h v) - (1/(2 beta) - 1) a`` and ``v' = v + h((1-gamma) a + gamma a')``
    written as affine functions of the new displacement ``q'``."""
    c0 = 1.0 / (BETA * h * h)
    alpha = c0 * (q + h * v) + (0.5 / BETA - 1.0) * a
    beta = v + h * (1.0 - GAMMA) * a - h * GAMMA * alpha
    return alpha, beta


def track_orders(y: np.ndarray, theta: np.ndarray, z: np.ndarray, mu: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """One LMS step of the 1x LP / 1x HP order tracker with complex phasors ``Z_k``:
    ``e = y - Re(sum_k Z_k e^{i theta_k})``, ``Z_k += mu e e^{-i theta_k}``; returns
    ``(e, z')`` with ``z'`` in the kernel's ``(2, n, 2)`` (re, im) layout."""
    Z = z[..., 0] + 1j * z[..., 1]  # (2, n)
    rot = np.exp(1j * np.asarray(theta))[:, None]  # (2, 1)
    e = y - np.real(np.sum(Z * rot, axis=0))
    Z = Z + mu * e[None, :] * np.conj(rot)
    return e, np.stack([Z.real, Z.imag], axis=-1)


def step_stats(y: np.ndarray, res: np.ndarray, seal: np.ndarray, z0: float, r_s: float,
               face_sign: np.ndarray, face_offset: np.ndarray) -> np.ndarray:
    """``[mean res^2, mean y^2, max support orbit radius, contact state]`` of a step (the
    channels come in (x, y) pairs per support)."""
    pairs = y[: y.size // 2 * 2].reshape(-1, 2)
    return np.array([np.mean(res**2), np.mean(y**2), np.max(np.hypot(pairs[:, 0], pairs[:, 1])),
                     contact_state(seal, z0, r_s, face_sign, face_offset)])


def apply_action(action: np.ndarray, force_limit: float) -> tuple[int, np.ndarray, np.ndarray]:
    """A single env's action as the released step did it in NumPy: ``(n_clipped, a, u)``
    with ``a`` the action (as float64) clipped to [-1, 1] and ``u = a * force_limit``;
    ``n_clipped = -1`` (and ``a, u`` empty) if an entry is not finite."""
    a = np.asarray(action, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        return -1, np.zeros(0), np.zeros(0)
    clipped = int(np.count_nonzero(np.abs(a) > 1.0))
    a = np.clip(a, -1.0, 1.0)
    return clipped, a, a * force_limit


def observe_sensors(y: np.ndarray, yd: np.ndarray | None, noise_y: np.ndarray | None,
                    noise_yd: np.ndarray | None, y_gain: float, yd_gain: float, bound: float,
                    speeds: np.ndarray, action: np.ndarray | None) -> np.ndarray:
    """The v0 observation (float32): clipped scaled displacements (plus noise), optionally
    the clipped scaled velocities (plus noise), the speeds, optionally the action."""
    def scaled(x: np.ndarray, gain: float, noise: np.ndarray | None) -> np.ndarray:
        x = x * gain
        return np.clip(x if noise is None else x + noise, -bound, bound)

    parts = [scaled(y, y_gain, noise_y)]
    if yd is not None:
        parts.append(scaled(yd, yd_gain, noise_yd))
    parts.append(speeds)
    if action is not None:
        parts.append(action)
    return np.concatenate(parts).astype(np.float32)


def restart_acceleration(plant: Any) -> np.ndarray:
    """``a = M^-1 (F - D v - K_eff q)`` of a ``SpeedPlant`` at its speeds now and its rates
    ``plant.rate`` (``D = C + wL G_LP + wH G_HP``, ``K_eff = K + wL' G_LP + wH' G_HP``, ``F``
    the actuator, unbalance and seal loads): the NumPy formula the single speed env ran
    before the kernel, term by term in the same order."""
    M, C, K, g_lp, g_hp = plant.mats
    w, wd = plant.speed, plant.rate
    f = plant.act_rows.T @ plant.f_act
    for u, rx, ry in zip(plant.unbalance, plant.unb_rows_x, plant.unb_rows_y, strict=True):
        k = 0 if u.rotor == "LP" else 1
        fx, fy = unbalance_force(u, float(plant.theta[k]), float(w[k]), float(wd[k]))
        f += rx * fx + ry * fy
    f += plant.Ts.T @ seal_load(plant.Ts @ plant.q, plant.Ts @ plant.v, float(w[0]),
                                float(w[1]), plant.params)
    q, v = plant.q, plant.v
    dv = C @ v + w[0] * (g_lp @ v) + w[1] * (g_hp @ v)
    kq = K @ q + wd[0] * (g_lp @ q) + wd[1] * (g_hp @ q)
    return sla.lu_solve(sla.lu_factor(M), f - dv - kq, check_finite=False)


def grid_growth(grid_lp: np.ndarray, grid_ratio: np.ndarray, growth: np.ndarray, lp: float,
                hp: float) -> float:
    """Bilinear interpolation of ``growth`` at LP speed ``lp`` and ratio ``hp / lp``, clamped
    to the grid, in plain floats with :mod:`bisect` (the version the speed envs ran before
    the kernel)."""
    gl, gr = grid_lp, grid_ratio
    x = min(max(float(lp), float(gl[0])), float(gl[-1]))
    y = min(max(float(hp) / float(lp), float(gr[0])), float(gr[-1]))
    i = min(max(bisect.bisect_left(gl, x) - 1, 0), len(gl) - 2)
    j = min(max(bisect.bisect_left(gr, y) - 1, 0), len(gr) - 2)
    x0, x1, y0, y1 = float(gl[i]), float(gl[i + 1]), float(gr[j]), float(gr[j + 1])
    tx, ty = (x - x0) / (x1 - x0), (y - y0) / (y1 - y0)
    g00, g10 = float(growth[i, j]), float(growth[i + 1, j])
    g01, g11 = float(growth[i, j + 1]), float(growth[i + 1, j + 1])
    return ((1 - tx) * (1 - ty) * g00 + tx * (1 - ty) * g10 + (1 - tx) * ty * g01
            + tx * ty * g11)
