"""Every numba kernel against its plain twin; ``TWINS`` says where each kernel's comparison is.

The small kernels are compared here with the NumPy twins of ``tests/naive.py``; the others
name the test that compares them with their twin (seal: ``tests/seal_reference.py``;
Newmark engine: the Python loop; env steps: ``simulate``; the batched env: the single env).
``test_every_kernel_has_a_twin`` fails when a new ``@njit`` function has no entry.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import naive
import numpy as np
import pytest
from seal_reference import face_state

from dualrotor_gym.dynamics.excitation import Unbalance, unbalance_force
from dualrotor_gym.dynamics.seal_linear import _offset_matrix as offset_matrix_numpy
from dualrotor_gym.envs._kernels import control as ekc
from dualrotor_gym.envs._kernels import newton as enk
from dualrotor_gym.envs._kernels import step as ek
from dualrotor_gym.kernels import newmark as nk
from dualrotor_gym.kernels import seal as sk

ROOT = Path(__file__).resolve().parents[1]
HERE = "tests/test_kernel_twins.py"
ENV_EQ_SIMULATE = "tests/test_env_seal.py::test_zero_action_equals_simulate"
VEC_EQ_SINGLE = "tests/test_env_vector.py::test_vector_equals_sync_vector_env"
ENV_PARTIAL = "tests/test_env_seal.py::test_partial_contact_equals_simulate"
SEAL_TWIN = "tests/test_seal.py::test_kernel_matches_twin_with_contact_loss"
ADAPTIVE_TWIN = "tests/test_seal_adaptive.py::test_adaptive_within_1e8_over_2000_reachable_states"

# kernel (module path under dualrotor_gym: function) -> the test comparing it with its twin
TWINS = {
    "kernels/newmark.py:_phys": f"{HERE}::test_phys_and_add_phys_transpose",
    "kernels/newmark.py:_add_phys_transpose": f"{HERE}::test_phys_and_add_phys_transpose",
    "kernels/newmark.py:lu_small":
        "tests/test_env_kernel_helpers.py::test_lu_solve_is_plain_elimination_bit_for_bit",
    "kernels/newmark.py:lu_solve_small":
        "tests/test_env_kernel_helpers.py::test_lu_solve_is_plain_elimination_bit_for_bit",
    "kernels/newmark.py:_all_finite": f"{HERE}::test_all_finite",
    "kernels/newmark.py:newmark_constant_speed":
        "tests/test_integrate.py::test_engines_agree_stable_seal",
    "kernels/seal.py:contact_rule": f"{HERE}::test_contact_rule_integrates_the_contact_arc",
    "kernels/seal.py:_face": SEAL_TWIN,
    "kernels/seal.py:_add_col": f"{HERE}::test_add_col",
    "kernels/seal.py:_offset_matrix": f"{HERE}::test_offset_matrix",
    "kernels/seal.py:_seal_eval": SEAL_TWIN,
    "kernels/seal.py:_seal_eval_faces": "tests/test_seal.py::test_kernel_matches_twin_full_contact",
    "kernels/seal.py:seal_load_kernel": SEAL_TWIN,
    "kernels/seal.py:seal_jacobian_kernel":
        "tests/test_seal.py::test_analytic_jacobian_matches_finite_differences",
    "kernels/seal.py:_face_any": ADAPTIVE_TWIN,
    "kernels/seal.py:_face_adaptive": ADAPTIVE_TWIN,
    "kernels/seal.py:needs_scratch": SEAL_TWIN,
    "kernels/seal.py:_scratch": SEAL_TWIN,
    "kernels/seal_adaptive.py:adaptive_rule":
        "tests/test_seal_adaptive.py::test_adaptive_rule_covers_the_contact_arc",
    "kernels/seal_adaptive.py:adaptive_rule_into":
        "tests/test_seal_adaptive.py::test_adaptive_rule_covers_the_contact_arc",
    "kernels/seal_adaptive.py:_gk15_error": ADAPTIVE_TWIN,
    "kernels/seal_adaptive.py:_sample": ADAPTIVE_TWIN,
    "envs/_kernels/newton.py:_gemv":
        "tests/test_env_kernel_helpers.py::test_gemv_row_blocks_are_plain_sums_bit_for_bit",
    "envs/_kernels/newton.py:_add_cols":
        "tests/test_env_kernel_helpers.py::test_column_products_equal_gemv_bit_for_bit",
    "envs/_kernels/newton.py:seal_workspace": f"{HERE}::test_workspaces",
    "envs/_kernels/newton.py:jacobian_cache": f"{HERE}::test_workspaces",
    "envs/_kernels/newton.py:seal_newton": ENV_PARTIAL,
    "envs/_kernels/newton.py:_sub_rows8":
        "tests/test_env_kernel_helpers.py::test_sub_rows8_is_plain_sums_bit_for_bit",
    "envs/_kernels/newton.py:_newton_matrix":
        "tests/test_env_kernel_helpers.py::test_newton_matrix_is_plain_sums_bit_for_bit",
    "envs/_kernels/newton.py:contact_state": f"{HERE}::test_contact_state",
    "envs/_kernels/speed_restart.py:restart_acceleration": f"{HERE}::test_restart_acceleration",
    "envs/_kernels/lapack.py:lu_factor_t": f"{HERE}::test_lapack_lu_equals_scipys",
    "envs/_kernels/lapack.py:lu_solve_t": f"{HERE}::test_lapack_lu_equals_scipys",
    "envs/_kernels/speed_grid.py:grid_growth": f"{HERE}::test_grid_growth",
    "envs/_kernels/speed_grid.py:grid_growth_batch": f"{HERE}::test_grid_growth",
    "envs/_kernels/speed.py:speed_env_step":
        "tests/test_env_speed.py::test_fixed_rate_equals_simulate_speed_ramp",
    "envs/_kernels/speed.py:_speed_matrices":
        "tests/test_env_speed.py::test_fixed_rate_equals_simulate_speed_ramp",
    "envs/_kernels/speed.py:_seal_columns":
        "tests/test_env_speed.py::test_fixed_rate_equals_simulate_speed_ramp",
    "envs/_kernels/step.py:_seal_rows":
        "tests/test_env_kernel_helpers.py::test_column_products_equal_gemv_bit_for_bit",
    "envs/_kernels/step.py:env_substeps": ENV_EQ_SIMULATE,
    "envs/_kernels/step.py:step_outputs": f"{HERE}::test_step_outputs",
    "envs/_kernels/step.py:substep_forces": f"{HERE}::test_substep_forces",
    "envs/_kernels/control.py:apply_action": f"{HERE}::test_apply_action",
    "envs/_kernels/control.py:observe_sensors": f"{HERE}::test_observe_sensors",
    "envs/_kernels/step.py:linear_part": ENV_EQ_SIMULATE,
    "envs/_kernels/step.py:newmark_predictor": f"{HERE}::test_newmark_predictor",
    "envs/_kernels/step.py:seal_substep": ENV_PARTIAL,
    "envs/_kernels/step.py:track_orders": f"{HERE}::test_track_orders_and_step_stats",
    "envs/_kernels/step.py:env_step": ENV_EQ_SIMULATE,
    "envs/_kernels/step.py:env_step_packed":
        "tests/test_env_kernel_helpers.py::test_packed_state_kernel_equals_env_step_bit_for_bit",
    "envs/_kernels/step.py:packed_size":
        "tests/test_env_kernel_helpers.py::test_packed_state_buffer_of_the_wrong_size_is_refused",
    "envs/_kernels/step.py:step_stats": f"{HERE}::test_track_orders_and_step_stats",
    "envs/_kernels/vector.py:_check_operator":
        "tests/test_env_kernel_helpers.py::test_batched_kernel_refuses_an_operator_of_other_sizes",
    "envs/_kernels/vector.py:_block": VEC_EQ_SINGLE,
    "envs/_kernels/vector.py:_block_inputs": VEC_EQ_SINGLE,
    "envs/_kernels/vector.py:_block_seal": VEC_EQ_SINGLE,
    "envs/_kernels/vector.py:_block_close": VEC_EQ_SINGLE,
    "envs/_kernels/vector.py:_check_bounds":
        "tests/test_env_kernel_helpers.py::test_batched_kernel_refuses_bad_block_bounds",
    "envs/_kernels/vector.py:env_step_batch": VEC_EQ_SINGLE,
    "envs/_kernels/vector.py:env_step_batch_parallel":
        "tests/test_env_vector.py::test_parallel_and_serial_kernels_agree",
    # the speed batch runs the single-env speed kernel per rotor: its twin is that env
    "envs/_kernels/speed_vector.py:_one":
        "tests/test_env_speed_v1.py::test_vector_env_equals_sync_vector_env",
    "envs/_kernels/speed_vector.py:speed_step_batch":
        "tests/test_env_speed_v1.py::test_vector_env_equals_sync_vector_env",
    "envs/_kernels/speed_vector.py:speed_step_batch_parallel":
        "tests/test_env_speed_v1.py::test_vector_env_parallel_equals_serial",
}


def _njit_functions() -> set[str]:
    out = set()
    for path in (ROOT / "dualrotor_gym").rglob("*.py"):
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.FunctionDef) and any(
                    "njit" in ast.unparse(d) for d in node.decorator_list):
                out.add(f"{path.relative_to(ROOT / 'dualrotor_gym').as_posix()}:{node.name}")
    return out


def test_every_kernel_has_a_twin() -> None:
    kernels = _njit_functions()
    assert kernels - TWINS.keys() == set(), "kernels without a twin test in TWINS"
    assert TWINS.keys() - kernels == set(), "TWINS names kernels that no longer exist"
    for target in set(TWINS.values()):
        file, name = target.split("::")
        assert f"def {name}(" in (ROOT / file).read_text(), target


@pytest.mark.parametrize("use_rows", [False, True])
def test_phys_and_add_phys_transpose(use_rows: bool) -> None:
    rng = np.random.default_rng(1)
    n = 12
    x, f, r = rng.normal(size=n), rng.normal(size=4), rng.normal(size=n)
    idx = np.array([3, 0, 7, 3], dtype=np.int64)  # a repeated DOF adds up
    rows = rng.normal(size=(4, n))
    out = np.empty(4)
    nk._phys(x, rows, idx, use_rows, out)
    r_k = r.copy()
    nk._add_phys_transpose(f, rows, idx, use_rows, r_k, np.empty(n))
    # rows @ x: BLAS may sum in another order than the kernel's loops (a few ulp); indexing
    # and the index path's additions are exact
    np.testing.assert_allclose(out, naive.phys(x, rows, idx, use_rows), rtol=1e-14, atol=0)
    np.testing.assert_allclose(r_k, naive.add_phys_transpose(f, rows, idx, use_rows, r),
                               rtol=1e-14, atol=1e-15)


def test_all_finite() -> None:
    for x in (np.zeros(3), np.array([1.0, np.nan]), np.array([np.inf]), np.zeros(0)):
        assert nk._all_finite(x) == bool(np.all(np.isfinite(x)))


@pytest.mark.parametrize("m, R", [(1.0, 0.0), (1.0, 0.5), (0.3, 1.0), (-0.3, 1.0),
                                  (-0.95, 1.0), (-1.0, 1.0), (-2.0, 1.0), (0.999, 1.0)])
def test_contact_rule_integrates_the_contact_arc(m: float, R: float) -> None:
    """The rule's nodes and weights integrate ``max(0, m + R cos(a - phi)) h(a)`` as brute
    force over the circle does (h smooth and periodic)."""
    phi, n_gauss, n_uniform = 0.7, 16, 64
    gl_x, gl_w = np.polynomial.legendre.leggauss(n_gauss)
    n_gl, base, scale, wscale, n_uni = sk.contact_rule(m, R, phi, n_gauss, n_uniform)

    def h(a: np.ndarray) -> np.ndarray:
        return 1.0 + 0.3 * np.cos(a) + 0.2 * np.sin(2.0 * a)

    a_gl = base + scale * gl_x[:n_gl]
    a_un = phi + np.arange(n_uni) * (2.0 * np.pi / n_uniform)
    p = m + R * np.cos(np.concatenate([a_gl, a_un]) - phi)
    w = np.concatenate([wscale * gl_w[:n_gl], np.full(n_uni, 2.0 * np.pi / n_uniform)])
    rule = float(np.sum(w * p * h(np.concatenate([a_gl, a_un]))))
    # the midpoint rule on a kinked integrand errs by O(n^-2) ~ 1e-10 relative; the rule
    # itself is exact to round-off for this low-order h (Gauss on the arc, periodic on the
    # circle), so 1e-8 separates a wrong arc from quadrature noise
    ref = naive.contact_integral(m, R, phi, h)
    assert rule == pytest.approx(ref, rel=1e-8, abs=1e-12)


def test_add_col() -> None:
    rng = np.random.default_rng(2)
    d, vals = rng.normal(size=(8, 8)), rng.normal(size=7)
    ref = d.copy()
    ref[[0, 1, 2, 3, 6, 7], 5] += vals[0] * vals[1:]
    sk._add_col(d, 5, *vals)
    np.testing.assert_array_equal(d, ref)  # one product and one sum per entry: exact


@pytest.mark.parametrize("d", [0.0, 0.013, -0.2])
def test_offset_matrix(d: float) -> None:
    T = np.empty((8, 8))
    sk._offset_matrix(d, T)
    np.testing.assert_array_equal(T, offset_matrix_numpy(d))  # the same entries, no sums


def test_workspaces() -> None:
    w8, m8 = enk.seal_workspace(False)
    assert w8.shape == (7, 8) and m8.shape == (2, 8, 8)
    w8, m8 = enk.seal_workspace(True)  # the seal kernel's scratch after the two 8x8 blocks
    assert w8.shape == (7, 8) and m8[2:].size >= sk.SCRATCH_SIZE
    jac, jpiv, jrate = enk.jacobian_cache()
    np.testing.assert_array_equal(jac, np.zeros((2, 8, 8)))
    assert jpiv[8] == enk.JAC_NONE and np.all(np.delete(jpiv, 8) == 0) and jrate[0] == 1.0


@pytest.mark.parametrize("seed", range(4))
def test_contact_state(seed: int) -> None:
    """Closed form (the arc's depth ``m`` against its amplitude ``R``) against sampling
    the compression around the ring; states near an edge (``|m| ~ R``) are skipped, where
    a finite grid cannot see a sliver of contact."""
    rng = np.random.default_rng(seed)
    z0, r_s = 2.5e-4, 0.04
    signs, offsets = np.array([1.0, -1.0]), np.array([0.0, 0.01])
    checked = 0
    for _ in range(200):
        y = rng.normal(size=8) * np.array([1e-4, 1e-4, 1e-2, 1e-2] * 2) * rng.uniform(0, 2)
        for k in (1, 2):
            s, d = signs[:k], offsets[:k]
            margins = []
            for si, di in zip(s, d, strict=True):
                yf = face_state(y, di)
                c0 = -yf[2] * (yf[1] - yf[5]) + yf[3] * (yf[0] - yf[4])
                R = r_s * math.hypot(yf[2] - yf[6], yf[3] - yf[7])
                margins.append(abs(abs(z0 + si * c0) - R) / (R + z0))
            if min(margins) < 1e-3:
                continue
            checked += 1
            assert enk.contact_state(y, z0, r_s, s, d) == naive.contact_state(y, z0, r_s, s, d)
    assert checked > 100


def test_step_outputs() -> None:
    rng = np.random.default_rng(3)
    sens, v, w8 = rng.normal(size=(6, 20)), rng.normal(size=20), rng.normal(size=(7, 8))
    yd, seal = np.empty(6), np.empty(8)
    ek.step_outputs(sens, v, w8, yd, seal)
    np.testing.assert_allclose(yd, sens @ v, rtol=1e-13)  # loop vs BLAS summation order
    np.testing.assert_array_equal(seal, w8[0])


def test_substep_forces() -> None:
    """Spin angles, unbalance forces (the integrator's ``unbalance_force`` at constant
    speed) and the first-order actuator lag."""
    h, w = 5e-5, (1128.9, 1466.1)
    theta = np.array([0.3, 1.1])
    unbs = [Unbalance("LP", 1, 2e-3, phase=0.4), Unbalance("HP", 17, 1e-3, phase=-1.0)]
    mag = np.array([u.magnitude for u in unbs])
    phase = np.array([u.phase for u in unbs])
    rotor = np.array([0, 1], dtype=np.int64)
    f_act, u_cmd, lag = np.array([1.0, -2.0]), np.array([3.0, 0.5]), 0.2
    fx, fy, th, fa = np.empty(2), np.empty(2), theta.copy(), f_act.copy()
    ek.substep_forces(h, *w, th, mag, phase, rotor, fx, fy, fa, u_cmd, lag)
    np.testing.assert_array_equal(th, theta + h * np.array(w))
    for i, u in enumerate(unbs):
        ref = unbalance_force(u, th[rotor[i]], w[rotor[i]], 0.0)
        # m w^2 cos(theta + phase): the same formula, products possibly grouped otherwise
        np.testing.assert_allclose([fx[i], fy[i]], ref, rtol=1e-14)
    np.testing.assert_allclose(fa, f_act + lag * (u_cmd - f_act), rtol=1e-15)


def test_newmark_predictor() -> None:
    rng = np.random.default_rng(4)
    q, v, a = rng.normal(size=(3, 30)) * np.array([[1e-5], [1e-2], [10.0]])
    alpha, beta = np.empty(30), np.empty(30)
    ek.newmark_predictor(5e-5, q, v, a, alpha, beta)
    ref_alpha, ref_beta = naive.newmark_predictor(5e-5, q, v, a)
    # element-wise, the same operations in the same order (no sums): bit for bit
    np.testing.assert_array_equal(alpha, ref_alpha)
    np.testing.assert_array_equal(beta, ref_beta)


def test_track_orders_and_step_stats() -> None:
    rng = np.random.default_rng(5)
    y, theta = rng.normal(size=4) * 1e-5, np.array([0.4, 2.3])
    z = rng.normal(size=(2, 4, 2)) * 1e-5
    seal = rng.normal(size=8) * 1e-6
    signs, offsets = np.array([1.0]), np.array([0.0])
    z_k, res, stats = z.copy(), np.empty(4), np.empty(4)
    ek.step_stats(y, theta, z_k, 0.05, res, seal, 2.5e-4, 0.04, signs, offsets, stats)
    e, z_ref = naive.track_orders(y, theta, z, 0.05)
    # complex products vs the kernel's real cos/sin terms: same values up to a few ulp
    np.testing.assert_allclose(res, e, rtol=1e-12, atol=1e-22)
    np.testing.assert_allclose(z_k, z_ref, rtol=1e-12, atol=1e-22)
    np.testing.assert_allclose(stats, naive.step_stats(y, res, seal, 2.5e-4, 0.04, signs,
                                                       offsets), rtol=1e-14)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_apply_action(dtype) -> None:
    """Clipping and scaling element-wise, the same single IEEE operations as NumPy's
    ``clip`` and ``multiply`` (float32 widened exactly): bit for bit; a non-finite entry
    writes nothing."""
    rng = np.random.default_rng(6)
    for _ in range(20):
        act = (rng.uniform(-1.5, 1.5, 6) * rng.choice([1e-3, 1.0], 6)).astype(dtype)
        a, u = np.full(6, 9.0), np.full(6, 9.0)
        n = ekc.apply_action(act, 187.3, a, u)
        n_ref, a_ref, u_ref = naive.apply_action(act, 187.3)
        assert n == n_ref
        np.testing.assert_array_equal(a, a_ref)
        np.testing.assert_array_equal(u, u_ref)
    for bad in (np.nan, np.inf, -np.inf):
        a, u = np.full(3, 9.0), np.full(3, 9.0)
        assert ekc.apply_action(np.array([0.5, bad, 2.0], dtype), 1.0, a, u) == -1
        assert np.all(a == 9.0) and np.all(u == 9.0)


@pytest.mark.parametrize("velocity, noise, action", [(False, False, False), (True, True, True),
                                                     (True, False, False)])
def test_observe_sensors(velocity: bool, noise: bool, action: bool) -> None:
    """One multiply, one add and a clip per entry, then the float32 cast, as NumPy's
    element-wise operations: bit for bit."""
    rng = np.random.default_rng(7)
    empty = np.zeros(0)
    y, yd = rng.normal(size=4) * 2e-5, rng.normal(size=4) * 2e-2
    ny, nyd = rng.normal(size=4) * 0.3, rng.normal(size=4) * 0.3
    speeds, act = np.array([1.0, 0.97]), rng.uniform(-1, 1, 4)
    n_obs = 4 * (2 if velocity else 1) + 2 + (4 if action else 0)
    obs = np.full(n_obs, 7.0, np.float32)
    ekc.observe_sensors(y, yd if velocity else empty, ny if noise else empty,
                        nyd if noise else empty, 1e5, 88.6, 1.5, speeds,
                        act if action else empty, obs)
    ref = naive.observe_sensors(y, yd if velocity else None, ny if noise else None,
                                nyd if noise else None, 1e5, 88.6, 1.5, speeds,
                                act if action else None)
    assert np.any(np.abs(y * 1e5) > 1.5)  # the clip is exercised
    np.testing.assert_array_equal(obs, ref)


@pytest.mark.parametrize("quadrature", ["fixed", "adaptive"])
def test_restart_acceleration(quadrature: str) -> None:
    """The restart kernel against the NumPy formula along a run-up with random rates and
    damper forces (so every term is nonzero): the same dgemv / dgetrs calls on the same
    layouts and the same elementwise operations in the same order, so equal bit for bit
    (which is what keeps the released Speed-v1 rollouts: experiments/rollout_digests.py)."""
    import gymnasium as gym

    env = gym.make("DualRotorSealSpeed-v1", control_forces=True, seal_quadrature=quadrature)
    env.reset(seed=4)
    p = env.unwrapped.plant
    rng = np.random.default_rng(5)
    for _ in range(6):
        env.step(rng.uniform(-1.0, 1.0, env.action_space.shape).astype(np.float32))
        p.rate[:] = rng.uniform(-900.0, 900.0, 2)
        a_now = p.a.copy()
        expected = naive.restart_acceleration(p)
        p.restart_acceleration()
        assert not np.array_equal(p.a, a_now)  # a new acceleration was written
        np.testing.assert_array_equal(p.a, expected)
        p.a[:] = a_now  # the env goes on as before
    env.close()


def test_lapack_lu_equals_scipys() -> None:
    """The kernels' LAPACK calls against SciPy's (the same dgetrf / dgetrs on the same
    memory, so bit for bit): ``lu_factor_t`` of a C-order ``A^T`` is
    ``scipy.linalg.lu_factor(A)``, and ``lu_solve_t`` solves with it as
    ``scipy.linalg.lu_solve`` does (``trans=False``: ``A x = b`` with a Fortran-order
    factor), for one right-hand side and for several."""
    import scipy.linalg as sla

    from dualrotor_gym.envs._kernels.lapack import lu_factor_t, lu_solve_t

    rng = np.random.default_rng(3)
    n = 12
    A = rng.normal(size=(n, n)) + n * np.eye(n)
    lu_ref, piv_ref = sla.lu_factor(A)
    mem = np.ascontiguousarray(A.T)  # C-order memory of A in Fortran order
    piv1 = np.empty(n, dtype=np.int32)
    assert lu_factor_t(mem, piv1) == 0
    np.testing.assert_array_equal(mem, lu_ref.T)
    np.testing.assert_array_equal(piv1, piv_ref + 1)
    b = rng.normal(size=n)
    x = b.copy()
    assert lu_solve_t(mem, piv1, x, 1, False) == 0
    np.testing.assert_array_equal(x, sla.lu_solve((lu_ref, piv_ref), b))
    B = rng.normal(size=(n, 3))
    X = np.ascontiguousarray(B.T)  # each row one right-hand side
    assert lu_solve_t(mem, piv1, X, 3, False) == 0
    np.testing.assert_array_equal(X.T, sla.lu_solve((lu_ref, piv_ref), B))
    # trans=True on the factors of A^T's memory solves with the matrix it holds, A^T ...
    y = b.copy()
    lu_solve_t(mem, piv1, y, 1, True)
    np.testing.assert_allclose(A.T @ y, b, rtol=0, atol=1e-12 * np.abs(b).max())
    # ... i.e. the factors of C-order J solve J x = b (what the speed kernel does)
    J = rng.normal(size=(n, n)) + n * np.eye(n)
    Jm = J.copy()
    lu_factor_t(Jm, piv1)
    z = b.copy()
    lu_solve_t(Jm, piv1, z, 1, True)
    np.testing.assert_allclose(z, np.linalg.solve(J, b), rtol=1e-12)


def test_grid_growth() -> None:
    """The grid interpolation kernels against the plain-float twin, inside the grid and
    clamped outside it: the same float operations in the same order, bit for bit."""
    from dualrotor_gym.envs._kernels import speed_grid as sg

    rng = np.random.default_rng(2)
    lp, ratio = np.linspace(100.0, 1200.0, 8), np.array([0.95, 0.995, 1.05, 1.299, 1.6])
    growth = rng.normal(size=(3, lp.size, ratio.size))
    w = np.column_stack([rng.uniform(0.0, 1400.0, 3), np.zeros(3)])
    w[:, 1] = w[:, 0] * rng.uniform(0.8, 1.8, 3)  # ratios on both sides of the grid too
    out = np.empty(3)
    sg.grid_growth_batch(lp, ratio, growth, w, out)
    for i in range(3):
        expected = naive.grid_growth(lp, ratio, growth[i], w[i, 0], w[i, 1])
        assert sg.grid_growth(lp, ratio, growth[i], w[i, 0], w[i, 1]) == expected
        assert out[i] == expected
    for x, y in ((lp[3], lp[3] * ratio[2]), (50.0, 40.0), (2000.0, 4000.0)):  # nodes, edges
        assert sg.grid_growth(lp, ratio, growth[0], x, y) == naive.grid_growth(
            lp, ratio, growth[0], x, y)
