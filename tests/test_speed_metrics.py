"""Run-up metrics on a synthetic speed trace with known answers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from agents.speed_metrics import SPEED_METRICS, SpeedTrace, speed_metrics


def _trace() -> SpeedTrace:
    lp = np.array([1000, 2000, 2756, 3000, 5000, 9000, 9950, 10100, 10000, 10000], float)
    x = np.tile([10.0, 0.0], (10, 1))
    x[2], x[4] = (3.0, 4.0), (0.0, 1.0)
    return SpeedTrace(t=0.01 * np.arange(1, 11), reward=np.ones(10), lp_rpm=lp,
                      hp_rpm=1.3 * lp, target_rpm=(10000.0, 13000.0),
                      growth=np.array([1, -1, 2, 0, 0.5, -3, -3, -3, -3, -3], float),
                      displacement=x, residual=np.full((10, 2), 2.0),
                      force=np.full((10, 4), 3.0), status="ok")


def test_speed_metrics_known_answers() -> None:
    m = speed_metrics(_trace())
    assert set(m) == set(SPEED_METRICS)
    assert m["return"] == 10.0
    # first step inside 1%: LP 9950 (|50| <= 100) with HP 12935 (|65| <= 130), t = 0.07 s
    assert m["time_to_target_s"] == pytest.approx(0.07, rel=1e-12)
    assert m["overshoot"] == pytest.approx(0.01, rel=1e-12)  # (10100 - 10000) / 10000
    assert m["unstable_time_s"] == pytest.approx(0.03, rel=1e-12)  # 3 steps with growth > 0
    # near a critical (5%): step 2 (LP at 2756) and step 4 (HP 6500 within 5% of 6479)
    assert m["crossing_peak_m"] == 5.0  # hypot(3, 4)
    assert m["crossing_rms_m"] == pytest.approx(math.sqrt(6.5), rel=1e-14)  # (9+16+0+1)/4
    assert m["nonsync_rms_m"] == 2.0 and m["effort"] == 3.0 and m["failure"] == 0.0


def test_never_in_band_and_no_crossing_give_nan() -> None:
    tr = _trace()
    lp = np.full(10, 6000.0)  # 6000 / 7800 rpm: no critical within 5%, target never met
    m = speed_metrics(SpeedTrace(tr.t, tr.reward, lp, 1.3 * lp, tr.target_rpm, tr.growth,
                                 tr.displacement, tr.residual, tr.force, "rub"))
    assert math.isnan(m["time_to_target_s"]) and math.isnan(m["crossing_peak_m"])
    assert m["overshoot"] == 0.0 and m["failure"] == 1.0


# ---------------------------------------------------------------------- the protocol
def test_evaluate_reports_the_run_up_metrics() -> None:
    """``evaluate`` on the speed task: the run-up metrics in the protocol's contract, equal
    to :func:`speed_metrics` of the same episodes, with a known time to the band.

    Start 10 rad/s (95.5 rpm) below a 9095.5 rpm target: the ramp closes 600 rad/s^2 x
    0.5 ms = 0.3 rad/s a step (HP the same fraction: its limit is the ratio's), and the 1%
    band (9.52 rad/s) is entered after 2 steps (10 - 0.3 k <= 9.52: k >= 1.6), t = 1 ms.
    No critical lies within 5% of 9000..9095 rpm LP or of its HP speeds (~11,700 rpm)."""
    import gymnasium as gym
    from threadpoolctl import threadpool_limits

    from agents import make_agent
    from agents.evaluate import episode_seeds, evaluate, format_table
    from agents.speed_metrics import SPEED_UNITS, speed_rollout

    env_id, kw = "DualRotorSealSpeed-v1", {"start_rpm": 9000.0,
                                           "target_rpm": 9000.0 + 10.0 * 30 / np.pi}
    doc = evaluate(env_id, "ramp", 2, seed=1, env_kwargs=kw, max_episode_steps=40,
                   progress=False)
    names = [m for m in SPEED_METRICS if m != "failure"]
    assert list(doc["metrics"]) == names and doc["units"] == SPEED_UNITS
    assert doc["episode_seeds"] == episode_seeds(1, 2) and doc["failure_rate"] == 0.0
    json.dumps(doc, allow_nan=False)  # strict JSON: the NaN crossing metrics are None
    per = doc["per_episode"]
    assert per["time_to_target_s"] == [pytest.approx(1e-3, rel=1e-9)] * 2
    # the ramp aims from float32 observations of the speed and the target (each off by up
    # to ~1466 rad/s x 2^-24 = 8.7e-5 rad/s): it may overshoot by two such errors over the
    # 952 rad/s target, 1.9e-7 relative
    assert all(0.0 <= o <= 1.9e-7 for o in per["overshoot"])
    assert per["crossing_peak_m"] == [None, None]
    assert per["steps"] == [40, 40] and per["status"] == ["ok", "ok"]
    with threadpool_limits(1):  # as evaluate builds its env: the model's BLAS round-off
        env = gym.make(env_id, max_episode_steps=40, **kw)
    agent = make_agent("ramp", env)
    for i, s in enumerate(doc["episode_seeds"]):
        m = speed_metrics(speed_rollout(env, agent, s))
        assert per["return"][i] == m["return"] and per["effort"][i] == m["effort"]
        assert per["nonsync_rms_m"][i] == m["nonsync_rms_m"]
    assert doc["metrics"]["return"]["mean"] == pytest.approx(np.mean(per["return"]),
                                                             rel=1e-15)
    text = format_table(doc)
    assert all(m in text for m in names)


def test_cli_evaluates_the_speed_task(capsys: pytest.CaptureFixture[str]) -> None:
    from agents.evaluate import evaluate
    from dualrotor_gym.cli import main

    argv = ["evaluate", "--env", "DualRotorSealSpeed-v1", "--agent", "planner",
            "--episodes", "1", "--max-episode-steps", "10", "--json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc == evaluate("DualRotorSealSpeed-v1", "planner", 1, max_episode_steps=10,
                           progress=False)
    assert "time_to_target_s" in doc["metrics"]
