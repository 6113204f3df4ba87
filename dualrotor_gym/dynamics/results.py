"""Result objects of time simulations, with save/load to ``.npz``."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dualrotor_gym.errors import ParameterError

Array = NDArray[np.float64]
STATUSES = ("ok", "diverged", "rub")
SEAL_LOAD_COLUMNS = ("FxL", "FyL", "MxL", "MyL", "FxH", "FyH", "MxH", "MyH")


@dataclass
class SimulationResult:
    """Time histories of a simulation.

    Attributes
    ----------
    t : ndarray
        Kept time instants, s (n_t).
    channels : tuple of str
        Names of the recorded DOFs: ``"2#.x"``, ``"2#.y"`` (support nodes, m), then
        ``"seal.xL"`` ... ``"seal.thyH"`` (m, rad).
    q, v : ndarray
        Recorded displacements (m, rad) and velocities (m/s, rad/s), (n_t, n_channels).
    speeds : ndarray
        (n_t, 2): LP and HP speeds, rad/s.
    q_all, v_all : ndarray or None
        Full displacement and velocity states (n_t, n_dof) when requested.
    seal_load : ndarray or None
        (n_t, 8): load of the seal on its LP and HP nodes at the kept steps, columns
        ``SEAL_LOAD_COLUMNS = [FxL, FyL, MxL, MyL, FxH, FyH, MxH, MyH]`` (N, N m), when the
        run had a :class:`~dualrotor_gym.dynamics.seal.SealForce` (with several, their sum);
        None otherwise.
    status : str
        "ok", "diverged" or "rub"; histories stop at the last good step.
    message : str
        Why a run stopped early ("" when ok).
    t_end : float
        Requested end time, s.
    """

    channels: tuple[str, ...]
    dofs: NDArray[np.intp]
    record_all: bool
    dt: float
    _t: list[float] = field(default_factory=list, repr=False)
    _q: list[Array] = field(default_factory=list, repr=False)
    _v: list[Array] = field(default_factory=list, repr=False)
    _w: list[tuple[float, float]] = field(default_factory=list, repr=False)
    _qa: list[Array] = field(default_factory=list, repr=False)
    _va: list[Array] = field(default_factory=list, repr=False)
    _sl: list[Array] = field(default_factory=list, repr=False)
    record_seal_load: bool = False
    t: Array = field(default_factory=lambda: np.zeros(0))
    q: Array = field(default_factory=lambda: np.zeros((0, 0)))
    v: Array = field(default_factory=lambda: np.zeros((0, 0)))
    speeds: Array = field(default_factory=lambda: np.zeros((0, 2)))
    q_all: Array | None = None
    v_all: Array | None = None
    seal_load: Array | None = None
    status: str = "ok"
    message: str = ""
    t_end: float = 0.0

    # ------------------------------------------------------------ building (integrator)
    @classmethod
    def start(cls, channels: list[str], dofs: NDArray[np.intp], record_all: bool,
              dt: float, record_seal_load: bool = False) -> SimulationResult:
        """An empty result to :meth:`append` kept steps to, then :meth:`finish`."""
        return cls(channels=tuple(channels), dofs=dofs, record_all=record_all, dt=dt,
                   record_seal_load=record_seal_load)

    @classmethod
    def from_arrays(cls, channels: list[str], dofs: NDArray[np.intp], dt: float, *,
                    t: Array, q: Array, v: Array, speeds: Array,
                    q_all: Array | None, v_all: Array | None, seal_load: Array | None,
                    status: str, message: str, t_end: float) -> SimulationResult:
        """A finished result from whole histories (shapes as the attributes)."""
        r = cls(channels=tuple(channels), dofs=dofs, record_all=q_all is not None, dt=dt,
                record_seal_load=seal_load is not None)
        r.t, r.q, r.v, r.speeds = t, q, v, speeds
        r.q_all, r.v_all, r.seal_load = q_all, v_all, seal_load
        r.status, r.message, r.t_end = status, message, float(t_end)
        return r

    def append(self, t: float, q_rec: Array, v_rec: Array, w: tuple[float, float],
               q_all: Array | None = None, v_all: Array | None = None,
               seal_load: Array | None = None) -> None:
        """Add one kept step (recorded channels, the full state and the seal load (N, N m)
        if the result records them)."""
        self._t.append(t)
        self._q.append(np.array(q_rec, dtype=np.float64))
        self._v.append(np.array(v_rec, dtype=np.float64))
        self._w.append(w)
        if self.record_all:
            assert q_all is not None and v_all is not None
            self._qa.append(np.array(q_all, dtype=np.float64))
            self._va.append(np.array(v_all, dtype=np.float64))
        if self.record_seal_load:
            assert seal_load is not None
            self._sl.append(np.array(seal_load, dtype=np.float64))

    def finish(self, status: str, message: str, t_end: float) -> SimulationResult:
        self.t = np.array(self._t)
        self.q = np.array(self._q).reshape(len(self._t), len(self.channels))
        self.v = np.array(self._v).reshape(len(self._t), len(self.channels))
        self.speeds = np.array(self._w, dtype=np.float64).reshape(len(self._t), 2)
        self.q_all = np.array(self._qa) if self.record_all else None
        self.v_all = np.array(self._va) if self.record_all else None
        self.seal_load = (np.array(self._sl, dtype=np.float64).reshape(len(self._t), 8)
                          if self.record_seal_load else None)
        self._t, self._q, self._v, self._w, self._qa, self._va = [], [], [], [], [], []
        self._sl = []
        self.status, self.message, self.t_end = status, message, float(t_end)
        return self

    # ------------------------------------------------------------ access
    def channel(self, name: str) -> Array:
        """Displacement history of one recorded DOF (e.g. ``"2#.x"``)."""
        try:
            return self.q[:, self.channels.index(name)]
        except ValueError:
            raise ParameterError(f"no channel {name!r} (have: {', '.join(self.channels)})") \
                from None

    def save(self, path: str | Path) -> Path:
        """Write the result to a ``.npz`` file (arrays plus JSON metadata)."""
        p = Path(path)
        meta = {"channels": list(self.channels), "status": self.status,
                "message": self.message, "t_end": self.t_end, "dt": self.dt,
                "record_all": self.record_all}
        arrays: dict[str, Any] = {"t": self.t, "q": self.q, "v": self.v,
                                  "speeds": self.speeds, "dofs": self.dofs,
                                  "meta": np.array(json.dumps(meta))}
        if self.q_all is not None and self.v_all is not None:
            arrays["q_all"], arrays["v_all"] = self.q_all, self.v_all
        if self.seal_load is not None:
            arrays["seal_load"] = self.seal_load
        np.savez_compressed(p, **arrays)
        return p if p.suffix == ".npz" else p.with_suffix(p.suffix + ".npz")

    @classmethod
    def load(cls, path: str | Path) -> SimulationResult:
        """Read a result written by :meth:`save`."""
        with np.load(Path(path), allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            r = cls(channels=tuple(meta["channels"]), dofs=z["dofs"],
                    record_all=bool(meta["record_all"]), dt=float(meta["dt"]))
            r.t, r.q, r.v, r.speeds = z["t"], z["q"], z["v"], z["speeds"]
            r.q_all = z["q_all"] if "q_all" in z else None
            r.v_all = z["v_all"] if "v_all" in z else None
            r.seal_load = z["seal_load"] if "seal_load" in z else None
            r.record_seal_load = r.seal_load is not None
        if meta["status"] not in STATUSES:
            raise ParameterError(f"{path}: unknown status {meta['status']!r}")
        r.status, r.message, r.t_end = meta["status"], meta["message"], float(meta["t_end"])
        return r
