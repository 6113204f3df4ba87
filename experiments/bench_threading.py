"""Which numba threading layer the vector envs should default to: measured in one run.

Run from the repository root::

    python experiments/bench_threading.py                 # idle machine
    python experiments/bench_threading.py --load 2        # with 2 busy-loop processes

Prints (docs/throughput.md, "The default threading layer"):

- numpy's dgemm (2000^3) on one and on two BLAS threads, whether the cores are real ones
  for dense floating-point work (the ratio; ~2 for two real cores);
- for each layer (``workqueue``, ``tbb``, ``omp``; each in a fresh interpreter, as the
  layer is process-wide): env-steps per wall second of the 64-env ``DualRotorSeal-v0``
  vector env with the serial and the ``prange`` kernel forced, random actions, 20
  warm-up steps then ``--steps`` timed ones, and their ratio. A layer that does not load
  here is reported with the env's error.

``--load N`` starts ``N`` busy-loop processes for the layer measurements (stopped at the
end): the case where a spinning layer stalls. No timing is asserted anywhere.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

_CHILD = """
import json, sys, time, warnings
import numpy as np, gymnasium as gym
import dualrotor_gym  # noqa: F401
warnings.simplefilter("ignore", DeprecationWarning)
layer, steps = sys.argv[1], int(sys.argv[2])
out = {}
for par in (False, True):
    kw = {"threading_layer": layer} if par else {}
    env = gym.make_vec("DualRotorSeal-v0", num_envs=64, vectorization_mode="vector_entry_point",
                       parallel=par, **kw)
    env.reset(seed=0)
    env.action_space.seed(0)
    acts = [env.action_space.sample() for _ in range(steps + 20)]
    for a in acts[:20]:
        env.step(a)
    t0 = time.perf_counter()
    for a in acts[20:]:
        env.step(a)
    out["parallel" if par else "serial"] = 64 * steps / (time.perf_counter() - t0)
    env.close()
import numba
out["running"] = numba.threading_layer()
print(json.dumps(out))
"""


def dgemm_rates(n: int = 2000, reps: int = 3) -> dict[int, float]:
    """GFLOP/s of ``a @ b`` (n x n) on 1 and 2 BLAS threads (best of ``reps``)."""
    from threadpoolctl import threadpool_limits
    a = np.random.default_rng(0).standard_normal((n, n))
    out = {}
    for nt in (1, 2):
        with threadpool_limits(nt, "blas"):
            a @ a
            best = min(_timed(lambda: a @ a) for _ in range(reps))
        out[nt] = 2.0 * n ** 3 / best / 1e9
    return out


def _timed(f: object) -> float:
    t0 = time.perf_counter()
    f()  # type: ignore[operator]
    return time.perf_counter() - t0


def layer_rates(layer: str, steps: int) -> dict[str, object]:
    """The child's measurement for ``layer`` (a fresh interpreter, no layer configured)."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_THREADING_LAYER"}
    env["OPENBLAS_NUM_THREADS"] = "1"
    res = subprocess.run([sys.executable, "-c", _CHILD, layer, str(steps)], env=env,
                         capture_output=True, text=True, timeout=900, check=False)
    if res.returncode != 0:
        return {"error": res.stderr.strip().splitlines()[-1] if res.stderr else "failed"}
    return dict(json.loads(res.stdout.strip().splitlines()[-1]))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=200, help="timed vector steps (default 200)")
    p.add_argument("--load", type=int, default=0, help="busy-loop processes (default 0)")
    a = p.parse_args(argv)
    if a.steps < 1 or a.load < 0:
        p.error("--steps must be >= 1 and --load >= 0")
    print(f"load average at the start: {os.getloadavg()}")
    g = dgemm_rates()
    print(f"dgemm 2000^3: {g[1]:.1f} GFLOP/s on 1 BLAS thread, {g[2]:.1f} on 2 "
          f"({g[2] / g[1]:.2f}x)")
    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
            for _ in range(a.load)]
    try:
        for layer in ("workqueue", "tbb", "omp"):
            r = layer_rates(layer, a.steps)
            if "error" in r:
                print(f"{layer:9s}: {r['error']}")
                continue
            s, q = float(r["serial"]), float(r["parallel"])  # type: ignore[arg-type]
            print(f"{layer:9s}: 64 envs serial {s / 1e3:5.1f}k, parallel {q / 1e3:5.1f}k "
                  f"env-steps/s ({q / s:.2f}x; running layer {r['running']})"
                  + (f", {a.load} busy processes" if a.load else ""))
    finally:
        for b in busy:
            b.kill()
    print(f"load average at the end: {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
