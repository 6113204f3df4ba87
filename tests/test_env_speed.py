"""DualRotorSealSpeed-v0: the varying-speed kernel against simulate(), speeds, rewards, API."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest

import dualrotor_gym  # noqa: F401  (registers the environments)
from dualrotor_gym.analysis.modal import rpm_to_rad_s
from dualrotor_gym.dynamics.excitation import SpeedRamp
from dualrotor_gym.dynamics.integrate import simulate
from dualrotor_gym.dynamics.seal import SealForce
from dualrotor_gym.envs.speed_env import HP_FLOOR_RATIO, DualRotorSealSpeedEnv
from dualrotor_gym.errors import ParameterError

ENV_ID = "DualRotorSealSpeed-v0"
if ENV_ID not in gym.registry:  # until dualrotor_gym/__init__.py registers it
    gym.register(id=ENV_ID, entry_point="dualrotor_gym.envs.speed_env:DualRotorSealSpeedEnv",
                 max_episode_steps=4000)

KERNEL_RTOL = 1e-9  # as tests/test_env_seal.py: Newton's tolerance, far below physics


@pytest.fixture(scope="module")
def env() -> DualRotorSealSpeedEnv:
    """One stable-seal environment shared by the cheap tests."""
    return DualRotorSealSpeedEnv(k_s=1e7)


@pytest.mark.parametrize(("model", "n", "hp"), [("reduced", 300, None), ("full", 40, None),
                                               ("reduced", 150, -0.1)])
def test_fixed_rate_equals_simulate_speed_ramp(model: str, n: int, hp: float | None) -> None:
    """A constant rate command is a SpeedRamp of simulate()'s Python loop (w G q', w' G q,
    unbalance with angular acceleration, seal at the varying speeds); ``hp``: an
    independent HP rate command (HP decelerating while LP accelerates)."""
    e = DualRotorSealSpeedEnv(k_s=1e7, model=model, perturbation=1e-6, band="none",
                              independent_hp=hp is not None)
    e.reset(seed=1)
    p = e.plant
    act = np.array([0.7] if hp is None else [0.7, hp], np.float32)
    got, speeds = [], []
    for _ in range(n):
        _, _, term, _, info = e.step(act)
        assert not term, info["status"]
        assert info["envelope_clipped"] == 0
        got.append(info["support_displacement_m"])
        speeds.append(p.speed.copy())
    rate = float(act[0]) * e.rate_limits[0]  # the action is float32
    rate_h = e.ratio * rate if hp is None else float(act[1]) * e.rate_limits[1]
    t1 = 2.0 * n * e.control_dt  # the ramp goes on past the run's end
    w0 = p.w
    ramp = SpeedRamp(lp0=w0[0], lp1=w0[0] + rate * t1, hp0=w0[1], hp1=w0[1] + rate_h * t1,
                     t0=0.0, t1=t1)
    res = simulate(e.model, ramp, n * e.control_dt, e.dt, unbalance=p.unbalance,
                   forces=[SealForce(p.params, e.system.seal_dofs())], q0=e.q0, v0=e.v0,
                   record_every=p.n_sub, engine="python")
    assert res.status == "ok"
    cols = [res.channels.index(f"{b}.{c}") for b in e.sensors for c in "xy"]
    ref = np.asarray(res.q[1:, cols])
    np.testing.assert_allclose(np.array(got), ref, rtol=0,
                               atol=KERNEL_RTOL * np.max(np.abs(ref)))
    np.testing.assert_allclose(np.array(speeds), res.speeds[1:], rtol=1e-12)
    # the speeds did ramp: the test is not one of constant speed
    np.testing.assert_allclose(speeds[-1] - np.array(w0),
                               np.array([rate, rate_h]) * n * e.control_dt, rtol=1e-9)


def test_rate_change_restarts_acceleration_consistently(env: DualRotorSealSpeedEnv) -> None:
    """After a rate change the acceleration state satisfies the equation of motion with the
    new rate (what simulate() computes at t = 0)."""
    env.reset(seed=3)
    for a in (1.0, -0.3):
        env.step(np.array([a], np.float32))
    p = env.plant
    a_before = p.a.copy()
    p.rate[:] = (123.0, 123.0 * env.ratio)
    p.restart_acceleration()
    assert not np.allclose(p.a, a_before)
    p.rate[:] = p.rate_prev
    p.restart_acceleration()  # the carried state was consistent with the previous rate
    np.testing.assert_allclose(p.a, a_before, rtol=1e-6, atol=1e-9 * np.max(np.abs(a_before)))


def test_reward_is_sum_of_terms_and_speed_term(env: DualRotorSealSpeedEnv) -> None:
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        a = rng.uniform(-1, 1, 1).astype(np.float32)
        _, r, term, _, info = env.step(a)
        assert not term
        terms = info["reward_terms"]
        assert set(terms) == {"nonsync", "total", "effort", "speed"}
        assert r == pytest.approx(sum(terms.values()), rel=1e-12, abs=1e-15)
        assert all(v <= 0 for v in terms.values())
        assert terms["effort"] == pytest.approx(-env.weights[2] * float(a[0]) ** 2)
        wl = rpm_to_rad_s(info["lp_speed_rpm"])
        assert terms["speed"] == pytest.approx(
            -env.w_speed * ((wl - env.target) / env.target) ** 2)


def test_speeds_follow_ratio_and_observations(env: DualRotorSealSpeedEnv) -> None:
    obs, info = env.reset(seed=5, options={"target_rpm": 9500.0})
    assert info["target_rpm"] == 9500.0
    assert obs[-1] == pytest.approx(9500.0 / env.system.spec.lp_rpm, rel=1e-6)
    assert obs[-3] == pytest.approx(2000.0 / env.system.spec.lp_rpm, rel=1e-6)
    for _ in range(10):
        obs, _, _, _, info = env.step(np.array([1.0], np.float32))
        assert obs in env.observation_space
    w_l = 2000.0 + 10 * env.control_dt * env.rate_limits[0] * 30 / np.pi
    assert info["lp_speed_rpm"] == pytest.approx(w_l, rel=1e-10)
    assert info["hp_speed_rpm"] == pytest.approx(env.ratio * w_l, rel=1e-10)
    np.testing.assert_allclose(obs[-3:-1], [info["lp_speed_rpm"] / env.system.spec.lp_rpm,
                                            info["hp_speed_rpm"] / env.system.spec.hp_rpm],
                               rtol=1e-6)


def test_clipping_and_envelope_counted() -> None:
    e = DualRotorSealSpeedEnv(k_s=1e7, lp_envelope_rpm=(1000.0, 2010.0),
                              target_rpm=2005.0, band="none")
    e.reset(seed=0)
    _, _, _, _, info = e.step(np.array([3.0], np.float32))
    assert info["clipped"] == 1 and info["envelope_clipped"] == 0
    for _ in range(5):
        _, _, _, _, info = e.step(np.array([1.0], np.float32))
    assert info["clipped"] == 0 and info["envelope_clipped"] == 1
    assert info["lp_speed_rpm"] == pytest.approx(2010.0, rel=1e-10)
    _, _, _, _, info = e.step(np.array([1.0], np.float32))
    assert info["speed_rate"][0] == pytest.approx(0.0, abs=1e-6)
    _, _, _, _, info = e.step(np.array([-1.0], np.float32))
    assert info["envelope_clipped"] == 0
    assert info["speed_rate"][0] == pytest.approx(-e.rate_limits[0], rel=1e-9)


def test_independent_hp_and_forces() -> None:
    e = DualRotorSealSpeedEnv(k_s=1e7, independent_hp=True, control_forces=True,
                              band="none")
    assert e.action_space.shape == (6,)
    e.reset(seed=0)
    for _ in range(8):
        _, _, term, _, info = e.step(np.array([1.0, -1.0, 0.5, 0, 0, -0.5], np.float32))
        assert not term
    assert info["hp_speed_rpm"] < e.ratio * info["lp_speed_rpm"]  # HP went down
    assert info["hp_speed_rpm"] >= HP_FLOOR_RATIO * info["lp_speed_rpm"]
    np.testing.assert_allclose(info["actuator_force_n"], [100.0, 0.0, 0.0, -100.0])
    terms = info["reward_terms"]
    assert terms["effort"] == pytest.approx(-0.01 * (1 + 1 + 0.25 + 0.25) / 6)


def test_band_info() -> None:
    """The band scan: growth rates from start to target; the reduced model's agree with
    stability_vs_speed on the FE model."""
    e = DualRotorSealSpeedEnv(k_s=5e7, mu=0.4, band="full", band_points=2)
    _, info = e.reset(seed=0, options={"target_rpm": 10000.0})
    full = info["band"]
    e.band = "reduced"
    _, info = e.reset(seed=0, options={"target_rpm": 10000.0})
    red = info["band"]
    np.testing.assert_allclose(red["lp_rpm"], [2000.0, 10000.0])
    np.testing.assert_allclose(red["growth_rate"], full["growth_rate"], rtol=0.05, atol=0.2)
    assert red["max_growth_rate"] > 0 and red["unstable_lp_rpm"] is not None


def test_target_reachable_and_registration() -> None:
    e = gym.make(ENV_ID)
    spec = e.spec
    assert spec is not None and spec.max_episode_steps == 4000
    u = e.unwrapped
    assert isinstance(u, DualRotorSealSpeedEnv)
    hi = rpm_to_rad_s(float(np.max(u.target_range)))
    t_needed = (hi - rpm_to_rad_s(u._start_rpm)) / u.rate_limits[0]
    assert t_needed < 0.85 * spec.max_episode_steps * u.control_dt
    e.close()


def test_check_env_gymnasium_and_sb3() -> None:
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    made = gym.make(ENV_ID, k_s=1e7, band="none")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(made.unwrapped)
    sb3_check_env(made.unwrapped)
    with warnings.catch_warnings():  # gym.make's passive checker: fresh info objects
        warnings.simplefilter("error")
        made.reset(seed=0)
        for _ in range(3):
            made.step(made.action_space.sample())
    forces = gym.make(ENV_ID, k_s=1e7, band="none", independent_hp=True,
                      control_forces=True, observe_action=True, observe_velocity=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(forces.unwrapped)


def test_seeded_determinism_and_target_sampling() -> None:
    e1, e2 = DualRotorSealSpeedEnv(k_s=(2e7, 4e7)), DualRotorSealSpeedEnv(k_s=(2e7, 4e7))
    o1, i1 = e1.reset(seed=7)
    o2, i2 = e2.reset(seed=7)
    np.testing.assert_array_equal(o1, o2)
    assert 9000.0 <= i1["target_rpm"] <= 10780.0 and i1["target_rpm"] == i2["target_rpm"]
    acts = np.random.default_rng(1).uniform(-1, 1, (15, 1)).astype(np.float32)
    for a in acts:
        r1, r2 = e1.step(a), e2.step(a)
        np.testing.assert_array_equal(r1[0], r2[0])
        assert r1[1] == r2[1]
    targets = {e1.reset(seed=s)[1]["target_rpm"] for s in range(4)}
    assert len(targets) == 4


def test_pickle_round_trip(env: DualRotorSealSpeedEnv) -> None:
    env.reset(seed=2)
    for _ in range(5):
        env.step(np.array([0.8], np.float32))
    clone = pickle.loads(pickle.dumps(env))
    for a in (0.8, -0.2, 0.5):  # the rate changes: the restart state travels too
        r1 = env.step(np.array([a], np.float32))
        r2 = clone.step(np.array([a], np.float32))
        np.testing.assert_array_equal(r1[0], r2[0])
        assert r1[1] == r2[1]


def test_bad_actions_and_arguments(env: DualRotorSealSpeedEnv) -> None:
    env.reset(seed=0)
    for bad in (np.array([np.nan], np.float32), np.array([np.inf], np.float32),
                np.zeros(2, np.float32), np.zeros((1, 1), np.float32)):
        with pytest.raises(ValueError):
            env.step(bad)
    with pytest.raises(ParameterError):
        DualRotorSealSpeedEnv(lp_envelope_rpm=(1000.0, 30000.0))
    with pytest.raises(ParameterError):
        DualRotorSealSpeedEnv(target_rpm=12000.0)
    with pytest.raises(ParameterError):
        DualRotorSealSpeedEnv(band="exact")
    with pytest.raises(ParameterError):
        DualRotorSealSpeedEnv(independent_hp=True, hp_envelope_rpm=(1500.0, 11600.0))
    with pytest.raises(ParameterError):
        env.reset(options={"target_rpm": 500.0})
