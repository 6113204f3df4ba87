"""DualRotorSeal-v0: the step kernel against simulate(), rewards, parameters, API quality."""

from __future__ import annotations

import pickle
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from numpy.typing import NDArray

import dualrotor_gym  # noqa: F401  (registers the environments)
from dualrotor_gym.analysis.stability import growth_rate, seal_modes
from dualrotor_gym.dynamics.excitation import ConstantSpeed
from dualrotor_gym.dynamics.integrate import simulate
from dualrotor_gym.dynamics.seal import SealForce
from dualrotor_gym.envs import DualRotorSealEnv
from dualrotor_gym.envs.params import SPLITS
from dualrotor_gym.errors import ParameterError

ZERO = np.zeros(4, dtype=np.float32)


@pytest.fixture(scope="module")
def env() -> DualRotorSealEnv:
    """One stable-seal environment (k_s 1e7: growth -2.9 1/s) shared by the cheap tests."""
    return DualRotorSealEnv(k_s=1e7)


def rollout(e: DualRotorSealEnv, actions: list[NDArray[np.float32]]) -> NDArray[np.float64]:
    """True support displacements (m) after each step."""
    out = []
    for a in actions:
        _, _, term, _, info = e.step(a)
        assert not term, info["status"]
        out.append(info["support_displacement_m"])
    return np.array(out)


def reference(e: DualRotorSealEnv, n_steps: int, **kw: Any) -> NDArray[np.float64]:
    """simulate() from the episode's initial state, support channels at the control steps."""
    p = e.plant
    n_sub = p.n_sub
    res = simulate(e.model, ConstantSpeed(*p.w), n_steps * e.control_dt, e.dt,
                   unbalance=p.unbalance, q0=e.q0, v0=e.v0, record_every=n_sub, **kw)
    assert res.status == "ok"
    cols = [res.channels.index(f"{b}.{c}") for b in e.sensors for c in "xy"]
    return np.asarray(res.q[1:, cols])


# Tolerance of env-kernel vs simulate(): the env kernel solves each step's Newton system on
# the 8 seal DOFs with J^-1 M, J^-1 D precomputed, a linear load extrapolation as its start
# and a chord iteration on a Jacobian kept across substeps that stops at Newton's tolerance
# (by the increment or by the increment times the measured contraction rate), the simulate()
# engines run full Newton on all DOFs; both converge to the same discrete solution to
# Newton's tolerance (1e-10 relative per step) plus round-off amplified by cond(J) (small).
# Observed: 7.5e-13 of the peak (reduced, 400 steps), 2.3e-12 (full, 100 steps), 2.6e-13
# (constant force), 8.9e-11 over the strongly nonlinear partial contact run (there the kept
# Jacobian's first-order load update carries its error); 1e-9 leaves room for the
# accumulation over other runs and is far below physics.
KERNEL_RTOL = 1e-9


@pytest.mark.parametrize("model", ["reduced", "full"])
def test_zero_action_equals_simulate(model: str) -> None:
    e = DualRotorSealEnv(k_s=1e7, model=model, perturbation=1e-6)
    e.reset(seed=1)
    n = 400 if model == "reduced" else 100
    got = rollout(e, [ZERO] * n)
    ref = reference(e, n, forces=[SealForce(e.plant.params, e.system.seal_dofs())],
                    engine="numba")
    np.testing.assert_allclose(got, ref, rtol=0, atol=KERNEL_RTOL * np.max(np.abs(ref)))


def test_partial_contact_equals_simulate() -> None:
    """Strongly unstable seal from a 20 um kick: contact is partly lost during the run (the
    Gauss-Legendre arc branch of the seal kernels), and the kernel still equals simulate()."""
    e = DualRotorSealEnv(k_s=5e7, mu=0.5, perturbation=2e-5, rub_clearance=1e-3)
    e.reset(seed=4)
    got, contact = [], set()
    for _ in range(600):
        _, _, term, _, info = e.step(ZERO)
        assert not term
        got.append(info["support_displacement_m"])
        contact.add(info["contact"])
    assert "partial" in contact  # not vacuous: the nonlinear branch was exercised
    ref = reference(e, 600, forces=[SealForce(e.plant.params, e.system.seal_dofs())],
                    engine="numba")
    np.testing.assert_allclose(np.array(got), ref, rtol=0,
                               atol=KERNEL_RTOL * np.max(np.abs(ref)))  # observed 8.9e-11


