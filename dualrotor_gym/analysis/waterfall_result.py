"""The result of a waterfall sweep (:func:`dualrotor_gym.analysis.waterfall.waterfall`):
spectra per speed and channel, run statuses, the sweep's parameters; save/load ``.npz``."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dualrotor_gym.analysis.spectra import find_peaks
from dualrotor_gym.dynamics.results import STATUSES
from dualrotor_gym.errors import ParameterError, check_positive

Array = NDArray[np.float64]
_FORMAT = 1


@dataclass(frozen=True, eq=False)
class WaterfallResult:
    """Amplitude spectra of a speed sweep.

    Attributes
    ----------
    lp_speeds, hp_speeds : ndarray
        Speeds of each run, rad/s (n_speeds).
    frequency_hz : ndarray
        Frequencies of the spectra, Hz (n_freq).
    amplitudes : dict of str to ndarray
        Per channel (``"2#.x"``, ...), the amplitude spectrum of each run over the
        analysis window, (n_speeds, n_freq), in the channel's unit (m; rad for the seal
        tilts); zero for a run that did not end "ok".
    statuses : tuple of str
        "ok", "diverged" or "rub" per run.
    messages : tuple of str
        Why a run stopped early ("" when ok).
    params : dict
        The sweep's parameters (JSON-serialisable; see :func:`waterfall`).
    """

    lp_speeds: Array
    hp_speeds: Array
    frequency_hz: Array
    amplitudes: dict[str, Array]
    statuses: tuple[str, ...]
    messages: tuple[str, ...]
    params: dict[str, Any]

    def __post_init__(self) -> None:
        lp, hp, f = _frozen(self.lp_speeds), _frozen(self.hp_speeds), _frozen(self.frequency_hz)
        amps = {str(k): _frozen(v) for k, v in self.amplitudes.items()}
        n = lp.size
        if lp.ndim != 1 or hp.shape != lp.shape:
            raise ParameterError("lp_speeds and hp_speeds must be 1-D of the same length")
        if any(v.shape != (n, f.size) for v in amps.values()):
            raise ParameterError(f"amplitudes must have shape ({n}, {f.size}) per channel")
        if len(self.statuses) != n or len(self.messages) != n \
                or any(st not in STATUSES for st in self.statuses):
            raise ParameterError(f"statuses ({', '.join(STATUSES)}) and messages need {n} "
                                 f"entries each")
        for name, value in (("lp_speeds", lp), ("hp_speeds", hp), ("frequency_hz", f),
                            ("amplitudes", amps), ("statuses", tuple(self.statuses)),
                            ("messages", tuple(self.messages))):
            object.__setattr__(self, name, value)

    @property
    def channels(self) -> tuple[str, ...]:
        """Names of the channels with spectra."""
        return tuple(self.amplitudes)

    @property
    def lp_rpm(self) -> Array:
        """LP speeds, rev/min."""
        return np.asarray(self.lp_speeds * 30.0 / np.pi)

    @property
    def hp_rpm(self) -> Array:
        """HP speeds, rev/min."""
        return np.asarray(self.hp_speeds * 30.0 / np.pi)

    def amplitude(self, channel: str) -> Array:
        """Spectra of one channel, (n_speeds, n_freq)."""
        if channel not in self.amplitudes:
            raise ParameterError(f"no channel {channel!r} (have: {', '.join(self.channels)})")
        return self.amplitudes[channel]

    def order_amplitude(self, channel: str, rotor: str = "LP", order: float = 1.0) -> Array:
        """Amplitude of the ``order`` x ``rotor``-speed component at each speed.

        The largest local maximum within 2 bins of the expected frequency, refined by the
        Hann-window interpolation of :func:`~dualrotor_gym.analysis.spectra.find_peaks`
        (exact for an isolated tone); 0 where there is none (or the run failed).
        """
        if rotor not in ("LP", "HP"):
            raise ParameterError(f"rotor must be 'LP' or 'HP', got {rotor!r}")
        check_positive("order", order)
        a = self.amplitude(channel)
        speeds = self.lp_speeds if rotor == "LP" else self.hp_speeds
        f = self.frequency_hz
        out = np.zeros(speeds.size)
        if f.size < 3:
            return out
        df = f[1] - f[0]
        for i, w in enumerate(speeds):
            if w <= 0.0:
                continue  # no rotor line at rest
            k = round(float(order * w / (2 * np.pi) / df))
            lo, hi = max(k - 3, 0), min(k + 4, f.size)
            peaks = [p for p in find_peaks(f[lo:hi], a[i, lo:hi], n_max=4, rel_height=0.0)
                     if abs(p.frequency_hz - order * w / (2 * np.pi)) <= 2 * df]
            out[i] = peaks[0].amplitude if peaks else 0.0
        return out

    def to_dict(self, spectra: bool = True) -> dict[str, Any]:
        """JSON-ready dict: speeds (rpm), statuses, 1x LP / 1x HP amplitudes per channel
        (m), the parameters, and (``spectra=True``) the frequencies and full spectra."""
        orders = {}
        for c in self.channels:
            orders[c] = {"1xLP_m": self.order_amplitude(c, "LP").tolist()}
            if np.any(self.hp_speeds > 0):
                orders[c]["1xHP_m"] = self.order_amplitude(c, "HP").tolist()
        doc: dict[str, Any] = {
            "lp_rpm": self.lp_rpm.tolist(), "hp_rpm": self.hp_rpm.tolist(),
            "statuses": list(self.statuses), "messages": list(self.messages),
            "channels": list(self.channels), "orders": orders, "params": self.params,
        }
        if spectra:
            doc["frequency_hz"] = self.frequency_hz.tolist()
            doc["amplitudes_m"] = {c: a.tolist() for c, a in self.amplitudes.items()}
        return doc

    def save(self, path: str | Path) -> Path:
        """Write to a ``.npz`` file (arrays plus JSON metadata); returns the file's path."""
        p = Path(path)
        meta = {"format": _FORMAT, "channels": list(self.channels),
                "statuses": list(self.statuses), "messages": list(self.messages),
                "params": self.params}
        arrays: dict[str, Any] = {"lp_speeds": self.lp_speeds, "hp_speeds": self.hp_speeds,
                                  "frequency_hz": self.frequency_hz,
                                  "meta": np.array(json.dumps(meta))}
        for i, c in enumerate(self.channels):
            arrays[f"amplitude_{i}"] = self.amplitudes[c]
        np.savez_compressed(p, **arrays)
        return p if p.suffix == ".npz" else p.with_suffix(p.suffix + ".npz")

    @classmethod
    def load(cls, path: str | Path) -> WaterfallResult:
        """Read a result written by :meth:`save`."""
        with np.load(Path(path), allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            if meta.get("format") != _FORMAT:
                raise ParameterError(f"{path}: not a waterfall file of format {_FORMAT}")
            amps = {c: np.array(z[f"amplitude_{i}"]) for i, c in enumerate(meta["channels"])}
            return cls(lp_speeds=np.array(z["lp_speeds"]), hp_speeds=np.array(z["hp_speeds"]),
                       frequency_hz=np.array(z["frequency_hz"]), amplitudes=amps,
                       statuses=tuple(meta["statuses"]), messages=tuple(meta["messages"]),
                       params=meta["params"])


def _frozen(a: ArrayLike) -> Array:
    out = np.array(a, dtype=np.float64)
    out.setflags(write=False)
    return out
