"""SHA-256 fingerprints of fixed-seed rollouts: a refactor that moves code must not move bits.

Prints one hash per case (and an ``all`` hash over them): ``DualRotorSeal-v0`` (300 steps of
seeded random actions, observations and rewards), its native vector env (``make_vec`` with
``vector_entry_point``, 4 envs, 100 steps), ``DualRotorSealSpeed-v0`` (200 steps),
``simulate`` on the default model with the seal (0.05 s, numba engine and Python loop) and the
default model's ``modal_analysis`` eigenvalues; the same simulation on its 40-mode reduced model
with the full state recorded. Only the public import paths are used, so the
script runs unchanged on both sides of a layout change.

Hashes of the tree before issue 10's layout change (commit de00399, this machine):

    seal_env        5ad5bab43551756a9ecbdd0df5534dc9ca4ba0b03fabab0a70c31e7778c284b7
    vector_env      fd3e9506b224f3dab97755a79216d857dc1b6ad37c99d3723f26cef20a424b85
    speed_env       12a1a240e7e46daff05d9f30ecbd3ab0f1319e03ae2747b59dc2c54dae6820e3
    simulate_numba  d4e23d8b91854606d0d26e39ba4e3fa8875861cabaa9144eef863661f351b224
    simulate_python 362ca181ad0ce40c1dcf36c097ec401b5e0834f57987678c109ed3fae9b340bb
    reduced_numba   6dedffb56f5105f1786892568817042b4ec6e52b2b8607c5df233b7cd0e372bb
    reduced_python  20f3987d648b53c6ed87f987651a3637061b490978490cc7cd4747f24ae78a76
    modal           3a1dcfbb332b76f5a83db9ccc64e74c6d735f55f1792c6d91371fd0cf5267eff
    all             a3daf7a68ae4e94b0a53508ae3a4ac6866ebbd903c40da552181092f9fb8b423

The bits depend on the machine's BLAS and CPU: on session 23's 2-core AMD EPYC (Zen 5)
machine de00399 and the tree of that session both print ``all 1da45ad72be6...``. Compare
two trees on one machine.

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
from dualrotor_gym.model.reduction import reduce_model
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


def simulation(engine: str, n_modes: int = 0) -> str:
    """Hash of a short seal simulation of the default model (time, q, v, seal force); with
    ``n_modes`` on its reduced model, recording the full state."""
    spec = load_spec()
    system = assemble(spec)
    model = reduce_model(system, n_modes) if n_modes else system
    seal = SealForce(SealParams(k_s=2e5, N0=50.0, mu=0.2, r_s=0.04), system.seal_dofs())
    res = simulate(model, ConstantSpeed(rpm_to_rad_s(spec.lp_rpm), rpm_to_rad_s(spec.hp_rpm)),
                   0.05, 1e-5, unbalance=[Unbalance(*u) for u in DEFAULT_MODEL_UNBALANCE],
                   forces=[seal],
                   record_every=5, record_all=bool(n_modes), engine=engine)
    arrays = [res.t, res.q, res.v, res.speeds]
    if res.q_all is not None and res.v_all is not None:
        arrays += [res.q_all, res.v_all]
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
        "reduced_numba": simulation("numba", 40),
        "reduced_python": simulation("python", 40),
        "modal": modal(),
    }
    for name, h in cases.items():
        print(f"{name:16s}{h}")
    print(f"{'all':16s}{hashlib.sha256(''.join(cases.values()).encode()).hexdigest()}")


if __name__ == "__main__":
    main()
