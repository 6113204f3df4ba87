"""Newmark integration: closed-form checks, conservation, nonlinear path, stop statuses."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from dualrotor_gym.analysis.stability import growth_rate, seal_modes
from dualrotor_gym.dynamics.excitation import ConstantSpeed, SpeedFunction, SpeedRamp, Unbalance
from dualrotor_gym.dynamics.integrate import simulate
from dualrotor_gym.dynamics.reduction import ReducedModel, reduce_model
from dualrotor_gym.dynamics.results import SEAL_LOAD_COLUMNS, SimulationResult
from dualrotor_gym.dynamics.seal import SealForce, SealParams, seal_load
from dualrotor_gym.errors import ParameterError
from dualrotor_gym.fe.assembly import RotorSystem
from dualrotor_gym.fe.spec import spec_from_dict


def rotor(damping: float = 0.0, cross: float = 0.0) -> RotorSystem:
    """A 2-disk LP rotor on two bearings and a short HP rotor (no coupling)."""
    el = {"L": 0.15, "od": 0.05, "id": 0.0, "material": "steel"}
    hel = {"L": 0.15, "od": 0.09, "id": 0.07, "material": "steel"}
    d = {
        "name": "test", "operating": {"lp_rpm": 6000.0, "hp_rpm": 8000.0},
        "materials": {"steel": {"E": 2.1e11, "G": 8.1e10, "rho": 7800.0}},
        "rotors": [
            {"name": "LP", "elements": [el] * 6,
             "disks": [{"node": 2, "m": 8.0, "Id": 0.04, "Ip": 0.07},
                       {"node": 4, "m": 6.0, "Id": 0.03, "Ip": 0.05}]},
            {"name": "HP", "z0": 0.15, "elements": [hel] * 2,
             "disks": [{"node": 1, "m": 4.0, "Id": 0.02, "Ip": 0.03}]},
        ],
        "bearings": [
            {"name": "1#", "rotor": "LP", "node": 0, "kxx": 1e7, "kyy": 1.5e7,
             "kxy": cross, "cxx": damping, "cyy": damping},
            {"name": "2#", "rotor": "LP", "node": 6, "kxx": 1e7, "kyy": 1.5e7,
             "cxx": damping, "cyy": damping},
            {"name": "3#", "rotor": "HP", "node": 0, "kxx": 2e7, "kyy": 2e7,
             "cxx": damping, "cyy": damping},
            {"name": "4#", "rotor": "HP", "node": 2, "kxx": 2e7, "kyy": 2e7,
             "cxx": damping, "cyy": damping},
        ],
        "seal": {"lp_node": 3, "hp_node": 1},
    }
    return RotorSystem.from_spec(spec_from_dict(d))


def test_unbalance_steady_state_matches_harmonic_solution() -> None:
    """Started on the steady state, Newmark stays on it, exactly.

    Closed form: with F = Re(F^ e^{iWt}), F^_x = u W^2, F^_y = -i u W^2 at the disk node, the
    continuous steady state is q = Re(Q e^{iWt}), (K - W^2 M + i W D) Q = F^, D = C + W G.
    Average-acceleration Newmark is the trapezoidal rule, whose discrete steady state is the
    same formula at the shifted frequency Wd = (2/dt) tan(W dt/2) in the operator (the force
    is still sampled at W): q_n = Re(Qd e^{iW t_n}) with (K - Wd^2 M + i Wd D) Qd = F^.
    """
    sysm = rotor(damping=300.0)
    W = 600.0  # rad/s on both rotors
    dt = 2e-5
    u = Unbalance("LP", 2, 1e-4, phase=0.0)
    D = sysm.damping(W, W)
    F = np.zeros(sysm.n_dof, dtype=complex)
    ix = sysm.dof("LP", 2, "x")
    F[ix], F[ix + 1] = u.magnitude * W**2, -1j * u.magnitude * W**2
    Wd = 2.0 / dt * np.tan(W * dt / 2.0)
    Q = np.linalg.solve(sysm.K - W**2 * sysm.M + 1j * W * D, F)
    Qd = np.linalg.solve(sysm.K - Wd**2 * sysm.M + 1j * Wd * D, F)
    res = simulate(sysm, ConstantSpeed(W, W), t_end=0.05, dt=dt, unbalance=[u],
                   q0=Qd.real, v0=(1j * Wd * Qd).real, record_all=True)
    assert res.status == "ok" and res.q_all is not None
    exact_d = (Qd[None, :] * np.exp(1j * W * res.t[:, None])).real
    err = np.max(np.abs(res.q_all - exact_d)) / np.max(np.abs(Qd))
    # only round-off remains: 2500 steps of a well-conditioned solve (~1e-16 each, growing
    # at most linearly): 1e-10 leaves margin and is 1e5 below the discretisation effect
    assert err < 1e-10
    # the discrete and continuous steady states differ at O((W dt)^2) = 1.4e-4 (relative,
    # amplified near resonance), so the check above would see a wrong operator or force
    shift = np.max(np.abs(Qd - Q)) / np.max(np.abs(Q))
    assert 1e-7 < shift < 1e-2


def test_energy_exact_with_full_velocity() -> None:
    """Average-acceleration Newmark is the trapezoidal rule: for M q'' + G q' + K q = 0 with
    G skew-symmetric it conserves E = (v'Mv + q'Kq)/2 exactly (a Cayley map keeps quadratic
    invariants), so gyroscopic coupling must not change the energy."""
    sysm = rotor(damping=0.0)
    rng = np.random.default_rng(1)
    q0 = 1e-5 * rng.standard_normal(sysm.n_dof)
    res = simulate(sysm, ConstantSpeed(800.0, 1100.0), t_end=0.02, dt=1e-5, q0=q0,
                   record_all=True)
    assert res.q_all is not None and res.v_all is not None
    e = 0.5 * np.einsum("ti,ij,tj->t", res.q_all, sysm.K, res.q_all) + 0.5 * np.einsum(
        "ti,ij,tj->t", res.v_all, sysm.M, res.v_all)
    # 2000 steps of a unitary-like (Cayley) map: round-off drift ~ n_steps * 1e-16 * cond
    assert np.max(np.abs(e - e[0])) / e[0] < 1e-9


def test_damping_dissipates() -> None:
    sysm = rotor(damping=2000.0)
    q0 = np.zeros(sysm.n_dof)
    q0[sysm.dof("LP", 3, "x")] = 1e-5
    res = simulate(sysm, ConstantSpeed(800.0, 1100.0), t_end=0.05, dt=2e-5, q0=q0,
                   record_all=True)
    assert res.q_all is not None and res.v_all is not None
    e = 0.5 * np.einsum("ti,ij,tj->t", res.q_all, sysm.K, res.q_all) + 0.5 * np.einsum(
        "ti,ij,tj->t", res.v_all, sysm.M, res.v_all)
    # with C positive semi-definite and G skew, dE/dt = -v'Cv <= 0 at every step
    assert np.all(np.diff(e) <= 1e-12 * e[0])
    # discrete energy balance of average-acceleration Newmark (exact, from averaging the
    # equation of motion at t_n and t_n+1): E_n+1 - E_n = -dt * vm' C vm, vm = (v_n + v_n+1)/2
    # (the gyroscopic part drops out: vm' G vm = 0)
    vm = 0.5 * (res.v_all[1:] + res.v_all[:-1])
    loss = 2e-5 * np.einsum("ti,ij,tj->t", vm, sysm.C, vm)
    np.testing.assert_allclose(np.diff(e), -loss, rtol=0, atol=1e-10 * e[0])
    assert e[-1] < 0.9 * e[0]  # and the loss is not negligible


@dataclass
class LinearSpring:
    """A 'nonlinear' force that is in fact linear: F = -K_s q on a few DOFs."""

    dofs: NDArray[np.intp]
    k: NDArray[np.float64]

    def evaluate(self, q, v, lp_speed, hp_speed):  # type: ignore[no-untyped-def]
        return -self.k @ q, self.k, np.zeros_like(self.k)


def test_nonlinear_path_equals_assembled_linear_model() -> None:
    """A force with constant Jacobian through the Newton/Woodbury path gives the same
    history as the same stiffness assembled into K (the path is exact, not approximate)."""
    base = rotor(damping=500.0)
    seal = base.seal_dofs()
    rng = np.random.default_rng(2)
    a = rng.standard_normal((8, 8))
    ks = 1e6 * (a @ a.T / 8 + np.eye(8))  # SPD so the modified model stays stable
    ks[2:4, 2:4] *= 1e-3  # rotational DOFs: N m/rad scale
    spring = LinearSpring(seal, ks)
    q0 = 1e-6 * rng.standard_normal(base.n_dof)
    speed = ConstantSpeed(700.0, 900.0)
    r1 = simulate(base, speed, 0.01, 2e-5, forces=[spring], q0=q0, record_all=True)
    K2 = base.K.copy()
    K2[np.ix_(seal, seal)] += ks
    object.__setattr__(base, "K", K2)  # same system with the spring assembled
    r2 = simulate(base, speed, 0.01, 2e-5, q0=q0, record_all=True)
    assert r1.q_all is not None and r2.q_all is not None
    # Newton converges in one step for a linear force; the only difference is round-off in
    # two algebraically equal solves (Woodbury vs direct), amplified mildly over 500 steps
    assert np.max(np.abs(r1.q_all - r2.q_all)) <= 1e-8 * np.max(np.abs(r2.q_all))


@dataclass
class NegativeDamper:
    dofs: NDArray[np.intp]
    c: float

    def evaluate(self, q, v, lp_speed, hp_speed):  # type: ignore[no-untyped-def]
        n = len(self.dofs)
        return self.c * v, np.zeros((n, n)), -self.c * np.eye(n)


def test_divergence_is_reported_not_nan() -> None:
    sysm = rotor(damping=100.0)
    dofs = np.array([sysm.dof("LP", 3, "x"), sysm.dof("LP", 3, "y")])
    q0 = np.zeros(sysm.n_dof)
    q0[dofs[0]] = 1e-6
    res = simulate(sysm, ConstantSpeed(500.0, 600.0), 2.0, 5e-5,
                   forces=[NegativeDamper(dofs, 3e4)], q0=q0, divergence_limit=1e-3)
    assert res.status == "diverged"
    assert "divergence_limit" in res.message
    assert res.t[-1] < 2.0 and np.all(np.isfinite(res.q))
    assert np.max(np.abs(res.q)) <= 1e-3


def test_rub_status() -> None:
    sysm = rotor(damping=100.0)
    q0 = np.zeros(sysm.n_dof)
    q0[sysm.dof("LP", 3, "x")] = 2e-4  # 0.2 mm relative offset at the seal
    res = simulate(sysm, ConstantSpeed(500.0, 600.0), 0.01, 5e-5, q0=q0, rub_clearance=1e-4)
    assert res.status == "rub" and len(res.t) == 1


def test_ramp_and_function_schedules_agree() -> None:
    """A linear run-up given as a ramp and as callables gives the same history."""
    sysm = rotor(damping=300.0)
    u = [Unbalance("LP", 2, 1e-4), Unbalance("HP", 1, 5e-5, phase=1.0)]
    ramp = SpeedRamp(lp0=100.0, lp1=900.0, hp0=130.0, hp1=1200.0, t0=0.0, t1=0.05)
    fun = SpeedFunction(lambda t: 100.0 + 16000.0 * min(t, 0.05),
                        lambda t: 130.0 + 21400.0 * min(t, 0.05),
                        lp_dot=lambda t: 16000.0 if t <= 0.05 else 0.0,
                        hp_dot=lambda t: 21400.0 if t <= 0.05 else 0.0)
    r1 = simulate(sysm, ramp, 0.04, 2e-5, unbalance=u)
    r2 = simulate(sysm, fun, 0.04, 2e-5, unbalance=u)
    np.testing.assert_allclose(r1.q, r2.q, rtol=0, atol=1e-12 * np.max(np.abs(r1.q)))
    assert r1.speeds[-1, 0] == pytest.approx(100.0 + 16000.0 * 0.04)


def test_angular_acceleration_terms_matter() -> None:
    """The w' terms (unbalance tangential force, w' G q) change the run-up response."""
    sysm = rotor(damping=300.0)
    u = [Unbalance("LP", 2, 1e-4)]
    ramp = SpeedRamp(lp0=100.0, lp1=900.0, hp0=130.0, hp1=1200.0, t0=0.0, t1=0.05)
    no_acc = SpeedFunction(lambda t: ramp.speeds(t)[0],
                           lambda t: ramp.speeds(t)[1], lp_dot=lambda t: 0.0,
                           hp_dot=lambda t: 0.0)
    r1 = simulate(sysm, ramp, 0.04, 2e-5, unbalance=u)
    r2 = simulate(sysm, no_acc, 0.04, 2e-5, unbalance=u)
    diff = np.max(np.abs(r1.q - r2.q)) / np.max(np.abs(r1.q))
    assert diff > 1e-3


def test_save_load_round_trip(tmp_path) -> None:  # type: ignore[no-untyped-def]
    sysm = rotor(damping=300.0)
    res = simulate(sysm, ConstantSpeed(600.0, 800.0), 0.005, 5e-5,
                   unbalance=[Unbalance("LP", 2, 1e-4)])
    path = res.save(tmp_path / "run.npz")
    back = SimulationResult.load(path)
    assert back.channels == res.channels and back.status == res.status
    np.testing.assert_array_equal(back.q, res.q)
    np.testing.assert_array_equal(back.t, res.t)
    assert back.channel("2#.x").shape == res.t.shape


def test_deterministic() -> None:
    sysm = rotor(damping=300.0)
    args = dict(unbalance=[Unbalance("LP", 2, 1e-4)])
    r1 = simulate(sysm, ConstantSpeed(600.0, 800.0), 0.005, 5e-5, **args)  # type: ignore[arg-type]
    r2 = simulate(sysm, ConstantSpeed(600.0, 800.0), 0.005, 5e-5, **args)  # type: ignore[arg-type]
    np.testing.assert_array_equal(r1.q, r2.q)


@pytest.mark.parametrize(("kw", "match"), [
    ({"t_end": -1.0}, "t_end must be > 0"),
    ({"dt": float("nan")}, "dt must be finite"),
    ({"q0": np.zeros(3)}, r"q0 must have shape"),
    ({"divergence_limit": 0.0}, "divergence_limit must be > 0"),
])
def test_bad_arguments(kw, match) -> None:  # type: ignore[no-untyped-def]
    sysm = rotor()
    args = {"t_end": 0.01, "dt": 1e-4, **kw}
    with pytest.raises(ParameterError, match=match):
        simulate(sysm, ConstantSpeed(100.0, 100.0), **args)


def test_unbalance_validation() -> None:
    with pytest.raises(ParameterError, match=r"Unbalance\.magnitude must be >= 0"):
        Unbalance("LP", 2, -1.0)
    with pytest.raises(ParameterError, match=r"Unbalance\.rotor"):
        Unbalance("IP", 2, 1.0)


# ----------------------------------------------------------------- numba engine = Python loop
# The numba kernel mirrors the Python loop operation by operation except for the Newton
# solve (precomputed inverse of the linear effective matrix + rank-8 Woodbury for the seal,
# against an LU solve, or a dense solve of the whole Newton matrix on a reduced model) and
# libm's sin/cos against NumPy's: per step a relative difference of a few eps times the
# effective matrix's condition number (dominated by 4 M / dt^2: small). It accumulates about
# linearly over the steps, also on an unstable run (the difference grows at the same rate as
# the solution). Observed <= 5e-12 of each history's peak over 200-2500 steps; 1e-9 leaves
# room for other BLAS builds and stays far below any physical effect (Newton's own tolerance
# is 1e-10 per step, the reduced model's error ~1e-3).
ENGINE_RTOL = 1e-9
SMALL_SEAL = SealParams(k_s=2e7, N0=50.0, mu=0.3, r_s=0.03)  # stable at (700, 900) rad/s
STRONG_SEAL = SealParams(k_s=3e8, N0=500.0, mu=1.0, r_s=0.04)  # grows at 44 1/s, 1163 Hz


def both_engines(model: RotorSystem | ReducedModel, speed: ConstantSpeed, t_end: float,
                 dt: float, **kw: Any) -> tuple[SimulationResult, SimulationResult]:
    """The same run through the Python loop and the numba kernel, checked to agree."""
    py = simulate(model, speed, t_end, dt, engine="python", **kw)
    nb = simulate(model, speed, t_end, dt, engine="numba", **kw)
    assert (nb.status, nb.message) == (py.status, py.message)
    assert nb.channels == py.channels
    np.testing.assert_array_equal(nb.t, py.t)  # same kept steps, same stop step
    np.testing.assert_array_equal(nb.speeds, py.speeds)
    pairs = [(nb.q, py.q), (nb.v, py.v), (nb.q_all, py.q_all), (nb.v_all, py.v_all),
             (nb.seal_load, py.seal_load)]
    for b, a in pairs:
        assert (a is None) == (b is None)
        if a is not None and b is not None:
            assert a.shape == b.shape
            np.testing.assert_allclose(b, a, rtol=0, atol=ENGINE_RTOL * np.max(np.abs(a)))
    return py, nb


def small_rom(sysm: RotorSystem) -> ReducedModel:
    return reduce_model(sysm, 8)


@pytest.mark.parametrize("reduced", [False, True])
def test_engines_agree_linear_unbalance(reduced: bool) -> None:
    sysm = rotor(damping=300.0)
    model = small_rom(sysm) if reduced else sysm
    u = [Unbalance("LP", 2, 1e-4), Unbalance("HP", 1, 5e-5, phase=1.0)]
    py, _ = both_engines(model, ConstantSpeed(600.0, 800.0), 0.02, 2e-5, unbalance=u,
                         record_all=not reduced, record_every=1 if reduced else 3)
    assert py.status == "ok" and py.seal_load is None and len(py.t) == (1001 if reduced else 334)


@pytest.mark.parametrize("reduced", [False, True])
def test_engines_agree_stable_seal(reduced: bool) -> None:
    sysm = rotor(damping=300.0)
    model = small_rom(sysm) if reduced else sysm
    seal = SealForce(SMALL_SEAL, sysm.seal_dofs())
    u = [Unbalance("LP", 3, 1e-4), Unbalance("HP", 1, 5e-5, phase=0.5)]
    py, _ = both_engines(model, ConstantSpeed(700.0, 900.0), 0.02, 2e-5, unbalance=u,
                         forces=[seal], record_all=reduced)
    assert py.status == "ok" and py.seal_load is not None
    assert np.max(np.abs(py.seal_load)) > 0.01  # the seal carries load (N, N m)


def _unstable_start(sysm: RotorSystem) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The least stable linear mode with the strong seal, 0.1 um at its largest translation."""
    m = seal_modes(sysm, 700.0, 900.0, STRONG_SEAL, n_modes=20)
    sigma, i = growth_rate(m)
    assert sigma > 10.0
    shape = m.shapes[:, i]
    amp = 1e-7 / np.max(np.abs(shape.real[np.r_[0:sysm.n_dof:4, 1:sysm.n_dof:4]]))
    return amp * shape.real, amp * (m.eigenvalues[i] * shape).real


