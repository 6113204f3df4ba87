"""``render_mode="human"`` of both envs, headless: pyplot on Agg (this test's backend).

The window itself cannot be shown in CI; these tests drive the same code path into an
off-screen pyplot figure, and the interactive branch with ``plt.show`` mocked.
"""

from __future__ import annotations

import logging
import pickle
import warnings

import gymnasium as gym
import matplotlib
import numpy as np
import pytest

import dualrotor_gym  # noqa: F401  (registers the ids)
from dualrotor_gym.envs import render as rd
from dualrotor_gym.envs.seal_env import DualRotorSealEnv
from dualrotor_gym.envs.speed_env import DualRotorSealSpeedEnv

matplotlib.use("Agg")
import matplotlib.pyplot as plt

ZERO = np.zeros(4, dtype=np.float32)


def _human(cls: type = DualRotorSealEnv, **kw: object) -> DualRotorSealEnv:
    """A human-mode env made with warnings as errors (the headless fallback only logs)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env: DualRotorSealEnv = cls(k_s=1e7, render_mode="human", **kw)
    return env


def _lines(fig: object) -> int:
    return sum(len(ax.lines) for ax in fig.axes)  # type: ignore[attr-defined]


def test_metadata_lists_both_modes_and_bad_mode_is_rejected() -> None:
    assert set(DualRotorSealEnv.metadata["render_modes"]) == {"rgb_array", "human"}
    assert DualRotorSealSpeedEnv.metadata["render_modes"] == DualRotorSealEnv.metadata[
        "render_modes"]
    with pytest.raises(ValueError, match="render_mode"):
        DualRotorSealEnv(render_mode="ansi")


def test_human_mode_draws_headless_and_close_closes_the_figure(
        caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.WARNING, logger=rd.__name__):
        e = _human()
    assert "cannot show a window" in caplog.text
    v = e._viewer
    assert v is not None and not v.interactive and v.fig is None  # nothing until reset
    e.reset(seed=0)
    assert v.fig is not None and plt.fignum_exists(v.fig.number) and v.n_draws == 1
    fig = v.fig
    v.period = 1e9  # step redraws only after 1 / fps s of wall time: none here
    for _ in range(20):
        e.step(ZERO)
    assert v.n_draws == 1
    v.period = 0.0  # every step redraws now
    e.step(ZERO)
    assert v.n_draws == 2 and v.fig is fig
    assert len(fig.axes) == 2 and _lines(fig) == 2 * len(e.sensors)  # orbits + spectra
    assert e.render() is None and v.n_draws == 3  # render() always redraws
    e.close()
    assert v.fig is None and not plt.fignum_exists(fig.number)
    e.close()  # closing twice is harmless


def test_human_mode_through_make_is_not_wrapped_and_pickles() -> None:
    made = gym.make("DualRotorSeal-v0", k_s=1e7, render_mode="human")
    assert made.render_mode == "human"
    assert isinstance(made.unwrapped, DualRotorSealEnv)
    made.reset(seed=1)
    made.step(ZERO)
    base = made.unwrapped
    copy = pickle.loads(pickle.dumps(base))
    assert copy._viewer is not None and copy._viewer is not base._viewer
    o1 = base.step(ZERO)[0]
    o2 = copy.step(ZERO)[0]
    np.testing.assert_array_equal(o1, o2)  # same state: the window is not part of it
    copy.close()
    made.close()


def test_speed_env_human_mode() -> None:
    e = _human(DualRotorSealSpeedEnv, band="none")
    e.reset(seed=0)
    v = e._viewer
    assert v is not None and v.fig is not None
    v.period = 0.0
    for _ in range(3):
        e.step(np.ones(1, dtype=np.float32))
    assert v.n_draws == 4 and _lines(v.fig) > 0
    e.close()
    assert v.fig is None


def test_interactive_backend_shows_the_window_without_warning(
        monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture) -> None:
    shown: list[bool] = []
    monkeypatch.setattr(rd, "interactive_backend", lambda: True)
    monkeypatch.setattr(plt, "show", lambda block=None: shown.append(bool(block)))
    with caplog.at_level(logging.WARNING, logger=rd.__name__):
        e = _human()
        e.reset(seed=0)
    assert "cannot show a window" not in caplog.text
    assert shown == [False]  # non-blocking show, once, on the first redraw
    assert e._viewer is not None and e._viewer.interactive
    e.close()


def test_rgb_array_independent_of_pyplot_figures() -> None:
    n_before = len(plt.get_fignums())
    e = DualRotorSealEnv(k_s=1e7, render_mode="rgb_array")
    e.reset(seed=0)
    e.step(ZERO)
    img = e.render()
    assert img is not None and img.shape[2] == 3
    assert len(plt.get_fignums()) == n_before  # no pyplot figure left open by rgb_array
