"""Reduced-order model accuracy against the full model, and the default mode count.

Run from the repository root::

    python experiments/convergence/rom_accuracy.py                 # ~10 s (1 min pure Python)
    python experiments/convergence/rom_accuracy.py --counts 10 20 40 60 --dt 5e-5
    python experiments/convergence/rom_accuracy.py --t-stable 3 --dt 5e-5       # longer

Default engine model (``assemble()``) at the operating point (LP 10,780 rpm, HP 14,000
rpm), seal ``SealParams(k_s, N0=50, mu=0.3, r_s=0.04)``, unbalance ``LP node 1, 1e-4 kg m``
and ``HP node 17, 4e-5 kg m``; a stable case (``k_s = 1e7``) and an unstable one
(``k_s = 5e7``, compared over its growing phase, before contact loss limits it). For each
count of retained normal modes ``n`` (:func:`dualrotor_gym.dynamics.reduction.reduce_model`,
plus its static correction at the supports and the seal):

(a) frequency error of the lowest ``--n-freq`` damped modes of the linearised
    seal-coupled system (``stability.with_seal``), reduced by the same Galerkin projection
    ``T' (K + K_s) T`` etc. as the ROM, against the full system (each full mode matched
    to the nearest reduced eigenvalue);
(b) relative error of the growth rate ``Re(lambda)`` of the least stable mode;
(c) time-domain error of the nonlinear seal + unbalance response at supports 2# and 3#
    (x and y): ``max |x_full - x_rom| / max |x_full|`` over the run ("amp max"), the same
    from 0.05 s on ("max late": without the start transient of the suddenly applied
    unbalance, whose high modes the ROM truncates), and the RMS of the difference over the
    last quarter over the RMS of ``x_full`` there; both models are integrated with the same
    ``dt``, so this is the reduction's error alone.

It prints a table, writes ``rom_accuracy.png`` (errors vs n), ``rom_unstable_history.png``
and ``rom_accuracy.json`` (read by ``convergence.py``) to ``--out``, and picks the default
mode count: the smallest count tested whose frequency error <= 1e-4 (relative), growth-rate
error <= 1 % and both amplitude errors <= 1 %, in both cases.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from dualrotor_gym.analysis.modal import modal_analysis, rpm_to_rad_s
from dualrotor_gym.analysis.stability import with_seal
from dualrotor_gym.dynamics.excitation import ConstantSpeed, Unbalance
from dualrotor_gym.dynamics.integrate import simulate
from dualrotor_gym.dynamics.reduction import reduce_model
from dualrotor_gym.dynamics.results import SimulationResult
from dualrotor_gym.dynamics.seal import SealForce, SealParams
from dualrotor_gym.fe.assembly import RotorSystem, assemble

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

LP_RPM, HP_RPM = 10780.0, 14000.0
CASES = {"stable": 1e7, "unstable": 5e7}  # seal k_s, N/m
UNBALANCE = (Unbalance("LP", 1, 1e-4), Unbalance("HP", 17, 4e-5))
CHANNELS = ("2#.x", "2#.y", "3#.x", "3#.y")
DEFAULT_COUNTS = (10, 20, 30, 40, 50, 60, 70, 80)
# selection criteria (the issue's): relative frequency error, relative growth-rate error,
# relative amplitude error (max over the run and RMS over the last quarter)
FREQ_TOL, GROWTH_TOL, AMP_TOL = 1e-4, 1e-2, 1e-2
N_STABILITY = 40  # the least stable mode is sought among the lowest 40 (as stability_map)
# the unbalance is applied suddenly at t = 0: its start transient excites high modes that the
# ROM truncates; errors are also reported from this time on
STARTUP = 0.05  # s


def seal_params(k_s: float) -> SealParams:
    """The seal of the study at stiffness ``k_s`` (N/m)."""
    return SealParams(k_s=k_s, N0=50.0, mu=0.3, r_s=0.04)


def operating_speeds() -> tuple[float, float]:
    """(wL, wH) at the operating point, rad/s."""
    return rpm_to_rad_s(LP_RPM), rpm_to_rad_s(HP_RPM)


def damped_eigenvalues(M: Array, K: Array, D: Array) -> CArray:
    """Eigenvalues with ``Im > 0`` of ``M q'' + D q' + K q = 0``, sorted by ``Im``."""
    n = M.shape[0]
    cho = sla.cho_factor(M)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -sla.cho_solve(cho, K)
    a[n:, n:] = -sla.cho_solve(cho, D)
    lam = sla.eigvals(a)
    lam = lam[lam.imag > 1e-6 * np.abs(lam)]
    return np.asarray(lam[np.argsort(lam.imag)], dtype=np.complex128)


