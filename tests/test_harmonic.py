"""Harmonic unbalance steady state: the linear closed form a time run can start from."""

from __future__ import annotations

import numpy as np
from test_integrate import rotor

from dualrotor_gym.analysis.harmonic import unbalance_steady_state
from dualrotor_gym.dynamics.excitation import ConstantSpeed, Unbalance
from dualrotor_gym.dynamics.integrate import simulate


def test_starting_on_the_harmonic_steady_state_removes_the_transient() -> None:
    """Two unbalances at two speeds: started on the superposed steady state, the run stays
    on it (up to Newmark's O((w dt)^2) frequency shift), while a start from rest rings."""
    sysm = rotor(damping=300.0)
    wl, wh = 600.0, 800.0
    u = [Unbalance("LP", 2, 1e-4), Unbalance("HP", 1, 5e-5, phase=0.7)]
    q0, v0 = unbalance_steady_state(sysm, wl, wh, u)
    dt, t_end = 1e-5, 0.02
    res = simulate(sysm, ConstantSpeed(wl, wh), t_end, dt, unbalance=u, q0=q0, v0=v0,
                   record_all=True)
    cold = simulate(sysm, ConstantSpeed(wl, wh), t_end, dt, unbalance=u, record_all=True)
    assert res.q_all is not None and cold.q_all is not None
    exact = np.array([unbalance_steady_state(sysm, wl, wh, u, t=t)[0] for t in res.t])
    scale = np.max(np.abs(exact))
    err = np.max(np.abs(res.q_all - exact)) / scale
    # the discrete steady state sits at Wd = (2/dt) tan(W dt/2): a relative operator shift of
    # (W dt)^2/12 = 5e-6, amplified near resonance and ringing the free modes at that level
    assert err < 1e-3
    assert np.max(np.abs(cold.q_all - exact)) / scale > 20 * err  # from rest it rings
