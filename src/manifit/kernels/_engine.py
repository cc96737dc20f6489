"""Compiled kernels of the Euclidean engine: the two O(n) recurrences of the block
factorisation of the saddle-point matrix (:mod:`manifit.engine._blocks`), which
are sequential and so cannot be vectorised in NumPy.  Same operations in the same
order as the Python loops there (the reference), so the results are equal bit
for bit."""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit, prange

__all__ = []

_OPT: dict[str, Any] = dict(cache=True, nogil=True, error_model="numpy")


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
    with the operations of ``junction``, the end points kept."""
    n = h.shape[0]
    m, F = r4.shape[0], r4.shape[2]
    for i in range(m):
        kk = k[i]
        for c in range(F):
            out[i, 1, c] = r4[i, 1, c]
            out[i, 2, c] = r4[i, 2, c]
        if kk == 0:
            for c in range(F):
                out[i, 0, c] = r4[i, 0, c]
        else:
            ki = min(max(kk, 1), n - 1)
            hl, hr = h[ki - 1], h[ki]
            s = hl + hr
            a, b = hr / s, hl / s
            for c in range(F):
                out[i, 0, c] = a * r4[i, 0, c] + b * r4[i, 1, c]
        if kk + 1 == n:
            for c in range(F):
                out[i, 3, c] = r4[i, 3, c]
        else:
            kj = min(max(kk + 1, 1), n - 1)
            hl, hr = h[kj - 1], h[kj]
            s = hl + hr
            a, b = hr / s, hl / s
            for c in range(F):
                out[i, 3, c] = a * r4[i, 2, c] + b * r4[i, 3, c]


@njit(**_OPT)
def _ldl(h, ih, d, alpha, beta):
    """``L D L^T`` of the pentadiagonal ``A = alpha R + beta Q^T diag(d) Q`` (the
    bands of ``_system_bands``): 1/D and the two subdiagonals of L."""
    n = h.shape[0]
    m = n - 1
    iD = np.empty(m)
    l1 = np.zeros(m)
    l2 = np.zeros(m)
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
    return iD, l1, l2


@njit(**_OPT)
def _ldl_solve(iD, l1, l2, x):
    """x <- A^-1 x in place from the factors of :func:`_ldl`; x (m, F)."""
    m, F = x.shape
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


@njit(**_OPT)
def _qt(ih, v, out):
    """out = Q^T v (v (n+1, F), out (n-1, F))."""
    m, F = out.shape
    for j in range(m):
        for c in range(F):
            out[j, c] = (v[j + 2, c] - v[j + 1, c]) * ih[j + 1] - (v[j + 1, c] - v[j, c]) * ih[j]


@njit(**_OPT)
def _q(ih, x, out):
    """out = Q x (x (n-1, F), out (n+1, F))."""
    m, F = x.shape
    n = m + 1
    for c in range(F):
        out[0, c] = x[0, c] * ih[0]
        out[n, c] = x[m - 1, c] * ih[n - 1]
    for i in range(1, n):
        u = ih[i - 1] + ih[i]
        for c in range(F):
            v = -x[i - 1, c] * u
            if i >= 2:
                v += x[i - 2, c] * ih[i - 1]
            if i <= m - 1:
                v += x[i, c] * ih[i]
            out[i, c] = v


@njit(**_OPT)
def reinsch_knots(h, d, alpha, beta, kg, kgam, y, g, gam):
    """Knot values ``g`` and second derivatives ``gam`` (zero at both ends) of the
    smoothing spline of `y` (n+1, F) from the Reinsch form: ``A x = Q^T y`` with the
    pentadiagonal ``A = alpha R + beta Q^T diag(d) Q`` (tridiagonal for beta = 0),
    factored ``L D L^T`` without pivoting (A is symmetric positive definite), then
    ``g = y - kg diag(d) Q x`` and ``gam = kgam x``; for smoothing (kg > 0), one
    step of iterative refinement on the saddle-point system ``W g + kg Q x = W y``,
    ``Q^T g = kgam R x`` (solved with the same factors).  `g` is not written for
    interpolation (kg = 0: g = y).  Needs n >= 2."""
    n = h.shape[0]
    m = n - 1
    F = y.shape[1]
    ih = np.empty(n)
    for i in range(n):
        ih[i] = 1.0 / h[i]
    iD, l1, l2 = _ldl(h, ih, d, alpha, beta)
    x = gam[1:n]                                         # solved in place
    _qt(ih, y, x)
    _ldl_solve(iD, l1, l2, x)
    if kg != 0.0:
        qx = np.empty((n + 1, F))
        _q(ih, x, qx)
        e = np.empty((n + 1, F))
        for i in range(n + 1):
            for c in range(F):
                v = kg * d[i] * qx[i, c]
                g[i, c] = y[i, c] - v
                e[i, c] = (y[i, c] - g[i, c]) - v        # D times the first residual
        # Right-hand side of the correction: Q^T e + (Q^T g - kgam R x).
        rhs = np.empty((m, F))
        qg = np.empty((m, F))
        _qt(ih, e, rhs)
        _qt(ih, g, qg)
        for j in range(m):
            for c in range(F):
                rx = (h[j] + h[j + 1]) / 3.0 * x[j, c]
                if j >= 1:
                    rx += h[j] / 6.0 * x[j - 1, c]
                if j + 1 < m:
                    rx += h[j + 1] / 6.0 * x[j + 1, c]
                rhs[j, c] += qg[j, c] - kgam * rx
        _ldl_solve(iD, l1, l2, rhs)
        _q(ih, rhs, qx)
        for i in range(n + 1):
            for c in range(F):
                g[i, c] += e[i, c] - kg * d[i] * qx[i, c]
        for j in range(m):
            for c in range(F):
                x[j, c] += rhs[j, c]
    for c in range(F):
        gam[0, c] = 0.0
        gam[n, c] = 0.0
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


@njit(**_OPT)
def blend_state(h, X, y, tv, tv_ref, left, right):
    """The arrays of a blended spline on a Euclidean space from the Bézier controls
    ``X`` (2n+2, F) of the smoothing spline and the data ``y`` (n+1, F), in one pass:
    the kept rows ``2i-2 .. 2i+3`` of X less ``y_i`` (``tv``, ``tv_ref``, in the order
    of ``BlendedCubicSpline``), and the left and right Bézier controls (n, 4, F) of
    every segment, with the C^1 junctions of ``controls_from_rows`` (same operations,
    so the values equal the NumPy path's bit for bit); n >= 2.  Returns 0.0 when
    every value written is finite (NaN otherwise)."""
    n = h.shape[0]
    F = y.shape[1]
    acc = 0.0
    pos = 0
    for i in range(n + 1):
        for s in range(6):
            r = 2 * i - 2 + s
            if r < 0 or r > 2 * n + 1:
                continue
            for c in range(F):
                v = X[r, c] - y[i, c]
                tv[pos, c] = v
                acc += v * 0.0
            tv_ref[pos] = i
            pos += 1
    for k in range(n):
        for side in range(2):
            out = left if side == 0 else right
            i = k + side
            for c in range(F):
                x0 = X[2 * k, c] - y[i, c]
                x1 = X[2 * k + 1, c] - y[i, c]
                x2 = X[2 * k + 2, c] - y[i, c]
                x3 = X[2 * k + 3, c] - y[i, c]
                out[k, 1, c] = x1
                out[k, 2, c] = x2
                if k == 0:
                    out[k, 0, c] = x0
                else:
                    hl, hr = h[k - 1], h[k]
                    s = hl + hr
                    out[k, 0, c] = hr / s * x0 + hl / s * x1
                if k + 1 == n:
                    out[k, 3, c] = x3
                else:
                    hl, hr = h[k], h[k + 1]
                    s = hl + hr
                    out[k, 3, c] = hr / s * x2 + hl / s * x3
                acc += (out[k, 0, c] + out[k, 3, c]) * 0.0
    return acc


@njit(**_OPT)
def _blend_eval(d, left, right, k, tau, n, out, lo, hi):
    """A blended spline on a Euclidean space at segments `k`, local times `tau`:
    ``L = d_k + x(tau)``, ``R = d_{k+1} + y(tau)`` (the Bézier curves of ``left``
    and ``right``, (n, 4, F)) and ``L + w (R - L)``, with the operations of the
    NumPy path (``bezier_eval``, ``Euclidean.exp``/``log``, ``_smoothstep``, the
    weight held at 0 or 1 outside the domain).  d (n+1, F), out (m, F); the
    times ``lo .. hi-1``."""
    F = d.shape[1]
    for i in range(lo, hi):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        w0 = s * s * s
        w1 = 3.0 * s * s * t
        w2 = 3.0 * s * t * t
        w3 = t * t * t
        u = t
        if (kk == 0 and t < 0.0) or (kk == n - 1 and t > 1.0):
            u = min(max(t, 0.0), 1.0)
        wt = u * u * (3.0 - 2.0 * u)
        for c in range(F):
            xl = left[kk, 0, c] * w0
            xl += left[kk, 1, c] * w1
            xl += left[kk, 2, c] * w2
            xl += left[kk, 3, c] * w3
            xr = right[kk, 0, c] * w0
            xr += right[kk, 1, c] * w1
            xr += right[kk, 2, c] * w2
            xr += right[kk, 3, c] * w3
            L = d[kk, c] + xl
            R = d[kk + 1, c] + xr
            out[i, c] = L + wt * (R - L)


@njit(**_OPT)
def _blend_eval_controls(h, X, d, k, tau, out, lo, hi):
    """:func:`blend_eval` with the left and right controls of each segment computed
    on the fly from the spline's controls ``X`` (2n+2, F) and the data ``d``
    (n+1, F) by the operations of :func:`blend_state`: the same values, bit for
    bit, as the evaluation of the arrays that :func:`blend_state` fills; n >= 2;
    the times ``lo .. hi-1``."""
    n = h.shape[0]
    F = d.shape[1]
    for i in range(lo, hi):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        w0 = s * s * s
        w1 = 3.0 * s * s * t
        w2 = 3.0 * s * t * t
        w3 = t * t * t
        u = t
        if (kk == 0 and t < 0.0) or (kk == n - 1 and t > 1.0):
            u = min(max(t, 0.0), 1.0)
        wt = u * u * (3.0 - 2.0 * u)
        a0 = b0 = a3 = b3 = 0.0
        if kk > 0:
            hl, hr = h[kk - 1], h[kk]
            sm = hl + hr
            a0, b0 = hr / sm, hl / sm
        if kk + 1 < n:
            hl, hr = h[kk], h[kk + 1]
            sm = hl + hr
            a3, b3 = hr / sm, hl / sm
        for c in range(F):
            X0, X1, X2, X3 = X[2 * kk, c], X[2 * kk + 1, c], X[2 * kk + 2, c], X[2 * kk + 3, c]
            dl, dr = d[kk, c], d[kk + 1, c]
            # left controls (at d_k), right controls (at d_{k+1}): as blend_state
            x0, x1, x2, x3 = X0 - dl, X1 - dl, X2 - dl, X3 - dl
            c0 = x0 if kk == 0 else a0 * x0 + b0 * x1
            c3 = x3 if kk + 1 == n else a3 * x2 + b3 * x3
            xl = c0 * w0
            xl += x1 * w1
            xl += x2 * w2
            xl += c3 * w3
            x0, x1, x2, x3 = X0 - dr, X1 - dr, X2 - dr, X3 - dr
            c0 = x0 if kk == 0 else a0 * x0 + b0 * x1
            c3 = x3 if kk + 1 == n else a3 * x2 + b3 * x3
            xr = c0 * w0
            xr += x1 * w1
            xr += x2 * w2
            xr += c3 * w3
            L = dl + xl
            R = dr + xr
            out[i, c] = L + wt * (R - L)


@njit(**_OPT)
def blend_eval(d, left, right, k, tau, n, out):
    """:func:`_blend_eval` at every time."""
    _blend_eval(d, left, right, k, tau, n, out, 0, k.shape[0])


@njit(parallel=True, **_OPT)
def blend_eval_parallel(d, left, right, k, tau, n, out, chunks):
    """:func:`blend_eval` in `chunks` parallel ranges of times (the same values)."""
    m = k.shape[0]
    step = (m + chunks - 1) // chunks
    for c in prange(chunks):
        lo = c * step
        hi = min(m, lo + step)
        if lo < hi:
            _blend_eval(d, left, right, k, tau, n, out, lo, hi)


@njit(**_OPT)
def blend_eval_controls(h, X, d, k, tau, out):
    """:func:`_blend_eval_controls` at every time."""
    _blend_eval_controls(h, X, d, k, tau, out, 0, k.shape[0])


@njit(parallel=True, **_OPT)
def blend_eval_controls_parallel(h, X, d, k, tau, out, chunks):
    """:func:`blend_eval_controls` in `chunks` parallel ranges of times (the same
    values)."""
    m = k.shape[0]
    step = (m + chunks - 1) // chunks
    for c in prange(chunks):
        lo = c * step
        hi = min(m, lo + step)
        if lo < hi:
            _blend_eval_controls(h, X, d, k, tau, out, lo, hi)


@njit(**_OPT)
def _segment(t, x, hint):
    """``clip(searchsorted(t, x, "right") - 1, 0, n - 1)`` for one finite `x`,
    trying the segment `hint` (the previous time's) first."""
    n = t.shape[0] - 1
    if x < t[1]:
        return 0
    if x >= t[n - 1]:
        return n - 1
    if t[hint] <= x:               # the previous time's segment or the next one
        if x < t[hint + 1]:
            return hint
        if hint + 2 <= n and x < t[hint + 2]:
            return hint + 1
    lo, hi = 1, n - 1              # t[lo] <= x < t[hi]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if t[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@njit(**_OPT)
def _blend_call(t, h, X, d, left, right, s, clip, out, lo, hi):
    """Times ``s[lo:hi]`` located as ``ManifoldCurve._locate`` does (clipped to the
    domain when `clip`) and evaluated as :func:`_blend_eval_controls` (X given,
    with rows) or :func:`_blend_eval` do: the same operations, with a segment's
    left and right controls computed once for consecutive times in it."""
    n = h.shape[0]
    F = d.shape[1]
    rows = X.shape[0] == 0
    cl = np.empty((4, F))          # the current segment's left and right controls
    cr = np.empty((4, F))
    kc = -1
    for i in range(lo, hi):
        x = s[i]
        if clip:
            x = min(max(x, t[0]), t[n])
        kk = _segment(t, x, max(kc, 0))
        tt = (x - t[kk]) / h[kk]
        if kk != kc:
            kc = kk
            if rows:
                for j in range(4):
                    for c in range(F):
                        cl[j, c] = left[kk, j, c]
                        cr[j, c] = right[kk, j, c]
            else:
                a0 = b0 = a3 = b3 = 0.0
                if kk > 0:
                    hl, hr = h[kk - 1], h[kk]
                    sm = hl + hr
                    a0, b0 = hr / sm, hl / sm
                if kk + 1 < n:
                    hl, hr = h[kk], h[kk + 1]
                    sm = hl + hr
                    a3, b3 = hr / sm, hl / sm
                for side in range(2):
                    cc = cl if side == 0 else cr
                    for c in range(F):
                        dd = d[kk + side, c]
                        x0 = X[2 * kk, c] - dd
                        x1 = X[2 * kk + 1, c] - dd
                        x2 = X[2 * kk + 2, c] - dd
                        x3 = X[2 * kk + 3, c] - dd
                        cc[0, c] = x0 if kk == 0 else a0 * x0 + b0 * x1
                        cc[1, c] = x1
                        cc[2, c] = x2
                        cc[3, c] = x3 if kk + 1 == n else a3 * x2 + b3 * x3
        q = 1.0 - tt
        w0 = q * q * q
        w1 = 3.0 * q * q * tt
        w2 = 3.0 * q * tt * tt
        w3 = tt * tt * tt
        u = tt
        if (kk == 0 and tt < 0.0) or (kk == n - 1 and tt > 1.0):
            u = min(max(tt, 0.0), 1.0)
        wt = u * u * (3.0 - 2.0 * u)
        for c in range(F):
            xl = cl[0, c] * w0
            xl += cl[1, c] * w1
            xl += cl[2, c] * w2
            xl += cl[3, c] * w3
            xr = cr[0, c] * w0
            xr += cr[1, c] * w1
            xr += cr[2, c] * w2
            xr += cr[3, c] * w3
            L = d[kk, c] + xl
            R = d[kk + 1, c] + xr
            out[i, c] = L + wt * (R - L)


@njit(**_OPT)
def blend_call(t, h, X, d, left, right, s, clip, out):
    """:func:`_blend_call` at every time."""
    _blend_call(t, h, X, d, left, right, s, clip, out, 0, s.shape[0])


@njit(parallel=True, **_OPT)
def blend_call_parallel(t, h, X, d, left, right, s, clip, out, chunks):
    """:func:`blend_call` in `chunks` parallel ranges of times (the same values)."""
    m = s.shape[0]
    step = (m + chunks - 1) // chunks
    for c in prange(chunks):
        lo = c * step
        hi = min(m, lo + step)
        if lo < hi:
            _blend_call(t, h, X, d, left, right, s, clip, out, lo, hi)
