"""Regenerate every paper-reproduction figure and table in one command.

Run: ``python experiments/paper/run_all.py`` (about 4 minutes on 2 cores). It runs, in
order, the stability scan of the paper's five observations, the scripts for Figs. 6-7,
8-10 and 11-13, and the seal-position scan; figures and JSON summaries land in
``experiments/paper/figures/``, and ``experiments/paper/REPRODUCTION.md`` discusses them.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
STEPS = [
    HERE.parent / "seal_stability_scan.py",
    HERE / "fig06_07_campbell_modes.py",
    HERE / "fig08_10_waterfalls.py",
    HERE / "fig11_13_operating_point.py",
    HERE / "seal_position_scan.py",
]


def main(argv: list[str] | None = None) -> None:
    argparse.ArgumentParser(
        prog="python experiments/paper/run_all.py",
        description=__doc__.splitlines()[0],
        epilog="Runs, in order: " + ", ".join(s.name for s in STEPS)
        + " (about 4 minutes on 2 cores); figures and JSON summaries land in "
          "experiments/paper/figures/.").parse_args(argv)
    for script in STEPS:
        print(f"\n===== {script.relative_to(HERE.parents[1])}", flush=True)
        subprocess.run([sys.executable, str(script)], check=True)


if __name__ == "__main__":
    main()
