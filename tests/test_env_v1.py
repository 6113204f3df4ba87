"""DualRotorSeal-v1: reward, tracker, start, spaces, vector env, API checks; v0 unchanged."""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import dualrotor_gym  # noqa: F401  (registers the environments)
from dualrotor_gym.envs.params import SPLITS_V1
from dualrotor_gym.envs.rewards import log_level, v1_reward_terms
from dualrotor_gym.envs.seal_env_v1 import DualRotorSealV1Env
from dualrotor_gym.envs.tracking import track_residual, tracker_gain
from dualrotor_gym.errors import ParameterError
from tests.test_env_vector import OBS_ATOL, OBS_RTOL, REW_RTOL, assert_info_equal

ID = "DualRotorSeal-v1"
SMALL: dict[str, Any] = {"n_modes": 12}  # few modes: cheap resets and steps


def test_log_level_closed_form() -> None:
    floor, c = 1e-8, 5e-5
    scale = math.log1p((c / floor) ** 2)
    ms = np.array([0.0, floor ** 2, 1e-12, c ** 2, 4 * c ** 2])
    got = log_level(ms, floor, c)
    # L(0) = 0, L(e0^2) = ln 2 / scale, L(c^2) = 1, clipped above the clearance
    want = [0.0, math.log(2) / scale, math.log1p(1e-12 / floor ** 2) / scale, 1.0, 1.0]
    np.testing.assert_allclose(got, want, rtol=1e-14)  # same formula: round-off only


def test_log_level_equal_steps_per_factor() -> None:
    # well above the floor a growth by e changes L by 2 / scale, whatever the amplitude
    floor, c = 1e-8, 5e-5
    a = np.array([1e-7, 1e-6, 1e-5])
    d = log_level((a * math.e) ** 2, floor, c) - log_level(a ** 2, floor, c)
    scale = math.log1p((c / floor) ** 2)
    # ln(1 + x e^2) - ln(1 + x) -> 2 for x >> 1; at x = 100 the gap is 1e-2 (1/x - 1/(x e^2))
    np.testing.assert_allclose(d * scale, 2.0, atol=1e-2)


def test_reward_terms_bounds_and_failure() -> None:
    ok = np.array([True, True, False])
    terms = v1_reward_terms(ok, np.array([0.0, 1e-10, 7.0]), np.array([0.0, 1e-9, 7.0]),
                            np.array([[0.0, 0.0], [1.0, -1.0], [0.5, 0.5]]), (1.0, 0.3, 0.05),
                            1e-8, 5e-5)
    assert terms["nonsync"][0] == 1.0 and terms["total"][0] == 0.0
    assert 0.0 < terms["nonsync"][1] < 1.0 and -0.3 < terms["total"][1] < 0.0
    assert terms["effort"][1] == -0.05
    # a diverged step scores as at the clearance: no nonsync score, the whole total cost
    assert terms["nonsync"][2] == 0.0 and terms["total"][2] == -0.3


def test_tracker_removes_orders_and_passes_the_rest() -> None:
    # y = 1x LP sine + a 59 Hz sine: after ~10 time constants the residual is the 59 Hz part
    dt, tau = 5e-4, 0.02
    w = np.array([1129.0, 1466.0])
    n = 4000
    z = np.zeros((1, 2, 1, 2))
    mu = tracker_gain(dt, tau)
    out = np.zeros((1, 1))
    res, ns = [], []
    for k in range(n):
        t = (k + 1) * dt
        sync = 3.0 * np.cos(w[0] * t + 0.4) + 2.0 * np.sin(w[1] * t)
        other = 0.1 * np.sin(2 * np.pi * 59.0 * t)
        res.append(track_residual(np.array([[sync + other]]), (w * t)[None, :], z, mu,
                                  out)[0, 0])
        ns.append(other)
    e, o = np.array(res[-1000:]), np.array(ns[-1000:])
    # the notches (half-width ~1/tau = 50 rad/s) leave the 59 Hz line within a few percent
    # in amplitude and phase (a notch 800 rad/s away: |1 - H| ~ 1/(tau dw) ~ 6%)
    assert np.sqrt(np.mean((e - o) ** 2)) < 0.1 * np.sqrt(np.mean(o ** 2))
    # and the 1x parts (amplitude 3 and 2) are gone to below that
    assert np.sqrt(np.mean(e ** 2)) < 1.2 * np.sqrt(np.mean(o ** 2))


