"""The executor (:mod:`dualrotor_gym.parallel`): the same results, in input order, on every
backend (serial, local processes, Ray); a failed task named by its inputs with the finished
results kept; the CLI's ``--jobs`` / ``--ray`` giving the same output.

The Ray tests start one local instance for the module (``ray.init(num_cpus=2)``) and skip
where the ``ray`` extra is not installed (``make test`` installs it)."""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from typing import Any

import pytest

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
