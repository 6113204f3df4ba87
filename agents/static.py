"""Static output feedback: the best *memoryless linear* map from observation to action.

``a = clip(K o)`` with ``o`` the displacement and velocity entries of the observation
(``DualRotorSeal-v1``'s residuals, or v0's raw signals with ``observe_velocity``) and ``K``
a fixed ``(n_act, 2 n_s)`` gain. It is the reference a memoryless policy (an MLP of the
current observation, e.g. PPO's) should at least match: the same information, no state.

Design (:func:`design_static_gain`) on the env's own discrete linear model at its nominal
seal (:func:`agents._design.newmark_model`: the env's Newmark substeps composed, so that
the integrator's frequency error on the fast modes is in the design; the order tracker,
the noise and the contact nonlinearity are not modelled): ``K`` minimises the largest
growth rate ``ln|lambda| / control_dt`` (1/s) of the closed loops ``A + g B K C_o`` over
the gain factors ``g in gain_factors`` (default 1 and 2: a gain margin of 2 against the
model's errors), plus a small ridge ``ridge * |K|^2`` that keeps the gain from amplifying
sensor noise. The largest growth rate is not smooth (the dominant eigenvalue changes as
``K`` moves), so L-BFGS-B minimises its soft maximum ``(1/beta) ln sum_i exp(beta
sigma_i)`` over all eigenvalues, annealed over ``beta`` = 0.5, 2, 8 (1/s)^-1, from
``K = 0``, with the analytic gradient of each eigenvalue
(``d lambda = w^H dA v / (w^H v)``). Reported: the closed-loop growth rate at ``g = 1``.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.optimize as so
from numpy.typing import NDArray

from agents._design import growth_rate, newmark_model, nominal_seal, seal_env
from agents.base import Agent, Array
from dualrotor_gym.errors import ParameterError


def _spectrum(A: Array) -> tuple[NDArray[np.complex128], NDArray[np.complex128],
                                  NDArray[np.complex128]]:
    """Eigenvalues of ``A`` with their right and left eigenvectors (columns)."""
    lam, vl, vr = sla.eig(A, left=True, right=True)
    return lam, vr, vl


def closed_loop_parts(env: Any) -> tuple[Array, Array, Array]:
    """``A, B, C_o`` of :func:`agents._design.newmark_model` with ``C_o`` mapping to the
    observation's displacement and velocity entries (observation units)."""
    u = seal_env(env)
    A, B, C_d, C_v = newmark_model(u)
    return A, B, np.vstack([C_d / u.displacement_scale, C_v / u.velocity_scale])


def design_static_gain(env: Any, gain_factors: tuple[float, ...] = (1.0, 2.0),
                       ridge: float = 1e-7, maxiter: int = 300
                       ) -> tuple[Array, float, float]:
    """The static gain of the module notes for ``env``'s nominal design.

    Returns
    -------
    K : ndarray (n_act, 2 n_s)
        Action units per observation unit.
    rate : float
        Closed-loop growth rate of the design model at gain factor 1, 1/s.
    open_rate : float
        Its open-loop growth rate, 1/s.
    """
    u = seal_env(env)
    if not gain_factors or min(gain_factors) <= 0:
        raise ParameterError(f"gain_factors must be positive, got {gain_factors!r}")
    A, B, C = closed_loop_parts(u)
    m, p = B.shape[1], C.shape[0]

    dt = u.control_dt

    def objective(k: Array, beta: float) -> tuple[float, Array]:
        """Soft maximum ``(1/beta) ln sum_i exp(beta sigma_i)`` of the growth rates
        ``sigma_i = ln|lambda_i| / dt`` (1/s) of every closed loop, and its gradient."""
        K = k.reshape(m, p)
        sig, dsig = [], []
        for g in gain_factors:
            lam, vr, vl = _spectrum(A + g * B @ K @ C)
            keep = np.abs(lam) > 1e-6  # the map's (near-)zero eigenvalues never dominate
            lam, vr, vl = lam[keep], vr[:, keep], vl[:, keep]
            wB = vl.conj().T @ B  # (n, m)
            Cv = C @ vr  # (p, n)
            den = np.einsum("ij,ij->j", vl.conj(), vr)
            coef = np.conj(lam) / (np.abs(lam) ** 2 * dt) / den
            sig.append(np.log(np.abs(lam)) / dt)
            # d sigma_i / dK = g Re(conj(l)/|l|^2 (w_i^H B)' (C v_i)' / (w_i^H v_i)) / dt
            dsig.append(g * np.real(np.einsum("n,nm,pn->nmp", coef, wB, Cv)))
        s_all, d_all = np.concatenate(sig), np.concatenate(dsig)
        top = s_all.max()
        wgt = np.exp(beta * (s_all - top))
        f = top + np.log(wgt.sum()) / beta
        grad = np.einsum("n,nmp->mp", wgt / wgt.sum(), d_all)
        return f + ridge * float(k @ k), grad.ravel() + 2 * ridge * k

    k = np.zeros(m * p)
    for beta in (0.5, 2.0, 8.0):  # anneal the soft maximum towards the maximum
        res = so.minimize(objective, k, args=(beta,), jac=True, method="L-BFGS-B",
                          options={"maxiter": maxiter})
        k = res.x
    K = res.x.reshape(m, p)
    return K, growth_rate(A + B @ K @ C, dt), growth_rate(A, dt)


