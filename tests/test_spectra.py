"""Spectra, peak picking and labels, orbit whirl, on signals with known content."""

from __future__ import annotations

import numpy as np
import pytest

from dualrotor_gym.analysis.spectra import (
    Peak,
    amplitude_spectrum,
    combination_candidates,
    find_peaks,
    label_peaks,
    orbit_whirl,
)
from dualrotor_gym.errors import ParameterError

DT = 1e-4
T = np.arange(20000) * DT  # 2 s: bins of 0.5 Hz


def test_on_bin_sinusoid_amplitude_is_exact() -> None:
    x = 3e-5 * np.cos(2 * np.pi * 180.0 * T + 0.3)
    f, a = amplitude_spectrum(x, DT)
    i = int(np.argmax(a))
    assert f[i] == pytest.approx(180.0)
    # Hann scaling 2|X|/sum(w) is exact on a bin, up to leakage of the finite record
    # (the window's sidelobes from the negative-frequency image, ~1e-4 here)
    assert a[i] == pytest.approx(3e-5, rel=1e-3)


@pytest.mark.parametrize("freq", [119.5, 187.8, 51.23])
def test_off_bin_peaks_are_refined(freq: float) -> None:
    x = 2e-5 * np.sin(2 * np.pi * freq * T) + 1e-5 * np.cos(2 * np.pi * 233.3 * T)
    pk = find_peaks(*amplitude_spectrum(x, DT), n_max=2)
    assert len(pk) == 2
    # the Hann interpolation is exact for an isolated tone; what is left is the leakage of
    # the other tone and of the negative-frequency image through the sidelobes (which
    # fall as 1/k^3: ~1e-4 at 60+ bins): 1% of a bin and 0.2% in amplitude bound it, and
    # are 15x below the uncorrected scalloping loss
    assert pk[0].frequency_hz == pytest.approx(freq, abs=5e-3)
    assert pk[0].amplitude == pytest.approx(2e-5, rel=2e-3)
    assert pk[1].frequency_hz == pytest.approx(233.3, abs=0.05)
    assert pk[0].amplitude > pk[1].amplitude  # sorted, largest first


def test_labels_with_combination_tones() -> None:
    base = {"fL": 179.67, "fH": 233.33, "fnH2+": 119.5, "fnL5-": 187.8}
    cands = combination_candidates(base)
    peaks = [Peak(426.8, 1.0), Peak(495.1, 0.5), Peak(51.2, 0.3), Peak(119.45, 2.0),
             Peak(300.0, 0.1)]
    got = [p.label for p in label_peaks(peaks, cands, tol_hz=0.5)]
    assert got[0] == "2fnH2+ + fnL5-"
    assert got[1] == "fnH2+ + 2fnL5-"
    assert got[2] == "2fnH2+ - fnL5-"
    assert got[3] == "fnH2+"  # the simplest candidate wins
    assert got[4] is None  # nothing within 0.5 Hz of 300 Hz


def test_orbit_whirl_direction() -> None:
    w = 2 * np.pi * 60.0
    assert orbit_whirl(np.cos(w * T), np.sin(w * T)) == "FW"  # counter-clockwise
    assert orbit_whirl(np.cos(w * T), -np.sin(w * T)) == "BW"
    assert orbit_whirl(np.cos(w * T), 0 * T) == "mixed"  # straight line
    # an ellipse turning forward is FW
    assert orbit_whirl(2 * np.cos(w * T), 0.5 * np.sin(w * T)) == "FW"


def test_bad_input() -> None:
    with pytest.raises(ParameterError, match="at least 8 samples"):
        amplitude_spectrum(np.zeros(3), DT)
    with pytest.raises(ParameterError, match="finite"):
        amplitude_spectrum(np.full(16, np.nan), DT)
    with pytest.raises(ParameterError, match="dt must be > 0"):
        amplitude_spectrum(np.zeros(16), -1.0)


def test_tone_amplitude_finds_a_small_known_line() -> None:
    from dualrotor_gym.analysis.spectra import tone_amplitude

    x = 1e-5 * np.cos(2 * np.pi * 233.3 * T) + 2e-8 * np.sin(2 * np.pi * 179.67 * T + 1.0)
    # the 2e-8 line is 500x below the main one, so peak picking (2% floor) drops it; its
    # direct estimate is exact up to the main tone's Hann sidelobe leakage at 107 bins away
    # (~1e-5 * (1/107)^3 * few = 1e-11): 1% of 2e-8 bounds it
    assert tone_amplitude(x, DT, 179.67) == pytest.approx(2e-8, rel=1e-2)
    assert tone_amplitude(x, DT, 233.3) == pytest.approx(1e-5, rel=1e-3)
