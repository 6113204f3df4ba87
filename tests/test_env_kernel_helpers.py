"""The env kernel's fast small-matrix helpers give bit for bit the results of the plain ones.

``env_substeps`` uses column-ordered products (``_add_cols``, ``_seal_rows``) instead of
``_gemv``, and one LU factorisation for all Newton iterations on a Jacobian
(``lu_small``/``lu_solve_small``, which the integrator uses too) instead of eliminating on
``[A | b]`` per right-hand side (:func:`_eliminate`, plain Python); each is written to
perform the same floating-point operations in the same order, so the comparisons are exact.
"""

from __future__ import annotations

import numpy as np
import pytest

from dualrotor_gym.envs._kernels import newton as enk
from dualrotor_gym.envs._kernels import step as ek
from dualrotor_gym.kernels.newmark import lu_small, lu_solve_small


def _eliminate(A: np.ndarray, b: np.ndarray) -> None:
    """Solve ``A x = b`` in place (b becomes x): Gaussian elimination with partial pivoting
    on ``[A | b]``, row swaps and updates of ``b`` at each step (the integrator's former
    ``_solve_small``), in plain Python floats."""
    n = A.shape[0]
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > big:
                big = abs(A[i, k])
                p = i
        if p != k:
            A[[k, p]] = A[[p, k]]
            b[[k, p]] = b[[p, k]]
        for i in range(k + 1, n):
            m = A[i, k] / A[k, k]
            if m != 0.0:
                for j in range(k + 1, n):
                    A[i, j] -= m * A[k, j]
                b[i] -= m * b[k]
    for k in range(n - 1, -1, -1):
        s = b[k]
        for j in range(k + 1, n):
            s -= A[k, j] * b[j]
        b[k] = s / A[k, k]