def test_engines_agree_unstable_seal_until_divergence_and_rub() -> None:
    sysm = rotor(damping=50.0)
    q0, v0 = _unstable_start(sysm)
    seal = SealForce(STRONG_SEAL, sysm.seal_dofs())
    speed = ConstantSpeed(700.0, 900.0)
    py, _ = both_engines(sysm, speed, 0.05, 2e-5, forces=[seal], q0=q0, v0=v0,
                         divergence_limit=3e-7)
    assert py.status == "diverged" and "divergence_limit" in py.message
    assert 500 < len(py.t) < 2500  # stopped mid-run (at the same step in both)
    qs = q0[sysm.seal_dofs()]
    e0 = float(np.hypot(qs[0] - qs[4], qs[1] - qs[5]))
    py, _ = both_engines(sysm, speed, 0.05, 2e-5, forces=[seal], q0=q0, v0=v0,
                         rub_clearance=3.0 * e0)
    assert py.status == "rub" and 500 < len(py.t) < 2500


def test_engines_agree_on_newton_failure() -> None:
    sysm = rotor(damping=300.0)
    seal = SealForce(SMALL_SEAL, sysm.seal_dofs())
    py, _ = both_engines(sysm, ConstantSpeed(700.0, 900.0), 0.01, 2e-5, forces=[seal],
                         unbalance=[Unbalance("LP", 3, 1e-4)], max_newton=1)
    assert py.status == "diverged" and "Newton did not converge in 1" in py.message


