"""Element matrices: Timoshenko beam (uniform or conical), rigid disk, bearing.

Degrees of freedom per node are ``[x, y, thx, thy]`` (m, m, rad, rad) with
``thy = dx/dz`` and ``thx = -dy/dz`` for a slender beam (right-handed axes, z along the
shaft). A two-node element's DOF order is ``[x1, y1, thx1, thy1, x2, y2, thx2, thy2]``.

Beam element
------------
Interdependent-interpolation Timoshenko element (Nelson 1980; Friswell et al.,
*Dynamics of Rotating Machines*, 2010, Sec. 5.4): with ``xi = z/L`` and the shear parameter
``phi = 12 E I / (kappa G A L^2)`` the deflection ``w`` and cross-section rotation ``psi`` of
one bending plane are cubic and quadratic in ``xi`` and the shear strain ``w' - psi`` is
constant. The matrices are the integrals

    K = int EI psi'^T psi' dz + int kappa G A (w' - psi)^T (w' - psi) dz
    M = int rho A w^T w dz + int rho I psi^T psi dz
    G = int rho Ip psi_x^T psi_y dz   (skew-assembled between the two planes)

evaluated by Gauss-Legendre quadrature. For a uniform element the integrands are
polynomials of degree <= 6 and the 6-point rule reproduces the closed-form matrices exactly;
for a conical element (diameters linear in z, so A quadratic and I quartic, degree <= 10
integrands) the same 6-point rule is exact for the varying section properties, and
``phi`` and ``kappa`` are taken from the mean section, which converges to the tapered beam
as the mesh is refined (tested against a fine stepped mesh).

Shear coefficient: Cowper (1966) for a hollow circular section,
``kappa = 6 (1+nu)(1+m^2)^2 / ((7+6nu)(1+m^2)^2 + (20+12nu) m^2)``, ``m = id/od``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from dualrotor_gym.fe.spec import BeamSpec, BearingSpec, DiskSpec

Array = NDArray[np.float64]

# DOF positions inside an 8-DOF beam element, one bending plane at a time, in the order
# (translation 1, rotation 1, translation 2, rotation 2) of the plane shape functions.
XZ_PLANE = np.array([0, 3, 4, 7])  # x with thy = +dx/dz
YZ_PLANE = np.array([1, 2, 5, 6])  # y with thx = -dy/dz
# thx = -dy/dz: the y-z plane uses the x-z shape functions with the rotations negated.
_FLIP = np.diag([1.0, -1.0, 1.0, -1.0])

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(6)
_XI = 0.5 * (_GAUSS_X + 1.0)  # points on [0, 1]
_WXI = 0.5 * _GAUSS_W  # weights on [0, 1]


def cowper_shear_coefficient(od: float, id_: float, poisson: float) -> float:
    """Cowper's shear coefficient of a hollow circular section (dimensionless)."""
    m2 = (id_ / od) ** 2
    a = (1.0 + m2) ** 2
    return 6.0 * (1.0 + poisson) * a / ((7.0 + 6.0 * poisson) * a + (20.0 + 12.0 * poisson) * m2)


def section_properties(od: float, id_: float) -> tuple[float, float]:
    """Area (m^2) and diametral second moment of area (m^4) of a hollow circle."""
    area = np.pi / 4.0 * (od**2 - id_**2)
    inertia = np.pi / 64.0 * (od**4 - id_**4)
    return float(area), float(inertia)


def timoshenko_shape(xi: float, L: float, phi: float) -> tuple[Array, Array, Array, Array]:
    """Plane shape functions of the Timoshenko element at ``xi`` in [0, 1].

    Returns ``(N_w, N_w', N_psi, N_psi')`` for the plane DOFs
    ``[w1, psi1, w2, psi2]`` (derivatives with respect to z, 1/m).
    """
    d = 1.0 + phi
    x2, x3 = xi * xi, xi**3
    n_w = np.array([
        1.0 - 3.0 * x2 + 2.0 * x3 + phi * (1.0 - xi),
        L * (xi - 2.0 * x2 + x3 + 0.5 * phi * (xi - x2)),
        3.0 * x2 - 2.0 * x3 + phi * xi,
        L * (-x2 + x3 - 0.5 * phi * (xi - x2)),
    ]) / d
    dn_w = np.array([
        -6.0 * xi + 6.0 * x2 - phi,
        L * (1.0 - 4.0 * xi + 3.0 * x2 + 0.5 * phi * (1.0 - 2.0 * xi)),
        6.0 * xi - 6.0 * x2 + phi,
        L * (-2.0 * xi + 3.0 * x2 - 0.5 * phi * (1.0 - 2.0 * xi)),
    ]) / (d * L)
    n_psi = np.array([
        6.0 * (x2 - xi) / L,
        1.0 - 4.0 * xi + 3.0 * x2 + phi * (1.0 - xi),
        6.0 * (xi - x2) / L,
        -2.0 * xi + 3.0 * x2 + phi * xi,
    ]) / d
    dn_psi = np.array([
        6.0 * (2.0 * xi - 1.0) / L,
        -4.0 + 6.0 * xi - phi,
        6.0 * (1.0 - 2.0 * xi) / L,
        -2.0 + 6.0 * xi + phi,
    ]) / (d * L)
    return n_w, dn_w, n_psi, dn_psi


