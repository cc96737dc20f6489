r"""SciPy's GCV score, operation for operation, for ``select_lam(lams="scipy")``.

:func:`scipy.interpolate.make_smoothing_spline` chooses ``lam`` by bounded
Brent minimisation of its GCV score on ``(0, n)`` with the default tolerance
(``xatol = 1e-5``, absolute in ``lam``).  The score is flat near its minimum, so
two implementations that agree to rounding (the engine's, relative error about
1e-13) still send Brent along different paths once a comparison of two nearly
equal scores flips: the chosen ``lam`` then differs by up to the tolerance
(5.6e-6 relative on SciPy's GCVSPL data).  To give SciPy's ``lam`` itself,
:class:`ScipyGCV` evaluates the score with SciPy's own floating-point
operations, in SciPy's order: the natural-spline design bands ``X`` and penalty
bands :math:`W^{-1}E` of ``make_smoothing_spline``, the products
:math:`X^T W X`, :math:`X^T E` by sequential sums, the banded LU solve
(``solve_banded``) for the numerator and the Cholesky factor
(``cholesky_banded``) with the Hutchinson-de Hoog recurrence for the trace.
The loops SciPy writes per element are vectorised here where the order of the
additions allows (over independent entries) and kept sequential, in plain
floats, where it does not (the recurrence).  Each score costs O(n), a few times
faster than SciPy's own.

The replay follows SciPy 1.11 to 1.17 (``scipy.interpolate._bsplines.
_compute_optimal_gcv_parameter``); ``tests/test_scipy_gcv.py`` checks, score by
score, that the values are bit-identical to SciPy's at every ``lam`` its Brent
search visits.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import BSpline
from scipy.linalg import LinAlgError, cholesky_banded, solve_banded

__all__ = ["ScipyGCV"]


def _coeff_of_divided_diff(x):
    """Rows of ``scipy.interpolate._bsplines._coeff_of_divided_diff`` for windows ``x``.

    ``x`` has shape (m, k): one window per row; the products run in SciPy's order.
    """
    m, k = x.shape
    out = np.empty((m, k))
    for i in range(k):
        pp = np.ones(m)
        for j in range(k):
            if j != i:
                pp = pp * (x[:, i] - x[:, j])
        out[:, i] = 1.0 / pp
    return out


def _bands(x, w):
    """``X`` and ``wE`` exactly as ``make_smoothing_spline`` builds them."""
    n = x.shape[0]
    t = np.r_[[x[0]] * 3, x, [x[-1]] * 3]
    X_bspl = BSpline.design_matrix(x, t, 3)
    X = np.zeros((5, n))
    for i in range(1, 4):
        X[i, 2: -2] = X_bspl[i: i - 4, 3: -3][np.diag_indices(n - 4)]
    X[1, 1] = X_bspl[0, 0]
    X[2, :2] = ((x[2] + x[1] - 2 * x[0]) * X_bspl[0, 0], X_bspl[1, 1] + X_bspl[1, 2])
    X[3, :2] = ((x[2] - x[0]) * X_bspl[1, 1], X_bspl[2, 2])
    X[1, -2:] = (X_bspl[-3, -3], (x[-1] - x[-3]) * X_bspl[-2, -2])
    X[2, -2:] = (X_bspl[-2, -3] + X_bspl[-2, -2], (2 * x[-1] - x[-2] - x[-3]) * X_bspl[-1, -1])
    X[3, -2] = X_bspl[-1, -1]

    wE = np.zeros((5, n))
    wE[2:, 0] = _coeff_of_divided_diff(x[None, :3])[0] / w[:3]
    wE[1:, 1] = _coeff_of_divided_diff(x[None, :4])[0] / w[:4]
    if n > 4:
        j = np.arange(2, n - 2)
        win = x[j[:, None] + np.arange(-2, 3)]
        coef = (x[j + 2] - x[j - 2])[:, None] * _coeff_of_divided_diff(win)
        wE[:, 2:n - 2] = (coef / w[j[:, None] + np.arange(-2, 3)]).T
    wE[:-1, -2] = -_coeff_of_divided_diff(x[None, -4:])[0] / w[-4:]
    wE[:-2, -1] = _coeff_of_divided_diff(x[None, -3:])[0] / w[-3:]
    wE *= 6
    return X, wE


def _xt_w_y(X, w, Y):
    """SciPy's ``compute_banded_symmetric_XT_W_Y``: the 4 upper bands of X^T W Y."""
    W_Y = np.copy(Y)
    W_Y[2] *= w
    for i in range(2):
        W_Y[i, 2 - i:] *= w[:-2 + i]
        W_Y[3 + i, :-1 - i] *= w[1 + i:]
    n = X.shape[1]
    res = np.zeros((4, n))
    for j in range(min(n, 4)):
        # SciPy: res[-j-1, i+j] = sum(X[j:, i] * W_Y[:5-j, i+j]), a sequential sum
        prod = X[j:, :n - j] * W_Y[:5 - j, j:]
        acc = 0 + prod[0]
        for r in range(1, 5 - j):
            acc = acc + prod[r]
        res[-j - 1, j:] = acc
    return res


