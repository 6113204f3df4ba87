"""Convergence of the default model's time response in dt, seal quadrature points and modes.

Run from the repository root::

    python experiments/convergence/convergence.py                  # ~15 s (1.5 min pure Python)
    python experiments/convergence/convergence.py --finest 6.25e-6 --t-dt 0.4   # longer
    python experiments/convergence/convergence.py --only dt        # one study: dt|quad|modes

Same set-up as ``rom_accuracy.py``: default engine model, operating point, seal
``SealParams(k_s, N0=50, mu=0.3, r_s=0.04)``, unbalance LP node 1 (1e-4 kg m) and HP node 17
(4e-5 kg m).

1. **Time step** (full model, Newmark average acceleration), dt = 2e-4 ... 2.5e-5 s against
   the finest, 1.25e-5 s:

   - *forced response*, stable case (k_s = 1e7) with the unbalance: the histories at 2# and
     3# (x, y) against the finest dt (max error, also from 0.05 s on), and their RMS
     amplitude over the last quarter;
   - *self-excited mode*, unstable case (k_s = 5e7) without unbalance, started on its
     least stable linear mode at 1 nm (contact stays full): frequency and growth rate fitted
     to ``exp(s t) (a cos 2 pi f t + b sin 2 pi f t)`` at 2# and 3#. (The forced response's
     dominant frequency is the spin frequency, which the integrator reproduces exactly: the
     spin angle is integrated exactly at constant speed, so it shows no dt error.) For a
     linear system the scheme is the trapezoidal rule, whose discrete eigenvalue is
     ``lambda_h = (2/h) artanh(h lambda / 2)``, relative error ``(h lambda)^2 / 12``: the
     table prints that prediction beside the measurement.

   Observed order: ``p = log2(|A(4h) - A(2h)| / |A(2h) - A(h)|)`` from three successive
   steps (unbiased by the finite reference), and the error against the finest step.
2. **Seal quadrature** (``SealParams.n_gauss`` / ``n_uniform``): the seal load at states
   with full contact and with contact loss, against the finest rules (512 / 8192), and the
   unstable case's nonlinear response past contact loss (1 s) for a few rule pairs against
   (128 / 256).
3. **Retained modes**: the errors of ``rom_accuracy.py``, read from its JSON in ``--out``
   (run it first; this script runs its default study when the file is missing), with the
   fitted algebraic decay rate.

Writes ``convergence_dt.png``, ``convergence_quadrature.png``, ``convergence_modes.png``
and ``convergence.json`` to ``--out``.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import itertools
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from rom_accuracy import (  # noqa: E402
    CASES,
    CHANNELS,
    DEFAULT_COUNTS,
    UNBALANCE,
    history_errors,
    operating_speeds,
    seal_params,
)

from dualrotor_gym.analysis.stability import growth_rate, seal_modes  # noqa: E402
from dualrotor_gym.dynamics.excitation import ConstantSpeed  # noqa: E402
from dualrotor_gym.dynamics.integrate import simulate  # noqa: E402
from dualrotor_gym.dynamics.results import SimulationResult  # noqa: E402
from dualrotor_gym.dynamics.seal import SealForce, SealParams, seal_load  # noqa: E402
from dualrotor_gym.fe.assembly import RotorSystem, assemble  # noqa: E402

Array = NDArray[np.float64]
DTS = (2e-4, 1e-4, 5e-5, 2.5e-5, 1.25e-5)  # the finest is the reference
SENSORS = ("2#.x", "3#.x")


def observed_orders(values: list[float]) -> list[float]:
    """``log2(|A_k-1 - A_k| / |A_k - A_k+1|)`` for successive halvings (NaN if undefined)."""
    out = []
    for a, b, c in zip(values, values[1:], values[2:], strict=False):
        num, den = abs(a - b), abs(b - c)
        out.append(float(np.log2(num / den)) if num > 0 and den > 0 else float("nan"))
    return out


def error_orders(errors: list[float]) -> list[float]:
    """``log2(e_k / e_k+1)`` for successive halvings of errors against a reference."""
    return [float(np.log2(a / b)) if a > 0 and b > 0 else float("nan")
            for a, b in itertools.pairwise(errors)]


def _sim(system: RotorSystem, k_s: float, t_end: float, dt: float, record_every: int,
         unbalance: bool, q0: Array | None = None, v0: Array | None = None,
         params: SealParams | None = None) -> SimulationResult:
    p = seal_params(k_s) if params is None else params
    return simulate(system, ConstantSpeed(*operating_speeds()), t_end, dt,
                    unbalance=UNBALANCE if unbalance else (),
                    forces=[SealForce(p, system.seal_dofs())], q0=q0, v0=v0,
                    record_every=record_every, divergence_limit=1e-3)


def fit_mode(t: Array, x: Array, s0: float, f0: float) -> tuple[float, float, float]:
    """Fit ``exp(s t) (a cos 2 pi f t + b sin 2 pi f t)``: (s 1/s, f Hz, amplitude at t[-1])."""

    def linear(p: Array) -> tuple[Array, Array]:
        e = np.exp(p[0] * t)
        basis = np.column_stack([e * np.cos(2 * np.pi * p[1] * t),
                                 e * np.sin(2 * np.pi * p[1] * t)])
        coef = np.linalg.lstsq(basis, x, rcond=None)[0]
        return basis, coef

    def resid(p: Array) -> Array:
        basis, coef = linear(p)
        return np.asarray((basis @ coef - x) / np.max(np.abs(x)))

    sol = least_squares(resid, np.array([s0, f0]), x_scale=np.array([1.0, 1.0]),
                        xtol=1e-15, ftol=1e-15, gtol=1e-15)
    _, coef = linear(sol.x)
    return float(sol.x[0]), float(sol.x[1]), float(np.hypot(*coef) * np.exp(sol.x[0] * t[-1]))


def dt_study(system: RotorSystem, dts: list[float], t_forced: float, t_free: float
             ) -> dict[str, Any]:
    """Study 1: forced response (stable case) and self-excited mode (unstable case)."""
    coarse = dts[0]
    every = [round(coarse / dt) for dt in dts]
    out: dict[str, Any] = {"dts": dts, "t_forced": t_forced, "t_free": t_free}
    # forced response, stable case
    runs, walls = [], []
    for dt, k in zip(dts, every, strict=True):
        t0 = time.perf_counter()
        runs.append(_sim(system, CASES["stable"], t_forced, dt, k, unbalance=True))
        walls.append(time.perf_counter() - t0)
    ref = runs[-1]
    forced: dict[str, Any] = {"wall_s": walls, "status": [r.status for r in runs]}
    errs = [history_errors(ref, r) for r in runs[:-1]]
    forced["max_err"] = [e[0] for e in errs]
    forced["max_err_late"] = [e[1] for e in errs]
    n = ref.t.size
    tail = slice(n - n // 4, n)
    for ch in SENSORS:
        rms = [float(np.sqrt(np.mean(r.channel(ch)[tail] ** 2))) for r in runs]
        forced[f"rms_{ch}"] = rms
        forced[f"rms_err_{ch}"] = [abs(v - rms[-1]) / rms[-1] for v in rms[:-1]]
        forced[f"rms_order_{ch}"] = observed_orders(rms)
    forced["max_err_order"] = error_orders(forced["max_err"])
    forced["max_err_late_order"] = error_orders(forced["max_err_late"])
    out["forced"] = forced
    # self-excited mode, unstable case, linear regime
    p = seal_params(CASES["unstable"])
    wl, wh = operating_speeds()
    m = seal_modes(system, wl, wh, p, n_modes=40)
    sigma, i = growth_rate(m)
    lam = complex(m.eigenvalues[i])
    amp = 1e-9  # m: r_s*|dth| stays ~1e-10 m << z0 = 1e-6 m (full contact, ~linear)
    q0 = amp * m.shapes[:, i].real
    v0 = amp * (lam * m.shapes[:, i]).real
    free: dict[str, Any] = {"lambda": [lam.real, lam.imag], "wall_s": []}
    fits: dict[str, list[tuple[float, float, float]]] = {ch: [] for ch in SENSORS}
    for dt, k in zip(dts, every, strict=True):
        t0 = time.perf_counter()
        r = _sim(system, CASES["unstable"], t_free, dt, k, unbalance=False, q0=q0, v0=v0)
        free["wall_s"].append(time.perf_counter() - t0)
        for ch in SENSORS:
            fits[ch].append(fit_mode(r.t, r.channel(ch), sigma, lam.imag / (2 * np.pi)))
    lam_h = [complex(2.0 / dt * np.arctanh(dt * lam / 2.0)) for dt in dts]
    free["theory_f_hz"] = [v.imag / (2 * np.pi) for v in lam_h]
    free["theory_sigma"] = [v.real for v in lam_h]
    for ch in SENSORS:
        s_, f_, a_ = (list(v) for v in zip(*fits[ch], strict=True))
        free[f"sigma_{ch}"], free[f"f_{ch}"], free[f"amp_{ch}"] = s_, f_, a_
        free[f"f_err_{ch}"] = [abs(v - f_[-1]) / f_[-1] for v in f_[:-1]]
        free[f"sigma_err_{ch}"] = [abs(v - s_[-1]) / abs(s_[-1]) for v in s_[:-1]]
        free[f"amp_err_{ch}"] = [abs(v - a_[-1]) / a_[-1] for v in a_[:-1]]
        free[f"f_order_{ch}"] = observed_orders(f_)
        free[f"sigma_order_{ch}"] = observed_orders(s_)
        free[f"amp_order_{ch}"] = observed_orders(a_)
    th_f = free["theory_f_hz"]
    free["theory_f_err"] = [abs(v - th_f[-1]) / th_f[-1] for v in th_f[:-1]]
    th_s = free["theory_sigma"]
    free["theory_sigma_err"] = [abs(v - th_s[-1]) / abs(th_s[-1]) for v in th_s[:-1]]
    out["free"] = free
    return out


# seal states [xL, yL, thxL, thyL, xH, yH, thxH, thyH] (m, rad) and rates, unstable case's seal
def seal_states(p: SealParams) -> dict[str, tuple[Array, Array]]:
    """Named states with and without contact loss (``z0 = N0/k_s``, ``W r_s`` the spin
    sliding; ``rho`` = lateral sliding / spin sliding, which sets the uniform rule's rate)."""
    wl, wh = operating_speeds()
    slide = abs(wl - wh) * p.r_s
    th = p.z0 / p.r_s  # tilt whose face compression swing equals the preload compression
    w = 2 * np.pi * 59.0  # a whirl at the unstable mode's frequency
    z = np.zeros(8)

    def state(q: list[float], qd: list[float]) -> tuple[Array, Array]:
        return np.array(q, dtype=np.float64), np.array(qd, dtype=np.float64)

    whirl = [2e-6, 0.0, 0.2 * th, 0.0, -1e-6, 0.0, -0.1 * th, 0.0]
    whirl_v = [0.0, w * 2e-6, 0.0, w * 0.2 * th, 0.0, -w * 1e-6, 0.0, -w * 0.1 * th]
    out = {
        "full contact, whirl (rho ~ 2e-4)": state(whirl, whirl_v),
        "full contact, rho = 0.5": state(list(z), [0.5 * slide] + [0.0] * 7),
        "full contact, rho = 0.9": state(list(z), [0.9 * slide] + [0.0] * 7),
        "contact loss, r_s*dth = 2 z0 (gap 120 deg)":
            state([1e-6, 0.0, 2 * th, 0.0, 0.0, 0.0, 0.0, 0.0],
                  [0.0, w * 1e-6, 0.0, w * 2 * th, 0.0, 0.0, 0.0, 0.0]),
        "contact loss, r_s*dth = 8 z0 (gap 166 deg)":
            state([4e-6, 0.0, 8 * th, 0.0, 0.0, 0.0, 0.0, 0.0],
                  [0.0, w * 4e-6, 0.0, w * 8 * th, 0.0, 0.0, 0.0, 0.0]),
        # arc < half needs c0 = thyL*ex - thxL*ey < -z0: far outside the dynamics' range
        "contact loss, arc 120 deg (c0 = -1.5 z0)":
            state([1e-3, 0.0, 3 * th, -1.5 * p.z0 / 1e-3, 0.0, 0.0, 0.0, 0.0],
                  [0.0, w * 1e-6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
    }
    return out


def load_error(f: Array, ref: Array, p: SealParams) -> float:
    """Relative load error: forces against ``max(max|F_ref|, mu*N0)`` and moments against
    ``max(max|M_ref|, N0*r_s)`` (natural floors: some components vanish at a state, e.g.
    the moments of a uniform pressure), the larger of the two."""
    forces, moments = [0, 1, 4, 5], [2, 3, 6, 7]
    s_f = max(float(np.max(np.abs(ref[forces]))), p.mu * p.N0)
    s_m = max(float(np.max(np.abs(ref[moments]))), p.N0 * p.r_s)
    return max(float(np.max(np.abs(f[forces] - ref[forces]))) / s_f,
               float(np.max(np.abs(f[moments] - ref[moments]))) / s_m)


QUAD_GAUSS = (2, 4, 6, 8, 12, 16, 24, 32, 48, 64)
QUAD_UNIFORM = (4, 6, 8, 12, 16, 24, 32, 48, 64)
QUAD_PAIRS = ((4, 8), (8, 12), (16, 24), (24, 32), (48, 64))  # time response (24, 32 default)
QUAD_REF_RUN = (128, 256)


def quadrature_study(system: RotorSystem, t_end: float, dt: float) -> dict[str, Any]:
    """Study 2: seal load at fixed states, and the time response past contact loss."""
    p = seal_params(CASES["unstable"])
    wl, wh = operating_speeds()
    ref_p = dataclasses.replace(p, n_gauss=512, n_uniform=8192)
    loads: dict[str, Any] = {}
    for name, (q, qd) in seal_states(p).items():
        f_ref = seal_load(q, qd, wl, wh, ref_p)
        eg = [load_error(seal_load(q, qd, wl, wh, dataclasses.replace(ref_p, n_gauss=n)),
                         f_ref, p) for n in QUAD_GAUSS]
        eu = [load_error(seal_load(q, qd, wl, wh, dataclasses.replace(ref_p, n_uniform=n)),
                         f_ref, p) for n in QUAD_UNIFORM]
        d = seal_load(q, qd, wl, wh, p)
        loads[name] = {"gauss": eg, "uniform": eu, "default_err": load_error(d, f_ref, p)}
    out: dict[str, Any] = {"n_gauss": list(QUAD_GAUSS), "n_uniform": list(QUAD_UNIFORM),
                           "loads": loads}
    # time response: unstable case through contact loss (full to ~0.45 s, partial after)
    runs = {}
    walls = {}
    for ng, nu in (*QUAD_PAIRS, QUAD_REF_RUN):
        t0 = time.perf_counter()
        runs[(ng, nu)] = _sim(system, CASES["unstable"], t_end, dt, 1, unbalance=True,
                              params=dataclasses.replace(p, n_gauss=ng, n_uniform=nu))
        walls[(ng, nu)] = time.perf_counter() - t0
    ref = runs[QUAD_REF_RUN]
    seal_q = ref.q[:, [ref.channels.index(f"seal.{c}") for c in
                       ("thxL", "thyL", "thxH", "thyH")]]
    lift = p.r_s * np.hypot(seal_q[:, 0] - seal_q[:, 2], seal_q[:, 1] - seal_q[:, 3])
    lost = ref.t[lift > p.z0]
    out["time"] = {
        "t_end": t_end, "dt": dt, "status_ref": ref.status,
        "contact_loss_from_s": float(lost[0]) if lost.size else None,
        "pairs": [list(k) for k in QUAD_PAIRS],
        "err": [list(history_errors(ref, runs[k], channels=CHANNELS)) for k in QUAD_PAIRS],
        "wall_s": [walls[k] for k in (*QUAD_PAIRS, QUAD_REF_RUN)],
    }
    return out


def modes_study(out_dir: Path) -> dict[str, Any]:
    """Study 3: the mode-count errors of rom_accuracy.py (its JSON, or a fresh default run)."""
    path = out_dir / "rom_accuracy.json"
    if path.exists():
        res = json.loads(path.read_text())
        print(f"(retained modes: read {path})")
    else:
        print(f"(retained modes: {path} missing, running rom_accuracy's default study)")
        from rom_accuracy import study

        res = study(list(DEFAULT_COUNTS), 1e-4, {"stable": 0.4, "unstable": 0.45}, 1e-3, 14,
                    verbose=False)
        res.pop("_objects")
        path.write_text(json.dumps(res, indent=1))
    n = np.array(res["counts"], dtype=np.float64)
    rates = {}
    for case in CASES:
        for key, vals in (("freq", [e["max_freq_err"] for e in res["linear"][case]]),
                          ("growth", [e["growth_err"] for e in res["linear"][case]]),
                          ("amp_max", [e["max_err"] for e in res["time"][case]]),
                          ("amp_rms", [e["rms_err_last_quarter"] for e in res["time"][case]])):
            v = np.array(vals)
            ok = np.isfinite(v) & (v > 0)
            slope = np.polyfit(np.log(n[ok]), np.log(v[ok]), 1)[0] if ok.sum() > 1 else np.nan
            rates[f"{case}.{key}"] = float(-slope)
    return {"rom": res, "decay_exponent": rates}


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_dt(d: dict[str, Any], out: Path) -> None:
    plt = _plt()
    dts = np.array(d["dts"][:-1])
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    fo, fr = d["forced"], d["free"]
    ax = axes[0]
    ax.loglog(dts, fo["max_err"], "o-", label="history, max over run")
    ax.loglog(dts, fo["max_err_late"], "^-", label="history, max from 0.05 s")
    for ch in SENSORS:
        ax.loglog(dts, fo[f"rms_err_{ch}"], "s--", label=f"RMS amplitude {ch}, last quarter")
    ax.set_title(f"forced response, k_s = {CASES['stable']:.0e} (vs dt = {d['dts'][-1]:g} s)",
                 fontsize=10)
    ax = axes[1]
    for ch in SENSORS:
        ax.loglog(dts, fr[f"f_err_{ch}"], "o-", label=f"frequency {ch}")
        ax.loglog(dts, fr[f"sigma_err_{ch}"], "s--", label=f"growth rate {ch}")
    ax.loglog(dts, fr["theory_f_err"], "k:", lw=2, label="frequency, trapezoidal theory")
    ax.loglog(dts, fr["theory_sigma_err"], "k-.", lw=1, label="growth rate, theory")
    ax.set_title(f"self-excited mode, k_s = {CASES['unstable']:.0e} "
                 f"({fr['lambda'][1] / (2 * np.pi):.2f} Hz)", fontsize=10)
    for ax in axes:
        ref_line = 0.5 * ax.get_ylim()[1] * (dts / dts[0]) ** 2
        ax.loglog(dts, ref_line, color="gray", lw=0.8, label="slope 2")
        ax.set_xlabel("dt (s)")
        ax.set_ylabel("relative error vs finest dt")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "convergence_dt.png", dpi=120)
    plt.close(fig)


def plot_quadrature(q: dict[str, Any], out: Path) -> None:
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.5))
    floor = 1e-17
    for i, (name, v) in enumerate(q["loads"].items()):
        c = f"C{i}"
        for ax, key in ((axes[0], "gauss"), (axes[1], "uniform")):
            if np.any(np.array(v[key]) > 0):  # all zero: the rule is not used at this state
                ax.semilogy(q[f"n_{key}"], np.maximum(v[key], floor), "o-", color=c,
                            label=name)
    axes[0].set_xlabel("n_gauss (n_uniform = 8192)")
    axes[1].set_xlabel("n_uniform (n_gauss = 512)")
    axes[0].set_title("Gauss-Legendre on the contact arc or the gap", fontsize=10)
    axes[1].set_title("uniform rule on the whole circle (full contact, or arc > half)",
                      fontsize=10)
    for ax in axes[:2]:
        ax.set_ylabel("relative seal load error vs (512, 8192)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6)
    tq = q["time"]
    labels = [f"{a}/{b}" for a, b in tq["pairs"]]
    err = np.array(tq["err"])
    x = np.arange(len(labels))
    axes[2].semilogy(x, np.maximum(err[:, 0], floor), "o-", label="max over run")
    axes[2].semilogy(x, np.maximum(err[:, 2], floor), "s--", label="RMS, last quarter")
    axes[2].set_xticks(x, labels)
    axes[2].set_xlabel("n_gauss / n_uniform")
    axes[2].set_title(f"response at 2#, 3#, k_s = {CASES['unstable']:.0e}, {tq['t_end']:g} s "
                      f"(vs {QUAD_REF_RUN[0]}/{QUAD_REF_RUN[1]})", fontsize=10)
    axes[2].grid(True, which="both", alpha=0.3)
    axes[2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "convergence_quadrature.png", dpi=120)
    plt.close(fig)


def plot_modes(m: dict[str, Any], out: Path) -> None:
    plt = _plt()
    res = m["rom"]
    n = res["counts"]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for case, c in (("stable", "tab:blue"), ("unstable", "tab:red")):
        ax.loglog(n, [e["max_freq_err"] for e in res["linear"][case]], "o-", color=c,
                  label=f"{case}: frequency")
        ax.loglog(n, [e["growth_err"] for e in res["linear"][case]], "s--", color=c,
                  label=f"{case}: growth rate")
        ax.loglog(n, [e["max_err"] for e in res["time"][case]], "^:", color=c,
                  label=f"{case}: amplitude (max)")
    ax.set_xlabel("retained normal modes n")
    ax.set_ylabel("relative error vs full model")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "convergence_modes.png", dpi=120)
    plt.close(fig)


