"""Benchmark of every controller with the published evaluation protocol: table and figure.

Run from the repository root::

    python experiments/benchmark/run.py            # DualRotorSeal-v1, shipped PPO policy
    python experiments/benchmark/run.py --full     # + PPO trained here over 5 seeds
    python experiments/benchmark/run.py --quick    # smoke run (2 short episodes, no figure)
    python experiments/benchmark/run.py --env DualRotorSeal-v0 --full --ppo-steps 1000000
                                                   # the published v0 benchmark
    python experiments/benchmark/run.py --speed    # the speed task's (speed.py: speed/)

``--jobs N`` / ``--ray [ADDRESS]`` (:mod:`dualrotor_gym.parallel`) run the cells and the PPO
training seeds as parallel tasks (N local processes, or Ray: a local instance, or a cluster
at ADDRESS after ``ray start --head``), one cell or one seed per task, each seed in its own
run folder; the results file is the same. A seed whose folder holds a checkpoint of the
same config but is not complete (a killed run or a lost worker; Ray retries a task whose
worker died) resumes from its latest checkpoint (``agents.train_ppo.train(None, DIR,
resume=True)``; recorded as ``resumed_from_step``). A cell that raises is recorded as an
error, the other cells are kept. Default: serial, as before.

``--env`` picks the env version (:mod:`bench_common`): ``DualRotorSeal-v1`` (default; artefacts
in ``v1/``: agents zero, velocity, static, lqr, lqg, ppo; cases ``default``, ``train``,
``test``; the seeds are trained from scratch with the tuned defaults,
``agents.train_ppo.PPOConfig.tuned``) or ``DualRotorSeal-v0`` (artefacts in this folder, as
published: case ``unstable`` for the default seal, the seeds with the shipped v0 policy's
config).

Every cell is :func:`agents.evaluate.evaluate` (docs/evaluation.md) of one agent on one case,
``--episodes`` episodes from the protocol seed ``--seed``:

- agents: ``zero`` (uncontrolled), ``velocity`` (velocity feedback), ``lqr`` (full-state
  LQR: privileged, it reads the plant's true state), ``lqg`` (Kalman filter on the
  observations + LQR), ``ppo`` (the shipped policy); with ``--full`` also PPO trained by
  :func:`agents.train_ppo.train` with the shipped policy's config at ``--ppo-seeds`` seeds
  (default 5; ``--ppo-steps`` overrides its training length), aggregated over the seeds
  (recorded as ``ppo:seed_K``, the run's folder in ``--ppo-dir``: no machine path);
- cases: ``unstable`` (``DualRotorSeal-v0`` with its default seal, k_s 5e7 N/m, mu 0.3,
  N0 50 N), ``train`` and ``test`` (``split="train"`` / ``"test"``: seal parameters drawn
  per episode from the two disjoint ranges, dualrotor_gym/envs/params.py).

All agents see the same env configuration (``--env-kwargs``; default: the shipped PPO
policy's training kwargs without those of its episode distribution (split, k_s, mu, N0,
unbalance_scale, perturbation: the cases define the episodes), i.e. the observation it was
trained on), and,
through the shared seeds, the same episodes (same seal draws and initial perturbations), so
per-episode comparisons are paired. Agents that cannot be made (ImportError while a
controller is missing, no shipped policy) are reported as missing, never a crash.

Writes ``results.json`` (every evaluation document, wall times, set-up), ``results.md``
(the tables) in ``--out`` (default: this folder; ``--quick``: a temporary folder) and the
figure of :mod:`figure` under ``figures/``.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from threadpoolctl import threadpool_limits

from dualrotor_gym.parallel import (
    SERIAL,
    Backend,
    TaskError,
    add_backend_options,
    backend_from_args,
    map_tasks,
)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_common import AGENTS, CASES, PRIVILEGED, check_env, default_env_kwargs, out_dir
from report import markdown

from agents.evaluate import aggregate, evaluate


def cell(agent: str, case: str, env_kwargs: dict[str, Any], args: argparse.Namespace,
         label: str | None = None) -> dict[str, Any]:
    """One evaluation, as ``{"agent", "case", "ok", "wall_s", "result" | "error"}``;
    ``label`` (default ``agent``) is the agent recorded in it and in its result (the
    evaluation itself uses ``agent``)."""
    label = label or agent
    t0 = time.perf_counter()
    cases = CASES[args.env]
    kw = {**env_kwargs, **{k: v for k, v in cases[case].items() if k != "split"}}
    try:
        res = evaluate(args.env, agent, args.episodes, seed=args.seed,
                       split=cases[case].get("split"), env_kwargs=kw,
                       progress=not args.no_progress,
                       max_episode_steps=args.max_episode_steps)
    except (ImportError, FileNotFoundError, ValueError) as exc:
        # missing: a controller not implemented yet, or no shipped policy; a ValueError
        # (e.g. a policy whose spaces differ from the env's) is an error of the set-up
        return {"agent": label, "case": case, "ok": False,
                "missing": not isinstance(exc, ValueError),
                "error": f"{type(exc).__name__}: {exc}",
                "wall_s": round(time.perf_counter() - t0, 2)}
    return {"agent": label, "case": case, "ok": True, "result": {**res, "agent": label},
            "wall_s": round(time.perf_counter() - t0, 2)}


def _cell_task(shared: tuple[dict[str, Any], argparse.Namespace],
               which: tuple[str, str, str]) -> dict[str, Any]:
    """One cell as a task: ``which`` = (agent, case, label)."""
    agent, case, label = which
    return cell(agent, case, shared[0], shared[1], label=label)


def run_cells(which: list[tuple[str, str, str]], env_kwargs: dict[str, Any],
              args: argparse.Namespace, backend: Backend = SERIAL) -> list[dict[str, Any]]:
    """The cells ``(agent, case, label)`` on ``backend``, in order; a cell that raised is
    recorded as an error (``ok`` False), the finished ones are kept."""
    bar = backend.name != "serial" and not args.no_progress
    if backend.name != "serial":  # one bar over the cells, none per cell from the workers
        args = argparse.Namespace(**{**vars(args), "no_progress": True})
    try:
        return map_tasks(_cell_task, which, backend=backend, shared=(env_kwargs, args),
                         progress=bar, desc="cells", unit="cell")
    except TaskError as exc:
        return [r if r is not None else
                {"agent": w[2], "case": w[1], "ok": False, "missing": False,
                 "error": exc.failed[i], "wall_s": None}
                for i, (w, r) in enumerate(zip(which, exc.results, strict=True))]


def _seed_config(args: argparse.Namespace) -> Any:
    """The training config of the seeds (seed 0): v0 the shipped v0 policy's, v1 the tuned
    defaults; ``--ppo-steps`` overrides the length."""
    import dataclasses

    from agents.ppo import CONFIG_FILE, SHIPPED_POLICIES
    from agents.train_ppo import PPOConfig

    shipped = SHIPPED_POLICIES[args.env] / CONFIG_FILE
    if args.env == "DualRotorSeal-v0" and shipped.is_file():
        base = PPOConfig.from_json(json.loads(shipped.read_text()))
    else:
        base = PPOConfig.tuned(args.env)
    if args.ppo_steps is not None:
        base = dataclasses.replace(base, total_timesteps=args.ppo_steps)
    return base


def _same_run(cfg: Any, saved: dict[str, Any]) -> bool:
    """Whether a run folder's ``config.json`` is of ``cfg`` (checkpoints are saved without
    drawing random numbers: a run saved at other intervals trained the same parameters)."""
    import dataclasses

    from agents.train_ppo import PPOConfig

    return bool(dataclasses.replace(PPOConfig.from_json(saved),
                                    checkpoint_every=cfg.checkpoint_every) == cfg)


def train_seed(shared: tuple[Any, Path, bool, bool], s: int
               ) -> tuple[Path | None, dict[str, Any]]:
    """Train (or reuse, or resume) seed ``s`` in ``root/seed_<s>``; ``shared`` = (base
    config, root, retrain, progress). Returns the run folder (None: failed) and its
    training record."""
    import dataclasses

    from agents.ppo import CONFIG_FILE, MODEL_FILE
    from agents.train_ppo import latest_checkpoint, train

    base, root, retrain, progress = shared
    cfg = dataclasses.replace(base, seed=s)
    d = root / f"seed_{s}"
    done = d / CONFIG_FILE
    prev = json.loads(done.read_text()) if done.is_file() and not retrain else None
    if prev is not None and _same_run(cfg, prev) and (d / MODEL_FILE).is_file() \
            and prev.get("result", {}).get("num_timesteps", 0) >= cfg.total_timesteps:
        return d, {"reused": True, **prev["result"]}
    ckpt = latest_checkpoint(d) if prev is not None and _same_run(cfg, prev) else None
    t0 = time.perf_counter()
    try:
        if ckpt is not None:  # an interrupted run of this config: go on from it
            model = train(None, d, resume=True, total_timesteps=cfg.total_timesteps,
                          progress=progress)
        else:
            model = train(cfg, d, progress=progress)
    except Exception as exc:  # recorded in the results: the other cells still run
        return None, {"error": f"{type(exc).__name__}: {exc}"}
    venv = model.get_env()
    if venv is not None:
        venv.close()
    record: dict[str, Any] = {"reused": False, "wall_s": round(time.perf_counter() - t0, 1)}
    if ckpt is not None:
        record["resumed_from_step"] = int(json.loads((ckpt / "state.json").read_text())
                                          ["num_timesteps"])
    return d, record


def train_ppo_seeds(args: argparse.Namespace, root: Path, backend: Backend = SERIAL
                    ) -> tuple[list[Path], dict[str, Any]]:
    """Train (or reuse, if already trained to the same length; or resume, if interrupted)
    PPO at seeds ``0..ppo_seeds-1``, one task per seed on ``backend``: v1 from scratch with
    the tuned defaults (``PPOConfig.tuned``), v0 with the shipped v0 policy's config;
    returns the run directories and the training record (config, wall time per seed)."""
    base = _seed_config(args)
    serial = backend.name == "serial"
    out = map_tasks(train_seed, list(range(args.ppo_seeds)), backend=backend,
                    shared=(base, root, bool(args.retrain), serial and not args.no_progress),
                    progress=not serial and not args.no_progress, desc="PPO seeds",
                    unit="seed")
    record = {"config": base.to_json(), "seeds": {str(s): rec for s, (_, rec) in enumerate(out)}}
    return [d for d, _ in out if d is not None], record


def seed_aggregate(cells: list[dict[str, Any]], zero: dict[str, Any] | None
                   ) -> dict[str, Any]:
    """Across training seeds: each metric's per-seed means aggregated (mean, std, IQM and
    bootstrap CI over seeds), the mean failure rate, and (with the uncontrolled cell
    ``zero`` of the same episodes) the seeds' non-synchronous RMS relative to it,
    aggregated as rliable does (:func:`rliable_iqm`)."""
    docs = [c["result"] for c in cells if c["ok"]]
    if not docs:
        return {}
    metrics = {k: aggregate([d["metrics"][k]["mean"] for d in docs
                             if d["metrics"][k]["mean"] is not None])
               for k in docs[0]["metrics"]}
    out: dict[str, Any] = {"metrics": metrics, "failure_rate": sum(d["failure_rate"]
                                                                  for d in docs) / len(docs),
                           "n_seeds": len(docs), "episodes": docs[0]["episodes"]}
    if zero is not None and zero.get("ok"):
        z = zero["result"]["metrics"]["nonsync_rms_m"]["mean"]
        ratios = [d["metrics"]["nonsync_rms_m"]["mean"] / z for d in docs]
        out["nonsync_ratio_to_zero"] = {"per_seed": ratios, **rliable_iqm(ratios)}
    return out


def rliable_iqm(scores: list[float], reps: int = 2000) -> dict[str, Any]:
    """IQM across runs with its 95% stratified-bootstrap CI, by rliable
    (``rliable.library.get_interval_estimates``, one task, ``reps`` resamples; seeded);
    ``{"error": ...}`` when rliable is not installed (``pip install -e '.[bench]'``)."""
    try:
        import numpy as np
        from rliable import library as rly
        from rliable import metrics as rlm
    except ImportError as exc:
        return {"error": f"ImportError: {exc}"}
    arr = np.asarray(scores, dtype=float).reshape(-1, 1)  # (runs, tasks)
    point, ci = rly.get_interval_estimates(
        {"ppo": arr}, lambda x: np.array([rlm.aggregate_iqm(x)]), reps=reps,
        random_state=np.random.RandomState(0))
    return {"iqm": float(point["ppo"][0]), "ci95": [float(ci["ppo"][0, 0]),
                                                    float(ci["ppo"][1, 0])],
            "method": f"rliable {reps}-resample stratified bootstrap, 95% percentile CI"}


def run(args: argparse.Namespace) -> dict[str, Any]:
    t_all = time.perf_counter()
    env_kwargs, source = default_env_kwargs(args.env)
    if args.env_kwargs is not None:
        env_kwargs, source = json.loads(args.env_kwargs), "--env-kwargs"
    cases, agents = CASES[args.env], AGENTS[args.env]
    backend = backend_from_args(args)
    cells = run_cells([(a, c, a) for c in cases for a in agents], env_kwargs, args, backend)
    doc: dict[str, Any] = {
        "env": args.env, "episodes": args.episodes, "seed": args.seed,
        "max_episode_steps": args.max_episode_steps, "env_kwargs": env_kwargs,
        "env_kwargs_source": source, "cases": cases, "agents": list(agents),
        "privileged": sorted(PRIVILEGED), "mode": "quick" if args.quick else (
            "full" if args.full else "default"),
        "machine": {"python": platform.python_version(), "platform": platform.platform(),
                    "processor": platform.processor() or platform.machine()},
        "cells": cells}
    if args.full:
        t0 = time.perf_counter()
        try:
            dirs, record = train_ppo_seeds(args, Path(args.ppo_dir), backend)
        except ImportError as exc:
            doc["ppo_seeds"] = {"error": f"ImportError: {exc}"}
        else:
            per_case = {}
            all_seed_cells = run_cells([(f"ppo:{d}", c, f"ppo:{d.name}") for c in cases
                                        for d in dirs], env_kwargs, args, backend)
            for k, c in enumerate(cases):
                seed_cells = all_seed_cells[k * len(dirs):(k + 1) * len(dirs)]
                zero = next((x for x in cells if x["case"] == c and x["agent"] == "zero"),
                            None)
                per_case[c] = {"cells": seed_cells,
                               "aggregate": seed_aggregate(seed_cells, zero)}
            doc["ppo_seeds"] = {"training": record, "cases": per_case,
                                "wall_s": round(time.perf_counter() - t0, 1)}
    if not args.no_figure:
        from figure import make_figure

        t0 = time.perf_counter()
        path, missing, episodes = make_figure(env_kwargs, args.seed,
                                              Path(args.out) / "figures", args.figure_seconds,
                                              args.env)
        doc["figure"] = {"path": str(path.relative_to(Path(args.out))), "missing": missing,
                         "seconds": args.figure_seconds, "episodes": episodes,
                         "wall_s": round(time.perf_counter() - t0, 1)}
    doc["wall_s"] = round(time.perf_counter() - t_all, 1)
    return doc


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", default="DualRotorSeal-v1",
                   help="env version (default %(default)s; DualRotorSeal-v0: the published "
                        "v0 benchmark)")
    p.add_argument("--episodes", type=int, default=None,
                   help="episodes per cell (default 20; with --speed, speed.py's 3)")
    p.add_argument("--seed", type=int, default=0, help="protocol seed (default 0)")
    p.add_argument("--max-episode-steps", type=int, default=None,
                   help="time limit, steps (default: the registration's, 2000 = 1 s)")
    p.add_argument("--env-kwargs", default=None,
                   help="env kwargs of every cell, JSON (default: the shipped PPO's)")
    p.add_argument("--quick", action="store_true",
                   help="smoke run: 2 episodes of 200 steps, no figure, output in a temp dir")
    p.add_argument("--full", action="store_true", help="also train PPO at --ppo-seeds seeds")
    p.add_argument("--ppo-seeds", type=int, default=5, help="training seeds (default 5)")
    p.add_argument("--ppo-steps", type=int, default=None,
                   help="training env steps per seed (default: the tuned config's for v1, "
                        "the shipped policy's for v0)")
    p.add_argument("--ppo-dir", default=None,
                   help="where the seeds' runs go (default: OUT/ppo_runs; reused if complete)")
    p.add_argument("--retrain", action="store_true", help="retrain even complete runs")
    p.add_argument("--no-figure", action="store_true")
    p.add_argument("--figure-seconds", type=float, default=4.0,
                   help="episode length of the figure, s (default 4)")
    p.add_argument("--no-progress", action="store_true")
    add_backend_options(p)  # --jobs N / --ray [ADDRESS]: cells and seeds as parallel tasks
    p.add_argument("--out", default=None,
                   help="output folder (default: v1/ for v1, this folder for v0; --quick: a "
                        "temporary one)")
    p.add_argument("--speed", action="store_true",
                   help="the speed task's benchmark instead (experiments/benchmark/speed.py: "
                        "every case and agent, table and figure in speed/; --episodes, "
                        "--seed, --out, --quick apply)")
    return p


def speed_argv(args: argparse.Namespace) -> list[str]:
    """The arguments of ``speed.py`` for ``run.py --speed`` (its defaults where not given;
    ``--quick``: 1 episode of 50 steps into a temporary folder)."""
    argv = ["--seed", str(args.seed)]
    if args.quick:
        argv += ["--episodes", "1", "--max-steps", "50",
                 "--out", args.out or tempfile.mkdtemp(prefix="dualrotor_speed_bench_")]
    else:
        if args.episodes is not None:
            argv += ["--episodes", str(args.episodes)]
        if args.out is not None:
            argv += ["--out", args.out]
    return argv


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.speed:
        import speed  # (experiments/benchmark/, beside this script)

        speed.main(speed_argv(args))
        return 0
    if args.episodes is None:
        args.episodes = 20
    check_env(args.env)
    if args.quick:
        args.episodes = min(args.episodes, 2)
        args.max_episode_steps = args.max_episode_steps or 200
        args.no_figure = True
        args.ppo_seeds = min(args.ppo_seeds, 2)
        args.ppo_steps = args.ppo_steps or 2048
    if args.out is None:
        args.out = (tempfile.mkdtemp(prefix="dualrotor_bench_") if args.quick
                    else str(out_dir(args.env)))
    if args.ppo_dir is None:
        args.ppo_dir = str(Path(args.out) / "ppo_runs")
    if args.episodes < 1 or args.ppo_seeds < 1:
        raise SystemExit("--episodes and --ppo-seeds must be >= 1")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with threadpool_limits(1):  # one BLAS/OpenMP thread: timings comparable across agents
        doc = run(args)
    (out / "results.json").write_text(json.dumps(doc, indent=1) + "\n")
    (out / "results.md").write_text(markdown(doc))
    print(f"wrote {out / 'results.md'} and {out / 'results.json'} in {doc['wall_s']} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
