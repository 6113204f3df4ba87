"""The native vector env of DualRotorSeal-v0 against SyncVectorEnv, autoreset, API, SB3."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import dualrotor_gym  # noqa: F401  (registers the environments)
from dualrotor_gym.envs import DualRotorSealEnv
from dualrotor_gym.envs._kernels.vector import block_bounds
from dualrotor_gym.envs.vector_env import DualRotorSealVectorEnv

ID = "DualRotorSeal-v0"
# ranges, noise, velocities and the previous action: every per-env random stream is used
KW: dict[str, Any] = {"k_s": (1e7, 5e7), "mu": (0.2, 0.35), "sensor_noise": 1e-7,
                      "observe_velocity": True, "observe_action": True}
N = 3
# Tolerance vector vs sync: the same scheme, reset code and random streams, but the batched
# kernel forms each substep's linear part as one matrix-matrix product per chunk of rotors
# (envs._kernels.vector), the single env as matrix-vector products: the sums run in another
# order, so the two differ by round-off (~1e-16 relative per substep), carried along by the
# dynamics and the Newton iterations. After the float32 cast of the observation that is at
# most one float32 ulp (1.2e-7 relative). Info arrays are compared relative to their own
# largest entry (a residual near zero by cancellation carries the round-off of the signal it
# was taken from). Observed in test_vector_equals_sync_vector_env: float32 observations
# equal, rewards within 2.4e-12 relative, infos within 1.1e-12 of their scale. RTOL 1e-6 on
# observations, 1e-10 on rewards and infos leave that room and still fail on any real
# difference (a wrong stream, a missed step, a wrong parameter: those differ at 1e-3 or more).
OBS_RTOL, OBS_ATOL, REW_RTOL = 1e-6, 1e-6, 1e-10


def make_pair(n: int = N, **kw: Any) -> tuple[gym.vector.VectorEnv, gym.vector.VectorEnv]:
    args = {**KW, **kw}
    vec = gym.make_vec(ID, num_envs=n, vectorization_mode="vector_entry_point", **args)
    sync = gym.make_vec(ID, num_envs=n, vectorization_mode="sync", **args)
    return vec, sync


def assert_info_equal(a: dict[str, Any], b: dict[str, Any], path: str = "") -> None:
    assert set(a) == set(b), (path, set(a) ^ set(b))
    for k, va in a.items():
        vb = b[k]
        if isinstance(va, dict):
            assert_info_equal(va, vb, f"{path}.{k}")
            continue
        assert va.dtype == vb.dtype and va.shape == vb.shape, (path, k, va.dtype, vb.dtype)
        if va.dtype == object or va.dtype == np.bool_:
            assert list(va) == list(vb), (path, k, va, vb)
        else:
            scale = float(np.max(np.abs(vb))) if vb.size else 0.0
            np.testing.assert_allclose(va, vb, rtol=REW_RTOL, atol=REW_RTOL * scale,
                                       err_msg=f"{path}.{k}")


def run_both(vec: Any, sync: Any, actions: list[np.ndarray], seed: int
             ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Step both from reset(seed), comparing everything; (rewards, term, trunc) per step."""
    o1, i1 = vec.reset(seed=seed)
    o2, i2 = sync.reset(seed=seed)
    np.testing.assert_allclose(o1, o2, rtol=OBS_RTOL, atol=OBS_ATOL)
    assert_info_equal(i1, i2)
    out = []
    for a in actions:
        o1, r1, te1, tr1, i1 = vec.step(a)
        o2, r2, te2, tr2, i2 = sync.step(a)
        np.testing.assert_allclose(o1, o2, rtol=OBS_RTOL, atol=OBS_ATOL)
        np.testing.assert_allclose(r1, r2, rtol=REW_RTOL, atol=0)
        np.testing.assert_array_equal(te1, te2)
        np.testing.assert_array_equal(tr1, tr2)
        assert_info_equal(i1, i2)
        out.append((r1, te1, tr1))
    return out


def test_vector_equals_sync_vector_env() -> None:
    vec, sync = make_pair()
    assert isinstance(vec.unwrapped, DualRotorSealVectorEnv)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    rng = np.random.default_rng(0)
    acts = [rng.uniform(-1.3, 1.3, (N, 4)).astype(np.float32) for _ in range(150)]
    out = run_both(vec, sync, acts, seed=11)
    rewards = np.array([r for r, _, _ in out])
    assert np.all(rewards < 0) and np.ptp(rewards[-1]) > 0  # envs differ: not vacuous


