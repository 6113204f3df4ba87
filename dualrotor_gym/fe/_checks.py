"""Value checks of the rotor-file reader: each raises :class:`~dualrotor_gym.errors.SpecError`
naming the field as a path (``rotors[0].elements[3].od``) and the allowed range."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from dualrotor_gym.errors import SpecError


def _number(where: str, value: Any, *, lo: float | None = None, lo_open: bool = False,
            hi: float | None = None, hi_open: bool = False) -> float:
    """Coerce ``value`` to a finite float inside [lo, hi] (open ends if asked)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SpecError(f"{where} must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise SpecError(f"{where} must be finite, got {value!r}")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise SpecError(f"{where} must be {'>' if lo_open else '>='} {lo:g}, got {v:g}")
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise SpecError(f"{where} must be {'<' if hi_open else '<='} {hi:g}, got {v:g}")
    return v


def _integer(where: str, value: Any, *, lo: int = 0) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise SpecError(f"{where} must be an integer, got {value!r}")
    if value < lo:
        raise SpecError(f"{where} must be >= {lo}, got {value}")
    return int(value)


def _string(where: str, value: Any) -> str:
    if not isinstance(value, str) or not value:
        raise SpecError(f"{where} must be a non-empty string, got {value!r}")
    return value


def _table(where: str, value: Any, allowed: set[str], required: set[str]) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise SpecError(f"{where} must be a table, got {type(value).__name__}")
    unknown = sorted(set(value) - allowed)
    if unknown:
        raise SpecError(
            f"{where}: unknown key {unknown[0]!r} (allowed: {', '.join(sorted(allowed))})"
        )
    missing = sorted(required - set(value))
    if missing:
        raise SpecError(f"{where}: missing required key {missing[0]!r}")
    return value
