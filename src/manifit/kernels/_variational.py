r"""Compiled linearisation of ``method="variational"`` on spheres and unit quaternions.

The discrete objective of :mod:`manifit.methods._variational_lm` is a sum of
squared tangent vectors: the data residuals :math:`\sqrt{w_i}\log_{y_i} p_i` and,
on every segment, scaled geodesic second differences of De Casteljau points of the
segment's cubic Bézier curve.  Each Gauss–Newton iteration needs those residuals,
their derivatives with respect to the unknowns of the two knots a segment touches
(the knot point :math:`p` and the inner control point :math:`r`, along orthonormal
tangent bases), and the block-tridiagonal normal equations :math:`J^T J`,
:math:`J^T r`.  :func:`kernels_for` computes them in one pass over the segments
(and one over the data), the derivatives as Jacobian matrices (ambient coordinates
x directions) pushed through the closed-form differentials of the sphere's
geodesic and logarithm:

* geodesic (slerp) :math:`x = \alpha a + \beta b`,
  :math:`\alpha = \sin((1-\tau)\theta)/\sin\theta`,
  :math:`\beta = \sin(\tau\theta)/\sin\theta`,
  :math:`dx = \alpha\,da + \beta\,db + (\alpha' a + \beta' b)\,d\theta`;
* logarithm :math:`v = F(\theta)\,w`, :math:`w = x - \langle c, x\rangle c`,
  :math:`F = \theta/\sin\theta`, :math:`dv = F\,dw + F'(\theta)\,d\theta\,w`;

with :math:`\theta = 2\operatorname{atan2}(|a - b|, |a + b|)` and
:math:`d\theta = 2\,u\cdot(da - db)/|a + b|`, :math:`u = (a - b)/|a - b|`, accurate at
small angles (Taylor polynomials of the coefficients below 1e-3).  The residual
derivative is projected on the tangent space at the stencil centre (the covariant
derivative of the ambient metric), so the gradient :math:`J^T r` is exact.  With no
directions (``jac`` false) the same pass returns the energies alone.

One formula serves every layout: :func:`kernels_for` specialises it to the sphere
:math:`S^{P-1}` (``flip`` false) or to the unit quaternions (``flip`` true: the
geodesic and the logarithm towards the representative :math:`\pm q` nearer to the
base point; SO(3) is the quaternions with the metric scaled by 8), with the ambient
size `P` and the flip as closure constants; each specialisation is compiled once
and cached.  The NumPy path (:class:`manifit.methods._variational_lm.Problem`) is
the reference.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import numpy as np
from numba import njit

from ._jit import HELPER, OPT, specialise

__all__ = ["kernels_for"]

_INL: dict[str, Any] = dict(OPT, inline="always")
# Below this angle the coefficient functions use their Taylor polynomials
# (truncation error below theta^6 relative).
_SMALL = 1e-3


@njit(**_INL)
def _coefs(tau, th, cth, sth):
    """``(alpha, beta, alpha', beta')`` of the geodesic ``alpha a + beta b`` at `tau`:
    ``alpha = sin((1 - tau) th) / sin th``, ``beta = sin(tau th) / sin th`` and their
    derivatives in `th` (from ``sin(tau th)``, ``cos(tau th)`` only)."""
    if th < _SMALL:
        t2 = th * th
        k = 1.0 - tau
        k2 = k * k
        c2 = (1.0 - k2) / 6.0
        c4 = (7.0 - 10.0 * k2 + 3.0 * k2 * k2) / 360.0
        al, dal = k * (1.0 + t2 * (c2 + t2 * c4)), k * th * (2.0 * c2 + 4.0 * t2 * c4)
        k2 = tau * tau
        c2 = (1.0 - k2) / 6.0
        c4 = (7.0 - 10.0 * k2 + 3.0 * k2 * k2) / 360.0
        be, dbe = tau * (1.0 + t2 * (c2 + t2 * c4)), tau * th * (2.0 * c2 + 4.0 * t2 * c4)
        return al, be, dal, dbe
    st = math.sin(tau * th)
    ct = math.cos(tau * th)
    s1 = sth * ct - cth * st                  # sin((1 - tau) th)
    c1 = cth * ct + sth * st                  # cos((1 - tau) th)
    al = s1 / sth
    be = st / sth
    return al, be, ((1.0 - tau) * c1 - al * cth) / sth, (tau * ct - be * cth) / sth


@njit(**_INL)
def _theta_d(th, cth, sth):
    """``(th / sin th, its derivative in th)``."""
    if th < _SMALL:
        t2 = th * th
        return (1.0 + t2 * (1.0 / 6.0 + t2 * (7.0 / 360.0)),
                th * (1.0 / 3.0 + t2 * (7.0 / 90.0)))
    return th / sth, (sth - th * cth) / (sth * sth)


# ----------------------------------------------------------- per-point maps
# The sphere S^(P-1) (fl False) or the unit quaternions (fl True); P and fl are
# constants of the calling kernel, and the maps are inlined into it.
@njit(**_INL)
def _pair(a, b, Ja, Jb, k0, k1, st, dth, P, fl):
    """The geodesic from `a` to `b` up to its time: ``st = (sign, th, cos th,
    sin th)`` (sign -1 where the quaternions' nearer representative is -b) and,
    for the columns ``k0 <= k < k1``, ``dth[k]``, the derivative of th."""
    sg = 1.0
    if fl:
        dot = 0.0
        for e in range(P):
            dot += a[e] * b[e]
        if dot < 0.0:
            sg = -1.0
    nd = 0.0
    ns = 0.0
    for e in range(P):
        dd = a[e] - sg * b[e]
        ss = a[e] + sg * b[e]
        nd += dd * dd
        ns += ss * ss
    nd2 = nd
    ns2 = ns
    nd = math.sqrt(nd)
    ns = math.sqrt(ns)
    st[0] = sg
    st[1] = 2.0 * math.atan2(nd, ns)
    st[2] = 0.25 * (ns2 - nd2)                 # cos th = cos^2(th/2) - sin^2(th/2)
    st[3] = 0.5 * nd * ns                      # sin th
    f = 0.0 if nd == 0.0 else 2.0 / (nd * ns)
    for k in range(k0, k1):
        acc = 0.0
        for e in range(P):
            acc += (a[e] - sg * b[e]) * (Ja[e, k] - sg * Jb[e, k])
        dth[k] = f * acc


@njit(**_INL)
def _along(a, b, Ja, Jb, tau, st, dth, k0, k1, x, Jx, P):
    """x = the geodesic of :func:`_pair` at `tau`, Jx its Jacobian (columns k0..k1)."""
    sg = st[0]
    al, be, dal, dbe = _coefs(tau, st[1], st[2], st[3])
    sb = sg * be
    sdb = sg * dbe
    for e in range(P):
        x[e] = al * a[e] + sb * b[e]
    for k in range(k0, k1):
        dk = dth[k]
        for e in range(P):
            Jx[e, k] = al * Ja[e, k] + sb * Jb[e, k] + (dal * a[e] + sdb * b[e]) * dk


@njit(**_INL)
def _geo(a, b, Ja, Jb, tau, x, Jx, k0, k1, st, dth, P, fl):
    """x = geodesic(a, b, tau) and its Jacobian (columns k0..k1)."""
    _pair(a, b, Ja, Jb, k0, k1, st, dth, P, fl)
    _along(a, b, Ja, Jb, tau, st, dth, k0, k1, x, Jx, P)


@njit(**_INL)
def _logj(c, x, Jc, Jx, cf, v, Jv, nc, tmp, P, fl):
    """v += cf log_c(x), Jv += cf times its Jacobian from Jc, Jx (P x nc); the
    value computed as the NumPy sphere log does; `tmp` >= 2P."""
    sg = 1.0
    if fl:
        dot = 0.0
        for e in range(P):
            dot += c[e] * x[e]
        if dot < 0.0:
            sg = -1.0
    nd = 0.0
    ns = 0.0
    cd = 0.0
    for e in range(P):
        xe = sg * x[e]
        dd = xe - c[e]
        ss = xe + c[e]
        tmp[e] = dd
        nd += dd * dd
        ns += ss * ss
        cd += c[e] * dd
    cth = 0.25 * (ns - nd)
    nd = math.sqrt(nd)
    ns = math.sqrt(ns)
    th = 2.0 * math.atan2(nd, ns)
    nw = 0.0
    for e in range(P):
        we = tmp[e] - cd * c[e]
        tmp[P + e] = we
        nw += we * we
    nw = math.sqrt(nw)
    g = 0.0 if nw == 0.0 else th / nw
    for e in range(P):
        v[e] += cf * g * tmp[P + e]
    if nc == 0:
        return
    F, dF = _theta_d(th, cth, 0.5 * nd * ns)
    cx = 1.0 + cd                                  # <c, x'>
    f = 0.0 if nd == 0.0 else 2.0 / (nd * ns)
    for k in range(nc):
        dcx = 0.0
        dth = 0.0
        for e in range(P):
            dxe = sg * Jx[e, k]
            dcx += Jc[e, k] * sg * x[e] + c[e] * dxe
            dth += tmp[e] * (dxe - Jc[e, k])
        dth *= f * dF
        for e in range(P):
            dw = sg * Jx[e, k] - dcx * c[e] - cx * Jc[e, k]
            Jv[e, k] += cf * (F * dw + dth * tmp[P + e])



# ------------------------------------------------------------------ specialisation
# The templates below use the free names P (entries of a point), fl (quaternion
# signs), d (= P - 1), SEGMENT and ROUGH, given per layout as constants
# (:func:`manifit.kernels._jit.specialise`).
# (declared for the type checker only: no value at run time)
P: int
fl: bool
d: int
SEGMENT: Any
ROUGH: Any



def _segment(p, r, Ep, Er, B, n, ratio, taus, cen, nbr, coef, scale, fixed, jac, j,
            DL, U, DR, gL, gR, rough, C, JC, L1, JL1, L2, JL2, X, JX, S, JS, Mloc, gloc,
            st, dth, tmp, rng):
    """The energy and (with `jac`) the blocks of segment-batch pair ``j = i B + b``.

    Directions: free ``[p_i, r_i, p_i+1, r_i+1]`` (d each), fixed ``[r_i, r_i+1]``.
    Every buffer row holds the derivative in the columns of its range ``rng``
    only (the others stay zero): row q of `JC` depends on the knots its control
    point comes from, and so on down the De Casteljau levels.
    """
    i = j // B
    b = j - i * B
    s = d if fixed else 2 * d
    nc = 2 * s if jac else 0
    i0 = i * B + b
    i1 = i0 + B
    for e in range(P):
        C[0, e] = p[i0, e]
        C[1, e] = r[i0, e]
        C[3, e] = p[i1, e]
    if nc:
        cr0 = 0 if fixed else d
        cr1 = d if fixed else 3 * d
        for a in range(d):
            for e in range(P):
                if not fixed:
                    JC[0, e, a] = Ep[i0, a, e]
                    JC[3, e, 2 * d + a] = Ep[i1, a, e]
                    JC[4, e, 2 * d + a] = Ep[i1, a, e]       # p_i+1, for c2
                JC[1, e, cr0 + a] = Er[i0, a, e]
                JC[5, e, cr1 + a] = Er[i1, a, e]             # r_i+1, for c2
    # c2 = b_{i+1}^- on the geodesic from p_{i+1} through r_{i+1} (r_n at the end)
    k0, k1 = rng[2, 0], rng[2, 1] if nc else 0
    if i + 1 < n:
        for e in range(P):
            C[4, e] = p[i1, e]
            C[5, e] = r[i1, e]
        _geo(C[4], C[5], JC[4], JC[5], -ratio[i], C[2], JC[2], k0, k1, st[0], dth[0], P, fl)
    else:
        for e in range(P):
            C[2, e] = r[i1, e]
            for k in range(k0, k1):
                JC[2, e, k] = JC[5, e, k]
    for e in range(P):
        X[0, e] = C[0, e]
        X[1, e] = C[3, e]
        for k in range(nc):
            JX[0, e, k] = JC[0, e, k]
            JX[1, e, k] = JC[3, e, k]
    # De Casteljau: the first level's geodesics are the same at every tau
    for q in range(3):
        _pair(C[q], C[q + 1], JC[q], JC[q + 1], rng[3 + q, 0], rng[3 + q, 1] if nc else 0,
              st[1 + q], dth[1 + q], P, fl)
    for m in range(taus.size):
        tau = taus[m]
        for q in range(3):
            _along(C[q], C[q + 1], JC[q], JC[q + 1], tau, st[1 + q], dth[1 + q],
                   rng[3 + q, 0], rng[3 + q, 1] if nc else 0, L1[q], JL1[q], P)
        for q in range(2):
            _geo(L1[q], L1[q + 1], JL1[q], JL1[q + 1], tau, L2[q], JL2[q],
                 rng[6 + q, 0], rng[6 + q, 1] if nc else 0, st[4], dth[4], P, fl)
        _geo(L2[0], L2[1], JL2[0], JL2[1], tau, X[m + 2], JX[m + 2], 0, nc, st[4], dth[4],
             P, fl)
    ROUGH(X, JX, cen, nbr, coef, scale, i, j, nc, s, S, JS, Mloc, gloc, tmp, rough,
          gL, gR, DL, DR, U)

def _roughness(X, JX, cen, nbr, coef, scale, i, j, nc, s, S, JS, Mloc, gloc, tmp, rough,
               gL, gR, DL, DR, U):
    """The roughness of segment-batch pair `j` from its De Casteljau points `X`
    (second differences ``S`` at the rule's nodes, scaled, and their derivatives
    ``JS`` along the `nc` directions), and its Gauss–Newton blocks and gradient."""
    en = 0.0
    for k in range(nc):
        gloc[k] = 0.0
        for l in range(nc):
            Mloc[k, l] = 0.0
    for q in range(cen.size):
        c = cen[q]
        for e in range(P):
            S[e] = 0.0
            for k in range(nc):
                JS[e, k] = 0.0
        for m in range(nbr.shape[1]):
            _logj(X[c], X[nbr[q, m]], JX[c], JX[nbr[q, m]], coef[m], S, JS, nc, tmp, P, fl)
        sc = scale[q, i]
        for e in range(P):
            S[e] *= sc
            en += S[e] * S[e]
        for k in range(nc):
            pk = 0.0
            for e in range(P):
                pk += X[c, e] * JS[e, k]
            for e in range(P):
                JS[e, k] = sc * (JS[e, k] - pk * X[c, e])
        for k in range(nc):
            acc = 0.0
            for e in range(P):
                acc += JS[e, k] * S[e]
            gloc[k] += acc
            for l in range(k, nc):
                acc = 0.0
                for e in range(P):
                    acc += JS[e, k] * JS[e, l]
                Mloc[k, l] += acc
    rough[j] = en
    if nc:
        for k in range(s):
            gL[j, k] = gloc[k]
            gR[j, k] = gloc[s + k]
            for l in range(s):
                DL[j, k, l] = Mloc[min(k, l), max(k, l)]
                DR[j, k, l] = Mloc[s + min(k, l), s + max(k, l)]
                U[j, k, l] = Mloc[k, s + l]


def _segments(p, r, Ep, Er, B, n, ratio, taus, cen, nbr, coef, scale, fixed, jac,
              DL, U, DR, gL, gR, rough, lo, hi):
    nc = max(1, (2 * d if fixed else 4 * d) if jac else 0)
    K = taus.size + 2
    # the column ranges: rows 0-2 the controls c0, c1, c2, rows 3-5 the first
    # De Casteljau level (c0-c1, c1-c2, c2-c3), rows 6-7 the second
    rng = np.zeros((8, 2), dtype=np.int64)
    if fixed:
        lo_c = (0, 0, d, 0, 0, d, 0, 0)
        hi_c = (0, d, 2 * d, d, 2 * d, 2 * d, 2 * d, 2 * d)
    else:
        lo_c = (0, d, 2 * d, 0, d, 2 * d, 0, d)
        hi_c = (d, 2 * d, 4 * d, 2 * d, 4 * d, 4 * d, 4 * d, 4 * d)
    for q in range(8):
        rng[q, 0] = lo_c[q]
        rng[q, 1] = hi_c[q]
    C = np.zeros((6, P))
    JC = np.zeros((6, P, nc))
    L1 = np.zeros((3, P))
    JL1 = np.zeros((3, P, nc))
    L2 = np.zeros((2, P))
    JL2 = np.zeros((2, P, nc))
    X = np.zeros((K, P))
    JX = np.zeros((K, P, nc))
    S = np.zeros(P)
    JS = np.zeros((P, nc))
    Mloc = np.zeros((nc, nc))
    gloc = np.zeros(nc)
    st = np.zeros((5, 4))
    dth = np.zeros((5, nc))
    tmp = np.zeros(2 * P)
    for j in range(lo, hi):
        SEGMENT(p, r, Ep, Er, B, n, ratio, taus, cen, nbr, coef, scale, fixed, jac, j,
                DL, U, DR, gL, gR, rough, C, JC, L1, JL1, L2, JL2, X, JX, S, JS, Mloc,
                gloc, st, dth, tmp, rng)

def _data(y, p, Ep, w, B, jac, D, g, en, lo, hi):
    """Data residuals ``sqrt(w_i) log_{y_i}(p_i)`` of the pairs ``lo <= j < hi``:
    energies `en` (N B) and, with `jac`, the blocks `D` (N B, d, d) and gradients
    `g` (N B, d) of the p directions."""
    nc = d if jac else 0
    Jc = np.zeros((P, max(nc, 1)))
    Jx = np.empty((P, max(nc, 1)))
    v = np.empty(P)
    Jv = np.empty((P, max(nc, 1)))
    tmp = np.empty(2 * P)
    for j in range(lo, hi):
        wi = w[j // B]
        v[:] = 0.0
        Jv[:] = 0.0
        for a in range(nc):
            for e in range(P):
                Jx[e, a] = Ep[j, a, e]
        _logj(y[j], p[j], Jc, Jx, 1.0, v, Jv, nc, tmp, P, fl)
        acc = 0.0
        for e in range(P):
            acc += v[e] * v[e]
        en[j] = wi * acc
        for k in range(nc):
            acc = 0.0
            for e in range(P):
                acc += Jv[e, k] * v[e]
            g[j, k] = wi * acc
            for l in range(nc):
                acc = 0.0
                for e in range(P):
                    acc += Jv[e, k] * Jv[e, l]
                D[j, k, l] = wi * acc

def _bases(x, E, lo, hi):
    """Orthonormal bases E (N, d, P) of the tangent spaces at the unit vectors x
    (N, P), rows ``lo <= j < hi``: the columns but one of the Householder
    reflection taking x to -+e_k, k the largest entry of x."""
    for j in range(lo, hi):
        k = 0
        big = abs(x[j, 0])
        for e in range(1, P):
            if abs(x[j, e]) > big:
                big = abs(x[j, e])
                k = e
        sgn = 1.0 if x[j, k] >= 0.0 else -1.0
        nv = 0.0
        for e in range(P):
            ve = x[j, e] + (sgn if e == k else 0.0)
            nv += ve * ve
        f = 2.0 / nv
        a = 0
        for col in range(P):
            if col == k:
                continue
            vc = x[j, col]
            for e in range(P):
                ve = x[j, e] + (sgn if e == k else 0.0)
                E[j, a, e] = (1.0 if e == col else 0.0) - f * ve * vc
            a += 1


@lru_cache(maxsize=None)
def kernels_for(P, flip):
    """``(segments, data, bases)`` for the sphere S^(P-1) (`flip` False) or the
    unit quaternions (`flip` True, ``P = 4``).

    ``segments(p, r, Ep, Er, B, n, ratio, taus, cen, nbr, coef, scale, fixed, jac,
    DL, U, DR, gL, gR, rough, lo, hi)`` fills, for the segment-batch pairs
    ``j = i B + b`` with ``lo <= j < hi``,
    the roughness energy ``rough[j]`` and (with `jac`) the Gauss–Newton blocks of
    the segment: ``DL[j]`` (knot i with itself), ``U[j]`` (knot i with i + 1),
    ``DR[j]`` (knot i + 1) and the gradient parts ``gL[j]``, ``gR[j]``; directions
    ``[p_i, r_i]`` then ``[p_i+1, r_i+1]`` along the bases `Ep`, `Er` (``fixed``:
    ``r`` only).  ``data(y, p, Ep, w, B, jac, D, g, e, lo, hi)`` does the
    same for the data residuals (the ``p`` directions).  ``bases(x, E, lo, hi)``:
    orthonormal bases of the tangent spaces (Householder).  Each covers the rows
    ``lo <= j < hi``: :func:`manifit.kernels.in_ranges` runs a large pass in
    ranges on threads (the kernels release the GIL).
    """
    P, fl = int(P), bool(flip)
    name = f"quat{P}" if fl else f"sphere{P}"
    consts = dict(P=P, fl=fl, d=P - 1)
    rough = specialise(_roughness, name, HELPER, **consts)
    seg = specialise(_segment, name, HELPER, ROUGH=rough, **consts)
    # serial loops over a range of rows, run on threads by the caller
    # (:func:`manifit.kernels.in_ranges`): numba's parallel loops would compile
    # each kernel's body a second time, for a third of its compile time
    return (specialise(_segments, name, OPT, SEGMENT=seg, **consts),
            specialise(_data, name, OPT, **consts),
            specialise(_bases, name, OPT, **consts))