def beam_matrices(
    beam: BeamSpec, *, shear: bool = True, rotary_inertia: bool = True
) -> tuple[Array, Array, Array]:
    """Mass, stiffness and gyroscopic matrices of a beam element (8x8 each).

    Parameters
    ----------
    beam : BeamSpec
        Geometry (m) and material (Pa, kg/m^3).
    shear : bool
        Include shear deformation (Timoshenko); ``False`` gives Euler-Bernoulli.
    rotary_inertia : bool
        Include the rotary inertia of the cross-sections in ``M``.

    Returns
    -------
    M : ndarray
        Mass matrix, kg (translations) / kg m (coupling) / kg m^2 (rotations).
    K : ndarray
        Stiffness matrix, N/m, N, N m/rad.
    G : ndarray
        Gyroscopic matrix per unit spin speed (skew-symmetric; multiply by the rotor speed
        in rad/s to get N s/m, ...).
    """
    mat = beam.material
    L = beam.L
    od = beam.od + (beam.od_right - beam.od) * _XI
    id_ = beam.id + (beam.id_right - beam.id) * _XI
    area = np.pi / 4.0 * (od**2 - id_**2)
    inertia = np.pi / 64.0 * (od**4 - id_**4)
    # phi from the mean section (exact for uniform elements, see the module docstring)
    a_mean = float(np.dot(_WXI, area))
    i_mean = float(np.dot(_WXI, inertia))
    od_mean = 0.5 * (beam.od + beam.od_right)
    id_mean = 0.5 * (beam.id + beam.id_right)
    kappa = cowper_shear_coefficient(od_mean, id_mean, mat.poisson)
    phi = 12.0 * mat.E * i_mean / (kappa * mat.G * a_mean * L**2) if shear else 0.0

    m_p = np.zeros((4, 4))
    k_p = np.zeros((4, 4))
    g_p = np.zeros((4, 4))
    for xi, w, a, i in zip(_XI, _WXI, area, inertia, strict=True):
        n_w, dn_w, n_psi, dn_psi = timoshenko_shape(float(xi), L, phi)
        gamma = dn_w - n_psi
        k_p += w * L * (mat.E * i * np.outer(dn_psi, dn_psi)
                        + (kappa * mat.G * a * np.outer(gamma, gamma) if shear else 0.0))
        m_p += w * L * mat.rho * (a * np.outer(n_w, n_w)
                                  + (i * np.outer(n_psi, n_psi) if rotary_inertia else 0.0))
        g_p += w * L * mat.rho * 2.0 * i * np.outer(n_psi, n_psi)
    M = np.zeros((8, 8))
    K = np.zeros((8, 8))
    G = np.zeros((8, 8))
    ix, iy = np.ix_(XZ_PLANE, XZ_PLANE), np.ix_(YZ_PLANE, YZ_PLANE)
    M[ix] = m_p
    K[ix] = k_p
    M[iy] = _FLIP @ m_p @ _FLIP
    K[iy] = _FLIP @ k_p @ _FLIP
    # Gyroscopic coupling of the rotations: G[thx, thy] = +rho*Ip, G[thy, thx] = -rho*Ip
    # (see disk_matrices); in plane coordinates thx = -psi_y, thy = psi_x.
    gxy = -(_FLIP @ g_p)  # rows: y-plane DOFs, columns: x-plane DOFs
    G[np.ix_(YZ_PLANE, XZ_PLANE)] = gxy
    G[np.ix_(XZ_PLANE, YZ_PLANE)] = -gxy.T
    # (the Timoshenko rotation psi depends on the nodal translations too, so G also
    #  couples translations with rotations)
    return M, K, G


def disk_matrices(disk: DiskSpec) -> tuple[Array, Array]:
    """Mass and gyroscopic (per unit spin speed) matrices of a rigid disk, 4x4 each.

    With angular momentum ``H = Id*[thx', thy'] + Ip*W*(thy, -thx)`` (spin axis tilted to
    ``(thy, -thx, 1)``), Euler's law gives ``Id thx'' + Ip W thy' = Mx`` and
    ``Id thy'' - Ip W thx' = My``: ``G[thx, thy] = +Ip``, ``G[thy, thx] = -Ip``. This makes
    forward whirl stiffen with speed.
    """
    M = np.diag([disk.m, disk.m, disk.Id, disk.Id])
    G = np.zeros((4, 4))
    G[2, 3] = disk.Ip
    G[3, 2] = -disk.Ip
    return M, G


def bearing_matrices(b: BearingSpec) -> tuple[Array, Array]:
    """2x2 stiffness (N/m) and damping (N s/m) matrices acting on ``[x, y]``."""
    K = np.array([[b.kxx, b.kxy], [b.kyx, b.kyy]])
    C = np.array([[b.cxx, b.cxy], [b.cyx, b.cyy]])
    return K, C
