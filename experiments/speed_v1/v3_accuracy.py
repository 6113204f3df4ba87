"""How far ``DualRotorSealSpeed-v3``'s integrator is from v2's: support displacements of the
two ``speed_matrices`` settings on the same run-ups.

Run from the repository root::

    python experiments/speed_v1/v3_accuracy.py [--actions 0 0.35 0.7 1.0] [--steps 300]

Each run starts settled at 2000 rpm on a stable seal (k_s 1e7 N/m, perturbation 1e-6 m,
no band scan) and commands a constant LP rate ``action x 600 rad/s^2`` for ``--steps``
control steps (0.5 ms each), once with ``speed_matrices="substep"`` (v2's integrator) and
once with ``"step"`` (v3's); prints the largest difference of the support displacements
over the run relative to their peak. At ``action = 0`` (constant speed) both solve the same
equations and differ by round-off; under a ramp the difference is first order in the
speed offset, i.e. proportional to the rate (docs/speed_v1.md, "v3";
``tests/test_env_speed_v3.py`` asserts both with this module's :func:`displacements`).
"""

from __future__ import annotations

import argparse

import numpy as np

from dualrotor_gym.envs.speed_env import DualRotorSealSpeedEnv


def displacements(speed_matrices: str, action: float, steps: int = 300) -> np.ndarray:
    """Support displacements (steps, n_sensor_channels), m, of one constant-rate run-up."""
    e = DualRotorSealSpeedEnv(k_s=1e7, perturbation=1e-6, band="none",
                              speed_matrices=speed_matrices)
    e.reset(seed=1)
    out = []
    for _ in range(steps):
        _, _, term, _, info = e.step(np.array([action], np.float32))
        if term:
            raise RuntimeError(f"the run-up ended early: {info['status']}")
        out.append(info["support_displacement_m"])
    return np.array(out)


def relative_difference(action: float, steps: int = 300) -> float:
    """``max |step - substep| / max |substep|`` of the support displacements."""
    ref = displacements("substep", action, steps)
    got = displacements("step", action, steps)
    return float(np.max(np.abs(got - ref)) / np.max(np.abs(ref)))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--actions", type=float, nargs="+", default=[0.0, 0.35, 0.7, 1.0])
    p.add_argument("--steps", type=int, default=300)
    a = p.parse_args(argv)
    print(f"{a.steps} steps from 2000 rpm, k_s 1e7; max |v3 - v2| / peak of the support "
          "displacements")
    for act in a.actions:
        print(f"LP rate {act:5.2f} x 600 rad/s^2: {relative_difference(act, a.steps):.3e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
