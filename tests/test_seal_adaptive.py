"""The seal's adaptive quadrature (``SealParams.quadrature="adaptive"``).

Tiers: closed form (the Gauss-Kronrod constants), independent reference (the graded-panel
composite rule of ``tests/seal_reference.py``, itself checked against ``scipy.integrate.quad``
with the stick-slip point as a breakpoint), and a random sweep over reachable states, a fifth of
them at exactly ``wL == wH`` and two fifths with ``|wL - wH|`` below 10 rad/s and the lateral
sliding targeted at the spin sliding (the case the fixed rule gets wrong by up to ~10%).
"""

from __future__ import annotations

import numpy as np
import pytest
import seal_reference as ref
from scipy.integrate import quad

from dualrotor_gym.dynamics.seal import (
    SealFace,
    SealParams,
    gauss_kronrod_rule,
    seal_jacobian,
    seal_load,
)
from dualrotor_gym.errors import ParameterError
from dualrotor_gym.kernels.seal import _face
from dualrotor_gym.kernels.seal_adaptive import (
    MAX_INTERVALS,
    WORK_SIZE,
    adaptive_rule,
    adaptive_rule_into,
)

# the target: the seal force within 1e-8 relative of the exact arc integral
TARGET = 1e-8
BLOCKS = ((0, 1), (2, 3), (6, 7))  # LP friction (N), LP and HP moments (N m); FH = -FL


def random_state(rng: np.random.Generator) -> tuple:
    """(q, qd, wL, wH, params) the integrator or an environment can reach: seal parameters
    around the paper's ranges, speeds to 1500 rad/s (14,300 rpm), displacements to 0.3 mm and
    tilts to 1 mrad (full, partial and lost contact), whirl rates to 2000 rad/s."""
    p = SealParams(k_s=10 ** rng.uniform(6, 8), N0=rng.uniform(10, 200),
                   mu=rng.uniform(0.05, 0.5), r_s=rng.uniform(0.02, 0.08),
                   quadrature="adaptive")
    w_l = rng.uniform(0.0, 1500.0)
    kind = rng.uniform()
    if kind < 0.2:
        w_h = w_l  # exactly equal speeds: uniform sliding
    elif kind < 0.6:
        w_h = w_l + rng.choice([-1.0, 1.0]) * 10 ** rng.uniform(-3, 1)
    else:
        w_h = w_l * rng.uniform(0.5, 2.0)
    scale = np.repeat(10 ** rng.uniform(-7, -3.5, 2), 2)  # per rotor: m, then rad
    q = rng.normal(size=8) * np.tile(np.concatenate([scale[:2], 3 * scale[2:]]), 2)
    qd = q * rng.uniform(-2000.0, 2000.0)
    ex, ey = q[0] - q[4], q[1] - q[5]
    spin = abs(w_l - w_h) * p.r_s
    if rng.uniform() < 0.5:  # lateral sliding u aimed at the spin sliding (or random if 0)
        mag = spin * (1 + rng.choice([-1.0, 1.0]) * 10 ** rng.uniform(-9, 0)) if spin > 0 \
            else 10 ** rng.uniform(-6, 0)
        ang = rng.uniform(0, 2 * np.pi)
        qd[0] = qd[4] + mag * np.cos(ang) - w_l * ey
        qd[1] = qd[5] + mag * np.sin(ang) + w_l * ex
    return q, qd, w_l, w_h, p


def block_errors(f: np.ndarray, f_ref: np.ndarray) -> list[float]:
    """Relative error of each load block with a non-zero reference."""
    out = []
    for i, j in BLOCKS:
        n_ref = np.hypot(f_ref[i], f_ref[j])
        if n_ref > 0.0:
            out.append(float(np.hypot(f[i] - f_ref[i], f[j] - f_ref[j]) / n_ref))
    return out


def test_gauss_kronrod_constants():
    x, w = gauss_kronrod_rule(1e-12)
    # K15 is exact to degree 22, G7 (its odd-indexed nodes) to 13; both to round-off
    # (a few 1e-16 on sums of 15 terms of size <= 1)
    for k in range(23):
        exact = 2.0 / (k + 1) if k % 2 == 0 else 0.0
        assert abs(w[:15] @ x**k - exact) < 1e-15
        if k < 14:
            assert abs(w[15:30] @ x**k - exact) < 1e-15
    gx, gw = np.polynomial.legendre.leggauss(7)
    np.testing.assert_allclose(x[w[15:30] > 0], gx, rtol=0, atol=1e-15)
    np.testing.assert_allclose(w[15:30][w[15:30] > 0], gw, rtol=0, atol=1e-15)
    assert w[30] == 1e-12


@pytest.mark.parametrize(("tilt", "lp_tilt"), [(0.0, 0.0), (5e-5, 0.0), (1e-4, 0.0),
                                             (1e-3, 0.0), (1e-4, -0.02)])
