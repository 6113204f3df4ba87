"""Benchmark of the speed-schedule baselines on ``DualRotorSealSpeed-v1``: table and figure.

Run from the repository root::

    python experiments/benchmark/speed.py                 # 3 episodes per case
    python experiments/benchmark/speed.py --episodes 1 --cases default
    python experiments/benchmark/speed.py --episodes 1 --max-steps 50 --out /tmp/s  # smoke
    python experiments/benchmark/run.py --speed          # the same, through the benchmark

Every cell is :func:`agents.evaluate.evaluate` (the protocol) of one agent (``stay`` = the
``zero`` agent: rates 0; ``ramp``; ``planner``; in the damper cases only, the ramp with
gain-scheduled dampers: ``velocity_sched``, ``lqr_sched`` (privileged full state),
``lqg_sched``; in the v2 and v3 cases only, ``ppo``: the policy shipped for the env,
``agents/policies/ppo_speed_v2`` / ``ppo_speed_v3``) on one case (``default``: the
default seal; ``train``/``test``: the v1 splits; ``dampers``: the default seal with
``control_forces=True``; ``v2``: ``DualRotorSealSpeed-v2``'s default seal, where the HP
may ride below the LP; ``v3``, ``v3_dampers``: ``DualRotorSealSpeed-v3``, v2's task with
the speed-dependent matrices formed once a control step, without and with the dampers),
``--episodes`` protocol episodes from seed ``--seed``.
Writes ``speed/results.json`` (every cell's evaluation document),
``speed/results.md`` (means of the metrics) and ``speed/speed_vs_time.png`` (each agent's
LP and HP speed against time in the first episode of each case, with the targets, the
default model's critical speeds and the times at linearly unstable speeds shaded; below,
the largest support amplitude against time: the vibration along the run-up).
"""

from __future__ import annotations

import argparse
import json
import os
import warnings
from pathlib import Path
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gymnasium as gym
import numpy as np

import dualrotor_gym  # noqa: F401
from agents import make_agent
from agents.evaluate import evaluate
from agents.speed_metrics import (
    DEFAULT_CRITICALS_RPM,
    SPEED_METRICS,
    SpeedTrace,
    speed_rollout,
)
from dualrotor_gym.parallel import map_tasks

AGENTS = {"stay": "zero", "ramp": "ramp", "planner": "planner", "velocity_sched": "velocity_sched",
          "lqr_sched": "lqr_sched", "lqg_sched": "lqg_sched", "ppo": "ppo"}
#: env keyword arguments of each case
CASES: dict[str, dict[str, Any]] = {"default": {}, "train": {"split": "train"},
                                    "test": {"split": "test"},
                                    "dampers": {"control_forces": True},
                                    "v2": {"env_id": "DualRotorSealSpeed-v2"},
                                    "v3": {"env_id": "DualRotorSealSpeed-v3"},
                                    "v3_dampers": {"env_id": "DualRotorSealSpeed-v3",
                                                   "control_forces": True}}
#: the agents that need the damper actions
FORCE_AGENTS = ("velocity_sched", "lqr_sched", "lqg_sched")
#: the cases an agent runs on when not every case (``ppo``: the shipped policies are for
#: v2 and v3, ``agents/policies/ppo_speed_v2`` and ``ppo_speed_v3``)
ONLY_CASES = {"ppo": ("v2", "v3")}
OUT = Path(__file__).parent / "speed"


def cell(args: tuple[str, str, int, int, int | None]) -> tuple[dict[str, Any], SpeedTrace]:
    """One agent on one case: the evaluation document (:func:`agents.evaluate.evaluate`,
    the protocol's) and the first episode's trace (that episode run once more, for the
    figure: deterministic, so the same episode)."""
    name, case, episodes, seed, steps = args
    kw = dict(CASES[case])
    split = kw.pop("split", None)
    env_id = kw.pop("env_id", "DualRotorSealSpeed-v1")
    doc = evaluate(env_id, AGENTS[name], episodes, seed=seed, split=split,
                   env_kwargs=kw, progress=False, max_episode_steps=steps)
    doc.update(agent=name, case=case)
    env = gym.make(env_id, max_episode_steps=doc["max_episode_steps"],
                   **doc["env_kwargs"])
    tr = speed_rollout(env, make_agent(AGENTS[name], env), doc["episode_seeds"][0])
    return doc, tr


