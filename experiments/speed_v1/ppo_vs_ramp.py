"""Paired comparison on the speed task: each agent against the ramp, episode by episode.

Run from the repository root::

    python experiments/speed_v1/ppo_vs_ramp.py --agents ppo:agents/policies/ppo_speed_v2 \\
        planner --episodes 20 --jobs 2 --out experiments/speed_v1/ppo_vs_ramp.json

Every agent (and ``ramp``) is :func:`agents.evaluate.evaluate` on the same protocol
episodes of ``--env`` (default ``DualRotorSealSpeed-v2``, its default seal unless
``--env-kwargs``), so episode ``i`` has the same seed, seal and target for all of them.
Prints, per agent: the mean return, the paired episodes where its return is higher than
the ramp's (issue 12's done-when for the shipped PPO: >= 16 of 20), the episodes that
reach the target (both spools within 1 %, ``time_to_target_s`` finite) and the smallest
and largest margin over the ramp; writes every evaluation document to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import dualrotor_gym  # noqa: F401
from agents.evaluate import evaluate
from dualrotor_gym.parallel import add_backend_options, backend_from_args


def paired(doc: dict[str, Any], ramp: dict[str, Any]) -> dict[str, Any]:
    """Paired-episode summary of ``doc`` against ``ramp`` (two evaluate documents)."""
    a, b = doc["per_episode"]["return"], ramp["per_episode"]["return"]
    margins = [x - y for x, y in zip(a, b, strict=True) if x is not None and y is not None]
    reach = [t for t in doc["per_episode"]["time_to_target_s"]
             if t is not None and math.isfinite(t)]
    return {"episodes": len(a), "wins": sum(m > 0 for m in margins),
            "reached": len(reach), "mean_return": doc["metrics"]["return"]["mean"],
            "margin_min": min(margins) if margins else None,
            "margin_max": max(margins) if margins else None}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--agents", nargs="+", required=True, help="agent specs (ppo:DIR, ...)")
    p.add_argument("--env", default="DualRotorSealSpeed-v2")
    p.add_argument("--env-kwargs", default="{}", help="JSON object")
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=0, help="protocol seed")
    p.add_argument("--out", type=Path, default=None, help="JSON of every document")
    add_backend_options(p)
    args = p.parse_args(argv)
    kw = json.loads(args.env_kwargs)
    backend = backend_from_args(args)
    docs = {spec: evaluate(args.env, spec, args.episodes, args.seed, env_kwargs=kw,
                           progress=False, backend=backend)
            for spec in ["ramp", *args.agents]}
    summary = {spec: paired(d, docs["ramp"]) for spec, d in docs.items() if spec != "ramp"}
    ramp = docs["ramp"]["metrics"]["return"]["mean"]
    print(f"{args.env} {kw or 'default'}: {args.episodes} protocol episodes (seed "
          f"{args.seed}); ramp mean return {ramp:.1f}")
    for spec, s in summary.items():
        print(f"{spec}: mean return {s['mean_return']:.1f}; higher than the ramp in "
              f"{s['wins']} of {s['episodes']} paired episodes (margin {s['margin_min']:.1f} "
              f".. {s['margin_max']:.1f}); reaches the target in {s['reached']} of "
              f"{s['episodes']}")
    if args.out is not None:
        args.out.write_text(json.dumps({"summary": summary, "documents": docs}, indent=1)
                            + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
