"""Numba kernels of the inter-shaft graphite seal (private; see :mod:`dualrotor_gym.dynamics.seal`).

Every function here is ``@njit(cache=True)``, takes float64 arrays and scalars, and writes its
results into preallocated output arrays. Nothing here validates input: the public wrappers in
``seal.py`` do. The equations and the sign convention are those of
``shared/design/seal-model.md``; the symbols below follow it.

Layout of the 8 seal DOFs (``q``, ``qd``) and of the generalised forces (``out``)::

    q   = [xL, yL, thxL, thyL, xH, yH, thxH, thyH]          (m, rad)
    out = [FxL, FyL, MxL, MyL, FxH, FyH, MxH, MyH]          (N, N m)

Faces. Face ``i`` has a normal sign ``face_sign[i]`` (+1: the paper's face, whose compression
grows when the LP ring moves towards +z relative to the HP ring; -1: the opposite face) and an
axial offset ``face_offset[i]`` (m, along +z) from the two seal nodes. A face at offset ``d``
sees the node DOFs through ``q_f = T(d) q`` with, per rotor,
``x_f = x + d*thy``, ``y_f = y - d*thx`` (a beam has ``thy = dx/dz``, ``thx = -dy/dz``), and its
load acts on the nodes as ``T(d)^T f`` (virtual work), which adds the moment ``(-d*Fy, d*Fx)``
of the face's lateral force about each node.

Quadrature. On each face the compression is ``m + R*cos(a - phi)`` (a constant plus one
sinusoid), so the contact set is found in closed form: all of the circle when ``m >= R``
(uniform periodic rule of ``n_uniform`` points, exact for the trigonometric polynomial part),
nothing when ``m <= -R`` (zero load), else the arc ``|a - phi| <= acos(-m/R)``, integrated with
the Gauss-Legendre rule ``gl_x, gl_w`` mapped onto it, or, for an arc longer than half the
circle, as the circle minus the gap (see :func:`contact_rule`). The pressure vanishes at the
ends of the arc, so the derivative of the load is the integral of the derivative of the
integrand over the same arc (no boundary terms): the Jacobian kernel uses the same nodes.
With ``n_uniform == 0`` (``SealParams.quadrature="adaptive"``) the rule is instead built per
state by :mod:`dualrotor_gym.kernels.seal_adaptive` (the arc split at the stick-slip point,
adaptive Gauss-Kronrod) and passed to the same per-node loop as absolute nodes
(:func:`_face_any`); the fixed rule's arithmetic is untouched.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dualrotor_gym.kernels._jit import njit_noalloc
from dualrotor_gym.kernels.seal_adaptive import MAX_INTERVALS, WORK_SIZE, adaptive_rule_into

_TWO_PI = 2.0 * math.pi
#: entries of :func:`_seal_eval`'s scratch: ``T(d)``, a face's load and Jacobians
#: (:func:`_seal_eval_faces`), then the adaptive rule's nodes, weights and their sines and
#: cosines (:func:`_face_adaptive`)
SCRATCH_SIZE = 216 + 60 * MAX_INTERVALS + WORK_SIZE


@njit_noalloc
def contact_rule(m, R, phi, n_gauss, n_uniform):
    """The quadrature rule for the contact set, as ``(n_gl, base, scale, wscale, n_uni)``.

    The contact set is ``{a : m + R*cos(a - phi) >= 0}`` with ``R >= 0``; the rule is meant
    for integrands ``(m + R*cos(a - phi)) * h(a)`` with ``h`` smooth and periodic. Its nodes
    (rad) and weights (rad) are, for ``k < n_gl``, ``base + scale*gl_x[k]`` and
    ``wscale*gl_w[k]`` (Gauss-Legendre, ``n_gl`` is 0 or ``n_gauss``), then, for
    ``k < n_uni``, ``phi + k*h`` and ``h = 2*pi/n_uniform`` (the uniform periodic rule,
    ``n_uni`` is 0 or ``n_uniform``); no node when contact is lost all around. An arc of
    half-width ``beta = acos(-m/R) <= pi/2`` gets Gauss-Legendre directly. A longer arc is
    written as the whole circle (uniform rule) minus its gap (Gauss-Legendre, negative
    weights): the same integral, as the linear pressure vanishes at the arc ends, but
    Gauss-Legendre then never spans more than half the circle (on a near-full arc it
    converges much more slowly than the periodic rule), and the rule tends continuously to
    the full-contact one as the gap closes.
    """
    if m <= -R:  # contact lost all around (includes m = R = 0: no load at all)
        return 0, phi, 0.0, 0.0, 0
    if m < R:
        beta = math.acos(-m / R)  # half-width of the contact arc, in (0, pi)
        if beta <= 0.5 * math.pi:
            return n_gauss, phi, beta, beta, 0
        gap = math.pi - beta  # half-width of the gap, centred on phi + pi
        return n_gauss, phi + math.pi, gap, -gap, n_uniform
    return 0, phi, 0.0, 0.0, n_uniform


# Long on purpose (issue 10): one loop over the arc's quadrature nodes accumulates the 8
# loads and, with want_jac, 128 derivative sums in scalar locals that LLVM keeps in
# registers; split into per-term helpers, every node would pass or return ~30 scalars and
# the summation order that makes the result bit-identical to tests/seal_reference.py (and
# the env hashes) would be spread over several functions. The stages are marked inside.
@njit_noalloc
def _face(qe, qde, wL, wH, k_s, z0, mu, r, eps, sgn, lateral, gl_x, gl_w, n_uniform,
          f, dfdq, dfdqd, want_jac, node_sin, node_cos):
    """One face's load in face coordinates ``qe, qde`` into f; with want_jac its derivatives
    added to dfdq, dfdqd (zero on entry).

    ``node_sin, node_cos``: with absolute nodes (``n_uniform < 0``) the sines and cosines
    of the nodes ``gl_x`` where known (the adaptive rule's, :func:`_face_adaptive`), else
    empty: each node's ``sin(0.0 + x)`` is then ``node_sin[k] + 0.0`` (equal bits; the
    ``+ 0.0`` turns the sine of ``-0.0`` into that of ``+0.0``) and its cosine
    ``node_cos[k]``.

    ``dfdq[i, j] = dF_i/dq_j`` and ``dfdqd[i, j] = dF_i/dqd_j`` (not negated here). The
    inputs are read as ``x + 0.0`` (``-0.0`` becomes ``+0.0``, see :func:`_seal_eval`);
    the nodes of :func:`contact_rule` are formed as needed. Every entry is the sum over the
    nodes, in their order, of the terms of the plain formulas; terms that are exact zeros
    (a derivative that vanishes, times a finite number) are left out, which changes no
    value, and the HP ring's friction rows (4, 5) are formed at the end as ``0.0 -`` the
    LP ring's (rows 0, 1): the value the mirrored sums reach (rounding is symmetric in
    sign), also for a zero sum (``+0.0`` both ways).
    """
    xL, yL, txL, tyL = qe[0] + 0.0, qe[1] + 0.0, qe[2] + 0.0, qe[3] + 0.0
    xH, yH, txH, tyH = qe[4] + 0.0, qe[5] + 0.0, qe[6] + 0.0, qe[7] + 0.0
    ex = xL - xH
    ey = yL - yH
    dtx = txL - txH
    dty = tyL - tyH
    exd = (qde[0] + 0.0) - (qde[4] + 0.0)
    eyd = (qde[1] + 0.0) - (qde[5] + 0.0)
    W = wL - wH
    c0 = -txL * ey + tyL * ex
    # sgn*dz(a) = sgn*c0 + sgn*r*dtx*sin a - sgn*r*dty*cos a = sgn*c0 + R*cos(a - phi)
    bs = sgn * r * dtx
    bc = -sgn * r * dty
    R = math.hypot(bs, bc)
    phi = math.atan2(bs, bc)
    m = z0 + sgn * c0
    if n_uniform < 0:  # absolute nodes and weights (the adaptive rule, see _face_any)
        n_gl, base, scale, wscale, n_uni = gl_x.shape[0], 0.0, 1.0, 1.0, 0
    else:
        n_gl, base, scale, wscale, n_uni = contact_rule(m, R, phi, gl_x.shape[0], n_uniform)
    h = _TWO_PI / n_uniform
    kp = k_s / _TWO_PI  # N/m per radian of arc
    ks = kp * sgn
    f0 = f1 = f2 = f3 = f6 = f7 = 0.0
    # uniform nodes phi + j*h, j < n_uni: with n_uni = 4*m they are taken as the quarter
    # turns of the first m = n_uni/4, node t + q*m as (t, q) (t outer), whose cosines and sines are
    # those of node t swapped and negated, exactly: one sine and cosine per four nodes
    quarters = n_uni > 0 and n_uni % 4 == 0
    known = n_uniform < 0 and node_sin.shape[0] > 0  # the nodes' sines and cosines given
    cu = su = 0.0
    for k in range(n_gl + n_uni):
        if k < n_gl:
            w = wscale * gl_w[k]
            if known:
                s = node_sin[k] + 0.0
                c = node_cos[k]
            else:
                a = base + scale * gl_x[k]
                s = math.sin(a)
                c = math.cos(a)
        elif quarters:
            w = h
            t, qq = divmod(k - n_gl, 4)
            if qq == 0:
                a = phi + t * h
                cu = math.cos(a)
                su = math.sin(a)
                c, s = cu, su
            elif qq == 1:  # + pi/2
                c, s = -su, cu
            elif qq == 2:  # + pi
                c, s = -cu, -su
            else:  # + 3 pi/2
                c, s = su, -cu
        else:
            a = phi + (k - n_gl) * h
            w = h
            s = math.sin(a)
            c = math.cos(a)
        XL = r * c - ex
        YL = r * s - ey
        dz = sgn * (c0 + r * dtx * s - r * dty * c)
        p = kp * (z0 + dz)  # < 0 at nodes of the gap (see contact_rule): intended
        vx = exd - W * r * s + wL * ey
        vy = eyd + W * r * c - wL * ex
        D = math.sqrt(vx * vx + vy * vy + eps * eps)
        tx = vx / D
        ty = vy / D
        fx = -mu * p * tx
        fy = -mu * p * ty
        srs = sgn * r * s
        src = -sgn * r * c
        f0 += w * fx
        f1 += w * fy
        f2 += w * (-sgn * YL * p)
        f3 += w * (sgn * XL * p)
        f6 += w * (srs * p)
        f7 += w * (src * p)
        if lateral:  # lateral part of the normal load -sgn*p*n_L, n_L = (thyL, -thxL, 1)
            f0 += w * (-sgn * tyL * p)
            f1 += w * (sgn * txL * p)
        if not want_jac:
            continue
        # dp_j = kp*sgn * d(dz)/dq_j
        dp0 = ks * tyL
        dp1 = ks * -txL
        dp2 = ks * YL
        dp3 = ks * -XL
        dp4 = ks * -tyL
        dp5 = ks * txL
        dp6 = ks * (-r * s)
        dp7 = ks * (r * c)
        # d(v/D)/dv = I/D - v v^T / D^3; v depends on q only through wL*ey, -wL*ex
        D3 = D * D * D
        txx = 1.0 / D - vx * vx / D3
        txy = -vx * vy / D3
        tyy = 1.0 / D - vy * vy / D3
        nwL = -wL
        # friction (rows 0, 1) and moments (rows 2, 3, 6, 7), column by column
        _add_col(dfdq, 0, w, -mu * (dp0 * tx + p * (txy * nwL)),
                 -mu * (dp0 * ty + p * (tyy * nwL)), -sgn * (YL * dp0),
                 sgn * (-p + XL * dp0), srs * dp0, src * dp0)
        _add_col(dfdq, 1, w, -mu * (dp1 * tx + p * (txx * wL)),
                 -mu * (dp1 * ty + p * (txy * wL)), -sgn * (-p + YL * dp1),
                 sgn * (XL * dp1), srs * dp1, src * dp1)
        _add_col(dfdq, 2, w, -mu * (dp2 * tx), -mu * (dp2 * ty), -sgn * (YL * dp2),
                 sgn * (XL * dp2), srs * dp2, src * dp2)
        _add_col(dfdq, 3, w, -mu * (dp3 * tx), -mu * (dp3 * ty), -sgn * (YL * dp3),
                 sgn * (XL * dp3), srs * dp3, src * dp3)
        _add_col(dfdq, 4, w, -mu * (dp4 * tx + p * (txy * wL)),
                 -mu * (dp4 * ty + p * (tyy * wL)), -sgn * (YL * dp4),
                 sgn * (p + XL * dp4), srs * dp4, src * dp4)
        _add_col(dfdq, 5, w, -mu * (dp5 * tx + p * (txx * nwL)),
                 -mu * (dp5 * ty + p * (txy * nwL)), -sgn * (p + YL * dp5),
                 sgn * (XL * dp5), srs * dp5, src * dp5)
        _add_col(dfdq, 6, w, -mu * (dp6 * tx), -mu * (dp6 * ty), -sgn * (YL * dp6),
                 sgn * (XL * dp6), srs * dp6, src * dp6)
        _add_col(dfdq, 7, w, -mu * (dp7 * tx), -mu * (dp7 * ty), -sgn * (YL * dp7),
                 sgn * (XL * dp7), srs * dp7, src * dp7)
        if lateral:
            nsg = -sgn
            dfdq[0, 0] += w * (nsg * (tyL * dp0))
            dfdq[0, 1] += w * (nsg * (tyL * dp1))
            dfdq[0, 2] += w * (nsg * (tyL * dp2))
            dfdq[0, 3] += w * (nsg * (p + tyL * dp3))
            dfdq[0, 4] += w * (nsg * (tyL * dp4))
            dfdq[0, 5] += w * (nsg * (tyL * dp5))
            dfdq[0, 6] += w * (nsg * (tyL * dp6))
            dfdq[0, 7] += w * (nsg * (tyL * dp7))
            dfdq[1, 0] += w * (sgn * (txL * dp0))
            dfdq[1, 1] += w * (sgn * (txL * dp1))
            dfdq[1, 2] += w * (sgn * (p + txL * dp2))
            dfdq[1, 3] += w * (sgn * (txL * dp3))
            dfdq[1, 4] += w * (sgn * (txL * dp4))
            dfdq[1, 5] += w * (sgn * (txL * dp5))
            dfdq[1, 6] += w * (sgn * (txL * dp6))
            dfdq[1, 7] += w * (sgn * (txL * dp7))
        # friction against the rates: dv/dqd = (e0 - e4, e1 - e5)
        gx = -mu * p * txx  # d fx / d exd
        gxy = -mu * p * txy  # d fx / d eyd = d fy / d exd
        gy = -mu * p * tyy  # d fy / d eyd
        dfdqd[0, 0] += w * gx
        dfdqd[0, 4] -= w * gx
        dfdqd[0, 1] += w * gxy
        dfdqd[0, 5] -= w * gxy
        dfdqd[1, 0] += w * gxy
        dfdqd[1, 4] -= w * gxy
        dfdqd[1, 1] += w * gy
        dfdqd[1, 5] -= w * gy
    f[0] = f0
    f[1] = f1
    f[2] = f2
    f[3] = f3
    f[4] = 0.0 - f0  # Newton's third law: the HP ring's friction (see above)
    f[5] = 0.0 - f1
    f[6] = f6
    f[7] = f7
    if want_jac:
        for j in range(8):
            dfdq[4, j] = 0.0 - dfdq[0, j]
            dfdq[5, j] = 0.0 - dfdq[1, j]
            dfdqd[4, j] = -dfdqd[0, j]
            dfdqd[5, j] = -dfdqd[1, j]


@njit_noalloc
def _face_any(qe, qde, wL, wH, k_s, z0, mu, r, eps, sgn, lateral, gl_x, gl_w, n_uniform,
              f, dfdq, dfdqd, want_jac, scratch):
    """:func:`_face` with the fixed rule (``n_uniform > 0``) or, for ``n_uniform == 0``, the
    adaptive rule of :mod:`dualrotor_gym.kernels.seal_adaptive` (:func:`_face_adaptive`,
    its nodes in ``scratch``)."""
    if n_uniform > 0:
        _face(qe, qde, wL, wH, k_s, z0, mu, r, eps, sgn, lateral, gl_x, gl_w, n_uniform,
              f, dfdq, dfdqd, want_jac, gl_x[:0], gl_x[:0])
        return
    _face_adaptive(qe, qde, wL, wH, k_s, z0, mu, r, eps, sgn, lateral, gl_x, gl_w, f, dfdq,
                   dfdqd, want_jac, scratch)


@njit_noalloc
def _face_adaptive(qe, qde, wL, wH, k_s, z0, mu, r, eps, sgn, lateral, gl_x, gl_w,
                   f, dfdq, dfdqd, want_jac, scratch):
    """:func:`_face` on the adaptive rule (``gl_x``: the 15 Gauss-Kronrod nodes; ``gl_w``:
    their 15 Kronrod weights, the 15 Gauss weights at the same nodes, then the relative
    tolerance), passed to :func:`_face` as absolute nodes with their sines and cosines,
    built in ``scratch`` (at least ``60 * MAX_INTERVALS + WORK_SIZE`` entries)."""
    m = 15 * MAX_INTERVALS
    nodes, weights = scratch[:m], scratch[m:2 * m]
    node_sin, node_cos = scratch[2 * m:3 * m], scratch[3 * m:4 * m]
    n = adaptive_rule_into(qe, qde, wL, wH, z0, r, eps, sgn, gl_x, gl_w, gl_w[30], nodes,
                           weights, node_sin, node_cos, scratch[4 * m:4 * m + WORK_SIZE])
    _face(qe, qde, wL, wH, k_s, z0, mu, r, eps, sgn, lateral, nodes[:n], weights[:n], -1,
          f, dfdq, dfdqd, want_jac, node_sin[:n], node_cos[:n])


@njit_noalloc
def _add_col(dfdq, j, w, dfx, dfy, m2, m3, m6, m7):
    """Add ``w`` times one node's derivatives with respect to ``q_j`` to column j of dfdq
    (rows 0, 1, 2, 3, 6, 7; rows 4, 5 are formed by :func:`_face`)."""
    dfdq[0, j] += w * dfx
    dfdq[1, j] += w * dfy
    dfdq[2, j] += w * m2
    dfdq[3, j] += w * m3
    dfdq[6, j] += w * m6
    dfdq[7, j] += w * m7


@njit(cache=True)
def _offset_matrix(d, T):
    """Write ``T(d)`` (8x8): per rotor ``x_f = x + d*thy``, ``y_f = y - d*thx``."""
    T[:, :] = 0.0
    for i in range(8):
        T[i, i] = 1.0
    for b in (0, 4):
        T[b, b + 3] = d
        T[b + 1, b + 2] = -d


@njit_noalloc
def _seal_eval(q, qd, wL, wH, k_s, z0, mu, r, eps, face_sign, face_offset, lateral,
               gl_x, gl_w, n_uniform, out, out_k, out_c, want_jac, scratch):
    """Sum the faces; ``out_k = -dF/dq`` and ``out_c = -dF/dqd`` when want_jac.

    ``scratch``: workspace of :data:`SCRATCH_SIZE` entries, or none (size 0) where
    :func:`needs_scratch` is false (one face at offset 0 on the fixed rule).

    One face at offset 0 (the default) has ``T = I``: its load is written directly to
    ``out`` and the Jacobians negated in place, with the results of the general path. There
    every sum of ``T q`` or ``T^T f`` adds exact zeros ``0*x_b`` to ``1*x_a``, starting from
    ``+0.0``: the value ``x_a + 0.0``, which is ``x_a`` except that ``-0.0`` becomes
    ``+0.0``. :func:`_face` does that to ``q, qd`` too, as it matters: ``atan2`` of the face's
    tilt (:func:`_face`) tells ``-0.0`` from ``+0.0``, which would move the quadrature
    nodes by ``pi`` at zero tilt. This path allocates nothing (the nodes are formed in
    :func:`_face`'s loop): ~0.9 us for a Jacobian and ~0.6 us for a load with the
    environments' 8 uniform points over full contact (2-core development machine; 1.1 and
    0.7 us with a sine and cosine per node, 2.2 and 1.0 us through ``T``).
    """
    out[:] = 0.0
    if want_jac:
        out_k[:, :] = 0.0
        out_c[:, :] = 0.0
    if face_sign.shape[0] == 1 and face_offset[0] == 0.0:
        _face_any(q, qd, wL, wH, k_s, z0, mu, r, eps, face_sign[0], lateral, gl_x, gl_w,
                  n_uniform, out, out_k, out_c, want_jac, scratch)
        if want_jac:
            for a in range(8):
                for b in range(8):
                    out_k[a, b] = 0.0 - out_k[a, b]
                    out_c[a, b] = 0.0 - out_c[a, b]
        return
    _seal_eval_faces(q, qd, wL, wH, k_s, z0, mu, r, eps, face_sign, face_offset, lateral,
                     gl_x, gl_w, n_uniform, out, out_k, out_c, want_jac, scratch)


@njit_noalloc
def _seal_eval_faces(q, qd, wL, wH, k_s, z0, mu, r, eps, face_sign, face_offset, lateral,
                     gl_x, gl_w, n_uniform, out, out_k, out_c, want_jac, scratch):
    """:func:`_seal_eval` for any faces, through ``T(d)``; ``out, out_k, out_c`` zeroed;
    ``scratch`` (:data:`SCRATCH_SIZE`): ``T`` and the face's load and Jacobians first."""
    m8 = scratch[:192].reshape((3, 8, 8))
    v8 = scratch[192:216].reshape((3, 8))
    T, fq, fqd = m8[0], m8[1], m8[2]
    qe, qde, f = v8[0], v8[1], v8[2]
    for i in range(face_sign.shape[0]):
        _offset_matrix(face_offset[i], T)
        for a in range(8):
            sq = 0.0
            sqd = 0.0
            for b in range(8):
                sq += T[a, b] * q[b]
                sqd += T[a, b] * qd[b]
            qe[a] = sq
            qde[a] = sqd
        f[:] = 0.0
        fq[:, :] = 0.0
        fqd[:, :] = 0.0
        _face_any(qe, qde, wL, wH, k_s, z0, mu, r, eps, face_sign[i], lateral, gl_x, gl_w,
                  n_uniform, f, fq, fqd, want_jac, scratch[216:])
        # generalised load on the nodes: T^T f; its Jacobian: T^T (df/dq_f) T
        for a in range(8):
            acc = 0.0
            for b in range(8):
                acc += T[b, a] * f[b]
            out[a] += acc
        if want_jac:
            for a in range(8):
                for b in range(8):
                    acck = 0.0
                    accc = 0.0
                    for u in range(8):
                        if T[u, a] == 0.0:
                            continue
                        for v in range(8):
                            acck += T[u, a] * fq[u, v] * T[v, b]
                            accc += T[u, a] * fqd[u, v] * T[v, b]
                    out_k[a, b] -= acck
                    out_c[a, b] -= accc