@pytest.mark.parametrize("seed", range(5))
def test_lu_solve_is_plain_elimination_bit_for_bit(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for trial in range(60):
        A = rng.normal(size=(8, 8)) * 10.0 ** rng.uniform(-6, 6, size=(8, 1))
        if trial % 7 == 0:
            A[3, :] = 0.0  # rows / columns with zero multipliers
            A[3, 3] = 1.0
        b1, b2 = rng.normal(size=8), rng.normal(size=8)
        LU, piv = A.copy(), np.empty(8, dtype=np.int64)
        lu_small(LU, piv)
        for b in (b1, b2):  # one factorisation, two right-hand sides
            ref, A_work = b.copy(), A.copy()
            _eliminate(A_work, ref)
            got = b.copy()
            lu_solve_small(LU, piv, got)
            np.testing.assert_array_equal(got, ref)


def test_column_products_equal_gemv_bit_for_bit() -> None:
    rng = np.random.default_rng(1)
    n = 78
    Ts = rng.normal(size=(8, n))
    x1, x2 = rng.normal(size=n), rng.normal(size=n)
    ref1, ref2, got1, got2 = (np.empty(8) for _ in range(4))
    enk._gemv(Ts, x1, ref1, False)
    enk._gemv(Ts, x2, ref2, False)
    ek._seal_rows(np.ascontiguousarray(Ts.T), x1, x2, got1, got2)
    np.testing.assert_array_equal(got1, ref1)
    np.testing.assert_array_equal(got2, ref2)
    for k in (0, 2, 8):
        Z, g, base = rng.normal(size=(n, k)), rng.normal(size=k), rng.normal(size=n)
        ref, got = base.copy(), base.copy()
        enk._gemv(Z, g, ref, True)
        enk._add_cols(np.ascontiguousarray(Z.T), g, got)
        np.testing.assert_array_equal(got, ref)


def _plain_sums(A: np.ndarray, x: np.ndarray, base: np.ndarray) -> np.ndarray:
    """``base + A @ x`` with every row summed along ``j`` in order, in Python floats."""
    out = base.copy()
    for i in range(A.shape[0]):
        acc = float(base[i])
        for j in range(A.shape[1]):
            acc += float(A[i, j]) * float(x[j])
        out[i] = acc
    return out


@pytest.mark.parametrize("m", [1, 4, 6, 8, 11])
def test_gemv_row_blocks_are_plain_sums_bit_for_bit(m: int) -> None:
    rng = np.random.default_rng(m)
    A, x, base = rng.normal(size=(m, 78)), rng.normal(size=78), rng.normal(size=m)
    got = base.copy()
    enk._gemv(A, x, got, True)
    np.testing.assert_array_equal(got, _plain_sums(A, x, base))
    enk._gemv(A, x, got, False)
    np.testing.assert_array_equal(got, _plain_sums(A, x, np.zeros(m)))


def test_sub_rows8_is_plain_sums_bit_for_bit() -> None:
    rng = np.random.default_rng(8)
    A, x, base = rng.normal(size=(8, 8)), rng.normal(size=8) * 1e3, rng.normal(size=8)
    got = base.copy()
    enk._sub_rows8(A, x, got)
    ref = base.copy()
    for i in range(8):  # the row loops seal_newton had
        acc = ref[i]
        for j in range(8):
            acc -= A[i, j] * x[j]
        ref[i] = acc
    np.testing.assert_array_equal(got, ref)


def test_newton_matrix_is_plain_sums_bit_for_bit() -> None:
    rng = np.random.default_rng(7)
    TsZ, J = rng.normal(size=(8, 8)), rng.normal(size=(8, 8)) * 1e6
    got = np.empty((8, 8))
    enk._newton_matrix(TsZ, J, got)
    ref = np.eye(8)
    for i in range(8):
        for j in range(8):
            acc = ref[i, j]
            for u in range(8):
                acc += TsZ[i, u] * J[u, j]
            ref[i, j] = acc
    np.testing.assert_array_equal(got, ref)


def test_batched_linear_operator_matches_the_single_env_products() -> None:
    """``envs._kernels.vector.linear_operator``'s one matrix product gives the single-env
    kernel's ``q_lin`` (``linear_part``) and seal rows (``_seal_rows``) to round-off: the
    same sums in another order, ~1e-15 of the largest term (1e-13 leaves room)."""
    from dualrotor_gym.envs._kernels.vector import linear_operator

    rng = np.random.default_rng(11)
    n, n_unb, n_act = 78, 2, 4
    JiM, JiD = rng.normal(size=(n, n)), rng.normal(size=(n, n))
    ZuxT, ZuyT, ZaT = (rng.normal(size=(k, n)) for k in (n_unb, n_unb, n_act))
    Ts = rng.normal(size=(8, n))
    CT = linear_operator(JiM, JiD, ZuxT, ZuyT, ZaT, Ts)
    assert CT.shape == (2 * n + 2 * n_unb + n_act, n + 16) and CT.flags.c_contiguous
    for _ in range(5):
        alpha, beta = rng.normal(size=n), rng.normal(size=n)
        fx, fy, fa = rng.normal(size=n_unb), rng.normal(size=n_unb), rng.normal(size=n_act)
        q_lin, tmp, ys, sb = np.empty(n), np.empty(n), np.empty(8), np.empty(8)
        ek.linear_part(JiM, JiD, ZuxT, ZuyT, ZaT, alpha, beta, fx, fy, fa, q_lin, tmp)
        ek._seal_rows(np.ascontiguousarray(Ts.T), q_lin, beta, ys, sb)
        out = np.concatenate([alpha, beta, fx, fy, fa]) @ CT
        scale = np.abs(JiM).max() * np.abs(alpha).max() * n
        np.testing.assert_allclose(out[:n], q_lin, rtol=0, atol=1e-13 * scale)
        np.testing.assert_allclose(out[n:n + 8], ys, rtol=0, atol=1e-13 * scale * n)
        np.testing.assert_allclose(out[n + 8:], sb, rtol=0, atol=1e-13 * scale)


def test_batched_kernel_refuses_an_operator_of_other_sizes() -> None:
    """The batched kernel writes its inputs into the operator's rows unchecked: an operator
    built for other unbalance or actuator counts is refused before any write."""
    from dualrotor_gym.envs.vector_env import DualRotorSealVectorEnv

    vec = DualRotorSealVectorEnv(2, k_s=1e7)
    vec.reset(seed=0)
    vec.step(np.zeros((2, 4)))
    assert vec._CT is not None
    good = vec._CT
    vec._CT = (good[0], good[1][:-2])  # as if built with one unbalance fewer
    with pytest.raises(ValueError, match="does not match"):
        vec.step(np.zeros((2, 4)))
    vec._CT = good
    vec.step(np.zeros((2, 4)))


@pytest.mark.parametrize("bounds", [[0, 2, 4], [0, 3], [1, 5], [0, 3, 3, 5], [0]])
def test_batched_kernel_refuses_bad_block_bounds(bounds) -> None:
    """Block bounds that miss a rotor, count one twice or run past the batch are refused
    before any step (the kernel indexes the state arrays by them)."""
    from dualrotor_gym.envs.vector_env import DualRotorSealVectorEnv

    vec = DualRotorSealVectorEnv(5, k_s=1e7, parallel=False)
    vec.reset(seed=0)
    vec.step(np.zeros((5, 4)))
    q = vec._state["q"].copy()
    vec._bounds = np.array(bounds, dtype=np.int64)
    with pytest.raises(ValueError, match="block bounds"):
        vec.step(np.zeros((5, 4)))
    np.testing.assert_array_equal(vec._state["q"], q)


def _env_step_unpacked(p) -> int:
    """``env_step`` itself on the plant's state arrays (what ``env_step_packed`` slices off
    the buffer), called with every array as its own argument."""
    return int(ek.env_step(
        *p.kernel_matrices(), p.dt, p.w[0], p.w[1], p.q, p.v, p.a, p.theta, p.g, p.jac,
        p.jpiv, p.jrate, p.n_sub, p.unb_mag, p.unb_phase, p.unb_rotor, p.f_act, p.u_cmd,
        p.lag, *p.seal_args, p.newton_tol, p.max_newton, p.sens_rows, p.divergence_limit,
        p.y, p.yd, p.ys, p.z, p.mu_track, p.resid, p.stats, p.info))


def _plant_after(steps: int, packed: bool) -> tuple[np.ndarray, ...]:
    """A seal env's plant after ``steps`` control steps with fixed random forces, through
    its own (packed) kernel call or ``env_step`` with the arrays; its state afterwards."""
    from dualrotor_gym.envs.seal_env import DualRotorSealEnv

    env = DualRotorSealEnv(k_s=4e7)
    env.reset(seed=3)
    p = env.plant
    rng = np.random.default_rng(8)
    for _ in range(steps):
        p.u_cmd[:] = rng.uniform(-200.0, 200.0, p.u_cmd.size)
        assert (p.advance() if packed else _env_step_unpacked(p)) == ek.OK
    if packed:
        assert p._kargs[0] is ek.env_step_packed
    return tuple(getattr(p, k).copy() for k in (*ek.PACKED, "jpiv"))


def test_packed_state_kernel_equals_env_step_bit_for_bit() -> None:
    """env_step_packed slices its buffer into env_step's arrays: the same arithmetic on the
    same values, so every state array agrees to the bit with the unpacked call."""
    for a, b in zip(_plant_after(30, True), _plant_after(30, False), strict=True):
        np.testing.assert_array_equal(a, b)


def test_plant_state_views_are_not_rebound_and_survive_copies() -> None:
    """The plant steps its state buffer, so rebinding a state attribute (which the kernel
    would no longer see) is refused; a deep-copied plant gets its views back and steps
    exactly as the original."""
    import copy

    from dualrotor_gym.envs.seal_env import DualRotorSealEnv

    env = DualRotorSealEnv(k_s=4e7)
    env.reset(seed=3)
    p = env.plant
    with pytest.raises(AttributeError, match="q"):
        p.q = p.q.copy()
    p.q[:] = p.q  # writing into the view is the way
    clone = copy.deepcopy(p)
    assert clone.q.base is clone._packed and clone._packed is not p._packed
    for plant in (p, clone):
        plant.u_cmd[:] = 50.0
        assert plant.advance() == ek.OK
    np.testing.assert_array_equal(clone._packed, p._packed)


def test_packed_state_buffer_of_the_wrong_size_is_refused() -> None:
    from dualrotor_gym.envs.plant import packed_views

    with pytest.raises(ValueError, match="state buffer"):
        packed_views(np.zeros(ek.packed_size(10, 4, 4) + 1), 10, 4, 4)
