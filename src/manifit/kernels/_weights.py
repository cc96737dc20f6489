"""Compiled windowed weight rows (:mod:`manifit.engine._windowed`, the reference).

:func:`reinsch_rows` computes rows of the weight matrix ``W`` from the banded
Cholesky factor of the Reinsch matrix, one row at a time on its own window
(forward and backward substitution restricted to the window, doubled where the
values at its ends are not negligible), with the operations of
``WindowedWeights._rhs``, ``_solve`` and ``_to_weights`` in the same order.
:func:`place_rows` lays the trimmed rows of each reference on the union of their
windows and puts the truncated mass back on the row's own knot, as
:func:`manifit.engine.reference_blocks` does.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._jit import HELPER as _HELPER, OPT as _OPT, chunks_on_threads

__all__ = []


@njit(**_HELPER)
def _row_terms1(h, n, r):
    """(c0, c1, cc0, cc1, e0, e1, ec0, ec1) of row r (``_row_terms``)."""
    c0 = c1 = e0 = e1 = 0
    cc0 = cc1 = ec0 = ec1 = 0.0
    if r == 0:
        cc0 = 1.0
    elif r == 2 * n + 1:
        c0 = n
        cc0 = 1.0
    elif r % 2 == 1:
        i = (r - 1) // 2
        c0, c1, e0, e1 = i, i + 1, i, i + 1
        cc0, cc1 = 2.0 / 3.0, 1.0 / 3.0
        ec0, ec1 = -(2.0 * h[i] ** 2) / 18.0, -(h[i] ** 2) / 18.0
    else:
        i = r // 2
        c0, c1, e0, e1 = i, i - 1, i, i - 1
        cc0, cc1 = 2.0 / 3.0, 1.0 / 3.0
        ec0, ec1 = -(2.0 * h[i - 1] ** 2) / 18.0, -(h[i - 1] ** 2) / 18.0
    if e0 == 0 or e0 == n:
        ec0 = 0.0
    if e1 == 0 or e1 == n:
        ec1 = 0.0
    return c0, c1, cc0, cc1, e0, e1, ec0, ec1


def reinsch_rows(l0, l1, l2, pad, h, d, kg, kgam, tol, width0, rows, lo, band, widths):
    """Rows `rows` of W into ``band`` (N, B, zero-filled) and ``lo``, the width
    of each into ``widths`` (-1: wider than B).  l0 (the reciprocal diagonal),
    l1, l2: the bands of the Cholesky factor padded by `pad` identity entries on
    each side (the padded factor of ``WindowedWeights._solve``; multiplying by
    the reciprocal keeps the sequential substitutions off the divider).  A Python
    call of :func:`rows_range` (a compiled wrapper would compile its code twice)."""
    rows_range(l0, l1, l2, pad, h, d, kg, kgam, tol, width0, rows, lo, band, widths,
               0, rows.shape[0])


def reinsch_rows_parallel(l0, l1, l2, pad, h, d, kg, kgam, tol, width0, rows, lo, band, widths,
                          chunks):
    """:func:`rows_range` in `chunks` ranges of rows on threads."""
    chunks_on_threads(lambda i0, i1: rows_range(l0, l1, l2, pad, h, d, kg, kgam, tol, width0,
                                                rows, lo, band, widths, i0, i1),
                      rows.shape[0], chunks)


@njit(**_OPT)
def rows_range(l0, l1, l2, pad, h, d, kg, kgam, tol, width0, rows, lo, band, widths, i0, i1):
    n = h.shape[0]
    Bmax = band.shape[1]
    f = np.zeros(6)
    uu, z = np.zeros(4 * width0 + 16), np.zeros(4 * width0 + 16)
    for t in range(i0, i1):
        r = rows[t]
        c0, c1, cc0, cc1, e0, e1, ec0, ec1 = _row_terms1(h, n, r)
        s = c0 - 2
        for k in range(6):
            f[k] = 0.0
        for a in range(2):
            j = c0 if a == 0 else c1
            cc = cc0 if a == 0 else cc1
            if cc == 0.0:          # unused slot (end rows): NumPy adds an exact zero
                continue
            coef = -kg * cc * d[j]
            inv_l = 1.0 / h[min(max(j - 1, 0), n - 1)] if j >= 1 else 0.0
            inv_r = 1.0 / h[min(max(j, 0), n - 1)] if j <= n - 1 else 0.0
            for off in range(-1, 2):
                q = inv_l if off == -1 else (-(inv_l + inv_r) if off == 0 else inv_r)
                knot = j + off
                if knot >= 1 and knot <= n - 1:
                    f[knot - s] += coef * q
        for a in range(2):
            knot = e0 if a == 0 else e1
            ec = ec0 if a == 0 else ec1
            if knot >= 1 and knot <= n - 1:
                f[knot - s] += kgam * ec
        width = width0
        while True:
            L = 2 * width + 6
            base = s - width
            if uu.shape[0] < L + 2:
                uu, z = np.zeros(2 * L + 2), np.zeros(2 * L + 2)
            o = pad + base - 1           # padded position of window entry 0
            for k in range(width):
                uu[k] = 0.0
            for k in range(6):
                uu[width + k] = f[k]
            for k in range(width + 6, L):
                uu[k] = 0.0
            for k in range(width, L):
                uu[k] = (uu[k] - (l1[o + k] * uu[k - 1] + l2[o + k] * uu[k - 2])) * l0[o + k]
            z[L] = z[L + 1] = 0.0
            for k in range(L - 1, -1, -1):
                z[k] = (uu[k] - l1[o + k + 1] * z[k + 1] - l2[o + k + 2] * z[k + 2]) * l0[o + k]
            zmax = 0.0
            for k in range(L):
                kk = base + k
                if kk < 1 or kk > n - 1:
                    z[k] = 0.0
                zmax = max(zmax, abs(z[k]))
            edge = max(max(abs(z[0]), abs(z[1])), max(abs(z[L - 2]), abs(z[L - 1])))
            if edge <= 0.01 * tol * max(zmax, 1e-300) or 2 * width + 8 >= n:
                break
            width *= 2
        # W row = c + Q z on knots kn0 .. kn0 + L + 1
        kn0 = base - 1
        W = L + 2
        widths[t] = W if W <= Bmax else -1
        if W > Bmax:
            continue
        lo[t] = kn0
        for p in range(W):
            kk = kn0 + p
            il = 0.0 if (kk < 1 or kk > n) else 1.0 / h[kk - 1]
            ir = 0.0 if (kk + 1 < 1 or kk + 1 > n) else 1.0 / h[kk]
            zl = z[p - 2] if p >= 2 else 0.0
            zc = z[p - 1] if (p >= 1 and p - 1 < L) else 0.0
            zr = z[p] if p < L else 0.0
            band[t, p] = zl * il - zc * (il + ir) + zr * ir
        for a in range(2):
            cc = cc0 if a == 0 else cc1
            if cc != 0.0:
                band[t, (c0 if a == 0 else c1) - kn0] += cc
        for p in range(W):
            kk = kn0 + p
            if kk < 0 or kk > n:
                band[t, p] = 0.0


@njit(**_OPT)
def trim_rows(lo_u, band_u, tol, first, last):
    """Zero the entries of each row at or below `tol` times its largest; the data
    index of its first and last entry above it (``reference_blocks``)."""
    NU, B = band_u.shape
    for i in range(NU):
        mx = 0.0
        for p in range(B):
            mx = max(mx, abs(band_u[i, p]))
        thr = tol * max(mx, 1e-300)
        f = -1
        g = -1
        for p in range(B):
            if abs(band_u[i, p]) > thr:
                if f < 0:
                    f = p
                g = p
            else:
                band_u[i, p] = 0.0
        first[i] = lo_u[i] + (f if f >= 0 else 0)
        last[i] = lo_u[i] + (g if g >= 0 else B - 1)


@njit(**_OPT)
def place_rows(lo_u, band_u, inv, valid, uniq, n, lo, out):
    """The trimmed rows on each reference's block ``out`` (R, r, U), zero-filled,
    with the truncated mass put back on the row's own knot."""
    B = band_u.shape[1]
    R, r = inv.shape
    U = out.shape[2]
    for a in range(R):
        for k in range(r):
            if not valid[a, k]:
                continue
            i = inv[a, k]
            sh = lo_u[i] - lo[a]
            tot = 0.0
            for p in range(B):
                q = sh + p
                if q >= 0 and q < U:
                    out[a, k, q] = band_u[i, p]
                    tot += band_u[i, p]
            own = min(max(uniq[i] // 2, 0), n) - lo[a]
            own = min(max(own, 0), U - 1)
            out[a, k, own] += 1.0 - tot
