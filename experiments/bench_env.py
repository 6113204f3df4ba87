"""Benchmark: env steps per second against Gymnasium's ``Pendulum-v1`` and the machine's dgemm.

Run: ``python experiments/bench_env.py [--repeat 3] [--steps 5000] [--vec-steps 200]
[--vec-envs 16 64 256] [--torch-envs 64] [--cuda-envs 1024 4096] [--speed-envs 16 64 128]
[--speed-only] [--json]``.

One run measures, in rounds that interleave every figure (so that all see the same load
from other processes; ``--repeat`` rounds, best and spread reported):

- ``Pendulum-v1`` (``gymnasium.make``: the same default wrappers as ours), the yardstick;
- the single ``DualRotorSeal-v0`` (``gymnasium.make``, default arguments, resets included);
- the native vector env with its defaults: ``gymnasium.make_vec("DualRotorSeal-v0",
  num_envs=64, vectorization_mode="vector_entry_point")``, nothing else (the kernel choice is
  the env's own, ``parallel=None``);
- the vector env at each ``--vec-envs`` size with the serial and the ``prange`` kernel
  forced (``parallel=False / True``): the best of these is the "best settings" row, and the
  smallest size where ``prange`` wins is the measured crossover;
- the torch backend (``device="torch-cpu"``) at ``--torch-envs``, and on the GPU
  (``device="cuda"``) at ``--cuda-envs`` where torch sees a CUDA device (else the report
  says why it was not measured); the GPU rows are env-steps per wall second against the
  same Pendulum-v1 on this machine's CPU, not against the CPU's dgemm
  (``experiments/gpu_check.sh`` runs them on a lent accelerator);
- the single env's step split into the plant's kernel call (``SealPlant.advance``) and the
  rest (the env's Python, NumPy and the wrappers), us per step;
- the vector env's block product ``X @ CT`` alone at 8-256 rows (GFLOP/s, one BLAS
  thread) and the cost of entering ``threadpool_limits`` once (the figures behind the block
  size, ``docs/throughput.md``);
- the same in thread CPU time (steps per second of the benchmark thread's CPU time, one core:
  Pendulum-v1, the single env, the 64-env vector env with the serial kernel), the figures a
  busy machine disturbs least (the parallel kernel's worker threads are not in it);
- the machine's dgemm rate: ``numpy.matmul`` of two 1000 x 1000 float64 matrices on one
  BLAS thread, the yardstick of the achieved GFLOP/s: a vector env step does ``n_sub``
  products of its ``(N, n_in) @ (n_in, n_out)`` linear operator, ``2 n_sub n_in n_out``
  flops per env-step (the seal's Newton, the tracker and Python are not counted);
- the speed task (issue 12; ``--speed-ids``, default ``DualRotorSealSpeed-v3`` and ``-v2``):
  the single env (``gymnasium.make``) and its native vector env at each ``--speed-envs``
  size with the serial kernel, the ``prange`` one (in the layer the process runs: the
  vector envs' default, TBB where it loads, unless ``NUMBA_THREADING_LAYER`` says) and the
  env's default (``parallel=None``: chosen by measured time), random actions (so every
  step restarts every env's acceleration), the functions of
  ``experiments/bench_speed_env.py``; reported as ratios to the same round's single speed
  env (target >= 4x). ``--speed-only`` measures these alone.

Vector rates are env-steps (``num_envs * steps``) per wall second over ``--vec-steps``
steps with random actions after 20 warm-up steps (which include the kernel choice's first
probes); resets are not in the timed steps (an episode is 2000 steps; the initial
``reset(seed=...)`` cost per env is printed). Those are the first steps of an episode,
the cheapest: under random actions the seal goes from full to partial contact along an
episode and a step costs ~1.3-1.5x more by its end (measured, docs/throughput.md). So the
default vector env is also measured over ``--episodes`` whole episodes of its 64 envs,
their autoreset included (the single env's rate includes its resets likewise): the rate
a training run sees, and the one the targets are judged by. BLAS runs one thread
everywhere; numba's threads are left to the ``prange`` kernel. No timing is asserted
anywhere. Done-when targets (issue 16): default vector env >= 2x Pendulum-v1 and >= 30%
of the dgemm rate; single env >= 0.4x Pendulum-v1.
"""

