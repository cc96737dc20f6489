"""Compiled kernels of the Euclidean engine: the two O(n) recurrences of the block
factorisation of the saddle-point matrix (:mod:`manifit.engine._blocks`), which
are sequential and so cannot be vectorised in NumPy (same operations in the same
order as the Python loops there, the reference, so the results are equal bit for
bit); the Reinsch form's ``L D L^T`` solve with one refinement step and the
Bézier controls of :mod:`manifit.engine._direct` (equal to the banded solves of
:class:`~manifit.engine.SplineFactor` to rounding)."""

from __future__ import annotations

import numpy as np
from numba import njit

from ._jit import HELPER as _HELPER, OPT as _OPT

__all__ = []


@njit(**_OPT)
def block_factor(k00, k01, k11, b, c, q, E):
    """Inverses E_i of the block pivots (E[:, 0:3] = e00, e01, e11)."""
    n1 = k00.shape[0]
    d00, d01, d11 = k00[0], k01[0], k11[0]
    det = d00 * d11 - d01 * d01
    e00, e01, e11 = d11 / det, -d01 / det, d00 / det
    E[0, 0], E[0, 1], E[0, 2] = e00, e01, e11
    for i in range(1, n1):
        bi, ci, qi = b[i - 1], c[i - 1], q[i - 1]
        t0 = bi * e00 + qi * e01
        t1 = bi * e01 + qi * e11
        d00 = k00[i] - ci * ci * e11
        d01 = k01[i] - ci * (e01 * bi + e11 * qi)
        d11 = k11[i] - (t0 * bi + t1 * qi)
        det = d00 * d11 - d01 * d01
        e00, e01, e11 = d11 / det, -d01 / det, d00 / det
        E[i, 0], E[i, 1], E[i, 2] = e00, e01, e11


@njit(**_OPT)
def selected_inverse(E, p, S, So):
    """Diagonal blocks S (n+1, 3) and off-diagonal blocks So (n, 4) of K^{-1}
    from the pivots E and the couplings p (n, 4)."""
    n1 = E.shape[0]
    s00, s01, s11 = E[n1 - 1, 0], E[n1 - 1, 1], E[n1 - 1, 2]
    S[n1 - 1, 0], S[n1 - 1, 1], S[n1 - 1, 2] = s00, s01, s11
    for i in range(n1 - 2, -1, -1):
        p00, p01, p10, p11 = p[i, 0], p[i, 1], p[i, 2], p[i, 3]
        a00 = -(p00 * s00 + p01 * s01)
        a01 = -(p00 * s01 + p01 * s11)
        a10 = -(p10 * s00 + p11 * s01)
        a11 = -(p10 * s01 + p11 * s11)
        So[i, 0], So[i, 1], So[i, 2], So[i, 3] = a00, a01, a10, a11
        s00 = E[i, 0] - (a00 * p00 + a01 * p01)
        s01 = E[i, 1] - (a00 * p10 + a01 * p11)
        s11 = E[i, 2] - (a10 * p10 + a11 * p11)
        S[i, 0], S[i, 1], S[i, 2] = s00, s01, s11


@njit(**_OPT)
def controls_from_rows(h, r4, k, out):
    """:func:`manifit.engine._bezier.controls_from_rows` for n > 1: r4, out
    (m, 4, F); the C^1 junctions ``(h_i b^- + h_{i-1} b^+) / (h_{i-1} + h_i)``
    with the operations of ``junction``, the end points kept (one loop over the
    two ends of a segment: the first control at knot k, the last at k + 1)."""
    n = h.shape[0]
    m, F = r4.shape[0], r4.shape[2]
    for i in range(m):
        for c in range(F):
            out[i, 1, c] = r4[i, 1, c]
            out[i, 2, c] = r4[i, 2, c]
        for e in range(2):
            j = k[i] + e                   # the knot of this end
            col = 3 * e                    # its control, and the junction's rows
            if j == e * n:                 # the first knot, the last one
                for c in range(F):
                    out[i, col, c] = r4[i, col, c]
                continue
            kj = 1 if j < 1 else (n - 1 if j > n - 1 else j)       # clip(j, 1, n - 1)
            hl, hr = h[kj - 1], h[kj]
            sm = hl + hr
            a, b = hr / sm, hl / sm
            for c in range(F):
                out[i, col, c] = a * r4[i, 2 * e, c] + b * r4[i, 2 * e + 1, c]


