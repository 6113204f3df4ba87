"""Numba kernel: the per-episode stability grid of the speed envs, interpolated.

Private; ``DualRotorSealSpeed-v1``'s ``info["growth_rate_now"]`` is :func:`grid_growth` of
the episode's grid (:meth:`dualrotor_gym.envs.speed_env_v1.DualRotorSealSpeedV1Env.
stability_grid`) at the speeds now, the single env through
:func:`dualrotor_gym.envs.speed_env_v1.grid_growth`, the vector env through
:func:`grid_growth_batch` (one call for all envs). Its readable twin is
``tests/naive.py``'s ``grid_growth`` (the plain-float and :mod:`bisect` version the envs
ran before, the same operations in the same order: equal bit for bit, tested).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["grid_growth", "grid_growth_batch"]


@njit(cache=True)
def grid_growth(grid_lp, grid_ratio, growth, lp, hp):
    """Bilinear interpolation of ``growth`` (len(grid_lp), len(grid_ratio)) at LP speed
    ``lp`` and ratio ``hp / lp``, clamped to the grid (the grids ascending)."""
    gl, gr = grid_lp, grid_ratio
    x = min(max(lp, gl[0]), gl[-1])
    y = min(max(hp / lp, gr[0]), gr[-1])
    i = min(max(np.searchsorted(gl, x) - 1, 0), gl.shape[0] - 2)
    j = min(max(np.searchsorted(gr, y) - 1, 0), gr.shape[0] - 2)
    x0, x1, y0, y1 = gl[i], gl[i + 1], gr[j], gr[j + 1]
    tx, ty = (x - x0) / (x1 - x0), (y - y0) / (y1 - y0)
    g00, g10 = growth[i, j], growth[i + 1, j]
    g01, g11 = growth[i, j + 1], growth[i + 1, j + 1]
    return ((1 - tx) * (1 - ty) * g00 + tx * (1 - ty) * g10 + (1 - tx) * ty * g01
            + tx * ty * g11)


@njit(cache=True)
def grid_growth_batch(grid_lp, grid_ratio, growth, w, out):
    """:func:`grid_growth` of env ``i``'s grid ``growth[i]`` at its speeds ``w[i]`` (LP,
    HP) into ``out[i]``, for every env of a batch."""
    for i in range(w.shape[0]):
        out[i] = grid_growth(grid_lp, grid_ratio, growth[i], w[i, 0], w[i, 1])