from __future__ import annotations

import argparse
import json
import os
import time
import warnings
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numba
import numpy as np
from bench_speed_env import single_rate as speed_single_rate  # (experiments/, beside this)
from bench_speed_env import vector_rate as speed_vector_rate
from threadpoolctl import ThreadpoolController, threadpool_limits

import dualrotor_gym  # noqa: F401  (registers DualRotorSeal-v0)

ID = "DualRotorSeal-v0"


def steps_per_second(env: gym.Env, n_steps: int, seed: int = 0,
                     clock: Callable[[], float] = time.perf_counter) -> float:
    """Steps per wall second (or per second of ``clock``) over ``n_steps`` random steps
    (after 200 warm-up steps)."""
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(n_steps + 200)]
    for a in actions[:200]:  # warm-up: compiled kernels loaded, caches filled
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    t0 = clock()
    for a in actions[200:]:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return n_steps / (clock() - t0)


def single_breakdown(env: gym.Env, n_steps: int, seed: int = 0) -> dict[str, float]:
    """Wall time per step of the single env (us, after 200 warm-up steps, resets included)
    and the part of it spent in the plant's kernel call (``SealPlant.advance``: the numba
    dispatch and the control step), the rest being the env's Python, the wrappers and
    NumPy."""
    plant = env.unwrapped.plant  # type: ignore[attr-defined]
    advance = plant.advance
    spent = [0.0]

    def timed() -> int:
        t0 = time.perf_counter()
        code = advance()
        spent[0] += time.perf_counter() - t0
        return int(code)

    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(n_steps + 200)]
    plant.advance = timed
    try:
        for i, a in enumerate(actions):
            if i == 200:
                spent[0], t0 = 0.0, time.perf_counter()
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        total = time.perf_counter() - t0
    finally:
        del plant.advance
    return {"step_us": 1e6 * total / n_steps, "kernel_us": 1e6 * spent[0] / n_steps}


def product_rates(n_in: int, n_out: int, rows: tuple[int, ...] = (8, 16, 32, 64, 256),
                  reps: int = 100) -> dict[int, float]:
    """GFLOP/s of the vector env's block product ``X @ CT`` (``(rows, n_in) @ (n_in,
    n_out)``; numpy's matmul on one BLAS thread, best thread CPU time of 3 runs of ``reps``
    products; the kernel calls scipy's OpenBLAS from numba, the same dgemm kernels)."""
    rng = np.random.default_rng(0)
    ct = rng.standard_normal((n_in, n_out))
    out: dict[int, float] = {}
    for m in rows:
        x, y = rng.standard_normal((m, n_in)), np.empty((m, n_out))
        best = np.inf
        for _ in range(3):
            t0 = time.thread_time()
            for _ in range(reps):
                np.matmul(x, ct, out=y)
            best = min(best, (time.thread_time() - t0) / reps)
        out[m] = 2.0 * m * n_in * n_out / best / 1e9
    return out


def threadpool_limit_cost(reps: int = 200) -> dict[str, float]:
    """Wall time (us) of limiting the BLAS threads to 1 and restoring them once: what doing
    it per step would cost the vector env, with a ``ThreadpoolController`` made once
    (``controller``: its ``limit``) and through ``threadpool_limits`` (``function``, which
    looks up the loaded libraries every time)."""
    controller = ThreadpoolController()
    out = {}
    for name, make in (("controller", lambda: controller.limit(limits=1, user_api="blas")),
                       ("function", lambda: threadpool_limits(1, user_api="blas"))):
        t0 = time.perf_counter()
        for _ in range(reps):
            with make():
                pass
        out[name] = 1e6 * (time.perf_counter() - t0) / reps
    return out


