r"""Linear-time weights: only the entries of the weight matrix that matter.

The manifold methods need, for each reference point, a few rows of the weight
matrix ``W`` (rows ``2i-2 .. 2i+3`` for the blend) and the logarithms of the data
that these rows weigh.  The weights of a smoothing spline decay exponentially
away from the diagonal (for interpolation on uniform knots by ``2 - sqrt(3)`` per
knot), so each row is negligible outside a window whose width depends on ``lam``
and the spacing.  This module computes those rows directly, without ever
forming ``W``, in O(n * window) time and memory.

Derivation.  With the notation of :mod:`manifit.engine`, a row of
``X = W y`` is a combination of two knot values and two second derivatives,
e.g. :math:`b_i^+ = \tfrac23 g_i + \tfrac13 g_{i+1} - h_i^2 (2\gamma_i + \gamma_{i+1})/18`.
Writing the Reinsch solution as :math:`\nu = A^{-1} Q^T y`,
:math:`g = y - \kappa_g W^{-1} Q \nu` and :math:`\gamma = \kappa_\gamma \nu`
(``A = R + lam Q^T W^{-1} Q``, ``κ_g = lam``, ``κ_γ = 1``; or, for heavy
smoothing, ``A = R/lam + Q^T W^{-1} Q``, ``κ_g = 1``, ``κ_γ = 1/lam``), every
row becomes

.. math::

    X_r = c_r^T y + f_r^T \nu = \big(c_r + Q A^{-1} f_r\big)^T y ,

with sparse :math:`c_r` and :math:`f_r` (a handful of entries near the row's
knot).  So row ``r`` of ``W`` is ``c_r + Q z_r`` with ``A z_r = f_r``.  ``A`` is
factored once by the engine (:meth:`SplineFactor.reinsch_factor`, ``A = L L^T``); each ``z_r`` is obtained by
forward and backward substitution restricted to a window around the support of
``f_r``: the forward solution is exactly zero before the support, and both
substitutions decay geometrically away from it, so truncating where the values
fall below ``tol`` changes the weights by about ``tol``.  The window half-width
starts from an estimate (the larger of 27 knots and 47 equivalent-kernel
lengths ``(lam/mean(w))^(1/4) / mean(h)``, plus 15 %) and is doubled wherever
the values at the window's ends are not negligible.  All rows are processed at once, vectorised
(a Python loop over window positions only).  Each reference finally keeps the
data range where any of its rows exceeds ``tol`` times its largest weight
(adaptive, per reference).
"""

from __future__ import annotations

import numpy as np

from ..kernels import parallel_launch, parallel_release, weight_kernels

__all__ = []

#: Default truncation tolerance, relative to the largest weight of a row.
DEFAULT_TOL = 1e-15
# Spacings within this ratio and weights within this ratio use the Reinsch
# form's Cholesky factor; beyond, the block factorisation of the saddle point.
_REGULAR_SPACING = 1e3
_REGULAR_WEIGHTS = 1e6


def _row_terms(h, r):
    """Sparse c (on knots) and e (on second derivatives) of rows `r` of X:
    ``X_r = sum c_coef * g[c_idx] + sum e_coef * gamma[e_idx]``; shapes (N, 2)."""
    n = len(h)
    N = len(r)
    c_idx = np.zeros((N, 2), dtype=int)
    c_coef = np.zeros((N, 2))
    e_idx = np.zeros((N, 2), dtype=int)
    e_coef = np.zeros((N, 2))
    first, last = r == 0, r == 2 * n + 1
    plus = (r % 2 == 1) & ~last                 # b_i^+, i = (r - 1) / 2
    minus = (r % 2 == 0) & ~first               # b_i^-, i = r / 2
    c_idx[last] = n
    c_coef[first | last, 0] = 1.0
    i = (r[plus] - 1) // 2
    c_idx[plus] = np.stack([i, i + 1], -1)
    c_coef[plus] = (2.0 / 3.0, 1.0 / 3.0)
    e_idx[plus] = np.stack([i, i + 1], -1)
    e_coef[plus] = -np.stack([2.0 * h[i] ** 2, h[i] ** 2], -1) / 18.0
    i = r[minus] // 2
    c_idx[minus] = np.stack([i, i - 1], -1)
    c_coef[minus] = (2.0 / 3.0, 1.0 / 3.0)
    e_idx[minus] = np.stack([i, i - 1], -1)
    e_coef[minus] = -np.stack([2.0 * h[i - 1] ** 2, h[i - 1] ** 2], -1) / 18.0
    e_coef[(e_idx == 0) | (e_idx == n)] = 0.0   # natural spline: gamma_0 = gamma_n = 0
    return c_idx, c_coef, e_idx, e_coef


