"""Harmonic (steady-state) unbalance response of the linear, or seal-linearised, system.

Each unbalance ``u`` on a rotor turning at ``w`` loads its node with
``Fx + i*Fy``-style components ``F^x = u w^2 e^{i phi}``, ``F^y = -i u w^2 e^{i phi}``
(so that ``Fx = u w^2 cos(w t + phi)``, ``Fy = u w^2 sin(w t + phi)``), and the linear
steady state is ``q(t) = sum_u Re(Q_u e^{i w_u t})`` with

    (K - w_u^2 M + i w_u D) Q_u = F^_u,      D = C + wL G_LP + wH G_HP.

Starting a time simulation from ``q(0), q'(0)`` of this state removes the start-up
transient that a sudden unbalance at full speed rings in the lightly damped modes.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from dualrotor_gym.model.assembly import RotorSystem
from dualrotor_gym.model.excitation import Unbalance

Array = NDArray[np.float64]


def unbalance_phasors(system: RotorSystem, lp_speed: float, hp_speed: float,
                      unbalance: Sequence[Unbalance]) -> list[tuple[float, NDArray[np.complex128]]]:
    """``(w_u, Q_u)`` for each unbalance: its frequency (rad/s) and complex response."""
    out = []
    D = system.damping(lp_speed, hp_speed)
    for u in unbalance:
        w = lp_speed if u.rotor == "LP" else hp_speed
        f = np.zeros(system.n_dof, dtype=np.complex128)
        ix = system.dof(u.rotor, u.node, "x")
        f[ix] = u.magnitude * w * w * np.exp(1j * u.phase)
        f[ix + 1] = -1j * u.magnitude * w * w * np.exp(1j * u.phase)
        q = np.linalg.solve(system.K - w * w * system.M + 1j * w * D, f)
        out.append((w, np.asarray(q, dtype=np.complex128)))
    return out


def unbalance_steady_state(system: RotorSystem, lp_speed: float, hp_speed: float,
                           unbalance: Sequence[Unbalance], t: float = 0.0
                           ) -> tuple[Array, Array]:
    """Displacements (m, rad) and velocities of the harmonic steady state at time ``t`` (s).

    ``system`` may carry a linearised seal (:func:`dualrotor_gym.model.stability.with_seal`).
    """
    q = np.zeros(system.n_dof)
    v = np.zeros(system.n_dof)
    for w, qu in unbalance_phasors(system, lp_speed, hp_speed, unbalance):
        e = np.exp(1j * w * t)
        q += np.real(qu * e)
        v += np.real(1j * w * qu * e)
    return q, v
