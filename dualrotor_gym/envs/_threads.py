"""The vector envs' threading choice: serial or parallel kernel, whichever is faster now.

:class:`KernelChoice` is what ``parallel=None`` (the default) of
:class:`~dualrotor_gym.envs.vector_env.DualRotorSealVectorEnv` means. The serial and
parallel batched kernels step the same blocks with the same arithmetic (bit for bit, tested),
so which one runs a step changes its wall time only, never a number: the choice can follow
the measured time. A probe round runs ``PROBE_CALLS`` consecutive steps of each kernel
(serial, then parallel) and keeps the one whose fastest counted step was faster (the
minimum: a step that another process delayed does not decide), not counting the first
``PROBE_SKIP`` steps of each run: the first parallel steps after serial ones pay for waking
the worker threads and moving the rotors' state to their cores. Rounds start at the first
step, ``PROBE_FIRST`` steps later (a process's first parallel steps are erratic), then every
``PROBE_EVERY`` steps. (Measured, 64 envs of ``DualRotorSeal-v0``, idle 2-core machine,
``workqueue`` layer: run on, the parallel kernel takes ~1.1 ms a step against the serial
one's 1.6-2.2 ms; the first parallel step after 30 serial ones 2.2 ms; the first ~25
parallel steps of a process 1.0-2.4 ms; probing by alternating single steps, as before,
picked the serial kernel for the whole run.) On an idle
machine with two or more cores the parallel kernel wins from a few blocks of rotors on; on
a loaded one, or where the batch is one block, the serial one does
(``experiments/bench_env.py`` measures the crossover). A batch of a single block never
probes the parallel kernel.

:func:`select_threading_layer` asks numba for a threading layer before its first parallel
launch. With ``parallel=None`` or True, where nothing was chosen
(``NUMBA_THREADING_LAYER`` unset, no parallel launch yet in the process), the env asks for
:func:`auto_layer`, the first of these that loads:

- ``"tbb"`` (Intel TBB; a dependency on Linux x86-64, the ``tbb`` wheel): safe under
  ``fork`` and for launches from several threads. Measured on the idle 2-core machine
  (``experiments/bench_env.py``, 64 envs): the default vector env 1.52-1.75x Pendulum-v1
  (two runs) against 1.10-1.20x with ``workqueue``, whose parallel kernel gained only ~10 % over the
  serial one; with both cores busy with other processes its parallel kernel lost ~12 %
  to the serial one, which the probe then keeps. The wheel puts ``libtbb.so.12`` in
  ``<prefix>/lib``, where the dynamic loader does not look (numba issue #6108):
  :func:`tbb_available` preloads it from there.
- ``"workqueue"``: numba's own scheduler, always present, safe under ``fork``; not safe
  for concurrent launches from several Python threads (the env's kernels hold the GIL
  while they run, so their launches never overlap).

Never GNU OpenMP (``"omp"``) by default: not safe under ``fork`` (SB3's SubprocVecEnv or
multiprocessing's fork after an OpenMP launch can hang), and its spinning threads stall a
busy machine (measured: 64 envs with both cores loaded, its parallel kernel at 8.1k
env-steps/s against 22k serial; each launch waited ~8 ms for its second thread).
"""

from __future__ import annotations

import ctypes
import importlib
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numba

from dualrotor_gym.errors import ParameterError

THREADING_LAYERS = ("workqueue", "omp", "tbb")


def tbb_available() -> bool:
    """Whether numba's TBB threading layer loads in this process; where the ``tbb`` wheel's
    ``libtbb.so.12`` lies in ``<prefix>/lib`` (not on the loader's path), it is loaded from
    there first, process-wide (numba then finds it by name)."""
    try:
        importlib.import_module("numba.np.ufunc.tbbpool")
        return True
    except ImportError:
        pass
    lib = Path(sys.prefix) / "lib" / "libtbb.so.12"
    if not lib.is_file():
        return False
    try:
        ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
        importlib.import_module("numba.np.ufunc.tbbpool")
    except (OSError, ImportError):
        return False
    return True


def auto_layer() -> str:
    """The layer ``parallel=None`` or True asks for where none was chosen: ``"tbb"`` where
    it loads, else ``"workqueue"`` (always present)."""
    return "tbb" if tbb_available() else "workqueue"