def _fmt(v: list[float], f: str = "{:9.2e}") -> str:
    return " ".join(f.format(x) for x in v)


def report_dt(d: dict[str, Any]) -> None:
    dts = d["dts"]
    fo, fr = d["forced"], d["free"]
    print(f"\n1. time step (full model), finest dt = {dts[-1]:g} s")
    print(f"   dt (s)                          {_fmt(dts[:-1])}")
    print(f"   forced, k_s = 1e7, {d['t_forced']:g} s; wall s {_fmt(fo['wall_s'], '{:.1f}')}")
    print(f"   history max error               {_fmt(fo['max_err'])}   "
          f"orders {_fmt(fo['max_err_order'], '{:.2f}')}")
    print(f"   history max error from 0.05 s   {_fmt(fo['max_err_late'])}   "
          f"orders {_fmt(fo['max_err_late_order'], '{:.2f}')}")
    for ch in SENSORS:
        print(f"   RMS amplitude {ch} (last qu.)   {_fmt(fo[f'rms_err_{ch}'])}   "
              f"orders {_fmt(fo[f'rms_order_{ch}'], '{:.2f}')} "
              f"(RMS {fo[f'rms_{ch}'][-1]:.4g} m)")
    lam = fr["lambda"]
    print(f"   self-excited mode, k_s = 5e7, {d['t_free']:g} s: linear lambda = "
          f"{lam[0]:+.4f} 1/s, {lam[1] / (2 * np.pi):.4f} Hz; wall s "
          f"{_fmt(fr['wall_s'], '{:.1f}')}")
    for ch in SENSORS:
        print(f"   frequency {ch}                  {_fmt(fr[f'f_err_{ch}'])}   "
              f"orders {_fmt(fr[f'f_order_{ch}'], '{:.2f}')} "
              f"(f at finest {fr[f'f_{ch}'][-1]:.5f} Hz)")
        print(f"   growth rate {ch}                {_fmt(fr[f'sigma_err_{ch}'])}   "
              f"orders {_fmt(fr[f'sigma_order_{ch}'], '{:.2f}')} "
              f"(sigma at finest {fr[f'sigma_{ch}'][-1]:+.5f} 1/s)")
        print(f"   amplitude at t_end {ch}         {_fmt(fr[f'amp_err_{ch}'])}   "
              f"orders {_fmt(fr[f'amp_order_{ch}'], '{:.2f}')}")
    print(f"   frequency, trapezoidal theory   {_fmt(fr['theory_f_err'])}")
    print(f"   growth rate, theory             {_fmt(fr['theory_sigma_err'])}")


