"""Controllers for the dual-rotor seal environments (zero, velocity feedback, LQR, LQG, PPO).

Every agent exposes stable-baselines3's
``predict(obs, state=None, episode_start=None, deterministic=False)``
(:class:`agents.base.Agent`). :func:`make_agent` builds one by name for a given env:

=============== ====================================================================
name            controller
=============== ====================================================================
zero            no control (:class:`agents.base.ZeroAgent`)
velocity        collocated velocity feedback, a tuned passive damper (:mod:`agents.velocity`)
static          static output feedback from the observed displacements and velocities, the
                memoryless linear reference (:mod:`agents.static`)
lqr             full-state LQR, privileged: reads the plant's true state (:mod:`agents.lqr`)
lqg             Kalman filter on the observations + LQR gain (:mod:`agents.lqg`)
ppo[:PATH]      stable-baselines3 PPO; no path: the shipped policy (:mod:`agents.ppo`)
ramp            ``DualRotorSealSpeed-v1``: maximum rate to the operating point
                (:mod:`agents.speed`)
planner         ``DualRotorSealSpeed-v1``: stability-aware schedule (:mod:`agents.speed`)
lqg_sched       ``DualRotorSealSpeed-v1`` with ``control_forces``: ramp + switched LQG dampers
                designed on a speed grid (:mod:`agents.scheduled`)
velocity_sched  the same with collocated velocity feedback, damping interpolated
                in the speed
lqr_sched       the same with the full-state LQR (privileged), gain interpolated in the speed
=============== ====================================================================

Layering: agents import :mod:`dualrotor_gym` (model and envs); nothing in
:mod:`dualrotor_gym.model` or :mod:`dualrotor_gym.envs` imports agents.
"""

from __future__ import annotations

from typing import Any

from agents.base import Agent, ZeroAgent

AGENTS = ("zero", "velocity", "static", "lqr", "lqg", "ppo", "ramp", "planner", "lqg_sched",
          "velocity_sched", "lqr_sched")

#: the gain-scheduled damper agents of :mod:`agents.scheduled`, by name
SCHEDULED = {"lqg_sched": "ScheduledLQGAgent", "velocity_sched": "ScheduledVelocityAgent",
             "lqr_sched": "ScheduledLQRAgent"}


def make_agent(spec: str, env: Any, **kwargs: Any) -> Agent:
    """The agent named ``spec`` (``"zero"``, ``"velocity"``, ``"static"``, ``"lqr"``, ``"lqg"``,
    ``"ppo"`` or ``"ppo:PATH"``) designed for ``env`` (a ``DualRotorSeal-v0`` env, wrapped or
    not; the design uses its configuration and nominal parameters, never an episode's true
    seal parameters except for the privileged full-state ``lqr``'s state access).

    Raises
    ------
    ValueError
        Unknown agent name (the message lists the allowed ones).
    """
    name, _, path = str(spec).partition(":")
    if name not in AGENTS:
        raise ValueError(f"unknown agent {spec!r}; allowed: {', '.join(AGENTS)} "
                         "(ppo:PATH for a saved policy)")
    if path and name != "ppo":
        raise ValueError(f"only ppo takes a path (ppo:PATH), got {spec!r}")
    if name == "zero":
        u = env.unwrapped if hasattr(env, "unwrapped") else env
        return ZeroAgent(u.observation_space, u.action_space)
    if name == "velocity":
        from agents.velocity import VelocityFeedbackAgent
        return VelocityFeedbackAgent.for_env(env, **kwargs)
    if name == "static":
        from agents.static import StaticGainAgent
        return StaticGainAgent.for_env(env, **kwargs)
    if name == "lqr":
        from agents.lqr import FullStateLQRAgent
        return FullStateLQRAgent.for_env(env, **kwargs)
    if name in ("ramp", "planner"):
        from agents.speed import PlannerAgent, RampAgent
        return (RampAgent if name == "ramp" else PlannerAgent).for_env(env, **kwargs)
    if name in SCHEDULED:
        from agents import scheduled
        return getattr(scheduled, SCHEDULED[name]).for_env(env, **kwargs)
    if name == "lqg":
        from agents.lqg import LQGAgent
        return LQGAgent.for_env(env, **kwargs)
    from agents.ppo import PPOAgent
    return PPOAgent.load(path or None, env=env, **kwargs)


__all__ = ["AGENTS", "Agent", "ZeroAgent", "make_agent"]
