"""LAPACK's LU factorisation and solve (``dgetrf``, ``dgetrs``) callable from numba kernels.

Private. SciPy's ``scipy.linalg.cython_lapack`` functions, bound by name through
``llvmlite.binding.add_symbol`` at import (an external function by name keeps the kernels
cacheable, which a ctypes pointer would not). LAPACK is column-major: a C-order ``(n, n)``
array handed over as it is is the transpose of the matrix it holds, so :func:`lu_factor_t`
factorises ``A^T`` in place and :func:`lu_solve_t` with ``trans=True`` then solves
``A x = b`` (``trans=False``: ``A^T x = b``, the solve with a Fortran-order factor such
as ``scipy.linalg.lu_factor``'s, whose memory is the C-order transpose).

Used by :mod:`.speed_restart` (``M``'s LU from SciPy) and :mod:`.speed` (the varying-speed
effective matrix, once per control step with ``speed_matrices="step"``).
"""

from __future__ import annotations

from typing import Any

import llvmlite.binding as ll
import numpy as np
from numba import njit, types
from numba.core.extending import get_cython_function_address

__all__ = ["lu_factor_t", "lu_solve_t"]

_p = types.voidptr
ll.add_symbol("dualrotor_gym_scipy_dgetrs",
              get_cython_function_address("scipy.linalg.cython_lapack", "dgetrs"))
ll.add_symbol("dualrotor_gym_scipy_dgetrf",
              get_cython_function_address("scipy.linalg.cython_lapack", "dgetrf"))
# dgetrs(trans, n, nrhs, a, lda, ipiv, b, ldb, info), dgetrf(m, n, a, lda, ipiv, info):
# Fortran, every argument by pointer
_dgetrs: Any = types.ExternalFunction("dualrotor_gym_scipy_dgetrs",
                                      types.void(_p, _p, _p, _p, _p, _p, _p, _p, _p))
_dgetrf: Any = types.ExternalFunction("dualrotor_gym_scipy_dgetrf",
                                      types.void(_p, _p, _p, _p, _p, _p))
_TRANS_N = 78  # ord("N")
_TRANS_T = 84  # ord("T")


@njit(cache=True)
def lu_factor_t(a, piv1):
    """LU factors of the matrix whose transpose ``a`` (n, n) holds (C order), in place
    (``dgetrf`` on ``a``'s memory); its pivots (1-based, int32) into ``piv1`` (n,).
    Returns LAPACK's ``info`` (0: done; > 0: exactly singular)."""
    ints = np.empty(3, dtype=np.int32)  # n, lda, info
    n = a.shape[0]
    ints[0], ints[1], ints[2] = n, n, 0
    _dgetrf(ints[0:1].ctypes, ints[0:1].ctypes, a.ctypes, ints[1:2].ctypes, piv1.ctypes,
            ints[2:3].ctypes)
    return ints[2]


@njit(cache=True)
def lu_solve_t(lu, piv1, b, nrhs, trans):
    """``dgetrs`` with the factors ``lu, piv1`` of :func:`lu_factor_t` (or the memory of a
    Fortran-order factor and its pivots + 1): ``nrhs`` right-hand sides in ``b`` (C-order
    ``(nrhs, n)`` or ``(n,)``: each row one of them), overwritten with the solutions;
    ``trans`` True solves ``A x = b`` for the ``A`` whose transpose ``lu_factor_t`` was
    given, False ``A^T x = b``. Returns LAPACK's ``info``."""
    ints = np.empty(5, dtype=np.int32)  # n, nrhs, lda, ldb, info
    n = lu.shape[0]
    ints[0], ints[1], ints[2], ints[3], ints[4] = n, nrhs, n, n, 0
    code = np.full(1, _TRANS_T if trans else _TRANS_N, dtype=np.uint8)
    _dgetrs(code.ctypes, ints[0:1].ctypes, ints[1:2].ctypes, lu.ctypes, ints[2:3].ctypes,
            piv1.ctypes, b.ctypes, ints[3:4].ctypes, ints[4:5].ctypes)
    return ints[4]
