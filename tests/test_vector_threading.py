"""The vector env's ``threading_layer`` argument: numba's layer chosen at construction.

The layer is process-wide and fixed by the first parallel launch, so the check that it
takes effect runs in a fresh interpreter.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from dualrotor_gym.envs.vector_env import DualRotorSealVectorEnv
from dualrotor_gym.errors import ParameterError

_SCRIPT = """
import numba, numpy as np
from dualrotor_gym.envs.vector_env import DualRotorSealVectorEnv
from dualrotor_gym.errors import ParameterError
env = DualRotorSealVectorEnv(2, parallel=True, threading_layer="workqueue", k_s=1e7)
env.reset(seed=0)
env.step(np.zeros(env.action_space.shape))
print(numba.threading_layer())
DualRotorSealVectorEnv(2, parallel=True, threading_layer="workqueue", k_s=1e7)  # same: fine
try:
    DualRotorSealVectorEnv(2, parallel=True, threading_layer="omp", k_s=1e7)
except ParameterError as exc:
    print("refused:", "already running" in str(exc))
"""


def test_threading_layer_is_set_before_the_first_launch_and_then_fixed() -> None:
    res = subprocess.run([sys.executable, "-c", _SCRIPT], capture_output=True, text=True,
                         timeout=300, check=True)
    assert res.stdout.split() == ["workqueue", "refused:", "True"]


@pytest.mark.parametrize("kwargs,match", [
    ({"parallel": True, "threading_layer": "pthreads"}, "threading_layer must be"),
    ({"parallel": False, "threading_layer": "workqueue"}, "parallel=True only"),
])
def test_threading_layer_validation(kwargs, match) -> None:
    with pytest.raises(ParameterError, match=match):
        DualRotorSealVectorEnv(2, k_s=1e7, **kwargs)
