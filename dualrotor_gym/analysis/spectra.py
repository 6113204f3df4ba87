"""Amplitude spectra, peak picking and labelling, orbit whirl direction.

Spectra are single-sided amplitude spectra with a Hann window, scaled so that a sinusoid
``A cos(2 pi f t)`` shows a peak of height ``A`` (in the signal's unit) when ``f`` falls on
a bin; between bins the Hann window's scalloping loss is at most 15%, which the
interpolation of :func:`find_peaks` undoes (exact for an isolated tone).

Peaks are labelled by matching to candidate frequencies (``fL``, ``fH``, modal
frequencies such as ``fnL1+`` and small combinations such as ``2fnH2+ + fnL5-``): the
nearest candidate within a tolerance, preferring simpler combinations on ties.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import find_peaks as _scipy_peaks

from dualrotor_gym.errors import ParameterError

Array = NDArray[np.float64]


def amplitude_spectrum(x: ArrayLike, dt: float) -> tuple[Array, Array]:
    """Single-sided Hann-windowed amplitude spectrum.

    Parameters
    ----------
    x : array_like
        Samples (any unit), at least 8, finite.
    dt : float
        Sample interval, s.

    Returns
    -------
    f : ndarray
        Frequencies, Hz.
    a : ndarray
        Amplitudes, same unit as ``x`` (a cosine of amplitude A on a bin gives A).
    """
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim != 1 or arr.size < 8:
        raise ParameterError(f"x must be 1-D with at least 8 samples, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError("x must be finite")
    if not np.isfinite(dt) or dt <= 0:
        raise ParameterError(f"dt must be > 0, got {dt!r}")
    w = np.hanning(arr.size)
    spec = np.fft.rfft((arr - arr.mean()) * w)
    amp = 2.0 * np.abs(spec) / w.sum()
    return np.asarray(np.fft.rfftfreq(arr.size, dt), dtype=np.float64), amp


@dataclass(frozen=True)
class Peak:
    """A spectral peak: frequency (Hz), amplitude (signal unit), label (or None)."""

    frequency_hz: float
    amplitude: float
    label: str | None = None

    def to_dict(self, unit: str = "m") -> dict[str, object]:
        return {"frequency_hz": self.frequency_hz, f"amplitude_{unit}": self.amplitude,
                "label": self.label}


def find_peaks(f: Array, a: Array, n_max: int = 10, rel_height: float = 0.02) -> list[Peak]:
    """The largest local maxima, by amplitude (largest first).

    Peaks below ``rel_height`` times the largest are dropped. Frequency and amplitude are
    refined with the Hann window's own main-lobe shape (exact for an isolated tone; other
    tones' leakage perturbs it slightly).
    """
    if a.size < 3 or np.max(a) <= 0:
        return []
    idx, _ = _scipy_peaks(a, height=rel_height * float(np.max(a)))
    out = []
    df = f[1] - f[0]
    for i in idx:
        if i == 0 or i == a.size - 1:
            continue
        # Hann-window interpolation (Grandke 1983): with alpha the larger neighbour over
        # the peak bin, the tone sits delta = (2 alpha - 1)/(alpha + 1) bins towards that
        # neighbour, and the bin saw the Hann response sinc(delta)/(1 - delta^2) of it
        right = a[i + 1] >= a[i - 1]
        alpha = (a[i + 1] if right else a[i - 1]) / a[i]
        delta = max(0.0, min(0.5, (2.0 * alpha - 1.0) / (alpha + 1.0)))
        gain = np.sinc(delta) / (1.0 - delta * delta)
        out.append(Peak(frequency_hz=float(f[i] + (delta if right else -delta) * df),
                        amplitude=float(a[i] / gain)))
    out.sort(key=lambda pk: -pk.amplitude)
    return out[:n_max]


def combination_candidates(base: Mapping[str, float], max_order: int = 3
                           ) -> list[tuple[str, float, int]]:
    """Candidate frequencies: the base ones, and ``m*f_a +/- n*f_b`` with ``m + n <=
    max_order`` (positive results only). Each entry is (label, Hz, complexity)."""
    out = [(k, float(v), 1) for k, v in base.items()]
    names = list(base)
    for a, b in itertools.permutations(names, 2):
        for m in range(1, max_order):
            for n in range(1, max_order - m + 1):
                for sign, sym in ((1, "+"), (-1, "-")):
                    if sign > 0 and names.index(a) > names.index(b):
                        continue  # a+b and b+a are the same tone
                    fr = m * base[a] + sign * n * base[b]
                    if fr > 0:
                        lab = f"{m if m > 1 else ''}{a} {sym} {n if n > 1 else ''}{b}"
                        out.append((lab, fr, m + n))
    for a in names:
        for m in range(2, max_order + 1):
            out.append((f"{m}{a}", m * base[a], m))
    return out


def label_peaks(peaks: list[Peak], candidates: list[tuple[str, float, int]],
                tol_hz: float) -> list[Peak]:
    """Give each peak the nearest candidate's label within ``tol_hz`` (simplest on ties)."""
    out = []
    for pk in peaks:
        best = None
        for lab, fr, cx in candidates:
            d = abs(fr - pk.frequency_hz)
            if d <= tol_hz and (best is None or (cx, d) < (best[2], best[1])):
                best = (lab, d, cx)
        out.append(Peak(pk.frequency_hz, pk.amplitude, best[0] if best else None))
    return out


def orbit_whirl(x: ArrayLike, y: ArrayLike, dominance: float = 0.6) -> str:
    """Whirl direction of an orbit: "FW" (counter-clockwise, with positive spin about +z),
    "BW" or "mixed".

    The orbit ``z = x + i y`` is split spectrally into forward (positive-frequency) and
    backward (negative-frequency) parts; the whirl is FW when the forward part carries more
    than ``dominance`` of the (mean-removed) energy, BW when the backward part does.
    """
    z = np.asarray(x, dtype=np.float64) + 1j * np.asarray(y, dtype=np.float64)
    z = z - z.mean()
    spec = np.fft.fft(z * np.hanning(z.size))
    freqs = np.fft.fftfreq(z.size)
    e_fw = float(np.sum(np.abs(spec[freqs > 0]) ** 2))
    e_bw = float(np.sum(np.abs(spec[freqs < 0]) ** 2))
    total = e_fw + e_bw
    if total == 0.0:
        return "mixed"
    if e_fw / total > dominance:
        return "FW"
    if e_bw / total > dominance:
        return "BW"
    return "mixed"


def tone_amplitude(x: ArrayLike, dt: float, frequency_hz: float) -> float:
    """Amplitude of the component of ``x`` at exactly ``frequency_hz`` (signal unit).

    The Hann-windowed discrete-time Fourier transform evaluated at that frequency: exact for
    a sinusoid there, with the window's sidelobes (falling as 1/k^3) keeping other tones out.
    Use it for a known line (1x LP, 1x HP) however small, where peak picking would drop it.
    """
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim != 1 or arr.size < 8 or not np.all(np.isfinite(arr)):
        raise ParameterError("x must be finite and 1-D with at least 8 samples")
    w = np.hanning(arr.size)
    t = np.arange(arr.size) * dt
    c = np.sum(w * (arr - arr.mean()) * np.exp(-2j * np.pi * frequency_hz * t))
    return float(2.0 * np.abs(c) / w.sum())
