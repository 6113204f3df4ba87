"""Rendering of the seal environments: orbits and spectrum of the sensed supports.

Two modes share one drawing routine (:func:`draw`):

- ``"rgb_array"`` (:func:`render_rgb`): an off-screen matplotlib figure (Agg canvas,
  independent of the global backend) returned as an ``(H, W, 3)`` uint8 image;
- ``"human"`` (:class:`HumanRenderer`): a pyplot window redrawn in place, at most
  ``render_fps`` times per wall second from ``step`` (every call of ``render``).

On a machine without an interactive matplotlib backend (no display: pyplot selects Agg, or
``MPLBACKEND=Agg``) ``"human"`` does not fail: :class:`HumanRenderer` logs a warning
(:mod:`logging`, logger ``dualrotor_gym.envs.render``, level WARNING) when it is made and
draws into an off-screen pyplot figure, so a headless run (CI, a cluster node) still
exercises the whole drawing path; nothing is shown. A log record rather than a
:class:`UserWarning`: Gymnasium's ``check_env`` makes the env in every declared render
mode, and run with warnings turned into errors (as its own test suite and ours do) a
headless machine would then fail the checker for a missing display.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

# matplotlib's built-in non-interactive backends (matplotlib.backends.BackendFilter lists
# them from 3.9 on; the project supports 3.7)
NON_INTERACTIVE = frozenset({"agg", "cairo", "pdf", "pgf", "ps", "svg", "template"})
FIGSIZE = (8.0, 4.0)  # inches
log = logging.getLogger(__name__)


def draw(fig: Any, history: NDArray[np.float64], sensors: Sequence[str], dt: float) -> None:
    """Draw into the (cleared) matplotlib figure ``fig``: orbits (um) of each sensed
    support and the amplitude spectrum of its x displacement over the episode so far
    (``history``: (n_steps, 2 * n_sensors), m; ``dt``: sampling interval, s)."""
    fig.clear()
    ax_o, ax_s = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    h = np.atleast_2d(history) * 1e6
    for i, name in enumerate(sensors):
        ax_o.plot(h[:, 2 * i], h[:, 2 * i + 1], lw=0.7, label=name)
        if h.shape[0] > 8:
            x = h[:, 2 * i] - h[:, 2 * i].mean()
            spec = 2.0 * np.abs(np.fft.rfft(x * np.hanning(x.size))) / (0.5 * x.size)
            ax_s.semilogy(np.fft.rfftfreq(x.size, dt), spec + 1e-9, lw=0.7, label=name)
    ax_o.set(xlabel="x (um)", ylabel="y (um)", title="orbits")
    ax_o.set_aspect("equal", adjustable="datalim")
    ax_s.set(xlabel="frequency (Hz)", ylabel="amplitude of x (um)", title="spectrum")
    ax_o.legend(loc="upper right", fontsize=7)
    fig.tight_layout()


def render_rgb(history: NDArray[np.float64], sensors: Sequence[str], dt: float
               ) -> NDArray[np.uint8]:
    """An (H, W, 3) uint8 image of :func:`draw` (arguments as there)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=FIGSIZE, dpi=60)
    canvas = FigureCanvasAgg(fig)
    draw(fig, history, sensors, dt)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()


def interactive_backend() -> bool:
    """Whether pyplot's backend (selecting it now if not yet chosen) can show a window."""
    import matplotlib.pyplot as plt

    return plt.get_backend().lower() not in NON_INTERACTIVE


class HumanRenderer:
    """A pyplot window showing :func:`draw`, redrawn at most ``fps`` times per wall second.

    Parameters
    ----------
    sensors : sequence of str
        Names of the sensed supports (legend).
    dt : float
        Sampling interval of the history, s.
    fps : float
        Largest redraw rate of :meth:`update` without ``force``, 1/s of wall time.
    title : str
        Window title.

    Without an interactive backend it logs a warning and draws off-screen (module notes;
    ``interactive`` says which).
    """

    def __init__(self, sensors: Sequence[str], dt: float, fps: float, title: str) -> None:
        self.sensors, self.dt = tuple(sensors), float(dt)
        self.period = 1.0 / float(fps)
        self.title = title
        self.interactive = interactive_backend()
        if not self.interactive:
            import matplotlib.pyplot as plt

            log.warning("render_mode='human': matplotlib's backend %r cannot show a window "
                        "(no display, or MPLBACKEND set to a non-interactive backend); "
                        "drawing off-screen instead", plt.get_backend())
        self.fig: Any = None
        self.last_draw = -np.inf  # time.perf_counter() of the last redraw, s
        self.n_draws = 0

    def update(self, history: Sequence[NDArray[np.float64]], force: bool = False) -> bool:
        """Redraw if ``force`` or ``1 / fps`` s have passed since the last redraw (the
        window is opened on the first one); whether it redrew. ``history``: the sensed
        displacements so far, one (2 * n_sensors,) array per step, m."""
        now = time.perf_counter()
        if not force and now - self.last_draw < self.period:
            return False
        import matplotlib.pyplot as plt

        if self.fig is None or not plt.fignum_exists(self.fig.number):
            self.fig = plt.figure(figsize=FIGSIZE)
            manager = self.fig.canvas.manager
            if manager is not None:
                manager.set_window_title(self.title)
            if self.interactive:
                plt.show(block=False)
        draw(self.fig, np.array(history), self.sensors, self.dt)
        self.fig.canvas.draw_idle()
        self.fig.canvas.flush_events()
        self.last_draw = time.perf_counter()
        self.n_draws += 1
        return True

    def close(self) -> None:
        """Close the window (no-op if none is open)."""
        if self.fig is not None:
            import matplotlib.pyplot as plt

            plt.close(self.fig)
            self.fig = None