def test_seal_load_is_the_load_at_the_recorded_state(tmp_path) -> None:  # type: ignore[no-untyped-def]
    sysm = rotor(damping=300.0)
    seal = SealForce(SMALL_SEAL, sysm.seal_dofs())
    res = simulate(sysm, ConstantSpeed(700.0, 900.0), 0.004, 2e-5, forces=[seal],
                   unbalance=[Unbalance("LP", 3, 1e-4)], record_every=7)
    assert res.seal_load is not None and res.seal_load.shape == (len(res.t), 8)
    cols = [res.channels.index(f"seal.{n}") for n in
            ("xL", "yL", "thxL", "thyL", "xH", "yH", "thxH", "thyH")]
    for k in (0, len(res.t) // 2, len(res.t) - 1):
        expect = seal_load(res.q[k, cols], res.v[k, cols], 700.0, 900.0, SMALL_SEAL)
        np.testing.assert_allclose(res.seal_load[k], expect, rtol=1e-12, atol=0)
    back = SimulationResult.load(res.save(tmp_path / "seal.npz"))
    assert back.seal_load is not None
    np.testing.assert_array_equal(back.seal_load, res.seal_load)
    assert SEAL_LOAD_COLUMNS[0] == "FxL" and len(SEAL_LOAD_COLUMNS) == 8


def test_engine_choice() -> None:
    sysm = rotor(damping=300.0)
    seal = SealForce(SMALL_SEAL, sysm.seal_dofs())
    ramp = SpeedRamp(lp0=100.0, lp1=200.0, hp0=100.0, hp1=300.0, t0=0.0, t1=0.01)
    args = {"t_end": 1e-3, "dt": 1e-4}
    with pytest.raises(ParameterError, match="engine must be one of"):
        simulate(sysm, ConstantSpeed(100.0, 100.0), engine="fortran", **args)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="engine='numba' needs a constant speed"):
        simulate(sysm, ramp, engine="numba", **args)  # type: ignore[arg-type]
    spring = LinearSpring(sysm.seal_dofs(), np.eye(8))
    with pytest.raises(ParameterError, match="other than one SealForce"):
        simulate(sysm, ConstantSpeed(100.0, 100.0), forces=[spring], engine="numba", **args)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="other than one SealForce"):
        simulate(sysm, ConstantSpeed(100.0, 100.0), forces=[seal, seal], engine="numba",
                 **args)  # type: ignore[arg-type]
    # auto falls back to the Python loop (ramp; two forces) and still records the seal load
    res = simulate(sysm, ramp, forces=[seal, spring], **args)  # type: ignore[arg-type]
    assert res.status == "ok" and res.seal_load is not None

