"""The one place that imports matplotlib (lazily: install the ``plot`` extra)."""

from __future__ import annotations

from typing import Any


def pyplot() -> Any:
    """Return ``matplotlib.pyplot`` with a non-interactive backend unless one is chosen.

    Raises
    ------
    ImportError
        Without matplotlib, naming the extra that installs it.
    """
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError("plotting needs matplotlib: pip install 'dualrotor-gym[plot]'") from exc
    return plt
