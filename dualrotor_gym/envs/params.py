"""Episode parameters of the seal environments: fixed values or per-episode ranges, splits;
the checks of the v0 environment's arguments.

A parameter is a fixed float or a ``(low, high)`` range sampled uniformly per episode (the
stiffness ``k_s`` log-uniformly: it spans a factor of several). Named splits give disjoint
ranges for training and for testing generalisation (at the default operating point and
``N0 = 50 N`` the seal-linearised model loses stability near ``mu * k_s = 8e6 N/m``):

=======  ==============  ============  ===============================================
split    k_s (N/m)       mu (-)        linear growth rate of the least stable mode
=======  ==============  ============  ===============================================
train    [2e7, 4e7]      [0.2, 0.35]   -2.6 .. +3.5 1/s (stable to moderately unstable)
test     [4.5e7, 7e7]    [0.38, 0.5]   +5.3 .. +15.9 1/s (more unstable: extrapolation)
=======  ==============  ============  ===============================================

(growth rates at the corners of each range, 60-mode reduced model, N0 = 50 N; the mode is
the fan's forward mode near 59 Hz throughout.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dualrotor_gym.errors import ParameterError

Value = float | tuple[float, float]


@dataclass(frozen=True)
class SplitRanges:
    """Parameter ranges of a named split (SI units)."""

    k_s: tuple[float, float]
    mu: tuple[float, float]


SPLITS = {
    "train": SplitRanges(k_s=(2e7, 4e7), mu=(0.2, 0.35)),
    "test": SplitRanges(k_s=(4.5e7, 7e7), mu=(0.38, 0.5)),
}

#: ``DualRotorSeal-v1``'s splits: each holds stable and unstable seals (growth rates at
#: the corners, 60-mode model, N0 = 50 N: train -2.9 .. +8.2 1/s, about 45% of its
#: log-uniform k_s x uniform mu area stable; test -2.6 .. +16 1/s, about 30% stable);
#: disjoint in mu; the default case (k_s 5e7, mu 0.3, +4.0 1/s) lies in the train split.
SPLITS_V1 = {
    "train": SplitRanges(k_s=(1e7, 6e7), mu=(0.15, 0.36)),
    "test": SplitRanges(k_s=(1e7, 7e7), mu=(0.38, 0.5)),
}


def check_value(name: str, value: object, *, positive: bool = True) -> Value:
    """A finite float (> 0, or >= 0 with ``positive=False``) or an ordered pair of them."""
    def one(x: object) -> float:
        if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)):
            raise ParameterError(f"{name} must be a number or a (low, high) pair, got {x!r}")
        f = float(x)
        if not math.isfinite(f) or (f <= 0.0 if positive else f < 0.0):
            raise ParameterError(f"{name} must be finite and {'>' if positive else '>='} 0, "
                                 f"got {f!r}")
        return f

    if isinstance(value, (tuple, list)):
        if len(value) != 2:
            raise ParameterError(f"{name} range must be (low, high), got {value!r}")
        lo, hi = one(value[0]), one(value[1])
        if hi < lo:
            raise ParameterError(f"{name} range must have low <= high, got {value!r}")
        return (lo, hi)
    return one(value)


def sample(value: Value, rng: np.random.Generator, *, log: bool = False) -> float:
    """The value itself, or a uniform (log-uniform with ``log``) draw from its range."""
    if isinstance(value, tuple):
        lo, hi = value
        if lo == hi:
            return lo
        if log:
            return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
        return float(rng.uniform(lo, hi))
    return float(value)


def episode_ranges(split: str | None, k_s: Value | None, mu: Value | None, N0: Value,
                   unbalance_scale: Value, perturbation: Value) -> dict[str, Value]:
    """DualRotorSeal-v0's per-episode parameters (a value or a (low, high) range each),
    checked; k_s and mu default to the split's ranges, else 5e7 N/m and 0.3."""
    if split is not None and split not in SPLITS:
        raise ParameterError(f"split must be one of {sorted(SPLITS)} or None, got {split!r}")
    rng_k = SPLITS[split].k_s if split else 5e7
    rng_m = SPLITS[split].mu if split else 0.3
    return {
        "k_s": check_value("k_s", rng_k if k_s is None else k_s),
        "mu": check_value("mu", rng_m if mu is None else mu, positive=False),
        "N0": check_value("N0", N0),
        "unbalance_scale": check_value("unbalance_scale", unbalance_scale, positive=False),
        "perturbation": check_value("perturbation", perturbation, positive=False)}


def check_settings(positive: dict[str, float], nonneg: dict[str, float]) -> None:
    """Raise ParameterError unless every ``positive`` value is finite and > 0 and every
    ``nonneg`` one finite and >= 0 (checked in that order)."""
    for name, val in positive.items():
        if not (np.isfinite(val) and val > 0):
            raise ParameterError(f"{name} must be finite and > 0, got {val!r}")
    for name, val in nonneg.items():
        if not (np.isfinite(val) and val >= 0):
            raise ParameterError(f"{name} must be finite and >= 0, got {val!r}")


def substeps(control_dt: float, dt: float) -> int:
    """Newmark substeps per control interval; control_dt must be a multiple of dt."""
    n_sub = round(control_dt / dt)
    if n_sub < 1 or abs(n_sub * dt - control_dt) > 1e-9 * control_dt:
        raise ParameterError(f"control_dt = {control_dt:g} s must be a multiple of "
                             f"dt = {dt:g} s")
    return n_sub
