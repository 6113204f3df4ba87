"""Beam finite-element model against closed-form beam and rotor solutions.

Every tolerance is derived in a comment next to it. Notation: E Young's modulus, G shear
modulus, nu Poisson's ratio, rho density, A area, I diametral second moment of area,
kappa Cowper's shear coefficient, L span, h = L/N element length, beta_n the n-th
wavenumber, alpha_n = n pi / L for a pinned-pinned span.

"Pinned" supports are bearing springs on x, y only (rotations free) of stiffness
k = K_FAC * EI / L^3. Their flexibility lowers the n-th pinned-pinned frequency by

    d(omega)/omega = -2 (n pi)^2 EI / (k L^3) = -2 (n pi)^2 / K_FAC          (penalty)

(each end shear V = EI alpha^3 lets the end yield V/k, which releases V^2/(2k) of the
mode's strain energy U = EI alpha^4 L / 4; two ends: d(omega^2)/omega^2 = -(V^2/k)/U).
With K_FAC = 1e10 that is 2e-9 n^2; it is added to the predictions below.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from dualrotor_gym.analysis.campbell import campbell
from dualrotor_gym.analysis.modal import modal_analysis
from dualrotor_gym.fe.elements import cowper_shear_coefficient

E_STEEL, NU, RHO = 2.1e11, 0.3, 7800.0
G_STEEL = E_STEEL / (2.0 * (1.0 + NU))
K_FAC = 1e10  # pinned support stiffness / (EI/L^3); 1e11 starts to show round-off (~1e-8)


def section(od: float, id_: float = 0.0) -> tuple[float, float]:
    """Area and diametral second moment of area of a hollow circle."""
    return math.pi / 4 * (od**2 - id_**2), math.pi / 64 * (od**4 - id_**4)


def pinned_pinned(rotor_system, uniform_rotor, bearing, build, *, n_el, length, od,
                  shear, rotary_inertia):
    _, inertia = section(od)
    k = K_FAC * E_STEEL * inertia / length**3
    d = rotor_system([uniform_rotor(length=length, od=od, n_el=n_el)],
                     [bearing("left", "LP", 0, k), bearing("right", "LP", n_el, k)])
    return build(d, shear=shear, rotary_inertia=rotary_inertia)


def paired(f: np.ndarray, n_pairs: int) -> np.ndarray:
    """The first ``n_pairs`` x/y-degenerate frequency pairs, checked equal; one per pair."""
    a, b = f[0:2 * n_pairs:2], f[1:2 * n_pairs:2]
    # the x-z and y-z planes of an isotropic beam are identical matrices: the two members of
    # a pair differ only by the eigensolver's round-off (observed <= 1e-10 relative)
    np.testing.assert_allclose(a, b, rtol=1e-8)
    return a


# ----------------------------------------------------------------------------- Euler-Bernoulli
PP_L, PP_OD = 1.0, 0.05  # slender: L/d = 20


def eb_pinned_hz(n: int, length: float, od: float) -> float:
    """f_n = (n pi / L)^2 sqrt(EI / (rho A)) / (2 pi)."""
    area, inertia = section(od)
    return (n * math.pi / length) ** 2 * math.sqrt(E_STEEL * inertia / (RHO * area)) / (2 * math.pi)


def hermite_error(beta_h: np.ndarray) -> np.ndarray:
    """Leading relative frequency error of the cubic Hermite (consistent mass) EB element.

    omega_h^2 / omega^2 = 1 + (beta h)^4 / 720 + O((beta h)^6), so
    omega_h / omega - 1 = (beta h)^4 / 1440 (Rayleigh-Ritz: always from above).
    """
    return beta_h**4 / 1440.0


def test_pinned_pinned_euler_bernoulli_20_elements(rotor_system, uniform_rotor, bearing, build):
    n_el = 20
    sysm = pinned_pinned(rotor_system, uniform_rotor, bearing, build, n_el=n_el, length=PP_L,
                         od=PP_OD, shear=False, rotary_inertia=False)
    f = paired(modal_analysis(sysm, 0.0).frequency_hz, 3)
    n = np.arange(1, 4)
    exact = np.array([eb_pinned_hz(i, PP_L, PP_OD) for i in n])
    err = f / exact - 1.0
    lead = hermite_error(n * math.pi / n_el)  # beta_n h = n pi / N: 4.2e-7 .. 3.4e-5
    predicted = lead - 2 * (n * math.pi) ** 2 / K_FAC
    # the next term of the error expansion is O((beta h)^6): (beta h)^2 <= 0.23 times the
    # leading one times an O(0.1) constant (observed 0.1% .. 0.6% of it), so 5% of the
    # leading term bounds it; the error must also be positive (Rayleigh-Ritz upper bound)
    assert np.all(np.abs(err - predicted) <= 0.05 * lead), (err - predicted) / lead
    assert np.all(err > 0)
    # the brief's 20-element bound: every one of the first three modes within 5e-5
    assert np.max(np.abs(err)) < 5e-5


def test_pinned_pinned_euler_bernoulli_convergence_rate(rotor_system, uniform_rotor, bearing,
                                                        build):
    n = np.arange(1, 4)
    exact = np.array([eb_pinned_hz(i, PP_L, PP_OD) for i in n])
    penalty = -2 * (n * math.pi) ** 2 / K_FAC
    errs = {}
    for n_el in (8, 16, 32):
        sysm = pinned_pinned(rotor_system, uniform_rotor, bearing, build, n_el=n_el,
                             length=PP_L, od=PP_OD, shear=False, rotary_inertia=False)
        f = paired(modal_analysis(sysm, 0.0).frequency_hz, 3)
        errs[n_el] = f / exact - 1.0 - penalty  # the FE discretisation error alone
    for coarse, fine in ((8, 16), (16, 32)):
        rate = np.log2(errs[coarse] / errs[fine])
        # O(h^4): rate 4; the O(h^6) term moves it by ~ (beta h)^2 / 10 <= 0.14 at N = 8,
        # mode 3 (observed 3.96 .. 4.02); 3.8 .. 4.2 rejects O(h^2) (2) and O(h^6) (6)
        np.testing.assert_allclose(rate, 4.0, atol=0.2)


# ----------------------------------------------------------------------------- free-free
FREE_BETA_L = np.array([4.730040745, 7.853204624, 10.99560784])


def free_free(rotor_system, uniform_rotor, build, n_el):
    return build(rotor_system([uniform_rotor(length=PP_L, od=PP_OD, n_el=n_el)]),
                 shear=False, rotary_inertia=False)


def free_free_exact_hz() -> np.ndarray:
    """f_n = (beta_n L)^2 / L^2 sqrt(EI / (rho A)) / (2 pi)."""
    area, inertia = section(PP_OD)
    return FREE_BETA_L**2 / PP_L**2 * math.sqrt(E_STEEL * inertia / (RHO * area)) / (2 * math.pi)


def test_free_free_euler_bernoulli(rotor_system, uniform_rotor, build):
    n_el = 20
    res = modal_analysis(free_free(rotor_system, uniform_rotor, build, n_el), 0.0)
    exact = free_free_exact_hz()  # 231.0, 636.6, 1248.0 Hz
    # elastic modes only (the rigid-body ones: next test): anything below 1% of the first
    # elastic frequency cannot be a bending mode of this beam
    f = paired(res.frequency_hz[res.frequency_hz > 0.01 * exact[0]], 3)
    err = f / exact - 1.0
    # the Hermite error (beta h)^4 / 1440, beta h = beta_n L / N (2.2e-6 .. 6.3e-5): its
    # constant does not depend on the shape, as every mode has u'''' = beta^4 u and (free
    # ends, u'' = u''' = 0) int u''^2 = beta^4 int u^2, as a sine does. Observed 0.976 ..
    # 0.992 of it; the O((beta h)^6) remainder is bounded by 5% as in the pinned case
    lead = hermite_error(FREE_BETA_L / n_el)
    assert np.all(np.abs(err / lead - 1.0) < 0.05), err / lead


def test_free_free_rigid_body_modes_dropped(rotor_system, uniform_rotor, build):
    # 4 DOF per node, 4 (N+1) DOF, 4 rigid-body DOF (x, y translation and tilt): 4N
    # oscillatory lateral modes must remain, the lowest the first elastic pair. Three meshes,
    # as the size of the round-off perturbation varies with the arithmetic.
    leaks = []
    for n_el in (20, 30, 40):
        res = modal_analysis(free_free(rotor_system, uniform_rotor, build, n_el), 0.0)
        if res.n_modes != 4 * n_el or not np.isclose(res.frequency_hz[0],
                                                     free_free_exact_hz()[0], rtol=1e-4):
            leaks.append((n_el, res.n_modes - 4 * n_el, res.frequency_hz[0]))
    assert not leaks, leaks


# ----------------------------------------------------------------------------- Timoshenko
TH_L, TH_OD = 0.5, 0.1  # thick: L/d = 5


def timoshenko_pinned_hz(n: int, *, shear: bool, rotary_inertia: bool) -> float:
    """Exact n-th pinned-pinned frequency of a uniform Timoshenko beam.

    Timoshenko equations (w deflection, psi section rotation):
        kappa G A (w'' - psi') = rho A w_tt
        E I psi'' + kappa G A (w' - psi) = rho I psi_tt
    Pinned ends (w = 0, E I psi' = 0) are met exactly by w = W sin(a z), psi = P cos(a z),
    a = n pi / L, time factor exp(i omega t):
        (kappa G A a^2 - rho A omega^2) W - kappa G A a P = 0
        -kappa G A a W + (E I a^2 + kappa G A - rho I omega^2) P = 0
    A nonzero (W, P) needs the determinant to vanish; dividing by kappa G A and writing
    s = 1 / (kappa G A):
        s rho A rho I omega^4 - (rho I a^2 + s rho A E I a^2 + rho A) omega^2 + E I a^4 = 0
    The lower root is the bending frequency (the upper one the shear branch). s = 0 (no
    shear) gives Rayleigh's beam omega^2 = EI a^4 / (rho A + rho I a^2); dropping rho I too,
    Euler-Bernoulli. The root is taken as 2 c0 / (-c1 + sqrt(c1^2 - 4 c2 c0)) (stable for
    c2 -> 0).
    """
    area, inertia = section(TH_OD)
    kappa = 6 * (1 + NU) / (7 + 6 * NU)  # Cowper, solid circle
    a = n * math.pi / TH_L
    s = 1.0 / (kappa * G_STEEL * area) if shear else 0.0
    r_i = RHO * inertia if rotary_inertia else 0.0
    c2 = s * RHO * area * r_i
    c1 = -(r_i * a**2 + s * RHO * area * E_STEEL * inertia * a**2 + RHO * area)
    c0 = E_STEEL * inertia * a**4
    w2 = 2 * c0 / (-c1 + math.sqrt(c1**2 - 4 * c2 * c0))
    return math.sqrt(w2) / (2 * math.pi)


@pytest.mark.parametrize(("shear", "rotary_inertia"), [(True, True), (True, False),
                                                       (False, True)])
def test_thick_pinned_pinned_timoshenko(rotor_system, uniform_rotor, bearing, build, shear,
                                        rotary_inertia):
    n = np.arange(1, 4)
    exact = np.array([timoshenko_pinned_hz(i, shear=shear, rotary_inertia=rotary_inertia)
                      for i in n])
    errs = {}
    for n_el in (20, 40):
        sysm = pinned_pinned(rotor_system, uniform_rotor, bearing, build, n_el=n_el,
                             length=TH_L, od=TH_OD, shear=shear, rotary_inertia=rotary_inertia)
        f = paired(modal_analysis(sysm, 0.0).frequency_hz, 3)
        errs[n_el] = f / exact - 1.0 + 2 * (n * math.pi) ** 2 / K_FAC  # minus the penalty
    # Convergence order p: 4 without shear (Hermite cubic); 2 with shear, because the
    # element's phi = 12 EI / (kappa G A h^2) grows as 1/h^2 and the interdependent shape
    # functions tend to linear ones on a fine mesh of a thick beam (the element matrices
    # themselves equal the textbook ones, see test_fe_properties).
    p = 2 if shear else 4
    rate = np.log2(errs[20] / errs[40])
    # higher-order terms shift the observed rate by O(h^2) (observed 2.002 .. 2.006 with
    # shear, 3.988 .. 3.994 without): +/- 0.15 separates the orders
    np.testing.assert_allclose(rate, p, atol=0.15)
    # Richardson extrapolation removes the h^p term; the remainder is one order higher,
    # i.e. (h/L)^2-ish smaller: observed <= 1.3e-3 (shear) / 5.4e-4 (no shear) of the
    # 20-element error; allow 1% of it plus 1e-8 of round-off
    extrapolated = (2**p * errs[40] - errs[20]) / (2**p - 1)
    assert np.all(np.abs(extrapolated) <= 0.01 * np.abs(errs[20]) + 1e-8), extrapolated
    # The test discriminates: Euler-Bernoulli differs from the exact answer by far more than
    # the 40-element FE error (1.2% .. 34% against <= 9e-4).
    eb = np.array([eb_pinned_hz(i, TH_L, TH_OD) for i in n])
    assert np.all(np.abs(eb / exact - 1.0) > 10 * np.abs(errs[40]))


def test_thick_beam_euler_bernoulli_flags(rotor_system, uniform_rotor, bearing, build):
    # shear=False, rotary_inertia=False must give Euler-Bernoulli even on a thick beam
    # (at h = L/40, beta_3 h = 0.24: Hermite error <= 2.1e-6, see hermite_error)
    sysm = pinned_pinned(rotor_system, uniform_rotor, bearing, build, n_el=40, length=TH_L,
                         od=TH_OD, shear=False, rotary_inertia=False)
    f = paired(modal_analysis(sysm, 0.0).frequency_hz, 3)
    eb = np.array([eb_pinned_hz(i, TH_L, TH_OD) for i in (1, 2, 3)])
    np.testing.assert_allclose(f, eb, rtol=3e-6)


# ----------------------------------------------------------------------------- rigid disk
# A rigid disk centred between two bearings on a short, stiff, light shaft. The shaft has
# E = 1e4 x steel and rho = 1 kg/m^3 (its mass, 4e-4 kg, is 4e-5 of the disk's); its
# rigid-body inertia is added to the disk's below (exact for a rigid shaft). Far lighter
# shafts make M ill-conditioned (rho = 1e-3 splits degenerate pairs by 1e-4).
JC = {"a": 0.1, "od": 0.05, "E": 2.1e15, "rho": 1.0, "m": 10.0, "Id": 0.05, "Ip": 0.1,
      "kb": 1e6}


def jeffcott_system(rotor_system, uniform_rotor, bearing, build):
    a, kb = JC["a"], JC["kb"]
    d = rotor_system(
        [uniform_rotor(length=2 * a, od=JC["od"], n_el=2,
                       disks=[{"node": 1, "m": JC["m"], "Id": JC["Id"], "Ip": JC["Ip"]}])],
        [bearing("left", "LP", 0, kb), bearing("right", "LP", 2, kb)],
        materials={"steel": {"E": JC["E"], "poisson": NU, "rho": JC["rho"]}})
    return build(d)


def jeffcott_closed_form(spin: float) -> tuple[float, float, float]:
    """(translation, BW tilt, FW tilt) natural frequencies, Hz.

    Translation: the two bearings in parallel, f = sqrt(2 kb / m) / (2 pi).
    Tilt about the centre: the bearings, a apart from the disk, give k_t = 2 kb a^2; with
    G[thx, thy] = +Ip W the disk obeys Id thx'' + Ip W thy' + k_t thx = 0,
    Id thy'' - Ip W thx' + k_t thy = 0. A forward orbit (x + i y = r exp(i w t), w > 0,
    spin about +z) has thy = x/z, thx = -y/z and gives Id w^2 - Ip W w - k_t = 0; the
    backward one Id w^2 + Ip W w - k_t = 0:
        w_FW,BW = (+/- Ip W + sqrt((Ip W)^2 + 4 Id k_t)) / (2 Id).
    """
    area, inertia = section(JC["od"])
    length = 2 * JC["a"]
    m = JC["m"] + JC["rho"] * area * length
    i_d = JC["Id"] + JC["rho"] * (area * length**3 / 12 + inertia * length)
    i_p = JC["Ip"] + JC["rho"] * 2 * inertia * length
    k_t = 2 * JC["kb"] * JC["a"] ** 2
    root = math.sqrt((i_p * spin) ** 2 + 4 * i_d * k_t)
    to_hz = 1 / (2 * math.pi)
    return (math.sqrt(2 * JC["kb"] / m) * to_hz, (root - i_p * spin) / (2 * i_d) * to_hz,
            (root + i_p * spin) / (2 * i_d) * to_hz)


# The shaft is not rigid: its bending+shear flexibility in series with the bearings shifts
# the frequencies by about -(1/2) (1 + phi) k_bearings / k_shaft, with k_shaft = 48 EI / L^3
# (translation) or 12 EI / L (tilt), phi = 12 EI/(kappa G A a^2) = 0.55: -4e-7 for both
# (observed -1.1e-7 .. -5.4e-7). 2e-6 is ~4x the worst.
JEFFCOTT_RTOL = 2e-6


@pytest.mark.parametrize("spin", [0.0, 200.0, 500.0])
def test_jeffcott_rigid_disk(rotor_system, uniform_rotor, bearing, build, spin):
    res = modal_analysis(jeffcott_system(rotor_system, uniform_rotor, bearing, build), spin,
                         n_modes=4)
    f_tr, f_bw, f_fw = jeffcott_closed_form(spin)
    # the disk node (local node 1) translates in the translation modes (shape normalised to
    # a largest translation of 1) and stays put in the tilt modes, by symmetry
    centre = np.abs(res.shapes[4]) + np.abs(res.shapes[5])
    trans = centre > 0.5
    assert trans.sum() == 2
    np.testing.assert_allclose(res.frequency_hz[trans], f_tr, rtol=JEFFCOTT_RTOL)
    tilt = np.flatnonzero(~trans)
    np.testing.assert_allclose(res.frequency_hz[tilt], [f_bw, f_fw], rtol=JEFFCOTT_RTOL)
    if spin > 0:
        # gyroscopic split: the forward tilt whirl is above the backward one, and our whirl
        # classification labels them so
        assert [res.whirl[j] for j in tilt] == ["BW", "FW"]


def test_jeffcott_gyroscopic_split_direction(rotor_system, uniform_rotor, bearing, build):
    sysm = jeffcott_system(rotor_system, uniform_rotor, bearing, build)
    fw, bw = [], []
    for spin in (0.0, 100.0, 200.0, 300.0, 400.0):
        res = modal_analysis(sysm, spin, n_modes=4)
        tilt = [j for j in range(4) if abs(res.shapes[4, j]) + abs(res.shapes[5, j]) < 0.5]
        bw.append(res.frequency_hz[tilt[0]])
        fw.append(res.frequency_hz[tilt[1]])
    # FW stiffens with speed, BW softens (both strictly: d w / d W = +/- Ip w / (2 Id w -/+
    # Ip W) != 0), and the product w_FW w_BW = k_t / Id is speed independent
    assert np.all(np.diff(fw) > 0)
    assert np.all(np.diff(bw) < 0)
    prod = np.array(fw) * np.array(bw)
    np.testing.assert_allclose(prod, prod[0], rtol=2 * JEFFCOTT_RTOL)


def test_overhung_disk_campbell_fw_rises(rotor_system, uniform_rotor, bearing, build):
    # Overhung disk (flexible steel shaft, disk at the free end): translation and tilt
    # couple, the first pair splits by the disk's gyroscopic moment.
    d = rotor_system([uniform_rotor(length=0.6, od=0.04, n_el=6,
                                    disks=[{"node": 6, "m": 5.0, "Id": 0.03, "Ip": 0.06}])],
                     [bearing("1", "LP", 0, 1e8), bearing("2", "LP", 4, 1e8)])
    sysm = build(d)
    speeds = np.linspace(0.0, 1500.0, 16)
    cr = campbell(sysm, speeds, n_modes=2)
    top = cr.whirl[-1]
    assert sorted(top) == ["BW", "FW"]
    fw = cr.frequency_hz[:, list(top).index("FW")]
    bw = cr.frequency_hz[:, list(top).index("BW")]
    # a branch keeps its whirl along the sweep (tracked by shape) ...
    assert np.all(cr.whirl[1:, list(top).index("FW")] == "FW")
    assert np.all(cr.whirl[1:, list(top).index("BW")] == "BW")
    # ... the FW branch rises and the BW branch falls monotonically
    assert np.all(np.diff(fw) > 0)
    assert np.all(np.diff(bw) < 0)
    # a critical speed lies on its rotor's 1x line: f = rpm / 60 (to CRITICAL_RTOL = 1e-7
    # of the refinement, 1e-6 leaves room for the rpm conversion)
    assert cr.critical_speeds
    for c in cr.critical_speeds:
        np.testing.assert_allclose(c.frequency_hz, c.lp_rpm / 60.0, rtol=1e-6)


# ----------------------------------------------------------------------------- Cowper
@pytest.mark.parametrize("nu", [0.0, 0.25, 0.3, 0.5])
def test_cowper_limits(nu):
    # solid circle (m = id/od = 0): kappa = 6 (1 + nu) / (7 + 6 nu); exact arithmetic,
    # rounding only (1e-15)
    np.testing.assert_allclose(cowper_shear_coefficient(0.1, 0.0, nu),
                               6 * (1 + nu) / (7 + 6 * nu), rtol=1e-14)
    # thin tube (m -> 1): kappa -> 2 (1 + nu) / (4 + 3 nu); at m = 1 exactly, and at
    # m = 1 - 1e-9 where the limit is approached linearly in (1 - m) (|d kappa / dm| < 1),
    # so within 1e-8
    thin = 2 * (1 + nu) / (4 + 3 * nu)
    np.testing.assert_allclose(cowper_shear_coefficient(0.1, 0.1, nu), thin, rtol=1e-14)
    np.testing.assert_allclose(cowper_shear_coefficient(0.1, 0.1 * (1 - 1e-9), nu), thin,
                               rtol=1e-8)
    # and it decreases monotonically from the solid to the thin-walled value
    ms = np.linspace(0.0, 1.0, 11)
    kap = np.array([cowper_shear_coefficient(1.0, m, nu) for m in ms])
    assert np.all(np.diff(kap) < 0)