def test_newton_jacobian_is_kept_over_full_contact_and_renewed_when_it_must() -> None:
    """The chord cache of envs._kernels.newton.seal_newton: a reset empties it; over full contact
    (k_s 1e7, small state) the Jacobian of the first substep serves the whole run (its bits
    unchanged) and substeps stop after one iteration on its measured rate; over strongly
    nonlinear partial contact (the run of test_partial_contact_equals_simulate, which
    checks the values) it is renewed."""
    from dualrotor_gym.envs._kernels import newton as ek

    e = DualRotorSealEnv(k_s=1e7, perturbation=1e-6)
    e.reset(seed=1)
    assert e.plant.jpiv[8] == ek.JAC_NONE
    e.step(ZERO)
    kept = e.plant.jac.copy()
    assert e.plant.jpiv[8] == ek.JAC_KEPT and np.any(kept != 0.0)
    accepted = 0
    for _ in range(200):
        _, _, _, _, info = e.step(ZERO)
        assert info["contact"] == "full"
        accepted = max(accepted, int(e.plant.jpiv[10]))
    np.testing.assert_array_equal(e.plant.jac, kept)
    # the second iteration's increment is round-off there: substeps stop after one
    assert e.plant.jrate[0] < 1e-8 and accepted == ek.RATE_SUBSTEPS
    e = DualRotorSealEnv(k_s=5e7, mu=0.5, perturbation=2e-5, rub_clearance=1e-3)
    e.reset(seed=4)
    renewed = 0
    for _ in range(600):
        before = e.plant.jac.copy()
        e.step(ZERO)
        renewed += not np.array_equal(e.plant.jac, before)
    assert 0 < renewed < 600  # renewed where needed, not every step


class ConstantForce:
    """A constant force on given DOFs as a NonlinearForce of simulate(). The first call is
    simulate's initial acceleration at t = 0, where the env's actuators are still at zero
    (the action acts from the first step on), so it returns zero then."""

    def __init__(self, dofs: list[int], force: NDArray[np.float64]) -> None:
        self.dofs = np.array(dofs, dtype=np.intp)
        self.force = force
        self.calls = 0

    def evaluate(self, q: Any, v: Any, lp: float, hp: float) -> tuple[Any, Any, Any]:
        self.calls += 1
        n = self.dofs.size
        f = self.force if self.calls > 1 else np.zeros(n)
        return f.copy(), np.zeros((n, n)), np.zeros((n, n))


def test_constant_action_equals_simulate_with_constant_force() -> None:
    e = DualRotorSealEnv(k_s=1e7, force_limit=50.0)
    e.reset(seed=2)
    action = np.array([0.5, -0.3, 0.2, 1.0], dtype=np.float32)
    n = 150
    got = rollout(e, [action] * n)
    dofs = [d for b in e.actuators for d in e.system.bearing_dofs(b)]
    force = ConstantForce(dofs, 50.0 * action.astype(np.float64))
    ref = reference(e, n, forces=[SealForce(e.plant.params, e.system.seal_dofs()), force],
                    engine="python")
    # the force visibly moves the supports (50 N on 2e7 N/m bearings: ~um): not vacuous
    assert np.max(np.abs(got - rollout_zero(e, n))) > 1e-7
    np.testing.assert_allclose(got, ref, rtol=0, atol=KERNEL_RTOL * np.max(np.abs(ref)))


def rollout_zero(e: DualRotorSealEnv, n: int) -> NDArray[np.float64]:
    e.reset(seed=2)
    return rollout(e, [ZERO] * n)