def reinsch_knots(h, d, alpha, beta, kg, kgam, y, g, gam):
    """Knot values ``g`` and second derivatives ``gam`` (zero at both ends) of the
    smoothing spline of `y` (n+1, F) from the Reinsch form: ``A x = Q^T y`` with the
    pentadiagonal ``A = alpha R + beta Q^T diag(d) Q`` (tridiagonal for beta = 0),
    factored ``L D L^T`` without pivoting (A is symmetric positive definite), then
    ``g = y - kg diag(d) Q x`` and ``gam = kgam x``; for smoothing (kg > 0), one
    step of iterative refinement on the saddle-point system ``W g + kg Q x = W y``,
    ``Q^T g = kgam R x`` (solved with the same factors).  `g` is not written for
    interpolation (kg = 0: g = y).  Needs n >= 2.

    Two kernels (the solve, and the refinement that only smoothing runs), so that
    an interpolation compiles the first alone; the workspace is allocated here."""
    n = h.shape[0]
    ih, iD, l1, l2 = np.empty(n), np.empty(n - 1), np.zeros(n - 1), np.zeros(n - 1)
    _reinsch_solve(h, d, alpha, beta, y, gam, ih, iD, l1, l2)
    if kg != 0.0:
        F = y.shape[1]
        _reinsch_refine(h, d, kg, kgam, y, g, gam, ih, iD, l1, l2, np.empty((n + 1, F)),
                        np.empty((n + 1, F)), np.empty((n - 1, F)))


@njit(**_OPT)
def _reinsch_solve(h, d, alpha, beta, y, gam, ih, iD, l1, l2):
    """``gam[1:n] = A^-1 Q^T y``, ``gam[0] = gam[n] = 0``, and the ``L D L^T`` of the
    pentadiagonal ``A = alpha R + beta Q^T diag(d) Q`` (the bands of
    ``_system_bands``): 1/D into iD and the two subdiagonals of L into l1, l2
    (zero-filled); ih <- 1 / h."""
    n = h.shape[0]
    m = n - 1
    F = y.shape[1]
    for i in range(n):
        ih[i] = 1.0 / h[i]
    D1 = 0.0                  # D[j-1], D[j-2], l1[j-1], l2[j-1], l2[j-2]
    D2 = 0.0
    p1 = 0.0
    r1 = 0.0
    r2 = 0.0
    for j in range(m):        # row j of A: inner knot j + 1
        qa = ih[j]
        qc = ih[j + 1]
        qb = -(qa + qc)
        a = alpha * (h[j] + h[j + 1]) / 3.0
        b = alpha * h[j + 1] / 6.0 if j + 1 < m else 0.0
        c = 0.0
        if beta != 0.0:
            a += beta * (qa * qa * d[j] + qb * qb * d[j + 1] + qc * qc * d[j + 2])
            if j + 1 < m:
                qc1 = ih[j + 2]
                b += beta * (qb * qc * d[j + 1] - qc * (qc + qc1) * d[j + 2])
                if j + 2 < m:
                    c = beta * qc * qc1 * d[j + 2]
        a -= p1 * p1 * D1 + r2 * r2 * D2
        ia = 1.0 / a
        iD[j] = ia
        b -= r1 * p1 * D1
        lb = b * ia
        lc = c * ia
        l1[j] = lb
        l2[j] = lc
        D2 = D1
        D1 = a
        p1 = lb
        r2 = r1
        r1 = lc
    x = gam[1:n]                                         # solved in place
    for j in range(m):                                   # x = Q^T y
        for c in range(F):
            x[j, c] = (y[j + 2, c] - y[j + 1, c]) * ih[j + 1] - (y[j + 1, c] - y[j, c]) * ih[j]
    for j in range(1, m):                                # L z = x
        for c in range(F):
            r = x[j, c] - l1[j - 1] * x[j - 1, c]
            if j >= 2:
                r -= l2[j - 2] * x[j - 2, c]
            x[j, c] = r
    for j in range(m - 1, -1, -1):                       # D L^T x = z
        for c in range(F):
            r = x[j, c] * iD[j]
            if j + 1 < m:
                r -= l1[j] * x[j + 1, c]
            if j + 2 < m:
                r -= l2[j] * x[j + 2, c]
            x[j, c] = r
    for c in range(F):
        gam[0, c] = 0.0
        gam[n, c] = 0.0


