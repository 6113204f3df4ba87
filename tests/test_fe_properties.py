"""Structural properties of the assembled FE rotor model, on random geometries (hypothesis).

Tolerances are relative to the largest entry (matrices) or to |lambda| (eigenvalues) and
are justified where they are used. The random rotors have 2..5 elements of 0.03..0.3 m,
outer diameters 0.02..0.2 m, bores up to 0.8 od, half of them conical, 0..2 disks, and
materials E = 70..300 GPa, nu = 0.2..0.45, rho = 2500..9000 kg/m^3.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from numpy.polynomial import Polynomial

from dualrotor_gym.analysis.modal import modal_analysis
from dualrotor_gym.fe.elements import (
    XZ_PLANE,
    YZ_PLANE,
    beam_matrices,
    cowper_shear_coefficient,
)
from dualrotor_gym.fe.spec import BeamSpec, Material, spec_from_dict

# few examples: each one assembles and eigen-solves small models (<= 100 states)
FEW = settings(max_examples=12, deadline=None, derandomize=True,
               suppress_health_check=[HealthCheck.too_slow])
# round-off of sums of O(10) element contributions of similar size: a few eps (2.2e-16)
ROUND = 1e-13
EPS = float(np.finfo(float).eps)


# ----------------------------------------------------------------------------- strategies
def pos(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def materials(draw):
    return {"m": {"E": draw(pos(7e10, 3e11)), "poisson": draw(pos(0.2, 0.45)),
                  "rho": draw(pos(2500.0, 9000.0))}}


@st.composite
def rotors(draw, name: str = "LP", z0: float = 0.0, min_el: int = 2, max_el: int = 5):
    n = draw(st.integers(min_el, max_el))
    elements = []
    for _ in range(n):
        od = draw(pos(0.02, 0.2))
        e = {"L": draw(pos(0.03, 0.3)), "od": od, "id": od * draw(pos(0.0, 0.8)),
             "material": "m"}
        if draw(st.booleans()):
            od_r = od * draw(pos(0.6, 1.4))
            e.update(od_right=od_r, id_right=od_r * draw(pos(0.0, 0.8)))
        elements.append(e)
    disks = [{"node": draw(st.integers(0, n)), "m": draw(pos(0.5, 50.0)),
              "Id": draw(pos(1e-3, 1.0)), "Ip": draw(pos(1e-3, 2.0))}
             for _ in range(draw(st.integers(0, 2)))]
    return {"name": name, "z0": z0, "elements": elements, "disks": disks}


@st.composite
def supports(draw, rotor: dict, prefix: str, damped: bool = True, cross: bool = False):
    """Two isotropic (or, with ``cross``, symmetric cross-coupled) bearings at distinct
    nodes of ``rotor``."""
    n_nodes = len(rotor["elements"]) + 1
    nodes = draw(st.lists(st.integers(0, n_nodes - 1), min_size=2, max_size=2, unique=True))
    out = []
    for i, node in enumerate(nodes):
        k = draw(pos(1e5, 1e9))
        c = draw(pos(0.0, 1e4)) if damped else 0.0
        b = {"name": f"{prefix}{i}", "rotor": rotor["name"], "node": node, "kxx": k, "kyy": k,
             "cxx": c, "cyy": c}
        if cross:
            kc, cc = draw(pos(-0.3 * k, 0.3 * k)), draw(pos(-0.3 * c, 0.3 * c + 1e-12))
            b.update(kxx=k * draw(pos(0.5, 2.0)), kxy=kc, kyx=kc, cxy=cc, cyx=cc)
        out.append(b)
    return out


def model(rotor_list, bearings, mats, **damping):
    d = {"name": "random", "materials": mats, "rotors": rotor_list, "bearings": bearings}
    if damping:
        d["damping"] = damping
    return d


def state_eigenvalues(system, w_lp: float, w_hp: float = 0.0) -> np.ndarray:
    """All 2n eigenvalues of the first-order form, computed here independently of
    dualrotor_gym.analysis.modal (no block splitting, no filtering)."""
    n = system.n_dof
    minv = np.linalg.inv(system.M)
    a = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-minv @ system.K, -minv @ system.damping(w_lp, w_hp)]])
    return np.linalg.eigvals(a)


def eig_atol(system, lam) -> np.ndarray:
    """Absolute round-off bound (rad/s) on eigenvalues ``lam`` of the first-order form.

    First-order perturbation: |d lambda| <= kappa(lambda) eps ||A||, with ||A|| ~ omega_max^2
    (the M^-1 K block) and, for [[0, I], [-M^-1 K, ...]], kappa ~ 1 for the stiffest mode
    and the bound scaling as omega_max^2 / |lambda| for the others. Observed:
    |Re lambda| <= 5 eps omega_max^2 / |lambda| over ~700 random undamped rotors (worst: soft
    bearings under short heavy elements, omega_max / omega_min up to 1e5); 100 eps is the
    bound. For a well-scaled rotor (omega_max / |lambda| ~ 1e3) that is 2e-8 relative.
    Checks add 1e-9 |lambda| of relative slack.
    """
    w2max = sla.eigh(system.K, system.M, eigvals_only=True)[-1]
    return 100 * EPS * w2max / np.abs(lam)


def rigid_body_vectors(system, rotor: str = "LP") -> dict[str, np.ndarray]:
    """Rigid motions of one rotor: unit x, y translations and unit tilts thy (x = z theta),
    thx (y = -z theta, as thx = -dy/dz)."""
    out = {k: np.zeros(system.n_dof) for k in ("x", "y", "thx", "thy")}
    for node in system.nodes:
        if node.rotor != rotor:
            continue
        dx, dy, dtx, dty = (system.dof(rotor, node.local, s) for s in ("x", "y", "thx", "thy"))
        out["x"][dx] = 1.0
        out["y"][dy] = 1.0
        out["thy"][dx], out["thy"][dty] = node.z, 1.0
        out["thx"][dy], out["thx"][dtx] = -node.z, 1.0
    return out


def exact_inertia(rotor: dict, mats: dict) -> dict[str, float]:
    """Mass, first and second axial moments, diametral and polar inertia of a rotor from
    exact polynomial integrals of the conical sections (od, id linear in z)."""
    mat = mats["m"]
    z = rotor.get("z0", 0.0)
    out = {"m": 0.0, "mz": 0.0, "Itilt": 0.0, "Ip": 0.0}
    node_z = [z]
    for e in rotor["elements"]:
        length = e["L"]
        od = Polynomial([e["od"], (e.get("od_right", e["od"]) - e["od"]) / length])
        id_ = Polynomial([e["id"], (e.get("id_right", e["id"]) - e["id"]) / length])
        area = math.pi / 4 * (od**2 - id_**2)
        inertia = math.pi / 64 * (od**4 - id_**4)
        zz = Polynomial([z, 1.0])  # absolute z as a function of the local coordinate

        def integral(p, length=length):
            q = p.integ()
            return q(length) - q(0.0)

        rho = mat["rho"]
        out["m"] += rho * integral(area)
        out["mz"] += rho * integral(area * zz)
        out["Itilt"] += rho * integral(area * zz**2 + inertia)
        out["Ip"] += rho * integral(2 * inertia)
        z += length
        node_z.append(z)
    for d in rotor["disks"]:
        zd = node_z[d["node"]]
        out["m"] += d["m"]
        out["mz"] += d["m"] * zd
        out["Itilt"] += d["m"] * zd**2 + d["Id"]
        out["Ip"] += d["Ip"]
    return out


# ----------------------------------------------------------------------------- matrices
@FEW
@given(rotor=rotors(), mats=materials())
def test_free_rotor_matrices(build, rotor, mats):
    system = build(model([rotor], [], mats))
    m, k, g = system.M, system.K, system.G["LP"]
    # symmetric / skew-symmetric to round-off (ROUND x largest entry)
    np.testing.assert_allclose(m, m.T, rtol=0, atol=ROUND * np.abs(m).max())
    np.testing.assert_allclose(k, k.T, rtol=0, atol=ROUND * np.abs(k).max())
    np.testing.assert_allclose(g, -g.T, rtol=0, atol=ROUND * np.abs(g).max())
    sla.cholesky(m)  # M positive definite (raises LinAlgError otherwise)
    # K: exactly 4 zero modes. Generalised eigenvalues omega^2 of (K, M) relative to the
    # largest: rigid ones are round-off (observed <= 2e-16), elastic ones >= 1.5e-6 over
    # these geometries; 1e-10 splits them with 4 decades on each side
    w2 = sla.eigh(k, m, eigvals_only=True)
    w2 = w2 / w2.max()
    assert np.sum(np.abs(w2) < 1e-10) == 4
    assert np.all(w2 > -1e-10)  # positive semi-definite
    # ... and those 4 are the rigid motions: K r = 0 to round-off
    rig = rigid_body_vectors(system)
    for r in rig.values():
        scale = np.abs(k).max() * np.abs(r).max()
        np.testing.assert_allclose(k @ r, 0.0, atol=ROUND * scale)
    # rigid-body inertia: consistent mass matrices reproduce rigid motion exactly, so the
    # mass, first moment, tilt inertia about z = 0 and polar inertia equal the exact
    # integrals (relative round-off; 1e-12 for sums of ~10 terms with cancellation in z)
    ref = exact_inertia(rotor, mats)
    np.testing.assert_allclose(rig["x"] @ m @ rig["x"], ref["m"], rtol=1e-12)
    np.testing.assert_allclose(rig["y"] @ m @ rig["y"], ref["m"], rtol=1e-12)
    np.testing.assert_allclose(rig["x"] @ m @ rig["thy"], ref["mz"], rtol=1e-12,
                               atol=1e-12 * ref["m"] * max(n.z for n in system.nodes))
    np.testing.assert_allclose(rig["thy"] @ m @ rig["thy"], ref["Itilt"], rtol=1e-12)
    np.testing.assert_allclose(rig["thx"] @ m @ rig["thx"], ref["Itilt"], rtol=1e-12)
    # gyroscopic: G[thx, thy] = +Ip per unit speed for a rigid tilt
    np.testing.assert_allclose(rig["thx"] @ g @ rig["thy"], ref["Ip"], rtol=1e-12)


@FEW
@given(data=st.data(), mats=materials(), alpha=pos(0.0, 20.0), beta=pos(0.0, 1e-4))
def test_supported_rotor_matrices(build, data, mats, alpha, beta):
    rotor = data.draw(rotors())
    bearings = data.draw(supports(rotor, "b", cross=True))
    system = build(model([rotor], bearings, mats, alpha=alpha, beta=beta))
    k, c = system.K, system.C
    np.testing.assert_allclose(k, k.T, rtol=0, atol=ROUND * np.abs(k).max())
    # two bearings at distinct nodes restrain all four rigid motions: K positive definite
    # (Cholesky); the smallest omega^2 of (K, M) is >= 1e-10 of the largest here (soft
    # bearings under a heavy shaft), far above the round-off zeros (<= 2e-16, see above)
    sla.cholesky(k)
    w2 = sla.eigh(k, system.M, eigvals_only=True)
    assert w2.min() > 1e-13 * w2.max()
    # symmetric bearing damping (cxy = cyx) + Rayleigh: C symmetric ...
    np.testing.assert_allclose(c, c.T, rtol=0, atol=ROUND * np.abs(c).max())
    # ... and equal to alpha M + beta K + the bearing dampers (global scope)
    c_b = np.zeros_like(c)
    for b in bearings:
        i = [system.dof("LP", b["node"], "x"), system.dof("LP", b["node"], "y")]
        c_b[np.ix_(i, i)] += [[b["cxx"], b["cxy"]], [b["cyx"], b["cyy"]]]
    np.testing.assert_allclose(c, alpha * system.M + beta * k + c_b, rtol=0,
                               atol=ROUND * np.abs(c).max())


def test_shaft_damping_scope(build):
    # "shaft": alpha M + beta K of the shaft elements only (no disks, no bearing springs)
    rotor = {"name": "LP", "elements": [{"L": 0.2, "od": 0.06, "material": "m"}] * 4,
             "disks": [{"node": 2, "m": 10.0, "Id": 0.1, "Ip": 0.2}]}
    mats = {"m": {"E": 2e11, "poisson": 0.3, "rho": 7800.0}}
    bearings = [{"name": "a", "rotor": "LP", "node": 0, "kxx": 1e7, "kyy": 2e7, "cxx": 50.0,
                 "cyy": 60.0}, {"name": "b", "rotor": "LP", "node": 4, "kxx": 1e7,
                                "kyy": 1e7}]
    shaft = build(model([rotor], bearings, mats, alpha=3.0, beta=2e-5, scope="shaft"))
    bare = build(model([dict(rotor, disks=[])], [], mats))
    c_b = np.zeros_like(shaft.C)
    c_b[0, 0], c_b[1, 1] = 50.0, 60.0
    np.testing.assert_allclose(shaft.C, 3.0 * bare.M + 2e-5 * bare.K + c_b, rtol=0,
                               atol=ROUND * np.abs(shaft.C).max())
    # the override argument gives the same as the file's scope
    glob = build(model([rotor], bearings, mats, alpha=3.0, beta=2e-5, scope="global"),
                 damping_scope="shaft")
    np.testing.assert_array_equal(glob.C, shaft.C)


# ----------------------------------------------------------------------------- element level
STEEL = Material("steel", 2.1e11, 2.1e11 / 2.6, 7800.0)


def friswell_plane_matrices(length, od, id_, mat, shear=True):
    """Closed-form x-z plane matrices of the uniform interdependent Timoshenko element
    (Friswell et al. 2010, Sec. 5.4; Przemieniecki), DOFs [x1, thy1, x2, thy2]."""
    area = math.pi / 4 * (od**2 - id_**2)
    inertia = math.pi / 64 * (od**4 - id_**4)
    kappa = cowper_shear_coefficient(od, id_, mat.poisson)
    p = 12 * mat.E * inertia / (kappa * mat.G * area * length**2) if shear else 0.0
    L = length
    k = mat.E * inertia / (L**3 * (1 + p)) * np.array([
        [12, 6 * L, -12, 6 * L], [6 * L, (4 + p) * L**2, -6 * L, (2 - p) * L**2],
        [-12, -6 * L, 12, -6 * L], [6 * L, (2 - p) * L**2, -6 * L, (4 + p) * L**2]])
    m1, m3 = 13 / 35 + 7 * p / 10 + p**2 / 3, 9 / 70 + 3 * p / 10 + p**2 / 6
    m2 = L * (11 / 210 + 11 * p / 120 + p**2 / 24)
    m4 = -L * (13 / 420 + 3 * p / 40 + p**2 / 24)
    m5 = L**2 * (1 / 105 + p / 60 + p**2 / 120)
    m6 = -L**2 * (1 / 140 + p / 60 + p**2 / 120)
    mt = mat.rho * area * L / (1 + p) ** 2 * np.array([
        [m1, m2, m3, m4], [m2, m5, -m4, m6], [m3, -m4, m1, -m2], [m4, m6, -m2, m5]])
    m7, m8 = 6 / 5, L * (1 / 10 - p / 2)
    m9, m10 = L**2 * (2 / 15 + p / 6 + p**2 / 3), L**2 * (-1 / 30 - p / 6 + p**2 / 6)
    mr = mat.rho * inertia / (L * (1 + p) ** 2) * np.array([
        [m7, m8, -m7, m8], [m8, m9, -m8, m10], [-m7, -m8, m7, -m8], [m8, m10, -m8, m9]])
    return k, mt, mr


@FEW
@given(length=pos(0.01, 0.5), od=pos(0.01, 0.3), bore=pos(0.0, 0.95))
def test_uniform_element_closed_form(length, od, bore):
    beam = BeamSpec(length, od, od * bore, od, od * bore, STEEL)
    k_ref, mt, mr = friswell_plane_matrices(length, od, od * bore, STEEL)
    m, k, g = beam_matrices(beam)
    ix, iy = np.ix_(XZ_PLANE, XZ_PLANE), np.ix_(YZ_PLANE, YZ_PLANE)
    flip = np.diag([1.0, -1.0, 1.0, -1.0])  # y-z plane: thx = -dy/dz
    # 6-point Gauss is exact for these degree <= 6 polynomials: round-off only
    for got, ref in ((k[ix], k_ref), (m[ix], mt + mr), (k[iy], flip @ k_ref @ flip),
                     (m[iy], flip @ (mt + mr) @ flip)):
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-13 * np.abs(ref).max())
    # the two bending planes do not couple in M or K
    assert not np.any(k[np.ix_(XZ_PLANE, YZ_PLANE)]) and not np.any(m[np.ix_(XZ_PLANE, YZ_PLANE)])
    # gyroscopic: twice the rotary inertia matrix (Ip = 2 Id per unit length), placed as
    # G[y-plane, x-plane] = -flip @ (2 M_R) so that G[thx, thy] = +rho Ip
    np.testing.assert_allclose(g[np.ix_(YZ_PLANE, XZ_PLANE)], -flip @ (2 * mr), rtol=0,
                               atol=1e-13 * np.abs(mr).max())
    # Euler-Bernoulli limits: phi = 0 and no rotary inertia
    m_eb, k_eb, _ = beam_matrices(beam, shear=False, rotary_inertia=False)
    k0, mt0, _ = friswell_plane_matrices(length, od, od * bore, STEEL, shear=False)
    np.testing.assert_allclose(k_eb[ix], k0, rtol=0, atol=1e-13 * np.abs(k0).max())
    np.testing.assert_allclose(m_eb[ix], mt0, rtol=0, atol=1e-13 * np.abs(mt0).max())


def test_uniform_equals_tapered_with_equal_ends(build):
    mats = {"m": {"E": 2.1e11, "G": 8.1e10, "rho": 7800.0}}
    plain = {"name": "LP", "elements": [{"L": 0.2, "od": 0.08, "id": 0.03, "material": "m"}]}
    explicit = {"name": "LP", "elements": [{"L": 0.2, "od": 0.08, "id": 0.03,
                                            "od_right": 0.08, "id_right": 0.03,
                                            "material": "m"}]}
    a, b = build(model([plain], [], mats)), build(model([explicit], [], mats))
    assert not b.spec.rotors[0].elements[0].tapered
    for x, y in ((a.M, b.M), (a.K, b.K), (a.G["LP"], b.G["LP"])):
        np.testing.assert_array_equal(x, y)
    # and a slightly tapered element is close to it (continuity in od_right: a 1e-6
    # relative change of one diameter changes the matrices by O(1e-6))
    nearly = {"name": "LP", "elements": [{"L": 0.2, "od": 0.08, "id": 0.03,
                                          "od_right": 0.08 * (1 + 1e-6), "id_right": 0.03,
                                          "material": "m"}]}
    c = build(model([nearly], [], mats))
    assert c.spec.rotors[0].elements[0].tapered
    for x, y in ((a.M, c.M), (a.K, c.K)):
        np.testing.assert_allclose(y, x, rtol=0, atol=1e-5 * np.abs(x).max())
        assert not np.array_equal(x, y)


@FEW
@given(length=pos(0.01, 0.5), od=pos(0.02, 0.3), od_r=pos(0.02, 0.3), b1=pos(0.0, 0.9),
       b2=pos(0.0, 0.9), shear=st.booleans())
def test_tapered_element_mirror(length, od, od_r, b1, b2, shear):
    fwd = BeamSpec(length, od, od * b1, od_r, od_r * b2, STEEL)
    rev = BeamSpec(length, od_r, od_r * b2, od, od * b1, STEEL)
    # reflection z -> L - z: node 1 <-> node 2, translations kept, both rotations negated
    # (thy = dx/dz, thx = -dy/dz flip with dz); the spin pseudovector stays +z, so G maps
    # like M and K: X_rev = P X_fwd P^T
    s = np.diag([1.0, 1.0, -1.0, -1.0])
    p = np.block([[np.zeros((4, 4)), s], [s, np.zeros((4, 4))]])
    for a, b in zip(beam_matrices(fwd, shear=shear), beam_matrices(rev, shear=shear),
                    strict=True):
        # the Gauss points are symmetric about the middle: round-off only
        np.testing.assert_allclose(b, p @ a @ p.T, rtol=0, atol=1e-13 * np.abs(a).max())


# A conical, hollow free-free shaft: od 0.12 -> 0.05 m, bore 0.06 -> 0.02 m over 1 m.
CONE = (1.0, 0.12, 0.05, 0.06, 0.02)


def cone_frequencies(build, n_el, tapered, **kw):
    """First three elastic free-free frequency pairs (one member each), Hz."""
    length, od0, od1, id0, id1 = CONE
    if tapered:
        z = np.linspace(0.0, 1.0, n_el + 1)
        od, id_ = od0 + (od1 - od0) * z, id0 + (id1 - id0) * z
        els = [{"L": length / n_el, "od": od[i], "id": id_[i], "od_right": od[i + 1],
                "id_right": id_[i + 1], "material": "steel"} for i in range(n_el)]
    else:  # stepped: each uniform element has the cone's section at its midpoint
        z = (np.arange(n_el) + 0.5) / n_el
        od, id_ = od0 + (od1 - od0) * z, id0 + (id1 - id0) * z
        els = [{"L": length / n_el, "od": od[i], "id": id_[i], "material": "steel"}
               for i in range(n_el)]
    d = {"name": "cone", "materials": {"steel": {"E": 2.1e11, "poisson": 0.3, "rho": 7800.0}},
         "rotors": [{"name": "LP", "elements": els}]}
    s = build(d, **kw)
    w2 = sla.eigh(s.K, s.M, eigvals_only=True)
    return np.sqrt(w2[4:10:2]) / (2 * np.pi)  # skip the 4 rigid-body zeros


@pytest.mark.parametrize("shear", [False, True])
def test_tapered_mesh_converges_to_stepped_mesh(build, shear):
    # Reference: stepped meshes of 128 and 256 elements, Richardson-extrapolated for their
    # O(h^2) stepping error: (4 f256 - f128) / 3; its residual is O(h^4) (observed: the
    # 64/128 and 128/256 extrapolations agree to 4e-8 without shear).
    kw = {"shear": shear, "rotary_inertia": True}
    ref = (4 * cone_frequencies(build, 256, False, **kw)
           - cone_frequencies(build, 128, False, **kw)) / 3
    err = {n: np.abs(cone_frequencies(build, n, True, **kw) / ref - 1) for n in (8, 16, 32)}
    stepped16 = np.abs(cone_frequencies(build, 16, False, **kw) / ref - 1)
    if not shear:
        # the conical element integrates A(z), I(z) exactly: errors O(h^4) (observed 16 ->
        # 32 ratios 15 .. 26), far below a stepped mesh of the same size (O(h^2), 2.7e-3)
        assert np.all(err[16] / err[32] > 8)  # at least O(h^3)
        assert np.all(err[16] < stepped16 / 10)
        assert np.all(err[32] < 3e-5)  # observed 4e-7 .. 1.1e-5
    else:
        # with shear, phi = 12 EI/(kappa G A h^2) from the mean section; like the uniform
        # interdependent element on a fine mesh the error is O(h^2) (observed rate 1.8 ..
        # 1.9 between 16 and 32; 2 asymptotically)
        rate = np.log2(err[16] / err[32])
        assert np.all((rate > 1.5) & (rate < 2.5)), rate
        assert np.all(err[32] < 2e-3)  # observed 5e-4 .. 1.3e-3
    assert np.all(err[8] > err[16])


# ----------------------------------------------------------------------------- eigenvalues
@FEW
@given(data=st.data(), mats=materials())
def test_zero_speed_pairs_degenerate(build, data, mats):
    rotor = data.draw(rotors())
    system = build(model([rotor], data.draw(supports(rotor, "b")), mats))
    f = modal_analysis(system, 0.0).frequency_hz
    # isotropic rotor at rest: the x-z and y-z planes have identical matrices, so each
    # frequency appears twice; the eigensolver separates the members by <= 1e-11
    # (observed, relative), 1e-8 plus the eig_atol round-off bound allows for the worst
    # conditioned random geometry
    assert f.size % 2 == 0
    tol = 1e-8 * f[0::2] + 2 * eig_atol(system, 2 * np.pi * f[0::2]) / (2 * np.pi)
    assert np.all(np.abs(f[0::2] - f[1::2]) <= tol)


def test_pairs_split_at_speed(build):
    rotor = {"name": "LP", "elements": [{"L": 0.1, "od": 0.04, "material": "m"}] * 6,
             "disks": [{"node": 6, "m": 5.0, "Id": 0.03, "Ip": 0.06}]}
    mats = {"m": {"E": 2.1e11, "poisson": 0.3, "rho": 7800.0}}
    system = build(model([rotor], [{"name": "a", "rotor": "LP", "node": 0, "kxx": 1e8,
                                    "kyy": 1e8}, {"name": "b", "rotor": "LP", "node": 4,
                                                  "kxx": 1e8, "kyy": 1e8}], mats))
    rest = modal_analysis(system, 0.0, n_modes=6)
    spin = modal_analysis(system, 1000.0, n_modes=6)
    np.testing.assert_allclose(rest.frequency_hz[0::2], rest.frequency_hz[1::2], rtol=1e-8)
    # at 1000 rad/s the overhung disk's gyroscopic moment separates the first pair by far
    # more than the zero-speed round-off: > 1% (first-order split ~ Ip W / (2 Id) x tilt
    # participation)
    f = spin.frequency_hz
    assert abs(f[1] - f[0]) > 1e-2 * f[0]
    assert set(spin.whirl[:2]) == {"FW", "BW"}


def single(rotor: dict, bearings: list[dict]) -> tuple[dict, list[dict]]:
    """The same rotor renamed "LP" (a spec's only rotor must be LP), z0 kept."""
    return dict(rotor, name="LP"), [dict(b, rotor="LP") for b in bearings]


@FEW
@given(data=st.data(), mats=materials(), w_lp=pos(0.0, 2000.0), w_hp=pos(0.0, 2000.0))
def test_uncoupled_rotors_are_the_union(build, data, mats, w_lp, w_hp):
    lp = data.draw(rotors("LP"))
    hp = data.draw(rotors("HP", z0=0.3))
    b_lp, b_hp = data.draw(supports(lp, "l", damped=False)), data.draw(supports(hp, "h",
                                                                                 damped=False))
    dual = build(model([lp, hp], b_lp + b_hp, mats))
    r_lp, s_lp = single(lp, b_lp)
    r_hp, s_hp = single(hp, b_hp)
    alone_lp, alone_hp = build(model([r_lp], s_lp, mats)), build(model([r_hp], s_hp, mats))
    f_dual = modal_analysis(dual, w_lp, w_hp).frequency_hz
    f_union = np.sort(np.concatenate([modal_analysis(alone_lp, w_lp).frequency_hz,
                                      modal_analysis(alone_hp, w_hp).frequency_hz]))
    # identical blocks, identical arithmetic: equal to round-off
    np.testing.assert_allclose(f_dual, f_union, rtol=1e-12)
    # the same from the unsplit 2n x 2n state matrix (independent path), to the eigenvalue
    # round-off of both solves (see eig_atol)
    lam = state_eigenvalues(dual, w_lp, w_hp)
    f_full = np.sort(lam.imag[lam.imag > 0]) / (2 * np.pi)
    assert f_full.size == f_dual.size
    tol = 1e-9 * f_dual + 2 * eig_atol(dual, 2 * np.pi * f_dual) / (2 * np.pi)
    assert np.all(np.abs(f_full - f_dual) <= tol)


@FEW
@given(data=st.data(), mats=materials(), w_lp=pos(100.0, 3000.0))
def test_spinning_lp_only_changes_lp_modes(build, data, mats, w_lp):
    lp = data.draw(rotors("LP"))
    hp = data.draw(rotors("HP", z0=0.3))
    # undamped: a damped mode may be overdamped at rest and oscillatory at speed, which
    # would change the mode count for a reason that has nothing to do with the HP rotor
    dual = build(model([lp, hp], data.draw(supports(lp, "l", damped=False))
                       + data.draw(supports(hp, "h", damped=False)), mats))
    rest, spin = modal_analysis(dual, 0.0, 0.0), modal_analysis(dual, w_lp, 0.0)
    hp_rest = rest.frequency_hz[np.array(rest.rotor) == "HP"]
    hp_spin = spin.frequency_hz[np.array(spin.rotor) == "HP"]
    assert set(rest.rotor) == {"LP", "HP"}  # uncoupled: every mode is one rotor's
    np.testing.assert_allclose(hp_spin, hp_rest, rtol=1e-12)  # same block, same numbers
    lp_rest = rest.frequency_hz[np.array(rest.rotor) == "LP"]
    lp_spin = spin.frequency_hz[np.array(spin.rotor) == "LP"]
    assert lp_rest.size == lp_spin.size
    # the shaft's own polar inertia splits every LP pair at speed, by > 1e-7 relative here
    # (the degenerate members agree to 1e-11 at rest, see test_zero_speed_pairs_degenerate)
    assert np.max(np.abs(lp_spin - lp_rest) / lp_rest) > 1e-7


@FEW
@given(data=st.data(), mats=materials(), w_lp=pos(-3000.0, 3000.0), w_hp=pos(-3000.0, 3000.0))
def test_gyroscopic_matrices_per_rotor(build, data, mats, w_lp, w_hp):
    lp = data.draw(rotors("LP"))
    hp = data.draw(rotors("HP", z0=0.3))
    link = {"name": "ib", "rotor": "LP", "node": len(lp["elements"]), "kxx": 1e7, "kyy": 1e7,
            "cxx": 100.0, "cyy": 100.0, "link_rotor": "HP", "link_node": 0}
    system = build(model([lp, hp], [*data.draw(supports(lp, "l")), link], mats, alpha=1.0,
                         beta=1e-5))
    lp_d, hp_d = system.rotor_dofs["LP"], system.rotor_dofs["HP"]
    assert np.intersect1d(lp_d, hp_d).size == 0 and lp_d.size + hp_d.size == system.n_dof
    # each rotor's G lives on its own DOFs only (exactly zero elsewhere), even when an
    # inter-shaft bearing couples K and C
    for name, other in (("LP", hp_d), ("HP", lp_d)):
        assert not np.any(system.G[name][other, :]) and not np.any(system.G[name][:, other])
        assert np.any(system.G[name])
    assert np.any(system.K[np.ix_(lp_d, hp_d)])
    expected = system.C + w_lp * system.G["LP"] + w_hp * system.G["HP"]
    np.testing.assert_allclose(system.damping(w_lp, w_hp), expected, rtol=0,
                               atol=ROUND * np.abs(expected).max())


@FEW
@given(data=st.data(), mats=materials(), w_lp=pos(0.0, 3000.0), w_hp=pos(-3000.0, 3000.0))
def test_undamped_spinning_is_conservative(build, data, mats, w_lp, w_hp):
    lp = data.draw(rotors("LP"))
    hp = data.draw(rotors("HP", z0=0.3))
    link = {"name": "ib", "rotor": "LP", "node": len(lp["elements"]), "kxx": 1e7,
            "kyy": 1e7, "link_rotor": "HP", "link_node": 0}
    system = build(model([lp, hp], data.draw(supports(lp, "l", damped=False))
                         + data.draw(supports(hp, "h", damped=False)) + [link], mats))
    lam = state_eigenvalues(system, w_lp, w_hp)
    # M, K symmetric PD and a skew velocity matrix: lambda = i omega exactly; round-off
    # leaves |Re| / |lambda| <= 3e-12 on well-scaled rotors (observed), up to 2.4e-8 on the
    # lowest mode of ill-scaled ones: 1e-9 |lambda| + eig_atol
    assert np.all(np.abs(lam.real) <= 1e-9 * np.abs(lam) + eig_atol(system, lam))
    res = modal_analysis(system, w_lp, w_hp)
    lam_m = res.eigenvalues
    assert np.all(np.abs(res.damping_ratio) <= 1e-9 + eig_atol(system, lam_m) / np.abs(lam_m))
    assert res.n_modes == system.n_dof  # every mode oscillatory, none dropped


@FEW
@given(data=st.data(), mats=materials(), alpha=pos(0.0, 50.0), beta=pos(0.0, 1e-4),
       w_lp=pos(0.0, 3000.0), w_hp=pos(0.0, 3000.0))
def test_damped_is_dissipative(build, data, mats, alpha, beta, w_lp, w_hp):
    lp = data.draw(rotors("LP"))
    hp = data.draw(rotors("HP", z0=0.3))
    system = build(model([lp, hp], data.draw(supports(lp, "l", cross=True))
                         + data.draw(supports(hp, "h")), mats, alpha=alpha, beta=beta))
    lam = state_eigenvalues(system, w_lp, w_hp)
    # energy rate -qdot^T C qdot <= 0 with C symmetric PSD (Rayleigh + symmetric bearing
    # damping; the gyroscopic part does no work): Re(lambda) <= 0, up to the same 1e-9
    # round-off as the undamped case
    assert np.all(lam.real <= 1e-9 * np.abs(lam) + eig_atol(system, lam))


@FEW
@given(data=st.data(), mats=materials(), alpha=pos(0.0, 50.0), beta=pos(0.0, 2e-5))
def test_rayleigh_damping_ratio(build, data, mats, alpha, beta):
    rotor = data.draw(rotors())
    system = build(model([rotor], data.draw(supports(rotor, "b", damped=False)), mats,
                         alpha=alpha, beta=beta, scope="global"))
    res = modal_analysis(system, 0.0)
    omega = np.sqrt(sla.eigh(system.K, system.M, eigvals_only=True))  # undamped, rad/s
    # proportional damping C = alpha M + beta K keeps the undamped modes: each mode obeys
    # lambda^2 + (alpha + beta w^2) lambda + w^2 = 0, so |lambda| = w and
    # zeta = alpha / (2 w) + beta w / 2 (modes with zeta >= 1 are overdamped, not reported)
    zeta_all = alpha / (2 * omega) + beta * omega / 2
    # near-critical pairs nearly coalesce, which amplifies round-off by 1 / separation:
    # keep every mode 1e-3 away from zeta = 1
    assume(np.all(np.abs(zeta_all - 1.0) > 1e-3))
    low = omega[zeta_all < 1.0]  # what modal_analysis must report, by |lambda|
    # leave out overdamped pairs that round-off turned complex (zeta = 1 to 1e-12; a bug of
    # their own, see test_overdamped_modes_are_not_reported)
    real_modes = res.damping_ratio < 1.0 - 1e-9
    order = np.argsort(np.abs(res.eigenvalues[real_modes]))
    atol = eig_atol(system, low)
    assert order.size == low.size
    got = res.eigenvalues[real_modes][order]
    assert np.all(np.abs(np.abs(got) - low) <= 1e-9 * low + atol)  # round-off, see eig_atol
    # zeta = -Re(lambda) / |lambda|: the same absolute round-off on Re(lambda), divided by w
    zeta = alpha / (2 * low) + beta * low / 2
    assert np.all(np.abs(-got.real / np.abs(got) - zeta) <= 1e-8 * zeta + 1e-9 + atol / low)


def test_overdamped_modes_are_not_reported(build, rotor_system, uniform_rotor, bearing):
    # 1 m steel shaft on soft bearings with strong mass damping (alpha = 100/s): the bounce
    # and rocking modes (omega ~ 11 .. 35 rad/s) have zeta = alpha / (2 omega) > 1, their
    # eigenvalues -alpha/2 +- sqrt(alpha^2/4 - omega^2) are real and must be left out.
    # Several meshes/stiffnesses, because whether round-off makes a double real eigenvalue
    # complex depends on the exact arithmetic (before the fix 4 or 5 of these 6 leaked).
    leaks = []
    for n_el in (10, 20, 40):
        for k in (1e3, 1e4):
            system = build(rotor_system([uniform_rotor(n_el=n_el)],
                                        [bearing("a", "LP", 0, k), bearing("b", "LP", n_el, k)],
                                        alpha=100.0))
            omega = np.sqrt(sla.eigh(system.K, system.M, eigvals_only=True))
            expected = int(np.sum(100.0 / (2 * omega) < 1.0))
            res = modal_analysis(system, 0.0)
            if res.n_modes != expected or np.any(res.damping_ratio >= 1.0 - 1e-9):
                leaks.append((n_el, k, res.n_modes - expected, res.frequency_hz[0]))
    assert not leaks, leaks


# ----------------------------------------------------------------------------- coupling
def test_inter_shaft_bearing_acts_on_relative_motion(build):
    mats = {"m": {"E": 2.1e11, "poisson": 0.3, "rho": 7800.0}}
    lp = {"name": "LP", "elements": [{"L": 0.2, "od": 0.05, "material": "m"}] * 4}
    hp = {"name": "HP", "z0": 0.3, "elements": [{"L": 0.1, "od": 0.1, "id": 0.07,
                                                  "material": "m"}] * 3}
    ground = [{"name": "1", "rotor": "LP", "node": 0, "kxx": 1e8, "kyy": 1e8},
              {"name": "2", "rotor": "HP", "node": 3, "kxx": 1e8, "kyy": 1e8}]
    coeffs = {"kxx": 3e7, "kyy": 2e7, "kxy": 4e6, "kyx": -5e6, "cxx": 300.0, "cyy": 200.0,
              "cxy": 40.0, "cyx": -50.0}
    link = {"name": "ib", "rotor": "LP", "node": 3, "link_rotor": "HP", "link_node": 1,
            **coeffs}
    with_link = build(model([lp, hp], [*ground, link], mats))
    without = build(model([lp, hp], ground, mats))
    dk, dc = with_link.K - without.K, with_link.C - without.C
    i = [with_link.dof("LP", 3, "x"), with_link.dof("LP", 3, "y")]
    j = [with_link.dof("HP", 1, "x"), with_link.dof("HP", 1, "y")]
    kb = np.array([[coeffs["kxx"], coeffs["kxy"]], [coeffs["kyx"], coeffs["kyy"]]])
    cb = np.array([[coeffs["cxx"], coeffs["cxy"]], [coeffs["cyx"], coeffs["cyy"]]])
    for delta, mat in ((dk, kb), (dc, cb)):
        # only the 2 x 2 blocks of the linked nodes change
        mask = np.zeros_like(delta, dtype=bool)
        mask[np.ix_(i + j, i + j)] = True
        assert not np.any(delta[~mask])
        # equal motion of both nodes: no force at all
        q = np.zeros(with_link.n_dof)
        q[i] = q[j] = [1.3e-4, -0.7e-4]
        np.testing.assert_allclose(delta @ q, 0.0, atol=1e-15 * np.abs(mat).max())
        # relative motion r of the LP node: force -K r on it, +K r on the HP node
        r = np.array([2e-4, 1e-4])
        q = np.zeros(with_link.n_dof)
        q[i] = r
        f = -delta @ q
        np.testing.assert_allclose(f[i], -mat @ r, rtol=1e-14)
        np.testing.assert_allclose(f[j], mat @ r, rtol=1e-14)
    # ... and it couples the rotors, so modal_analysis must not split them
    assert with_link.K[np.ix_(with_link.rotor_dofs["LP"], with_link.rotor_dofs["HP"])].any()


def test_determinism(build):
    mats = {"m": {"E": 2.1e11, "poisson": 0.3, "rho": 7800.0}}
    d = model([{"name": "LP", "elements": [{"L": 0.1, "od": 0.06, "id": 0.02,
                                             "od_right": 0.05, "material": "m"}] * 5,
                "disks": [{"node": 2, "m": 3.0, "Id": 0.02, "Ip": 0.04}]},
               {"name": "HP", "z0": 0.1, "elements": [{"L": 0.1, "od": 0.1, "id": 0.08,
                                                        "material": "m"}] * 3}],
              [{"name": "a", "rotor": "LP", "node": 0, "kxx": 1e7, "kyy": 1e7, "cxx": 10.0,
                "cyy": 10.0},
               {"name": "b", "rotor": "LP", "node": 5, "kxx": 2e7, "kyy": 1e7},
               {"name": "c", "rotor": "HP", "node": 0, "kxx": 2e7, "kyy": 1e7,
                "link_rotor": "LP", "link_node": 2},
               {"name": "d", "rotor": "HP", "node": 3, "kxx": 2e7, "kyy": 1e7}],
              mats, alpha=1.0, beta=1e-6)
    s1, s2 = spec_from_dict(d), spec_from_dict(d)
    assert s1 == s2
    a, b = build(d), build(d)
    for x, y in ((a.M, b.M), (a.K, b.K), (a.C, b.C), (a.G["LP"], b.G["LP"]),
                 (a.G["HP"], b.G["HP"])):
        np.testing.assert_array_equal(x, y)  # bit for bit
    r1, r2 = modal_analysis(a, 300.0, 500.0), modal_analysis(b, 300.0, 500.0)
    np.testing.assert_array_equal(r1.eigenvalues, r2.eigenvalues)
    assert r1.whirl == r2.whirl and r1.rotor == r2.rotor
