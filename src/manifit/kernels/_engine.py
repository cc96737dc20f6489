"""Compiled kernels of the Euclidean engine: the two O(n) recurrences of the block
factorisation of the saddle-point matrix (:mod:`manifit.engine._blocks`), which
are sequential and so cannot be vectorised in NumPy.  Same operations in the same
order as the Python loops there (the reference), so the results are equal bit
for bit."""

from __future__ import annotations

from typing import Any

from numba import njit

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