@njit_noalloc
def needs_scratch(face_sign, face_offset, n_uniform):
    """Whether :func:`_seal_eval` needs its scratch (:data:`SCRATCH_SIZE`): unless the seal
    is one face at offset 0 on the fixed rule (the environments' default)."""
    return not (n_uniform > 0 and face_sign.shape[0] == 1 and face_offset[0] == 0.0)


@njit(cache=True)
def _scratch(face_sign, face_offset, n_uniform, out):
    """The scratch of :func:`_seal_eval`: new where :func:`needs_scratch`, else an empty view
    of ``out`` (nothing allocated)."""
    if needs_scratch(face_sign, face_offset, n_uniform):
        return np.empty(SCRATCH_SIZE)
    return out[:0]


@njit(cache=True)
def seal_load_kernel(q, qd, wL, wH, k_s, z0, mu, r, eps, face_sign, face_offset,
                     lateral, gl_x, gl_w, n_uniform, out):
    """Seal load (8,) into ``out``; see the module docstring for the arguments' meaning.

    q, qd: (8,) float64 (m, rad; m/s, rad/s); wL, wH: spin speeds (rad/s); k_s (N/m);
    z0 = N0/k_s (m); mu (-); r: contact radius (m); eps: velocity regularisation (m/s);
    face_sign, face_offset: (n_faces,) float64 (+-1; m); lateral: bool; gl_x, gl_w:
    Gauss-Legendre nodes and weights on [-1, 1]; n_uniform: points of the full-contact rule
    (or, with ``n_uniform == 0``, the adaptive rule described by gl_x, gl_w: see
    :func:`_face_any`).
    """
    dummy = out[:1].reshape((1, 1))  # never touched (want_jac False): no allocation
    _seal_eval(q, qd, wL, wH, k_s, z0, mu, r, eps, face_sign, face_offset, lateral, gl_x, gl_w,
               n_uniform, out, dummy, dummy, False, _scratch(face_sign, face_offset, n_uniform,
                                                             out))


@njit(cache=True)
def seal_jacobian_kernel(q, qd, wL, wH, k_s, z0, mu, r, eps, face_sign, face_offset,
                         lateral, gl_x, gl_w, n_uniform, out, out_k, out_c):
    """Seal load (8,) into ``out``, ``-dF/dq`` and ``-dF/dqd`` (8x8) into out_k and out_c."""
    _seal_eval(q, qd, wL, wH, k_s, z0, mu, r, eps, face_sign, face_offset, lateral, gl_x, gl_w,
               n_uniform, out, out_k, out_c, True, _scratch(face_sign, face_offset, n_uniform,
                                                            out))