def test_autoreset_next_step_and_truncation() -> None:
    """Tiny rub clearance and full force: envs rub at different steps and reset on the next
    step (reward 0, not terminated, reset info); truncation after max_episode_steps."""
    vec, sync = make_pair(rub_clearance=2e-6, k_s=(1e7, 2e7))
    push = np.ones((N, 4), dtype=np.float32) * np.array([[1.0], [0.6], [0.3]], np.float32)
    out = run_both(vec, sync, [push] * 30, seed=0)
    term = np.array([t for _, t, _ in out])
    rew = np.array([r for r, _, _ in out])
    assert term.any(axis=0).all()  # every env rubbed at least once
    assert (term.sum(axis=1) == 1).any()  # one env resets while others step
    k, i = map(int, np.argwhere(term)[0])
    assert rew[k + 1, i] == 0.0 and not term[k + 1, i]  # the reset step
    assert rew[k + 2, i] < 0.0  # stepping again after it
    vec, sync = make_pair(n=2, max_episode_steps=5, k_s=1e7)
    out = run_both(vec, sync, [np.zeros((2, 4), np.float32)] * 12, seed=1)
    trunc = np.array([t for _, _, t in out])
    assert trunc[:, 0].tolist() == [False] * 4 + [True] + [False] * 5 + [True, False]
    assert not np.array([t for _, t, _ in out]).any()


def test_spaces_dtypes_and_deterministic_reset() -> None:
    vec = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", k_s=(1e7, 5e7),
                       sensor_noise=1e-7)
    single = DualRotorSealEnv(k_s=(1e7, 5e7), sensor_noise=1e-7)
    assert vec.single_observation_space == single.observation_space
    assert vec.single_action_space == single.action_space
    assert vec.observation_space.shape == (2, 6) and vec.action_space.shape == (2, 4)
    assert vec.observation_space.dtype == np.float32 and vec.action_space.dtype == np.float32
    with pytest.raises(RuntimeError, match="reset"):
        vec.step(np.zeros((2, 4), np.float32))
    runs = []
    for seed in (5, 5, 6):
        obs, info = vec.reset(seed=seed)
        assert obs.dtype == np.float32 and vec.observation_space.contains(obs)
        steps = [vec.step(np.full((2, 4), 0.3, np.float32)) for _ in range(5)]
        o, r, te, tr, _ = steps[-1]
        assert r.dtype == np.float64 and r.shape == (2,) and te.dtype == np.bool_
        assert tr.shape == (2,) and vec.observation_space.contains(o)
        runs.append((obs, info["seal"]["k_s"], o, r))
    for x, y in zip(runs[0], runs[1], strict=True):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(runs[0][1], runs[2][1])
    assert runs[0][1][0] != runs[0][1][1]  # env 1 has its own stream (seed + 1)
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((3, 4), np.float32))
    with pytest.raises(ValueError, match="finite"):
        vec.step(np.full((2, 4), np.nan, np.float32))
    _, info = vec.reset(seed=0, options={"k_s": 3.3e7})  # options reach every env
    assert info["seal"]["k_s"].tolist() == [3.3e7, 3.3e7]
    # partial reset: only env 1 restarts, env 0 keeps its state
    o0 = vec.step(np.zeros((2, 4), np.float32))[0]
    o_new, info = vec.reset(options={"reset_mask": np.array([False, True])})
    np.testing.assert_array_equal(o_new[0], o0[0])
    assert info["_t"].tolist() == [False, True] and info["t"][1] == 0.0


def test_parallel_and_serial_kernels_agree() -> None:
    """Bit for bit, over three blocks of rotors (the last one partial), and with the
    measured choice of kernel (``parallel=None``, which probes both in its first steps):
    every block does the same products whichever thread runs it."""
    n = 35
    envs = [DualRotorSealVectorEnv(n, parallel=p, k_s=(2e7, 6e7)) for p in (True, False, None)]
    rng = np.random.default_rng(3)
    acts = [rng.uniform(-1, 1, (n, 4)).astype(np.float32) for _ in range(25)]
    res = []
    for e in envs:
        e.reset(seed=2)
        res.append([e.step(a)[:2] for a in acts])
    bounds = envs[0]._bounds
    assert bounds.size >= 4 and np.diff(bounds)[-1] < np.diff(bounds)[0]  # 3 blocks, 1 partial
    for run in res[1:]:
        for (o1, r1), (o2, r2) in zip(res[0], run, strict=True):
            np.testing.assert_array_equal(o1, o2)
            np.testing.assert_array_equal(r1, r2)