class WindowedWeights:
    """Rows of the weight matrix, each on the window of data it weighs.

    Parameters
    ----------
    factor : SplineFactor
        The engine's factorisation for (t, w, lam); with ``lam = inf`` (or
        ``tol = 0``) the rows cover all the data: O(n^2) time, but still memory
        bounded by the caller's blocks.
    tol : float
        Relative truncation tolerance (0: no truncation).
    """

    def __init__(self, factor, tol=DEFAULT_TOL):
        t, w, lam = factor.t, factor.w, factor.lam
        self.t, self.w, self.lam, self.tol = t, w, lam, tol
        h = factor.h
        self.h, self.n = h, len(h)
        self.d = factor.d
        # 0 < lam < inf: the block factorisation of the saddle-point matrix
        # (manifit.engine._blocks); lam = 0: the Cholesky factor of R (well
        # conditioned); lam = inf: closed form.
        # For ordinary spacings and weights the Reinsch form's banded Cholesky
        # factor is as accurate (<= 1e-13 against the dense rows) and about four
        # times faster (one unknown per knot instead of a 2 x 2 block).
        self._blocks = None
        regular = (len(h) and h.max() <= _REGULAR_SPACING * h.min()
                   and w.max() <= _REGULAR_WEIGHTS * w.min())
        if 0.0 < lam < np.inf and not regular:
            E, bcq = factor.blocks()
            from ._blocks import _couplings

            self._blocks = (E, _couplings(E, bcq))
        elif lam < np.inf:
            self._u, self.kg, self.kgam = factor.reinsch_factor()
        # Half-width needed for tol = 1e-15: about 27 knots for interpolation (decay
        # 2 - sqrt 3 per knot) and about 47 equivalent-kernel lengths
        # (lam / mean(w))^(1/4) for smoothing; 15 % margin, doubled where too small.
        scale = (lam / np.mean(w)) ** 0.25 / np.mean(h) if lam > 0 else 0.0
        self.width = min(int(1.15 * max(27.0, 47.0 * min(scale, 1e9))) + 4, self.n + 8)
        self._pad = None

    @property
    def worthwhile(self):
        """False when the windows would cover (nearly) all the data."""
        return self.n >= 16 and 4 * self.width + 16 < self.n

    def _padded_factor(self, pad):
        if self._pad != pad:
            u, m = self._u, self._u.shape[1]
            self._l0 = np.ones(m + 2 * pad)
            self._l1 = np.zeros(m + 2 * pad)
            self._l2 = np.zeros(m + 2 * pad)
            self._l0[pad:pad + m] = u[2]
            self._l1[pad + 1:pad + m] = u[1, 1:]
            self._l2[pad + 2:pad + m] = u[0, 2:]
            self._pad = pad
        return self._l0, self._l1, self._l2

    def _rhs(self, c_idx, c_coef, e_idx, e_coef, s_knot):
        """f_r on the 6 knots s_knot .. s_knot + 5 (inner knots only)."""
        n, h, d = self.n, self.h, self.d
        N = len(s_knot)
        f = np.zeros((N, 6))
        ar = np.arange(N)
        for a in range(2):  # -kg * c * d_j * Q[j, :]
            j = c_idx[:, a]
            coef = -self.kg * c_coef[:, a] * d[j]
            inv_l = np.where(j >= 1, 1.0 / h[np.clip(j - 1, 0, n - 1)], 0.0)
            inv_r = np.where(j <= n - 1, 1.0 / h[np.clip(j, 0, n - 1)], 0.0)
            for off, q in ((-1, inv_l), (0, -(inv_l + inv_r)), (1, inv_r)):
                knot = j + off
                ok = (knot >= 1) & (knot <= n - 1)
                f[ar[ok], (knot - s_knot)[ok]] += (coef * q)[ok]
        for a in range(2):  # + kgam * e
            knot = e_idx[:, a]
            ok = (knot >= 1) & (knot <= n - 1)
            f[ar[ok], (knot - s_knot)[ok]] += (self.kgam * e_coef[:, a])[ok]
        return f

    def _solve(self, f, s_knot, width):
        """Windowed A z = f; window of inner knots s_knot - width .. s_knot + 5 + width."""
        N = len(f)
        L = 2 * width + 6
        l0, l1, l2 = self._padded_factor(width + 8)
        # padded position of knot k is (k - 1) + pad; arrays are (position, rhs).
        pos = (s_knot - 1 + self._pad - width)[None, :] + np.arange(L + 2)[:, None]
        a0, a1, a2 = l0[pos], l1[pos], l2[pos]
        u = np.zeros((L, N))
        u[width:width + 6] = f.T
        for k in range(width, L):       # forward: exactly zero before the support
            u[k] -= a1[k] * u[k - 1] + a2[k] * u[k - 2]
            u[k] /= a0[k]
        z = np.zeros((L + 2, N))        # zero beyond the window: the truncation
        for k in range(L - 1, -1, -1):  # backward substitution with L^T
            z[k] = (u[k] - a1[k + 1] * z[k + 1] - a2[k + 2] * z[k + 2]) / a0[k]
        return z[:L].T

    def _line_rows(self, r):
        """Closed form for lam = inf: the weighted least-squares line has control
        points at the Bezier abscissae (t_i, t_i + h_i/3, t_{i+1} - h_i/3, t_{i+1}),
        so row r weighs y_j by w_j / sum(w) + (tau_r - tbar)(t_j - tbar) w_j / S."""
        t, w, h, n = self.t, self.w, self.h, self.n
        tbar = np.sum(w * t) / np.sum(w)
        tc = t - tbar
        S = np.sum(w * tc * tc)
        i = r // 2
        tau = np.where(r == 0, t[0], np.where(r == 2 * n + 1, t[-1], np.where(
            r % 2 == 1, t[np.clip(i, 0, n)] + h[np.clip(i, 0, n - 1)] / 3.0,
            t[np.clip(i, 0, n)] - h[np.clip(i - 1, 0, n - 1)] / 3.0)))
        band = w / np.sum(w) + (tau - tbar)[:, None] * (tc * w / S)
        return np.zeros(len(r), dtype=int), band

    def _block_rows(self, r):
        """Rows `r` of W from the block factorisation: ``W_r = w * (K^{-1} l_r)_g``,
        by block forward and backward substitution on a window of knots."""
        n, lam = self.n, self.lam
        E, P = self._blocks
        c_idx, c_coef, e_idx, e_coef = _row_terms(self.h, r)
        c_idx = np.where(c_coef != 0, c_idx, c_idx[:, :1])     # unused slots: own knot
        e_idx = np.where(e_coef != 0, e_idx, c_idx[:, :1])
        sk = np.minimum(c_idx.min(1), e_idx.min(1))
        N = len(r)
        todo = np.arange(N)
        width = self.width
        lo = np.zeros(N, dtype=int)
        out = {}
        ar = np.arange(N)
        while len(todo):
            L = 2 * width + 3
            kn = (sk[todo] - width)[:, None] + np.arange(L)        # (m, L) window knots
            inside = (kn >= 0) & (kn <= n)
            kc = np.clip(kn, 0, n)
            Ew = np.where(inside[..., None], E[kc], 0.0)             # (m, L, 3)
            Pw = np.where(((kn >= 0) & (kn <= n - 1))[..., None, None],
                          P[np.clip(kn, 0, n - 1)], 0.0)             # (m, L, 2, 2)
            m = len(todo)
            ell = np.zeros((m, L, 2))
            am = ar[:m]
            for a in range(2):
                ell[am, c_idx[todo, a] - kn[:, 0], 0] += c_coef[todo, a]
                ell[am, e_idx[todo, a] - kn[:, 0], 1] += e_coef[todo, a] / lam
            u = ell.copy()
            for k in range(1, L):       # forward: exactly zero before the support
                p, v = Pw[:, k - 1], u[:, k - 1]
                u[:, k, 0] -= p[:, 0, 0] * v[:, 0] + p[:, 1, 0] * v[:, 1]
                u[:, k, 1] -= p[:, 0, 1] * v[:, 0] + p[:, 1, 1] * v[:, 1]
            v = np.stack([Ew[..., 0] * u[..., 0] + Ew[..., 1] * u[..., 1],
                          Ew[..., 1] * u[..., 0] + Ew[..., 2] * u[..., 1]], -1)
            z = v
            for k in range(L - 2, -1, -1):   # backward; zero beyond the window
                p, nx = Pw[:, k], z[:, k + 1]
                z[:, k, 0] -= p[:, 0, 0] * nx[:, 0] + p[:, 0, 1] * nx[:, 1]
                z[:, k, 1] -= p[:, 1, 0] * nx[:, 0] + p[:, 1, 1] * nx[:, 1]
            band = np.where(inside, self.w[kc] * z[..., 0], 0.0)
            edge = np.maximum(np.abs(band[:, :2]).max(1), np.abs(band[:, -2:]).max(1))
            ok = edge <= 0.01 * self.tol * np.maximum(np.abs(band).max(1), 1e-300)
            if L >= n + 3:
                ok[:] = True
            idx = todo[ok]
            if len(idx):
                out[width] = (idx, band[ok])
                lo[idx] = kn[ok, 0]
            todo = todo[~ok]
            width *= 2
        B = max(b.shape[1] for _, b in out.values())
        band = np.zeros((N, B))
        for idx, b in out.values():
            band[idx, :b.shape[1]] = b
        return lo, band

    def rows(self, r):
        """Rows `r` of W: ``(lo, band)`` with ``W[r[k], lo[k] + p] = band[k, p]``
        (zero outside the data)."""
        r = np.asarray(r)
        if np.isinf(self.lam):
            return self._line_rows(r)
        if self._blocks is not None:
            return self._block_rows(r)
        kern = weight_kernels()
        if kern is not None:
            return self._compiled_rows(kern, r)
        n, h = self.n, self.h
        c_idx, c_coef, e_idx, e_coef = _row_terms(h, r)
        s_knot = c_idx[:, 0] - 2
        N = len(r)
        todo = np.arange(N)
        width = self.width
        lo = np.zeros(N, dtype=int)
        bands = {}
        while len(todo):
            f = self._rhs(c_idx[todo], c_coef[todo], e_idx[todo], e_coef[todo], s_knot[todo])
            z = self._solve(f, s_knot[todo], width)
            knots = s_knot[todo, None] - width + np.arange(z.shape[1])
            z = np.where((knots >= 1) & (knots <= n - 1), z, 0.0)
            edge = np.maximum(np.abs(z[:, :2]).max(1), np.abs(z[:, -2:]).max(1))
            ok = edge <= 0.01 * self.tol * np.maximum(np.abs(z).max(1), 1e-300)
            if 2 * width + 8 >= n:
                ok[:] = True
            idx = todo[ok]
            if len(idx):
                bands[width] = (idx, self._to_weights(z[ok], knots[ok], c_idx[idx], c_coef[idx]))
                lo[idx] = knots[ok, 0] - 1
            todo = todo[~ok]
            width *= 2
        L = max(b.shape[1] for _, b in bands.values())
        band = np.zeros((N, L))
        for idx, b in bands.values():
            band[idx, :b.shape[1]] = b
        return lo, band

    def _compiled_rows(self, kern, r):
        """:meth:`rows` by the compiled kernel (same operations, row by row); rows
        whose window outgrows the band are redone alone on a band twice as wide."""
        r = np.ascontiguousarray(r, dtype=np.int64).reshape(-1)
        pad = 2 * self.n + 2 * self.width + 16          # wider than any window
        if getattr(self, "_inv_pad", None) != pad:
            l0, l1, l2 = self._padded_factor(pad)
            self._inv = (1.0 / l0, l1, l2)
            self._inv_pad = pad
        N = len(r)
        lo = np.zeros(N, dtype=np.int64)
        parts = []
        todo = np.arange(N)
        B = 2 * self.width + 8
        while len(todo):
            rt = r[todo]
            lt = np.zeros(len(todo), dtype=np.int64)
            widths = np.empty(len(todo), dtype=np.int64)
            band = np.zeros((len(todo), B))
            args = self._inv + (pad, self.h, self.d, float(self.kg), float(self.kgam),
                                float(self.tol), self.width, rt, lt, band, widths)
            nthreads = parallel_launch(len(rt) * 64)    # about 1 microsecond a row
            try:
                if nthreads:
                    kern.reinsch_rows_parallel(*args, 4 * nthreads)
                else:
                    kern.reinsch_rows(*args)
            finally:
                if nthreads:
                    parallel_release()
            ok = widths >= 0
            if ok.any():
                lo[todo[ok]] = lt[ok]
                parts.append((todo[ok], band[ok], int(widths[ok].max())))
            todo = todo[~ok]
            B *= 2
        L = max([w for _, _, w in parts], default=1)
        out = np.zeros((N, L))
        for idx, b, w in parts:
            out[idx, :w] = b[:, :w]
        return lo, out

    def _to_weights(self, z, knots, c_idx, c_coef):
        """W row = c + Q z on the knots knots[0]-1 .. knots[-1]+1."""
        n = self.n
        N, L = z.shape
        kn = knots[:, 0:1] - 1 + np.arange(L + 2)          # output knots
        zp = np.zeros((N, L + 4))
        zp[:, 2:-2] = z                                     # zp[:, p + 1] at knot kn[:, p]
        # ih[k + 1] = 1 / h_k (0 outside the data); one gather serves both sides.
        ih = np.concatenate([[0.0], 1.0 / self.h, [0.0]])
        inv = ih[np.clip(kn[:, 0:1] + np.arange(L + 3), 0, n + 1)]   # 1/h_{k-1} at column p
        il, ir = inv[:, :-1], inv[:, 1:]
        wrow = zp[:, :-2] * il - zp[:, 1:-1] * (il + ir) + zp[:, 2:] * ir
        ar = np.arange(N)
        for a in range(2):
            wrow[ar, c_idx[:, a] - kn[:, 0]] += c_coef[:, a]
        wrow[(kn < 0) | (kn > n)] = 0.0
        return wrow


