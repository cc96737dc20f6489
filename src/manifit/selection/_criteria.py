"""The cross-validation criteria as functions of ``lam`` (see :mod:`manifit.selection`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_lam, check_times, check_weights
from ..engine import SplineFactor, line_leverages, score_parts
from ..methods import curve_class, get_fitter

__all__ = ["hat_diagonal"]

#: The criteria, for the messages.
CRITERIA = ("gcv", "loo", "kfold")
#: Fewest points for which ``lam`` is chosen by cross-validation (as SciPy).
MIN_POINTS = 5
# Default range, in units of lam_u = mean(h)^3 / mean(1/w), and its density.
_LAM_LO = 1e-4
_LAM_HI_CAP = 1e24   # (N-1)^4 is where the fit becomes the line: N up to 1e6
_PER_DECADE = 2
# Tolerance of the refinement in log(lam).
_XATOL = 1e-4
# Leave-one-out by exact refits on manifolds up to this many points.
_LOO_EXACT_MAX = 40
# Scores below (this * eps)^2 times the data's squared size count as zero.
_ZERO_FACTOR = 1e3


def hat_diagonal(t: ArrayLike, w: ArrayLike | None, lam: float) -> NDArray[np.float64]:
    r"""Diagonal of the smoother (hat) matrix of the cubic smoothing spline, in O(n).

    The hat matrix :math:`S` maps data to the knot values of the smoothing spline
    (SciPy's ``lam`` convention), :math:`g = S y`; it depends only on the times,
    the weights and ``lam``, and it is shared by every method of manifit.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing times, at least two.
    w : array_like, shape (n,) or None
        Positive weights (None: all ones).
    lam : float
        Smoothing parameter, ``0 <= lam <= inf``.

    Returns
    -------
    ndarray, shape (n,)
        :math:`S_{ii}`.  ``lam = 0`` gives ones; ``lam = inf`` the leverages of
        the weighted least-squares line (they sum to 2).

    Warns
    -----
    AccuracyWarning
        For nearly coincident times (spacings spread by more than about 5e9),
        which limit the accuracy of the banded solve.

    See Also
    --------
    select_lam, cross_validate

    Notes
    -----
    :math:`S = I - \mathrm{lam}\, W^{-1} Q A^{-1} Q^T` with the pentadiagonal
    :math:`A = R + \mathrm{lam}\, Q^T W^{-1} Q`; the entries of :math:`A^{-1}`
    within bandwidth 2 come from its banded Cholesky factor by the recurrence of
    Hutchinson and de Hoog (1985), solved as one banded triangular system.  No
    n x n matrix is formed.  The error grows with ``lam`` as the conditioning of
    :math:`A` does (about 1e-10 absolute at ``lam = 1e8`` times
    :math:`\bar h^3 / \overline{w^{-1}}`).

    References
    ----------
    M. F. Hutchinson, F. R. de Hoog, Numer. Math. 47 (1985) 99-106.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit import hat_diagonal
    >>> t = np.array([0.0, 0.5, 1.5, 2.0, 3.5, 4.0])
    >>> s = hat_diagonal(t, None, 0.3)
    >>> bool(np.all((0 < s) & (s < 1))), round(float(s.sum()), 6)   # trace: effective dof
    (True, 3.146394)
    >>> round(float(hat_diagonal(t, None, np.inf).sum()), 12), float(hat_diagonal(t, None, 0).sum())
    (2.0, 6.0)
    """
    t = check_times(t)
    w = check_weights(w, len(t))
    lam = check_lam(lam)
    if len(t) == 2 or lam == 0.0:
        return np.ones(len(t))
    if np.isinf(lam):
        return line_leverages(t, w)
    return SplineFactor(t, w, lam).hat_diagonal()


# ------------------------------------------------------------------------ predictions
def _spline_predict(t, y, w, lam, s):
    """Euclidean smoothing spline of (t, y) at s, continued linearly outside [t0, tn]."""
    g, dg = SplineFactor(t, w, lam).slopes(y)
    k = np.clip(np.searchsorted(t, s, side="right") - 1, 0, len(t) - 2)
    h = (t[k + 1] - t[k])[:, None]
    tau = ((s - t[k]) / h[:, 0])[:, None]
    t2, t3 = tau * tau, tau * tau * tau
    out = ((2 * t3 - 3 * t2 + 1) * g[k] + (t3 - 2 * t2 + tau) * h * dg[k]
           + (3 * t2 - 2 * t3) * g[k + 1] + (t3 - t2) * h * dg[k + 1])
    lo, hi = s < t[0], s > t[-1]
    out[lo] = g[0] + (s[lo] - t[0])[:, None] * dg[0]
    out[hi] = g[-1] + (s[hi] - t[-1])[:, None] * dg[-1]
    return out


def _curve_predict(M, curve, s):
    """curve(s) inside its domain; outside, the geodesic with the end velocity."""
    t0, t1 = curve.domain
    inside = (s >= t0) & (s <= t1)
    out = np.empty((len(s),) + curve.batch_shape + tuple(M.point_shape))
    if inside.any():
        out[inside] = curve(s[inside])
    for end, mask in ((t0, s < t0), (t1, s > t1)):
        if mask.any():
            p, v = curve(end), curve(end, nu=1)
            ds = (s[mask] - end).reshape((-1,) + (1,) * p.ndim)
            out[mask] = M.exp(np.broadcast_to(p, (int(mask.sum()),) + p.shape), ds * v)
    return out


# ------------------------------------------------------------------------- criteria
def _residual_parts(t, w, lam, y):
    """``(rr, c)``: squared residual norms per point (N,) and ``diag(I - S)``; the
    compiled pass (:func:`manifit.engine.score_parts`) where it applies, else
    :meth:`SplineFactor.residual_parts` (the limits ``r/lam``, ``c/lam`` at 0)."""
    fast = score_parts(t, w, lam, y)
    if fast is not None:
        return fast
    r, c = SplineFactor(t, w, lam).residual_parts(y)
    return np.sum(r * r, axis=1), c


def _complement(t, w, lam):
    """``diag(I - S)``, by the compiled pass where it applies."""
    fast = score_parts(t, w, lam)
    return fast[1] if fast is not None else SplineFactor(t, w, lam).complement()


class _Criterion:
    """Score of one criterion as a function of lam, for checked data: of the
    curves of `method` on `M`, or (``M = method = None``) of the Euclidean
    smoothing spline of the rows of `y` (the developed data)."""

    def __init__(self, M, t, y, w, method, criterion, k):
        self.M, self.t, self.y, self.w = M, t, y, w
        self.method, self.criterion, self.k = method, criterion, k
        self.N = len(t)
        self.euclid = M is None or M.is_flat
        # the fits are the cubic smoothing spline itself: its O(n) identities hold
        self.spline = self.euclid and (method is None or curve_class(method).cubic_on_flat)
        if self.euclid:
            self.yf = y.reshape(self.N, -1)
        flat = y.reshape(self.N, -1)
        self.zero = (_ZERO_FACTOR * np.finfo(float).eps) ** 2 * float(
            np.max(np.sum(flat * flat, axis=1)))

    def __call__(self, lam):
        try:
            with np.errstate(divide="ignore", invalid="ignore"):
                return float(self._score(float(lam)))
        except np.linalg.LinAlgError:
            return np.nan

    # -- pieces
    def _fit(self, idx, lam):
        return get_fitter(self.method)(self.M, self.t[idx], self.y[idx], self.w[idx], lam,
                                       1e-15)

    def _sq_dist(self, p, q):
        """Squared distances summed over the batch, one per time; shape (m,)."""
        d2 = np.asarray(self.M.dist(p, q)) ** 2
        return d2.reshape(len(d2), -1).sum(axis=1)

    def _fit_residuals(self, lam, curve=None):
        if curve is None:
            curve = self._fit(slice(None), lam)
        return self._sq_dist(curve(self.t), self.y)

    def of_curve(self, curve, lam):
        """The score at `lam` with `curve`, the method's fit of all the data at `lam`,
        used for the residuals (GCV and approximate leave-one-out: no refit; the
        criteria made of refits refit as ``self(lam)`` does)."""
        try:
            with np.errstate(divide="ignore", invalid="ignore"):
                return float(self._score(float(lam), curve))
        except np.linalg.LinAlgError:
            return np.nan

    def _heldout(self, lam, folds):
        """Mean squared distance of held-out points to fits without them."""
        total = 0.0
        all_idx = np.arange(self.N)
        for f in folds:
            train = np.setdiff1d(all_idx, f)
            if self.spline:
                pred = _spline_predict(self.t[train], self.yf[train], self.w[train], lam,
                                       self.t[f])
                total += float(np.sum((pred - self.yf[f]) ** 2))
            else:
                curve = self._fit(train, lam)
                total += float(np.sum(self._sq_dist(_curve_predict(self.M, curve, self.t[f]),
                                                    self.y[f])))
        return total / self.N

    def _score(self, lam, curve=None):
        N = self.N
        if self.criterion == "gcv":
            if self.euclid:
                rr, c = _residual_parts(self.t, self.w, lam, self.yf)
                num = float(np.sum(rr))
                if lam > 0 and num <= self.zero:   # data the fit reproduces to rounding
                    num = 0.0
            else:
                if lam == 0.0:
                    return np.nan
                c = _complement(self.t, self.w, lam)
                num = float(np.sum(self._fit_residuals(lam, curve)))
            den = float(np.sum(c))
            return N * num / den ** 2 if den > 0 else np.nan
        if self.criterion == "loo":
            if self.spline:
                rr, c = _residual_parts(self.t, self.w, lam, self.yf)
                if lam > 0 and float(np.sum(rr)) <= self.zero:
                    return 0.0
                return float(np.mean(rr / c ** 2)) if np.all(c > 0) else np.nan
            if N <= _LOO_EXACT_MAX:
                return self._heldout(lam, [np.array([i]) for i in range(N)])
            if lam == 0.0:
                return np.nan
            c = _complement(self.t, self.w, lam)
            res = self._fit_residuals(lam, curve)
            return float(np.mean(res / c ** 2)) if np.all(c > 0) else np.nan
        return self._heldout(lam, [np.arange(j, N, self.k) for j in range(self.k)])


