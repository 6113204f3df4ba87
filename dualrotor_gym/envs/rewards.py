"""The reward of ``DualRotorSeal-v1``: a log-amplitude score of the self-excited vibration.

Batched over environments (the single env passes arrays of one row), so that the env and
its native vector env compute the very same numbers. With ``ms`` a mean square amplitude
(m^2), the *level*

    L(ms) = ln(1 + ms / e0^2) / ln(1 + c^2 / e0^2),   clipped to [0, 1],

maps amplitudes between the floor ``e0`` (m) and the rub clearance ``c`` (m) onto [0, 1] on
a logarithmic scale: a growth or a decay by a factor changes ``L`` by the same amount at
1e-8 m and at 1e-5 m (for amplitudes well above ``e0``), which is what makes the growth
rate of the self-excited mode visible to a learner at any amplitude. The terms:

==========  ==========================================  =========================
term        value per step                              bounds
==========  ==========================================  =========================
nonsync     ``w_nonsync * (1 - L(mean_c e_c^2))``       [0, w_nonsync]
total       ``-w_total * L(mean_c x_c^2)``              [-w_total, 0]
effort      ``-w_effort * mean(action^2)``              [-w_effort, 0]
==========  ==========================================  =========================

with ``e_c`` the non-synchronous residual (true displacement minus its tracked 1x LP and
1x HP parts) and ``x_c`` the true displacement of sensor channel ``c``. ``nonsync`` is a
score (>= 0): an episode that ends early by rub or divergence forfeits the score of every
step it does not play, so failing is never cheaper than vibrating (a diverged step scores
``nonsync = 0`` and ``total = -w_total``, its values at the clearance).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def log_level(ms: Array, floor: float, clearance: float) -> Array:
    """``L(ms)`` of the module notes: ``ms`` mean squares (m^2), ``floor`` and
    ``clearance`` amplitudes (m, ``0 < floor < clearance``); values in [0, 1]."""
    scale = np.log1p((clearance / floor) ** 2)
    return np.clip(np.log1p(np.asarray(ms, dtype=np.float64) / floor ** 2) / scale,
                   0.0, 1.0)


def v1_reward_terms(ok: NDArray[np.bool_], ms_res: Array, ms_y: Array, action: Array,
                    weights: tuple[float, float, float], floor: float, clearance: float
                    ) -> dict[str, Array]:
    """The terms of the module notes for a batch of envs.

    Parameters
    ----------
    ok : ndarray of bool (n,)
        The step ended with a finite state (False: diverged, scored at the clearance).
    ms_res, ms_y : ndarray (n,)
        Mean squares over the sensor channels of the residual and of the displacement at
        the step's end, m^2 (ignored where not ``ok``).
    action : ndarray (n, n_act)
        The applied (clipped) actions, -.
    weights : (w_nonsync, w_total, w_effort)
    floor, clearance : float
        ``e0`` and ``c``, m.

    Returns
    -------
    dict
        ``{"nonsync", "total", "effort"}``, each an array (n,), in the order their sum is
        formed.
    """
    w_ns, w_tot, w_eff = weights
    lev_res = np.where(ok, log_level(np.where(ok, ms_res, 0.0), floor, clearance), 1.0)
    lev_y = np.where(ok, log_level(np.where(ok, ms_y, 0.0), floor, clearance), 1.0)
    a = np.asarray(action, dtype=np.float64)
    return {"nonsync": w_ns * (1.0 - lev_res), "total": -w_tot * lev_y,
            "effort": -w_eff * np.einsum("ij,ij->i", a, a) / a.shape[1]}
