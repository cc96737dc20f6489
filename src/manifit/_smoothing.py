r"""The Euclidean engine: cubic smoothing splines as composite cubic Bézier curves.

Every method of manifit reduces, in each tangent space it works in, to one
Euclidean problem: for strictly increasing times :math:`t_0 < \dots < t_n`
(spacings :math:`h_i = t_{i+1} - t_i`), weights :math:`w_i > 0` and
:math:`\mathrm{lam} \ge 0`, find the curve :math:`f \in H^2(t_0, t_n)` that minimises

.. math::

    \sum_{i=0}^n w_i \|y_i - f(t_i)\|^2 + \mathrm{lam} \int_{t_0}^{t_n} \|f''(t)\|^2\,dt ,

exactly the problem of :func:`scipy.interpolate.make_smoothing_spline`.  The
paper's problem (1) with unit-spaced times puts its λ on the data term instead:
``lam = 1/λ`` (``lam = h**3/λ`` for a uniform spacing ``h``).

Derivation (Reinsch form, Green & Silverman 1994, §2.3)
--------------------------------------------------------
The minimiser is a natural cubic spline with knots :math:`t_i`.  Write
:math:`g_i = f(t_i)` and :math:`\gamma_i = f''(t_i)`, :math:`\gamma_0 = \gamma_n = 0`.
A piecewise cubic with these values is :math:`C^2` iff :math:`Q^T g = R \gamma`,
where :math:`Q \in \mathbb{R}^{(n+1)\times(n-1)}` has, in column :math:`j`
(:math:`1 \le j \le n-1`), the entries :math:`1/h_{j-1}`,
:math:`-1/h_{j-1} - 1/h_j`, :math:`1/h_j` in rows :math:`j-1, j, j+1`, and
:math:`R` is tridiagonal with :math:`R_{jj} = (h_{j-1} + h_j)/3`,
:math:`R_{j,j+1} = h_j/6`.  Then :math:`\int f''^2 = \gamma^T R \gamma` and the
objective becomes :math:`(y - g)^T W (y - g) + \mathrm{lam}\, \gamma^T R \gamma`
with :math:`W = \mathrm{diag}(w)`.  Its stationarity conditions give

.. math::

    (R + \mathrm{lam}\, Q^T W^{-1} Q)\,\gamma = Q^T y, \qquad
    g = y - \mathrm{lam}\, W^{-1} Q \gamma ,

the Reinsch normal equations.  They square the conditioning of ``Q`` (entries
``1/h``) and lose every digit when two times nearly coincide, so manifit solves
the equivalent saddle-point system in :math:`(g, \eta = \mathrm{lam}\,\gamma)`,

.. math::

    W g + Q \eta = W y, \qquad Q^T g - R\eta/\mathrm{lam} = 0 ,

with the unknowns interleaved so that it is banded (3 sub- and super-diagonals),
by banded LU with partial pivoting and one step of iterative refinement: O(n) per
right-hand side, at rounding level against a 40-digit reference for ordinary
spacings and for ``lam`` up to 1e12, where SciPy's B-spline solve loses digits.
``lam = inf`` (:math:`R\eta/\mathrm{lam} = 0`) is the weighted least-squares
straight line, solved in closed form; ``lam = 0`` is the interpolating natural
spline :math:`R\gamma = Q^T y`, :math:`g = y`, solved exactly.

Bézier form.  On :math:`[t_i, t_{i+1}]` the spline is the cubic Bézier curve with
control points :math:`(g_i, b_i^+, b_{i+1}^-, g_{i+1})`, where, with the knot
slopes :math:`f'(t_i)`,

.. math::

    b_i^+ = g_i + \tfrac{h_i}{3} f'(t_i)
          = \tfrac{2 g_i + g_{i+1}}{3} - \tfrac{h_i^2}{18}(2\gamma_i + \gamma_{i+1}),
    \qquad
    b_{i+1}^- = g_{i+1} - \tfrac{h_i}{3} f'(t_{i+1})
              = \tfrac{g_i + 2 g_{i+1}}{3} - \tfrac{h_i^2}{18}(\gamma_i + 2\gamma_{i+1})

(the second forms, used in the code, need no division by :math:`h_i`).

At an inner knot the junction point is the :math:`C^1` combination
:math:`g_i = (h_i b_i^- + h_{i-1} b_i^+)/(h_{i-1} + h_i)` (the paper's (17) and
(38) for :math:`h_{i-1} = h_i`).  The unknowns are stored in the paper's order
:math:`X = (p_0, b_0^+, b_1^-, b_1^+, \dots, b_{n-1}^-, b_{n-1}^+, b_n^-, p_n)`
(:math:`2n+2` rows; row :math:`2i` is :math:`b_i^-` and row :math:`2i+1` is
:math:`b_i^+` for :math:`1 \le i \le n-1`).  Since every row is a linear function
of the data that reproduces constants, ``X = weights @ y`` with rows of
``weights`` summing to one: the paper's (28) and the basis of the manifold methods.
(The paper's Appendix A.2 prints these matrices with typos; this derivation
replaces it and is checked against SciPy in the test suite.)
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_solve_banded, cholesky_banded
from scipy.linalg.lapack import dgbtrf, dgbtrs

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


class _Smoother:
    r"""The smoothing spline for fixed (t, w, lam), applied to any data.

    ``0 < lam < inf`` is solved in saddle-point form: the normal equations of
    Reinsch, ``(R + lam Q^T W^{-1} Q) gamma = Q^T y``, square the conditioning of
    ``Q`` (whose entries are ``1/h``) and fail for nearly coincident times, where
    the smoothing problem itself is harmless.  The equivalent system

    .. math::

        \begin{pmatrix} W & Q \\ Q^T & -R/\mathrm{lam} \end{pmatrix}
        \begin{pmatrix} g \\ \eta \end{pmatrix} =
        \begin{pmatrix} W y \\ 0 \end{pmatrix}, \qquad \eta = \mathrm{lam}\,\gamma,

    interleaved, is banded (3 sub- and super-diagonals) and solved by banded LU
    with partial pivoting (LAPACK ``gbsv``), plus one step of iterative
    refinement.  Against a 40-digit reference it is at rounding level for
    ordinary spacings and within a few 1e-9 when two times nearly coincide
    (``h_min / h_max = 1e-8``), where the normal equations lose every digit.
    ``lam = 0`` (interpolation, ``R gamma = Q^T y``) and ``lam = inf`` (straight
    line) are solved directly.
    """

    def __init__(self, t, w, lam):
        h = np.diff(t)
        self.t, self.h, self.n, self.w, self.d, self.lam = t, h, len(h), w, 1.0 / w, lam
        rb = _system_bands(h, self.d, 1.0, 0.0)[1:]   # R, tridiagonal (u = 1)
        self.r_chol = cholesky_banded(rb, check_finite=False)
        if 0.0 < lam < np.inf:
            self.kkt, self.pg, self.pc = _kkt_bands(h, w, 1.0 / lam)
            # LU with partial pivoting, once (LAPACK gbtrf needs 3 extra rows for fill-in).
            ab = np.zeros((10, self.kkt.shape[1]))
            ab[3:] = self.kkt
            self._lu, self._piv, info = dgbtrf(ab, 3, 3)
            if info != 0:  # pragma: no cover - the saddle-point matrix is nonsingular
                raise np.linalg.LinAlgError(f"banded LU failed (info = {info})")

    def _lu_solve(self, b):
        x, info = dgbtrs(self._lu, 3, 3, b, self._piv)
        return x

    def second_derivatives(self, g):
        """Inner second derivatives of the natural interpolating spline of g: R^-1 Q^T g."""
        return cho_solve_banded((self.r_chol, False), _apply_qt(self.h, g), check_finite=False)

    def solve(self, y):
        """Knot values g and inner second derivatives gamma of the spline of y (n+1, k)."""
        lam = self.lam
        if lam == 0.0:
            return y.copy(), self.second_derivatives(y)
        if np.isinf(lam):
            return _line_fit(self.t, y, self.w)[0], np.zeros((self.n - 1, y.shape[1]))
        rhs = np.zeros((2 * self.n, y.shape[1]))
        rhs[self.pg] = self.w[:, None] * y
        x = self._lu_solve(rhs)
        x = x + self._lu_solve(rhs - _band_matvec(self.kkt, x))
        return x[self.pg], x[self.pc] / lam

    def values(self, y):
        """Knot values g = S y of the smoothing spline of y (shape (n+1, k))."""
        return self.solve(y)[0]


def knot_values_and_second(t, y, w, lam):
    """Knot values g and second derivatives gamma (zero at both ends), (n+1, k) each."""
    n = len(t) - 1
    y = np.asarray(y, dtype=float)
    if n == 1:  # two points: the minimiser is the straight line through them
        return y.copy(), np.zeros_like(y)
    g, gam_in = _Smoother(t, w, lam).solve(y)
    gam = np.zeros((n + 1, y.shape[1]))
    gam[1:-1] = gam_in
    return g, gam


def knot_values_and_slopes(t, y, w, lam):
    """Values and first derivatives at the knots of the natural cubic smoothing spline.

    Parameters
    ----------
    t : ndarray, shape (n+1,)
        Strictly increasing times (validated by the caller).
    y : ndarray, shape (n+1, k)
        Data, one column per independent scalar problem.
    w : ndarray, shape (n+1,)
        Positive weights.
    lam : float
        Roughness weight (SciPy's convention), ``0 <= lam <= inf``.

    Returns
    -------
    g, dg : ndarray, shape (n+1, k)
        ``f(t_i)`` and ``f'(t_i)``.
    """
    h = np.diff(t)
    g, gam = knot_values_and_second(t, y, w, lam)
    slope = np.diff(g, axis=0) / h[:, None]
    dg = np.empty_like(g)
    dg[:-1] = slope - h[:, None] * (2.0 * gam[:-1] + gam[1:]) / 6.0
    dg[-1] = slope[-1] + h[-1] * (gam[-2] + 2.0 * gam[-1]) / 6.0
    return g, dg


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


def fit_controls(t, y, w, lam):
    """Bézier control points of the smoothing spline of `y` (shape (n+1, k))."""
    g, gam = knot_values_and_second(t, y, w, lam)
    return controls_from_knots(t, g, gam)


def weight_matrix(t, w, lam):
    """The weights ``W`` with ``X = W @ y`` for every data `y`; shape (2n+2, n+1).

    Each row sums to one (to rounding; the rounding is removed by adding it to
    the largest entry of the row, so that constants are reproduced exactly).
    O(n^2) time and memory: used for at most a few thousand data (beyond, the
    rows that matter come from :mod:`manifit._windowed`).
    """
    n1 = len(t)
    W = fit_controls(t, np.eye(n1), w, lam)
    rows = np.arange(W.shape[0])
    W[rows, np.argmax(np.abs(W), axis=1)] += 1.0 - W.sum(axis=1)
    return W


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
    ki = np.clip(k, 1, n - 1) if n > 1 else np.ones_like(k)
    kj = np.clip(k + 1, 1, n - 1) if n > 1 else np.ones_like(k)
    first = r4[:, 0] if n == 1 else np.where(
        _expand_like(k == 0, r4[:, 0]), r4[:, 0], junction(t, r4[:, 0], r4[:, 1], ki))
    last = r4[:, 3] if n == 1 else np.where(
        _expand_like(k + 1 == n, r4[:, 3]), r4[:, 3], junction(t, r4[:, 2], r4[:, 3], kj))
    return np.stack([first, r4[:, 1], r4[:, 2], last], axis=1)


def _expand_like(mask, arr):
    return mask.reshape(mask.shape + (1,) * (arr.ndim - mask.ndim))


def segment_controls(t, x):
    """Per-segment Bézier controls ``(P_k, b_k^+, b_{k+1}^-, P_{k+1})`` from X;
    x has shape (2n+2, ...), result (n, 4, ...)."""
    n = len(t) - 1
    k = np.arange(n)
    r4 = np.stack([x[2 * k], x[2 * k + 1], x[2 * k + 2], x[2 * k + 3]], axis=1)
    return controls_from_rows(t, r4, k)