def table(docs: list[dict[str, Any]]) -> str:
    cols = [m for m in SPEED_METRICS if m != "failure"]
    lines = ["| case | agent | " + " | ".join(cols) + " | failure rate |",
             "|---" * (len(cols) + 3) + "|"]
    for d in docs:
        vals = [d["metrics"][m]["mean"] for m in cols]
        lines.append(f"| {d['case']} | {d['agent']} | " + " | ".join(
            "n/a" if v is None else f"{v:.4g}" for v in vals) + f" | {d['failure_rate']:.2f} |")
    return "\n".join(lines)


def figure(traces: dict[tuple[str, str], SpeedTrace], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cases = sorted({c for c, _ in traces}, key=list(CASES).index)
    fig, axs = plt.subplots(2, len(cases), figsize=(5.5 * len(cases), 7), squeeze=False,
                            sharex=True)
    for ax, ax_v, case in zip(axs[0], axs[1], cases, strict=True):
        for (c, name), tr in traces.items():
            if c != case:
                continue
            x = tr.displacement
            amp = np.hypot(x[:, 0::2], x[:, 1::2]).max(axis=1) * 1e6
            ax_v.semilogy(tr.t, amp, lw=0.7, label=name)
            (ln,) = ax.plot(tr.t, tr.lp_rpm, label=f"{name} LP")
            ax.plot(tr.t, tr.hp_rpm, ls="--", color=ln.get_color(), label=f"{name} HP")
            unstable = tr.growth > 0
            if name == "ramp" and unstable.any():
                ax.fill_between(tr.t, 0, 1, where=unstable, transform=ax.get_xaxis_transform(),
                                color="r", alpha=0.08, label="ramp: unstable speeds")
        tr0 = next(iter(v for (c, _), v in traces.items() if c == case))
        for tgt in tr0.target_rpm:
            ax.axhline(tgt, color="k", lw=0.8)
        for crit in DEFAULT_CRITICALS_RPM["LP"]:
            ax.axhline(crit, color="gray", ls=":", lw=0.8)
        ax.set_title(f"{case}: speeds vs time (dotted: LP criticals)")
        ax.set_ylabel("speed (rpm)")
        ax.legend(fontsize=7)
        ax_v.set_xlabel("time (s)")
        ax_v.set_ylabel("largest support amplitude (um)")
        ax_v.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES))
    ap.add_argument("--agents", nargs="*", default=list(AGENTS), choices=list(AGENTS))
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--max-steps", type=int, default=None,
                    help="shorter episodes (smoke runs; default: the registration's 4000)")
    a = ap.parse_args(argv)
    # the v1 cases run an out-of-date id on purpose: Gymnasium's notice would flood the log
    warnings.filterwarnings("ignore", message=".*is out of date", category=DeprecationWarning)
    tasks = [(n, c, a.episodes, a.seed, a.max_steps) for c in a.cases for n in a.agents
             if (n not in FORCE_AGENTS or CASES[c].get("control_forces"))
             and c in ONLY_CASES.get(n, CASES)]
    res = map_tasks(cell, tasks)
    docs = [d for d, _ in res]
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "results.json").write_text(json.dumps(docs, indent=1))
    md = table(docs)
    (a.out / "results.md").write_text(md + "\n")
    print(md)
    figure({(t[1], t[0]): tr for t, (_, tr) in zip(tasks, res, strict=True)},
           a.out / "speed_vs_time.png")


if __name__ == "__main__":
    main()
