"""Tests of the inter-shaft seal model (dualrotor_gym.dynamics.seal) against
shared/design/seal-model.md, the slow twin in tests/seal_reference.py, and closed forms.

Parameters: k_s = 2e6 N/m, N0 = 200 N (z0 = 1e-4 m), mu = 0.2, r_s = 0.05 m, so
kappa = mu*k_s*r_s/2 = 1e4 N/rad, k_th = k_s*r_s^2/2 = 2500 N m/rad, and at |W| = 300 rad/s
the spin sliding speed is V = |W|*r_s = 15 m/s and c = mu*N0/(2*V) = 1.33 N s/m.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from seal_reference import face_state, seal_load_reference, spring_energy

from dualrotor_gym.dynamics.seal import (
    SealFace,
    SealForce,
    SealParams,
    seal_jacobian,
    seal_linearisation,
    seal_load,
)
from dualrotor_gym.errors import ParameterError

P = SealParams(k_s=2e6, N0=200.0, mu=0.2, r_s=0.05)
# option sets: the paper's face; two opposite faces with axial offsets; lateral normal load
CONFIGS = {
    "paper": P,
    "two_faces": SealParams(2e6, 200.0, 0.2, 0.05,
                            faces=(SealFace(1, 0.01), SealFace(-1, -0.012))),
    "lateral": SealParams(2e6, 200.0, 0.2, 0.05, faces=(SealFace(1, 0.02),),
                          lateral_normal_load=True),
}
SPEEDS = [(500.0, 800.0), (900.0, 400.0)]  # W = -300 rad/s (HP faster) and W = +500 rad/s


def kappa_kth_c(p: SealParams, w_l: float, w_h: float) -> tuple[float, float, float]:
    big_w = w_l - w_h
    return (p.mu * np.sign(big_w) * p.k_s * p.r_s / 2, p.k_s * p.r_s**2 / 2,
            p.mu * p.N0 / (2 * abs(big_w) * p.r_s))


def fd_jacobian(q, qd, w_l, w_h, p, h=1e-7, hd=1e-5):
    """Central differences: K = -dF/dq, C = -dF/dqdot (steps in m or rad, m/s or rad/s)."""
    k = np.zeros((8, 8))
    c = np.zeros((8, 8))
    for j in range(8):
        e = np.zeros(8)
        e[j] = h
        k[:, j] = -(seal_load(q + e, qd, w_l, w_h, p) - seal_load(q - e, qd, w_l, w_h, p)) / (2 * h)
        e[j] = hd
        c[:, j] = -(seal_load(q, qd + e, w_l, w_h, p) - seal_load(q, qd - e, w_l, w_h, p)) / (
            2 * hd)
    return k, c


@st.composite
def seal_states(draw, regime: str):
    """(q, qd, wL, wH, params) in a contact regime of the normal-(+1) faces.

    With m = z0 + c0 the mean compression and R = r_s*|dth| its sinusoid's amplitude:
    "full" R/m < 0.95; "loss" m > 0 and R/m > 1.05 (arc longer than half the circle);
    "separating" -0.9 z0 < m < 0 and R/|m| > 1.05 (arc shorter than half the circle). The
    LP tilt and the eccentricity set c0 = -thxL*ey + thyL*ex, then dth sets R. Lateral
    sliding stays below 0.3 of the spin sliding (the rule's documented range).
    """
    fl = st.floats
    w_l = draw(fl(50.0, 1000.0))
    w_h = draw(fl(50.0, 1000.0).filter(lambda w: abs(w - w_l) > 50.0))
    p = CONFIGS[draw(st.sampled_from(sorted(CONFIGS)))]
    th_l = np.array([draw(fl(-5e-3, 5e-3)) for _ in range(2)])
    e = np.array([draw(fl(-2e-4, 2e-4)) for _ in range(2)])
    if regime == "separating":  # move e along (thyL, -thxL) until c0 = target
        psi = draw(fl(0.0, 2 * math.pi))
        th_l = draw(fl(1e-2, 3e-2)) * np.array([math.cos(psi), math.sin(psi)])
        c0_target = -p.z0 * draw(fl(1.1, 1.9))
        grad = np.array([th_l[1], -th_l[0]])
        e = e + (c0_target - grad @ e) * grad / (grad @ grad)
    c0 = -th_l[0] * e[1] + th_l[1] * e[0]
    m = p.z0 + c0
    ratio = draw(fl(0.0, 0.95) if regime == "full" else fl(1.05, 20.0))
    phase = draw(fl(0.0, 2 * math.pi))
    dth = ratio * abs(m) / p.r_s * np.array([math.cos(phase), math.sin(phase)])
    x_h = np.array([draw(fl(-1e-3, 1e-3)) for _ in range(2)])
    q = np.array([*(x_h + e), *th_l, *x_h, *(th_l - dth)])
    v_spin = abs(w_l - w_h) * p.r_s
    speed, ang = draw(fl(0.0, 0.3)) * v_spin, draw(fl(0.0, 2 * math.pi))
    qd = np.array([draw(fl(-1.0, 1.0)) for _ in range(8)])
    qd[[2, 3, 6, 7]] *= 0.1  # rad/s
    # uniform part of the sliding, u = (ex' + wL*ey, ey' - wL*ex), of magnitude `speed`
    u = speed * np.array([math.cos(ang), math.sin(ang)])
    qd[4:6] = qd[0:2] - (u - w_l * np.array([e[1], -e[0]]))
    for face in p.faces:  # an offset face sees x + d*thy, y - d*thx: keep its rho <= 0.3
        qf, qdf = face_state(q, face.offset), face_state(qd, face.offset)
        ef, edf = qf[0:2] - qf[4:6], qdf[0:2] - qdf[4:6]
        assume(np.hypot(edf[0] + w_l * ef[1], edf[1] - w_l * ef[0]) <= 0.3 * v_spin)
    return q, qd, w_l, w_h, p


def _compare_with_twin(state):
    q, qd, w_l, w_h, p = state
    got = seal_load(q, qd, w_l, w_h, p)
    ref = seal_load_reference(q, qd, w_l, w_h, p)
    # Measured agreement is ~1e-15 of the load. The quadrature error is set by how fast the
    # friction direction turns, i.e. by rho = lateral/spin sliding: at rho = 0.3 the
    # 32-point periodic rule and the 24-point Gauss rule on at most half the circle give
    # < 1e-14 (at rho = 0.5, 5e-10). The bound 1e-10 adds quad_vec's 1e-13 and catches any
    # sign, factor or arc-placement error (those are O(1)). The floor 1e-13*N0 is the
    # round-off of sums of terms ~N0 (see test_zero_vibration_gives_zero_load).
    atol = 1e-10 * np.abs(ref).max() + 1e-13 * p.N0
    np.testing.assert_allclose(got, ref, rtol=0, atol=atol)


@settings(max_examples=20, deadline=None)
@given(seal_states("full"))
def test_kernel_matches_twin_full_contact(state):
    _compare_with_twin(state)


@settings(max_examples=20, deadline=None)
@given(seal_states("loss"))
def test_kernel_matches_twin_with_contact_loss(state):
    _compare_with_twin(state)


@settings(max_examples=20, deadline=None)
@given(seal_states("separating"))
def test_kernel_matches_twin_on_short_contact_arcs(state):
    _compare_with_twin(state)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_zero_vibration_gives_zero_load(name):
    z = np.zeros(8)
    for w_l, w_h in [*SPEEDS, (600.0, 600.0)]:
        f = seal_load(z, z, w_l, w_h, CONFIGS[name])
        # uniform pressure: the sums of sin/cos over the 32 nodes cancel to round-off of the
        # terms (mu*N0 = 40 N, N0*r_s = 10 N m) times ~1e-15
        assert np.abs(f).max() < 1e-13 * P.N0


def test_contact_lost_all_around_gives_zero_load():
    # no relative tilt, c0 = thyL*ex = 0.01*(-0.02) = -2e-4 < -z0: the faces separate
    q = np.array([-0.02, 0, 0, 0.01, 0, 0, 0, 0.01])
    qd = np.full(8, 0.3)
    np.testing.assert_array_equal(seal_load(q, qd, 500.0, 800.0, P), np.zeros(8))


def test_newtons_third_law_for_forces():
    rng = np.random.default_rng(1)
    for name, p in CONFIGS.items():
        for _ in range(20):
            q = rng.normal(size=8) * [1e-4, 1e-4, 3e-3, 3e-3, 1e-4, 1e-4, 3e-3, 3e-3]
            qd = rng.normal(size=8)
            f = seal_load(q, qd, 500.0, 800.0, p)
            # exact: each friction/lateral term is added to LP and subtracted from HP
            assert f[4] == -f[0] and f[5] == -f[1], name
            assert np.abs(f[:2]).max() > 0.0


def test_coulomb_limit_at_equal_speeds_without_tilt():
    rng = np.random.default_rng(2)
    w = 700.0
    for _ in range(20):
        e = rng.normal(size=2) * 1e-4
        v_rel = rng.normal(size=2)
        q = np.array([e[0], e[1], 0, 0, 0, 0, 0, 0])
        qd = np.array([v_rel[0], v_rel[1], 0, 0, 0, 0, 0, 0])
        # W = 0: uniform sliding v = (ex' + w*ey, ey' - w*ex) all around the contact
        v = np.array([v_rel[0] + w * e[1], v_rel[1] - w * e[0]])
        speed = np.hypot(*v)
        assert speed > 100 * P.eps_v  # |v| >> eps
        f = seal_load(q, qd, w, w, P)
        coulomb = -P.mu * P.N0 * v / speed
        # regularised exactly: -mu*N0*v/sqrt(|v|^2 + eps^2) (uniform pressure, exact rule)
        reg = -P.mu * P.N0 * v / math.sqrt(speed**2 + P.eps_v**2)
        np.testing.assert_allclose(f[:2], reg, rtol=1e-13, atol=1e-13 * P.mu * P.N0)
        # the regularisation shrinks |F| by 1 - 1/sqrt(1 + (eps/|v|)^2) <= (eps/|v|)^2 / 2
        bound = 0.5 * (P.eps_v / speed) ** 2 * P.mu * P.N0
        assert np.abs(f[:2] - coulomb).max() <= bound * (1 + 1e-9)
        # uniform pressure N0/(2 pi) on a circle offset by -e from the LP axis
        np.testing.assert_allclose(f[2:4], [P.N0 * e[1], -P.N0 * e[0]], rtol=1e-12)


def secant_gain(amp: float, z0: float) -> float:
    """g = [2 z0 cos b + (A/2)(pi + 2b - sin 2b)] / (pi A), b = arcsin(z0/A), for A >= z0."""
    b = math.asin(z0 / amp)
    return (2 * z0 * math.cos(b) + amp / 2 * (math.pi + 2 * b - math.sin(2 * b))) / (math.pi * amp)


def test_secant_gain_formula_limits():
    z0 = P.z0
    assert secant_gain(z0, z0) == pytest.approx(1.0, abs=1e-15)
    gains = [secant_gain(z0 * s, z0) for s in (1.0, 1.5, 3.0, 10.0, 1e3, 1e8)]
    assert all(a > b for a, b in itertools.pairwise(gains))
    assert abs(gains[-1] - 0.5) < 1e-8  # g - 1/2 ~ 2/(pi*A/z0) = 6.4e-9 at A = 1e8 z0


@pytest.mark.parametrize("w_l, w_h", SPEEDS)
@pytest.mark.parametrize("amp_ratio", [1.0, 1.001, 1.5, 3.0, 10.0, 100.0, 1e4])
def test_secant_gain_on_moments_and_friction_tilt_force(w_l, w_h, amp_ratio):
    kappa, k_th, _ = kappa_kth_c(P, w_l, w_h)
    direction = 0.7  # rad, a tilt with both components
    dth = amp_ratio * P.z0 / P.r_s * np.array([math.cos(direction), math.sin(direction)])
    th_h = np.array([2e-4, -1e-4])
    q = np.array([0, 0, *(th_h + dth), 0, 0, *th_h])  # pure relative tilt, no eccentricity
    f = seal_load(q, np.zeros(8), w_l, w_h, P)
    g = secant_gain(amp_ratio * P.z0, P.z0)
    v = abs(w_l - w_h) * P.r_s
    reg = v / math.sqrt(v**2 + P.eps_v**2)  # the regularised |t| at sliding speed v
    # on the arc the integrand is (m + R cos)*{sin, cos}: the 24-point rule is exact to
    # round-off; 1e-12 leaves room for acos near the arc ends
    np.testing.assert_allclose(f[6:8], g * k_th * dth, rtol=1e-12)
    np.testing.assert_allclose(f[2:4], -g * k_th * dth, rtol=1e-12)
    np.testing.assert_allclose(f[0:2], g * kappa * reg * dth, rtol=1e-12)


@pytest.mark.parametrize("name", ["paper", "two_faces", "lateral"])
@pytest.mark.parametrize("w_l, w_h", SPEEDS)
def test_fd_jacobian_at_centre_equals_linearisation(name, w_l, w_h):
    p = CONFIGS[name]
    k_lin, c_lin = seal_linearisation(w_l, w_h, p)
    k_fd, c_fd = fd_jacobian(np.zeros(8), np.zeros(8), w_l, w_h, p)
    # Error budget, relative to the largest entry: regularisation (eps/V)^2/2 <= 2.2e-11,
    # round-off eps_mach*|F terms|/h ~ 1e-16*40 N/1e-7 = 4e-8 N/m (~1e-11), truncation
    # h^2*F''' (measured 1e-11). 1e-9 leaves a factor 100, while a wrong entry is O(1).
    for fd, lin in ((k_fd, k_lin), (c_fd, c_lin)):
        np.testing.assert_allclose(fd, lin, rtol=0, atol=1e-9 * np.abs(lin).max())
    if name == "paper":  # the doc's entries themselves
        kappa, k_th, c = kappa_kth_c(p, w_l, w_h)
        assert k_lin[0, 2] == pytest.approx(-kappa) and k_lin[1, 3] == pytest.approx(-kappa)
        assert k_lin[6, 2] == pytest.approx(-k_th) and k_lin[2, 2] == pytest.approx(k_th)
        assert k_lin[0, 1] == pytest.approx(c * w_l) and c_lin[0, 0] == pytest.approx(c)
        assert k_lin[2, 1] == pytest.approx(-p.N0) and k_lin[3, 0] == pytest.approx(p.N0)


def test_two_opposite_faces_cancel_kappa_and_add_moments():
    p2 = SealParams(2e6, 200.0, 0.2, 0.05, faces=(SealFace(1), SealFace(-1)))
    kappa, k_th, c = kappa_kth_c(P, 500.0, 800.0)
    k_fd, c_fd = fd_jacobian(np.zeros(8), np.zeros(8), 500.0, 800.0, p2)
    atol = 1e-9 * abs(kappa)  # as in the test above (kappa is the largest entry of one face)
    assert abs(k_fd[0, 2]) < atol and abs(k_fd[1, 3]) < atol  # kappa cancels (|kappa|=1e4)
    assert abs(k_fd[2, 1]) < atol  # so do the N0*ey moments
    assert k_fd[2, 2] == pytest.approx(2 * k_th, rel=1e-9)  # tilt springs add
    assert c_fd[0, 0] == pytest.approx(2 * c, rel=1e-9)  # friction damping adds


@pytest.mark.parametrize("seed", range(4))
def test_analytic_jacobian_matches_finite_differences(seed):
    rng = np.random.default_rng(seed)
    p = CONFIGS[sorted(CONFIGS)[seed % 3]]
    q = rng.normal(size=8) * [1e-4, 1e-4, 5e-3, 5e-3, 1e-4, 1e-4, 5e-3, 5e-3]  # A/z0 ~ 5
    qd = rng.normal(size=8)
    k_an, c_an = seal_jacobian(q, qd, 500.0, 800.0, p)
    k_fd, c_fd = fd_jacobian(q, qd, 500.0, 800.0, p)
    # Contact is partly lost here; the load is C1 but not C2 in q where an arc end moves, so
    # central differences lose accuracy near such states: measured <= 5e-9 of max|K| over
    # 200 random states; 1e-7 bounds it while a wrong derivative term is O(1e-2..1).
    np.testing.assert_allclose(k_an, k_fd, rtol=0, atol=1e-7 * np.abs(k_an).max())
    np.testing.assert_allclose(c_an, c_fd, rtol=0, atol=1e-7 * np.abs(c_an).max())


def _loss_state():
    q = np.array([1e-5, -2e-5, 2 * P.z0 / P.r_s, 0.3 * P.z0 / P.r_s, 0, 0, 0, 0])  # A = 2.02 z0
    qd = np.array([4.5, -3.0, 0, 0, 0, 0, 0, 0])  # 0.36 of the 15 m/s spin sliding
    return q, qd


def _short_arc_state():
    # c0 = thyL*ex = 0.02*(-7.5e-3) = -1.5 z0, so m = z0 + c0 = -0.5 z0 < 0: the faces
    # separate on average and touch on an arc of half-width acos(0.5/2) = 1.32 rad (R = 2 z0)
    q = np.array([-7.5e-3, 0, 0, 0.02, 0, 0, 0, 0.02 - 2 * P.z0 / P.r_s])
    # u = (ex' + wL*ey, ey' - wL*ex) = (3, -5.25 + 3.75) = (3, -1.5) m/s: 0.22 of 15 m/s
    qd = np.array([0, 0, 0, 0, -3.0, 5.25, 0, 0])
    return q, qd


@pytest.mark.parametrize("state", [_loss_state, _short_arc_state])
def test_gauss_legendre_on_the_arc_converges_fast(state):
    q, qd = state()
    ref = seal_load_reference(q, qd, 500.0, 800.0, P)
    err = {}
    for n in (4, 8, 16, 24):
        p = SealParams(2e6, 200.0, 0.2, 0.05, n_gauss=n)
        err[n] = np.abs(seal_load(q, qd, 500.0, 800.0, p) - ref).max() / np.abs(ref).max()
    assert err[16] < 1e-10 and err[24] < 1e-10  # the doc's "16-24 points reach ~1e-10"
    assert err[4] > 1e-6 and err[4] > 100 * err[8]  # it is converging, not exact at any n


def test_quadrature_is_continuous_where_contact_starts_to_open():
    # at R = m the rule switches from the uniform one to "circle minus gap": as the gap
    # closes its Gauss part vanishes, so the load is continuous (and C1); a jump of the
    # size of a quadrature error (1e-10 of the load for a 0.5-0.3 rule) would show here
    qd = np.array([2.0, 1.0, 0, 0, 0, 0, 0, 0])
    loads = []
    for ratio in (1 - 1e-9, 1 + 1e-9):
        q = np.array([0, 0, ratio * P.z0 / P.r_s, 0, 0, 0, 0, 0])
        loads.append(seal_load(q, qd, 500.0, 800.0, P))
    # dF/dA * dA ~ |F| * 2e-9; 1e-8 bounds it while a jump of 1e-7 of |F| would fail
    assert np.abs(loads[1] - loads[0]).max() < 1e-8 * np.abs(loads[0]).max()


def test_uniform_grid_over_whole_circle_converges_slowly():
    q, qd = _loss_state()
    ref = seal_load_reference(q, qd, 500.0, 800.0, P)
    ns = np.array([64, 128, 256, 512, 1024, 2048])
    errs = np.array([
        np.abs(seal_load_reference(q, qd, 500.0, 800.0, P, "uniform", int(n)) - ref).max()
        for n in ns]) / np.abs(ref).max()
    # the kink of max(0, .) at the arc ends: error ~ N^-2 with a ripple in the kink's grid
    # phase; a least-squares slope over 5 octaves averages the ripple
    slope = np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert -2.6 < slope < -1.4
    assert errs[-1] > 1e-9  # still far from the 24-point Gauss rule on the arc (< 1e-10)


def _whirl(amp, direction, om=300.0, lam=1.0, n=64):
    """LP seal node on a circular orbit of radius amp (m), slope along the displacement:
    thyL = lam*xL, thxL = -lam*yL (lam in rad/m); direction +1 forward, -1 backward."""
    t = np.arange(n) * 2 * np.pi / (om * n)
    x, y = amp * np.cos(om * t), direction * amp * np.sin(om * t)
    xd, yd = -amp * om * np.sin(om * t), direction * amp * om * np.cos(om * t)
    q = np.zeros((n, 8))
    qd = np.zeros((n, 8))
    q[:, 0], q[:, 1], q[:, 3], q[:, 2] = x, y, lam * x, -lam * y
    qd[:, 0], qd[:, 1], qd[:, 3], qd[:, 2] = xd, yd, lam * xd, -lam * yd
    return q, qd, 2 * np.pi / (om * n)


@pytest.mark.parametrize("w_l, w_h", SPEEDS)
@pytest.mark.parametrize("direction", [1, -1])
def test_work_per_cycle_on_tilt_whirl_follows_linear_model(w_l, w_h, direction):
    k_lin, c_lin = seal_linearisation(w_l, w_h, P)
    rel = []
    for amp in (1e-4, 1e-5):  # R = r_s*lam*amp <= 5e-6 m << z0: full contact
        q, qd, dt = _whirl(amp, direction)
        # periodic integrand: the uniform rule in time is spectrally accurate
        work = dt * sum(seal_load(q[i], qd[i], w_l, w_h, P) @ qd[i] for i in range(len(q)))
        lin = dt * sum((-k_lin @ q[i] - c_lin @ qd[i]) @ qd[i] for i in range(len(q)))
        # kappa term alone: 2 pi kappa lam amp^2 per forward cycle, sign flipped backward;
        # it dominates the friction damping c*(wL +- Om) here
        kappa = kappa_kth_c(P, w_l, w_h)[0]
        assert np.sign(lin) == np.sign(kappa * direction)
        assert np.sign(work) == np.sign(lin)
        rel.append(abs(work - lin) / abs(lin))
    # nonlinear corrections to the load are O(amp^2) and their cubic terms average out over
    # the orbit, so the relative gap falls like amp^2: measured 3e-6 at 1e-4 m (W < 0)
    assert rel[0] < 1e-4
    assert 30 < rel[0] / rel[1] < 300  # ~100 for a tenfold smaller orbit


def _cycle_work(q, qd, dt, w_l, w_h, p):
    return dt * sum(seal_load(q[i], qd[i], w_l, w_h, p) @ qd[i] for i in range(len(q)))


@pytest.mark.parametrize("om", [300.0, 700.0])
def test_friction_damping_is_rotating_damping(om):
    # pure lateral forward whirl of the LP node, radius a: F = -c*(e' - wL z x e) gives
    # W = 2 pi c a^2 (wL - Om) per cycle: energy in below wL = 500 rad/s, out above it
    a = 1e-5
    q, qd, dt = _whirl(a, 1, om=om, lam=0.0)
    c = kappa_kth_c(P, 500.0, 800.0)[2]
    expect = 2 * np.pi * c * a**2 * (500.0 - om)
    # the nonlinear friction direction adds O((a*Om/V)^2) = (3e-3/15)^2 = 4e-8 (measured
    # 2e-9), the regularisation (eps/V)^2/2 = 2e-11; the time rule is exact for harmonic
    # products. rel=1e-6 bounds these; the formula's factors (2, wL - Om) are O(1) away.
    assert _cycle_work(q, qd, dt, 500.0, 800.0, P) == pytest.approx(expect, rel=1e-6)


@pytest.mark.parametrize("lateral", [False, True])
def test_preload_moment_is_circulatory_without_lateral_normal_load(lateral):
    # mu = 0; LP orbit e = a(cos, sin) with tilt (thxL, thyL) = b(cos, sin) (in quadrature
    # with the slope-parallel whirl above). MxL = N0*ey, MyL = -N0*ex do the work
    # -2 pi N0 a b per cycle; the lateral normal load (-N0*thyL, N0*thxL) cancels it exactly
    p = SealParams(2e6, 200.0, 0.0, 0.05, lateral_normal_load=lateral)
    a, b, om, n = 1e-5, 1e-4, 300.0, 64
    t = np.arange(n) * 2 * np.pi / (om * n)
    cs, sn = np.cos(om * t), np.sin(om * t)
    q = np.zeros((n, 8))
    qd = np.zeros((n, 8))
    q[:, 0], q[:, 1], q[:, 2], q[:, 3] = a * cs, a * sn, b * cs, b * sn
    qd[:, 0], qd[:, 1], qd[:, 2], qd[:, 3] = -a * om * sn, a * om * cs, -b * om * sn, b * om * cs
    work = _cycle_work(q, qd, 2 * np.pi / (om * n), 500.0, 800.0, p)
    scale = 2 * np.pi * p.N0 * a * b
    # second-order terms (c0 = thyL*ex - thxL*ey = 0 here; R = r_s*b << z0) leave the
    # linear result exact up to round-off of sums ~k_th*b^2 per step: 1e-9 of the scale
    assert work == pytest.approx(0.0 if lateral else -scale, abs=1e-9 * scale)


@pytest.mark.parametrize("lateral", [False, True])
def test_normal_load_is_the_spring_energy_gradient(lateral):
    # with mu = 0 only the normal load remains; its moments are the generalised forces
    # -dU/dtheta of U = k_s/(4 pi) int max(0, z0 + dz)^2; with the lateral option the
    # lateral forces are -dU/dx too (without it they are zero). Offsets only with the
    # option: at offset d, U depends on thy through x + d*thy as well, and that part of
    # -dU/dthy is the moment d*Fx of the lateral normal load, absent without the option.
    d = 0.01 if lateral else 0.0
    p = SealParams(2e6, 200.0, 0.0, 0.05, faces=(SealFace(1, d), SealFace(-1, -d)),
                   lateral_normal_load=lateral)
    rng = np.random.default_rng(5)
    q = rng.normal(size=8) * [1e-3, 1e-3, 4e-3, 4e-3, 1e-3, 1e-3, 4e-3, 4e-3]
    f = seal_load(q, np.zeros(8), 500.0, 800.0, p)
    grad = np.zeros(8)
    h = 1e-7  # m or rad
    for j in range(8):
        e = np.zeros(8)
        e[j] = h
        grad[j] = (spring_energy(q + e, p) - spring_energy(q - e, p)) / (2 * h)
    # quad of a polynomial in cos per arc is exact to ~1e-16 of U ~ 1e-2 J, so round-off of
    # the difference is ~1e-18 J/1e-7 = 1e-11; truncation h^2*U''' ~ 1e-12 of |F|
    expect = -grad if lateral else np.where(np.arange(8) % 4 >= 2, -grad, 0.0)
    np.testing.assert_allclose(f, expect, rtol=0, atol=1e-8 * np.abs(grad).max())


# ---------------------------------------------------------------- validation
@pytest.mark.parametrize("kwargs, match", [
    ({"k_s": -1.0}, r"k_s .*> 0"),
    ({"k_s": 0.0}, r"k_s .*> 0"),
    ({"N0": -5.0}, r"N0 .*>= 0"),
    ({"mu": -0.1}, r"mu must be >= 0"),
    ({"r_s": float("nan")}, r"r_s .*finite"),
    ({"eps_v": 0.0}, r"eps_v .*> 0"),
    ({"n_gauss": 1}, r"n_gauss must be in \[2, 512\]"),
    ({"n_uniform": 2.5}, r"n_uniform must be an integer"),
    ({"faces": ()}, r"faces must be a non-empty tuple"),
    ({"faces": ((0, 0.0),)}, r"faces\[0\].*normal must be \+1 or -1"),
    ({"faces": ((1, float("inf")),)}, r"offset must be finite"),
    ({"lateral_normal_load": "yes"}, r"lateral_normal_load must be True or False"),
])
def test_params_validation(kwargs, match):
    base = {"k_s": 2e6, "N0": 200.0, "mu": 0.2, "r_s": 0.05}
    with pytest.raises(ParameterError, match=match):
        SealParams(**{**base, **kwargs})


def test_faces_accept_normal_offset_pairs():
    p = SealParams(2e6, 200.0, 0.2, 0.05, faces=((-1, 0.01),))  # type: ignore[arg-type]
    assert p.faces == (SealFace(-1, 0.01),)


def test_face_validation():
    with pytest.raises(ParameterError, match=r"normal must be \+1 or -1"):
        SealFace(normal=2)
    with pytest.raises(ParameterError, match=r"normal must be \+1 or -1"):
        SealFace(normal=True)  # a bool is not a face orientation


@pytest.mark.parametrize("q, match", [
    (np.zeros(7), r"q must have shape \(8,\)"),
    (np.zeros((8, 1)), r"q must have shape \(8,\)"),
    (np.array([0, 0, np.nan, 0, 0, 0, 0, 0]), r"q must be finite, got thxL=nan"),
    (np.array([0, 0, 0, 0, 0, np.inf, 0, 0]), r"q must be finite, got yH=inf"),
    (np.zeros(8, dtype=complex), r"q must hold real numbers"),
    (["a"] * 8, r"q must hold real numbers"),
])
def test_load_input_validation(q, match):
    with pytest.raises(ParameterError, match=match):
        seal_load(q, np.zeros(8), 500.0, 800.0, P)
    with pytest.raises(ParameterError, match=match):
        seal_jacobian(q, np.zeros(8), 500.0, 800.0, P)


def test_load_rate_and_speed_validation():
    with pytest.raises(ParameterError, match=r"qdot must be finite"):
        seal_load(np.zeros(8), np.full(8, np.nan), 500.0, 800.0, P)
    with pytest.raises(ParameterError, match=r"omega_lp .*finite"):
        seal_load(np.zeros(8), np.zeros(8), float("nan"), 800.0, P)
    with pytest.raises(ParameterError, match=r"params must be a SealParams"):
        seal_load(np.zeros(8), np.zeros(8), 500.0, 800.0, {"k_s": 1.0})  # type: ignore[arg-type]


def test_load_accepts_lists_and_non_contiguous_arrays():
    q = np.zeros((8, 2))
    q[:, 0] = [1e-5, 0, 1e-3, 0, 0, 0, 0, 0]
    f1 = seal_load(q[:, 0], [0] * 8, 500.0, 800.0, P)  # strided view and int list
    f2 = seal_load(q[:, 0].tolist(), np.zeros(8), 500, 800, P)
    np.testing.assert_array_equal(f1, f2)
    assert f1.shape == (8,) and f1.dtype == np.float64 and abs(f1[0]) > 0


def test_linearisation_valid_range():
    with pytest.raises(ParameterError, match=r"omega_lp != omega_hp"):
        seal_linearisation(600.0, 600.0, P)
    with pytest.raises(ParameterError, match=r"N0 > 0"):
        seal_linearisation(500.0, 800.0, SealParams(2e6, 0.0, 0.2, 0.05))
    with pytest.raises(ParameterError, match=r"omega_hp .*finite"):
        seal_linearisation(500.0, float("inf"), P)


def test_seal_force_adapter_for_the_integrator():
    force = SealForce(P, np.arange(10, 18))
    rng = np.random.default_rng(7)
    q = rng.normal(size=8) * [1e-4, 1e-4, 5e-3, 5e-3, 1e-4, 1e-4, 5e-3, 5e-3]
    qd = rng.normal(size=8)
    f, k, c = force.evaluate(q, qd, 500.0, 800.0)
    k_ref, c_ref = seal_jacobian(q, qd, 500.0, 800.0, P)
    # same kernel, same nodes: identical to the last bit
    np.testing.assert_array_equal(f, seal_load(q, qd, 500.0, 800.0, P))
    np.testing.assert_array_equal(k, k_ref)
    np.testing.assert_array_equal(c, c_ref)
    with pytest.raises(ParameterError, match=r"8 distinct non-negative DOF indices"):
        SealForce(P, np.array([0, 1, 2, 3, 4, 5, 6, 6]))
