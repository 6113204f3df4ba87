"""One episode's record and its metrics, and the aggregates over episodes, of the evaluation
protocol (:mod:`agents.evaluate` runs it; definitions there and in docs/evaluation.md):
:func:`rollout` records an :class:`EpisodeTrace`, :func:`episode_metrics` scores it
(:func:`growth_rate`: the final growth rate of the residual), :func:`aggregate` summarises a
metric over episodes (mean, std, IQM, :func:`bootstrap_ci`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

METRICS = ("return", "rms_m", "peak_m", "nonsync_rms_m", "effort", "growth_rate")
#: what each metric is, with its unit (the CLI's table and the docs use it)
METRIC_UNITS = {"return": "-", "rms_m": "m", "peak_m": "m", "nonsync_rms_m": "m",
                "effort": "N", "growth_rate": "1/s"}
GROWTH_WINDOW_S = 0.05  # s: about 3 periods of the ~59 Hz self-excited fan mode
GROWTH_MIN_WINDOWS = 4
N_BOOT = 2000
_RMS_FLOOR = 1e-30  # m: floor of a window's RMS before its logarithm (0 would give -inf)


# ---------------------------------------------------------------------- one episode
@dataclass(frozen=True)
class EpisodeTrace:
    """What one episode recorded, one row per step (SI units).

    Attributes
    ----------
    seed : int
        The episode's ``reset`` seed.
    t : ndarray (n,)
        Time at the end of each step, s.
    reward : ndarray (n,)
    displacement : ndarray (n, c)
        True support displacements ``x, y`` per sensed support, m.
    residual : ndarray (n, c)
        Non-synchronous residual per channel, m.
    force : ndarray (n, a)
        Applied actuator forces, N.
    terminated, truncated : bool
    status : str
        The last step's ``info["status"]`` ("ok", "rub", "diverged").
    episode_info : dict
        Episode-constant ``info`` entries of the reset (true seal, linear growth rate...).
    steps_info : dict of ndarray
        Further per-step ``info`` entries, one row per step (``rollout``'s ``info_keys``).
    """

    seed: int
    t: Array
    reward: Array
    displacement: Array
    residual: Array
    force: Array
    terminated: bool
    truncated: bool
    status: str
    episode_info: dict[str, Any] = field(default_factory=dict)
    steps_info: dict[str, Array] = field(default_factory=dict)


_EPISODE_KEYS = ("seal", "growth_rate", "growth_frequency_hz", "unbalance_scale")


def rollout(env: Any, agent: Any, seed: int, deterministic: bool = True,
            info_keys: tuple[str, ...] = (), reset_keys: tuple[str, ...] = ()
            ) -> EpisodeTrace:
    """Run one episode of ``agent`` on ``env`` from ``env.reset(seed=seed)``.

    ``agent.predict(obs, state, episode_start=[first], deterministic)`` is called at each
    step, SB3-style (the returned state is passed back). The env must end its episodes
    (termination or a time limit). ``info_keys``: further per-step ``info`` entries to
    record (``steps_info``); ``reset_keys``: further reset ``info`` entries
    (``episode_info``).
    """
    obs, info0 = env.reset(seed=int(seed))
    state: Any = None
    rows: dict[str, list[Any]] = {"t": [], "r": [], "x": [], "e": [], "f": []}
    extra: dict[str, list[Any]] = {k: [] for k in info_keys}
    first, term, trunc, info = True, False, False, info0
    while not (term or trunc):
        action, state = agent.predict(obs, state=state, episode_start=np.array([first]),
                                      deterministic=deterministic)
        first = False
        obs, reward, term, trunc, info = env.step(action)
        rows["t"].append(float(info["t"]))
        rows["r"].append(float(reward))
        rows["x"].append(info["support_displacement_m"])
        rows["e"].append(info["nonsync_residual_m"])
        rows["f"].append(info["actuator_force_n"])
        for k in info_keys:
            extra[k].append(info[k])
    return EpisodeTrace(
        seed=int(seed), t=np.array(rows["t"]), reward=np.array(rows["r"]),
        displacement=np.array(rows["x"], dtype=np.float64),
        residual=np.array(rows["e"], dtype=np.float64),
        force=np.array(rows["f"], dtype=np.float64), terminated=bool(term),
        truncated=bool(trunc), status=str(info.get("status", "ok")),
        episode_info={k: info0[k] for k in (*_EPISODE_KEYS, *reset_keys) if k in info0},
        steps_info={k: np.array(v, dtype=np.float64) for k, v in extra.items()})


# ---------------------------------------------------------------------- metrics
def growth_rate(t: ArrayLike, residual: ArrayLike, window_s: float = GROWTH_WINDOW_S
                ) -> float:
    """Final growth rate of the self-excited vibration, 1/s (negative: decaying).

    Definition: the last half of the record (the last ``n - n // 2`` samples) is cut into
    ``m`` non-overlapping windows of ``k`` samples, aligned to the record's end, with ``k``
    the samples in ``window_s`` (default 0.05 s, ~3 periods of the 59 Hz mode), or fewer so
    that ``m >= 4``. Each window's RMS over its samples and channels is ``R_j``, its mean
    time ``t_j``; the rate is the least-squares slope of ``ln(max(R_j, 1e-30 m))`` against
    ``t_j``. For ``A exp(sigma t) sin(w t)`` it returns ``sigma`` up to the ripple of the
    windowed ``sin^2`` (relative <= 1/(2 w W) per window).

    Parameters
    ----------
    t : array_like (n,)
        Sample times, s, increasing.
    residual : array_like (n,) or (n, c)
        Non-synchronous residual (any unit: the slope does not depend on it).
    window_s : float
        Window duration, s (> 0).

    Returns
    -------
    float
        The rate, 1/s; NaN when the last half has fewer than 8 finite samples (4 windows of
        2).
    """
    tt = np.asarray(t, dtype=np.float64).reshape(-1)
    e = np.asarray(residual, dtype=np.float64)
    e = e.reshape(e.shape[0], -1) if e.ndim else e.reshape(1, 1)
    if e.shape[0] != tt.size:
        raise ValueError(f"t and residual need the same number of samples, got {tt.size} "
                         f"and {e.shape[0]}")
    if not (math.isfinite(window_s) and window_s > 0):
        raise ValueError(f"window_s must be finite and > 0 s, got {window_s!r}")
    ok = np.isfinite(tt) & np.all(np.isfinite(e), axis=1)
    tt, e = tt[ok], e[ok]
    half = tt.size - tt.size // 2
    if half < 2 * GROWTH_MIN_WINDOWS:
        return float("nan")
    tt, e = tt[-half:], e[-half:]
    dt = float(np.median(np.diff(tt)))
    k = max(2, round(window_s / dt)) if dt > 0 else 2
    k = min(k, half // GROWTH_MIN_WINDOWS)
    m = half // k
    tw = tt[tt.size - m * k:].reshape(m, k).mean(axis=1)
    ew = e[e.shape[0] - m * k:].reshape(m, k * e.shape[1])
    rms = np.sqrt(np.mean(ew * ew, axis=1))
    slope = np.polyfit(tw, np.log(np.maximum(rms, _RMS_FLOOR)), 1)[0]
    return float(slope)


def rms(a: Array) -> float:
    """Root mean square of all entries of ``a`` (NaN for an empty array)."""
    return float(np.sqrt(np.mean(a * a))) if a.size else float("nan")


def episode_metrics(trace: EpisodeTrace) -> dict[str, float]:
    """The per-episode metrics of the protocol (module notes), SI units; ``failure`` is 1.0
    for an episode terminated by rub or divergence, else 0.0."""
    x = trace.displacement
    fin = x[np.all(np.isfinite(x), axis=1)]
    radial = np.hypot(fin[:, 0::2], fin[:, 1::2]) if fin.size else np.zeros((0, 1))
    e = trace.residual
    e_fin = e[np.all(np.isfinite(e), axis=1)]
    return {"return": float(np.sum(trace.reward)), "rms_m": rms(fin),
            "peak_m": float(radial.max()) if radial.size else float("nan"),
            "nonsync_rms_m": rms(e_fin), "effort": rms(trace.force),
            "growth_rate": growth_rate(trace.t, e),
            "failure": float(trace.terminated and trace.status in ("rub", "diverged"))}


# ---------------------------------------------------------------------- aggregates
def bootstrap_ci(x: ArrayLike, level: float = 0.95, n_boot: int = N_BOOT, seed: int = 0
                 ) -> tuple[float, float]:
    """Percentile bootstrap confidence interval of the MEAN of ``x``.

    ``n_boot`` resamples of ``x`` with replacement (``np.random.default_rng(seed)``); the
    interval is the ``(1 - level)/2`` and ``(1 + level)/2`` percentiles of their means.
    One value gives ``(x, x)``.
    """
    a = np.asarray(x, dtype=np.float64).reshape(-1)
    if a.size == 0:
        raise ValueError("bootstrap_ci needs at least one value")
    if not 0 < level < 1:
        raise ValueError(f"level must be in (0, 1), got {level!r}")
    if n_boot < 1:
        raise ValueError(f"n_boot must be >= 1, got {n_boot!r}")
    idx = np.random.default_rng(seed).integers(0, a.size, size=(n_boot, a.size))
    means = a[idx].mean(axis=1)
    lo, hi = np.percentile(means, [50 * (1 - level), 50 * (1 + level)])
    return float(lo), float(hi)


def aggregate(values: ArrayLike, seed: int = 0, n_boot: int = N_BOOT) -> dict[str, Any]:
    """Mean, std (ddof=1), IQM (``trim_mean(x, 0.25)``) and 95% bootstrap CI of the mean
    of the finite ``values``; ``n`` is their count. Undefined entries are None (std of one
    value, everything of none)."""
    from scipy.stats import trim_mean

    a = np.asarray(values, dtype=np.float64).reshape(-1)
    a = a[np.isfinite(a)]
    if a.size == 0:
        return {"mean": None, "std": None, "iqm": None, "ci95": [None, None], "n": 0}
    lo, hi = bootstrap_ci(a, 0.95, n_boot, seed)
    return {"mean": float(a.mean()), "std": float(a.std(ddof=1)) if a.size > 1 else None,
            "iqm": float(trim_mean(a, 0.25)), "ci95": [lo, hi], "n": int(a.size)}
