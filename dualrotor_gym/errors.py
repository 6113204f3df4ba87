"""Exception classes of dualrotor-gym.

Every exception subclasses a builtin, so ``except ValueError`` keeps working for callers
that do not know this package.
"""

from __future__ import annotations


class SpecError(ValueError):
    """A rotor description or parameter set is invalid.

    The message names the offending field (as a dotted path such as
    ``rotors[0].elements[3].od``) and the allowed range.
    """


class ParameterError(ValueError):
    """A numeric argument of a public function is outside its allowed range."""


def check_finite(name: str, value: float) -> float:
    """Return ``float(value)`` or raise :class:`ParameterError` if it is NaN or infinite."""
    v = float(value)
    if v != v or v in (float("inf"), float("-inf")):
        raise ParameterError(f"{name} must be finite, got {value!r}")
    return v


def check_positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    """Return ``float(value)`` or raise :class:`ParameterError` unless it is > 0 (or >= 0)."""
    v = check_finite(name, value)
    if v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"{name} must be {bound}, got {value!r}")
    return v
