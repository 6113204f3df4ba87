"""The seal envs' step result helpers: the reward as the sum of its terms, and ``info``
values copied so that they share nothing with the env's state."""

from __future__ import annotations

from typing import Any

import numpy as np


def sum_terms(terms: dict[str, float]) -> float:
    """The reward: the terms added left to right in their order (no leading 0.0)."""
    vals = iter(terms.values())
    total = next(vals)
    for v in vals:
        total += v
    return float(total)


MUTABLE = (dict, np.ndarray)  # the info values copied copies (others are shared as they are)


def copied(value: Any) -> Any:
    """A copy of an ``info`` value that shares no array or dict with the env's state."""
    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, dict):
        out = dict(value)  # the same keys in the same order; then the mutable values copied
        for k, v in value.items():
            if isinstance(v, MUTABLE):
                out[k] = copied(v)
        return out
    return value


def checked_actions(actions: Any, shape: tuple[int, ...]) -> np.ndarray:
    """A vector env's batch of actions as float64, checked: ``shape`` (num_envs, n_actions)
    and finite (ValueError otherwise, naming the shape)."""
    a = np.asarray(actions, dtype=np.float64)
    if a.shape != shape:
        raise ValueError(f"actions must have shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("actions must be finite")
    return a
