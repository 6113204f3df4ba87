"""Adaptive Gauss-Kronrod rule for one seal face's contact arc (private numba kernels).

Used by :mod:`dualrotor_gym.kernels.seal` when the seal's quadrature is ``"adaptive"``
(``SealParams.quadrature``). The rule is built for the state at hand and then handed to the
same per-node loop as the fixed rule, as absolute nodes (rad) and weights (rad).

Why a fixed rule is not enough. The friction direction ``v/|v|`` has, with
``v(a) = u + W*r_s*(-sin a, cos a)`` (``u`` the uniform sliding ``(ex' + wL*ey, ey' - wL*ex)``),
its complex singularities at distance ``acosh(X)`` from the real axis,
``X = (|u|^2 + (W r_s)^2 + eps_v^2) / (2 |u| |W| r_s)``. When ``|u|`` approaches ``|W|*r_s``
(lateral sliding comparable to the spin sliding: near ``wL == wH``), ``X -> 1`` and ``v/|v|``
turns by nearly pi over an angle of about ``max(||u| - |W| r_s|, eps_v) / (|W| r_s)`` around
``a* = atan2(sign(W)*ux, -sign(W)*uy)``, where ``|v|`` is least (there the relative sliding
reverses direction: the stick-slip point). Any fixed rule then loses accuracy (up to ~10% of the
friction force with the default points).

The rule. The contact set (closed form: the arc ``|a - phi| <= acos(-m/R)`` or the whole circle
starting at ``a*``) is split at ``a*`` when ``a*`` lies inside it; then globally adaptive
Gauss-Kronrod (7-point Gauss, 15-point Kronrod, as QUADPACK's QK15) bisects the interval of
largest error estimate until the sum of the estimates ``max_i |K15_i - G7_i|`` over the
components ``g = (pz*vx/|v|, pz*vy/|v|, pz, pz*cos a, pz*sin a)`` (``pz`` the compression
``z0 + normal*dz >= 0``, to which every load term is proportional through smooth factors) is at
most ``rtol`` times ``int pz da`` (closed form), or :data:`MAX_INTERVALS` intervals are in use.
The nodes returned are the K15 nodes of the final intervals: their error is far below the
``|K15 - G7|`` estimate for the smooth pieces (QUADPACK's observation), so the returned rule is
more accurate than ``rtol``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dualrotor_gym.kernels._jit import njit_noalloc

#: Most intervals the adaptive rule uses per face (nodes: 15 per interval).
MAX_INTERVALS = 400
#: entries of :func:`adaptive_rule_into`'s work array
WORK_SIZE = 3 * MAX_INTERVALS + 12 + 15
_TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _sample(s, c, ex, ey, dtx, dty, c0, z0, sgn, r, W, ux, uy, eps, g):
    """The five integrand components of the error estimate into g, at the angle whose sine
    and cosine are ``s, c``."""
    pz = z0 + sgn * (c0 + r * dtx * s - r * dty * c)
    vx = ux - W * r * s
    vy = uy + W * r * c
    d = math.sqrt(vx * vx + vy * vy + eps * eps)
    g[0] = pz * vx / d
    g[1] = pz * vy / d
    g[2] = pz
    g[3] = pz * c
    g[4] = pz * s


@njit(cache=True)
def _gk15_error(lo, hi, geo, gk_x, gk_w, g, kk, gg, sn, cs):
    """``max_i |K15_i - G7_i|`` of the components over [lo, hi]; geo holds the state. The
    sines and cosines of the 15 nodes ``mid + half*gk_x`` go into ``sn, cs`` (15,)."""
    half = 0.5 * (hi - lo)
    mid = 0.5 * (hi + lo)
    kk[:] = 0.0
    gg[:] = 0.0
    for k in range(15):
        a = mid + half * gk_x[k]
        sk = math.sin(a)
        ck = math.cos(a)
        sn[k] = sk
        cs[k] = ck
        _sample(sk, ck, geo[0], geo[1], geo[2], geo[3], geo[4], geo[5],
                geo[6], geo[7], geo[8], geo[9], geo[10], geo[11], g)
        for i in range(5):
            kk[i] += gk_w[k] * g[i]
            gg[i] += gk_w[15 + k] * g[i]
    err = 0.0
    for i in range(5):
        err = max(err, abs(half * (kk[i] - gg[i])))
    return err


@njit(cache=True)
def adaptive_rule(qe, qde, wL, wH, z0, r, eps, sgn, gk_x, gk_w, rtol, nodes, weights):
    """Write the adaptive rule of one face (face coordinates ``qe, qde``) into nodes and
    weights (rad; length ``15*MAX_INTERVALS``); return the number of nodes (0: no contact).

    gk_x: the 15 Kronrod nodes on [-1, 1]; gk_w: their 15 Kronrod weights, then the 7-point
    Gauss weights at the same nodes (0 at the Kronrod-only ones). The geometry is that of
    ``kernels.seal._face`` (same formulas for ``m``, ``R``, ``phi``).
    """
    trig = np.empty((2, nodes.shape[0]))
    return adaptive_rule_into(qe, qde, wL, wH, z0, r, eps, sgn, gk_x, gk_w, rtol, nodes,
                              weights, trig[0], trig[1], np.empty(WORK_SIZE))


@njit_noalloc
def adaptive_rule_into(qe, qde, wL, wH, z0, r, eps, sgn, gk_x, gk_w, rtol, nodes, weights,
                       node_sin, node_cos, work):
    """:func:`adaptive_rule` in the workspace ``work`` (:data:`WORK_SIZE` entries), with
    the sines and cosines of the nodes into ``node_sin, node_cos`` (length
    ``15*MAX_INTERVALS``): those of the error estimates' samples, which are the final
    intervals' nodes, so that :func:`dualrotor_gym.kernels.seal._face` need not form them
    again (``math.sin``/``math.cos`` of the same float: the same bits). Interval ``i``'s
    samples sit at ``15*i`` (its slot), the order of the nodes written at the end."""
    ex = qe[0] - qe[4]
    ey = qe[1] - qe[5]
    dtx = qe[2] - qe[6]
    dty = qe[3] - qe[7]
    c0 = -qe[2] * ey + qe[3] * ex
    W = wL - wH
    ux = (qde[0] - qde[4]) + wL * ey
    uy = (qde[1] - qde[5]) - wL * ex
    bs = sgn * r * dtx
    bc = -sgn * r * dty
    R = math.hypot(bs, bc)
    phi = math.atan2(bs, bc)
    m = z0 + sgn * c0
    if m <= -R:
        return 0
    lo = work[:MAX_INTERVALS]
    hi = work[MAX_INTERVALS:2 * MAX_INTERVALS]
    err = work[2 * MAX_INTERVALS:3 * MAX_INTERVALS]
    # the stick-slip point: least |v|, where (-sin a, cos a) = -sign(W) u/|u|
    has_star = W != 0.0 and (ux != 0.0 or uy != 0.0)
    sw = 1.0 if W > 0.0 else -1.0
    a_star = math.atan2(sw * ux, -sw * uy) if has_star else phi
    if m >= R:  # full contact: the whole circle, from the stick-slip point
        lo[0] = a_star
        hi[0] = a_star + _TWO_PI
        n = 1
        total_pz = _TWO_PI * m
    else:
        beta = math.acos(-m / R)
        total_pz = 2.0 * (m * beta + R * math.sin(beta))
        # a_star moved into [phi - pi, phi + pi)
        rel = (a_star - phi + math.pi) % _TWO_PI - math.pi
        if has_star and -beta < rel < beta:
            lo[0], hi[0] = phi - beta, phi + rel
            lo[1], hi[1] = phi + rel, phi + beta
            n = 2
        else:
            lo[0], hi[0] = phi - beta, phi + beta
            n = 1
    o = 3 * MAX_INTERVALS
    geo = work[o:o + 12]
    geo[0], geo[1], geo[2], geo[3], geo[4], geo[5] = ex, ey, dtx, dty, c0, z0
    geo[6], geo[7], geo[8], geo[9], geo[10], geo[11] = sgn, r, W, ux, uy, eps
    g = work[o + 12:o + 17]
    kk = work[o + 17:o + 22]
    gg = work[o + 22:o + 27]
    for i in range(n):
        err[i] = _gk15_error(lo[i], hi[i], geo, gk_x, gk_w, g, kk, gg,
                             node_sin[15 * i:15 * i + 15], node_cos[15 * i:15 * i + 15])
    tol = rtol * total_pz
    while n < MAX_INTERVALS:
        total = 0.0
        worst = 0
        for i in range(n):
            total += err[i]
            if err[i] > err[worst]:
                worst = i
        if total <= tol:
            break
        a0, a1 = lo[worst], hi[worst]
        am = 0.5 * (a0 + a1)
        hi[worst] = am
        lo[n], hi[n] = am, a1
        err[worst] = _gk15_error(a0, am, geo, gk_x, gk_w, g, kk, gg,
                                 node_sin[15 * worst:15 * worst + 15],
                                 node_cos[15 * worst:15 * worst + 15])
        err[n] = _gk15_error(am, a1, geo, gk_x, gk_w, g, kk, gg, node_sin[15 * n:15 * n + 15],
                             node_cos[15 * n:15 * n + 15])
        n += 1
    j = 0
    for i in range(n):
        half = 0.5 * (hi[i] - lo[i])
        mid = 0.5 * (hi[i] + lo[i])
        for k in range(15):
            nodes[j] = mid + half * gk_x[k]
            weights[j] = half * gk_w[k]
            j += 1
    return j
