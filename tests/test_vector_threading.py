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


_AUTO = """
import sys
import numba, numpy as np
from dualrotor_gym.envs._threads import auto_layer
from dualrotor_gym.envs.vector_env import DualRotorSealVectorEnv
# parallel=None (the probe round runs both kernels) or True, no layer asked for
env = DualRotorSealVectorEnv(64, k_s=1e7, n_modes=12, parallel=eval(sys.argv[1]))
env.reset(seed=0)
for _ in range(20):
    env.step(np.zeros(env.action_space.shape))
print(numba.threading_layer(), auto_layer())
"""


def _no_layer_env() -> dict[str, str]:
    """This process's environment without a configured threading layer."""
    import os
    return {k: v for k, v in os.environ.items() if k != "NUMBA_THREADING_LAYER"}


@pytest.mark.parametrize("parallel", ["None", "True"])
def test_the_default_asks_for_the_first_auto_layer_that_loads(parallel: str) -> None:
    import platform

    from dualrotor_gym.envs._threads import tbb_available
    res = subprocess.run([sys.executable, "-c", _AUTO, parallel], capture_output=True,
                         text=True, timeout=300, check=True, env=_no_layer_env())
    running, auto = res.stdout.split()
    assert running == auto
    if sys.platform == "linux" and platform.machine() == "x86_64":
        # tbb is a dependency here: its library must load (from <prefix>/lib if need be)
        assert tbb_available() and auto == "tbb"


_FORK = """
import multiprocessing as mp, numpy as np, numba
from dualrotor_gym.envs.vector_env import DualRotorSealVectorEnv

def child(q):
    env = DualRotorSealVectorEnv(64, k_s=1e7, n_modes=12, parallel=True)
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.zeros(env.action_space.shape))
    q.put(numba.threading_layer())

if __name__ == "__main__":
    env = DualRotorSealVectorEnv(64, k_s=1e7, n_modes=12)  # the default layer, launched
    env.reset(seed=0)
    for _ in range(20):
        env.step(np.zeros(env.action_space.shape))
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    ps = [ctx.Process(target=child, args=(q,)) for _ in range(2)]
    for p in ps:
        p.start()
    for p in ps:
        p.join(120)
    print(numba.threading_layer(), *[p.exitcode for p in ps], *[q.get(timeout=5) for _ in ps])
"""


@pytest.mark.skipif(sys.platform != "linux", reason="fork start method: Linux")
def test_forked_workers_step_after_the_default_layer_ran(tmp_path) -> None:
    # why the default layer is TBB or workqueue, never GNU OpenMP: a fork after an OpenMP
    # launch can hang (SB3's SubprocVecEnv, multiprocessing); the children step in parallel
    script = tmp_path / "fork_after_launch.py"
    script.write_text(_FORK)
    res = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                         timeout=300, check=True, env=_no_layer_env())
    layer, *rest = res.stdout.split()
    assert layer in ("tbb", "workqueue") and rest == ["0", "0", layer, layer]


@pytest.mark.parametrize("kwargs,match", [
    ({"parallel": True, "threading_layer": "pthreads"}, "threading_layer must be"),
    ({"parallel": False, "threading_layer": "workqueue"}, "parallel=True or None only"),
    ({"parallel": "yes"}, "parallel must be None, True or False"),
])
def test_threading_layer_validation(kwargs, match) -> None:
    with pytest.raises(ParameterError, match=match):
        DualRotorSealVectorEnv(2, k_s=1e7, **kwargs)


class _Clock:
    """Fake kernels whose cost is set per kind (serial 0, parallel 1), plus ``switch`` for a
    parallel call right after a serial one: they advance a clock that replaces
    time.perf_counter, so the choice is tested without timing anything."""

    def __init__(self, cost: list[float], switch: float = 0.0) -> None:
        self.now, self.cost, self.switch, self.ran = 0.0, cost, switch, []

    def kernel(self, kind: int):
        def run() -> None:
            after_serial = bool(self.ran) and self.ran[-1] == 0
            self.ran.append(kind)
            self.now += self.cost[kind] + (self.switch if kind == 1 and after_serial else 0.0)
        return run