def test_reward_is_sum_of_terms_and_spaces() -> None:
    env = gym.make(ID, **SMALL)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    rng = np.random.default_rng(0)
    for _ in range(50):
        obs, r, _term, _trunc, info = env.step(rng.uniform(-0.05, 0.05, 4).astype(np.float32))
        t = info["reward_terms"]
        assert r == t["nonsync"] + t["total"] + t["effort"]  # exactly: the same sum
        assert 0.0 <= t["nonsync"] <= 1.0 and t["total"] == 0.0 and -0.05 <= t["effort"] <= 0
        assert env.observation_space.contains(obs)
    env.close()


def test_start_is_the_least_stable_mode() -> None:
    env = gym.make(ID, perturbation=1e-6, sensor_noise=0.0, unbalance_scale=0.0, **SMALL)
    env.reset(seed=0)
    u = env.unwrapped
    assert isinstance(u, DualRotorSealV1Env)
    lam, shape = u.plant.least_stable_mode()
    assert math.isclose(lam.real, u.episode["growth_rate"], rel_tol=1e-9)  # same eigenproblem
    q0, _ = u.plant.steady_state()  # zero: no unbalance
    dq = u.q0 - q0
    n = u.system.n_dof
    # the start's largest translation is the requested amplitude (the shape's modulus)
    trans = np.r_[0:n:4, 1:n:4]
    assert np.max(np.abs(dq[trans])) <= 1e-6 * (1 + 1e-12)
    # and it lies along the mode: dq = Re(c shape) for a complex c
    c = np.vdot(shape, dq) / np.vdot(shape, shape)
    A = np.column_stack([shape.real, -shape.imag])
    coef = np.linalg.lstsq(A, dq, rcond=None)[0]
    assert np.linalg.norm(A @ coef - dq) < 1e-10 * np.linalg.norm(dq) and abs(c) > 0


def test_unstable_mode_grows_at_its_rate_without_control() -> None:
    # small amplitude, no noise, no unbalance: the residual grows at the linear rate
    env = gym.make(ID, perturbation=1e-7, sensor_noise=0.0, unbalance_scale=0.0, **SMALL)
    _, info = env.reset(seed=0)
    sigma = info["growth_rate"]
    from agents.evaluate import growth_rate
    t, e = [], []
    for _ in range(2000):
        _obs, _r, _term, _trunc, info = env.step(np.zeros(4, np.float32))
        t.append(info["t"])
        e.append(info["nonsync_residual_m"])
    # the windowed log-RMS slope of a single mode equals sigma to the windows' ripple and
    # the residual's tracker transient (a few %; other modes were not excited)
    assert math.isclose(growth_rate(t, e), sigma, rel_tol=0.05), (growth_rate(t, e), sigma)


def test_arguments_checked() -> None:
    with pytest.raises(ParameterError, match="split"):
        DualRotorSealV1Env(split="validation")
    with pytest.raises(ParameterError, match="observation"):
        DualRotorSealV1Env(observation="state")
    with pytest.raises(ParameterError, match="start"):
        DualRotorSealV1Env(start="random")
    with pytest.raises(ParameterError, match="observe_velocity"):
        DualRotorSealV1Env(observe_velocity=False)
    with pytest.raises(ParameterError, match="reward_floor"):
        DualRotorSealV1Env(reward_floor=0.0)


