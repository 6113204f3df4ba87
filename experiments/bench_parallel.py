"""Scaling of a sweep over workers: ``dualrotor-gym stability`` serially on one BLAS thread
and on N local worker processes (``--jobs N``), in one run.

Run from the repository root::

    python experiments/bench_parallel.py                 # 11 x 10 grid, 1 and 2 workers
    python experiments/bench_parallel.py --jobs 4 --ray  # also 4 processes and Ray

Each configuration runs the same command in a fresh interpreter (its start-up, model
assembly and, for the pools, the workers' start-up included: what a user waits for) and
its ``--json`` output is checked identical to the serial one. The serial run is given
``OPENBLAS_NUM_THREADS=1`` (and OMP / MKL) so it is the honest one-thread baseline; the
target of issue 13 is ``t_N <= 1.2 t_1 / N``. Prints one table (markdown).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time


def _burn(n: int) -> tuple[float, float]:
    """Wall and CPU time (s) of ``n`` Python additions: a probe of the free cores."""
    t, c = time.perf_counter(), time.process_time()
    total = 0
    for i in range(n):
        total += i
    return time.perf_counter() - t, time.process_time() - c


def free_cores(workers: int) -> float:
    """Cores this run gets with ``workers`` busy processes: the sum over them of CPU time
    per wall time (``workers`` on an idle machine; less while other jobs run)."""
    from dualrotor_gym.parallel import Backend, map_tasks

    out = map_tasks(_burn, [4_000_000] * workers, backend=Backend(jobs=workers))
    return sum(cpu / wall for wall, cpu in out)


GRID = ["--k-s-range", "1e7", "6e7", "11", "--mu-range", "0.05", "0.5", "10"]
ONE_THREAD = {k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}


def timed(options: list[str], env: dict[str, str]) -> tuple[float, str]:
    """Wall time (s) and stdout of ``stability GRID --json OPTIONS`` in a fresh process."""
    cmd = [sys.executable, "-m", "dualrotor_gym.cli", "stability", *GRID, "--json", *options]
    t0 = time.perf_counter()
    out = subprocess.run(cmd, env={**os.environ, **env}, check=True, capture_output=True,
                         text=True).stdout
    return time.perf_counter() - t0, out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--jobs", type=int, nargs="+", default=[2],
                   help="worker counts to time besides the serial run (default 2)")
    p.add_argument("--ray", action="store_true", help="also time --ray (a local instance)")
    args = p.parse_args(argv)
    cores = free_cores(max(args.jobs))
    t1, ref = timed(["--jobs", "1"], ONE_THREAD)
    rows = [("serial, 1 BLAS thread", 1, t1, True)]
    for n in args.jobs:
        t, out = timed(["--jobs", str(n)], {})
        rows.append((f"--jobs {n}", n, t, out == ref))
    if args.ray:
        t, out = timed(["--ray"], {})
        rows.append((f"--ray (local, {os.cpu_count()} CPUs)", os.cpu_count() or 1, t,
                     out == ref))
    print(f"stability {' '.join(GRID)}  ({os.cpu_count()} cores; load average "
          f"{os.getloadavg()[0]:.1f} at the end; {cores:.2f} cores free for "
          f"{max(args.jobs)} busy processes at the start)")
    print("| run | workers | wall s | speed-up t_1 / t | target N / 1.2 | same output |")
    print("|---|---|---|---|---|---|")
    for name, n, t, same in rows:
        target = "-" if n == 1 else f"{n / 1.2:.2f}"
        print(f"| {name} | {n} | {t:.1f} | {t1 / t:.2f} | {target} | "
              f"{'yes' if same else 'NO'} |")
    return 0 if all(r[3] for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
