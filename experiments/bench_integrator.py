"""Benchmark: simulated seconds per wall second, full vs reduced model, with the seal.

Run: ``python experiments/bench_integrator.py [--t-end 0.05] [--dt 5e-5] [--modes 60]``.
Prints the throughput of both models and their ratio, measured in one run, and the
reduced model's amplitude error at supports 2# and 3# against the full model. (A
comparison with ROSS's Newmark at the same dt is still to be added.) No timing is asserted
anywhere.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from dualrotor_gym.model.assembly import assemble
from dualrotor_gym.model.excitation import ConstantSpeed, Unbalance
from dualrotor_gym.model.integrate import simulate
from dualrotor_gym.model.modal import rpm_to_rad_s
from dualrotor_gym.model.reduction import reduce_model
from dualrotor_gym.model.seal import SealForce, SealParams


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=0.05, help="simulated time, s")
    ap.add_argument("--dt", type=float, default=5e-5, help="time step, s")
    ap.add_argument("--modes", type=int, default=60, help="retained modes of the ROM")
    ap.add_argument("--k-s", type=float, default=1e7, help="seal axial stiffness, N/m")
    args = ap.parse_args()
    system = assemble()
    speed = ConstantSpeed(rpm_to_rad_s(system.spec.lp_rpm), rpm_to_rad_s(system.spec.hp_rpm))
    seal = SealForce(SealParams(k_s=args.k_s, N0=50.0, mu=0.3, r_s=0.04), system.seal_dofs())
    unb = [Unbalance("LP", 33, 1e-4), Unbalance("HP", 17, 5e-5, phase=0.5)]
    simulate(system, speed, t_end=2 * args.dt, dt=args.dt, forces=[seal])  # JIT warm-up
    t0 = time.perf_counter()
    full = simulate(system, speed, args.t_end, args.dt, unbalance=unb, forces=[seal])
    t_full = time.perf_counter() - t0
    t0 = time.perf_counter()
    rom_model = reduce_model(system, args.modes)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    rom = simulate(rom_model, speed, args.t_end, args.dt, unbalance=unb, forces=[seal])
    t_rom = time.perf_counter() - t0
    steps = round(args.t_end / args.dt)
    print(f"default model, seal k_s = {args.k_s:.3g} N/m, {steps} steps of {args.dt:g} s")
    print(f"full    ({system.n_dof:4d} DOF): {args.t_end / t_full:8.4f} sim s / wall s "
          f"({1e6 * t_full / steps:7.1f} us/step), status {full.status}")
    print(f"reduced ({rom_model.n_dof:4d} DOF): {args.t_end / t_rom:8.4f} sim s / wall s "
          f"({1e6 * t_rom / steps:7.1f} us/step), status {rom.status}; basis built in "
          f"{t_build:.2f} s")
    print(f"speed-up reduced / full: {t_full / t_rom:6.2f}x")
    for ch in ("2#.x", "3#.x"):
        a, b = full.channel(ch), rom.channel(ch)
        print(f"  {ch}: peak full {np.max(np.abs(a)):.4g} m, max |error| / peak "
              f"{np.max(np.abs(a - b)) / np.max(np.abs(a)):.2e}")


if __name__ == "__main__":
    main()
