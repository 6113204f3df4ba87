"""Command-line interface: ``dualrotor-gym SUBCOMMAND ...`` (parsing and printing only).

Subcommands
-----------
demo      the main job: modal summary and Campbell diagram of the default engine model
modal     damped modes at one operating point (``--json`` for the machine contract)
campbell  Campbell diagram along the operating speed ratio (PNG and/or ``--json``)
simulate  time response with seal and unbalance (``--json`` for the machine contract)
waterfall steady-state spectra over a speed sweep along the speed ratio (PNG, ``--json``)
stability linear seal stability over a k_s x mu grid: growth rates and boundary
evaluate  an agent (zero, velocity, static, lqr, lqg, ppo[:PATH]) on an env with the
          published evaluation protocol (``agents.evaluate``; needs the repository's
          ``agents``)
train     a PPO policy (``agents.train_ppo``, tuned defaults per env)

Speeds are given in rpm here (the user-facing unit); the model works in rad/s. Seal
parameters not given as options come from the rotor file's ``[seal]`` table, else from
``SEAL_DEFAULTS``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from dualrotor_gym.analysis.campbell import CampbellResult, campbell, mode_labels
from dualrotor_gym.analysis.modal import modal_analysis, rpm_to_rad_s
from dualrotor_gym.errors import ParameterError, SpecError
from dualrotor_gym.fe.assembly import RotorSystem, assemble
from dualrotor_gym.fe.spec import DEFAULT_SEAL_RADIUS, RotorSystemSpec

if TYPE_CHECKING:
    from dualrotor_gym.dynamics.excitation import Unbalance
    from dualrotor_gym.dynamics.seal import SealParams


def _system(spec: str | None) -> RotorSystem:
    return assemble(spec)


def _positive_int(text: str) -> int:
    v = int(text)
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text}")
    return v


def _nonneg_int(text: str) -> int:
    v = int(text)
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text}")
    return v


def _nonneg_float(text: str) -> float:
    v = float(text)
    if not np.isfinite(v) or v < 0:
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text}")
    return v


def _run_campbell(system: RotorSystem, lp_rpm_max: float | None, n_speeds: int, n_modes: int,
                  progress: bool) -> CampbellResult:
    top = lp_rpm_max if lp_rpm_max is not None else 1.2 * (system.spec.lp_rpm or 10000.0)
    if top <= 0:
        raise ParameterError(f"--lp-rpm-max must be > 0, got {top}")
    speeds = np.linspace(0.0, rpm_to_rad_s(top), n_speeds)
    return campbell(system, speeds, n_modes=n_modes, progress=progress)


def _save(fig: Any, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)


def cmd_modal(args: argparse.Namespace) -> int:
    system = _system(args.spec)
    lp = system.spec.lp_rpm if args.lp_rpm is None else args.lp_rpm
    hp = system.spec.hp_rpm if args.hp_rpm is None else args.hp_rpm
    m = modal_analysis(system, rpm_to_rad_s(lp), rpm_to_rad_s(hp), n_modes=args.n_modes)
    if args.json:
        print(json.dumps(m.to_dict(), indent=1))
    else:
        print(m.summary())
    return 0


def cmd_campbell(args: argparse.Namespace) -> int:
    system = _system(args.spec)
    c = _run_campbell(system, args.lp_rpm_max, args.n_speeds, args.n_modes,
                      progress=not args.json)
    if args.out:
        from dualrotor_gym.plots import plot_campbell

        _save(plot_campbell(c, operating_lp_rpm=system.spec.lp_rpm), Path(args.out))
        if not args.json:
            print(f"wrote {args.out}")
    if args.json:
        print(json.dumps(c.to_dict()))
    elif not args.out:
        _print_criticals(c)
    return 0


def _print_criticals(c: CampbellResult) -> None:
    print("Critical speeds (forward modes excited by the rotor's own 1x unbalance):")
    for cs in c.critical_speeds:
        if cs.is_unbalance_critical:
            speed = cs.lp_rpm if cs.excitation == "LP" else cs.hp_rpm
            print(f"  {cs.excitation} 1x  {cs.label:>5}  {speed:9.0f} rpm  "
                  f"{cs.frequency_hz:8.2f} Hz")


def cmd_demo(args: argparse.Namespace) -> int:
    from dualrotor_gym.plots import plot_campbell, plot_mode_shapes, plot_rotor

    system = _system(args.spec)
    spec = system.spec
    out = Path(args.out)
    n_el = sum(len(r.elements) for r in spec.rotors)
    n_disk = sum(len(r.disks) for r in spec.rotors)
    print(f"{spec.name}\n  {len(system.nodes)} nodes, {n_el} beam elements, {n_disk} mass "
          f"elements, {len(spec.bearings)} supports, {system.n_dof} DOF")
    m = modal_analysis(system, rpm_to_rad_s(spec.lp_rpm), rpm_to_rad_s(spec.hp_rpm),
                       n_modes=args.n_modes)
    # the sweep's grid (0 to 1.2x operating, n_speeds points) passes the operating point
    # when (n_speeds - 1) is a multiple of 6; labels come from branches tracked from rest
    c = _run_campbell(system, None, args.n_speeds, max(args.n_modes, 14), progress=True)
    labels = mode_labels(m, c)
    print()
    print(m.summary(labels))
    print()
    _print_criticals(c)
    _save(plot_campbell(c, operating_lp_rpm=spec.lp_rpm), out / "campbell.png")
    wanted = ["L1+", "L2+", "L3+", "H1+", "H2+"]  # the paper's Fig. 7
    picks = [labels.index(w) for w in wanted if w in labels]
    if not picks:
        picks = [j for j in range(m.n_modes) if m.whirl[j] == "FW"][:5]
    _save(plot_mode_shapes(m, picks, labels=[labels[j] or f"mode {j + 1}" for j in picks]),
          out / "mode_shapes.png")
    _save(plot_rotor(system), out / "rotor.png")
    print(f"\nwrote {out / 'campbell.png'}, {out / 'mode_shapes.png'}, {out / 'rotor.png'}")
    return 0

# Seal parameters when neither an option nor the rotor file's [seal] table gives one
# (r_s: the environments' fallback too, model.spec.DEFAULT_SEAL_RADIUS). Keys are SealParams
# fields; values N/m, N, -, m.
SEAL_DEFAULTS = {"k_s": 1e7, "N0": 50.0, "mu": 0.3, "r_s": DEFAULT_SEAL_RADIUS}
_SEAL_OPTION = {"k_s": "k_s", "N0": "n0", "mu": "mu", "r_s": "r_s"}  # field -> args name


def seal_values(args: argparse.Namespace, spec: RotorSystemSpec) -> dict[str, float]:
    """Seal parameters (SealParams field -> value): the option when given, else the rotor
    file's ``[seal]`` value, else :data:`SEAL_DEFAULTS`. Options a subcommand lacks count
    as not given."""
    out = {}
    for name, opt in _SEAL_OPTION.items():
        value = getattr(args, opt, None)
        if value is None and spec.seal is not None:
            value = getattr(spec.seal, name)
        out[name] = float(SEAL_DEFAULTS[name] if value is None else value)
    return out


def seal_params(args: argparse.Namespace, spec: RotorSystemSpec) -> SealParams | None:
    """The seal of a time simulation (see :func:`seal_values`); None when ``k_s`` is 0."""
    from dualrotor_gym.dynamics.seal import SealParams

    values = seal_values(args, spec)
    if values["k_s"] == 0.0:
        return None
    if spec.seal is None:
        raise SpecError("--k-s > 0 needs a [seal] node pair in the rotor file (--k-s 0: no "
                        "seal)")
    return SealParams(k_s=values["k_s"], N0=values["N0"], mu=values["mu"], r_s=values["r_s"])


def unbalances(args: argparse.Namespace, system: RotorSystem) -> list[Unbalance]:
    """The ``--unbalance-*`` options as Unbalance objects (rotors the model has)."""
    from dualrotor_gym.dynamics.excitation import Unbalance

    out = []
    for rotor, node, mag in (("LP", args.unbalance_lp_node, args.unbalance_lp),
                             ("HP", args.unbalance_hp_node, args.unbalance_hp)):
        if mag is None or node is None or rotor not in system.rotor_names:
            continue
        out.append(Unbalance(rotor, node, mag))
    return out


def cmd_simulate(args: argparse.Namespace) -> int:
    from dualrotor_gym.analysis.summary import reference_frequencies, support_summary
    from dualrotor_gym.dynamics.excitation import ConstantSpeed
    from dualrotor_gym.dynamics.integrate import NonlinearForce, simulate
    from dualrotor_gym.dynamics.reduction import reduce_model
    from dualrotor_gym.dynamics.seal import SealForce

    system = _system(args.spec)
    spec = system.spec
    lp = rpm_to_rad_s(spec.lp_rpm if args.lp_rpm is None else args.lp_rpm)
    hp = rpm_to_rad_s(spec.hp_rpm if args.hp_rpm is None else args.hp_rpm)
    params = seal_params(args, spec)
    forces: list[NonlinearForce] = ([] if params is None
                                    else [SealForce(params, system.seal_dofs())])
    model = reduce_model(system, args.modes) if args.model == "reduced" else system
    res = simulate(model, ConstantSpeed(lp, hp), args.t_end, args.dt,
                   unbalance=unbalances(args, system), forces=forces,
                   divergence_limit=args.divergence_limit,
                   record_every=args.record_every, progress=not args.json)
    if args.out:
        res.save(args.out)
    supports = support_summary(res, reference_frequencies(system, lp, hp))
    doc = {"status": res.status, "message": res.message, "t_end": res.t_end,
           "t_stop": float(res.t[-1]) if res.t.size else 0.0, "supports": supports}
    if args.json:
        print(json.dumps(doc, indent=1))
    else:
        print(f"status: {res.status} {res.message}".rstrip())
        for name, sup in supports.items():
            tops = ", ".join(f"{p['frequency_hz']:.1f} Hz ({p['label'] or '?'})"
                             for p in sup["peaks"][:4])
            print(f"  {name}: peak {sup['peak_m']:.3e} m, rms {sup['rms_m']:.3e} m, "
                  f"{sup['whirl']}; {tops}")
        if args.out:
            print(f"wrote {args.out}")
    return 0


def cmd_waterfall(args: argparse.Namespace) -> int:
    from dualrotor_gym.analysis.waterfall import waterfall

    system = _system(args.spec)
    spec = system.spec
    lo = 0.5 * spec.lp_rpm if args.lp_rpm_min is None else args.lp_rpm_min
    hi = spec.lp_rpm if args.lp_rpm_max is None else args.lp_rpm_max
    if not 0 <= lo <= hi or hi <= 0:
        raise ParameterError(f"need 0 <= --lp-rpm-min <= --lp-rpm-max and --lp-rpm-max > 0, "
                             f"got {lo:g} and {hi:g} rpm")
    speeds = np.linspace(rpm_to_rad_s(lo), rpm_to_rad_s(hi), args.n_speeds)
    w = waterfall(args.spec, speeds, speed_ratio=args.speed_ratio,
                  seal=seal_params(args, spec), unbalance=unbalances(args, system),
                  channels=[f"{sup}.x" for sup in args.supports], settle=args.settle,
                  window=args.window, dt=args.dt, model=args.model, n_modes=args.modes,
                  f_max=args.f_max, divergence_limit=args.divergence_limit,
                  rub_clearance=args.rub_clearance, n_jobs=args.jobs,
                  progress=not args.json)
    written = []
    if args.save:
        written.append(str(w.save(args.save)))
    if args.out:
        from dualrotor_gym.plots.response import plot_waterfalls

        _save(plot_waterfalls(w), Path(args.out))
        written.append(args.out)
    if args.json:
        print(json.dumps(w.to_dict()))
        return 0
    seal = w.params["seal"]
    print(f"waterfall, HP = {w.params['speed_ratio']:.4f} x LP, "
          + ("no seal" if seal is None else
             f"seal k_s {seal['k_s']:.3g} N/m, mu {seal['mu']:g}, N0 {seal['N0']:g} N"))
    orders = {c: (w.order_amplitude(c, "LP"), w.order_amplitude(c, "HP")) for c in w.channels}
    print("  LP rpm   HP rpm  status    " + "  ".join(f"{c + ' 1xLP/1xHP (um)':>26}"
                                                   for c in w.channels))
    for i in range(w.lp_speeds.size):
        cols = "  ".join(f"{1e6 * orders[c][0][i]:12.4g} {1e6 * orders[c][1][i]:12.4g} "
                         for c in w.channels)
        print(f"{w.lp_rpm[i]:8.0f} {w.hp_rpm[i]:8.0f}  {w.statuses[i]:8s}  {cols}")
    for path in written:
        print(f"wrote {path}")
    return 0


def _grid(option: str, values: list[str], lower: float, open_lower: bool) -> np.ndarray:
    """``LO HI N`` of a range option as ``linspace(LO, HI, N)``, checked."""
    try:
        lo, hi, n = float(values[0]), float(values[1]), int(values[2])
    except ValueError:
        raise ParameterError(f"{option} takes LO HI N (numbers, N an integer), "
                             f"got {' '.join(values)}") from None
    bound = f"> {lower:g}" if open_lower else f">= {lower:g}"
    if not (np.isfinite(lo) and np.isfinite(hi)) or (lo <= lower if open_lower else lo < lower):
        raise ParameterError(f"{option} LO must be finite and {bound}, got {values[0]}")
    if hi < lo or n < 1 or (n == 1 and hi != lo):
        raise ParameterError(f"{option} needs HI >= LO and N >= 1 (N = 1 only with HI = LO), "
                             f"got {' '.join(values)}")
    return np.linspace(lo, hi, n)


def cmd_stability(args: argparse.Namespace) -> int:
    from dualrotor_gym.analysis.stability import stability_boundary, stability_map
    from dualrotor_gym.dynamics.seal import SealParams

    system = _system(args.spec)
    spec = system.spec
    if spec.seal is None:
        raise SpecError("stability needs a [seal] node pair in the rotor file")
    lp_rpm = spec.lp_rpm if args.lp_rpm is None else args.lp_rpm
    hp_rpm = spec.hp_rpm if args.hp_rpm is None else args.hp_rpm
    ks = _grid("--k-s-range", args.k_s_range, 0.0, open_lower=True)
    mus = _grid("--mu-range", args.mu_range, 0.0, open_lower=False)
    values = seal_values(args, spec)
    base = SealParams(k_s=float(ks[0]), N0=values["N0"], mu=float(mus[0]), r_s=values["r_s"])
    m = stability_map(system, rpm_to_rad_s(lp_rpm), rpm_to_rad_s(hp_rpm), base, "k_s", ks,
                      "mu", mus, n_modes=args.n_modes)
    boundary = stability_boundary(m)
    if args.out:
        from dualrotor_gym.plots.response import plot_stability_map

        _save(plot_stability_map(m), Path(args.out))
    if args.json:
        print(json.dumps({"lp_rpm": lp_rpm, "hp_rpm": hp_rpm, "N0": base.N0, "r_s": base.r_s,
                          "k_s": ks.tolist(), "mu": mus.tolist(),
                          "growth_per_s": m.growth.tolist(),
                          "frequency_hz": m.frequency_hz.tolist(), "boundary": boundary}))
        return 0
    print(f"largest growth rate Re(lambda) (1/s; > 0 unstable) at LP {lp_rpm:.0f} rpm, "
          f"HP {hp_rpm:.0f} rpm, N0 {base.N0:g} N, r_s {base.r_s:g} m")
    print("   mu \\ k_s " + "".join(f"{k:10.3g}" for k in ks))
    for i, mu in enumerate(mus):
        print(f"{mu:12.3g} " + "".join(f"{g:10.3g}" for g in m.growth[i]))
    print("boundary (growth = 0):")
    for row in boundary["along_x"]:
        cross = ", ".join(f"{k:.4g}" for k in row["k_s"])
        print(f"  mu = {row['mu']:.3g}: k_s = {cross or 'none in range'} N/m")
    print(f"stable at {100 * boundary['stable_fraction']:.0f}% of the grid")
    if args.out:
        print(f"wrote {args.out}")
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    """``evaluate``: the protocol of :mod:`agents.evaluate` (imported here, lazily: this
    package does not depend on the agents)."""
    try:
        from agents.evaluate import evaluate, format_table
    except ImportError as exc:
        print("dualrotor-gym: error: evaluate needs the repository's agents package "
              f"(pip install -e . from the repository root): {exc}", file=sys.stderr)
        return 2
    env_kwargs = None
    if args.env_kwargs is not None:
        try:
            env_kwargs = json.loads(args.env_kwargs)
        except json.JSONDecodeError as exc:
            raise ParameterError(f"--env-kwargs must be a JSON object: {exc}") from exc
        if not isinstance(env_kwargs, dict):
            raise ParameterError(f"--env-kwargs must be a JSON object, got {args.env_kwargs}")
    try:
        res = evaluate(args.env, args.agent, args.episodes, seed=args.seed, split=args.split,
                       env_kwargs=env_kwargs, progress=not args.json,
                       max_episode_steps=args.max_episode_steps)
    except ImportError as exc:
        print(f"dualrotor-gym: error: agent {args.agent!r} is not available: {exc}",
              file=sys.stderr)
        return 2
    except ValueError as exc:  # bad options, unknown agent, kwargs the env rejects
        print(f"dualrotor-gym: error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(res, indent=1) if args.json else format_table(res))
    return 0


def _add_seal_options(p: argparse.ArgumentParser, *, k_s: bool = True, mu: bool = True
                      ) -> None:
    src = "default: the rotor file's [seal] value, else"
    if k_s:
        p.add_argument("--k-s", type=_nonneg_float, default=None,
                       help=f"seal axial stiffness, N/m, 0: no seal ({src} "
                            f"{SEAL_DEFAULTS['k_s']:g})")
    if mu:
        p.add_argument("--mu", type=_nonneg_float, default=None,
                       help=f"friction coefficient ({src} {SEAL_DEFAULTS['mu']:g})")
    p.add_argument("--n0", type=_nonneg_float, default=None,
                   help=f"seal preload, N ({src} {SEAL_DEFAULTS['N0']:g})")
    p.add_argument("--r-s", type=_nonneg_float, default=None,
                   help=f"seal contact radius, m ({src} {SEAL_DEFAULTS['r_s']:g})")


def _add_unbalance_options(p: argparse.ArgumentParser) -> None:
    from dualrotor_gym.dynamics.excitation import DEFAULT_MODEL_UNBALANCE

    (_, lp_node, lp_mag), (_, hp_node, hp_mag) = DEFAULT_MODEL_UNBALANCE
    p.add_argument("--unbalance-lp", type=_nonneg_float, default=lp_mag,
                   help="LP unbalance, kg m (default: G2.5 on the 42 kg fan)")
    p.add_argument("--unbalance-lp-node", type=int, default=lp_node, help="LP unbalance node")
    p.add_argument("--unbalance-hp", type=_nonneg_float, default=hp_mag,
                   help="HP unbalance, kg m (default: G2.5 on the 22 kg HPT1 disk)")
    p.add_argument("--unbalance-hp-node", type=int, default=hp_node, help="HP unbalance node")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="dualrotor-gym", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)

    d = sub.add_parser("demo", help="modal summary and Campbell diagram of the default model")
    d.add_argument("spec", nargs="?", help="rotor TOML file (default: shipped engine model)")
    d.add_argument("--out", default="out", help="folder for the figures (default: out/)")
    d.add_argument("--n-modes", type=_positive_int, default=12)
    d.add_argument("--n-speeds", type=_positive_int, default=31)
    d.set_defaults(func=cmd_demo)

    m = sub.add_parser("modal", help="damped modes at an operating point")
    m.add_argument("spec", nargs="?", help="rotor TOML file (default: shipped engine model)")
    m.add_argument("--lp-rpm", type=_nonneg_float, help="LP speed, rpm (default: file's)")
    m.add_argument("--hp-rpm", type=_nonneg_float, help="HP speed, rpm (default: file's)")
    m.add_argument("--n-modes", type=_positive_int, default=None, help="lowest N modes")
    m.add_argument("--json", action="store_true", help="machine-readable output")
    m.set_defaults(func=cmd_modal)

    c = sub.add_parser("campbell", help="Campbell diagram along the operating speed ratio")
    c.add_argument("spec", nargs="?", help="rotor TOML file (default: shipped engine model)")
    c.add_argument("--out", help="PNG file to write")
    c.add_argument("--json", action="store_true", help="print branches and critical speeds")
    c.add_argument("--lp-rpm-max", type=_nonneg_float, help="top LP speed (default 1.2x op)")
    c.add_argument("--n-speeds", type=_positive_int, default=41)
    c.add_argument("--n-modes", type=_positive_int, default=14)
    c.set_defaults(func=cmd_campbell)

    s = sub.add_parser("simulate", help="time response with the seal (Newmark)")
    s.add_argument("spec", nargs="?", help="rotor TOML file (default: shipped engine model)")
    s.add_argument("--lp-rpm", type=_nonneg_float, help="LP speed, rpm (default: file's)")
    s.add_argument("--hp-rpm", type=_nonneg_float, help="HP speed, rpm (default: file's)")
    _add_seal_options(s)
    _add_unbalance_options(s)
    s.add_argument("--t-end", type=_nonneg_float, default=0.5, help="duration, s")
    s.add_argument("--dt", type=_nonneg_float, default=5e-5, help="time step, s")
    s.add_argument("--model", choices=("full", "reduced"), default="reduced")
    s.add_argument("--modes", type=_positive_int, default=60, help="modes of the ROM")
    s.add_argument("--record-every", type=_positive_int, default=1)
    s.add_argument("--divergence-limit", type=_nonneg_float, default=5e-3,
                   help="largest admissible displacement, m")
    s.add_argument("--out", help="save the histories to this .npz file")
    s.add_argument("--json", action="store_true", help="machine-readable summary")
    s.set_defaults(func=cmd_simulate)

    w = sub.add_parser("waterfall", help="steady-state spectra over a speed sweep")
    w.add_argument("spec", nargs="?", help="rotor TOML file (default: shipped engine model)")
    w.add_argument("--lp-rpm-min", type=_nonneg_float, help="lowest LP speed (default 0.5x op)")
    w.add_argument("--lp-rpm-max", type=_nonneg_float, help="highest LP speed (default op)")
    w.add_argument("--n-speeds", type=_positive_int, default=8)
    w.add_argument("--speed-ratio", type=_nonneg_float,
                   help="HP/LP speed ratio (default: the file's operating point)")
    _add_seal_options(w)
    _add_unbalance_options(w)
    w.add_argument("--supports", nargs="+", default=["2#", "3#"],
                   help="supports whose x response is analysed (default: 2# 3#)")
    w.add_argument("--settle", type=_nonneg_float, default=0.2, help="settling time, s")
    w.add_argument("--window", type=_nonneg_float, default=0.2, help="analysis window, s")
    w.add_argument("--dt", type=_nonneg_float, default=1e-4, help="time step, s")
    w.add_argument("--model", choices=("full", "reduced"), default="reduced")
    w.add_argument("--modes", type=_positive_int, default=60, help="modes of the ROM")
    w.add_argument("--f-max", type=_nonneg_float, help="highest frequency kept, Hz")
    w.add_argument("--divergence-limit", type=_nonneg_float, default=5e-3,
                   help="largest admissible displacement, m")
    w.add_argument("--rub-clearance", type=_nonneg_float,
                   help="radial clearance at the seal, m (default: no rub check)")
    w.add_argument("--jobs", type=_positive_int, default=1, help="worker processes")
    w.add_argument("--out", help="PNG file of the waterfall(s)")
    w.add_argument("--save", help="save the spectra to this .npz file")
    w.add_argument("--json", action="store_true", help="print the spectra as JSON")
    w.set_defaults(func=cmd_waterfall)

    b = sub.add_parser("stability", help="linear seal stability over a k_s x mu grid")
    b.add_argument("spec", nargs="?", help="rotor TOML file (default: shipped engine model)")
    b.add_argument("--lp-rpm", type=_nonneg_float, help="LP speed, rpm (default: file's)")
    b.add_argument("--hp-rpm", type=_nonneg_float, help="HP speed, rpm (default: file's)")
    b.add_argument("--k-s-range", nargs=3, metavar=("LO", "HI", "N"),
                   default=["5e6", "5e7", "10"], help="seal stiffness grid, N/m")
    b.add_argument("--mu-range", nargs=3, metavar=("LO", "HI", "N"),
                   default=["0", "0.6", "7"], help="friction coefficient grid")
    _add_seal_options(b, k_s=False, mu=False)
    b.add_argument("--n-modes", type=_positive_int, default=40,
                   help="lowest modes searched for the largest growth rate")
    b.add_argument("--out", help="PNG file of the map")
    b.add_argument("--json", action="store_true", help="print the grid and boundary as JSON")
    b.set_defaults(func=cmd_stability)

    e = sub.add_parser("evaluate", help="evaluate an agent with the published protocol")
    e.add_argument("--env", default="DualRotorSeal-v1",
                   help="environment id (default: %(default)s; DualRotorSeal-v0 reproduces "
                        "the v0 numbers)")
    e.add_argument("--agent", default="zero",
                   help="zero, velocity, static, lqr, lqg, ppo or ppo:PATH (default: zero; "
                        "ppo alone: the policy shipped for --env, which brings its own env "
                        "kwargs)")
    e.add_argument("--episodes", type=_positive_int, default=20)
    e.add_argument("--seed", type=_nonneg_int, default=0,
                   help="protocol seed: episode seeds SeedSequence(seed).generate_state(N)")
    e.add_argument("--split", choices=("train", "test"), help="parameter split of the env")
    e.add_argument("--env-kwargs", help='env arguments as a JSON object, e.g. \'{"mu": 0.4}\'')
    e.add_argument("--max-episode-steps", type=_positive_int,
                   help="time limit, steps (default: the registration's)")
    e.add_argument("--json", action="store_true", help="print the JSON contract")
    e.set_defaults(func=cmd_evaluate)

    t = sub.add_parser("train", add_help=False,
                       help="train a PPO policy (agents.train_ppo; 'train --help' lists the "
                            "options and the tuned defaults)")
    t.add_argument("args", nargs=argparse.REMAINDER)
    t.set_defaults(func=cmd_train)
    return p


def cmd_train(args: argparse.Namespace) -> int:
    """``train``: :func:`agents.train_ppo.main` with the remaining arguments."""
    try:
        from agents.train_ppo import main as train_main
    except ImportError as exc:
        print("dualrotor-gym: error: train needs the repository's agents package and the "
              f"rl extra (pip install -e '.[rl]'): {exc}", file=sys.stderr)
        return 2
    return train_main(list(args.args))


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (SpecError, ParameterError, FileNotFoundError, IsADirectoryError) as exc:
        print(f"dualrotor-gym: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