@njit(**_OPT)
def _reinsch_refine(h, d, kg, kgam, y, g, gam, ih, iD, l1, l2, qx, e, rhs):
    """The smoothing part of :func:`reinsch_knots` after :func:`_reinsch_solve`:
    ``g = y - kg diag(d) Q x``, one step of iterative refinement, ``x *= kgam``
    (x = gam[1:n]); qx, e (n+1, F) and rhs (n-1, F) are workspace.  One kernel:
    the two products by Q in one loop, the substitutions of the correction
    written out (each helper kernel would be compiled, and its code compiled
    again into this one)."""
    n = h.shape[0]
    m = n - 1
    F = y.shape[1]
    x = gam[1:n]
    for it in range(2):
        v = x if it == 0 else rhs
        # qx = Q v (v (n-1, F), qx (n+1, F))
        for c in range(F):
            qx[0, c] = v[0, c] * ih[0]
            qx[n, c] = v[m - 1, c] * ih[n - 1]
        for i in range(1, n):
            u = ih[i - 1] + ih[i]
            for c in range(F):
                r = -v[i - 1, c] * u
                if i >= 2:
                    r += v[i - 2, c] * ih[i - 1]
                if i <= m - 1:
                    r += v[i, c] * ih[i]
                qx[i, c] = r
        if it == 1:
            break
        for i in range(n + 1):
            for c in range(F):
                r = kg * d[i] * qx[i, c]
                g[i, c] = y[i, c] - r
                e[i, c] = (y[i, c] - g[i, c]) - r        # D times the first residual
        # Right-hand side of the correction: Q^T e + (Q^T g - kgam R x).
        for j in range(m):
            for c in range(F):
                qe = (e[j + 2, c] - e[j + 1, c]) * ih[j + 1] - (e[j + 1, c] - e[j, c]) * ih[j]
                qg = (g[j + 2, c] - g[j + 1, c]) * ih[j + 1] - (g[j + 1, c] - g[j, c]) * ih[j]
                rx = (h[j] + h[j + 1]) / 3.0 * x[j, c]
                if j >= 1:
                    rx += h[j] / 6.0 * x[j - 1, c]
                if j + 1 < m:
                    rx += h[j + 1] / 6.0 * x[j + 1, c]
                rhs[j, c] = qe + (qg - kgam * rx)
        for j in range(1, m):                            # L z = rhs
            for c in range(F):
                r = rhs[j, c] - l1[j - 1] * rhs[j - 1, c]
                if j >= 2:
                    r -= l2[j - 2] * rhs[j - 2, c]
                rhs[j, c] = r
        for j in range(m - 1, -1, -1):                   # D L^T rhs = z
            for c in range(F):
                r = rhs[j, c] * iD[j]
                if j + 1 < m:
                    r -= l1[j] * rhs[j + 1, c]
                if j + 2 < m:
                    r -= l2[j] * rhs[j + 2, c]
                rhs[j, c] = r
    for i in range(n + 1):
        for c in range(F):
            g[i, c] += e[i, c] - kg * d[i] * qx[i, c]
    for j in range(m):
        for c in range(F):
            x[j, c] += rhs[j, c]
    if kgam != 1.0:
        for j in range(m):
            for c in range(F):
                x[j, c] *= kgam