def running_layer() -> str | None:
    """numba's threading layer if a parallel launch already fixed it, else None."""
    try:
        return str(numba.threading_layer())
    except ValueError:  # no parallel launch yet in this process
        return None


def select_threading_layer(layer: str | None, parallel: bool | None) -> None:
    """Ask numba for threading layer ``layer`` (see the module notes); None with
    ``parallel=None`` or True: :func:`auto_layer` unless a layer is configured or running
    (``parallel=False`` never launches threads: nothing asked)."""
    if layer is None:
        if parallel is not False and running_layer() is None and \
                numba.config.THREADING_LAYER == "default":  # type: ignore[attr-defined]
            numba.config.THREADING_LAYER = auto_layer()  # type: ignore[attr-defined]
        return
    if layer not in THREADING_LAYERS:
        raise ParameterError(f"threading_layer must be None or one of {THREADING_LAYERS}, "
                             f"got {layer!r}")
    if parallel is False:
        raise ParameterError("threading_layer applies to parallel=True or None only")
    running = running_layer()
    if layer == "tbb" and running is None and not tbb_available():
        raise ParameterError("threading_layer='tbb': numba's TBB layer does not load here "
                             "(the tbb package is missing or too old: pip install tbb)")
    if running is None:  # the layer can still be chosen
        numba.config.THREADING_LAYER = layer  # type: ignore[attr-defined]
    elif running != layer:
        raise ParameterError(f"threading_layer={layer!r}: numba's {running!r} layer is "
                             "already running in this process (set it before the first "
                             "parallel launch, e.g. NUMBA_THREADING_LAYER)")


class KernelChoice:
    """Which of two interchangeable kernels (0 serial, 1 parallel) runs the next step.

    Parameters
    ----------
    parallel : bool or None
        True / False: always that kernel; None: measured (see the module notes).
    can_split : bool
        Whether the parallel kernel has work for more than one thread (more than one block
        and more than one numba thread); if not, None means serial.
    """

    #: consecutive steps of each kernel per probe round, of which the first ``PROBE_SKIP``
    #: are not counted (see the module notes)
    PROBE_CALLS = 8
    PROBE_SKIP = 2
    #: steps from the start of the first probe round to the second (the parallel kernel's
    #: first steps in a process are erratic), then from one round's start to the next
    PROBE_FIRST = 64
    PROBE_EVERY = 500

    def __init__(self, parallel: bool | None, can_split: bool) -> None:
        self.fixed: bool | None = parallel if parallel is not None or can_split else False
        self.choice = int(bool(self.fixed))
        self.calls = 0
        self.rounds = 0  # probe rounds done
        self._start = 0  # the step where the current or next probe round starts
        self._best = [math.inf, math.inf]

    @classmethod
    def for_batch(cls, parallel: bool | None, units: int) -> KernelChoice:
        """The choice for a batch of ``units`` independent pieces of work (blocks or rotors):
        measured only with ``parallel=None``, more than one unit and more than one numba
        thread. Asks numba for its thread count only then: ``numba.get_num_threads()``
        starts numba's default threading layer, which a serial env must not do (it would
        refuse a later ``threading_layer="workqueue"`` in the process)."""
        split = parallel is None and units > 1 and numba.get_num_threads() > 1
        return cls(parallel, split)

    def run(self, kernels: tuple[Callable[..., None], Callable[..., None]], *args: object
            ) -> None:
        """Call the chosen kernel of ``(serial, parallel)`` with ``args``."""
        if self.fixed is not None:
            kernels[self.choice](*args)
            return
        k = self.calls - self._start
        self.calls += 1
        if k >= 2 * self.PROBE_CALLS:
            if k < (self.PROBE_FIRST if self.rounds == 1 else self.PROBE_EVERY):
                kernels[self.choice](*args)
                return
            self._start, k = self.calls - 1, 0  # this step starts the next round
        kind, pos = divmod(k, self.PROBE_CALLS)
        t0 = time.perf_counter()
        kernels[kind](*args)
        dt = time.perf_counter() - t0
        # the first steps of a run pay for the switch: the round's time starts after them
        self._best[kind] = math.inf if pos < self.PROBE_SKIP else min(self._best[kind], dt)
        if k == 2 * self.PROBE_CALLS - 1:
            self.choice = int(self._best[1] < self._best[0])
            self.rounds += 1
