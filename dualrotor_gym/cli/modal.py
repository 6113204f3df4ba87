"""The frequency-domain subcommands: ``demo``, ``modal`` and ``campbell``."""

from __future__ import annotations

import argparse
import json
from typing import TYPE_CHECKING, Any

import numpy as np

from dualrotor_gym.analysis.modal import modal_analysis, rpm_to_rad_s
from dualrotor_gym.cli._common import (
    FIGURE_SUFFIXES,
    _add_spec_argument,
    _add_speed_options,
    _nonneg_float,
    _positive_int,
    _save,
    _system,
    add_quiet_option,
    output_path,
    show_progress,
)
from dualrotor_gym.errors import ParameterError
from dualrotor_gym.fe.assembly import RotorSystem
from dualrotor_gym.parallel import SERIAL, Backend, add_backend_options, backend_from_args

if TYPE_CHECKING:  # campbell loads scipy.optimize and scipy.sparse (~0.5 s): only when run
    from dualrotor_gym.analysis.campbell import CampbellResult


def _run_campbell(system: RotorSystem, lp_rpm_max: float | None, n_speeds: int, n_modes: int,
                  progress: bool, backend: Backend = SERIAL) -> CampbellResult:
    from dualrotor_gym.analysis.campbell import campbell

    top = lp_rpm_max if lp_rpm_max is not None else 1.2 * (system.spec.lp_rpm or 10000.0)
    if top <= 0:
        raise ParameterError(f"--lp-rpm-max must be > 0, got {top}")
    speeds = np.linspace(0.0, rpm_to_rad_s(top), n_speeds)
    return campbell(system, speeds, n_modes=n_modes, progress=progress, backend=backend)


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
    out = output_path("--out", args.out, FIGURE_SUFFIXES)
    system = _system(args.spec)
    c = _run_campbell(system, args.lp_rpm_max, args.n_speeds, args.n_modes,
                      progress=show_progress(args), backend=backend_from_args(args))
    if out is not None:
        from dualrotor_gym.plots import plot_campbell

        _save(plot_campbell(c, operating_lp_rpm=system.spec.lp_rpm), out)
        if not args.json:
            print(f"wrote {out}")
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

    out = output_path("--out", args.out)
    assert out is not None  # --out has a default
    system = _system(args.spec)
    spec = system.spec
    n_el = sum(len(r.elements) for r in spec.rotors)
    n_disk = sum(len(r.disks) for r in spec.rotors)
    print(f"{spec.name}\n  {len(system.nodes)} nodes, {n_el} beam elements, {n_disk} mass "
          f"elements, {len(spec.bearings)} supports, {system.n_dof} DOF")
    m = modal_analysis(system, rpm_to_rad_s(spec.lp_rpm), rpm_to_rad_s(spec.hp_rpm),
                       n_modes=args.n_modes)
    # the sweep's grid (0 to 1.2x operating, n_speeds points) passes the operating point
    # when (n_speeds - 1) is a multiple of 6; labels come from branches tracked from rest
    c = _run_campbell(system, None, args.n_speeds, max(args.n_modes, 14),
                       progress=show_progress(args))
    from dualrotor_gym.analysis.campbell import mode_labels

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


def add_parsers(sub: Any) -> None:
    """``demo``, ``modal`` and ``campbell`` on the subparsers action ``sub``."""
    d = sub.add_parser("demo", help="modal summary and Campbell diagram of the default model")
    _add_spec_argument(d)
    d.add_argument("--out", default="out", help="folder for the figures (default: out/)")
    d.add_argument("--n-modes", type=_positive_int, default=12,
                   help="lowest modes listed at the operating point")
    d.add_argument("--n-speeds", type=_positive_int, default=31,
                   help="speeds of the Campbell sweep, 0 to 1.2x operating")
    add_quiet_option(d)
    d.set_defaults(func=cmd_demo)

    m = sub.add_parser("modal", help="damped modes at an operating point")
    _add_spec_argument(m)
    _add_speed_options(m)
    m.add_argument("--n-modes", type=_positive_int, default=None, help="lowest N modes")
    m.add_argument("--json", action="store_true", help="machine-readable output")
    m.set_defaults(func=cmd_modal)

    c = sub.add_parser("campbell", help="Campbell diagram along the operating speed ratio")
    _add_spec_argument(c)
    c.add_argument("--out", help="figure file to write (.png, .pdf or .svg; no suffix: .png)")
    c.add_argument("--json", action="store_true", help="print branches and critical speeds")
    c.add_argument("--lp-rpm-max", type=_nonneg_float, help="top LP speed (default 1.2x op)")
    c.add_argument("--n-speeds", type=_positive_int, default=41,
                   help="speeds of the sweep, 0 to --lp-rpm-max")
    c.add_argument("--n-modes", type=_positive_int, default=14,
                   help="lowest mode branches followed")
    add_backend_options(c)
    add_quiet_option(c)
    c.set_defaults(func=cmd_campbell)
