"""The plant remembers growth rates and harmonic responses per episode parameters
(``SealPlant._cached``): a reset that hits the cache is exactly a reset that does not."""

from __future__ import annotations

import numpy as np

from dualrotor_gym.envs.plant import CACHE_SIZE
from dualrotor_gym.envs.seal_env import DualRotorSealEnv

ZERO = np.zeros(4, dtype=np.float32)


def _episode(env: DualRotorSealEnv, seed: int, **options: float
             ) -> tuple[np.ndarray, dict[str, object], np.ndarray]:
    obs, info = env.reset(seed=seed, options=options or None)
    obs2 = env.step(ZERO)[0]
    return obs, info, obs2


def test_cached_reset_equals_fresh_reset_bit_for_bit() -> None:
    env = DualRotorSealEnv(k_s=5e7)
    first = _episode(env, 3)  # fills the cache
    assert len(env.plant._cache) > 0
    cached = _episode(env, 3)  # same parameters: from the cache
    env.plant._cache.clear()
    fresh = _episode(env, 3)
    for a, b in ((first, cached), (fresh, cached)):
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[2], b[2])
        assert a[1]["growth_rate"] == b[1]["growth_rate"]
        assert a[1]["growth_frequency_hz"] == b[1]["growth_frequency_hz"]


def test_cache_is_keyed_on_the_episode_parameters() -> None:
    env = DualRotorSealEnv(k_s=5e7)
    g_unstable = env.reset(seed=0)[1]["growth_rate"]
    g_stable = env.reset(seed=0, options={"k_s": 1e7})[1]["growth_rate"]
    assert g_unstable > 0 > g_stable  # a different k_s is not served the cached value
    q_1, _ = env.plant.steady_state()
    env.reset(seed=0, options={"k_s": 1e7, "unbalance_scale": 2.0})
    q_2, _ = env.plant.steady_state()
    # linear in the unbalance (doubling is exact in binary: 1e-12 guards only a changed
    # summation order inside the solver)
    np.testing.assert_allclose(q_2, 2.0 * q_1, rtol=1e-12)
    q_2[:] = 0.0  # the caller's copy: the cached response is untouched
    np.testing.assert_allclose(env.plant.steady_state()[0], 2.0 * q_1, rtol=1e-12)


def test_cache_size_is_bounded() -> None:
    env = DualRotorSealEnv(split="train")
    for s in range(CACHE_SIZE // 3 + 2):  # 4 entries per new episode parameters
        env.reset(seed=s)
    assert len(env.plant._cache) <= CACHE_SIZE