def _b_inv(A):
    """SciPy's ``compute_b_inv``: the 3 central bands of A^{-1} (row 0 zero).

    The recurrence runs in plain Python floats (IEEE doubles, as SciPy's numpy
    scalars), in SciPy's order.
    """
    U = cholesky_banded(A)
    for i in range(2, 5):
        U[-i, i - 1:] /= U[-1, :-i + 1]
    D = (1. / (U[-1]) ** 2).tolist()
    n = U.shape[1]
    u = [None] + [U[-k - 1].tolist() for k in (1, 2, 3)]   # u[k][i]: U[-k-1, i]
    b = [[0.0] * n for _ in range(4)]                      # b[d][i]: B[-d-1, i]
    for i in range(n - 1, -1, -1):
        rng = min(3, n - i - 1)
        for j in range(rng, -1, -1):
            s = 0.
            if j == 0:
                for k in range(1, rng + 1):
                    s -= u[k][i + k] * b[k][i + k]
                s += D[i]
                b[0][i] = s
            else:
                for k in range(1, rng + 1):
                    diag = abs(k - j)
                    s -= u[k][i + k] * b[diag][i + min(k, j) + diag]
                b[j][i + j] = s
    B = np.zeros((4, n))
    B[1:] = np.array(b[2::-1])    # SciPy zeroes row 0, the third superdiagonal
    return B


class ScipyGCV:
    """SciPy's GCV score of Euclidean data as a function of ``lam``.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Strictly increasing times, ``n >= 5``.
    y : ndarray, shape (n, m)
        Data, one column per coordinate.
    w : ndarray, shape (n,)
        Positive weights.

    Notes
    -----
    For one column the value is SciPy's ``_gcv(lam, ...)`` bit for bit; for
    several columns the numerators add (SciPy itself chooses one ``lam`` per
    column).  A Cholesky failure (SciPy: "Seems like the problem is ill-posed")
    gives ``nan``.
    """

    def __init__(self, x, y, w):
        self.x = np.ascontiguousarray(x, dtype=float)
        self.y = np.ascontiguousarray(np.asarray(y, dtype=float).reshape(len(self.x), -1))
        self.w = np.ascontiguousarray(w, dtype=float)
        self.n = n = self.x.shape[0]
        self.X, self.wE = _bands(self.x, self.w)
        self.XtWX = _xt_w_y(self.X, self.w, self.X)
        self.XtE = _xt_w_y(self.X, self.w, self.wE)
        # rows and columns of the numerator's sum res[i] = sum_j tmp[j, i+2-j]
        self._rows = [np.arange(max(0, j - 2), min(n, n - 2 + j)) for j in range(5)]

    def _numerator(self, lam):
        n = self.n
        A = self.X + lam * self.wE
        total = 0.0
        for col in self.y.T:
            c = solve_banded((2, 2), A, np.ascontiguousarray(col))
            tmp = self.wE * c
            res = np.zeros(n)
            for j, i in enumerate(self._rows):
                res[i] += tmp[j, i + 2 - j]
            total += np.linalg.norm(lam * res) ** 2 / n
        return total

    def __call__(self, lam):
        lam = float(lam)
        numer = self._numerator(lam)
        lhs = self.XtWX + lam * self.XtE
        try:
            b_banded = _b_inv(lhs)
        except LinAlgError:
            return np.nan
        tr = b_banded * self.XtWX
        tr[:-1] *= 2
        denom = (1 - sum(sum(tr)) / self.n) ** 2
        return numer / denom
