"""Benchmark: assembly, one modal solve and a 50-speed Campbell of the default model.

Run: ``python experiments/bench_modal.py [SPEC.toml] [--repeat N]``. Prints wall times
(best of N) and, measured in the same run, the speed-up of solving the uncoupled rotors
as separate eigenproblems over one dense solve of the whole system. "One modal solve"
includes whirl and rotor classification of every mode. No timing is asserted anywhere:
machines are noisy; read the ratios.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
import scipy.linalg as sla

from dualrotor_gym.analysis.campbell import campbell
from dualrotor_gym.analysis.modal import (
    block_state_matrix,
    modal_analysis,
    rpm_to_rad_s,
    state_matrix,
    uncoupled_blocks,
)
from dualrotor_gym.fe.assembly import RotorSystem
from dualrotor_gym.fe.spec import load_spec


def best_of(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("spec", nargs="?")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    spec = load_spec(args.spec)
    lp, hp = rpm_to_rad_s(spec.lp_rpm), rpm_to_rad_s(spec.hp_rpm)

    t_load = best_of(lambda: load_spec(args.spec), args.repeat)
    t_asm = best_of(lambda: RotorSystem.from_spec(spec), args.repeat)
    system = RotorSystem.from_spec(spec)
    modal_analysis(system, lp, hp)  # warm the per-system caches
    t_modal = best_of(lambda: modal_analysis(system, lp, hp), args.repeat)
    t_dense = best_of(lambda: sla.eig(state_matrix(system, lp, hp)), args.repeat)
    n_blocks = len(uncoupled_blocks(system))
    t_split = best_of(lambda: [sla.eig(block_state_matrix(system, k, lp, hp))
                               for k in range(n_blocks)], args.repeat)
    speeds = np.linspace(0.0, rpm_to_rad_s(1.2 * spec.lp_rpm), 50)
    t_camp = best_of(lambda: campbell(system, speeds, n_modes=14,
                                      find_critical_speeds=False), 1)
    t0 = time.perf_counter()
    c = campbell(system, speeds, n_modes=14)
    t_camp_crit = time.perf_counter() - t0

    print(f"model: {spec.name}: {len(system.nodes)} nodes, {system.n_dof} DOF")
    print(f"read + validate TOML          {1e3 * t_load:9.2f} ms")
    print(f"assemble M, K, C, G_LP, G_HP  {1e3 * t_asm:9.2f} ms")
    print(f"one modal solve (all modes)   {1e3 * t_modal:9.2f} ms")
    print(f"  eigensolver, one dense solve {1e3 * t_dense:8.2f} ms")
    print(f"  eigensolver, {n_blocks} uncoupled blocks {1e3 * t_split:6.2f} ms  "
          f"(speed-up of the split: {t_dense / t_split:5.2f}x)")
    print(f"50-speed Campbell, tracking   {t_camp:9.2f} s")
    print(f"50-speed Campbell + criticals {t_camp_crit:9.2f} s "
          f"({len(c.critical_speeds)} crossings refined)")


if __name__ == "__main__":
    main()