def test_splits_hold_stable_and_unstable_seals() -> None:
    env = DualRotorSealV1Env(**SMALL)
    for name, sp in SPLITS_V1.items():
        rates = []
        for k_s in sp.k_s:
            for mu in sp.mu:
                env.reset(seed=0, options={"k_s": k_s, "mu": mu})
                rates.append(env.episode["growth_rate"])
        assert min(rates) < 0 < max(rates), (name, rates)
    assert SPLITS_V1["train"].mu[1] < SPLITS_V1["test"].mu[0]  # disjoint


def test_gymnasium_and_sb3_check_env() -> None:
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(DualRotorSealV1Env(**SMALL), skip_render_check=True)
        sb3_check_env(DualRotorSealV1Env(**SMALL), warn=True)


@pytest.mark.parametrize("kw", [{}, {"observe_action": True, "split": "train"},
                                {"observation": "raw"}])
def test_vector_equals_sync(kw: dict[str, Any]) -> None:
    args = {**SMALL, **kw}
    n = 3
    vec = gym.make_vec(ID, num_envs=n, vectorization_mode="vector_entry_point",
                       max_episode_steps=40, **args)
    sync = gym.make_vec(ID, num_envs=n, vectorization_mode="sync", max_episode_steps=40,
                        **args)
    o1, i1 = vec.reset(seed=7)
    o2, i2 = sync.reset(seed=7)
    np.testing.assert_allclose(o1, o2, rtol=OBS_RTOL, atol=OBS_ATOL)
    rng = np.random.default_rng(1)
    for _ in range(90):  # two autoresets per env
        a = rng.uniform(-0.1, 0.1, (n, 4)).astype(np.float32)
        o1, r1, t1, u1, i1 = vec.step(a)
        o2, r2, t2, u2, i2 = sync.step(a)
        # tolerances of test_env_vector (the same kernel difference, see there)
        np.testing.assert_allclose(o1, o2, rtol=OBS_RTOL, atol=OBS_ATOL)
        np.testing.assert_allclose(r1, r2, rtol=REW_RTOL, atol=REW_RTOL)
        assert np.array_equal(t1, t2) and np.array_equal(u1, u2)
        assert_info_equal(i1, i2)


_DIGEST_SCRIPT = """
import hashlib, sys, warnings
import numpy as np
from threadpoolctl import threadpool_limits
import gymnasium as gym
import dualrotor_gym
warnings.simplefilter("ignore", DeprecationWarning)
blocks = {"single_obs": [], "single_rewards": [], "vector_obs": [], "vector_rewards": []}
with threadpool_limits(1):
    h = hashlib.sha256()
    env = gym.make("DualRotorSeal-v0", observe_velocity=True, sensor_noise=1e-8)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(300):
        obs, r, _, _, info = env.step(rng.uniform(-0.3, 0.3, 4).astype(np.float32))
        h.update(obs.tobytes())
        h.update(np.float64(r).tobytes())
        for v in info["reward_terms"].values():
            h.update(np.float64(v).tobytes())
        blocks["single_obs"].append(obs.astype(np.float64))
        blocks["single_rewards"].append([r, *info["reward_terms"].values()])
    print(h.hexdigest())
    h = hashlib.sha256()
    venv = gym.make_vec("DualRotorSeal-v0", num_envs=4,
                        vectorization_mode="vector_entry_point", sensor_noise=1e-8)
    venv.reset(seed=5)
    for _ in range(100):
        obs, r, *_ = venv.step(rng.uniform(-0.3, 0.3, (4, 4)).astype(np.float32))
        h.update(obs.tobytes())
        h.update(r.tobytes())
        blocks["vector_obs"].append(obs.astype(np.float64))
        blocks["vector_rewards"].append(r)
    print(h.hexdigest())
if len(sys.argv) > 1:
    np.savez(sys.argv[1], **{k: np.asarray(v, dtype=np.float64) for k, v in blocks.items()})
"""