def report_quad(q: dict[str, Any]) -> None:
    print("\n2. seal quadrature: relative load error vs (n_gauss, n_uniform) = (512, 8192)")
    print(f"   {'state':<44} n_gauss {' '.join(f'{n:>7d}' for n in q['n_gauss'])}")
    for name, v in q["loads"].items():
        print(f"   {name:<44}         {_fmt(v['gauss'], '{:7.0e}')}")
    print(f"   {'state':<44} n_unif. {' '.join(f'{n:>7d}' for n in q['n_uniform'])}")
    for name, v in q["loads"].items():
        print(f"   {name:<44}         {_fmt(v['uniform'], '{:7.0e}')}   "
              f"default (24, 32): {v['default_err']:.1e}")
    tq = q["time"]
    print(f"   time response, k_s = 5e7, {tq['t_end']:g} s at dt {tq['dt']:g} s, contact loss "
          f"from t = {tq['contact_loss_from_s']} s; vs {QUAD_REF_RUN}:")
    for pair, e, w in zip(tq["pairs"], tq["err"], tq["wall_s"], strict=False):
        print(f"     n_gauss/n_uniform {pair[0]:>3}/{pair[1]:<3}: max {e[0]:.2e}, max from "
              f"0.05 s {e[1]:.2e}, RMS last quarter {e[2]:.2e}  ({w:.1f} s wall)")


