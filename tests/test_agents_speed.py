"""Speed-schedule baselines on short ``DualRotorSealSpeed-v1`` episodes."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import dualrotor_gym  # noqa: F401
from agents import make_agent
from agents.speed import COST_PATHS, PATHS

STEPS = 15


@pytest.mark.parametrize("env_id", ["DualRotorSealSpeed-v1", "DualRotorSealSpeed-v3"])
@pytest.mark.parametrize("name", ["ramp", "planner"])
def test_baseline_runs_toward_the_target(name: str, env_id: str) -> None:
    env = gym.make(env_id, max_episode_steps=STEPS, control_forces=True)
    agent = make_agent(name, env)
    obs, info = env.reset(seed=0)
    lp0 = info["lp_speed_rpm"]
    done, first = False, True
    while not done:
        a, _ = agent.predict(obs, episode_start=np.array([first]), deterministic=True)
        first = False
        assert a.shape == env.action_space.shape and np.all(np.abs(a) <= 1.0)
        obs, _, term, trunc, info = env.step(a)
        done = term or trunc
    # the LP spool ran at the full rate all along: 600 rad/s^2 x 15 x 0.5 ms = 4.5 rad/s
    assert info["lp_speed_rpm"] - lp0 == pytest.approx(4.5 * 30 / np.pi, rel=1e-9)
    assert info["status"] == "ok"


def test_ramp_lands_on_the_target_and_holds() -> None:
    # start 10 rad/s (95.5 rpm) below the target: 10 / 0.3 = 33.3 full-rate steps, then hold
    env = gym.make("DualRotorSealSpeed-v1", max_episode_steps=40, start_rpm=9000.0,
                   target_rpm=9000.0 + 10.0 * 30 / np.pi)
    agent = make_agent("ramp", env)
    obs, _ = env.reset(seed=1)
    for _ in range(40):
        a, _ = agent.predict(obs)
        obs, _, _, _, info = env.step(a)
    # the agent reads speeds and target from the float32 observation (normalised by the
    # operating speeds ~1129 and ~1466 rad/s): each is off by up to ~1466 * 2^-24 = 9e-5
    # rad/s, i.e. ~1e-5 of this 10 rad/s span (the mean over both spools of up to two
    # such errors each)
    assert info["track_distance"] == pytest.approx(0.0, abs=2e-5)


def test_planner_picks_the_cheapest_predicted_path() -> None:
    env = gym.make("DualRotorSealSpeed-v1")
    agent = make_agent("planner", env)
    obs, _ = env.reset(seed=0)
    _, state = agent.predict(obs[None, :], state=agent.initial_state(1))
    w, tgt = agent.speeds(obs[None, :].astype(np.float64))
    costs = [agent.predicted_cost(k, w[0], tgt[0]) for k in range(len(COST_PATHS))]
    assert state[0] == int(np.argmin(costs))


@pytest.fixture(scope="module")
def sched() -> tuple[gym.Env, object]:
    # 2 design speeds on a 20-mode design model: the design (two DAREs and the Kalman
    # start-up gains) is what costs; the switching is tested by the grid's end points
    env = gym.make("DualRotorSealSpeed-v1", control_forces=True, max_episode_steps=STEPS)
    return env, make_agent("lqg_sched", env, n_points=2, n_modes=20)


def test_scheduled_lqg_runs_and_switches_designs(sched: tuple[gym.Env, object]) -> None:
    env, agent = sched
    obs, _ = env.reset(seed=0)
    state = agent.initial_state(1)
    forces = []
    for i in range(STEPS):
        a, state = agent.predict(obs[None, :], state=state, episode_start=np.array([i == 0]))
        assert a.shape == (1, env.action_space.shape[0]) and np.all(np.abs(a) <= 1.0)
        forces.append(a[0, 2:])
        obs, _, _, _, info = env.step(a[0])
    assert info["status"] == "ok" and np.any(np.array(forces) != 0.0)  # the dampers act
    # the designs' operating speeds: the grid from the start (2000 rpm) to the top target
    assert agent.grid[0] == pytest.approx(2000 * np.pi / 30, rel=1e-12)
    assert agent.grid[-1] == pytest.approx(10780 * np.pi / 30, rel=1e-12)


def test_harmonic_rotation_is_a_rotation(sched: tuple[gym.Env, object]) -> None:
    _, agent = sched
    rng = np.random.default_rng(0)
    d = rng.normal(size=(3, 4 * agent.n_s))
    w = rng.uniform(100, 1500, (3, 2))
    out = agent._rotate(d, w)
    # each (c, s) phasor keeps its length; by angle w dt (first channel, LP phasor)
    np.testing.assert_allclose(np.hypot(out[:, 0::2], out[:, 1::2]),
                               np.hypot(d[:, 0::2], d[:, 1::2]), rtol=1e-14)
    ang = np.arctan2(out[:, 1], out[:, 0]) - np.arctan2(d[:, 1], d[:, 0])
    np.testing.assert_allclose(np.mod(ang - w[:, 0] * agent.dt + np.pi, 2 * np.pi) - np.pi,
                               0.0, atol=1e-12)


def _run_short(env: gym.Env, agent: object, steps: int = STEPS) -> tuple[np.ndarray, dict]:
    """A short episode of ``agent`` (seed 0): its actions and the last info."""
    obs, _ = env.reset(seed=0)
    state = agent.initial_state(1)
    acts = []
    for i in range(steps):
        a, state = agent.predict(obs[None, :], state=state, episode_start=np.array([i == 0]))
        assert a.shape == (1, env.action_space.shape[0]) and np.all(np.abs(a) <= 1.0)
        acts.append(a[0])
        obs, _, _, _, info = env.step(a[0])
    return np.array(acts), info


@pytest.fixture(scope="module")
def sched_env() -> gym.Env:
    return gym.make("DualRotorSealSpeed-v1", control_forces=True, max_episode_steps=STEPS)


def test_scheduled_velocity_interpolates_the_margin_gain(sched_env: gym.Env) -> None:
    from agents._design import design_model
    from agents.velocity import VelocityFeedbackAgent, collocation, margin_gain

    agent = make_agent("velocity_sched", sched_env, n_points=2, n_modes=20)
    ch = collocation(agent.views[-1])
    # each design speed's damping is the margin rule on its own (20-mode) design model
    dm = design_model(agent.views[-1], 20)
    assert agent.gains[-1] == margin_gain(dm, ch, agent.dt)[0]
    # linear in the LP speed between the design speeds, held beyond them
    mid = 0.5 * (agent.grid[0] + agent.grid[1])
    assert agent.gain(np.array([mid]))[0] == pytest.approx(agent.gains.mean(), rel=1e-12)
    assert agent.gain(np.array([0.0, 1e4])).tolist() == [agent.gains[0], agent.gains[-1]]
    acts, info = _run_short(sched_env, agent)
    assert info["status"] == "ok" and np.any(acts[1:, 2:] != 0.0)
    # the forces are the plain damper's at the damping interpolated at the speeds now
    obs, _ = sched_env.reset(seed=0)
    for _ in range(3):
        obs = sched_env.step(agent.predict(obs)[0])[0]
    u = sched_env.unwrapped
    w, _ = agent.ramp.speeds(obs[None, :].astype(np.float64))
    plain = VelocityFeedbackAgent.for_env(agent.views[0], gain=float(agent.gain(w[:, 0])[0]))
    prev = (np.full((1, 4), 1e-7), np.ones(1, dtype=bool))  # a previous displacement, m
    want, _ = plain.predict(obs[None, :], state=prev)
    got, _ = agent.predict(obs[None, :], state=prev)
    assert np.any(want != 0.0)
    # float32 actions of the same float64 product, c (v / F) vs (c v) / F: round-off
    np.testing.assert_allclose(got[0, u.n_speed:], want[0], rtol=1e-6)


def test_margin_gain_keeps_the_margin_and_beats_the_grid(sched_env: gym.Env) -> None:
    from agents._design import design_model, growth_rate
    from agents.scheduled import design_view
    from agents.velocity import closed_loop, collocation, gain_sweep, margin_gain

    view = design_view(sched_env.unwrapped, 400.0, 1.3 * 400.0)  # rad/s
    dm, ch, dt = design_model(view, 20), collocation(view), sched_env.unwrapped.control_dt
    gains = np.logspace(2, 6, 81)
    rates, ok = gain_sweep(dm, ch, dt, gains)
    c, rate = margin_gain(dm, ch, dt)
    open_loop = growth_rate(closed_loop(dm, 0.0, ch), dt)
    assert growth_rate(closed_loop(dm, 2.0 * c, ch), dt) <= open_loop + 1e-9
    assert rate == growth_rate(closed_loop(dm, c, ch), dt)
    assert rate <= rates[ok].min()  # the refinement never loses to the grid's pick


def test_scheduled_lqr_interpolates_its_gain(sched_env: gym.Env) -> None:
    from agents._design import dlqr
    from agents.lqr import lqr_weights

    agent = make_agent("lqr_sched", sched_env, n_points=2, n_modes=20)
    d = agent.designs[-1]
    np.testing.assert_array_equal(agent.K[-1], dlqr(d.A, d.B, *lqr_weights(d))[0])
    mid = 0.5 * (agent.grid[0] + agent.grid[1])
    np.testing.assert_allclose(agent.gain(mid), 0.5 * (agent.K[0] + agent.K[1]), rtol=1e-12,
                               atol=1e-12 * np.abs(agent.K).max())
    np.testing.assert_array_equal(agent.gain(0.0), agent.K[0])
    acts, info = _run_short(sched_env, agent)
    assert info["status"] == "ok" and np.any(acts[:, 2:] != 0.0)
    # the speeds follow the ramp: full LP rate all along (see the first test)
    assert np.all(acts[:, 0] == 1.0)
    obs = np.zeros((2, sched_env.observation_space.shape[0]))
    with pytest.raises(ValueError, match="batch size must be 1"):
        agent.predict(obs)


@pytest.mark.parametrize(("seal", "band"), [({}, True), ({"k_s": 1e7, "mu": 0.15}, False)])
def test_planner_rides_the_band_on_v2_where_the_seal_is_unstable(seal: dict, band: bool
                                                                 ) -> None:
    """v2 lets the HP below the LP: on the default seal (unstable everywhere, least so
    in the band, docs/speed_v1.md) the planner takes the band; on a seal stable over the
    plane (k_s 1e7, mu 0.15: -1.3 .. -3.5 1/s) it keeps rule 3's pick."""
    env = gym.make("DualRotorSealSpeed-v2", **seal)
    u = env.unwrapped
    assert u.hp_floor == 0.95 and u.seal_quadrature == "adaptive"
    agent = make_agent("planner", env)
    obs, _ = env.reset(seed=0)
    _, state = agent.predict(obs[None, :], state=agent.initial_state(1))
    assert (state[0] == PATHS.index("band")) == band
    if band:  # the first step heads for the band: the HP decelerates at its full rate
        a, _ = agent.predict(obs[None, :], state=state)
        assert a[0, 1] == -1.0


