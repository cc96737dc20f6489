"""Bézier form of the Euclidean smoothing spline: control points, C¹ junctions and
evaluation of composite cubic Bézier curves in a vector space.

The control points are stored in the paper's order
``X = (p_0, b_0^+, b_1^-, b_1^+, ..., b_{n-1}^+, b_n^-, p_n)`` (``2n+2`` rows).
"""

from __future__ import annotations

import numpy as np

from ..kernels import engine_kernels

__all__ = []


def controls_from_knots(t, g, gam):
    """Control points ``X = (p_0, b_0^+, b_1^-, b_1^+, ..., b_n^-, p_n)`` from knot
    values and second derivatives, without dividing by the spacings:
    ``b_i^+ = (2 g_i + g_{i+1})/3 - h_i^2 (2 gamma_i + gamma_{i+1})/18`` and
    ``b_i^- = (2 g_i + g_{i-1})/3 - h_{i-1}^2 (gamma_{i-1} + 2 gamma_i)/18``."""
    h2 = (np.diff(t) ** 2)[:, None]
    n = len(h2)
    x = np.empty((2 * n + 2, g.shape[1]))
    x[0] = g[0]
    x[-1] = g[-1]
    x[1:-1:2] = (2.0 * g[:-1] + g[1:]) / 3.0 - h2 * (2.0 * gam[:-1] + gam[1:]) / 18.0
    x[2:-1:2] = (2.0 * g[1:] + g[:-1]) / 3.0 - h2 * (gam[:-1] + 2.0 * gam[1:]) / 18.0
    return x


def bezier_controls(t, g, dg):
    """Control points ``X = (p_0, b_0^+, b_1^-, b_1^+, ..., b_n^-, p_n)`` from
    knot values and slopes; shape (2n+2, k)."""
    h = np.diff(t)[:, None]
    n = len(h)
    x = np.empty((2 * n + 2, g.shape[1]))
    x[0] = g[0]
    x[-1] = g[-1]
    x[1:-1:2] = g[:-1] + h * dg[:-1] / 3.0   # b_i^+, i = 0..n-1 (rows 1, 3, ..., 2n-1)
    x[2:-1:2] = g[1:] - h * dg[1:] / 3.0     # b_i^-, i = 1..n   (rows 2, 4, ..., 2n)
    return x


def junction(t, bm, bp, i):
    """C^1 junction point at inner knot i from b_i^- and b_i^+:
    ``(h_i b^- + h_{i-1} b^+) / (h_{i-1} + h_i)``; `i` may be an index array."""
    h = np.diff(t)
    hl, hr = h[np.asarray(i) - 1], h[np.asarray(i)]
    s = (hl + hr)
    shape = np.shape(hl) + (1,) * (np.ndim(bm) - np.ndim(hl))
    return (hr / s).reshape(shape) * bm + (hl / s).reshape(shape) * bp


def bernstein3(tau):
    """Cubic Bernstein basis at local times `tau`; shape tau.shape + (4,)."""
    tau = np.asarray(tau, dtype=float)
    s = 1.0 - tau
    return np.stack([s ** 3, 3.0 * s * s * tau, 3.0 * s * tau * tau, tau ** 3], axis=-1)


def controls_from_rows(t, r4, k):
    """Bézier controls ``(P_k, b_k^+, b_{k+1}^-, P_{k+1})`` of segments `k`.

    Parameters
    ----------
    t : ndarray, shape (n+1,)
    r4 : ndarray, shape (m, 4, ...)
        Rows ``2k, 2k+1, 2k+2, 2k+3`` of X for each segment (in one vector space):
        ``(b_k^- or p_0, b_k^+, b_{k+1}^-, b_{k+1}^+ or p_n)``.
    k : ndarray of int, shape (m,)

    Returns
    -------
    ndarray, shape (m, 4, ...)
        The junction points are the C^1 combinations at inner knots and the
        end points ``p_0``, ``p_n`` themselves at the two ends.
    """
    n = len(t) - 1
    k = np.asarray(k)
    r4 = np.asarray(r4)
    # One output, filled in place (no stacked copies of the four rows): the
    # junctions are computed chunk by chunk with the operations of `junction`.
    out = np.empty(r4.shape, dtype=np.result_type(r4.dtype, float))
    if n == 1:
        out[:, 1:3] = r4[:, 1:3]
        out[:, 0] = r4[:, 0]
        out[:, 3] = r4[:, 3]
        return out
    h = np.diff(t)
    kern = engine_kernels()
    if kern is not None and out.dtype == np.float64 and r4.dtype == np.float64 and len(k):
        m = len(k)
        kern.controls_from_rows(np.ascontiguousarray(h, dtype=np.float64), r4.reshape(m, 4, -1),
                                np.ascontiguousarray(k, dtype=np.int64), out.reshape(m, 4, -1))
        return out
    out[:, 1:3] = r4[:, 1:3]
    _junction_into(h, r4[:, 0], r4[:, 1], np.clip(k, 1, n - 1), out[:, 0])
    _junction_into(h, r4[:, 2], r4[:, 3], np.clip(k + 1, 1, n - 1), out[:, 3])
    for col, end in ((0, k == 0), (3, k + 1 == n)):
        if end.any():
            out[end, col] = r4[end, col]
    return out


def _junction_into(h, bm, bp, i, out):
    """``out = junction(t, bm, bp, i)`` in blocks of rows (bounded temporaries)."""
    hl, hr = h[i - 1], h[i]
    s = hl + hr
    a, b = hr / s, hl / s
    m = len(i)
    size = int(np.prod(bm.shape[1:]))
    step = max(1, (1 << 18) // max(1, size))
    shape = (1,) * (bm.ndim - 1)
    for lo in range(0, m, step):
        sl = slice(lo, lo + step)
        o = out[sl]
        np.multiply(a[sl].reshape((-1,) + shape), bm[sl], out=o)
        o += b[sl].reshape((-1,) + shape) * bp[sl]


def _expand_like(mask, arr):
    return mask.reshape(mask.shape + (1,) * (arr.ndim - mask.ndim))


def segment_controls(t, x):
    """Per-segment Bézier controls ``(P_k, b_k^+, b_{k+1}^-, P_{k+1})`` from X;
    x has shape (2n+2, ...), result (n, 4, ...)."""
    n = len(t) - 1
    k = np.arange(n)
    r4 = np.stack([x[2 * k], x[2 * k + 1], x[2 * k + 2], x[2 * k + 3]], axis=1)
    return controls_from_rows(t, r4, k)


def bezier_eval(ctrl, k, tau):
    """Euclidean cubic Bézier curves in tangent spaces: ctrl (n, 4, ...) at (k, tau).

    Four row gathers from the flattened controls, combined with the Bernstein
    weights in place (about twice as fast as gathering (m, 4, ...) blocks)."""
    m = len(k)
    tail = ctrl.shape[2:]
    flat = ctrl.reshape(ctrl.shape[0] * 4, -1)
    s = 1.0 - tau
    weights = (s * s * s, 3.0 * s * s * tau, 3.0 * s * tau * tau, tau * tau * tau)
    k4 = 4 * np.asarray(k)
    out = np.take(flat, k4, axis=0)
    out *= weights[0][:, None]
    for j in (1, 2, 3):
        out += np.take(flat, k4 + j, axis=0) * weights[j][:, None]
    return out.reshape((m,) + tail)


