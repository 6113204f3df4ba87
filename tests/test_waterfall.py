"""Waterfalls: the linear case against the harmonic solution, parallel = serial, failures
recorded, save/load, argument checks; smoke tests of the response plots."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from rotor_files import DAMPED_TOML

from dualrotor_gym.analysis.harmonic import unbalance_steady_state
from dualrotor_gym.analysis.spectra import amplitude_spectrum, find_peaks
from dualrotor_gym.analysis.stability import StabilityMap, stability_boundary, zero_crossings
from dualrotor_gym.analysis.waterfall import WaterfallResult, waterfall
from dualrotor_gym.dynamics.excitation import ConstantSpeed, Unbalance
from dualrotor_gym.dynamics.integrate import simulate
from dualrotor_gym.dynamics.reduction import reduce_model
from dualrotor_gym.dynamics.seal import SealParams
from dualrotor_gym.errors import ParameterError
from dualrotor_gym.fe.assembly import RotorSystem, assemble

RATIO = 14000.0 / 10780.0  # the default model's operating speed ratio
LP_RPM = np.array([6000.0, 8500.0, 10780.0])
LP_SPEEDS = LP_RPM * np.pi / 30.0
# G2.5 unbalance on the fan (LP node 1) and the HPT1 disk (HP node 17), as the CLI's default
UNBALANCE = (Unbalance("LP", 1, 42.0 * 2.5e-3 / 1128.9),
             Unbalance("HP", 17, 22.0 * 2.5e-3 / 1466.1, phase=0.7))
DT = 1e-4
SEAL = SealParams(k_s=2e7, N0=50.0, mu=0.3, r_s=0.04)



@pytest.fixture(scope="module")
def system() -> RotorSystem:
    return assemble()


@pytest.fixture(scope="module")
def linear() -> WaterfallResult:
    """No seal (k_s = 0): uncoupled, linear rotors; 0.1 s window (10 Hz bins)."""
    return waterfall(None, LP_SPEEDS, speed_ratio=RATIO, unbalance=UNBALANCE, settle=0.01,
                     window=0.1, dt=DT, model="reduced", n_modes=60)


def _harmonic_x(system: RotorSystem, wl: float, wh: float, u: Unbalance, support: str,
                w_op: float) -> float:
    """|Q_x| at a support from (K - W^2 M + i W D) Q = F, D = C + wL G_LP + wH G_HP, the
    force u W^2 e^{i phase} (1, -i) at frequency W, the operator at ``w_op``."""
    w = wl if u.rotor == "LP" else wh
    f = np.zeros(system.n_dof, dtype=complex)
    ix = system.dof(u.rotor, u.node, "x")
    f[ix] = u.magnitude * w**2 * np.exp(1j * u.phase)
    f[ix + 1] = -1j * f[ix]
    q = np.linalg.solve(system.K - w_op**2 * system.M + 1j * w_op * system.damping(wl, wh), f)
    return float(abs(q[system.bearing_dofs(support)[0]]))


def test_linear_waterfall_is_the_harmonic_response(linear: WaterfallResult,
                                                   system: RotorSystem) -> None:
    """At 2# the spectrum is LP's 1x line alone, at 3# HP's, with the analytic amplitude."""
    assert linear.statuses == ("ok",) * 3 and linear.channels == ("2#.x", "3#.x")
    f = linear.frequency_hz
    assert f[1] - f[0] == pytest.approx(10.0)  # 1 / window
    for channel, rotor, u, other in (("2#.x", "LP", UNBALANCE[0], "HP"),
                                     ("3#.x", "HP", UNBALANCE[1], "LP")):
        amp = linear.order_amplitude(channel, rotor)
        speeds = linear.lp_speeds if rotor == "LP" else linear.hp_speeds
        for i, (wl, wh) in enumerate(zip(linear.lp_speeds, linear.hp_speeds, strict=True)):
            top = find_peaks(f, linear.amplitude(channel)[i], n_max=1)[0]
            # the largest peak is the rotor's 1x (interpolated: within a tenth of a bin)
            assert top.frequency_hz == pytest.approx(speeds[i] / (2 * np.pi), abs=1.0)
            exact = _harmonic_x(system, wl, wh, u, channel[:2], speeds[i])
            w = speeds[i]
            discrete = _harmonic_x(system, wl, wh, u, channel[:2],
                                   2 / DT * np.tan(w * DT / 2))
            # Newmark's steady state is the harmonic one at the shifted frequency
            # (2/dt) tan(W dt/2) (tests/test_integrate.py); what is left is the 60-mode
            # reduction and the Hann interpolation's neglect of the negative-frequency
            # image (both measured ~4e-4 here): 1e-3
            assert amp[i] == pytest.approx(discrete, rel=1e-3)
            # against the continuous solution the difference is that shift, O((W dt)^2/12)
            # = 3e-4..1.8e-3 amplified near resonance (1.3% at 8500 rpm): bound it by its
            # own size, and check the shift is not vacuous
            assert abs(amp[i] / exact - 1) <= abs(discrete / exact - 1) + 1e-3
            assert abs(discrete / exact - 1) < 0.02
        # no coupling without the seal: the other rotor's 1x is absent (no local maximum
        # near it, or below the 1x line's Hann side lobes, < 1%)
        assert np.all(linear.order_amplitude(channel, other) < 0.01 * amp)