#: gains designed ahead (``python -m agents.static`` writes them) for the benchmark's cases
SHIPPED_GAINS = Path(__file__).resolve().parent / "policies" / "static_v1.json"
_DESIGNS: dict[str, tuple[Array, float, float]] = {}


def design_key(env: Any) -> dict[str, Any]:
    """Everything :func:`design_static_gain` depends on, as a JSON-able dict.

    The FE model enters as a SHA-256 of its mass and stiffness matrices rounded to float32
    (``system_f32_sha256``): their float64 bits can differ between machines at round-off
    (they did between the development machines of sessions 22 and 23; the cause, NumPy's
    or the BLAS's CPU-dependent paths, was not traced), which made every shipped gain miss
    on the new machine and be designed again. Rounded to float32 they agree unless the
    model changes by more than ~1e-7 relative (or a round-off difference straddles a
    float32 rounding midpoint, ~1e-9 per entry that differs)."""
    u = seal_env(env)
    seal = nominal_seal(u)
    return {"env": type(u).__name__, "k_s": seal.k_s, "mu": seal.mu, "N0": seal.N0,
            "r_s": seal.r_s, "n_uniform": seal.n_uniform, "actuators": list(u.actuators),
            "sensors": list(u.sensors), "force_limit": u.force_limit,
            "actuator_tau": u.actuator_tau, "control_dt": u.control_dt, "dt": u.dt,
            "model": type(u.model).__name__, "n_q": int(u.model.M.shape[0]),
            "displacement_scale": u.displacement_scale, "velocity_scale": u.velocity_scale,
            "system_f32_sha256": hashlib.sha256(
                np.ascontiguousarray(u.system.M, dtype=np.float32).tobytes()
                + np.ascontiguousarray(u.system.K, dtype=np.float32).tobytes()).hexdigest()}


def _shipped() -> dict[str, tuple[Array, float, float]]:
    if not SHIPPED_GAINS.is_file():
        return {}
    rows = json.loads(SHIPPED_GAINS.read_text())
    return {json.dumps(r["key"], sort_keys=True): (np.array(r["K"]), r["rate"], r["open_rate"])
            for r in rows}


def static_gain(env: Any) -> tuple[Array, float, float]:
    """:func:`design_static_gain` of ``env``: from :data:`SHIPPED_GAINS` when designed
    ahead for the same key (:func:`design_key`), else designed now (about a minute) and
    remembered within the process."""
    key = json.dumps(design_key(env), sort_keys=True)
    if key not in _DESIGNS:
        shipped = _shipped()
        _DESIGNS[key] = shipped[key] if key in shipped else design_static_gain(env)
    return _DESIGNS[key]


class StaticGainAgent(Agent):
    """``a = clip(K o[:2 n_s])`` (stateless; see the module notes).

    Parameters
    ----------
    observation_space, action_space : gymnasium.spaces.Box
    K : ndarray (n_act, 2 n_s)
        Gain, action units per observation unit.
    """

    name = "static"

    def __init__(self, observation_space: Any, action_space: Any, K: Array) -> None:
        super().__init__(observation_space, action_space)
        self.K = np.asarray(K, dtype=np.float64)
        if self.K.ndim != 2 or self.K.shape[0] != self.n_act or self.K.shape[1] > self.n_obs:
            raise ParameterError(f"K must have shape ({self.n_act}, <= {self.n_obs}), "
                                 f"got {self.K.shape}")
        self._Kt = self.K.T

    @classmethod
    def for_env(cls, env: Any) -> StaticGainAgent:
        """The gain designed for ``env``'s nominal seal (:func:`static_gain`)."""
        u = seal_env(env)
        if not u.observe_velocity:
            raise ValueError("the static gain feeds back displacements and velocities: use "
                             "DualRotorSeal-v1, or v0 with observe_velocity=True")
        K, _, _ = static_gain(u)
        return cls(u.observation_space, u.action_space, K)

    def _act(self, obs: NDArray[np.float64], state: Any, deterministic: bool
             ) -> tuple[Array, Any]:
        return obs[:, :self._Kt.shape[0]] @ self._Kt, None


#: the cases designed ahead: the v1 benchmark's default case and its two splits
SHIPPED_CASES: tuple[dict[str, Any], ...] = ({}, {"split": "train"}, {"split": "test"})


def main() -> None:
    """Design the gains of :data:`SHIPPED_CASES` and write :data:`SHIPPED_GAINS`."""
    import time

    import gymnasium as gym

    import dualrotor_gym  # noqa: F401  (registers the ids)

    rows = []
    for kw in SHIPPED_CASES:
        env = gym.make("DualRotorSeal-v1", **kw)
        t0 = time.perf_counter()
        K, rate, open_rate = design_static_gain(env)
        print(f"DualRotorSeal-v1 {kw}: growth rate {open_rate:+.3f} -> {rate:+.3f} 1/s, "
              f"max |K| {np.abs(K).max():.4g}, {time.perf_counter() - t0:.0f} s")
        rows.append({"key": design_key(env), "K": K.tolist(), "rate": rate,
                     "open_rate": open_rate, "env_kwargs": kw})
    SHIPPED_GAINS.write_text(json.dumps(rows, indent=1) + "\n")
    print(f"wrote {SHIPPED_GAINS}")


if __name__ == "__main__":
    main()