def test_v2_checks_its_floor_and_v1_never_rides_the_band() -> None:
    with pytest.raises(ValueError, match="hp_floor must be a number in"):
        gym.make("DualRotorSealSpeed-v2", hp_floor=1.2)
    agent = make_agent("planner", gym.make("DualRotorSealSpeed-v1"))
    assert agent.hp_floor == 1.05  # > BAND_RATIO: rule 4 is off (choose never runs it)


def test_one_interpolation_rule_for_scalars_and_matrices() -> None:
    from agents.scheduled import scheduled

    grid = np.array([100.0, 200.0, 400.0])  # rad/s
    vals = np.array([[1.0, 2.0], [3.0, 6.0], [7.0, 14.0]])
    # closed form (dyadic numbers: exact): a quarter of the way, on a grid point, the ends
    np.testing.assert_array_equal(scheduled(grid, vals, 250.0), [4.0, 8.0])
    np.testing.assert_array_equal(scheduled(grid, vals, 200.0), [3.0, 6.0])
    np.testing.assert_array_equal(scheduled(grid, vals, 50.0), vals[0])
    np.testing.assert_array_equal(scheduled(grid, vals, 900.0), vals[-1])
    # scalar rows alike, and np.interp's answer to round-off (another formula)
    ws = np.linspace(50.0, 450.0, 41)
    got = [float(scheduled(grid, vals[:, 0], w)) for w in ws]
    np.testing.assert_allclose(got, np.interp(ws, grid, vals[:, 0]), rtol=1e-15, atol=0)
    # an array of speeds: one row per speed, each the scalar call's bits
    np.testing.assert_array_equal(scheduled(grid, vals[:, 0], ws), got)
    np.testing.assert_array_equal(scheduled(grid, vals, ws[:3]),
                                  [scheduled(grid, vals, w) for w in ws[:3]])
