"""The compile flags of the kernels that allocate nothing (private).

:func:`njit_noalloc` compiles like ``njit(cache=True)`` without numba's reference-counted
runtime (NRT): the function may read and write the arrays it is given and take views of
them, but not allocate (``np.empty``, ...; numba refuses to compile that) nor return an
array. Inside it, and at its calls of other such functions, the arrays and their views are
passed without the atomic reference-count updates NRT makes for every array argument and
view: in the environments' per-rotor, per-substep seal chain those updates took ~18 % of a
batched step (``perf``, docs/throughput.md). The arithmetic is the same code's: results are
bit for bit those of ``njit(cache=True)``. A function compiled so may call one compiled with
NRT (its own allocations are its own to free).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

from numba import njit

__all__ = ["njit_noalloc"]

F = TypeVar("F", bound=Callable[..., Any])


def njit_noalloc(fn: F) -> F:
    """``njit(cache=True)`` without NRT (see the module notes); for non-allocating kernels."""
    options: dict[str, Any] = {"cache": True, "_nrt": False}  # _nrt: not in numba's stubs
    return cast(F, njit(**options)(fn))