def test_actuator_lag_is_first_order() -> None:
    tau = 2e-3
    e = DualRotorSealEnv(k_s=1e7, actuator_tau=tau, force_limit=100.0)
    e.reset(seed=0)
    a = np.array([1.0, 0.0, -0.5, 0.0], dtype=np.float32)
    for k in range(1, 4):
        _, _, _, _, info = e.step(a)
        expect = 100.0 * a * (1.0 - np.exp(-k * e.control_dt / tau))  # exact for ZOH substeps
        np.testing.assert_allclose(info["actuator_force_n"], expect, rtol=1e-12, atol=1e-12)


def test_reward_is_sum_of_terms_and_weights_apply(env: DualRotorSealEnv) -> None:
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        a = rng.uniform(-1, 1, 4).astype(np.float32)
        _, r, _, _, info = env.step(a)
        terms = info["reward_terms"]
        assert set(terms) == {"nonsync", "total", "effort"}
        assert all(v <= 0.0 for v in terms.values())
        assert r == pytest.approx(sum(terms.values()), rel=1e-12)
        assert terms["effort"] == pytest.approx(-0.01 * float(np.mean(a.astype(float) ** 2)))


@pytest.mark.parametrize("k_s, unstable", [(1e7, False), (5e7, True)])
def test_nonsync_term_separates_self_excitation(k_s: float, unstable: bool) -> None:
    """Zero action, 1.5 s from a 1 um perturbation: the non-synchronous term is ~0 on a
    stable seal (growth -2.9 1/s) and dominates the vibration on an unstable one (+4 1/s)."""
    e = DualRotorSealEnv(k_s=k_s)
    _, info = e.reset(seed=3, options={"perturbation": 1e-6})
    assert (info["growth_rate"] > 0) == unstable
    ns, tot = [], []
    for _ in range(3000):
        _, _, term, _, info = e.step(ZERO)
        assert not term
        ns.append(-info["reward_terms"]["nonsync"] / 1.0)  # unweighted (w_nonsync = 1)
        tot.append(-info["reward_terms"]["total"] / 0.1)  # unweighted (w_total = 0.1)
    ratio = np.mean(ns[-200:]) / np.mean(tot[-200:])  # residual power / total power
    if unstable:
        assert ratio > 0.6  # observed 1.07: the growing whirl is nearly all the motion
    else:
        assert ratio < 0.02  # observed 2e-6: perturbation decayed, 1x LP/HP removed
    print(f"k_s {k_s:g}: residual / total power over the last 0.1 s = {ratio:.3g}")


def test_growth_rate_matches_full_model_stability() -> None:
    e = DualRotorSealEnv(k_s=5e7)
    _, info = e.reset(seed=0)
    m = seal_modes(e.system, *e.plant.w, e.plant.params, n_modes=40)
    sigma, i = growth_rate(m)
    # the 60-mode ROM keeps the seal's static correction: the same mode to < 1% (obs. 1e-5)
    assert info["growth_rate"] == pytest.approx(sigma, rel=1e-2)
    assert info["growth_frequency_hz"] == pytest.approx(m.frequency_hz[i], rel=1e-2)
    assert info["seal"]["k_s"] == 5e7 and info["contact"] == "full"


def test_parameters_ranges_options_splits() -> None:
    e = DualRotorSealEnv(k_s=(2e7, 4e7), mu=(0.1, 0.2), N0=(40.0, 60.0))
    seen = []
    for s in range(5):
        _, info = e.reset(seed=s)
        p = info["seal"]
        assert 2e7 <= p["k_s"] <= 4e7 and 0.1 <= p["mu"] <= 0.2 and 40 <= p["N0"] <= 60
        seen.append(p["k_s"])
    assert len(set(seen)) == 5
    _, info = e.reset(seed=0, options={"k_s": 3.3e7, "mu": 0.15})
    assert info["seal"]["k_s"] == 3.3e7 and info["seal"]["mu"] == 0.15
    tr, te = SPLITS["train"], SPLITS["test"]
    assert tr.k_s[1] < te.k_s[0] and tr.mu[1] < te.mu[0]  # disjoint
    _, info = DualRotorSealEnv(split="test").reset(seed=0)
    assert te.k_s[0] <= info["seal"]["k_s"] <= te.k_s[1] and info["growth_rate"] > 0
    with pytest.raises(ParameterError, match="split"):
        DualRotorSealEnv(split="validation")
    with pytest.raises(ParameterError, match="reset option"):
        e.reset(options={"kS": 1.0})
    with pytest.raises(ParameterError, match="low <= high"):
        DualRotorSealEnv(k_s=(4e7, 2e7))