@dataclass
class LinearErrors:
    """Errors of the linearised seal-coupled ROM at one mode count (one case)."""

    n_modes: int
    n_dof: int
    freq_err: list[float]  # relative, per full mode (lowest n_freq)
    max_freq_err: float
    worst_mode_hz: float  # full mode with the largest frequency error
    sigma_full: float  # Re(lambda) of the least stable full mode, 1/s
    sigma_rom: float  # Re(lambda) of the reduced eigenvalue matched to it, 1/s
    growth_err: float  # |sigma_rom - sigma_full| / |sigma_full|
    least_stable_hz: float
    same_least_stable: bool  # the ROM's own least stable mode is the matched one


def full_linear(system: RotorSystem, k_s: float) -> tuple[RotorSystem, CArray]:
    """The full seal-coupled linear system and its damped eigenvalues (package modal)."""
    wl, wh = operating_speeds()
    coupled = with_seal(system, wl, wh, seal_params(k_s))
    return coupled, modal_analysis(coupled, wl, wh).eigenvalues


def linear_errors(system: RotorSystem, coupled: RotorSystem, lam_full: CArray, n_modes: int,
                  n_freq: int = 14) -> LinearErrors:
    """Errors (a) and (b) of the ``n_modes`` ROM of the seal-coupled system."""
    wl, wh = operating_speeds()
    rom = reduce_model(system, n_modes)
    T = rom.T
    lam_rom = damped_eigenvalues(T.T @ coupled.M @ T, T.T @ coupled.K @ T,
                                 T.T @ coupled.damping(wl, wh) @ T)
    # match each full mode to the nearest reduced eigenvalue (relative distance)
    ref = lam_full[:n_freq]
    match = np.array([int(np.argmin(np.abs(lam_rom - lf))) for lf in ref])
    if np.unique(match).size < match.size:  # two full modes on one ROM mode: by order
        match = np.arange(min(n_freq, lam_rom.size))
    f_err = np.abs(lam_rom[match].imag - ref.imag) / ref.imag
    low = lam_full[:N_STABILITY]
    i_ls = int(np.argmax(low.real))
    j = int(np.argmin(np.abs(lam_rom - low[i_ls])))
    cut = 1.05 * low[-1].imag
    rom_low = np.flatnonzero(lam_rom.imag <= cut)
    j_own = int(rom_low[np.argmax(lam_rom[rom_low].real)])
    return LinearErrors(
        n_modes=n_modes, n_dof=rom.n_dof, freq_err=[float(e) for e in f_err],
        max_freq_err=float(f_err.max()), worst_mode_hz=float(ref[np.argmax(f_err)].imag
                                                             / (2 * np.pi)),
        sigma_full=float(low[i_ls].real), sigma_rom=float(lam_rom[j].real),
        growth_err=float(abs(lam_rom[j].real - low[i_ls].real) / abs(low[i_ls].real)),
        least_stable_hz=float(low[i_ls].imag / (2 * np.pi)), same_least_stable=j_own == j)


def run(model: Any, k_s: float, t_end: float, dt: float, divergence_limit: float
        ) -> tuple[SimulationResult, float]:
    """One nonlinear seal + unbalance run of ``model`` (full or reduced), and its wall time."""
    system = model if isinstance(model, RotorSystem) else model.system
    seal = SealForce(seal_params(k_s), system.seal_dofs())
    t0 = time.perf_counter()
    res = simulate(model, ConstantSpeed(*operating_speeds()), t_end, dt, unbalance=UNBALANCE,
                   forces=[seal], divergence_limit=divergence_limit)
    return res, time.perf_counter() - t0


