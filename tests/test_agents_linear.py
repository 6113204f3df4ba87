"""Model-based baselines: LQR / Kalman designs, closed loops, the agents' interfaces, and an
honest nonlinear check on the default unstable seal (k_s 5e7 N/m, mu 0.3, N0 50 N)."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import dualrotor_gym  # noqa: F401  (registers the ids)
from agents import make_agent
from agents._design import (
    DesignModel,
    design_model,
    dlqr,
    growth_rate,
    nominal_seal,
    seal_env,
    spectral_radius,
)
from agents.lqg import LQGAgent
from agents.lqr import FullStateLQRAgent, lqr_weights
from agents.velocity import DEFAULT_GAIN, VelocityFeedbackAgent, closed_loop, collocation
from dualrotor_gym.analysis.linear import StateSpace, discretize, state_space
from dualrotor_gym.dynamics.seal import SealParams
from dualrotor_gym.envs.seal_env import OBS_SCALE
from dualrotor_gym.envs.speed_env import DualRotorSealSpeedEnv


@pytest.fixture(scope="module")
def env() -> Any:
    e = gym.make("DualRotorSeal-v0")  # default: k_s 5e7, mu 0.3, N0 50 (unstable)
    yield e
    e.close()


@pytest.fixture(scope="module")
def dm(env: Any) -> Any:
    return design_model(env)


@pytest.fixture(scope="module")
def lqg(env: Any) -> LQGAgent:
    agent = make_agent("lqg", env)
    assert isinstance(agent, LQGAgent)
    return agent


# ---------------------------------------------------------------------------- design
def test_nominal_seal_is_the_prior_not_the_episode() -> None:
    e = gym.make("DualRotorSeal-v0", k_s=(2e7, 8e7), mu=(0.2, 0.4), N0=(40.0, 60.0))
    s = nominal_seal(e)
    # log-uniform k_s: geometric mean sqrt(2e7 * 8e7) = 4e7; the others: midpoints
    assert s.k_s == pytest.approx(4e7)
    assert s.mu == pytest.approx(0.3)
    assert s.N0 == pytest.approx(50.0)
    e.reset(seed=3)
    assert nominal_seal(e).k_s == pytest.approx(4e7)  # an episode's draw changes nothing


def test_speed_env_is_refused() -> None:
    # type check only: an uninitialised instance is enough (no model build)
    with pytest.raises(ValueError, match="not gain-scheduled"):
        seal_env(DualRotorSealSpeedEnv.__new__(DualRotorSealSpeedEnv))


def test_dlqr_scalar_closed_form() -> None:
    # x+ = a x + b u, cost q x^2 + r u^2: the Riccati equation
    #   P = a^2 P - a^2 b^2 P^2 / (r + b^2 P) + q
    # reduces to b^2 P^2 + (r (1 - a^2) - q b^2) P - q r = 0, whose positive root is P, and
    #   K = a b P / (r + b^2 P)
    a, b, q, r = 1.2, 0.5, 2.0, 3.0
    h = r * (1 - a * a) - q * b * b
    P_ref = (-h + math.sqrt(h * h + 4 * b * b * q * r)) / (2 * b * b)
    K_ref = a * b * P_ref / (r + b * b * P_ref)
    K, P = dlqr(np.array([[a]]), np.array([[b]]), np.array([[q]]), np.array([[r]]))
    # scalar arithmetic: round-off only
    assert P[0, 0] == pytest.approx(P_ref, rel=1e-12)
    assert K[0, 0] == pytest.approx(K_ref, rel=1e-12)
    assert abs(a - b * K[0, 0]) < 1


def test_rotor_riccati_residual_and_stable_closed_loop(dm: Any) -> None:
    Q, R = lqr_weights(dm)
    K, P = dlqr(dm.A, dm.B, Q, R)
    A, B = dm.A, dm.B
    res = A.T @ P @ A - A.T @ P @ B @ np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A) + Q - P
    # scipy's Schur solver on a 156-state problem: measured 1e-14 relative; 1e-10 leaves
    # four orders for other BLAS/LAPACK builds and is still far below any effect on K
    assert np.linalg.norm(res) <= 1e-10 * np.linalg.norm(P)
    assert spectral_radius(A) > 1  # the design point is unstable open loop (~ +4 1/s)
    assert spectral_radius(A - B @ K) < 1
    assert growth_rate(A - B @ K, dm.ss.dt) < 0


def test_lqg_closed_loop_is_the_separation_spectrum(lqg: LQGAgent, dm: Any) -> None:
    """The closed loop of the design plant (rotor states, no unbalance) with the agent's
    own ``_act`` (probed column by column: it is linear while nothing clips) has the
    eigenvalues of A - BK and of the estimator error map (I - LC) A_aug."""
    n_x, n_z, n_a = dm.A.shape[0], lqg.A.shape[0], lqg.n_act
    n = n_x + n_z + n_a
    eps = 1e-12  # small enough that no action clips
    X = eps * np.eye(n)  # columns: [x_k, z_k-1|k-1, a_k-1]
    x, z, a_prev = X[:n_x].T, X[n_x:n_x + n_z].T, X[n_x + n_z:].T
    obs = np.hstack([x @ dm.C.T / OBS_SCALE, np.ones((n, 2))])
    k = np.full(n, 10 ** 6, dtype=np.intp)  # steady-state gain
    a, (z_new, a_new, _) = lqg._act(obs, (z, a_prev, k), True)
    assert np.max(np.abs(a)) < 1
    x_new = x @ dm.A.T + a @ dm.B.T
    M = np.hstack([x_new, z_new, a_new]).T / eps
    K = lqg.K[:, :n_x]
    E = (np.eye(n_z) - lqg.L @ lqg.C) @ lqg.A
    lam = np.linalg.eigvals(M)
    expected = np.concatenate([np.linalg.eigvals(dm.A - dm.B @ K), np.linalg.eigvals(E)])
    # the remaining n_act eigenvalues belong to a_k-1, which the loop overwrites: zero
    dist = np.array([np.min(np.abs(lam - mu)) for mu in expected])
    # eigenvalues of order-1 moduli from a backward-stable solver: measured 4e-14; the
    # probe by eps = 1e-12 adds relative round-off ~1e-16 / 1e-12 * |entries| at worst
    assert np.max(dist) < 1e-7
    assert spectral_radius(M) < 1
    assert spectral_radius(E) < 1


def test_kalman_innovations_are_white_with_predicted_covariance(lqg: LQGAgent, dm: Any
                                                                ) -> None:
    """Simulate the filter's own linear model (design plant + harmonics) with its process
    and measurement noise, closed by the LQG agent; after the start-up gains have settled
    the normalised innovations must be zero-mean, white, of unit covariance."""
    assert lqg.W is not None and lqg.V is not None
    rng = np.random.default_rng(12345)
    A, B, C, W, V = lqg.A, lqg.B, lqg.C, lqg.W, lqg.V
    lw, uw = np.linalg.eigh(W)
    Wh = uw * np.sqrt(np.clip(lw, 0, None))
    Vh = np.linalg.cholesky(V)
    n_burn, n = 3000, 20000
    z = np.zeros(A.shape[0])
    state = lqg.initial_state(1)
    P = _prior_covariance(A, C, W, V, lqg.L)
    S = C @ P @ C.T + V
    Si = np.linalg.inv(np.linalg.cholesky(S))
    e = np.empty((n, C.shape[0]))
    for k in range(n_burn + n):
        y = C @ z + Vh @ rng.standard_normal(C.shape[0])
        prior = state[0] @ lqg.A.T + state[1] @ lqg.B.T
        obs = np.concatenate([y / OBS_SCALE, [1.0, 1.0]])[None, :]
        a, state = lqg.predict(obs, state)
        if k >= n_burn:
            e[k - n_burn] = Si @ (y - C @ prior[0])
        z = A @ z + B @ a[0].astype(np.float64) + Wh @ rng.standard_normal(A.shape[0])
    # 5 sigma of the sample statistics of n independent normal vectors: means 1/sqrt(n),
    # covariance entries sqrt(2/n) (diagonal) or 1/sqrt(n) (off-diagonal and lags)
    tol = 5.0 / math.sqrt(n)
    assert np.all(np.abs(e.mean(axis=0)) < tol)
    cov = e.T @ e / n
    assert np.all(np.abs(np.diag(cov) - 1) < math.sqrt(2) * tol)
    assert np.all(np.abs(cov - np.diag(np.diag(cov))) < tol)
    for lag in (1, 2, 5):
        assert np.all(np.abs(e[lag:].T @ e[:-lag] / n) < tol)


def _prior_covariance(A: np.ndarray, C: np.ndarray, W: np.ndarray, V: np.ndarray,
                      L: np.ndarray) -> np.ndarray:
    """Prior error covariance of the current estimator with gain L, by iterating the
    covariance recursion to its fixed point (independent of the Riccati solver)."""
    n = A.shape[0]
    # e_k+1|k = F e_k|k-1 - A L v_k + w_k, F = A (I - L C): P = sum_j F^j Q0 F^j'
    F = A @ (np.eye(n) - L @ C)
    P = A @ L @ V @ L.T @ A.T + W
    for _ in range(15):  # squaring: P_2m = P_m + F^m P_m F^m' (2^15 terms; rho(F) < 1)
        P = P + F @ P @ F.T
        F = F @ F
    return 0.5 * (P + P.T)


# ---------------------------------------------------------------------------- interfaces
def _random_obs(env: Any, rng: np.random.Generator, n_steps: int, n_rows: int) -> np.ndarray:
    o = rng.normal(0.0, 0.03, (n_steps, n_rows, env.observation_space.shape[0]))
    o[..., 4:6] = 1.0
    return o


@pytest.mark.parametrize("name", ["lqg", "velocity"])
def test_batched_predict_equals_rows_and_episode_start_resets(env: Any, lqg: LQGAgent,
                                                             name: str) -> None:
    agent = lqg if name == "lqg" else make_agent("velocity", env)
    obs = _random_obs(env, np.random.default_rng(0), 6, 3)
    state = agent.initial_state(3)
    batch = []
    for o in obs:
        a, state = agent.predict(o, state)
        batch.append(a)
    for r in range(3):
        st = agent.initial_state(1)
        for k, o in enumerate(obs):
            a, st = agent.predict(o[r], st)
            # the same float64 arithmetic, only batched: float32 output round-off
            np.testing.assert_allclose(a, batch[k][r], rtol=1e-6, atol=1e-7)
    # episode_start on row 1 equals a fresh start for that row
    a_reset, _ = agent.predict(obs[0], state, episode_start=np.array([False, True, False]))
    a_fresh, _ = agent.predict(obs[0][1], agent.initial_state(1))
    np.testing.assert_allclose(a_reset[1], a_fresh, rtol=1e-6, atol=1e-7)


def test_velocity_feedback_law(env: Any) -> None:
    agent = make_agent("velocity", env)
    assert isinstance(agent, VelocityFeedbackAgent) and agent.gain == DEFAULT_GAIN
    u = env.unwrapped
    y0 = np.array([1.0, -2.0, 0.5, 0.0, 1.0, 1.0])
    y1 = y0 + np.array([0.1, 0.2, -0.3, 0.05, 0.0, 0.0])
    a0, st = agent.predict(y0, agent.initial_state(1))
    np.testing.assert_array_equal(a0, 0.0)  # first step: no velocity yet
    a1, _ = agent.predict(y1, st)
    v = (y1[:4] - y0[:4]) * OBS_SCALE / u.control_dt  # m/s
    np.testing.assert_allclose(a1, np.clip(-DEFAULT_GAIN * v / u.force_limit, -1, 1),
                               rtol=1e-5)


def test_velocity_uses_observed_velocities(env: Any) -> None:
    u = env.unwrapped
    box = gym.spaces.Box(-10.0, 10.0, (10,))  # x,y at 2 supports, their rates, 2 speeds
    scale = OBS_SCALE * u.w_op[0]  # m/s per velocity observation unit
    agent = VelocityFeedbackAgent(box, u.action_space, 1e3, u.force_limit, u.control_dt,
                                  collocation(env), 4, scale)
    obs = np.array([1.0, 2.0, 3.0, 4.0, 0.1, -0.2, 0.3, 0.0, 1.0, 1.0])
    a, _ = agent.predict(obs, agent.initial_state(1))  # no differencing: used at once
    np.testing.assert_allclose(a, -1e3 * obs[4:8] * scale / u.force_limit, rtol=1e-6)


def test_actuator_lag_design() -> None:
    """With a first-order lag the design carries the force (action units): from rest, a unit
    action raises it over one control step by 1 - (1 - l)^n, l = 1 - exp(-dt / tau) per
    substep, which is exactly 1 - exp(-control_dt / tau); the LQR still stabilises."""
    tau = 1e-3
    e = gym.make("DualRotorSeal-v0", actuator_tau=tau)
    d = design_model(e)
    assert d.n_lag == 4
    n = d.A.shape[0]
    f = d.B[n - 4:, 0]
    # composition of 5 substeps in floating point: round-off only
    np.testing.assert_allclose(f, [-math.expm1(-5e-4 / tau), 0, 0, 0], atol=1e-14)
    Q, R = lqr_weights(d)
    K, _ = dlqr(d.A, d.B, Q, R)
    assert spectral_radius(d.A - d.B @ K) < 1
    u: Any = e.unwrapped
    u.reset(seed=0)
    q, v = u.plant.physical_state()
    x = d.project(q, v, u.plant.f_act)
    assert x.shape == (n,)


def test_velocity_needs_collocation() -> None:
    e = gym.make("DualRotorSeal-v0", actuators=("2#",), sensors=("3#",))
    with pytest.raises(ValueError, match="not sensed"):
        collocation(e)


def test_lqr_is_single_env_only(env: Any) -> None:
    agent = make_agent("lqr", env)
    assert isinstance(agent, FullStateLQRAgent)
    obs, _ = env.reset(seed=0)
    a, _ = agent.predict(obs)
    assert a.shape == (4,) and np.all(np.isfinite(a))
    with pytest.raises(ValueError, match="batch size must be 1"):
        agent.predict(np.stack([obs, obs]))


# ---------------------------------------------------------------------------- closed loops
def test_stable_case_stays_stable_in_the_linear_loop(env: Any, dm: Any, lqg: LQGAgent
                                                     ) -> None:
    """Designs at k_s 5e7 N/m on the stable plant k_s 1e7 N/m (mu 0.3, N0 50): the linear
    closed loops remain stable (velocity with its differentiator; LQG's plant+estimator)."""
    u = env.unwrapped
    seal = SealParams(k_s=1e7, N0=50.0, mu=0.3, r_s=dm.seal.r_s)
    plant = discretize(state_space(dm.model, u.w_op[0], u.w_op[1], dm.ss.actuator_dofs,
                                   dm.ss.sensor_dofs, seal=seal), u.control_dt)
    A, B, C = plant.A, plant.B * u.force_limit, plant.C
    assert spectral_radius(A) < 1
    pl = DesignModel(StateSpace(A, B, C, plant.actuator_dofs, plant.sensor_dofs,
                                plant.outputs, u.control_dt), dm.model, seal, dm.force_limit, 0)
    assert spectral_radius(closed_loop(pl, DEFAULT_GAIN, collocation(env))) < 1
    n_x, n_z = A.shape[0], lqg.A.shape[0]
    K, L, Aa, Ba, Ca = lqg.K, lqg.L, lqg.A, lqg.B, lqg.C
    IL = np.eye(n_z) - L @ Ca
    # x+ = A x - B K zhat;  zhat+ = IL (Aa - Ba K) zhat + L C x+
    M = np.block([[A, -B @ K], [L @ C @ A, IL @ (Aa - Ba @ K) - L @ C @ B @ K]])
    assert M.shape == (n_x + n_z,) * 2
    assert spectral_radius(M) < 1


def _episode(env: Any, agent: Any, seed: int, options: dict[str, float] | None = None
             ) -> np.ndarray:
    obs, _ = env.reset(seed=seed, options=options)
    agent.reset()
    res = []
    for _ in range(2000):
        a, _ = agent.predict(obs)
        obs, _, term, trunc, info = env.step(a)
        res.append(info["nonsync_residual_m"])
        assert not term, info["status"]
        if trunc:
            break
    return np.array(res)


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x ** 2)))


