"""Command-line interface: ``dualrotor-gym SUBCOMMAND ...`` (parsing and printing only).

Subcommands
-----------
demo      the main job: modal summary and Campbell diagram of the default engine model
modal     damped modes at one operating point (``--json`` for the machine contract)
campbell  Campbell diagram along the operating speed ratio (PNG and/or ``--json``)
simulate  time response with seal and unbalance (``--json`` for the machine contract)

Speeds are given in rpm here (the user-facing unit); the model works in rad/s.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from dualrotor_gym.errors import ParameterError, SpecError
from dualrotor_gym.model.assembly import RotorSystem, assemble
from dualrotor_gym.model.campbell import CampbellResult, campbell
from dualrotor_gym.model.modal import ModalResult, modal_analysis, rpm_to_rad_s


def _system(spec: str | None) -> RotorSystem:
    return assemble(spec)


def _positive_int(text: str) -> int:
    v = int(text)
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text}")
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


def operating_labels(m: ModalResult, c: CampbellResult) -> list[str]:
    """Branch labels ("L1+", "H2+", ...) of ``m``'s modes, from a sweep through its speed."""
    i = int(np.argmin(np.abs(c.lp_speeds - m.lp_speed)))
    if abs(c.lp_speeds[i] - m.lp_speed) > 1e-9 * max(m.lp_speed, 1.0):
        return [""] * m.n_modes
    f_sweep = c.frequency_hz[i]
    names = c.labels_at(i)
    out = []
    for f in m.frequency_hz:
        k = int(np.argmin(np.abs(f_sweep - f)))
        out.append(names[k] if abs(f_sweep[k] - f) <= 1e-6 * f else "")
    return out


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
    labels = operating_labels(m, c)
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

# Unbalance defaults: ISO 1940 balance grade G2.5 (e*w = 2.5 mm/s) at the operating speeds
# of the default model, on the fan (42 kg) and the first HP turbine disk (22 kg).
G25 = 2.5e-3  # m/s


def cmd_simulate(args: argparse.Namespace) -> int:
    from dualrotor_gym.analysis.summary import reference_frequencies, support_summary
    from dualrotor_gym.model.excitation import ConstantSpeed, Unbalance
    from dualrotor_gym.model.integrate import NonlinearForce, simulate
    from dualrotor_gym.model.reduction import reduce_model
    from dualrotor_gym.model.seal import SealForce, SealParams

    system = _system(args.spec)
    spec = system.spec
    lp = rpm_to_rad_s(spec.lp_rpm if args.lp_rpm is None else args.lp_rpm)
    hp = rpm_to_rad_s(spec.hp_rpm if args.hp_rpm is None else args.hp_rpm)
    forces: list[NonlinearForce] = []
    if args.k_s > 0:
        if spec.seal is None:
            raise SpecError("--k-s > 0 needs a [seal] node pair in the rotor file")
        forces.append(SealForce(SealParams(k_s=args.k_s, N0=args.n0, mu=args.mu,
                                           r_s=args.r_s), system.seal_dofs()))
    unbalance = []
    for rotor, node, mag in (("LP", args.unbalance_lp_node, args.unbalance_lp),
                             ("HP", args.unbalance_hp_node, args.unbalance_hp)):
        if mag is None or node is None or rotor not in system.rotor_names:
            continue
        unbalance.append(Unbalance(rotor, node, mag))
    model = reduce_model(system, args.modes) if args.model == "reduced" else system
    res = simulate(model, ConstantSpeed(lp, hp), args.t_end, args.dt, unbalance=unbalance,
                   forces=forces, divergence_limit=args.divergence_limit,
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
    s.add_argument("--k-s", type=_nonneg_float, default=1e7,
                   help="seal axial stiffness, N/m (0: no seal)")
    s.add_argument("--mu", type=_nonneg_float, default=0.3, help="friction coefficient")
    s.add_argument("--n0", type=_nonneg_float, default=50.0, help="seal preload, N")
    s.add_argument("--r-s", type=_nonneg_float, default=0.04,
                   help="seal contact radius, m (default: the LP shaft's outer radius at the "
                        "default model's seal, provisional until calibrated)")
    s.add_argument("--unbalance-lp", type=_nonneg_float, default=42.0 * G25 / 1128.9,
                   help="LP unbalance, kg m (default: G2.5 on the 42 kg fan)")
    s.add_argument("--unbalance-lp-node", type=int, default=1, help="LP unbalance node")
    s.add_argument("--unbalance-hp", type=_nonneg_float, default=22.0 * G25 / 1466.1,
                   help="HP unbalance, kg m (default: G2.5 on the 22 kg HPT1 disk)")
    s.add_argument("--unbalance-hp-node", type=int, default=17, help="HP unbalance node")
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
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (SpecError, ParameterError, FileNotFoundError, IsADirectoryError) as exc:
        print(f"dualrotor-gym: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