def test_seeded_determinism_and_pickle(env: DualRotorSealEnv) -> None:
    rng = np.random.default_rng(5)
    acts = [rng.uniform(-1, 1, 4).astype(np.float32) for _ in range(30)]
    o1, _ = env.reset(seed=7)
    r1 = rollout(env, acts)
    o2, _ = env.reset(seed=7)
    np.testing.assert_array_equal(o1, o2)
    r2 = rollout(env, acts[:10])
    clone = pickle.loads(pickle.dumps(env))
    np.testing.assert_array_equal(rollout(clone, acts[10:]), r1[10:])  # bitwise: same math
    np.testing.assert_array_equal(rollout(env, acts[10:]), r1[10:])
    np.testing.assert_array_equal(r2, r1[:10])
    o3, _ = env.reset(seed=8)
    assert not np.array_equal(o1, o3)  # the perturbation is seeded


def test_bad_and_clipped_actions(env: DualRotorSealEnv) -> None:
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0, 0, 0], dtype=np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3, dtype=np.float32))
    _, _, _, _, info = env.step(np.array([2.0, -3.0, 0.5, 0.0]))
    assert info["clipped"] == 2
    np.testing.assert_allclose(info["actuator_force_n"], [200.0, -200.0, 100.0, 0.0])


def test_observation_layout_noise_and_bounds() -> None:
    e = DualRotorSealEnv(k_s=1e7, observe_velocity=True, observe_action=True,
                         sensor_noise=1e-7)
    obs, info = e.reset(seed=0)
    assert obs.shape == (4 + 4 + 2 + 4,) and obs.dtype == np.float32
    assert e.observation_space.contains(obs)
    a = np.array([0.1, -0.2, 0.3, -0.4], dtype=np.float32)
    obs, _, _, _, info = e.step(a)
    y = info["support_displacement_m"] / 1e-5
    # noise of 1e-7 m = 0.01 obs units: visible, and within 6 sigma
    assert 0 < np.max(np.abs(obs[:4] - y)) < 0.06
    np.testing.assert_array_equal(obs[8:10], [1.0, 1.0])
    np.testing.assert_allclose(obs[10:], a)
    assert not any(k in info for k in ("k_s", "mu"))  # privileged data only nested in info


def test_rub_and_divergence_terminate_with_finite_observations() -> None:
    e = DualRotorSealEnv(k_s=1e7, rub_clearance=3e-7)
    e.reset(seed=0)
    for _ in range(200):
        obs, _, term, _, info = e.step(np.ones(4, dtype=np.float32))
        if term:
            break
    assert term and info["rub"] and np.all(np.isfinite(obs))
    with pytest.raises(RuntimeError, match="reset"):
        e.step(ZERO)
    e = DualRotorSealEnv(k_s=1e7, divergence_limit=3e-7)
    e.reset(seed=0)
    for _ in range(200):
        obs, r, term, _, info = e.step(np.ones(4, dtype=np.float32))
        if term:
            break
    assert term and info["diverged"] and np.all(np.isfinite(obs)) and np.isfinite(r)


def test_checkers_and_registration() -> None:
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    made = gym.make("DualRotorSeal-v0", k_s=1e7)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(made.unwrapped)
    sb3_check_env(made.unwrapped)
    assert made.spec is not None and made.spec.max_episode_steps == 2000
    made.reset(seed=0)
    made.step(made.action_space.sample())


def test_render_rgb_array() -> None:
    e = DualRotorSealEnv(k_s=1e7, render_mode="rgb_array")
    e.reset(seed=0)
    for _ in range(20):
        e.step(ZERO)
    img = e.render()
    assert img is not None and img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert img.std() > 0  # something drawn