def test_rest_start_settles_to_the_harmonic_state(tmp_path: Path) -> None:
    """From rest the free transient decays at alpha/2 = 30/s (Rayleigh alpha = 60/s, no
    stiffness damping): after a 0.3 s settle it is down by e^-9 ~ 1e-4, so the whole
    spectrum agrees with the harmonic start's to 2e-3 of its peak. (What is left, measured
    <= 7e-4, is the model's stiffest modes, which average-acceleration Newmark does not damp
    when w dt >> 1: its spectral radius tends to 1 there.)"""
    p = tmp_path / "damped.toml"
    p.write_text(DAMPED_TOML)
    u = (Unbalance("LP", 2, 1e-4), Unbalance("HP", 1, 5e-5))
    kw = {"unbalance": u, "channels": ("2#.x", "3#.x"), "window": 0.1, "dt": 2e-4,
          "model": "full"}
    speeds = np.array([150.0, 300.0])
    rest = waterfall(p, speeds, settle=0.3, start="rest", **kw)  # type: ignore[arg-type]
    harm = waterfall(p, speeds, settle=0.3, start="harmonic", **kw)  # type: ignore[arg-type]
    raw = waterfall(p, speeds, settle=0.0, start="rest", **kw)  # type: ignore[arg-type]
    for c, rotor in (("2#.x", "LP"), ("3#.x", "HP")):
        ref = harm.amplitude(c)
        peak = ref.max(axis=1)
        assert np.all(harm.order_amplitude(c, rotor) == pytest.approx(peak, rel=0.2))
        err = np.max(np.abs(rest.amplitude(c) - ref), axis=1) / peak
        assert np.all(err < 2e-3)
        # unsettled, the rest start still carries its transient (measured 25-30%)
        raw_err = np.max(np.abs(raw.amplitude(c) - ref), axis=1) / peak
        assert np.all(raw_err > 0.1)


def test_steady_state_helper_is_newmarks_fixed_point(system: RotorSystem) -> None:
    """Started on the helper's state, the reduced model stays on Re(Q e^{iWt}) exactly, with
    Q = q0 - i v0 / Wd read back from it (Wd = (2/dt) tan(W dt/2))."""
    wl, wh = LP_SPEEDS[2], RATIO * LP_SPEEDS[2]
    rom = reduce_model(system, 30)
    u = UNBALANCE[1:]  # HP only: one frequency
    q0, v0 = unbalance_steady_state(rom, wl, wh, u, DT)
    wd = 2 / DT * np.tan(wh * DT / 2)
    q_hat = q0 - 1j * v0 / wd
    res = simulate(rom, ConstantSpeed(wl, wh), 0.01, DT, unbalance=u, q0=q0, v0=v0,
                   record_all=True)
    assert res.q_all is not None
    exact = (q_hat[None, :] * np.exp(1j * wh * res.t[:, None])).real
    # round-off only (100 steps of a well-conditioned solve; cf. tests/test_integrate.py);
    # a start off the discrete steady state by its O((W dt)^2) = 1.8e-3 shift would fail
    assert np.max(np.abs(res.q_all - exact)) < 1e-9 * np.max(np.abs(q_hat))
    # no seal, no coupling: the LP rotor stays still (up to the basis' round-off mixing)
    assert np.max(np.abs(q_hat[system.rotor_dofs["LP"]])) < 1e-8 * np.max(np.abs(q_hat))