def vector_rate(n_envs: int, n_steps: int, seed: int = 0,
                clock: Callable[[], float] = time.perf_counter, **kwargs: Any
                ) -> dict[str, Any]:
    """Env-steps per wall second (or per second of ``clock``) of the native vector env, and
    its flops per env-step."""
    env = gym.make_vec(ID, num_envs=n_envs, vectorization_mode="vector_entry_point", **kwargs)
    t0 = time.perf_counter()
    env.reset(seed=seed)
    t_reset = (time.perf_counter() - t0) / n_envs
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(n_steps + 20)]
    for a in actions[:20]:
        env.step(a)
    t0 = clock()
    for a in actions[20:]:
        env.step(a)
    t_step = (clock() - t0) / (n_envs * n_steps)
    u = env.unwrapped
    n_in, n_out = u._CT[1].shape  # type: ignore[attr-defined]
    flops = 2.0 * u.template.plant.n_sub * n_in * n_out  # type: ignore[attr-defined]
    env.close()
    return {"steps_per_s": 1.0 / t_step, "reset_s_per_env": t_reset,
            "flops_per_env_step": flops, "ct_shape": (n_in, n_out)}


def vector_episode_rate(n_envs: int, episodes: int, seed: int = 0) -> float:
    """Transitions per wall second of the default vector env over ``episodes`` whole
    episodes of all ``n_envs`` envs (random actions; from the first step after the initial
    reset to the end of the last episode's autoreset step, which resets every env: the
    envs start together, so they end together). The cost of a step grows along an
    episode (the seal goes from full to partial contact under random actions), so this,
    not the first steps of an episode, is the rate a training run sees."""
    env = gym.make_vec(ID, num_envs=n_envs, vectorization_mode="vector_entry_point")
    env.reset(seed=seed)
    env.action_space.seed(seed)
    steps = int(env.unwrapped.max_episode_steps)  # type: ignore[attr-defined]
    actions = [env.action_space.sample() for _ in range(episodes * (steps + 1))]
    t0 = time.perf_counter()
    for a in actions:
        env.step(a)
    rate = episodes * steps * n_envs / (time.perf_counter() - t0)
    env.close()
    return rate


def dgemm_rate(n: int = 1000, reps: int = 3) -> float:
    """GFLOP/s of ``numpy.matmul`` of two ``n x n`` float64 matrices (best of ``reps``)."""
    rng = np.random.default_rng(0)
    a, b = rng.standard_normal((n, n)), rng.standard_normal((n, n))
    out = np.empty((n, n))
    np.matmul(a, b, out=out)
    best = np.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        np.matmul(a, b, out=out)
        best = min(best, time.perf_counter() - t0)
    return 2.0 * n ** 3 / best / 1e9


def torch_available() -> bool:
    try:
        import torch  # noqa: F401
    except ImportError:
        return False
    return True


def cuda_device() -> str | None:
    """The name of the CUDA device torch sees (None: no torch or no CUDA device)."""
    if not torch_available():
        return None
    import torch

    return str(torch.cuda.get_device_name(0)) if torch.cuda.is_available() else None


def speed_round(args: argparse.Namespace) -> dict[str, float]:
    """The speed task's figures once: per env id the single env, then the vector env at
    each size, serial, parallel and the env's choice (keys ``speed:ID:single``,
    ``speed:ID:vec_N_KIND``: env-steps per wall second; ``speed-cpu:...``: per CPU second
    of the process, all threads, which other processes' load hardly changes)."""
    r: dict[str, float] = {}
    for env_id in args.speed_ids:
        wall, cpu = speed_single_rate(args.speed_steps, "random", env_id)
        r[f"speed:{env_id}:single"], r[f"speed-cpu:{env_id}:single"] = wall, cpu
        for n in args.speed_envs:
            for kind, par in (("serial", False), ("parallel", True), ("auto", None)):
                wall, cpu = speed_vector_rate(n, args.speed_vec_steps, par, None,
                                              "random", env_id)
                r[f"speed:{env_id}:vec_{n}_{kind}"] = wall
                r[f"speed-cpu:{env_id}:vec_{n}_{kind}"] = cpu
    return r