def test_kernel_choice_follows_the_measured_time(monkeypatch) -> None:
    from dualrotor_gym.envs import _threads
    clock = _Clock([2.0, 1.0])  # parallel faster
    monkeypatch.setattr(_threads.time, "perf_counter", lambda: clock.now)
    kernels = (clock.kernel(0), clock.kernel(1))
    choice = _threads.KernelChoice(None, can_split=True)
    probe = 2 * choice.PROBE_CALLS
    for _ in range(probe + 10):
        choice.run(kernels)
    runs = [0] * choice.PROBE_CALLS + [1] * choice.PROBE_CALLS  # a run of each kernel
    assert clock.ran[:probe] == runs and set(clock.ran[probe:]) == {1}
    # the second round starts PROBE_FIRST steps after the first, the next ones PROBE_EVERY
    # steps apart
    for _ in range(choice.PROBE_FIRST + probe - len(clock.ran)):
        choice.run(kernels)
    assert clock.ran[choice.PROBE_FIRST:] == runs and choice.rounds == 2
    for _ in range(choice.PROBE_EVERY - probe):
        choice.run(kernels)
    assert choice.rounds == 2 and clock.ran[-1] == 1
    choice.run(kernels)
    assert choice.rounds == 2 and clock.ran[-1] == 0  # the third round has begun
    clock.cost = [1.0, 3.0]  # the machine got busy: the next probe round picks serial
    clock.ran.clear()
    for _ in range(choice.PROBE_EVERY):
        choice.run(kernels)
    assert clock.ran[-5:] == [0] * 5 and choice.choice == 0
    # the first parallel step after serial ones pays for the switch (measured: waking the
    # workers, moving the state); probing by alternating steps would pay it every time and
    # pick the serial kernel, probing by runs discounts it
    clock = _Clock([2.0, 1.5], switch=1.0)
    monkeypatch.setattr(_threads.time, "perf_counter", lambda: clock.now)
    kernels = (clock.kernel(0), clock.kernel(1))
    choice = _threads.KernelChoice(None, can_split=True)
    for _ in range(probe):
        choice.run(kernels)
    assert choice.choice == 1
    # fixed choices and a batch of one block never probe
    for parallel, split, kind in ((True, True, 1), (False, True, 0), (None, False, 0)):
        clock.ran.clear()
        c = _threads.KernelChoice(parallel, can_split=split)
        for _ in range(10):
            c.run(kernels)
        assert clock.ran == [kind] * 10


_SERIAL_FIRST = """
import numpy as np
from dualrotor_gym.envs.vector_env import DualRotorSealVectorEnv
from dualrotor_gym.envs.vector_speed_env import DualRotorSealSpeedV2VectorEnv
for serial in (DualRotorSealVectorEnv(64, parallel=False, k_s=1e7, n_modes=12),
               DualRotorSealSpeedV2VectorEnv(4, parallel=False, n_modes=12)):
    serial.reset(seed=0)
    serial.step(np.zeros(serial.action_space.shape))
env = DualRotorSealVectorEnv(2, parallel=True, threading_layer="workqueue", k_s=1e7)
env.reset(seed=0)
env.step(np.zeros(env.action_space.shape))
import numba
print(numba.threading_layer())
"""


def test_a_serial_env_does_not_start_numbas_threads() -> None:
    # parallel=False (seal and speed vector envs) never launches numba's threads, so a
    # later env may still choose the layer (asking numba for its thread count would start
    # the default layer first)
    res = subprocess.run([sys.executable, "-c", _SERIAL_FIRST], capture_output=True,
                         text=True, timeout=300, check=False)
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.split() == ["workqueue"]
