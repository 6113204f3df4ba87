"""Benchmark figure: uncontrolled vs static gain, LQG, PPO on the unstable seal.

Run: ``python experiments/benchmark/figure.py [--env ID] [--seed 0] [--seconds 4] [--out
DIR]`` (``run.py`` calls :func:`make_figure` too). One episode per controller
(:data:`bench_common.FIGURE_AGENTS`: v1 uncontrolled, static gain, LQG, PPO; v0 without the static
gain) on ``--env`` (default ``DualRotorSeal-v1``) with its default seal (k_s 5e7 N/m, mu
0.3, N0 50 N: the fan's forward mode grows at ~4 1/s uncontrolled), reset with the first
published evaluation seed of ``--seed`` (:func:`agents.evaluate.episode_seeds`), the same
episode for every controller, ``--seconds`` long (default 4 s, four times the benchmark's
episodes: long enough for the uncontrolled vibration to grow from its 0.1 um perturbation to
its limit cycle). Panels:

- top: the orbit of support 2# (true displacement, um) over the whole episode (thin grey)
  and its last 0.2 s (thick), one panel per controller, each on its own scale (the title
  gives the peak radial amplitude);
- bottom left/centre: the amplitude spectrum (Hann window, um) of the x displacement at 2#
  and at 3# over the last half of the episode, all controllers overlaid (log scale), the
  1x LP and 1x HP lines marked;
- bottom right: the windowed RMS (0.05 s windows) of the non-synchronous residual over
  time, all controllers (log scale): growth, limit cycle or suppression.

Log-scale curves are floored at 1e-9 um (a residual suppressed to rounding level).

Controllers that cannot be made (not yet implemented, no shipped policy) are left out and
named in the figure's title. Writes ``benchmark_unstable.png`` in ``--out`` (default: the
env's ``figures/`` folder, ``experiments/benchmark/v1/figures`` for v1,
``experiments/benchmark/figures`` for v0).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_common import DEFAULT_ENV, FIGURE_AGENTS, check_env, default_env_kwargs, out_dir

from agents.evaluate import GROWTH_WINDOW_S, EpisodeTrace, episode_metrics, episode_seeds, rollout
from dualrotor_gym.analysis.spectra import amplitude_spectrum

LABELS = {"zero": "uncontrolled", "lqg": "LQG", "ppo": "PPO (shipped)",
          "static": "static gain", "velocity": "velocity feedback"}
ORBIT_TAIL_S = 0.2  # s: the thick part of each orbit
SECONDS = 4.0  # s: episode length of the figure


def traces(env_kwargs: Mapping[str, Any], seed: int, seconds: float = SECONDS,
           agents: Sequence[str] | None = None, env_id: str = DEFAULT_ENV
           ) -> tuple[dict[str, EpisodeTrace], dict[str, str], dict[str, float]]:
    """One episode of ``seconds`` s per agent (default: the env's
    :data:`bench_common.FIGURE_AGENTS`) on the env's default (unstable) case; also the agents
    left out (name -> reason) and the 1x LP / 1x HP frequencies (Hz)."""
    agents = FIGURE_AGENTS[env_id] if agents is None else agents
    import gymnasium as gym

    import dualrotor_gym  # noqa: F401  (registers the envs)
    from agents import make_agent

    s0 = episode_seeds(seed, 1)[0]
    probe = gym.make(env_id, **dict(env_kwargs))
    u: Any = probe.unwrapped
    steps = max(1, round(seconds / u.control_dt))
    orders = {"1x LP": u.w_op[0] / (2 * np.pi), "1x HP": u.w_op[1] / (2 * np.pi)}
    probe.close()
    out: dict[str, EpisodeTrace] = {}
    missing: dict[str, str] = {}
    for name in agents:
        env = gym.make(env_id, max_episode_steps=steps, **dict(env_kwargs))
        try:
            agent = make_agent(name, env)
            out[name] = rollout(env, agent, s0, deterministic=True)
        except (ImportError, ValueError, FileNotFoundError) as exc:
            missing[name] = f"{type(exc).__name__}: {exc}"
        finally:
            env.close()
    return out, missing, orders


def _windowed_rms(tr: EpisodeTrace) -> tuple[np.ndarray, np.ndarray]:
    dt = float(np.median(np.diff(tr.t))) if tr.t.size > 1 else 1.0
    k = max(2, round(GROWTH_WINDOW_S / dt))
    m = tr.t.size // k
    if m == 0:
        return np.zeros(0), np.zeros(0)
    e = tr.residual[: m * k].reshape(m, -1)
    return tr.t[: m * k].reshape(m, k).mean(axis=1), np.sqrt(np.nanmean(e * e, axis=1))


def plot(tr: Mapping[str, EpisodeTrace], missing: Mapping[str, str], seed: int,
         orders: Mapping[str, float] | None = None, env_id: str = DEFAULT_ENV) -> Any:
    """The figure (module notes) of the traces ``tr`` (agent name -> trace); ``orders``
    (label -> Hz) are marked on the spectra."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(tr)
    n = max(len(names), 1)
    fig = plt.figure(figsize=(4.0 * max(n, 3), 7.5))
    grid = fig.add_gridspec(2, max(n, 3))
    um = 1e6
    floor = 1e-9  # um: log-scale floor
    for j, name in enumerate(names):
        t = tr[name]
        ax = fig.add_subplot(grid[0, j])
        x, y = um * t.displacement[:, 0], um * t.displacement[:, 1]
        dt = float(np.median(np.diff(t.t))) if t.t.size > 1 else 1.0
        tail = max(2, round(ORBIT_TAIL_S / dt))
        ax.plot(x, y, lw=0.3, color="0.6")
        ax.plot(x[-tail:], y[-tail:], lw=1.0, color=f"C{j}")
        peak = float(np.nanmax(np.hypot(x, y))) if x.size else 0.0
        ax.set(xlabel="x at 2# (um)", ylabel="y at 2# (um)",
               title=f"{LABELS.get(name, name)}: {t.status} at "
                     f"{t.t[-1] if t.t.size else 0:.2f} s, peak {peak:.3g} um")
        ax.set_aspect("equal", adjustable="datalim")
    for col, (ch, sup) in enumerate(((0, "2#"), (2, "3#"))):
        ax = fig.add_subplot(grid[1, col])
        for j, name in enumerate(names):
            t = tr[name]
            xs = t.displacement[t.t.size // 2:, ch]
            xs = xs[np.isfinite(xs)]
            if xs.size < 8:
                continue
            dt = float(np.median(np.diff(t.t)))
            f, a = amplitude_spectrum(xs, dt)
            keep = (f > 0) & (f <= 400.0)
            ax.semilogy(f[keep], np.maximum(um * a[keep], floor), lw=0.8, color=f"C{j}",
                        label=LABELS.get(name, name))
        for k, (label, f_hz) in enumerate((orders or {}).items()):
            ax.axvline(f_hz, color="0.5", lw=0.6, ls="--")
            ax.text(f_hz, 0.03 + 0.06 * k, f" {label}", transform=ax.get_xaxis_transform(),
                    fontsize=7, va="bottom", color="0.3")
        ax.set(xlabel="frequency (Hz)", ylabel=f"amplitude of x at {sup} (um)",
               title=f"spectrum at {sup}, last half of the episode")
        ax.legend(fontsize=8)
    ax = fig.add_subplot(grid[1, 2])
    for j, name in enumerate(names):
        tw, r = _windowed_rms(tr[name])
        ax.semilogy(tw, np.maximum(um * r, floor), "-o", ms=2, lw=0.8, color=f"C{j}",
                    label=LABELS.get(name, name))
    ax.set(xlabel="time (s)", ylabel="non-synchronous RMS (um)",
           title=f"self-excited vibration ({GROWTH_WINDOW_S:g} s windows)")
    ax.legend(fontsize=8)
    title = (f"{env_id}, unstable seal k_s 5e7 N/m, mu 0.3, N0 50 N; episode seed "
             f"{episode_seeds(seed, 1)[0]}, up to {max(t.t[-1] for t in tr.values()):.1f} s"
             if tr else f"{env_id}: no controller could be run")
    if missing:
        title += "".join(f"\nnot shown: {k} ({v[:110]})" for k, v in missing.items())
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def summary(tr: Mapping[str, EpisodeTrace]) -> dict[str, dict[str, Any]]:
    """Per agent: final status, episode end (s), non-synchronous RMS of the last 0.5 s
    (m), peak radial amplitude (m: the protocol's ``peak_m``,
    :func:`agents.evaluate.episode_metrics`)."""
    out = {}
    for name, t in tr.items():
        dt = float(np.median(np.diff(t.t))) if t.t.size > 1 else 1.0
        tail = t.residual[-max(1, round(0.5 / dt)):]
        tail = tail[np.all(np.isfinite(tail), axis=1)]
        peak = episode_metrics(t)["peak_m"]
        out[name] = {"status": t.status, "t_end_s": float(t.t[-1]) if t.t.size else 0.0,
                     "nonsync_rms_last_0.5s_m": float(np.sqrt(np.mean(tail ** 2)))
                     if tail.size else None,
                     "peak_m": peak if math.isfinite(peak) else None}
    return out


def make_figure(env_kwargs: Mapping[str, Any], seed: int = 0, out: Path | None = None,
                seconds: float = SECONDS, env_id: str = DEFAULT_ENV
                ) -> tuple[Path, dict[str, str], dict[str, Any]]:
    """Run the episodes, draw and save the figure (in ``out``, default the env's
    ``figures/`` folder); returns its path, the agents left out (name -> reason) and
    :func:`summary` of the episodes."""
    import matplotlib.pyplot as plt

    out = out_dir(env_id) / "figures" if out is None else out
    tr, missing, orders = traces(env_kwargs, seed, seconds, env_id=env_id)
    fig = plot(tr, missing, seed, orders, env_id)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "benchmark_unstable.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path, missing, summary(tr)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", default=DEFAULT_ENV, help="env id (default %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="protocol seed (default 0)")
    p.add_argument("--env-kwargs", default=None,
                   help="env kwargs as JSON (default: run.py's, the shipped PPO's "
                        "observations)")
    p.add_argument("--seconds", type=float, default=SECONDS, help="episode length, s")
    p.add_argument("--out", type=Path, default=None,
                   help="output folder (default: the env's figures/ folder)")
    args = p.parse_args(argv)
    env_id = check_env(args.env)
    if args.env_kwargs is None:
        env_kwargs = default_env_kwargs(env_id)[0]
    else:
        import json

        env_kwargs = json.loads(args.env_kwargs)
    path, missing, _ = make_figure(env_kwargs, args.seed, args.out, args.seconds, env_id)
    print(f"wrote {path}" + (f" (left out: {', '.join(missing)})" if missing else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