def test_parallel_equals_serial_with_the_seal() -> None:
    """Two spawned workers, each building its model from the spec, give bit-identical
    spectra, statuses and parameters in the order of the speeds."""
    kw = {"speed_ratio": RATIO, "seal": SEAL, "unbalance": UNBALANCE, "settle": 0.0,
          "window": 0.02, "dt": DT}
    speeds = LP_SPEEDS[::-1]  # not sorted: the order must be kept
    serial = waterfall(None, speeds, n_jobs=1, **kw)  # type: ignore[arg-type]
    parallel = waterfall(None, speeds, n_jobs=2, **kw)  # type: ignore[arg-type]
    assert parallel.statuses == serial.statuses and parallel.messages == serial.messages
    assert parallel.params == serial.params
    np.testing.assert_array_equal(parallel.lp_speeds, speeds)
    for c in serial.channels:
        assert np.any(serial.amplitude(c) > 0)
        np.testing.assert_array_equal(parallel.amplitude(c), serial.amplitude(c))


def test_divergence_is_recorded_not_raised(system: RotorSystem) -> None:
    """A divergence limit between the unbalance responses at 1000 rpm and at 4000 rpm (near
    the L2/H1 criticals: ~100x apart) stops the second run only; its spectrum is zero."""
    speeds = np.array([1000.0, 4000.0]) * np.pi / 30.0
    peaks = []
    for wl in speeds:
        q0, v0 = unbalance_steady_state(system, wl, RATIO * wl, UNBALANCE)
        # >= the largest x amplitude |Q_x| = |q0 - i v0/W| at any node (HP: W = wH > wL)
        peaks.append(np.max(np.abs(q0[0::4])) + np.max(np.abs(v0[0::4])) / wl)
    assert peaks[1] > 50 * peaks[0]
    limit = float(np.sqrt(peaks[0] * peaks[1]))
    w = waterfall(None, speeds, speed_ratio=RATIO, unbalance=UNBALANCE, settle=0.0,
                  window=0.01, dt=DT, divergence_limit=limit)
    assert w.statuses == ("ok", "diverged")
    assert "divergence_limit" in w.messages[1] and w.messages[0] == ""
    for c in w.channels:
        a = w.amplitude(c)
        assert np.all(np.isfinite(a)) and np.all(a[1] == 0.0) and np.any(a[0] > 0)


def test_rub_is_recorded() -> None:
    """A clearance far below the LP-HP relative unbalance motion at the seal stops every
    run with "rub" at the first step; speed 0 (no force, no motion) stays "ok"."""
    w = waterfall(None, [0.0, 500.0], unbalance=UNBALANCE, settle=0.0, window=0.01, dt=DT,
                  rub_clearance=1e-12)
    assert w.statuses == ("ok", "rub") and "clearance" in w.messages[1]
    assert np.all(w.amplitude("2#.x") == 0.0)
    assert np.all(w.order_amplitude("2#.x", "LP") == 0.0)


def test_save_load_round_trip(linear: WaterfallResult, tmp_path: Path) -> None:
    path = linear.save(tmp_path / "w")
    assert path.name == "w.npz" and path.exists()
    back = WaterfallResult.load(path)
    for name in ("lp_speeds", "hp_speeds", "frequency_hz"):
        np.testing.assert_array_equal(getattr(back, name), getattr(linear, name))
    assert back.channels == linear.channels
    for c in linear.channels:
        np.testing.assert_array_equal(back.amplitude(c), linear.amplitude(c))
    assert back.statuses == linear.statuses and back.messages == linear.messages
    assert back.params == linear.params
    doc = json.loads(json.dumps(linear.to_dict()))
    assert doc["lp_rpm"] == pytest.approx(LP_RPM)
    assert doc["params"]["seal"] is None and doc["params"]["dt_s"] == DT
    assert len(doc["amplitudes_m"]["2#.x"]) == 3
    assert doc["orders"]["3#.x"]["1xHP_m"] == pytest.approx(
        list(linear.order_amplitude("3#.x", "HP")))
    assert "amplitudes_m" not in linear.to_dict(spectra=False)


