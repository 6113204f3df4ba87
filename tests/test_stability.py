"""Linear seal stability: the linearised growth rate is what the nonlinear simulation shows."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import find_peaks

from dualrotor_gym.analysis.modal import modal_analysis, rpm_to_rad_s
from dualrotor_gym.analysis.stability import growth_rate, seal_modes, stability_map, with_seal
from dualrotor_gym.dynamics.excitation import ConstantSpeed
from dualrotor_gym.dynamics.integrate import simulate
from dualrotor_gym.dynamics.seal import SealForce, SealParams
from dualrotor_gym.errors import ParameterError
from dualrotor_gym.fe.assembly import RotorSystem, assemble

WL, WH = rpm_to_rad_s(10780.0), rpm_to_rad_s(14000.0)


@pytest.fixture(scope="module")
def system() -> RotorSystem:
    return assemble()


def test_with_seal_adds_only_on_seal_dofs(system: RotorSystem) -> None:
    p = SealParams(k_s=2e7, N0=50.0, mu=0.3, r_s=0.04)
    coupled = with_seal(system, WL, WH, p)
    d = system.seal_dofs()
    mask = np.ones(system.n_dof, dtype=bool)
    mask[d] = False
    np.testing.assert_array_equal(coupled.K[mask], system.K[mask])
    assert not np.allclose(coupled.K[np.ix_(d, d)], system.K[np.ix_(d, d)])
    # the seal couples the rotors: modes are no longer one rotor's alone at a crossing...
    m = seal_modes(system, WL, WH, p, n_modes=20)
    assert m.n_modes == 20
    # ...and without friction (mu = 0) the only circulatory terms left are the preload
    # moments N0*ey, -N0*ex; with N0 -> tiny they vanish and no mode can grow
    quiet = seal_modes(system, WL, WH, SealParams(k_s=2e7, N0=1e-6, mu=0.0, r_s=0.04),
                       n_modes=40)
    assert growth_rate(quiet)[0] < 0


def test_linear_growth_rate_matches_nonlinear_simulation(system: RotorSystem) -> None:
    """Start the nonlinear model on the least stable linear mode at tiny amplitude (full
    contact: r_s*|dth| << z0 = N0/k_s = 1 um) and fit the growth of its orbit peaks."""
    p = SealParams(k_s=5e7, N0=50.0, mu=0.3, r_s=0.04)
    m = seal_modes(system, WL, WH, p)
    sigma, i = growth_rate(m)
    assert sigma > 1.0  # this case is linearly unstable (the test needs growth to fit)
    shape = m.shapes[:, i]
    amp = 1e-9  # m: keeps r_s*|dth| around 1e-10 m, far inside full contact
    q0 = amp * shape.real
    v0 = amp * (m.eigenvalues[i] * shape).real
    seal = SealForce(p, system.seal_dofs())
    res = simulate(system, ConstantSpeed(WL, WH), t_end=0.4, dt=1e-4, forces=[seal],
                   q0=q0, v0=v0)
    assert res.status == "ok"
    x = res.channel("2#.x")
    peaks, _ = find_peaks(x)
    tp, xp = res.t[peaks], x[peaks]
    keep = tp > 0.05  # let the tiny admixture of other modes decay
    slope = np.polyfit(tp[keep], np.log(xp[keep]), 1)[0]
    # Newmark's growth-rate error is O((w dt)^2) ~ 1e-3 at 59 Hz; the kernel's deviation
    # from its linearisation is O(amplitude/z0) ~ 1e-3; peak picking on a sampled sine
    # adds ~1e-3 scatter: 1% bounds them together
    assert slope == pytest.approx(sigma, rel=1e-2)  # observed: 4.0233 vs 4.0220 1/s


def test_stability_map_shape_and_monotonicity(system: RotorSystem) -> None:
    base = SealParams(k_s=1e7, N0=50.0, mu=0.3, r_s=0.04)
    smap = stability_map(system, WL, WH, base, "k_s", np.array([1e7, 3e7, 5e7]),
                         "mu", np.array([0.1, 0.5]), n_modes=20)
    assert smap.growth.shape == (2, 3)
    # at mu = 0.5 the least stable mode is the fan's forward mode, driven by the
    # friction-tilt coupling kappa = mu*k_s*r_s/2: its growth rises with k_s. (At low mu the
    # least stable mode is a backward one that the seal's friction damps, so no monotonicity
    # in k_s holds there.) More friction is less stable at every k_s.
    assert np.all(np.diff(smap.growth[1]) > 0)
    assert np.all(smap.growth[1] > smap.growth[0])
    with pytest.raises(ParameterError, match="unknown SealParams field"):
        stability_map(system, WL, WH, base, "k", np.array([1.0]), "mu", np.array([0.1]))


def test_without_seal_the_model_is_stable(system: RotorSystem) -> None:
    m = modal_analysis(system, WL, WH)
    # the default model has no Rayleigh damping yet, so its highest shaft modes (tens of kHz,
    # nodes at the bearings) are undamped: Re(lambda) = 0 up to the eigensolver's round-off,
    # ~eps * |lambda|_max = 5e-11 1/s. Nothing may grow beyond that.
    lam_max = float(np.max(np.abs(m.eigenvalues)))
    assert growth_rate(m)[0] <= 1e-14 * lam_max
    # and the seal-free modes up to 500 Hz are all damped
    low = m.frequency_hz < 500.0
    assert np.all(m.eigenvalues.real[low] < 0)


def test_stability_vs_speed_matches_pointwise(system: RotorSystem) -> None:
    from dualrotor_gym.analysis.stability import stability_vs_speed

    p = SealParams(k_s=5e7, N0=50.0, mu=0.3, r_s=0.04)
    speeds = np.array([0.5 * WL, WL])
    sv = stability_vs_speed(system, speeds, p, n_modes=30)
    g_op, _ = growth_rate(seal_modes(system, WL, WH, p, n_modes=30))
    # the same eigen-solve at the operating point: identical to round-off
    assert sv.growth[1] == pytest.approx(g_op, rel=1e-12)
    assert sv.hp_speeds[1] == pytest.approx(WH, rel=1e-12)
    assert sv.growth[1] > 0 and sv.whirl[1] in ("FW", "BW", "mixed")
    with pytest.raises(ParameterError, match="lp_speeds must be"):
        stability_vs_speed(system, np.array([-1.0]), p)
