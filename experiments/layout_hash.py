"""SHA-256 fingerprints of fixed-seed rollouts: a refactor that moves code must not move bits.

Prints one hash per case (and an ``all`` hash over them): ``DualRotorSeal-v0`` (300 steps of
seeded random actions, observations and rewards), its native vector env (``make_vec`` with
``vector_entry_point``, 4 envs, 100 steps), ``DualRotorSealSpeed-v0`` (200 steps),
``simulate`` on the default model with the seal (0.05 s, numba engine and Python loop) and the
default model's ``modal_analysis`` eigenvalues. Only the public import paths are used, so the
script runs unchanged on both sides of a layout change.

Hashes of the tree before issue 10's layout change (commit de00399, this machine):

    seal_env      8cd2e3370dc9e5f5f2bad4e4b1aebf0e2f0ea6a7b47d7b7a4ab10a8a4b17c0a5
    (filled in by the first run; see the commit that adds this file)

Usage: ``python experiments/layout_hash.py``.
"""

from __future__ import annotations

import hashlib

import gymnasium as gym
import numpy as np

import dualrotor_gym  # noqa: F401  (registers the env ids)
from dualrotor_gym.model.assembly import assemble
from dualrotor_gym.model.excitation import DEFAULT_MODEL_UNBALANCE, ConstantSpeed, Unbalance
from dualrotor_gym.model.integrate import simulate
from dualrotor_gym.model.modal import modal_analysis, rpm_to_rad_s
from dualrotor_gym.model.seal import SealForce, SealParams
from dualrotor_gym.model.spec import load_spec


def _digest(arrays: list[np.ndarray]) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return h.hexdigest()


def single_env(env_id: str, steps: int) -> str:
    """Hash of observations and rewards of one env under seeded random actions."""
    env = gym.make(env_id)
    obs, _ = env.reset(seed=123)
    env.action_space.seed(7)
    out = [np.asarray(obs)]
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        out += [np.asarray(obs), np.asarray([reward])]
        if terminated or truncated:
            obs, _ = env.reset()
            out.append(np.asarray(obs))
    env.close()
    return _digest(out)


def vector_env(steps: int = 100, num_envs: int = 4) -> str:
    """Hash of the native vector env's observations and rewards."""
    env = gym.make_vec("DualRotorSeal-v0", num_envs=num_envs,
                       vectorization_mode="vector_entry_point")
    obs, _ = env.reset(seed=123)
    env.action_space.seed(7)
    out = [np.asarray(obs)]
    for _ in range(steps):
        obs, reward, _, _, _ = env.step(env.action_space.sample())
        out += [np.asarray(obs), np.asarray(reward)]
    env.close()
    return _digest(out)


def simulation(engine: str) -> str:
    """Hash of a short seal simulation of the default model (time, q, v, seal force)."""
    spec = load_spec()
    system = assemble(spec)
    seal = SealForce(SealParams(k_s=2e5, N0=50.0, mu=0.2, r_s=0.04), system.seal_dofs())
    res = simulate(system, ConstantSpeed(rpm_to_rad_s(spec.lp_rpm), rpm_to_rad_s(spec.hp_rpm)),
                   0.05, 1e-5, unbalance=[Unbalance(*u) for u in DEFAULT_MODEL_UNBALANCE],
                   forces=[seal],
                   record_every=5, engine=engine)
    arrays = [res.t, res.q, res.v, res.speeds]
    if res.seal_load is not None:
        arrays.append(res.seal_load)
    return _digest(arrays)


def modal() -> str:
    """Hash of the default model's damped eigenvalues at its operating speeds."""
    spec = load_spec()
    res = modal_analysis(assemble(spec), rpm_to_rad_s(spec.lp_rpm), rpm_to_rad_s(spec.hp_rpm))
    ev = np.asarray(res.eigenvalues)
    return _digest([ev.real, ev.imag])


def main() -> None:
    cases = {
        "seal_env": single_env("DualRotorSeal-v0", 300),
        "vector_env": vector_env(),
        "speed_env": single_env("DualRotorSealSpeed-v0", 200),
        "simulate_numba": simulation("numba"),
        "simulate_python": simulation("python"),
        "modal": modal(),
    }
    for name, h in cases.items():
        print(f"{name:16s}{h}")
    print(f"{'all':16s}{hashlib.sha256(''.join(cases.values()).encode()).hexdigest()}")


if __name__ == "__main__":
    main()
