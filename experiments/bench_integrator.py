"""Benchmark: Newmark throughput of the full and reduced models (seal on), and ROSS's Newmark.

Run: ``python experiments/bench_integrator.py [--t-end 0.05] [--dt 5e-5] [--modes 60]
[--no-ross] [--no-python]``.

Prints, measured in one run with one BLAS thread for every code: steps per wall second and
simulated seconds per wall second of the default engine model, full (244 DOF) and reduced,
with the inter-shaft seal and unbalance, through the numba engine and (for reference) the
Python engine, and linear (unbalance only); then, when ROSS is installed, the same FE model
stepped by ROSS's own Newmark (``Rotor.run_time_response(..., method="newmark")``) at the same
dt, linear (ROSS has no such seal), plus ROSS's ``utils.newmark`` on our 244-DOF lateral
matrices; the ratios reduced/ROSS and full/ROSS per step (target: reduced >= 20x ROSS at
<= 1% amplitude error against the full model); the reduced model's error against the full
one at supports 2# and 3#; and the difference between ROSS's and our linear response (a
check that both step the same model). No timing is asserted anywhere.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import importlib.util
import io
import json
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from dualrotor_gym.analysis.modal import rpm_to_rad_s
from dualrotor_gym.dynamics.excitation import ConstantSpeed, Unbalance
from dualrotor_gym.dynamics.integrate import simulate
from dualrotor_gym.dynamics.reduction import reduce_model
from dualrotor_gym.dynamics.results import SimulationResult
from dualrotor_gym.dynamics.seal import SealForce, SealParams
from dualrotor_gym.fe.assembly import RotorSystem, assemble
from dualrotor_gym.fe.spec import spec_from_dict

ROOT = Path(__file__).resolve().parents[1]
TOML = ROOT / "dualrotor_gym" / "data" / "default_engine.toml"
UNBALANCE = (Unbalance("LP", 33, 1e-4), Unbalance("HP", 17, 5e-5, phase=0.5))  # kg m
SUPPORTS = ("2#", "3#")


@contextlib.contextmanager
def one_blas_thread() -> Iterator[str]:
    """One BLAS thread for every code timed (threads only add overhead at these sizes)."""
    if importlib.util.find_spec("threadpoolctl") is None:
        yield "BLAS threads: library default (threadpoolctl not installed)"
        return
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        yield "BLAS threads: 1 (threadpoolctl)"


def timed(fn: Callable[[], Any], repeat: int = 1) -> tuple[Any, float]:
    """Result of ``fn()`` and its best wall time (s) over ``repeat`` runs (machine noise
    only ever adds time)."""
    best = float("inf")
    out = None
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return out, best


def row(name: str, n_dof: int, steps: int, wall: float, dt: float, note: str = "") -> float:
    """Print one timing line; returns steps per wall second."""
    rate = steps / wall
    print(f"  {name:<34s} {n_dof:4d} {1e6 * wall / steps:9.1f} {rate:9.0f} "
          f"{rate * dt:9.4f}  {note}")
    return rate


def amplitude_errors(full: SimulationResult, rom: SimulationResult) -> None:
    """Reduced vs full at the supports: whole-history error and steady orbit amplitude."""
    for s in SUPPORTS:
        half = full.t >= 0.5 * full.t[-1]
        amp = []
        for r in (full, rom):
            x, y = r.channel(f"{s}.x"), r.channel(f"{s}.y")
            amp.append(float(np.max(np.hypot(x[half], y[half]))))
        err = max(float(np.max(np.abs(full.channel(f"{s}.{c}") - rom.channel(f"{s}.{c}"))))
                  / float(np.max(np.abs(full.channel(f"{s}.{c}")))) for c in "xy")
        print(f"  {s}: orbit amplitude (last half) full {amp[0]:.4g} m, reduced {amp[1]:.4g} m,"
              f" error {abs(amp[1] - amp[0]) / amp[0]:.2e}; max |x, y error| / peak {err:.2e}")


# ----------------------------------------------------------------------------- ROSS
def ross_same_model(rs: Any, system: RotorSystem, w_lp: float, w_hp: float
                    ) -> tuple[Any, dict[str, Any], list[str]]:
    """The default model as a ROSS CoAxialRotor, plus the matrices that make ROSS integrate
    our equation of motion, and notes on what had to be adapted.

    The rotor dict is ``experiments/default_model/geometry.py::build()`` at the calibrated
    tuning of the TOML header (``# Calibrated: {...}``), converted by ``tests/ross_models``.
    """
    sys.path.insert(0, str(ROOT / "tests"))
    sys.path.insert(0, str(ROOT / "experiments" / "default_model"))
    from geometry import Tuning, build
    from ross_models import ross_lateral_matrices, to_ross

    line = next(ln for ln in TOML.read_text().splitlines() if ln.startswith("# Calibrated: "))
    doc = build(Tuning(**json.loads(line.removeprefix("# Calibrated: "))))
    spec = spec_from_dict(doc)
    ours = RotorSystem.from_spec(spec)
    same = max(float(np.max(np.abs(getattr(ours, k) - getattr(system, k))))
               / float(np.max(np.abs(getattr(system, k)))) for k in ("M", "K", "C"))
    notes = [f"geometry.build(calibrated tuning) vs the shipped TOML: max rel. matrix "
             f"difference {same:.1e}"]
    alpha, beta, scope = spec.alpha, spec.beta, spec.damping_scope
    doc["damping"] = {"alpha": 0.0, "beta": 0.0, "scope": "shaft"}
    rotor = to_ross(rs, spec_from_dict(doc))  # bearings' damping only
    C = rotor.C(0) + alpha * rotor.M(0) + beta * rotor.K(0)
    if scope != "global":
        rotor, C = to_ross(rs, spec), None
    notes.append("damping passed as C = alpha M + beta K + C_bearings (our 'global' Rayleigh;"
                 " ROSS's own acts on shaft elements only)" if C is not None else
                 "damping: ROSS's own (shaft-element Rayleigh, as the spec)")
    G = rotor.G().copy()
    hp = np.arange(6 * sum(len(r.elements) + 1 for r in spec.rotors[:1]), rotor.ndof)
    G[np.ix_(hp, hp)] *= w_hp / w_lp  # no element couples the shafts gyroscopically
    notes.append("ROSS's CoAxialRotor spins both shafts at one speed: G passed with the HP "
                 "block scaled by wH/wL (run at wL)")
    kw: dict[str, Any] = {"G": G} if C is None else {"G": G, "C": C}
    lat = ross_lateral_matrices(rotor)
    lat_idx = np.ix_(_lateral(rotor.ndof), _lateral(rotor.ndof))
    mine = {"M": system.M, "K": system.K, "C": system.C,
            "G": system.G["LP"] + (w_hp / w_lp) * system.G["HP"]}
    theirs = {"M": lat["M"], "K": lat["K"], "C": (C if C is not None else rotor.C(0))[lat_idx],
              "G": G[lat_idx]}
    diff = ", ".join(f"{k} {np.max(np.abs(theirs[k] - mine[k])) / np.max(np.abs(mine[k])):.1e}"
                     for k in mine)
    notes.append(f"ROSS lateral matrices vs ours, max rel. difference: {diff}")
    return rotor, kw, notes


def _lateral(ndof: int) -> np.ndarray:
    return (6 * np.arange(ndof // 6)[:, None] + np.array([0, 1, 3, 4])).ravel()


def unbalance_forces(system: RotorSystem, t: np.ndarray, w: tuple[float, float],
                     n_node_dof: int, n_dof: int) -> np.ndarray:
    """Our unbalance loads at times t (constant speeds), as an (n_t, n_dof) array."""
    F = np.zeros((t.size, n_dof))
    for u in UNBALANCE:
        node = system.dof(u.rotor, u.node, "x") // 4
        wk = w[0] if u.rotor == "LP" else w[1]
        F[:, n_node_dof * node] += u.magnitude * wk**2 * np.cos(wk * t + u.phase)
        F[:, n_node_dof * node + 1] += u.magnitude * wk**2 * np.sin(wk * t + u.phase)
    return F


def run_ross(system: RotorSystem, w: tuple[float, float], steps: int, dt: float,
             linear_full: SimulationResult, repeat: int) -> tuple[dict[str, float], list[str]]:
    """Time ROSS's Newmark on the same model; returns steps/s of each ROSS variant, notes."""
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        import ross as rs  # prints REFPROP noise
        from ross.utils import newmark
    rotor, kw, notes = ross_same_model(rs, system, *w)
    t = np.arange(steps + 1) * dt
    F = unbalance_forces(system, t, w, 6, rotor.ndof)
    quiet = contextlib.redirect_stdout(io.StringIO())  # "Running direct method"
    with quiet:  # JIT warm-up of ROSS's numba Newton step (not cached by ROSS)
        rotor.run_time_response(w[0], F[:4], t[:4], method="newmark", **kw)
    with contextlib.redirect_stdout(io.StringIO()):
        res, wall = timed(lambda: rotor.run_time_response(w[0], F, t, method="newmark", **kw),
                          repeat)
    rates = {"ross": row("ROSS run_time_response, newmark", rotor.ndof, steps, wall, dt,
                         "linear (no seal in ROSS)")}
    # ROSS's Newmark loop on our own lateral matrices: the same algorithm at our DOF count
    M, K, D = system.M, system.K, system.damping(*w)
    F_lat = unbalance_forces(system, t, w, 4, system.n_dof)
    newmark(lambda step, **_: (M, D, K, F_lat[step]), t[:4], system.n_dof)  # JIT warm-up
    y, wall = timed(lambda: newmark(lambda step, **_: (M, D, K, F_lat[step]), t, system.n_dof),
                    repeat)
    rates["ross_lat"] = row("ROSS utils.newmark, our matrices", system.n_dof, steps, wall, dt,
                            "linear")
    rest = newmark_from_rest(M, D, K, F_lat, dt)
    for s in SUPPORTS:
        ix, _ = system.bearing_dofs(s)
        ours = linear_full.channel(f"{s}.x")
        peak = float(np.max(np.abs(ours)))
        r_ross = res.yout[:, 6 * (ix // 4)]
        notes.append(
            f"{s}.x linear response, max |difference| / peak: ROSS run_time_response vs ours "
            f"{np.max(np.abs(r_ross - ours)) / peak:.1e} (ROSS starts from zero acceleration, "
            f"ours from the consistent a0 = M^-1 F(0)); vs our matrices stepped from zero "
            f"acceleration: run_time_response {np.max(np.abs(r_ross - rest[:, ix])) / peak:.1e}"
            f", utils.newmark {np.max(np.abs(y[:, ix] - rest[:, ix])) / peak:.1e}")
    return rates, notes


def newmark_from_rest(M: np.ndarray, D: np.ndarray, K: np.ndarray, F: np.ndarray, dt: float
                      ) -> np.ndarray:
    """Linear average-acceleration Newmark from rest with zero initial acceleration (ROSS's
    start), in displacement form with one LU: the reference for ROSS's histories (m)."""
    import scipy.linalg as sla

    c0, c1 = 4.0 / dt**2, 2.0 / dt
    lu = sla.lu_factor(c0 * M + c1 * D + K)
    q, v, a = np.zeros(M.shape[0]), np.zeros(M.shape[0]), np.zeros(M.shape[0])
    out = [q]
    for f in F[1:]:
        q_new = sla.lu_solve(lu, f + M @ (c0 * q + 2.0 * c1 * v + a) + D @ (c1 * q + v))
        v_new = c1 * (q_new - q) - v
        a = c0 * (q_new - q) - 2.0 * c1 * v - a
        q, v = q_new, v_new
        out.append(q)
    return np.array(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=0.05, help="simulated time, s")
    ap.add_argument("--dt", type=float, default=5e-5, help="time step, s")
    ap.add_argument("--modes", type=int, default=60, help="retained modes of the ROM")
    ap.add_argument("--k-s", type=float, default=1e7, help="seal axial stiffness, N/m")
    ap.add_argument("--no-ross", action="store_true", help="skip the ROSS comparison")
    ap.add_argument("--no-python", action="store_true", help="skip the Python engine")
    ap.add_argument("--repeat", type=int, default=3, help="runs per timing (best kept)")
    ap.add_argument("--no-waterfall", action="store_true", help="skip the waterfall timing")
    args = ap.parse_args()
    if not args.no_waterfall:
        time_waterfall(args.k_s)
    system = assemble()
    w = (rpm_to_rad_s(system.spec.lp_rpm), rpm_to_rad_s(system.spec.hp_rpm))
    speed = ConstantSpeed(*w)
    seal = SealForce(SealParams(k_s=args.k_s, N0=50.0, mu=0.3, r_s=0.04), system.seal_dofs())
    rom, t_build = timed(lambda: reduce_model(system, args.modes))
    steps = round(args.t_end / args.dt)
    with one_blas_thread() as threads:
        print(f"default model, seal k_s = {args.k_s:.3g} N/m, N0 = 50 N, mu = 0.3, "
              f"r_s = 0.04 m; {steps} steps of {args.dt:g} s; LP {w[0]:.1f}, HP {w[1]:.1f} "
              f"rad/s; {threads}")
        _, t_jit = timed(lambda: [simulate(m, speed, 2 * args.dt, args.dt, forces=f)
                                  for m in (system, rom) for f in ([seal], [])])
        print(f"numba kernel compile or cache load {t_jit:.2f} s (once); reduced basis "
              f"({rom.n_dof} DOF, {args.modes} modes) built in {t_build:.2f} s; not timed below")
        print(f"  {'engine, model':<34s} {'DOF':>4s} {'us/step':>9s} {'steps/s':>9s} "
              f"{'sim s/s':>9s}  status")
        rate: dict[str, float] = {}
        res: dict[str, SimulationResult] = {}
        cases = [("numba", "full", system, [seal]), ("numba", "reduced", rom, [seal]),
                 ("numba", "full", system, []), ("numba", "reduced", rom, [])]
        if not args.no_python:
            cases += [("python", "full", system, [seal]), ("python", "reduced", rom, [seal])]
        for eng, name, model, forces in cases:
            r, wall = timed(functools.partial(simulate, model, speed, args.t_end, args.dt,
                                              unbalance=UNBALANCE, forces=forces, engine=eng),
                            args.repeat)
            key = f"{eng}, {name}" + (" + seal" if forces else ", linear")
            rate[key] = row(key, model.n_dof, steps, wall, args.dt, r.status)
            res[key] = r
        ross: dict[str, float] = {}
        notes: list[str] = []
        why_not = None
        if args.no_ross:
            why_not = "skipped (--no-ross)"
        elif importlib.util.find_spec("ross") is None:
            why_not = "ROSS (ross-rotordynamics) is not installed"
        else:
            ross, notes = run_ross(system, w, steps, args.dt, res["numba, full, linear"],
                                   args.repeat)
    print("reduced model vs full (numba, with the seal):")
    amplitude_errors(res["numba, full + seal"], res["numba, reduced + seal"])
    if why_not is not None:
        print(f"no ROSS comparison: {why_not}")
        return
    print("per-step ratios against ROSS run_time_response (ROSS linear, ours with the seal "
          "unless marked linear; target reduced >= 20x):")
    for key, r in rate.items():
        print(f"  {key:<26s} {r / ross['ross']:7.1f}x ROSS run_time_response   "
              f"{r / ross['ross_lat']:7.1f}x ROSS utils.newmark on our matrices")
    print("notes on the ROSS comparison:")
    for n in [*notes,
              "ROSS has no inter-shaft seal: ROSS runs are linear (unbalance only) while ours "
              "are timed with the seal (2 Newton iterations, i.e. 2 seal Jacobians, per step, "
              "plus the recorded seal load) and linear",
              "ROSS models 6 DOF per node (axial and torsional DOFs too: 366 DOF, unexcited); "
              "its Newmark solves the dense effective matrix anew (LU, la.solve) in every "
              "Newton iteration of every step (here 1 per step: linear, absolute residual "
              "tol 1e-6 N); ours factorizes once per run at constant speed. The utils.newmark "
              "row runs ROSS's algorithm on our 244-DOF lateral matrices (like for like in "
              "size)",
              "ROSS's first call compiles its numba Newton step (excluded: warm-up run)"]:
        print(f"  - {n}")


def time_waterfall(k_s: float) -> None:
    """The issue's target: a 40-speed waterfall (defaults of ``waterfall``: reduced model,
    0.2 s settling + 0.2 s window at dt = 1e-4 s) in under 60 s on 2 cores."""
    from dualrotor_gym.analysis.waterfall import waterfall

    speeds = np.linspace(rpm_to_rad_s(1000.0), rpm_to_rad_s(11000.0), 40)
    seal = SealParams(k_s=k_s, N0=50.0, mu=0.3, r_s=0.04)
    t0 = time.perf_counter()
    w = waterfall(None, speeds, seal=seal, unbalance=[Unbalance("LP", 1, 1e-4)], n_jobs=2)
    wall = time.perf_counter() - t0
    print(f"40-speed waterfall (reduced model, seal k_s = {k_s:.3g} N/m, 2 processes, "
          f"0.4 s per speed at dt 1e-4 s): {wall:.1f} s wall (target < 60 s); "
          f"statuses {sorted(set(w.statuses))}")


if __name__ == "__main__":
    main()
