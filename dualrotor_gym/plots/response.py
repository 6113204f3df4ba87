"""Matplotlib figures of responses (matplotlib is imported lazily: the ``plot`` extra).

- :func:`plot_waterfall`: spectra over a speed sweep as 3-D lines (the paper's Figs. 8-10);
  :func:`plot_waterfalls`: one such panel per channel in one figure.
- :func:`plot_orbit`: a support's orbit with the whirl direction marked (circles at ``t0``
  and ``t0 + 5 dt``, as the paper's green and red circles, and an arrow between them).
- :func:`plot_time`: the time history of a recorded channel.
- :func:`plot_spectrum`: an amplitude spectrum with labelled peaks.
- :func:`plot_stability_map`: growth-rate contours over two seal parameters, with the zero
  contour (the stability boundary).

Translations are drawn in micrometres, rotations in milliradians; every function returns
the Figure (and draws into ``ax`` when one is given).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from dualrotor_gym.analysis.spectra import Peak, orbit_whirl
from dualrotor_gym.analysis.stability import StabilityMap
from dualrotor_gym.dynamics.results import SimulationResult
from dualrotor_gym.errors import ParameterError
from dualrotor_gym.plots._mpl import pyplot as _plt

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from dualrotor_gym.analysis.waterfall import WaterfallResult

FIELD_LABELS = {"k_s": "seal stiffness $k_s$ (N/m)", "mu": r"friction coefficient $\mu$ (-)",
                "N0": "preload $N_0$ (N)", "r_s": "contact radius $r_s$ (m)"}
GROWTH_LABEL = r"largest growth rate Re($\lambda$) (1/s)"
RPM_PER_RAD_S = 30.0 / np.pi


def _scale(channel: str) -> tuple[float, str]:
    """Display factor and unit of a recorded channel: m -> um, rad -> mrad."""
    return (1e3, "mrad") if ".th" in channel else (1e6, "µm")


def _fig_ax(ax: Axes | None, figsize: tuple[float, float]) -> tuple[Figure, Axes]:
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=figsize)
        return fig, ax
    return ax.figure, ax  # type: ignore[return-value]


def plot_waterfall(w: WaterfallResult, channel: str, ax: Any = None,
                   f_max: float | None = None, orders: bool = True) -> Figure:
    """Waterfall: amplitude (um or mrad) over frequency (Hz) and LP speed (rpm), 3-D lines.

    Parameters
    ----------
    w : WaterfallResult
    channel : str
        One of ``w.channels`` (e.g. ``"2#.x"``).
    ax : mpl_toolkits.mplot3d.Axes3D, optional
        3-D axes to draw into.
    f_max : float, optional
        Upper frequency shown, Hz (default 2.5x the highest rotor frequency).
    orders : bool
        Draw the 1x LP and 1x HP lines on the floor and mark the 1x amplitudes.
    """
    plt = _plt()
    a = w.amplitude(channel)
    k, unit = _scale(channel)
    if ax is None:
        fig = plt.figure(figsize=(9.5, 6.5))
        ax = fig.add_subplot(projection="3d")
    else:
        fig = ax.figure
    f = w.frequency_hz
    top_rotor = float(max(np.max(w.lp_speeds), np.max(w.hp_speeds))) / (2 * np.pi)
    fm = f_max if f_max is not None else (2.5 * top_rotor if top_rotor > 0 else f[-1])
    sel = f <= fm
    rpm = w.lp_rpm
    cmap = plt.get_cmap("viridis")
    for i in range(rpm.size):
        ok = w.statuses[i] == "ok"
        color = cmap(i / max(rpm.size - 1, 1)) if ok else "0.6"
        ax.plot(f[sel], np.full(int(sel.sum()), rpm[i]), k * a[i, sel], color=color,
                lw=1.0, ls="-" if ok else ":")
        if not ok:
            ax.text(f[sel][0], rpm[i], 0.0, w.statuses[i], color="0.4", fontsize=7)
    if orders:
        for rotor, speeds, style in (("LP", w.lp_speeds, "--"), ("HP", w.hp_speeds, "-.")):
            if not np.any(speeds > 0):
                continue
            fr = speeds / (2 * np.pi)
            ax.plot(fr, rpm, np.zeros_like(rpm), "k" + style, lw=1.0, label=f"1x {rotor}")
            ax.scatter(fr, rpm, k * w.order_amplitude(channel, rotor), color="k", s=8)
        ax.legend(fontsize=8, loc="upper left")
    ax.set_xlim(0.0, fm)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("LP speed (rpm)")
    ax.set_zlabel(f"amplitude ({unit})")
    ax.set_title(f"waterfall at {channel} (HP = {w.params.get('speed_ratio', 0.0):.3f} x LP)",
                 fontsize=10)
    fig.tight_layout()
    return fig


def plot_waterfalls(w: WaterfallResult, channels: Sequence[str] | None = None,
                    f_max: float | None = None) -> Figure:
    """One :func:`plot_waterfall` panel per channel (default: all of ``w``'s), side by side."""
    plt = _plt()
    names = list(w.channels if channels is None else channels)
    if not names:
        raise ParameterError("channels must name at least one channel")
    fig = plt.figure(figsize=(7.0 * len(names), 6.0))
    for i, c in enumerate(names):
        plot_waterfall(w, c, ax=fig.add_subplot(1, len(names), i + 1, projection="3d"),
                       f_max=f_max)
    return fig


def _window_start(result: SimulationResult, t_start: float | None) -> int:
    n = result.t.size
    if n < 8:
        raise ParameterError(f"the result needs at least 8 samples, has {n}")
    if t_start is None:
        return max(n - max(n // 4, 8), 0)  # the last quarter, as the summaries
    i = int(np.searchsorted(result.t, t_start))
    if i > n - 8:
        raise ParameterError(f"t_start must be <= {result.t[n - 8]:.6g} s (8 samples "
                             f"before the end), got {t_start}")
    return i


def plot_orbit(result: SimulationResult, support: str, ax: Axes | None = None,
               t_start: float | None = None, mark_steps: int = 5) -> Figure:
    """Orbit ``y(x)`` (um) of a support from ``t_start`` (default: the last quarter) to the
    end, its whirl direction ("FW"/"BW"/"mixed") in the title; a green circle at ``t0``
    and a red one ``mark_steps`` samples later (the paper's ``t0 + 5 dt``), joined by an
    arrow in the direction of travel."""
    if mark_steps < 1:
        raise ParameterError(f"mark_steps must be >= 1, got {mark_steps}")
    fig, ax = _fig_ax(ax, (5.5, 5.5))
    i0 = _window_start(result, t_start)
    x = result.channel(f"{support}.x")[i0:] * 1e6
    y = result.channel(f"{support}.y")[i0:] * 1e6
    whirl = orbit_whirl(x, y)
    j = min(mark_steps, x.size - 1)
    ax.plot(x, y, "-", color="tab:blue", lw=0.9)
    ax.plot(x[0], y[0], "o", mfc="none", mec="tab:green", ms=10, mew=2,
            label=f"t0 = {result.t[i0]:.4g} s")
    ax.plot(x[j], y[j], "o", mfc="none", mec="tab:red", ms=10, mew=2,
            label=f"t0 + {j} dt")
    ax.annotate("", xy=(x[j], y[j]), xytext=(x[0], y[0]),
                arrowprops={"arrowstyle": "->", "color": "k", "lw": 1.2})
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (µm)")
    ax.set_ylabel("y (µm)")
    ax.set_title(f"orbit at {support}: {whirl} whirl", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_time(result: SimulationResult, channel: str, ax: Axes | None = None) -> Figure:
    """Time history of a recorded channel: um (translations) or mrad (tilts) over s."""
    fig, ax = _fig_ax(ax, (9, 3.5))
    k, unit = _scale(channel)
    ax.plot(result.t, k * result.channel(channel), lw=0.8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{channel} ({unit})")
    status = "" if result.status == "ok" else f" [{result.status}: {result.message}]"
    ax.set_title(f"{channel}{status}", fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_spectrum(f: ArrayLike, a: ArrayLike, peaks: Sequence[Peak] = (),
                  ax: Axes | None = None, f_max: float | None = None,
                  unit: str = "m") -> Figure:
    """Amplitude spectrum (``unit`` "m" is drawn in um, "rad" in mrad) over frequency (Hz),
    with each peak marked and labelled by its label (or its frequency)."""
    if unit not in ("m", "rad"):
        raise ParameterError(f"unit must be 'm' or 'rad', got {unit!r}")
    fig, ax = _fig_ax(ax, (9, 4))
    fs, amps = np.asarray(f, dtype=np.float64), np.asarray(a, dtype=np.float64)
    if fs.shape != amps.shape or fs.ndim != 1:
        raise ParameterError(f"f and a must be 1-D of one shape, got {fs.shape}, {amps.shape}")
    k, shown = (1e6, "µm") if unit == "m" else (1e3, "mrad")
    ax.plot(fs, k * amps, lw=0.9)
    for p in peaks:
        ax.plot(p.frequency_hz, k * p.amplitude, "v", color="tab:red", ms=5)
        ax.annotate(p.label or f"{p.frequency_hz:.1f} Hz", (p.frequency_hz, k * p.amplitude),
                    xytext=(3, 4), textcoords="offset points", fontsize=8)
    ax.set_xlim(0.0, f_max if f_max is not None else (fs[-1] if fs.size else 1.0))
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"amplitude ({shown})")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_stability_map(m: StabilityMap, ax: Axes | None = None) -> Figure:
    """Filled contours of the largest growth rate (1/s) over the two scanned seal
    parameters, red unstable and blue stable, with the zero contour (the stability
    boundary) in black. A map with one value along an axis is drawn as a curve."""
    plt = _plt()
    from matplotlib.colors import TwoSlopeNorm

    fig, ax = _fig_ax(ax, (7, 5))
    g = np.asarray(m.growth)
    if m.x.size >= 2 and m.y.size >= 2:
        lo, hi = float(np.min(g)), float(np.max(g))
        norm = TwoSlopeNorm(0.0, lo, hi) if lo < 0.0 < hi else None
        cs = ax.contourf(m.x, m.y, g, levels=21, cmap="RdBu_r", norm=norm)
        fig.colorbar(cs, ax=ax, label=GROWTH_LABEL)
        if lo < 0.0 < hi:
            ax.contour(m.x, m.y, g, levels=[0.0], colors="k", linewidths=2.0)
        ax.plot([], [], "k-", lw=2.0, label="stability boundary (growth = 0)")
        ax.legend(fontsize=8, loc="upper right")
        ax.set_xlabel(FIELD_LABELS.get(m.x_name, m.x_name))
        ax.set_ylabel(FIELD_LABELS.get(m.y_name, m.y_name))
    else:
        along_x = m.x.size >= m.y.size
        vals, name = (m.x, m.x_name) if along_x else (m.y, m.y_name)
        fixed, fixed_name = (m.y, m.y_name) if along_x else (m.x, m.x_name)
        curve = g[0, :] if along_x else g[:, 0]
        ax.plot(vals, curve, "o-", color="tab:purple")
        ax.axhline(0.0, color="k", lw=1.5, label="stability boundary (growth = 0)")
        ax.set_xlabel(FIELD_LABELS.get(name, name))
        ax.set_ylabel(GROWTH_LABEL)
        ax.set_title(f"{fixed_name} = {float(fixed[0]):.4g}", fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    plt.setp(ax.get_xticklabels(), fontsize=8)
    fig.tight_layout()
    return fig