def test_load_rejects_other_files(tmp_path: Path) -> None:
    p = tmp_path / "other.npz"
    np.savez(p, meta=np.array(json.dumps({"format": 99})))
    with pytest.raises(ParameterError, match="not a waterfall file"):
        WaterfallResult.load(p)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"lp_speeds": []}, "lp_speeds must be a non-empty"),
    ({"lp_speeds": [100.0, -1.0]}, "lp_speeds .* >= 0"),
    ({"lp_speeds": [[100.0]]}, "lp_speeds must be a non-empty 1-D"),
    ({"speed_ratio": -1.0}, "speed_ratio must be >= 0"),
    ({"settle": -0.1}, r"settle \(s\) must be >= 0"),
    ({"window": 0.0}, r"window \(s\) must be > 0"),
    ({"window": 1e-3}, "window / dt must be >= 16"),
    ({"dt": 3e-3, "window": 0.1}, r"dt must be < pi / \(2"),
    ({"model": "tiny"}, "model must be 'reduced' or 'full'"),
    ({"n_modes": 0}, r"n_modes must be an integer in \[1, 243\]"),
    ({"start": "cold"}, "start must be 'harmonic' or 'rest'"),
    ({"n_jobs": 0}, "n_jobs must be an integer >= 1"),
    ({"f_max": 0.0}, r"f_max \(Hz\) must be > 0"),
    ({"divergence_limit": 0.0}, r"divergence_limit \(m\) must be > 0"),
    ({"rub_clearance": -1e-4}, r"rub_clearance \(m\) must be > 0"),
    ({"channels": ("9#.x",)}, "channels must be a non-empty selection of 1#.x"),
    ({"channels": ()}, "channels must be a non-empty"),
    ({"seal": 2e7}, "seal must be a SealParams"),
    ({"unbalance": (Unbalance("HP", 99, 1e-4),)}, r"unbalance\[0\]: node must be in"),
])
def test_bad_arguments(kwargs: dict[str, object], match: str) -> None:
    args: dict[str, object] = {"lp_speeds": [500.0], "window": 0.02, "dt": 1e-4}
    args.update(kwargs)
    speeds = args.pop("lp_speeds")
    with pytest.raises(ParameterError, match=match):
        waterfall(None, speeds, **args)  # type: ignore[arg-type]


def test_seal_needs_a_seal_in_the_file(tmp_path: Path) -> None:
    p = tmp_path / "damped.toml"
    p.write_text(DAMPED_TOML)
    with pytest.raises(ParameterError, match=r"need a \[seal\] node pair"):
        waterfall(p, [100.0], seal=SEAL, window=0.02, dt=1e-4, model="full")


def test_zero_crossings_and_boundary() -> None:
    assert zero_crossings([0.0, 1.0, 2.0], [-1.0, 1.0, 3.0]) == [0.5]
    assert zero_crossings([0.0, 1.0], [1.0, 2.0]) == []
    g = np.array([[-2.0, -1.0, 1.0], [-1.0, 1.0, 3.0]])  # rows: y, columns: x
    m = StabilityMap("k_s", "mu", np.array([1.0, 2.0, 3.0]), np.array([0.1, 0.5]), g,
                     np.ones_like(g))
    b = stability_boundary(m)
    assert b["along_x"][0] == {"mu": 0.1, "k_s": [2.5]}
    assert b["along_x"][1]["k_s"] == [1.5]
    assert b["along_y"][1] == {"k_s": 2.0, "mu": pytest.approx([0.3])}
    assert b["stable_fraction"] == pytest.approx(0.5)


# ---------------------------------------------------------------- plots (smoke)
def test_response_plots_return_figures_and_write_png(linear: WaterfallResult,
                                                     system: RotorSystem,
                                                     tmp_path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from dualrotor_gym.plots.response import (
        plot_orbit,
        plot_spectrum,
        plot_stability_map,
        plot_time,
        plot_waterfall,
    )

    wl = LP_SPEEDS[2]
    res = simulate(system, ConstantSpeed(wl, RATIO * wl), 0.02, DT, unbalance=UNBALANCE)
    f, a = amplitude_spectrum(res.channel("2#.x"), res.dt)
    g = np.array([[-2.0, -1.0, 1.0], [-1.0, 1.0, 3.0]])
    smap = StabilityMap("k_s", "mu", np.array([1e7, 2e7, 3e7]), np.array([0.1, 0.5]), g,
                        np.ones_like(g))
    figs = {
        "waterfall": plot_waterfall(linear, "2#.x"),
        "orbit": plot_orbit(res, "2#"),
        "time": plot_time(res, "3#.x"),
        "spectrum": plot_spectrum(f, a, find_peaks(f, a, n_max=3)),
        "stability": plot_stability_map(smap),
        "stability_1d": plot_stability_map(StabilityMap("mu", "k_s", np.array([0.1, 0.5]),
                                                        np.array([2e7]), g[:1, :2],
                                                        np.ones((1, 2)))),
    }
    for name, fig in figs.items():
        assert isinstance(fig, Figure), name
        labels = [ax.get_xlabel() + ax.get_ylabel() for ax in fig.axes]
        assert any("(" in lab for lab in labels), name  # units on the axes
        out = tmp_path / f"{name}.png"
        fig.savefig(out)
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    ax3d = figs["waterfall"].axes[0]
    assert "amplitude" in ax3d.get_zlabel()  # type: ignore[attr-defined]
    with pytest.raises(ParameterError, match="no channel"):
        plot_waterfall(linear, "5#.x")
