"""Linear stability of the seal-coupled system about the centred state.

The seal's analytic linearisation (:func:`dualrotor_gym.model.seal.seal_linearisation`,
valid while contact is full) adds ``K_s`` (not symmetric: friction-tilt coupling, rotating
damping, the preload moments) and ``C_s`` on the 8 seal DOFs. The system's damped modes
then tell stability: a mode with ``Re(lambda) > 0`` (negative damping ratio) grows as
``exp(Re(lambda) t)`` until contact loss limits it. The paper has no such analysis; the
time simulations (:mod:`dualrotor_gym.model.integrate`) check it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dualrotor_gym.errors import ParameterError
from dualrotor_gym.model.assembly import RotorSystem
from dualrotor_gym.model.modal import ModalResult, modal_analysis
from dualrotor_gym.model.seal import SealParams, seal_linearisation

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
                  n_modes: int | None = 40) -> StabilityMap:
    """Scan two seal parameters at fixed speeds (rad/s); see :class:`StabilityMap`.

    ``n_modes`` limits the modes searched to the lowest ones (None: all, including the
    highest FE modes, which a discretised shaft models poorly).
    """
    for name in (x_name, y_name):
        if name not in SCANNABLE:
            raise ParameterError(f"unknown SealParams field {name!r} to scan "
                                 f"(allowed: {', '.join(SCANNABLE)})")
    xs, ys = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    g = np.empty((ys.size, xs.size))
    f = np.empty_like(g)
    for i, yv in enumerate(ys):
        for j, xv in enumerate(xs):
            change: dict[str, Any] = {x_name: float(xv), y_name: float(yv)}
            p = dataclasses.replace(base, **change)
            m = seal_modes(system, lp_speed, hp_speed, p, n_modes=n_modes)
            g[i, j], k = growth_rate(m)
            f[i, j] = m.frequency_hz[k]
    return StabilityMap(x_name, y_name, xs, ys, g, f)