def test_adaptive_rule_covers_the_contact_arc(tilt: float, lp_tilt: float):
    """The rule's weights add up to the contact set's length and integrate the compression
    (a constant plus one sinusoid) to its closed form: the contact set is found and covered
    once. Compression from the reference (:func:`seal_reference.compression`); contact set
    ``m + R cos(a - phi) >= 0`` with ``R = r_s*|dth|``, ``m = z0 + c0``, half-width
    ``acos(-m/R)``. Cases: full contact (R <= z0), partial arcs longer than half the circle
    (c0 = 0) and, with an LP tilt making c0 < -z0, shorter than half."""
    x, w = gauss_kronrod_rule(1e-12)
    p = SealParams(2e7, 50.0, 0.3, 0.04)
    th_l = lp_tilt  # rad: c0 = -thxL*ey = -4e-6 m < -z0 for -0.02 (dth does not change)
    q = np.array([1e-4, -2e-4, th_l, 0.0, 0.0, 0.0, th_l + 0.6 * tilt, -0.8 * tilt])
    qd = np.array([0.1, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    nodes = np.empty(15 * MAX_INTERVALS)
    weights = np.empty(15 * MAX_INTERVALS)
    n = adaptive_rule(q, qd, 1000.0, 1002.0, p.z0, p.r_s, p.eps_v, 1.0, x, w, 1e-12, nodes,
                      weights)
    m = p.z0 + ref.compression(0.5 * np.pi, q, p.r_s) / 2 + ref.compression(
        1.5 * np.pi, q, p.r_s) / 2  # the constant part: mean over opposite angles
    R = p.r_s * tilt
    half = np.pi if R <= m else np.arccos(-m / R)
    if lp_tilt:
        assert half < 0.5 * np.pi  # the case it is meant to be
    pz = p.z0 + ref.compression(nodes[:n], q, p.r_s)
    # sums of <= 6000 positive terms of one sign: round-off well below 1e-12 relative
    assert abs(weights[:n].sum() - 2 * half) <= 1e-12 * 2 * half
    exact = 2 * (m * half + R * np.sin(half)) if half < np.pi else 2 * np.pi * m
    assert abs(weights[:n] @ pz - exact) <= 1e-12 * exact
    assert pz.min() >= -1e-12 * p.z0  # every node inside the contact set


def _quad_friction(q, qd, w_l, w_h, p) -> np.ndarray:
    """(FxL, FyL) by scipy's QUADPACK on each contact piece (epsrel 1e-14; epsabs 1e-15 N is
    far below the friction forces here, ~0.1-1 N)."""
    out = np.zeros(2)
    for lo, hi in ref.contact_pieces(q, qd, w_l, w_h, p, 1):
        for i in range(2):
            out[i] += quad(lambda a, i=i: ref.face_integrand(a, q, qd, w_l, w_h, p, 1)[i],
                           lo, hi, epsabs=1e-15, epsrel=1e-14, limit=5000)[0]
    return out


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
def test_graded_reference_matches_quadpack_near_stick_slip():
    rng = np.random.default_rng(11)
    p = SealParams(2e7, 50.0, 0.3, 0.04)
    for rho in (1.0, 1 + 1e-9, 1 - 1e-6, 1 + 1e-3, 0.7, 1.5):
        q = rng.normal(size=8) * 1e-5
        w_l, w_h = 1000.0, 1002.0
        ex, ey = q[0] - q[4], q[1] - q[5]
        ang = rng.uniform(0, 2 * np.pi)
        qd = np.zeros(8)
        qd[0] = rho * 2.0 * p.r_s * np.cos(ang) - w_l * ey
        qd[1] = rho * 2.0 * p.r_s * np.sin(ang) + w_l * ex
        g = ref.seal_load_graded(q, qd, w_l, w_h, p)
        qp = _quad_friction(q, qd, w_l, w_h, p)
        # QUADPACK at epsrel 1e-14 reaches ~1e-14 (it warns of round-off at the sharp turn);
        # 1e-12 leaves two orders for that, four below the target the reference must resolve
        assert np.hypot(*(g[:2] - qp)) <= 1e-12 * np.hypot(*qp)


def test_adaptive_within_1e8_over_2000_reachable_states():
    rng = np.random.default_rng(2026)
    worst, worst_fixed, n_equal, n_blocks = 0.0, 0.0, 0, 0
    for _ in range(2000):
        q, qd, w_l, w_h, p = random_state(rng)
        f_ref = ref.seal_load_graded(q, qd, w_l, w_h, p, levels=32)
        errs = block_errors(seal_load(q, qd, w_l, w_h, p), f_ref)
        fixed = SealParams(p.k_s, p.N0, p.mu, p.r_s)
        worst_fixed = max([worst_fixed, *block_errors(seal_load(q, qd, w_l, w_h, fixed), f_ref)])
        worst = max([worst, *errs])
        n_blocks += len(errs)
        n_equal += w_l == w_h
    assert n_equal >= 300 and n_blocks >= 3000  # the sweep covers what it claims
    # TARGET is the requirement. Measured worst: 4.9e-9, at wL == wH with a lateral
    # sliding of ~1e-6 m/s; there the reference forms the LP and HP material velocities
    # separately (each ~|w|*r_s = 60 m/s) and their difference carries ~60*1e-16/1e-6 =
    # 6e-9 relative rounding (QUADPACK on the same integrand differs from both by as much):
    # the reference's conditioning, not the quadrature (elsewhere the worst is ~1e-10)
    assert worst <= TARGET, worst
    assert worst_fixed > 100 * TARGET  # the fixed rule does not: the sweep is not too easy


def test_cached_node_trig_equals_recomputed_bit_for_bit():
    """The adaptive rule hands its error samples' sines and cosines to the face loop
    (``kernels.seal._face``), which would otherwise form ``sin(0.0 + x)``, ``cos(0.0 + x)``
    of the same nodes: the load and both Jacobians are the same bits either way, over
    reachable states (equal speeds, stick-slip, partial contact), once with a node of
    exactly ``-0.0`` (its cached sine ``-0.0``, which the face loop turns into the ``+0.0``
    it would form itself; no output shows the sign of that zero, every sum starting at
    ``+0.0``, so this case checks only that the outputs agree)."""
    rng = np.random.default_rng(7)
    x, w = gauss_kronrod_rule(1e-10)
    m = 15 * MAX_INTERVALS
    nodes, weights, sn, cs = (np.empty(m) for _ in range(4))
    n_checked = 0
    for _ in range(300):
        q, qd, w_l, w_h, p = random_state(rng)
        n = adaptive_rule_into(q, qd, w_l, w_h, p.z0, p.r_s, p.eps_v, 1.0, x, w, w[30], nodes,
                               weights, sn, cs, np.empty(WORK_SIZE))
        if n == 0:
            continue
        n_checked += 1
        if n_checked == 1:  # a node of -0.0: its cached sine is -0.0, the face's +0.0
            nodes[0], sn[0], cs[0] = -0.0, -0.0, 1.0
        outs = []
        for sv, cv in ((sn[:n], cs[:n]), (sn[:0], cs[:0])):  # cached, then recomputed
            f, fq, fqd = np.zeros(8), np.zeros((8, 8)), np.zeros((8, 8))
            _face(q, qd, w_l, w_h, p.k_s, p.z0, p.mu, p.r_s, p.eps_v, 1.0, False,
                  nodes[:n], weights[:n], -1, f, fq, fqd, True, sv, cv)
            outs.append(np.concatenate([f, fq.ravel(), fqd.ravel()]))
        assert outs[0].tobytes() == outs[1].tobytes()
    assert n_checked >= 200  # most states are in contact


def test_adaptive_offset_faces_and_jacobian():
    rng = np.random.default_rng(5)
    p = SealParams(2e6, 200.0, 0.2, 0.05, faces=(SealFace(1, 0.01), SealFace(-1, -0.012)),
                   lateral_normal_load=True, quadrature="adaptive")
    pf = SealParams(2e6, 200.0, 0.2, 0.05, faces=p.faces, lateral_normal_load=True,
                    n_gauss=64, n_uniform=256)
    for _ in range(20):
        q = rng.normal(size=8) * 1e-5
        qd = rng.normal(size=8) * 1e-3
        f_ref = ref.seal_load_graded(q, qd, 900.0, 1200.0, p, levels=32)
        assert max(block_errors(seal_load(q, qd, 900.0, 1200.0, p), f_ref)) <= TARGET
        # far from stick-slip (|u| << |W| r_s) a fine fixed rule is accurate to ~1e-13; the
        # Jacobians are the derivative of the exact load to quadrature accuracy, so they agree
        # to well within 1e-9 of their scale
        for a, b in zip(seal_jacobian(q, qd, 900.0, 1200.0, p),
                        seal_jacobian(q, qd, 900.0, 1200.0, pf), strict=True):
            assert np.abs(a - b).max() <= 1e-9 * np.abs(b).max()


@pytest.mark.parametrize(("kw", "match"), [
    ({"quadrature": "gauss"}, r"quadrature must be one of 'fixed', 'adaptive'"),
    ({"quad_rtol": 0.0}, r"quad_rtol"),
    ({"quad_rtol": 0.1}, r"quad_rtol must be in \[1e-15, 1e-3\]"),
])
def test_adaptive_options_validated(kw, match):
    with pytest.raises(ParameterError, match=match):
        SealParams(2e6, 200.0, 0.2, 0.05, **kw)
