"""The torch batch backend of the vector env (``device="torch-cpu"``) against the numba kernel.

Skipped without torch (the ``rl`` extra; CI installs it). Both solve each substep's seal
equation by Newton, the backend by full Newton steps, the numba kernel by a chord iteration
stopped at Newton's tolerance or by its measured contraction rate: different paths to the
same root, so they agree to what the tolerance leaves. At the envs' default tolerance
(1e-10 relative on the seal DOFs) that is not round-off: over a 2000-step episode the
numba kernel's rewards at tolerance 1e-10 and at 1e-13 differ by 3.6e-7 relative (the
reward is the mean square of a non-synchronous residual, a small difference of large
displacements, which magnifies the seal DOFs' relative error), and the backend's differ
from the numba kernel's by the same 3.6e-7. So the comparison runs both at 1e-13, where
each solves to round-off: rewards must agree to 1e-9 relative (issue 16's bound; it fails
on any real difference: a wrong force, a missed substep, a wrong parameter differ at 1e-4
or more).

The suite runs a 150-step episode (~10 s; 2000 steps take ~2 min of CPU at 1e-13);
issue 16's check is the 2000-step one: ``TORCH_CHECK_STEPS=2000 pytest
tests/test_env_torch.py`` (run on this branch: passes, 3.6e-7 at tolerance 1e-10 as above).
``TORCH_CHECK_DEVICE=cuda`` (or ``cuda:N``) runs the same comparison with the backend on a
GPU (skipped where torch sees none; ``experiments/gpu_check.sh`` runs it on a lent
accelerator).
"""

from __future__ import annotations

import os

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from dualrotor_gym.envs.vector_env import DualRotorSealVectorEnv  # noqa: E402
from dualrotor_gym.errors import ParameterError  # noqa: E402

REW_RTOL = 1e-9  # see the module notes
NEWTON_TOL = 1e-13  # both backends to round-off (see the module notes)
#: the backend compared with the numba kernel (``TORCH_CHECK_DEVICE``; see the module notes)
DEVICE = os.environ.get("TORCH_CHECK_DEVICE", "torch-cpu")


def test_torch_backend_equals_numba_over_an_episode() -> None:
    if DEVICE.startswith("cuda") and not torch.cuda.is_available():
        pytest.skip(f"TORCH_CHECK_DEVICE={DEVICE}: torch sees no CUDA device")
    n, steps = 2, int(os.environ.get("TORCH_CHECK_STEPS", "150"))
    kw = {"k_s": (2e7, 6e7), "mu": (0.2, 0.35), "max_episode_steps": steps}
    envs = [DualRotorSealVectorEnv(n, parallel=False, **kw),
            DualRotorSealVectorEnv(n, device=DEVICE, **kw)]
    rng = np.random.default_rng(0)
    acts = rng.uniform(-0.3, 0.3, (steps, n, 4)).astype(np.float32)
    res = []
    for e in envs:
        e.template.plant.newton_tol = NEWTON_TOL  # read by both kernels on every step
        o0, _ = e.reset(seed=4)
        out = [e.step(a) for a in acts]
        res.append((o0, np.array([r for _, r, *_ in out]), np.array([o for o, *_ in out]),
                    np.array([tr for *_, tr, _ in out]), out[-2][4]))
    (o0a, ra, oa, ta, ia), (o0b, rb, ob, _, ib) = res
    np.testing.assert_array_equal(o0a, o0b)
    assert np.all(ra[:-1] < 0) and ta[-1].all() and not ta[:-1].any()  # a whole episode
    np.testing.assert_allclose(rb, ra, rtol=REW_RTOL, atol=0)
    np.testing.assert_allclose(ob, oa, rtol=1e-6, atol=1e-6)  # float32 observations
    for key in ("support_displacement_m", "nonsync_residual_m", "actuator_force_n"):
        scale = np.max(np.abs(ia[key]))
        np.testing.assert_allclose(ib[key], ia[key], rtol=REW_RTOL, atol=REW_RTOL * scale)
    assert list(ib["contact"]) == list(ia["contact"])


def test_device_validation() -> None:
    with pytest.raises(ParameterError, match="device must be"):
        DualRotorSealVectorEnv(2, device="tpu", k_s=1e7)
    if not torch.cuda.is_available():
        env = DualRotorSealVectorEnv(2, device="cuda", k_s=1e7)
        env.reset(seed=0)
        with pytest.raises(RuntimeError, match="no CUDA device"):
            env.step(np.zeros((2, 4)))