def reference_blocks(ww, rows):
    """Per reference, the union of its rows' windows, trimmed adaptively.

    Parameters
    ----------
    ww : WindowedWeights
    rows : ndarray of int, shape (R, r)
        Rows of W per reference, -1 for an unused slot.

    Returns
    -------
    lo : ndarray of int, shape (R,)
        First data index of each reference's block.
    weights : ndarray, shape (R, r, U)
        ``weights[a, k, p]`` is ``W[rows[a, k], lo[a] + p]`` (zero where the row
        is below ``tol`` times its largest entry, beyond the data, or unused).
        Each reference's block starts at its first entry above tolerance; ``U``
        is the widest block of the call.
    """
    rows = np.asarray(rows)
    R, r = rows.shape
    valid = rows >= 0
    uniq, inv = np.unique(np.where(valid, rows, 0), return_inverse=True)
    inv = inv.reshape(R, r)
    lo_u, band_u = ww.rows(uniq)
    B = band_u.shape[1]
    kern = weight_kernels()
    if kern is not None:
        band_u = np.ascontiguousarray(band_u, dtype=np.float64)
        lo_u = np.ascontiguousarray(lo_u, dtype=np.int64)
        first_u, last_u = np.empty_like(lo_u), np.empty_like(lo_u)
        kern.trim_rows(lo_u, band_u, float(ww.tol), first_u, last_u)
        lo = np.where(valid, first_u[inv], np.iinfo(np.int64).max).min(axis=1)
        hi = np.where(valid, last_u[inv], -1).max(axis=1)
        out = np.zeros((R, r, int((hi - lo).max()) + 1))
        kern.place_rows(lo_u, band_u, np.ascontiguousarray(inv, dtype=np.int64),
                        np.ascontiguousarray(valid), np.ascontiguousarray(uniq, dtype=np.int64),
                        ww.n, lo, out)
        return lo, out
    # Trim each row to its entries above tol, then take the union per reference.
    big = np.abs(band_u) > ww.tol * np.maximum(np.abs(band_u).max(1, keepdims=True), 1e-300)
    band_u = np.where(big, band_u, 0.0)
    first_u = lo_u + np.argmax(big, axis=1)
    last_u = lo_u + B - 1 - np.argmax(big[:, ::-1], axis=1)
    lo = np.where(valid, first_u[inv], np.iinfo(int).max).min(axis=1)
    hi = np.where(valid, last_u[inv], -1).max(axis=1)
    U = int((hi - lo).max()) + 1
    shift = lo_u[inv] - lo[:, None]                  # where each row's band starts
    out = np.zeros((R, r, max(U, B + int(shift.max()))))
    for k in range(r):
        for s in np.unique(shift[valid[:, k], k]):
            m = (shift[:, k] == s) & valid[:, k]
            if s >= 0:
                out[m, k, s:s + B] = band_u[inv[m, k]]
            else:
                out[m, k, :B + s] = band_u[inv[m, k], -s:]
    out = out[:, :, :U]
    # The truncated mass (about tol) goes back on the row's own knot: rows sum to one.
    own = np.clip(np.where(valid, uniq[inv], 0) // 2, 0, ww.n) - lo[:, None]
    own = np.clip(own, 0, U - 1)
    ar = np.arange(R)[:, None]
    out[ar, np.arange(r), own] += (1.0 - out.sum(axis=2)) * valid
    return lo, out