@njit(**_OPT)
def controls_from_knots(h, g, gam, X):
    """:func:`manifit.engine._bezier.controls_from_knots` (its formula, with the
    divisions by 3 and 18 as products): the Bézier controls X (2n+2, F) from knot
    values and second derivatives (n+1, F).
    Returns the largest ``|X|`` (NaN if a control is not finite)."""
    n = h.shape[0]
    F = g.shape[1]
    third = 1.0 / 3.0
    r18 = 1.0 / 18.0
    acc = 0.0
    big = 0.0
    for c in range(F):
        X[0, c] = g[0, c]
        X[2 * n + 1, c] = g[n, c]
        acc += (g[0, c] + g[n, c]) * 0.0
        big = max(big, abs(g[0, c]), abs(g[n, c]))
    for k in range(n):
        h2 = h[k] * h[k]
        for c in range(F):
            g0, g1, c0, c1 = g[k, c], g[k + 1, c], gam[k, c], gam[k + 1, c]
            bp = (2.0 * g0 + g1) * third - h2 * (2.0 * c0 + c1) * r18
            bm = (2.0 * g1 + g0) * third - h2 * (c0 + 2.0 * c1) * r18
            X[2 * k + 1, c] = bp
            X[2 * k + 2, c] = bm
            acc += (bp + bm) * 0.0
            big = max(big, abs(bp), abs(bm))
    return big + acc


@njit(**_HELPER)
def _block_solve(E, p, rhs, x):
    """x <- K^-1 rhs from the block L D L^T of :func:`block_factor` (pivot inverses E,
    couplings p = E_i K_{i,i+1} flattened); rhs, x (n+1, 2, F)."""
    n1, F = rhs.shape[0], rhs.shape[2]
    for c in range(F):                                   # L z = rhs, z kept in x
        x[0, 0, c] = rhs[0, 0, c]
        x[0, 1, c] = rhs[0, 1, c]
    for i in range(n1 - 1):
        p00, p01, p10, p11 = p[i, 0], p[i, 1], p[i, 2], p[i, 3]
        for c in range(F):
            z0, z1 = x[i, 0, c], x[i, 1, c]
            x[i + 1, 0, c] = rhs[i + 1, 0, c] - (p00 * z0 + p10 * z1)
            x[i + 1, 1, c] = rhs[i + 1, 1, c] - (p01 * z0 + p11 * z1)
    i = n1 - 1                                           # D L^T x = z
    for c in range(F):
        z0, z1 = x[i, 0, c], x[i, 1, c]
        x[i, 0, c] = E[i, 0] * z0 + E[i, 1] * z1
        x[i, 1, c] = E[i, 1] * z0 + E[i, 2] * z1
    for i in range(n1 - 2, -1, -1):
        p00, p01, p10, p11 = p[i, 0], p[i, 1], p[i, 2], p[i, 3]
        for c in range(F):
            z0, z1 = x[i, 0, c], x[i, 1, c]
            u0 = E[i, 0] * z0 + E[i, 1] * z1
            u1 = E[i, 1] * z0 + E[i, 2] * z1
            x[i, 0, c] = u0 - (p00 * x[i + 1, 0, c] + p01 * x[i + 1, 1, c])
            x[i, 1, c] = u1 - (p10 * x[i + 1, 0, c] + p11 * x[i + 1, 1, c])


