"""The evaluation protocol (agents.evaluate) and ``dualrotor-gym evaluate``.

Episodes are kept short with ``max_episode_steps`` (a Gymnasium TimeLimit; 50-200 steps =
25-100 ms) except the one full 1 s episode that checks the growth-rate estimator on the
plant itself; the whole file runs in ~5 s (the env's numba kernels cached).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scripts import load_script

from agents.evaluate import (
    GROWTH_WINDOW_S,
    METRICS,
    EpisodeTrace,
    aggregate,
    bootstrap_ci,
    episode_metrics,
    episode_seeds,
    evaluate,
    format_table,
    growth_rate,
)
from dualrotor_gym.cli import main

ENV = "DualRotorSeal-v0"


def _check_contract(doc: dict[str, Any], n: int) -> None:
    assert doc["env"] == ENV and isinstance(doc["agent"], str) and doc["episodes"] == n
    assert set(doc["metrics"]) == set(METRICS)
    for m in doc["metrics"].values():
        assert {"mean", "std", "iqm", "ci95"} <= set(m)
        assert isinstance(m["mean"], float) and isinstance(m["iqm"], float)
        assert m["std"] is None if n == 1 else isinstance(m["std"], float)
        lo, hi = m["ci95"]
        assert isinstance(lo, float) and isinstance(hi, float) and lo <= m["mean"] <= hi
    assert isinstance(doc["failure_rate"], float) and 0.0 <= doc["failure_rate"] <= 1.0
    assert len(doc["episode_seeds"]) == n
    for k in (*METRICS, "failure", "status", "steps", "seal"):
        assert len(doc["per_episode"][k]) == n
    json.dumps(doc, allow_nan=False)  # strict JSON: no NaN or inf anywhere


# ---------------------------------------------------------------------- seeds
def test_episode_seeds_are_published_and_prefix_stable() -> None:
    s20 = episode_seeds(7, 20)
    assert s20 == [int(v) for v in np.random.SeedSequence(7).generate_state(20)]
    assert episode_seeds(7, 5) == s20[:5]  # a shorter run evaluates a prefix
    assert len(set(s20)) == 20 and episode_seeds(8, 5) != s20[:5]
    with pytest.raises(ValueError, match="episodes must be an integer >= 1"):
        episode_seeds(0, 0)
    with pytest.raises(ValueError, match="seed must be an integer >= 0"):
        episode_seeds(-1, 3)


# ---------------------------------------------------------------------- aggregates
def test_aggregate_closed_forms() -> None:
    x = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 1000.0])
    a = aggregate(x)
    # IQM of 8 values drops 2 at each end: mean(3, 4, 5, 6) = 4.5, blind to the outlier
    assert a["iqm"] == pytest.approx(4.5, rel=1e-12)
    assert a["mean"] == pytest.approx(1028.0 / 8, rel=1e-12)
    assert a["std"] == pytest.approx(float(np.std(x, ddof=1)), rel=1e-12)
    assert aggregate([1.0, 2.0, 3.0, 4.0])["std"] == pytest.approx(math.sqrt(5.0 / 3.0))
    # non-finite values are left out and counted
    b = aggregate([1.0, float("nan"), 3.0])
    assert b["n"] == 2 and b["mean"] == pytest.approx(2.0)
    one = aggregate([2.5])
    assert one["std"] is None and one["ci95"] == [2.5, 2.5] and one["iqm"] == 2.5
    assert aggregate([float("nan")]) == {"mean": None, "std": None, "iqm": None,
                                         "ci95": [None, None], "n": 0}


def test_bootstrap_ci_of_the_mean() -> None:
    rng = np.random.default_rng(1)
    widths = {}
    for n in (25, 400):
        x = rng.normal(3.0, 1.0, n)
        lo, hi = bootstrap_ci(x, seed=0)
        assert lo < x.mean() < hi
        assert (lo, hi) == bootstrap_ci(x, seed=0)  # seeded: reproducible
        widths[n] = hi - lo
        # normal theory: width 2 * 1.96 * s / sqrt(n). 15% covers the bootstrap's own
        # Monte-Carlo error (2000 resamples: ~3% on each percentile) and its small-sample
        # narrowness (the plug-in std is sqrt((n-1)/n) of s: 2% at n = 25)
        assert widths[n] == pytest.approx(2 * 1.959964 * x.std(ddof=1) / math.sqrt(n),
                                          rel=0.15)
    assert widths[400] < widths[25] / 3  # ~ sqrt(400 / 25) = 4 times narrower
    with pytest.raises(ValueError, match="at least one value"):
        bootstrap_ci([])


# ---------------------------------------------------------------------- growth rate
def _ripple_bound(f_hz: float, sigma: float, n_windows: int = 10) -> float:
    """Worst-case error (1/s) of the windowed least-squares slope for a single-channel
    ``exp(sigma t) sin(2 pi f t)``. Per window of W s (Theta = 2 pi f W radians), the
    mean square is the ``exp(2 sigma t)``-weighted mean of ``(1 - cos(2 theta)) / 2``; by
    the second mean-value theorem the cosine's weighted mean is at most g / Theta, with
    g = x / (1 - exp(-x)), x = 2 |sigma| W, the weight's max over its mean (g = 1 for
    sigma = 0). So ln R_j is off by at most d = -0.5 ln(1 - g / Theta) (the weight's own
    mean is the same factor for every window: no slope). A least-squares slope of errors
    |d_j| <= d at centred window times tau_j is at most d * sum|tau_j| / sum tau_j^2."""
    theta = 2 * math.pi * f_hz * GROWTH_WINDOW_S
    x = 2 * abs(sigma) * GROWTH_WINDOW_S
    g = x / -math.expm1(-x) if x > 0 else 1.0
    d = -0.5 * math.log(1 - g / theta)
    tau = GROWTH_WINDOW_S * (np.arange(n_windows) - (n_windows - 1) / 2)
    return float(d * np.sum(np.abs(tau)) / np.sum(tau * tau))


@pytest.mark.parametrize("sigma", [4.0, -6.0, 12.0])
def test_growth_rate_recovers_an_exponential(sigma: float) -> None:
    dt, n, f = 5e-4, 2000, 59.0  # the env's control rate, 1 s, the fan mode
    t = dt * np.arange(1, n + 1)
    e = 3e-8 * np.exp(sigma * t) * np.sin(2 * np.pi * f * t + 0.3)
    est = growth_rate(t, e)
    assert est == pytest.approx(sigma, abs=_ripple_bound(f, sigma))  # 10 windows
    assert growth_rate(t, 1e6 * e) == pytest.approx(est, abs=1e-9)  # unit-free
    # a circular whirl (x = cos, y = sin) has no ripple at all: exact to rounding
    xy = 3e-8 * np.exp(sigma * t)[:, None] * np.stack([np.cos(2 * np.pi * f * t),
                                                        np.sin(2 * np.pi * f * t)], axis=1)
    assert growth_rate(t, xy) == pytest.approx(sigma, abs=1e-9)


def test_growth_rate_short_and_bad_records() -> None:
    t = 5e-4 * np.arange(1, 15)
    assert math.isnan(growth_rate(t, np.sin(t)))  # 7 samples in the last half: too few
    with pytest.raises(ValueError, match="same number of samples"):
        growth_rate(t, np.zeros(3))
    with pytest.raises(ValueError, match="window_s"):
        growth_rate(t, np.sin(t), window_s=0.0)


def test_episode_metrics_closed_form() -> None:
    n = 40
    x = np.tile([3e-6, 4e-6, 0.0, 1e-6], (n, 1))  # 2#: radius 5 um; 3#: 1 um
    x[-1] = np.nan  # a diverged last step: dropped
    tr = EpisodeTrace(seed=0, t=5e-4 * np.arange(1, n + 1), reward=-np.ones(n),
                      displacement=x, residual=np.full((n, 4), 2e-7),
                      force=np.tile([30.0, -40.0, 0.0, 0.0], (n, 1)), terminated=True,
                      truncated=False, status="diverged")
    m = episode_metrics(tr)
    assert m["return"] == -n and m["failure"] == 1.0
    assert m["peak_m"] == pytest.approx(5e-6, rel=1e-12)
    assert m["rms_m"] == pytest.approx(math.sqrt((9 + 16 + 0 + 1) / 4) * 1e-6, rel=1e-12)
    assert m["nonsync_rms_m"] == pytest.approx(2e-7, rel=1e-12)
    assert m["effort"] == pytest.approx(25.0, rel=1e-12)  # sqrt((900 + 1600) / 4) N
    assert m["growth_rate"] == pytest.approx(0.0, abs=1e-9)  # constant amplitude


# ---------------------------------------------------------------------- the protocol
def test_evaluate_contract_and_determinism() -> None:
    kw: dict[str, Any] = {"episodes": 3, "split": "train", "max_episode_steps": 60,
                          "progress": False}
    a = evaluate(ENV, "zero", seed=3, **kw)
    _check_contract(a, 3)
    assert a["split"] == "train" and a["max_episode_steps"] == 60
    assert a["per_episode"]["steps"] == [60, 60, 60] and a["failure_rate"] == 0.0
    assert a["metrics"]["effort"]["mean"] == 0.0  # the zero agent applies no force
    assert a["episode_seeds"] == episode_seeds(3, 3)
    b = evaluate(ENV, "zero", seed=3, **kw)
    assert json.dumps(a) == json.dumps(b)  # equal seeds: identical results
    c = evaluate(ENV, "zero", seed=4, **kw)
    assert c["episode_seeds"] != a["episode_seeds"]
    assert c["per_episode"]["seal"] != a["per_episode"]["seal"]  # other train draws
    assert c["per_episode"]["return"] != a["per_episode"]["return"]


def test_growth_rate_of_the_uncontrolled_plant_matches_its_linearisation() -> None:
    """Uncontrolled, the default unstable seal (k_s 5e7, mu 0.3, N0 50) grows from a 0.1 um
    perturbation to a few um in 1 s, far from contact loss (~50 um): the mode follows
    the seal-linearised model, so the estimated final rate is the linear one
    (info['growth_rate'], ~4 1/s) up to the estimator's windowing bound."""
    r = evaluate(ENV, "zero", 1, seed=0, progress=False)
    measured, linear = r["per_episode"]["growth_rate"][0], r["per_episode"][
        "linear_growth_rate"][0]
    assert linear > 3.0
    assert measured == pytest.approx(linear, abs=_ripple_bound(59.0, linear))


