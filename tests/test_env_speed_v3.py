"""``DualRotorSealSpeed-v3``: v2 with the speed-dependent matrices formed once a control step.

v3 differs from v2 only in the speed at which the gyroscopic damping and the Newmark
effective matrix are formed within a control step (the mean of the substeps' end speeds
instead of each substep's own, ``speed_matrices="step"``). So at a constant speed both
solve the same equations (to round-off: one LU of ``J^T`` a step against a fresh
``gesv`` of ``J`` per substep, then Newton to its tolerance), and under a ramp their
difference is first order in the speed offset, i.e. proportional to the rate.
Vector env against ``SyncVectorEnv``: tests/test_env_speed_v1.py (parametrised over v3).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from scripts import load_script

import dualrotor_gym  # noqa: F401
from dualrotor_gym.errors import ParameterError

KERNEL_RTOL = 1e-9  # as tests/test_env_speed.py: Newton's tolerance, far below physics
STEPS = 300  # 0.15 s: at rate 0.7 the LP gains 63 rad/s (600 rpm) from 2000 rpm


def test_step_matrices_match_substep_ones_to_first_order_in_the_rate() -> None:
    script = load_script("experiments/speed_v1/v3_accuracy.py", "v3_accuracy")
    diffs = {action: script.relative_difference(action, STEPS) for action in (0.0, 0.35, 0.7)}
    # constant speed: the same equations, solved along other LU paths
    assert diffs[0.0] <= KERNEL_RTOL
    # the difference comes from the speed offset, first order in it: twice the rate, twice
    # the difference (measured 4.43e-6 and 8.85e-6: 2.000; 5 % leaves room for the
    # trajectories' own dependence on the rate, a second-order effect of ~1e-3 here)
    assert diffs[0.7] / diffs[0.35] == pytest.approx(2.0, rel=0.05)
    # and small: below the relative speed offset itself, 2 substeps of the LP's change
    # over its slowest speed (2 x 1e-4 s x 0.7 x 600 rad/s^2 / 209 rad/s = 4e-4); the
    # gyroscopic forces are a part of the whole, so the response moves less (8.9e-6)
    assert diffs[0.7] < 2 * 1e-4 * 0.7 * 600.0 / (2000 * np.pi / 30)


def test_v3_is_v2_with_step_matrices() -> None:
    v2 = gym.make("DualRotorSealSpeed-v2").unwrapped
    v3 = gym.make("DualRotorSealSpeed-v3").unwrapped
    assert (v2.speed_matrices, v3.speed_matrices) == ("substep", "step")
    assert not v2.plant.per_step and v3.plant.per_step
    assert (v3.hp_floor, v3.seal_quadrature) == (v2.hp_floor, v2.seal_quadrature)
    # a v3 built with v2's matrices is v2, bit for bit
    a = gym.make("DualRotorSealSpeed-v2", max_episode_steps=20)
    b = gym.make("DualRotorSealSpeed-v3", max_episode_steps=20, speed_matrices="substep")
    oa, _ = a.reset(seed=3)
    ob, _ = b.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(20):
        act = rng.uniform(-1, 1, a.action_space.shape).astype(np.float32)
        oa, ra, *_ = a.step(act)
        ob, rb, *_ = b.step(act)
        np.testing.assert_array_equal(oa, ob)
        assert ra == rb


def test_v3_passes_gymnasiums_checker_and_refuses_unknown_matrices() -> None:
    check_env(gym.make("DualRotorSealSpeed-v3", max_episode_steps=5).unwrapped,
              skip_render_check=True)
    with pytest.raises(ParameterError, match="speed_matrices must be one of"):
        gym.make("DualRotorSealSpeed-v3", speed_matrices="midpoint")


def test_bench_ceiling_arithmetic(monkeypatch: pytest.MonkeyPatch) -> None:
    """``experiments/bench_speed_env.py``'s ceiling on a split with round numbers: single
    200 us (kernel 120, Python 80), vector 100 us serial (kernel 90, Python 10), 2 threads:
    R_max = 200 / (45 + 10); 4x needs K (4/2 - 120/90) <= 80 - 40, i.e. K <= 60 us (a 1.5x
    cut; check: single 80 + 80 = 160 us, vector 30 + 10 = 40 us, 4.0x). Exact in binary
    up to the divisions' rounding: 1e-12 relative."""
    # the script sets OPENBLAS_NUM_THREADS on import: restored for the later tests
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    script = load_script("experiments/bench_speed_env.py", "bench_speed_env")
    b = {"single_step_us": 200.0, "single_kernel_us": 120.0, "vec_step_us": 100.0,
         "vec_kernel_us": 90.0}
    c = script.ceiling(b, 2)
    assert c["r_max"] == pytest.approx(200.0 / 55.0, rel=1e-12)
    assert c["k_needed_us"] == pytest.approx(60.0, rel=1e-12)
    assert c["cut"] == pytest.approx(1.5, rel=1e-12)
    # a kernel share the threads outgrow: any kernel reaches the target
    assert script.ceiling(b, 8)["k_needed_us"] == float("inf")
    # Python left in the vector env above a quarter of the single env's: no kernel does
    b_slow = dict(b, vec_step_us=90.0 + 25.0)
    assert script.ceiling(b_slow, 2)["cut"] == float("inf")
