"""The executor (:mod:`dualrotor_gym.parallel`): the same results, in input order, on every
backend (serial, local processes, Ray); a failed task named by its inputs with the finished
results kept; the CLI's ``--jobs`` / ``--ray`` giving the same output.

The Ray tests start one local instance for the module (``ray.init(num_cpus=2)``) and skip
where the ``ray`` extra is not installed (``make test`` installs it)."""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Iterator
from typing import Any

import pytest
from scripts import load_script

from dualrotor_gym.cli import main
from dualrotor_gym.errors import ParameterError
from dualrotor_gym.parallel import SERIAL, Backend, TaskError, map_tasks


@pytest.fixture(scope="module")
def ray_local() -> Iterator[Any]:
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


def _backends(ray_local: Any) -> list[Backend]:
    return [SERIAL, Backend(jobs=2), Backend(ray=True)]


def test_backend_checks() -> None:
    assert [b.name for b in (SERIAL, Backend(jobs=3), Backend(ray="auto"))] == \
        ["serial", "processes", "ray"]
    for bad in ({"jobs": 0}, {"jobs": 1.5}, {"jobs": True}, {"ray": ""}, {"ray": 3},
                {"jobs": 2, "ray": True}):
        with pytest.raises(ParameterError):
            Backend(**bad)
    with pytest.raises(ParameterError, match="Backend"):
        map_tasks(math.sqrt, [1.0], backend="serial")  # type: ignore[arg-type]


def test_same_results_in_input_order(ray_local: Any) -> None:
    xs = [float(x) for x in range(40, 0, -1)]
    expected = [math.sqrt(x) for x in xs]
    for backend in _backends(ray_local):
        assert map_tasks(math.sqrt, xs, backend=backend) == expected, backend
        # shared: sent once per worker, passed first to every call
        assert map_tasks(math.pow, xs, backend=backend, shared=2.0) == \
            [2.0 ** x for x in xs], backend
    assert map_tasks(math.sqrt, [], backend=Backend(jobs=2)) == []


def _pid_after(seconds: float) -> int:
    time.sleep(seconds)
    return os.getpid()


def test_processes_backend_computes_here_too() -> None:
    # --jobs N: this process and N - 1 spawned workers compute (this one starts at once
    # while the worker imports); 50 tasks of 0.1 s: a worker's start-up (~1-3 s) leaves
    # several to this process, and the worker, once up, takes some
    pids = map_tasks(_pid_after, [0.1] * 50, backend=Backend(jobs=2))
    assert os.getpid() in pids
    assert len(set(pids)) == 2


def test_failed_task_named_and_partial_results_kept(ray_local: Any) -> None:
    xs = [4.0, -1.0, 9.0, -4.0, 16.0]
    for backend in _backends(ray_local):
        with pytest.raises(TaskError) as info:
            map_tasks(math.sqrt, xs, backend=backend)
        err = info.value
        assert isinstance(err, RuntimeError)
        msg = str(err)
        assert "task 1 of 5" in msg and "its inputs: -1.0" in msg and "ValueError" in msg
        assert "(1 more failed)" in msg, msg
        assert err.index == 1 and err.inputs == -1.0
        assert err.results == [2.0, None, 3.0, None, 4.0], backend
        assert sorted(err.failed) == [1, 3]
        assert isinstance(err.__cause__, ValueError)


def _stability_json(capsys: pytest.CaptureFixture[str], *options: str) -> dict[str, Any]:
    assert main(["stability", "--k-s-range", "1e7", "5e7", "2", "--mu-range", "0.1", "0.5",
                 "2", "--n-modes", "10", "--json", *options]) == 0
    doc: dict[str, Any] = json.loads(capsys.readouterr().out)
    return doc


def test_cli_stability_identical_for_jobs_and_ray(ray_local: Any,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    serial = _stability_json(capsys, "--jobs", "1")
    assert serial == _stability_json(capsys)  # --jobs 1 is the default
    # exact equality (no tolerance): every task runs the same arithmetic on one BLAS thread
    assert _stability_json(capsys, "--jobs", "2") == serial
    assert _stability_json(capsys, "--ray") == serial
    assert len(serial["growth_per_s"]) == 2 and len(serial["growth_per_s"][0]) == 2


def test_cli_parallel_options_checked(capsys: pytest.CaptureFixture[str]) -> None:
    for bad in (["--jobs", "0"], ["--jobs", "2", "--ray"]):
        with pytest.raises(SystemExit):
            main(["stability", *bad])
        assert "--jobs" in capsys.readouterr().err


def test_evaluate_same_document_on_every_backend(ray_local: Any) -> None:
    from agents.evaluate import evaluate

    kw: dict[str, Any] = {"episodes": 3, "seed": 1, "progress": False,
                          "max_episode_steps": 40}
    serial = evaluate("DualRotorSeal-v1", "zero", **kw)
    assert evaluate("DualRotorSeal-v1", "zero", backend=Backend(jobs=2), **kw) == serial
    assert evaluate("DualRotorSeal-v1", "zero", backend=Backend(ray=True), **kw) == serial


def test_benchmark_seed_resumes_from_its_checkpoint(tmp_path: Any,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """A seed folder with its config and a checkpoint but no result (a killed worker) is
    resumed, a complete one reused, an empty one trained anew (``train`` stubbed)."""
    import dataclasses

    import agents.train_ppo as tp
    from agents.ppo import CONFIG_FILE, MODEL_FILE, VECNORM_FILE

    bench = load_script("experiments/benchmark/run.py", "benchmark_run_parallel")
    base = dataclasses.replace(tp.PPOConfig.tuned("DualRotorSeal-v1"), total_timesteps=100)
    calls: list[tuple[Any, str, bool]] = []

    class _Model:
        def get_env(self) -> None:
            return None

    def fake_train(cfg: Any, out: Any, *, resume: bool = False, **_: Any) -> _Model:
        calls.append((cfg, out.name, resume))
        return _Model()

    monkeypatch.setattr(tp, "train", fake_train)
    for s, result in ((1, None), (2, {"num_timesteps": 100})):  # killed; complete
        d = tmp_path / f"seed_{s}"
        cfg = dataclasses.replace(base, seed=s)
        meta = {**cfg.to_json(), **({"result": result} if result else {})}
        ck = d / tp.CHECKPOINT_DIR / "step_50"
        ck.mkdir(parents=True)
        for f in (MODEL_FILE, VECNORM_FILE):
            (ck / f).write_text("")
            (d / f).write_text("")
        (ck / "state.json").write_text(json.dumps({"num_timesteps": 50}))
        (d / CONFIG_FILE).write_text(json.dumps(meta))
    out = [bench.train_seed((base, tmp_path, False, False), s) for s in range(3)]
    assert [c[1:] for c in calls] == [("seed_0", False), ("seed_1", True)]
    assert calls[1][0] is None  # resume: the run's own config
    assert out[1][1]["resumed_from_step"] == 50 and out[2][1]["reused"] is True