def report_modes(m: dict[str, Any]) -> None:
    res = m["rom"]
    print("\n3. retained modes (rom_accuracy.py), max relative errors vs the full model")
    print(f"   n                {' '.join(f'{n:>9d}' for n in res['counts'])}")
    for case in CASES:
        print(f"   {case:<9} freq   {_fmt([e['max_freq_err'] for e in res['linear'][case]])}")
        print(f"   {case:<9} growth {_fmt([e['growth_err'] for e in res['linear'][case]])}")
        print(f"   {case:<9} amp    {_fmt([e['max_err'] for e in res['time'][case]])}")
    print("   fitted algebraic decay, error ~ n^-p: " + ", ".join(
        f"{k} p = {v:.1f}" for k, v in m["decay_exponent"].items()))
    print(f"   chosen default mode count: {res['chosen']}")


def blas_one_thread() -> Any:
    """One BLAS thread (small matrices: threads only cost on a shared 2-core machine)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - dev extra
        return contextlib.nullcontext()
    return threadpool_limits(1)


def run_studies(args: argparse.Namespace, dts: list[float]) -> dict[str, Any]:
    system = assemble()
    _sim(system, CASES["stable"], 2e-4, 1e-4, 1, unbalance=True)  # numba warm-up
    result: dict[str, Any] = {}
    if "dt" in args.only:
        t0 = time.perf_counter()
        result["dt"] = dt_study(system, dts, args.t_dt, args.t_dt)
        report_dt(result["dt"])
        print(f"   ({time.perf_counter() - t0:.0f} s)")
    if "quad" in args.only:
        t0 = time.perf_counter()
        result["quad"] = quadrature_study(system, args.t_quad, args.dt_quad)
        report_quad(result["quad"])
        print(f"   ({time.perf_counter() - t0:.0f} s)")
    if "modes" in args.only:
        result["modes"] = modes_study(args.out)
        report_modes(result["modes"])
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=("dt", "quad", "modes"), nargs="+",
                    default=["dt", "quad", "modes"], help="studies to run")
    ap.add_argument("--dts", type=float, nargs="+", default=list(DTS),
                    help="time steps, s, each half the previous")
    ap.add_argument("--finest", type=float, default=None,
                    help="append a finer step (e.g. 6.25e-6) as the reference")
    ap.add_argument("--t-dt", type=float, default=0.2, help="run length of the dt study, s")
    ap.add_argument("--t-quad", type=float, default=1.0,
                    help="run length of the quadrature time response, s")
    ap.add_argument("--dt-quad", type=float, default=1e-4, help="its time step, s")
    ap.add_argument("--out", type=Path, default=Path("out/convergence"), help="output folder")
    ap.add_argument("--no-plots", action="store_true")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    dts = sorted(args.dts, reverse=True) + ([args.finest] if args.finest else [])
    t_all = time.perf_counter()
    with blas_one_thread():
        result = run_studies(args, dts)
    result["wall_s"] = time.perf_counter() - t_all
    (args.out / "convergence.json").write_text(json.dumps(result, indent=1))
    if not args.no_plots:
        if "dt" in result:
            plot_dt(result["dt"], args.out)
        if "quad" in result:
            plot_quadrature(result["quad"], args.out)
        if "modes" in result:
            plot_modes(result["modes"], args.out)
    print(f"\nwrote {args.out}/convergence.json and plots; total {result['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