def test_even_blocks_give_every_rotor_the_same_bits() -> None:
    """The claim behind the block sizes (envs._kernels.vector, docs/throughput.md): however
    the batch is cut into blocks of an even number of rows (the last may be shorter), the
    products give every rotor the same bits, so the partition (which depends on the batch
    size and the thread count) never changes a number."""
    n = 12
    vec = DualRotorSealVectorEnv(n, parallel=False, k_s=(2e7, 6e7))
    rng = np.random.default_rng(4)
    acts = [rng.uniform(-1, 1, (n, 4)).astype(np.float32) for _ in range(15)]
    runs = []
    for bounds in ([0, 12], [0, 2, 4, 6, 8, 10, 12], [0, 4, 8, 12], [0, 8, 12], [0, 6, 12]):
        vec.reset(seed=5)
        vec._linear_operator()  # builds CT (and the default bounds) once; then override
        vec._bounds = np.array(bounds, dtype=np.int64)
        runs.append([vec.step(a)[:2] for a in acts] + [(vec._state["q"].copy(), None)])
    for run in runs[1:]:
        for (o1, r1), (o2, r2) in zip(runs[0], run, strict=True):
            np.testing.assert_array_equal(o1, o2)
            np.testing.assert_array_equal(r1, r2)


@pytest.mark.parametrize("n_env,n_tasks", [(1, 1), (7, 1), (16, 1), (17, 1), (64, 1),
                                           (64, 2), (256, 16), (9, 4)])
def test_block_bounds_cover_the_batch_in_even_blocks(n_env, n_tasks) -> None:
    """Every rotor in one block; blocks of an even size (the last may be shorter) within
    OpenBLAS's single-thread product size for the default model's CT (164 x 94)."""
    b = block_bounds(n_env, 164, 94, n_tasks)
    sizes = np.diff(b)
    assert b[0] == 0 and b[-1] == n_env and np.all(sizes > 0)
    assert np.all(sizes[:-1] % 2 == 0) and np.all(sizes[:-1] == sizes[0])
    assert sizes.max() * 164 * 94 <= 4 * 65536  # 16 rows at most
    if n_tasks > 1 and n_env >= 16 * n_tasks:
        assert sizes.size >= n_tasks  # work for every thread


def test_sb3_adapter_autoreset_and_ppo() -> None:
    from stable_baselines3 import PPO

    from dualrotor_gym.envs.sb3 import GymnasiumVecEnvAdapter

    venv = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", k_s=1e7,
                        rub_clearance=3e-7)
    ad = GymnasiumVecEnvAdapter(venv)
    assert ad.num_envs == 2 and ad.observation_space == venv.single_observation_space
    ad.seed(4)
    obs = ad.reset()
    assert obs.shape == (2, 6) and ad.reset_infos[0]["seal"]["k_s"] == 1e7
    for _ in range(100):
        obs, rew, done, infos = ad.step(np.ones((2, 4), np.float32))
        assert rew.shape == (2,) and len(infos) == 2
        if done.any():
            break
    i = int(np.flatnonzero(done)[0])
    term_obs = infos[i]["terminal_observation"]
    assert infos[i]["rub"] and not infos[i]["TimeLimit.truncated"]
    assert not np.array_equal(term_obs, obs[i])  # obs[i] is the next episode's first
    assert ad.reset_infos[i]["t"] == 0.0
    obs, rew, done, infos = ad.step(np.zeros((2, 4), np.float32))
    assert rew[i] < 0.0  # a real step: the adapter's reset replaced the NEXT_STEP one
    assert ad.get_attr("num_envs") == [2, 2] and ad.env_is_wrapped(gym.Wrapper) == [False] * 2
    ad.set_attr("max_episode_steps", 50)
    assert ad.get_attr("max_episode_steps", indices=[1]) == [50]
    ppo_env = GymnasiumVecEnvAdapter(
        gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", k_s=1e7))
    model = PPO("MlpPolicy", ppo_env, n_steps=64, batch_size=64, seed=0, device="cpu")
    model.learn(128)
    assert model.num_timesteps == 128
    ad.close()