def test_rub_is_a_failure_that_keeps_its_metrics() -> None:
    """A 0.2 um rub clearance (below the unbalance response, ~0.5 um peak) ends the first
    episode early: a failure, metrics up to the rub."""
    r = evaluate(ENV, "zero", 2, seed=0, env_kwargs={"rub_clearance": 2e-7},
                 max_episode_steps=200, progress=False)
    assert r["failure_rate"] == 1.0 and r["per_episode"]["status"] == ["rub", "rub"]
    assert all(s < 200 for s in r["per_episode"]["steps"])
    assert all(p >= 2e-7 for p in r["per_episode"]["peak_m"])
    assert r["env_kwargs"] == {"rub_clearance": 2e-7}


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"episodes": 0}, "episodes must be an integer >= 1"),
    ({"split": "validation"}, "split must be one of"),
    ({"agent_spec": "random"}, "unknown agent 'random'"),
    ({"env_kwargs": [1, 2]}, "env_kwargs must be a JSON object"),
    ({"env_kwargs": {"not_an_argument": 1}}, "env_kwargs rejected by DualRotorSeal-v0"),
    ({"env_id": "CartPole-v9"}, "unknown environment 'CartPole-v9'"),
    ({"split": "test", "env_kwargs": {"split": "train"}}, "conflicts"),
    ({"max_episode_steps": 0}, "max_episode_steps must be an integer >= 1"),
])
def test_bad_inputs_are_clear_errors(kwargs: dict[str, Any], message: str) -> None:
    args: dict[str, Any] = {"env_id": ENV, "agent_spec": "zero", "episodes": 1,
                            "max_episode_steps": 5, "progress": False, **kwargs}
    with pytest.raises(ValueError, match=message):
        evaluate(**args)