def one_round(args: argparse.Namespace, envs: dict[str, gym.Env]) -> dict[str, float]:
    """Every figure once, in a fixed order (see the module notes)."""
    if args.speed_only:
        return speed_round(args)
    r: dict[str, float] = {"dgemm_gflops": dgemm_rate(),
                           "pendulum": steps_per_second(envs["pendulum"], args.steps),
                           "single": steps_per_second(envs["single"], args.steps)}
    d = vector_rate(64, args.vec_steps)
    r["vec_default"] = d["steps_per_s"]
    r["flops_per_env_step"] = d["flops_per_env_step"]
    r["reset_s_per_env"] = d["reset_s_per_env"]
    if args.episodes:
        r["vec_default_episode"] = vector_episode_rate(64, args.episodes)
    for n in args.vec_envs:
        for par in (False, True):
            key = f"vec_{n}_{'parallel' if par else 'serial'}"
            r[key] = vector_rate(n, args.vec_steps, parallel=par)["steps_per_s"]
    if args.torch_envs and torch_available():
        for n in args.torch_envs:
            r[f"torch_cpu_{n}"] = vector_rate(n, args.vec_steps, device="torch-cpu")[
                "steps_per_s"]
    if args.cuda_envs and cuda_device() is not None:
        for n in args.cuda_envs:  # (each step copies its outputs back: timed to the end)
            r[f"cuda_{n}"] = vector_rate(n, args.vec_steps, device="cuda")["steps_per_s"]
    b = single_breakdown(envs["single"], args.steps)
    r["single_step_us"], r["single_kernel_us"] = b["step_us"], b["kernel_us"]
    n_in, n_out = d["ct_shape"]
    for m, rate in product_rates(int(n_in), int(n_out)).items():
        r[f"product_{m}_gflops"] = rate
    # per second of this thread's CPU time (what other processes disturb least; one core)
    cpu = time.thread_time
    r["cpu_pendulum"] = steps_per_second(envs["pendulum"], args.steps, clock=cpu)
    r["cpu_single"] = steps_per_second(envs["single"], args.steps, clock=cpu)
    r["cpu_vec_64_serial"] = vector_rate(64, args.vec_steps, clock=cpu, parallel=False)[
        "steps_per_s"]
    r["pendulum_after"] = steps_per_second(envs["pendulum"], args.steps)
    return {**r, **speed_round(args)}


def summarise(rounds: list[dict[str, float]]) -> dict[str, Any]:
    """Per figure: best, spread (min, max) over the rounds, and ratios to the same round's
    Pendulum-v1 rate (the mean of its two measurements in that round)."""
    out: dict[str, Any] = speed_summary(rounds)
    if "pendulum" not in rounds[0]:  # --speed-only
        return out
    pend = [0.5 * (r["pendulum"] + r["pendulum_after"]) for r in rounds]
    dg = [r["dgemm_gflops"] for r in rounds]
    for key in (k for k in rounds[0] if not k.startswith("speed")):
        vals = [r[key] for r in rounds]
        e: dict[str, Any] = {"best": max(vals), "min": min(vals)}
        if key.startswith("cpu_") and key != "cpu_pendulum":  # to Pendulum-v1's CPU rate
            ratios = [r[key] / r["cpu_pendulum"] for r in rounds]
            e["x_pendulum"] = [min(ratios), max(ratios)]
        elif key not in ("dgemm_gflops", "flops_per_env_step", "reset_s_per_env",
                         "pendulum", "pendulum_after", "single_step_us", "single_kernel_us",
                         "cpu_pendulum") and not key.startswith("product_"):
            ratios = [v / p for v, p in zip(vals, pend, strict=True)]
            e["x_pendulum"] = [min(ratios), max(ratios)]
            if key.startswith(("vec", "torch")):
                fl = rounds[0]["flops_per_env_step"]
                frac = [v * fl / 1e9 / g for v, g in zip(vals, dg, strict=True)]
                e["gflops"] = [min(vals) * fl / 1e9, max(vals) * fl / 1e9]
                e["x_dgemm"] = [min(frac), max(frac)]
        out[key] = e
    return out