#: v0's rollout hashes (single env, native vector env) where they are known to the bit:
#: the code before v1 existed (commit de00399) on each machine, the bits depending on the
#: machine's BLAS and CPU; the current tree gives the same on both
V0_BITS = {
    ("5460be6b292d2b022b0528baafbaa13b0ba79d91022fbe0ef21402d6a2531db9",
     "41a39a3946f129345e6f9eff55b616167f7b08c767930914b3b71429b06c7974"):
        "development machine of sessions 1-22",
    ("6f46264122970aea066f78971fd3ca5382bd8fcc04a8ce02ac6b3dd5175446d3",
     "fdd953768369c53131541617f57c91037e770a50a184620b59091174762a7314"):
        "2-core AMD EPYC (Zen 5, AVX-512) of session 23",
}
#: the same rollouts as arrays, written by de00399 on the session-23 machine
V0_REFERENCE = Path(__file__).resolve().parent / "data" / "v0_rollouts.npz"
#: elsewhere: the float64 rewards and reward terms within 1e-9 of each block's peak, the
#: float32 observations within 2 float32 spacings of each value (plus the same 1e-9).
#: Two BLAS set-ups of one machine (OpenBLAS's thread count at start-up; measured in
#: session 23) move the rewards by up to 1.1e-12 of their peak, ~900x below 1e-9, and one
#: observation by one float32 spacing (2.9e-11 at 2.8e-4: float64 round-off that
#: straddled a float32 rounding boundary); a change to v0 itself (a parameter, a formula,
#: the seeding) moves both by far more
V0_RTOL = 1e-9


def test_v0_rollouts_unchanged(tmp_path: Path) -> None:
    """-v0 stays what it was before v1 existed (commit de00399), so that published numbers
    reproduce: bit for bit where its rollout hashes are known (:data:`V0_BITS`), else
    within :data:`V0_RTOL` of de00399's arrays (with a warning: a new machine's bits; to
    compare two trees bit for bit on one machine, ``experiments/rollout_digests.py``). A
    fresh interpreter with one BLAS thread, set explicitly (the bits depend on OpenBLAS's
    thread count at start-up, and a test process may have changed its environment), and
    at ~1e-12 on which numba specialisations a process compiled first, so the check runs
    the way a user runs v0."""
    import os
    import subprocess
    import sys
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    arrays = tmp_path / "v0.npz"
    out = subprocess.run([sys.executable, "-c", _DIGEST_SCRIPT, str(arrays)],
                         capture_output=True, text=True, check=True, timeout=600,
                         env=env).stdout.split()
    if tuple(out) in V0_BITS:
        return
    got, ref = np.load(arrays), np.load(V0_REFERENCE)
    assert sorted(got.files) == sorted(ref.files)
    for k in ref.files:
        assert got[k].shape == ref[k].shape, k
        allowed = np.full(ref[k].shape, V0_RTOL * float(np.max(np.abs(ref[k]))))
        if k.endswith("_obs"):  # float32 observations: their own rounding too
            allowed += 2.0 * np.spacing(np.abs(ref[k]).astype(np.float32)).astype(np.float64)
        excess = np.abs(got[k] - ref[k]) - allowed
        assert np.all(excess <= 0.0), f"{k}: off by up to {np.max(excess):.3g} beyond tolerance"
    warnings.warn(f"v0 rollouts within {V0_RTOL} of de00399's but not bit for bit: a "
                  f"machine whose hashes are not in V0_BITS ({out})", stacklevel=1)


def test_pickle_round_trip_continues_identically() -> None:
    import pickle
    env = DualRotorSealV1Env(**SMALL)
    env.reset(seed=2)
    a = np.full(4, 0.01, np.float32)
    for _ in range(5):
        env.step(a)
    twin = pickle.loads(pickle.dumps(env))
    for _ in range(5):
        o1, r1, *_ = env.step(a)
        o2, r2, *_ = twin.step(a)
        assert np.array_equal(o1, o2) and r1 == r2
