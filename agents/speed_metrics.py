"""Run-up metrics of ``DualRotorSealSpeed-v1``.

:func:`speed_rollout` records a :class:`SpeedTrace` (the post-action ``info`` of each
step, through :func:`agents.metrics.rollout`); :func:`speed_metrics` scores it.
:func:`agents.evaluate.evaluate` (and ``dualrotor-gym evaluate``) reports these metrics for
a ``DualRotorSealSpeed-v1`` env, with the protocol's seeds, statistics and JSON contract.

Per-episode metrics (SI units; ``dt`` the control interval):

=================  =========================================================================
return             sum of rewards
time_to_target_s   first time the LP speed is within ``band`` (relative, default 1%) of its
                   target and the HP speed within ``band`` of its own (NaN: never)
overshoot          ``max(0, max_t wL - tL) / tL`` (-)
unstable_time_s    time with the grid's growth rate at the speeds now > 0
                   (``info["growth_rate_now"]``)
crossing_peak_m    largest radial support amplitude while a spool is within ``crit_band``
                   (relative, 5%) of one of its critical speeds (NaN: no crossing)
crossing_rms_m     RMS of the support displacements over those steps
nonsync_rms_m      RMS of the non-synchronous residual over the episode
effort             RMS actuator force, N
failure            1 for rub or divergence
=================  =========================================================================

Critical speeds: the unbalance criticals of the default model (``analysis.campbell`` on
the shipped engine, as quoted by ``DualRotorSealSpeed-v0``): LP 2756, 4113, 8173 rpm of LP
speed, HP 3172, 6479 rpm of HP speed (:data:`DEFAULT_CRITICALS_RPM`); pass others for
another rotor file.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.metrics import EpisodeTrace, rms, rollout

Array = NDArray[np.float64]
DEFAULT_CRITICALS_RPM = {"LP": (2756.0, 4113.0, 8173.0), "HP": (3172.0, 6479.0)}
SPEED_METRICS = ("return", "time_to_target_s", "overshoot", "unstable_time_s",
                 "crossing_peak_m", "crossing_rms_m", "nonsync_rms_m", "effort", "failure")
#: the unit of each metric (the CLI's table)
SPEED_UNITS = {"return": "-", "time_to_target_s": "s", "overshoot": "-",
               "unstable_time_s": "s", "crossing_peak_m": "m", "crossing_rms_m": "m",
               "nonsync_rms_m": "m", "effort": "N"}


def is_speed_task(env: Any) -> bool:
    """Whether ``env`` (wrapped or not) is a ``DualRotorSealSpeed-v1`` (or ``-v2``) env:
    the envs these metrics score (:func:`agents.evaluate.evaluate` picks them for it)."""
    from dualrotor_gym.envs.speed_env_v1 import DualRotorSealSpeedV1Env

    return isinstance(getattr(env, "unwrapped", env), DualRotorSealSpeedV1Env)


@dataclass(frozen=True)
class SpeedTrace:
    """One episode, a row per step: ``t`` (s), ``reward``, speeds ``lp_rpm``/``hp_rpm``,
    targets ``target_rpm`` (2,), ``growth`` (1/s), ``displacement`` and ``residual``
    (steps, channels; m), ``force`` (steps, actuators; N), ``status``."""

    t: Array
    reward: Array
    lp_rpm: Array
    hp_rpm: Array
    target_rpm: tuple[float, float]
    growth: Array
    displacement: Array
    residual: Array
    force: Array
    status: str


#: the per-step ``info`` entries a speed trace records beyond :func:`agents.metrics.rollout`'s
SPEED_INFO_KEYS = ("lp_speed_rpm", "hp_speed_rpm", "growth_rate_now")
#: the reset ``info`` entries it records (the operating point, rpm)
SPEED_RESET_KEYS = ("target_rpm", "hp_target_rpm")


def speed_trace(tr: EpisodeTrace) -> SpeedTrace:
    """The :class:`SpeedTrace` of a :func:`agents.metrics.rollout` record made with
    ``info_keys=SPEED_INFO_KEYS, reset_keys=SPEED_RESET_KEYS``."""
    s, e = tr.steps_info, tr.episode_info
    return SpeedTrace(tr.t, tr.reward, s["lp_speed_rpm"], s["hp_speed_rpm"],
                      (float(e["target_rpm"]), float(e["hp_target_rpm"])),
                      s["growth_rate_now"], tr.displacement, tr.residual, tr.force, tr.status)


def speed_rollout(env: Any, agent: Any, seed: int) -> SpeedTrace:
    """One deterministic episode of ``agent`` from ``env.reset(seed=seed)``
    (:func:`agents.metrics.rollout`) as a :class:`SpeedTrace`."""
    return speed_trace(rollout(env, agent, seed, True, SPEED_INFO_KEYS, SPEED_RESET_KEYS))


def speed_metrics(tr: SpeedTrace, band: float = 0.01, crit_band: float = 0.05,
                  criticals_rpm: dict[str, tuple[float, ...]] | None = None
                  ) -> dict[str, float]:
    """The metrics of the module notes for one trace."""
    crit = DEFAULT_CRITICALS_RPM if criticals_rpm is None else criticals_rpm
    t_l, t_h = tr.target_rpm
    dt = float(tr.t[0]) if tr.t.size else 0.0  # t of the first step = one interval
    inside = (np.abs(tr.lp_rpm - t_l) <= band * t_l) & (np.abs(tr.hp_rpm - t_h) <= band * t_h)
    near = np.zeros(tr.t.size, dtype=bool)
    for speeds, cs in ((tr.lp_rpm, crit.get("LP", ())), (tr.hp_rpm, crit.get("HP", ()))):
        for c in cs:
            near |= np.abs(speeds - c) <= crit_band * c
    x = tr.displacement
    radial = np.hypot(x[:, 0::2], x[:, 1::2]) if x.size else np.zeros((0, 1))
    return {
        "return": float(np.sum(tr.reward)),
        "time_to_target_s": float(tr.t[np.argmax(inside)]) if inside.any() else float("nan"),
        "overshoot": max(0.0, float(np.max(tr.lp_rpm)) - t_l) / t_l if tr.t.size else 0.0,
        "unstable_time_s": dt * int(np.count_nonzero(tr.growth > 0)),
        "crossing_peak_m": float(radial[near].max()) if near.any() else float("nan"),
        "crossing_rms_m": rms(x[near]) if near.any() else float("nan"),
        "nonsync_rms_m": rms(tr.residual), "effort": rms(tr.force),
        "failure": float(tr.status in ("rub", "diverged"))}


__all__ = ["DEFAULT_CRITICALS_RPM", "SPEED_INFO_KEYS", "SPEED_METRICS", "SPEED_RESET_KEYS",
           "SPEED_UNITS", "SpeedTrace", "is_speed_task", "speed_metrics", "speed_rollout",
           "speed_trace"]