def speed_summary(rounds: list[dict[str, float]]) -> dict[str, Any]:
    """Per speed figure: best, min over the rounds and (vector rows) the ratios to the same
    round's single speed env, min and max."""
    out: dict[str, Any] = {}
    for key in (k for k in rounds[0] if k.startswith("speed")):
        vals = [r[key] for r in rounds]
        single = [r[key.rsplit(":", 1)[0] + ":single"] for r in rounds]
        ratios = [v / s for v, s in zip(vals, single, strict=True)]
        out[key] = {"best": max(vals), "min": min(vals), "x_single": [min(ratios), max(ratios)]}
    return out


def report_speed(s: dict[str, Any]) -> None:
    """The speed task's rows: env-steps per wall second, then per CPU second (min-best
    over the rounds), and the ratios to the same round's single speed env."""
    keys = [k for k in s if k.startswith("speed:")] + [k for k in s if k.startswith(
        "speed-cpu:")]
    for key in keys:
        per, (env_id, what) = ("CPU s" if key.startswith("speed-cpu") else "s"), key.split(
            ":")[1:]
        e = s[key]
        lo, hi = e["x_single"]
        target = "  (target >= 4x)" if what != "single" and per == "s" else ""
        name = f"{env_id} {what.replace('_', ' ')}"
        print(f"{name:40s} {e['min']:6.0f}-{e['best']:6.0f} env-steps/{per:5s} "
              f"x{lo:5.2f}-{hi:5.2f} single{target}")


def crossover(s: dict[str, Any], sizes: list[int]) -> int | None:
    """Smallest size where the prange kernel's best beat the serial one's."""
    for n in sorted(sizes):
        if s[f"vec_{n}_parallel"]["best"] > s[f"vec_{n}_serial"]["best"]:
            return n
    return None


def report(s: dict[str, Any], args: argparse.Namespace) -> None:
    la = s["load_average"]
    print(f"load average (1, 5, 15 min) at the start {la['start']}, at the end {la['end']}")
    if args.speed_only:
        report_speed(s)
        return

    def row(name: str, key: str, target: str = "") -> None:
        e = s[key]
        lo, hi = e["x_pendulum"]
        extra = ""
        if "x_dgemm" in e:
            extra = (f"  {e['gflops'][0]:5.1f}-{e['gflops'][1]:5.1f} GFLOP/s = "
                     f"{100 * e['x_dgemm'][0]:3.0f}-{100 * e['x_dgemm'][1]:3.0f}% of dgemm")
        print(f"{name:34s} {e['min']:9.0f}-{e['best']:9.0f} /s  x{lo:5.2f}-{hi:5.2f} "
              f"Pendulum{extra}  {target}")

    p = s["pendulum"]
    print(f"{args.repeat} rounds; ranges are min-max over the rounds, ratios to the same "
          f"round's Pendulum-v1; numba threads {numba.get_num_threads()}, layer "
          f"{layer_name()}")
    print(f"dgemm (numpy matmul 1000^3, 1 thread): {s['dgemm_gflops']['min']:.1f}-"
          f"{s['dgemm_gflops']['best']:.1f} GFLOP/s; flops per env-step "
          f"{s['flops_per_env_step']['best']:.0f}")
    print(f"Pendulum-v1:                        {p['min']:9.0f}-{p['best']:9.0f} /s")
    row("DualRotorSeal-v0 single", "single", "(target >= 0.4x)")
    row("vector default (64 envs, steps 21-)", "vec_default", "(target >= 2x, >= 30% dgemm)")
    if "vec_default_episode" in s:
        row("  ... whole episodes + autoreset", "vec_default_episode",
            "(the same targets, at the rate training sees)")
    best_key = max((k for k in s if k.startswith("vec_") and not k.startswith("vec_default")),
                   key=lambda k: s[k]["best"])
    row(f"vector best ({best_key[4:]})", best_key)
    for k in sorted((k for k in s if k.startswith("vec_") and not k.startswith("vec_default")),
                    key=lambda k: (int(k.split("_")[1]), k)):
        row(f"  vector {k[4:]}", k)
    for k in (k for k in s if k.startswith("torch")):
        row(f"torch backend, CPU ({k.split('_')[-1]} envs)", k)
    gpu = cuda_device()
    if gpu is not None and any(k.startswith("cuda_") for k in s):
        print(f"torch backend on the GPU: {gpu}")
        for k in (k for k in s if k.startswith("cuda_")):
            row(f"torch backend, GPU ({k.split('_')[-1]} envs)", k)
    else:
        why = "torch sees no CUDA device"
        if not args.cuda_envs:
            why = "not asked (--cuda-envs)"
        elif not torch_available():
            why = "torch is not installed"
        print(f"torch backend, GPU: not measured ({why})")
    st, ke = s["single_step_us"], s["single_kernel_us"]
    print(f"single env step {st['min']:.0f}-{st['best']:.0f} us, of which the plant's kernel "
          f"call (SealPlant.advance) {ke['min']:.0f}-{ke['best']:.0f} us")
    prods = sorted((int(k.split("_")[1]), s[k]) for k in s if k.startswith("product_"))
    print("block product X @ CT alone (1 BLAS thread, thread CPU time), GFLOP/s: " + ", ".join(
        f"{m} rows {e['min']:.1f}-{e['best']:.1f}" for m, e in prods))
    tl = s["threadpool_limit_us"]
    print(f"BLAS threads limited to 1 and restored once: {tl['controller']:.0f} us with a "
          f"ThreadpoolController made once, {tl['function']:.0f} us by threadpool_limits")
    cp, cs, cv = s["cpu_pendulum"], s["cpu_single"], s["cpu_vec_64_serial"]
    print(f"per second of thread CPU time (one core; least disturbed by other processes): "
          f"Pendulum-v1 {cp['min']:.0f}-{cp['best']:.0f}/s; single env {cs['min']:.0f}-"
          f"{cs['best']:.0f}/s x{cs['x_pendulum'][0]:.2f}-{cs['x_pendulum'][1]:.2f}; vector "
          f"64 envs serial kernel {cv['min']:.0f}-{cv['best']:.0f} env-steps/s "
          f"x{cv['x_pendulum'][0]:.2f}-{cv['x_pendulum'][1]:.2f}")
    c = crossover(s, args.vec_envs)
    where = f"none up to {max(args.vec_envs)}" if c is None else str(c)
    print(f"parallel/serial crossover: {where} envs (smallest size where prange was faster)")
    report_speed(s)