# ---------------------------------------------------------------------- CLI
def test_cli_json_contract(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["evaluate", "--env", ENV, "--agent", "zero", "--episodes", "2", "--seed", "5",
            "--split", "test", "--env-kwargs", '{"sensor_noise": 1e-8}',
            "--max-episode-steps", "50", "--json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    _check_contract(doc, 2)
    assert doc["agent"] == "zero" and doc["split"] == "test" and doc["seed"] == 5
    assert doc["env_kwargs"] == {"sensor_noise": 1e-8, "split": "test"}
    expected = evaluate(ENV, "zero", 2, seed=5, split="test",
                        env_kwargs={"sensor_noise": 1e-8}, max_episode_steps=50,
                        progress=False)
    assert doc == expected  # the CLI adds nothing of its own


def test_cli_table_and_errors(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["evaluate", "--episodes", "1", "--max-episode-steps", "20"]) == 0
    out = capsys.readouterr().out
    assert "agent zero" in out and "nonsync_rms_m" in out and "failure rate" in out
    assert main(["evaluate", "--agent", "nope", "--episodes", "1"]) == 2
    assert "unknown agent 'nope'" in capsys.readouterr().err
    assert main(["evaluate", "--env-kwargs", "{bad json"]) == 2
    assert "--env-kwargs must be a JSON object" in capsys.readouterr().err
    assert main(["evaluate", "--env-kwargs", "[1]"]) == 2
    assert "--env-kwargs must be a JSON object" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["evaluate", "--episodes", "0"])


def test_format_table_lists_every_metric() -> None:
    doc = evaluate(ENV, "zero", 1, max_episode_steps=20, progress=False)
    text = format_table(doc)
    assert all(m in text for m in METRICS) and "95% CI of mean" in text


def test_cli_does_not_import_agents() -> None:
    """The package must not depend on agents: the CLI imports them inside ``evaluate``."""
    code = "import sys, dualrotor_gym.cli; sys.exit('agents' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


# ---------------------------------------------------------------------- benchmark script
def test_benchmark_run_speed_delegates_to_the_speed_benchmark(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """``run.py --speed`` runs ``speed.py`` (issue 12: the speed table and figure from the
    benchmark's entry point) with the options given and its own defaults otherwise."""
    import sys

    bench = load_script("experiments/benchmark/run.py", "benchmark_run")
    here = str(Path(bench.__file__).parent)
    monkeypatch.syspath_prepend(here)  # run.py imports speed.py from its folder
    import speed

    got: list[list[str]] = []
    monkeypatch.setattr(speed, "main", lambda argv=None: got.append(list(argv)))
    assert bench.main(["--speed"]) == 0
    assert bench.main(["--speed", "--episodes", "5", "--seed", "2", "--out", "/x"]) == 0
    assert got == [["--seed", "0"], ["--seed", "2", "--episodes", "5", "--out", "/x"]]
    quick = bench.speed_argv(bench._parser().parse_args(["--speed", "--quick", "--out", "/y"]))
    assert quick == ["--seed", "0", "--episodes", "1", "--max-steps", "50", "--out", "/y"]
    sys.modules.pop("speed", None)


def test_benchmark_reports_missing_agents(monkeypatch: pytest.MonkeyPatch) -> None:
    """experiments/benchmark/run.py: a missing policy is a 'Not evaluated' line of the
    report, not a crash; the document is strict JSON and the table has the agent's row."""
    bench = load_script("experiments/benchmark/run.py", "benchmark_run")
    monkeypatch.setattr(bench, "AGENTS", {"DualRotorSeal-v0": ("zero", "ppo:/nonexistent/policy")})
    monkeypatch.setattr(bench, "CASES", {"DualRotorSeal-v0": {"unstable": {}}})
    args = bench._parser().parse_args(["--env", "DualRotorSeal-v0",
                                       "--episodes", "2", "--max-episode-steps", "30",
                                       "--no-figure", "--no-progress",
                                       "--env-kwargs", '{"observe_velocity": true}'])
    doc = bench.run(args)
    json.dumps(doc, allow_nan=False)
    zero, missing = doc["cells"]
    assert zero["ok"] and zero["result"]["per_episode"]["steps"] == [30, 30]
    assert not missing["ok"] and missing["missing"]
    assert "FileNotFoundError" in missing["error"]
    md = bench.markdown(doc)
    assert "\n| zero | " in md and "Not evaluated: `ppo:/nonexistent/policy` (missing" in md
    assert "Uncontrolled, unstable case: final growth rate" in md
