"""Fuzz both seal environments over their parameter ranges and random actions.

Parameters per example: a split ("train" / "test", the documented k_s and mu ranges of
:mod:`dualrotor_gym.envs.params`), k_s (log-uniform) and mu inside it, N0 in [25, 100] N
(half to twice the default), unbalance scale in [0, 4] (x G2.5), and for the speed env a
target in its default range. Actions: anything in [-3, 3] per component, with the extremes
+-1 and out-of-range values (clipped) drawn often. Each example is a short episode; every
observation must be finite and in the observation space, every reward finite, the reward
the sum of its terms, and nothing may raise.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import gymnasium as gym
import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dualrotor_gym.envs import DualRotorSealEnv
from dualrotor_gym.envs.params import SPLITS
from dualrotor_gym.envs.speed_env import DualRotorSealSpeedEnv

N_STEPS = 30
COMPONENT = st.one_of(st.sampled_from([-1.0, 1.0, -3.0, 3.0, 0.0]),
                      st.floats(-3.0, 3.0, allow_nan=False, width=32))


@cache
def make(kind: str) -> gym.Env[Any, Any]:
    """One environment per kind, built once (construction reduces the model)."""
    if kind == "seal":
        return DualRotorSealEnv()
    if kind == "speed":
        return DualRotorSealSpeedEnv()
    return DualRotorSealSpeedEnv(independent_hp=True, control_forces=True,
                                 observe_velocity=True, observe_action=True, band="none")


@st.composite
def episode(draw: st.DrawFn, kind: str) -> tuple[dict[str, float], int, list[list[float]]]:
    split = SPLITS[draw(st.sampled_from(sorted(SPLITS)))]
    lk = draw(st.floats(np.log(split.k_s[0]), np.log(split.k_s[1])))
    opts = {"k_s": float(np.clip(np.exp(lk), *split.k_s)), "mu": draw(st.floats(*split.mu)),
            "N0": draw(st.floats(25.0, 100.0)), "unbalance_scale": draw(st.floats(0.0, 4.0))}
    if kind != "seal":
        opts["target_rpm"] = draw(st.floats(9000.0, 10780.0))
    n_act = make(kind).action_space.shape[0]  # type: ignore[index]
    actions = draw(st.lists(st.lists(COMPONENT, min_size=n_act, max_size=n_act),
                            min_size=N_STEPS, max_size=N_STEPS))
    return opts, draw(st.integers(0, 2**31 - 1)), actions


def run_episode(kind: str, opts: dict[str, float], seed: int, actions: list[list[float]]
                ) -> None:
    env = make(kind)
    obs, info = env.reset(seed=seed, options=opts)
    assert obs in env.observation_space and np.all(np.isfinite(obs))
    assert np.isfinite(info["growth_rate"])
    for a in actions:
        act = np.asarray(a, dtype=np.float32)
        obs, r, terminated, truncated, info = env.step(act)
        assert obs.dtype == np.float32 and np.all(np.isfinite(obs))
        assert obs in env.observation_space
        assert np.isfinite(r)
        assert float(r) == sum(info["reward_terms"].values())
        assert info["clipped"] == int(np.count_nonzero(np.abs(act) > 1.0))
        assert not truncated
        if terminated:
            assert info["rub"] or info["diverged"]
            break


FUZZ = settings(max_examples=60, suppress_health_check=[HealthCheck.too_slow])


@FUZZ
@given(data=st.data())
def test_fuzz_seal_env(data: st.DataObject) -> None:
    run_episode("seal", *data.draw(episode("seal")))


@FUZZ
@given(data=st.data())
def test_fuzz_speed_env(data: st.DataObject) -> None:
    run_episode("speed", *data.draw(episode("speed")))


@FUZZ
@given(data=st.data())
def test_fuzz_speed_env_hp_and_forces(data: st.DataObject) -> None:
    run_episode("speed_forces", *data.draw(episode("speed_forces")))