def layer_name() -> str:
    try:
        return str(numba.threading_layer())
    except ValueError:
        return "none launched"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--vec-envs", type=int, nargs="*", default=[16, 64, 256])
    ap.add_argument("--vec-steps", type=int, default=200)
    ap.add_argument("--episodes", type=int, default=1,
                    help="whole episodes of the default vector env per round (0: none)")
    ap.add_argument("--torch-envs", type=int, nargs="*", default=[64])
    ap.add_argument("--cuda-envs", type=int, nargs="*", default=[1024, 4096])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--speed-ids", nargs="*",
                    default=["DualRotorSealSpeed-v3", "DualRotorSealSpeed-v2"])
    ap.add_argument("--speed-envs", type=int, nargs="*", default=[16, 64, 128])
    ap.add_argument("--speed-steps", type=int, default=600)
    ap.add_argument("--speed-vec-steps", type=int, default=150)
    ap.add_argument("--speed-only", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    load_start = os.getloadavg()
    warnings.simplefilter("ignore", DeprecationWarning)  # v0 is out of date (on purpose)
    with threadpool_limits(1, user_api="blas"):
        envs = {"pendulum": gym.make("Pendulum-v1"), "single": gym.make(ID)}
        rounds = [one_round(args, envs) for _ in range(args.repeat)]
    s = summarise(rounds)
    s["load_average"] = {"start": load_start, "end": os.getloadavg()}  # 1, 5, 15 min
    s["cuda_device"] = cuda_device()
    if not args.speed_only:
        s["crossover_envs"] = crossover(s, args.vec_envs)
        s["threadpool_limit_us"] = threadpool_limit_cost()
    if args.json:
        print(json.dumps({"summary": s, "rounds": rounds}))
        return
    report(s, args)


if __name__ == "__main__":
    main()