@njit(**_OPT)
def score_parts(h, w, alpha, y, refine, rr, comp):
    """The pieces of the GCV and leave-one-out scores of the smoothing spline of `y`
    (n+1, F) for ``0 < lam = 1/alpha < inf``, n >= 2, in one pass over the block
    factorisation of the saddle-point matrix (:mod:`manifit.engine._blocks`):
    ``comp = diag(I - S)`` (the operations of ``hat_parts``: equal bit for bit) and
    ``rr_i = sum_c r_ic^2``, the residuals ``r = W^-1 Q eta`` from the block solve
    of ``K (g, eta) = (W y, 0)`` with `refine` steps of iterative refinement (F = 0:
    `comp` only).  Returns False where a pivot left floating-point range."""
    n = h.shape[0]
    n1 = n + 1
    F = y.shape[1]
    inv = np.empty(n)
    for i in range(n):
        inv[i] = 1.0 / h[i]
    k01, k11 = np.zeros(n1), np.full(n1, -1.0)
    for i in range(1, n):
        k01[i] = -(inv[i - 1] + inv[i])
        k11[i] = -alpha * (h[i - 1] + h[i]) / 3.0
    b, c = inv.copy(), inv.copy()
    q = np.empty(n)
    for i in range(n):
        q[i] = -alpha * h[i] / 6.0
    c[0] = q[0] = 0.0                                    # the end rows
    b[n - 1] = q[n - 1] = 0.0
    E = np.empty((n1, 3))
    block_factor(w, k01, k11, b, c, q, E)
    for i in range(n1):
        if not (np.isfinite(E[i, 0]) and np.isfinite(E[i, 1]) and np.isfinite(E[i, 2])):
            return False
    p = np.empty((n, 4))                                 # _couplings
    for i in range(n):
        e00, e01, e11 = E[i, 0], E[i, 1], E[i, 2]
        p[i, 0] = e01 * c[i]
        p[i, 1] = e00 * b[i] + e01 * q[i]
        p[i, 2] = e11 * c[i]
        p[i, 3] = e01 * b[i] + e11 * q[i]
    S = np.empty((n1, 3))
    So = np.empty((n, 4))
    selected_inverse(E, p, S, So)
    for i in range(n1):                                  # hat_parts' complement
        v = k01[i] * S[i, 1]
        if i >= 1:
            v += c[i - 1] * So[i - 1, 2]
        if i < n:
            v += b[i] * So[i, 1]
        comp[i] = v
    if F == 0:
        return True
    rhs = np.zeros((n1, 2, F))
    for i in range(n1):
        for f in range(F):
            rhs[i, 0, f] = w[i] * y[i, f]
    x = np.empty((n1, 2, F))
    _block_solve(E, p, rhs, x)
    res = np.empty((n1, 2, F))
    dx = np.empty((n1, 2, F))
    for _ in range(refine):
        for i in range(n1):                              # res = rhs - K x
            for f in range(F):
                g0, e0 = x[i, 0, f], x[i, 1, f]
                rg = w[i] * g0 + k01[i] * e0
                re = k01[i] * g0 + k11[i] * e0
                if i >= 1:
                    rg += c[i - 1] * x[i - 1, 1, f]
                    re += b[i - 1] * x[i - 1, 0, f] + q[i - 1] * x[i - 1, 1, f]
                if i < n:
                    rg += b[i] * x[i + 1, 1, f]
                    re += c[i] * x[i + 1, 0, f] + q[i] * x[i + 1, 1, f]
                res[i, 0, f] = rhs[i, 0, f] - rg
                res[i, 1, f] = -re
        _block_solve(E, p, res, dx)
        for i in range(n1):
            for f in range(F):
                x[i, 0, f] += dx[i, 0, f]
                x[i, 1, f] += dx[i, 1, f]
    for i in range(n1):
        s = 0.0
        for f in range(F):
            v = k01[i] * x[i, 1, f]
            if i >= 1:
                v += c[i - 1] * x[i - 1, 1, f]
            if i < n:
                v += b[i] * x[i + 1, 1, f]
            r = v / w[i]
            s += r * r
        rr[i] = s
    return True
