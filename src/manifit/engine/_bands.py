"""Banded matrices of the cubic smoothing spline (Reinsch form and saddle-point form).

With spacings :math:`h_i = t_{i+1} - t_i`, ``Q`` is the :math:`(n+1) \times (n-1)`
second-divided-difference matrix and ``R`` the tridiagonal Gram matrix of the
second derivatives (see :mod:`manifit.engine` for the derivation).  These helpers
build their bands and apply them; the factorisations live in
:mod:`manifit.engine._factor`.
"""

from __future__ import annotations

import numpy as np

__all__ = []


def _q_bands(h):
    """Nonzeros of column j of Q (rows j-1, j, j+1), for j = 1..n-1."""
    a = 1.0 / h[:-1]
    c = 1.0 / h[1:]
    return a, -(a + c), c


def _apply_qt(h, y):
    """Q^T y for y of shape (n+1, k)."""
    s = np.diff(y, axis=0) / h[:, None]
    return s[1:] - s[:-1]


def _apply_q(h, x, n):
    """Q x for x of shape (n-1, k) -> (n+1, k)."""
    a, b, c = _q_bands(h)
    out = np.zeros((n + 1, x.shape[1]))
    out[:-2] += a[:, None] * x
    out[1:-1] += b[:, None] * x
    out[2:] += c[:, None] * x
    return out


def _system_bands(h, d, alpha, beta):
    """Upper banded form (u = 2) of alpha * R + beta * Q^T diag(d) Q."""
    a, b, c = _q_bands(h)
    m = len(a)
    ab = np.zeros((3, m))
    ab[2] = alpha * (h[:-1] + h[1:]) / 3.0 + beta * (a * a * d[:-2] + b * b * d[1:-1] + c * c * d[2:])
    ab[1, 1:] = alpha * h[1:-1] / 6.0 + beta * (b[:-1] * a[1:] * d[1:-2] + c[:-1] * b[1:] * d[2:-1])
    ab[0, 2:] = beta * c[:-2] * a[2:] * d[2:-2]
    return ab


def _line_fit(t, y, w):
    """Weighted least-squares straight line (the ``lam = inf`` limit): values and slope."""
    tc = t - np.average(t, weights=w)
    slope = (w * tc) @ y / np.sum(w * tc * tc)
    mean = w @ y / np.sum(w)
    return mean + tc[:, None] * slope, np.broadcast_to(slope, y.shape).copy()


def _kkt_bands(h, w, alpha):
    """The saddle-point system [[W, Q], [Q^T, -alpha R]] in (3, 3)-banded form.

    Unknowns interleaved as (g_0, g_1, eta_1, g_2, eta_2, ..., eta_{n-1}, g_n),
    with ``g_i`` at position ``2i - 1`` (``g_0`` at 0) and ``eta_j = lam gamma_j``
    at ``2j``; ``alpha = 1/lam``.  Returns the bands and the positions of g.
    """
    n = len(h)
    N = 2 * n
    ab = np.zeros((7, N))
    pg = np.concatenate([[0], 2 * np.arange(1, n + 1) - 1])
    pc = 2 * np.arange(1, n)
    ab[3, pg] = w
    a, b, c = _q_bands(h)
    for off, val in ((-1, a), (0, b), (1, c)):
        rows = pg[np.arange(1, n) + off]
        ab[3 + rows - pc, pc] += val
        ab[3 + pc - rows, rows] += val
    ab[3, pc] = -alpha * (h[:-1] + h[1:]) / 3.0
    if n > 2:
        ab[3 + pc[:-1] - pc[1:], pc[1:]] = -alpha * h[1:-1] / 6.0
        ab[3 + pc[1:] - pc[:-1], pc[:-1]] = -alpha * h[1:-1] / 6.0
    return ab, pg, pc


def _band_matvec(ab, x, u=3):
    """A @ x for A in LAPACK band storage ``ab[u + i - j, j] = A[i, j]``."""
    N = ab.shape[1]
    out = np.zeros_like(x)
    for k in range(-(ab.shape[0] - 1 - u), u + 1):       # diagonal j - i = k
        d = ab[u - k]
        if k >= 0:
            out[:N - k] += d[k:, None] * x[k:]
        else:
            out[-k:] += d[:N + k, None] * x[:N + k]
    return out


def line_leverages(t, w):
    """Diagonal of the hat matrix of the weighted least-squares straight line."""
    tc = t - np.average(t, weights=w)
    return w / np.sum(w) + w * tc * tc / np.sum(w * tc * tc)