def history_errors(ref: SimulationResult, other: SimulationResult, t_from: float = STARTUP,
                   channels: tuple[str, ...] = CHANNELS) -> tuple[float, float, float]:
    """Relative errors of ``other`` against ``ref``, the largest over ``channels``:
    ``max|d| / max|x_ref|`` over the run, the same from ``t_from`` on, and
    ``RMS(d) / RMS(x_ref)`` over the last quarter (``d = x_ref - x_other``).

    Infinite when the runs do not cover the same instants (one of them stopped early).
    """
    if other.t.size != ref.t.size:
        return float("inf"), float("inf"), float("inf")
    n = ref.t.size
    tail = slice(n - n // 4, n)
    late = ref.t >= t_from
    e_max, e_late, e_rms = 0.0, 0.0, 0.0
    for ch in channels:
        a, b = ref.channel(ch), other.channel(ch)
        d = a - b
        e_max = max(e_max, float(np.max(np.abs(d)) / np.max(np.abs(a))))
        e_late = max(e_late, float(np.max(np.abs(d[late])) / np.max(np.abs(a[late]))))
        e_rms = max(e_rms, float(np.sqrt(np.mean(d[tail] ** 2) / np.mean(a[tail] ** 2))))
    return e_max, e_late, e_rms


@dataclass
class TimeErrors:
    """Errors (c) of the ROM at one mode count (one case)."""

    n_modes: int
    max_err: float
    max_err_after_startup: float  # the same from STARTUP s on (without the start transient)
    rms_err_last_quarter: float
    status: str
    wall_s: float


def choose(counts: list[int], lin: dict[str, list[LinearErrors]],
           tim: dict[str, list[TimeErrors]]) -> tuple[int | None, list[str]]:
    """Smallest count meeting every criterion in every case, with one line per count."""
    lines, chosen = [], None
    for i, n in enumerate(counts):
        fails = []
        for case in CASES:
            le, te = lin[case][i], tim[case][i]
            if le.max_freq_err > FREQ_TOL:
                fails.append(f"{case}: frequency error {le.max_freq_err:.1e} > {FREQ_TOL:g} "
                             f"(at {le.worst_mode_hz:.1f} Hz)")
            if le.growth_err > GROWTH_TOL:
                fails.append(f"{case}: growth-rate error {le.growth_err:.1e} > {GROWTH_TOL:g}")
            if te.max_err > AMP_TOL or te.rms_err_last_quarter > AMP_TOL:
                fails.append(f"{case}: amplitude error {te.max_err:.1e} / RMS "
                             f"{te.rms_err_last_quarter:.1e} > {AMP_TOL:g}")
        lines.append(f"  n = {n:3d}: " + ("meets every criterion" if not fails
                                            else "; ".join(fails)))
        if not fails and chosen is None:
            chosen = n
    return chosen, lines


def plot(counts: list[int], lin: dict[str, list[LinearErrors]],
         tim: dict[str, list[TimeErrors]], chosen: int | None, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    colors = {"stable": "tab:blue", "unstable": "tab:red"}
    for case in CASES:
        c = colors[case]
        axes[0].semilogy(counts, [e.max_freq_err for e in lin[case]], "o-", color=c,
                         label=f"{case} (k_s = {CASES[case]:.0e})")
        axes[1].semilogy(counts, [e.growth_err for e in lin[case]], "o-", color=c,
                         label=case)
        axes[2].semilogy(counts, [e.max_err for e in tim[case]], "o-", color=c,
                         label=f"{case}: max over run")
        axes[2].semilogy(counts, [e.max_err_after_startup for e in tim[case]], "^:",
                         color=c, label=f"{case}: max from {STARTUP:g} s")
        axes[2].semilogy(counts, [e.rms_err_last_quarter for e in tim[case]], "s--", color=c,
                         label=f"{case}: RMS, last quarter")
    titles = (f"(a) max rel. frequency error, lowest {len(lin['stable'][0].freq_err)} modes",
              "(b) rel. growth-rate error, least stable mode",
              "(c) rel. amplitude error at 2#, 3# (nonlinear runs)")
    for ax, tol, title in zip(axes, (FREQ_TOL, GROWTH_TOL, AMP_TOL), titles, strict=True):
        ax.axhline(tol, color="k", lw=0.8, ls=":", label="criterion")
        if chosen is not None:
            ax.axvline(chosen, color="tab:green", lw=1.0, label=f"chosen n = {chosen}")
        ax.set_xlabel("retained normal modes n")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "rom_accuracy.png", dpi=120)
    plt.close(fig)


def plot_history(full: SimulationResult, rom: SimulationResult, n: int, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for ax, ch in zip(axes, ("2#.x", "3#.x"), strict=True):
        a, b = full.channel(ch), rom.channel(ch)
        ax.plot(full.t, a * 1e6, color="k", lw=0.6, label="full")
        ax.plot(rom.t, b * 1e6, color="tab:orange", lw=0.6, ls="--", label=f"ROM n = {n}")
        ax.plot(full.t, (a - b) * 1e6 * 100, color="tab:red", lw=0.6,
                label="100 x (full - ROM)")
        ax.set_ylabel(f"{ch} (um)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
    axes[0].set_title(f"unstable case (k_s = {CASES['unstable']:.0e} N/m): growing phase")
    axes[1].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(out / "rom_unstable_history.png", dpi=120)
    plt.close(fig)


def study(counts: list[int], dt: float, t_end: dict[str, float], divergence_limit: float,
          n_freq: int, verbose: bool = True) -> dict[str, Any]:
    """Run (a)-(c) for every count and both cases; return everything as plain data."""
    system = assemble()
    lin: dict[str, list[LinearErrors]] = {}
    tim: dict[str, list[TimeErrors]] = {}
    full_info: dict[str, dict[str, Any]] = {}
    histories: dict[int, SimulationResult] = {}
    full_unstable: SimulationResult | None = None
    run(system, CASES["stable"], 2 * dt, dt, divergence_limit)  # numba warm-up
    for case, k_s in CASES.items():
        coupled, lam_full = full_linear(system, k_s)
        lin[case] = [linear_errors(system, coupled, lam_full, n, n_freq) for n in counts]
        full, t_full = run(system, k_s, t_end[case], dt, divergence_limit)
        if verbose:
            print(f"{case}: full run {t_end[case]:g} s in {t_full:.1f} s, status {full.status} "
                  f"{full.message}")
        peak = max(float(np.max(np.abs(full.channel(ch)))) for ch in CHANNELS)
        full_info[case] = {"k_s": k_s, "status": full.status, "wall_s": t_full,
                           "t_end": t_end[case], "peak_m": peak,
                           "sigma": lin[case][0].sigma_full,
                           "least_stable_hz": lin[case][0].least_stable_hz,
                           "freq_hz": [float(v) for v in lam_full[:n_freq].imag / (2 * np.pi)]}
        tim[case] = []
        for n in counts:
            rom, t_rom = run(reduce_model(system, n), k_s, t_end[case], dt, divergence_limit)
            e_max, e_late, e_rms = history_errors(full, rom)
            tim[case].append(TimeErrors(n, e_max, e_late, e_rms, rom.status, t_rom))
            if case == "unstable":
                histories[n] = rom
        if case == "unstable":
            full_unstable = full
    chosen, reasons = choose(counts, lin, tim)
    return {"counts": counts, "dt": dt, "t_end": t_end, "divergence_limit": divergence_limit,
            "criteria": {"freq": FREQ_TOL, "growth": GROWTH_TOL, "amplitude": AMP_TOL},
            "full": full_info, "linear": {c: [asdict(e) for e in v] for c, v in lin.items()},
            "time": {c: [asdict(e) for e in v] for c, v in tim.items()},
            "chosen": chosen, "reasons": reasons,
            "_objects": (lin, tim, full_unstable, histories)}


def print_table(res: dict[str, Any]) -> None:
    lin, tim, _, _ = res["_objects"]
    for case in CASES:
        fi = res["full"][case]
        print(f"\n{case} case: k_s = {fi['k_s']:.0e} N/m; least stable mode "
              f"{fi['least_stable_hz']:.2f} Hz, Re(lambda) = {fi['sigma']:+.4f} 1/s; full run "
              f"{fi['t_end']:g} s ({fi['status']}, peak {fi['peak_m']:.3g} m, "
              f"{fi['wall_s']:.1f} s wall)")
        print(f"{'n':>4} {'r':>4} {'max f err':>10} {'at (Hz)':>8} {'sigma_rom':>10} "
              f"{'sigma err':>10} {'amp max':>9} {'max late':>9} {'amp RMS':>9} {'status':>8} "
              f"{'wall s':>7}")
        for le, te in zip(lin[case], tim[case], strict=True):
            flag = "" if le.same_least_stable else " (ROM's least stable differs)"
            print(f"{le.n_modes:>4} {le.n_dof:>4} {le.max_freq_err:>10.2e} "
                  f"{le.worst_mode_hz:>8.1f} {le.sigma_rom:>+10.4f} {le.growth_err:>10.2e} "
                  f"{te.max_err:>9.2e} {te.max_err_after_startup:>9.2e} "
                  f"{te.rms_err_last_quarter:>9.2e} {te.status:>8} "
                  f"{te.wall_s:>7.1f}{flag}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", type=int, nargs="+", default=list(DEFAULT_COUNTS),
                    help="retained normal mode counts to test")
    ap.add_argument("--dt", type=float, default=1e-4, help="time step of both models, s")
    ap.add_argument("--t-stable", type=float, default=1.0, help="stable run length, s")
    ap.add_argument("--t-unstable", type=float, default=0.5,
                    help="unstable run length, s (growing phase: contact stays full to "
                         "about 0.55 s)")
    ap.add_argument("--divergence-limit", type=float, default=1e-3,
                    help="largest translation before a run counts as diverged, m")
    ap.add_argument("--n-freq", type=int, default=14, help="lowest damped modes compared")
    ap.add_argument("--out", type=Path, default=Path("out/convergence"), help="output folder")
    ap.add_argument("--no-plots", action="store_true")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    try:
        from threadpoolctl import threadpool_limits

        limit: Any = threadpool_limits(1)  # small matrices: BLAS threads only cost on 2 cores
    except ImportError:  # pragma: no cover - dev extra
        limit = contextlib.nullcontext()
    with limit:
        res = study(sorted(args.counts), args.dt,
                    {"stable": args.t_stable, "unstable": args.t_unstable},
                    args.divergence_limit, args.n_freq)
    print_table(res)
    print(f"\ncriteria: frequency error <= {FREQ_TOL:g}, growth-rate error <= {GROWTH_TOL:g}, "
          f"amplitude error (max and RMS) <= {AMP_TOL:g}, in both cases")
    print("\n".join(res["reasons"]))
    chosen = res["chosen"]
    if chosen is None:
        print("no tested count meets every criterion: test larger counts")
    else:
        print(f"default mode count: n_modes = {chosen} (the smallest count tested that meets "
              "every criterion)")
    lin, tim, full_u, hist = res.pop("_objects")
    res["wall_s"] = time.perf_counter() - t0
    (args.out / "rom_accuracy.json").write_text(json.dumps(res, indent=1))
    if not args.no_plots:
        plot(res["counts"], lin, tim, chosen, args.out)
        n_show = chosen if chosen is not None else res["counts"][-1]
        if full_u is not None:
            plot_history(full_u, hist[n_show], n_show, args.out)
    print(f"wrote {args.out}/rom_accuracy.json and plots; total {res['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
