"""The env kernel's fast small-matrix helpers give bit for bit the results of the plain ones.

``env_substeps`` uses column-ordered products (``_add_cols``, ``_seal_rows``) and one LU
factorisation for both Newton iterations of a substep (``lu_small``/``lu_solve_small``)
instead of ``_gemv`` and ``_integrate_kernels._solve_small``; each is written to perform
the same floating-point operations in the same order, so the comparisons are exact.
"""

from __future__ import annotations

import numpy as np
import pytest

from dualrotor_gym.model import _env_kernels as ek
from dualrotor_gym.model._integrate_kernels import _solve_small


@pytest.mark.parametrize("seed", range(5))
def test_lu_solve_is_solve_small_bit_for_bit(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for trial in range(200):
        A = rng.normal(size=(8, 8)) * 10.0 ** rng.uniform(-6, 6, size=(8, 1))
        if trial % 7 == 0:
            A[3, :] = 0.0  # rows / columns with zero multipliers
            A[3, 3] = 1.0
        b1, b2 = rng.normal(size=8), rng.normal(size=8)
        LU, piv = A.copy(), np.empty(8, dtype=np.int64)
        ek.lu_small(LU, piv)
        for b in (b1, b2):  # one factorisation, two right-hand sides
            ref, A_work = b.copy(), A.copy()
            _solve_small(A_work, ref)
            got = b.copy()
            ek.lu_solve_small(LU, piv, got)
            np.testing.assert_array_equal(got, ref)


def test_column_products_equal_gemv_bit_for_bit() -> None:
    rng = np.random.default_rng(1)
    n = 78
    Ts = rng.normal(size=(8, n))
    x1, x2 = rng.normal(size=n), rng.normal(size=n)
    ref1, ref2, got1, got2 = (np.empty(8) for _ in range(4))
    ek._gemv(Ts, x1, ref1, False)
    ek._gemv(Ts, x2, ref2, False)
    ek._seal_rows(np.ascontiguousarray(Ts.T), x1, x2, got1, got2)
    np.testing.assert_array_equal(got1, ref1)
    np.testing.assert_array_equal(got2, ref2)
    for k in (0, 2, 8):
        Z, g, base = rng.normal(size=(n, k)), rng.normal(size=k), rng.normal(size=n)
        ref, got = base.copy(), base.copy()
        ek._gemv(Z, g, ref, True)
        ek._add_cols(np.ascontiguousarray(Z.T), g, got)
        np.testing.assert_array_equal(got, ref)