def test_nonlinear_default_unstable_case(env: Any, lqg: LQGAgent,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    """Full episodes (1 s; seeds 0, 1) of zero, velocity, LQG and the privileged LQR on the
    unstable default seal (nonlinear seal, designs at the nominal parameters).

    The episode starts with a kick (1e-7 m in 20 modes) before any action, so the first
    ~50 ms of non-synchronous vibration are nearly the same for every causal controller;
    the uncontrolled growth (~ +4 1/s) shows later. So the whole-episode ratio has a floor
    set by the kick, and the test asserts the issue's <= 0.2 on the second half (after the
    kick's transient) and only "better than nothing" on the whole episode; the measured
    numbers are printed (pytest -s shows them), not asserted.
    """
    agents = {"velocity": make_agent("velocity", env), "lqg": lqg,
              "lqr": make_agent("lqr", env)}
    for seed in (0, 1):
        zero = _episode(env, make_agent("zero", env), seed)
        h = zero.shape[0] // 2
        assert _rms(zero[-200:]) > _rms(zero[h - 200:h])  # uncontrolled: it grows
        ratios = {}
        for name, agent in agents.items():
            ns = _episode(env, agent, seed)
            ratios[name] = (_rms(ns) / _rms(zero), _rms(ns[h:]) / _rms(zero[h:]))
        with capsys.disabled():
            print(f"\nseed {seed}: nonsync RMS / zero's (whole episode, second half): "
                  + "; ".join(f"{k} {a:.3g}, {b:.3g}" for k, (a, b) in ratios.items()))
        assert ratios["lqg"][1] <= 0.2 and ratios["lqr"][1] <= 0.2
        assert all(a < 1 for a, _ in ratios.values())


def test_nonlinear_stable_case_not_destabilised(env: Any, lqg: LQGAgent) -> None:
    """k_s 1e7 N/m (stable, -2.9 1/s) with the designs for 5e7: at the end of the episode
    neither velocity feedback nor LQG leaves more non-synchronous vibration than none."""
    opts = {"k_s": 1e7}
    end = _rms(_episode(env, make_agent("zero", env), 1, opts)[-400:])
    for agent in (make_agent("velocity", env), lqg):
        assert _rms(_episode(env, agent, 1, opts)[-400:]) <= end, agent.name
