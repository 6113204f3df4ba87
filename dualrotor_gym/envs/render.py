"""RGB rendering of the seal environments: orbits and spectrum of the sensed supports."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray


def render_rgb(history: NDArray[np.float64], sensors: Sequence[str], dt: float
               ) -> NDArray[np.uint8]:
    """An (H, W, 3) image: orbits (um) of each sensed support and the amplitude spectrum of
    its x displacement over the episode so far (``history``: (n_steps, 2 * n_sensors), m;
    ``dt``: sampling interval, s)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 4), dpi=60)
    canvas = FigureCanvasAgg(fig)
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
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
