"""Linear stability of the seal-coupled system about the centred state.

The seal's analytic linearisation (:func:`dualrotor_gym.dynamics.seal.seal_linearisation`,
valid while contact is full) adds ``K_s`` (not symmetric: friction-tilt coupling, rotating
damping, the preload moments) and ``C_s`` on the 8 seal DOFs. The system's damped modes
then tell stability: a mode with ``Re(lambda) > 0`` (negative damping ratio) grows as
``exp(Re(lambda) t)`` until contact loss limits it. The paper has no such analysis; the
time simulations (:mod:`dualrotor_gym.dynamics.integrate`) check it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dualrotor_gym.analysis.modal import ModalResult, modal_analysis
from dualrotor_gym.dynamics.seal_linear import seal_linearisation
from dualrotor_gym.dynamics.seal_params import SealParams
from dualrotor_gym.errors import ParameterError
from dualrotor_gym.fe.assembly import RotorSystem
from dualrotor_gym.parallel import SERIAL, Backend, map_tasks

# SealParams and seal_linearisation come from their numba-free modules, not from
# dynamics.seal, which loads the seal kernels: ~1 s of numba import in this process and in
# every sweep worker, for nothing a linear analysis uses

Array = NDArray[np.float64]
SCANNABLE = ("k_s", "N0", "mu", "r_s")  # numeric SealParams fields a map can vary


def with_seal(system: RotorSystem, lp_speed: float, hp_speed: float,
              params: SealParams) -> RotorSystem:
    """A copy of ``system`` with the seal linearised at the given speeds (rad/s) added."""
    if system.spec.seal is None:
        raise ParameterError("the rotor file marks no seal node pair ([seal] table)")
    k_s, c_s = seal_linearisation(lp_speed, hp_speed, params)
    d = system.seal_dofs()
    K = np.array(system.K)
    C = np.array(system.C)
    K[np.ix_(d, d)] += k_s
    C[np.ix_(d, d)] += c_s
    K.setflags(write=False)
    C.setflags(write=False)
    return dataclasses.replace(system, K=K, C=C)


def seal_modes(system: RotorSystem, lp_speed: float, hp_speed: float, params: SealParams,
               n_modes: int | None = None) -> ModalResult:
    """Damped modes of the seal-coupled linearised system at speeds in rad/s."""
    return modal_analysis(with_seal(system, lp_speed, hp_speed, params), lp_speed, hp_speed,
                          n_modes=n_modes)


def growth_rate(m: ModalResult) -> tuple[float, int]:
    """Largest ``Re(lambda)`` (1/s) over the modes and the index of that mode."""
    i = int(np.argmax(m.eigenvalues.real))
    return float(m.eigenvalues.real[i]), i


@dataclass(frozen=True)
class StabilityMap:
    """Largest growth rate over a grid of two seal parameters.

    Attributes
    ----------
    x_name, y_name : str
        SealParams fields varied ("k_s", "mu", "N0", "r_s").
    x, y : ndarray
        Their values.
    growth : ndarray
        (len(y), len(x)) largest Re(lambda), 1/s; > 0 is unstable.
    frequency_hz : ndarray
        Damped frequency of the least stable mode, Hz.
    """

    x_name: str
    y_name: str
    x: Array
    y: Array
    growth: Array
    frequency_hz: Array


def stability_map(system: RotorSystem, lp_speed: float, hp_speed: float, base: SealParams,
                  x_name: str, x: Array, y_name: str, y: Array,
                  n_modes: int | None = 40, *, backend: Backend = SERIAL,
                  progress: bool = False) -> StabilityMap:
    """Scan two seal parameters at fixed speeds (rad/s); see :class:`StabilityMap`.

    ``n_modes`` limits the modes searched to the lowest ones (None: all, including the
    highest FE modes, which a discretised shaft models poorly). The grid points are
    independent tasks on ``backend`` (:mod:`dualrotor_gym.parallel`: serial, local
    processes or Ray), each with one BLAS thread: the map does not depend on it.
    ``progress``: a progress bar over the points (stderr).
    """
    for name in (x_name, y_name):
        if name not in SCANNABLE:
            raise ParameterError(f"unknown SealParams field {name!r} to scan "
                                 f"(allowed: {', '.join(SCANNABLE)})")
    xs, ys = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    points = [{x_name: float(xv), y_name: float(yv)} for yv in ys for xv in xs]
    out = map_tasks(_map_point, points, backend=backend,
                    shared=(system, float(lp_speed), float(hp_speed), base, n_modes),
                    progress=progress, desc="stability", unit="point")
    g = np.array([o[0] for o in out], dtype=np.float64).reshape(ys.size, xs.size)
    f = np.array([o[1] for o in out], dtype=np.float64).reshape(ys.size, xs.size)
    return StabilityMap(x_name, y_name, xs, ys, g, f)


def _map_point(shared: tuple[RotorSystem, float, float, SealParams, int | None],
               change: dict[str, Any]) -> tuple[float, float]:
    """One grid point's task: the largest growth rate (1/s) and its frequency (Hz) with the
    seal parameters ``change`` (field -> value) set on the base."""
    system, lp_speed, hp_speed, base, n_modes = shared
    m = seal_modes(system, lp_speed, hp_speed, dataclasses.replace(base, **change),
                   n_modes=n_modes)
    g, k = growth_rate(m)
    return g, float(m.frequency_hz[k])


@dataclass(frozen=True)
class SpeedStability:
    """Least stable mode of the seal-coupled system along a speed line.

    Attributes
    ----------
    lp_speeds, hp_speeds : ndarray
        Speeds, rad/s.
    growth : ndarray
        Largest Re(lambda) at each speed, 1/s (> 0 unstable).
    frequency_hz : ndarray
        Its damped frequency, Hz.
    whirl, rotor : tuple of str
        Its whirl direction and dominant rotor at each speed.
    """

    lp_speeds: Array
    hp_speeds: Array
    growth: Array
    frequency_hz: Array
    whirl: tuple[str, ...]
    rotor: tuple[str, ...]


def stability_vs_speed(system: RotorSystem, lp_speeds: ArrayLike, params: SealParams,
                       speed_ratio: float | None = None, n_modes: int | None = 40
                       ) -> SpeedStability:
    """Growth rate of the least stable mode at each LP speed (rad/s) along the ratio.

    The linearisation needs ``wL != wH`` at every speed (the friction direction is
    undefined at equal speeds); a ratio of 1 raises ParameterError.
    """
    ratio = system.spec.speed_ratio if speed_ratio is None else float(speed_ratio)
    lps = np.asarray(lp_speeds, dtype=np.float64)
    if lps.ndim != 1 or lps.size == 0 or not np.all(np.isfinite(lps)) or np.any(lps <= 0):
        raise ParameterError("lp_speeds must be a 1-D array of finite speeds > 0 (rad/s)")
    g, f, wh, ro = [], [], [], []
    for w in lps:
        m = seal_modes(system, float(w), ratio * float(w), params, n_modes=n_modes)
        gi, i = growth_rate(m)
        g.append(gi)
        f.append(float(m.frequency_hz[i]))
        wh.append(m.whirl[i])
        ro.append(m.rotor[i])
    return SpeedStability(lps, ratio * lps, np.array(g), np.array(f), tuple(wh), tuple(ro))


def zero_crossings(x: ArrayLike, g: ArrayLike) -> list[float]:
    """Where ``g(x)`` changes sign (linear interpolation between samples; exact zeros
    count once)."""
    xs, gs = np.asarray(x, dtype=np.float64), np.asarray(g, dtype=np.float64)
    out: list[float] = []
    for i in range(xs.size):
        if gs[i] == 0.0:
            out.append(float(xs[i]))
        elif i + 1 < xs.size and gs[i] * gs[i + 1] < 0.0:
            out.append(float(xs[i] - gs[i] * (xs[i + 1] - xs[i]) / (gs[i + 1] - gs[i])))
    return out


def stability_boundary(m: StabilityMap) -> dict[str, Any]:
    """The zero-growth boundary of a stability map, read along both grid directions.

    Returns ``{"along_x": [{y_name: y, x_name: [crossings]}, ...] (per y value),
    "along_y": [{x_name: x, y_name: [crossings]}, ...] (per x value), "stable_fraction":
    share of grid points with growth < 0}``; crossings interpolated linearly (field units).
    """
    g = np.asarray(m.growth)
    along_x = [{m.y_name: float(yv), m.x_name: zero_crossings(m.x, g[i])}
               for i, yv in enumerate(m.y)]
    along_y = [{m.x_name: float(xv), m.y_name: zero_crossings(m.y, g[:, j])}
               for j, xv in enumerate(m.x)]
    return {"along_x": along_x, "along_y": along_y,
            "stable_fraction": float(np.mean(g < 0)) if g.size else 0.0}
