r"""The factorisation object of the Euclidean engine: :class:`SplineFactor`.

One object per ``(t, w, lam)`` factors the smoothing-spline system once and
offers everything the methods and the ``lam`` selection need from it: knot values
and second derivatives, Bézier controls, the dense or windowed rows of the
weight matrix, the hat diagonal and the residuals of the cross-validation
scores.  The derivation is in :mod:`manifit.engine`.
"""

from __future__ import annotations

import numpy as np
from ._lapack import cho_solve_banded, cholesky_banded
from ._lapack import dgbtrf, dgbtrs

from ._bands import (_apply_q, _apply_qt, _band_matvec, _kkt_bands, _line_fit, _system_bands,
                     line_leverages)
from .._warnings import AccuracyWarning
from .._warnings import warn as _warn
from ._bezier import controls_from_knots
from ._blocks import block_factor, hat_parts
from ._hat import selected_inverse_sandwich

__all__ = ["SplineFactor"]

# Warn when eps * h_max / h_min (the relative accuracy of the solves) exceeds this.
_SPREAD_WARN = 1e-6
# Spacings spread more than this cannot be solved in floating point (1/h^3 overflows).
_SPREAD_MAX = 1e100
# lam is its limit 0 (inf) when its effect on the fit is below this relative size
# (see effective_lam).
_NEGLIGIBLE = 1e-20


def effective_lam(t, w, lam):
    r"""`lam`, or its limit 0 or inf where the difference is below rounding.

    The smoother moves by at most about :math:`36\,\mathrm{lam}\,\max_i w_i^{-1} / h_{\min}^3`
    from interpolation (``||lam W^{-1} Q R^{-1} Q^T||``), and stays within about
    :math:`(t_n - t_0)^3 \sum_i w_i / (500\,\mathrm{lam})` of the straight line (the
    smallest roughness eigenvalue of a non-linear function); when that bound is
    below 1e-20 the limit is returned, so that subnormal or overflowing ``lam``
    (``5e-324``, ``1e300``) give the exact limits instead of NaN.
    """
    lam = float(lam)
    if not 0.0 < lam < np.inf or len(t) < 3:
        return lam
    h = np.diff(t)
    with np.errstate(over="ignore", under="ignore", divide="ignore"):
        small = float(np.float64(lam) * np.max(1.0 / w) / np.min(h) ** 3)
        big = float(np.float64(t[-1] - t[0]) ** 3 * np.sum(w) / lam)
    if small < _NEGLIGIBLE:
        return 0.0
    if big < _NEGLIGIBLE:
        return np.inf
    return lam


def check_spacings(t, h):
    """Refuse spacings spread beyond floating point (``ValueError``) and warn
    (:class:`~manifit.AccuracyWarning`) when they limit the accuracy of the solves;
    `h` = ``diff(t)``."""
    if len(h) < 2:
        return
    with np.errstate(over="ignore", divide="ignore"):
        spread = float(h.max() / h.min())
    if not spread <= _SPREAD_MAX:
        i = int(np.argmin(h))
        raise ValueError(
            f"`t` must have spacings within a factor {_SPREAD_MAX:.0e} of each other "
            f"(the smoothing system divides by them); t[{i}] = {float(t[i])!r} and "
            f"t[{i + 1}] = {float(t[i + 1])!r} are {float(h[i]):.3g} apart, the largest "
            f"spacing is {float(h.max()):.3g}: merge such times.")
    if spread * np.finfo(float).eps > _SPREAD_WARN:
        i = int(np.argmin(h))
        _warn(f"`t` has nearly coincident times (t[{i}] = {float(t[i])!r}, t[{i + 1}] = "
              f"{float(t[i + 1])!r}; largest / smallest spacing = {spread:.2e}): the fit is "
              f"accurate to about {spread * np.finfo(float).eps:.0e} relative only; "
              "merge such times (average their data, add their weights) for full "
              "accuracy.", AccuracyWarning)


def knot_slopes(h, g, gam):
    """First derivatives at the knots of the cubic spline with knot values `g` and
    second derivatives `gam` (shape (n+1, k) each) on spacings `h`."""
    slope = np.diff(g, axis=0) / h[:, None]
    dg = np.empty_like(g)
    dg[:-1] = slope - h[:, None] * (2.0 * gam[:-1] + gam[1:]) / 6.0
    dg[-1] = slope[-1] + h[-1] * (gam[-2] + 2.0 * gam[-1]) / 6.0
    return dg


class SplineFactor:
    r"""The cubic smoothing spline for fixed times, weights and ``lam``.

    Parameters
    ----------
    t : ndarray, shape (n+1,)
        Strictly increasing times (validated by the caller), ``n >= 1``.
    w : ndarray, shape (n+1,)
        Positive weights.
    lam : float
        Roughness weight (SciPy's convention), ``0 <= lam <= inf``.

    Notes
    -----
    ``0 < lam < inf`` is solved in saddle-point form: the normal equations of
    Reinsch, ``(R + lam Q^T W^{-1} Q) gamma = Q^T y``, square the conditioning of
    ``Q`` (whose entries are ``1/h``) and fail for nearly coincident times, where
    the smoothing problem itself is harmless.  The equivalent system

    .. math::

        \begin{pmatrix} W & Q \\ Q^T & -R/\mathrm{lam} \end{pmatrix}
        \begin{pmatrix} g \\ \eta \end{pmatrix} =
        \begin{pmatrix} W y \\ 0 \end{pmatrix}, \qquad \eta = \mathrm{lam}\,\gamma,

    interleaved, is banded (3 sub- and super-diagonals) and solved by banded LU
    with partial pivoting (LAPACK ``gbtrf``/``gbtrs``, factored once), plus one
    step of iterative refinement.  Against a 40-digit reference it is at rounding
    level for ordinary spacings and within a few 1e-9 when two times nearly
    coincide (``h_min / h_max = 1e-8``), where the normal equations lose every
    digit.  ``lam = 0`` (interpolation, ``R gamma = Q^T y`` with the tridiagonal,
    diagonally dominant ``R``) and ``lam = inf`` (straight line) are solved
    directly.

    The hat diagonal comes from the block :math:`LDL^T` factorisation of the same
    saddle-point matrix grouped in 2 x 2 knot blocks (:meth:`blocks`,
    :mod:`manifit.engine._blocks`: quasi-definite, so no pivoting is needed),
    finite for any times the fit accepts.  The windowed weight rows use that
    block factorisation when spacings or weights are spread (ratios above 1e3 or
    1e6), and otherwise the Reinsch form's banded Cholesky factor
    (:meth:`reinsch_factor`), as accurate there and about four times faster.
    """

    def __init__(self, t, w, lam):
        h = np.diff(t)
        #: the ``lam`` asked for; :attr:`lam` is the one solved for (its limit 0 or
        #: inf where the difference is below rounding, :func:`effective_lam`).
        self.lam_given = float(lam)
        lam = effective_lam(t, w, lam)
        self.t, self.h, self.n, self.w, self.d, self.lam = t, h, len(h), w, 1.0 / w, float(lam)
        #: lam_u = mean(h)^3 / mean(1/w): the natural unit of lam for these times.
        with np.errstate(over="ignore"):
            self.unit = float(np.mean(h) ** 3 / np.mean(self.d))
        self._r_chol = None
        self._reinsch = None
        self._blocks = None
        self._hat = None
        check_spacings(t, h)
        if self.n >= 2 and 0.0 < lam < np.inf:
            self.kkt, self.pg, self.pc = _kkt_bands(h, w, 1.0 / lam)
            # LU with partial pivoting, once (LAPACK gbtrf needs 3 extra rows for fill-in).
            ab = np.zeros((10, self.kkt.shape[1]))
            ab[3:] = self.kkt
            self._lu, self._piv, info = dgbtrf(ab, 3, 3)
            if info != 0 or not np.all(np.isfinite(self._lu)):
                raise ValueError(
                    "`w` and `lam` must keep the smoothing problem in floating-point range; "
                    f"got w in [{np.min(w):.3g}, {np.max(w):.3g}], lam = {lam:.3g} for "
                    f"spacings in [{np.min(h):.3g}, {np.max(h):.3g}].")

    def blocks(self):
        """The block factorisation of the saddle-point matrix
        (:mod:`manifit.engine._blocks`): ``(E, (b, c, q))``; ``0 < lam < inf``."""
        if self._blocks is None:
            try:
                self._blocks = block_factor(self.h, self.w, 1.0 / self.lam)
            except FloatingPointError:
                raise ValueError(
                    "`w` and `lam` must keep the smoothing problem in floating-point range; "
                    f"got w in [{np.min(self.w):.3g}, {np.max(self.w):.3g}], lam = "
                    f"{self.lam:.3g}.") from None
        return self._blocks

    # ------------------------------------------------------------------ factors
    @property
    def r_chol(self):
        """Banded Cholesky factor of the tridiagonal ``R`` (upper form)."""
        if self._r_chol is None:
            rb = _system_bands(self.h, self.d, 1.0, 0.0)[1:]   # R, tridiagonal (u = 1)
            self._r_chol = cholesky_banded(rb, check_finite=False)
        return self._r_chol

    def reinsch_factor(self):
        r"""``(U, kg, kgam)``: the upper banded Cholesky factor of the Reinsch matrix.

        ``A = R + lam Q^T D Q`` (``kg = lam``, ``kgam = 1``) for ``lam <= lam_u``,
        ``A = R/lam + Q^T D Q`` (``kg = 1``, ``kgam = 1/lam``) above, ``A = R`` at
        ``lam = 0`` and ``A = Q^T D Q`` at ``lam = inf``; then
        ``g = y - kg D Q A^-1 Q^T y`` and ``gamma = kgam A^-1 Q^T y``.
        """
        if self._reinsch is None:
            h, d, lam = self.h, self.d, self.lam
            if np.isinf(lam):
                ab, kg, kgam = _system_bands(h, d, 0.0, 1.0), 1.0, 0.0
            elif lam == 0.0:
                ab, kg, kgam = _system_bands(h, d, 1.0, 0.0), 0.0, 1.0
            elif lam <= self.unit:
                ab, kg, kgam = _system_bands(h, d, 1.0, lam), lam, 1.0
            else:
                ab, kg, kgam = _system_bands(h, d, 1.0 / lam, 1.0), 1.0, 1.0 / lam
            self._reinsch = (cholesky_banded(ab, check_finite=False), kg, kgam)
        return self._reinsch

    def _lu_solve(self, b):
        x, info = dgbtrs(self._lu, 3, 3, b, self._piv)
        return x

    # ------------------------------------------------------------------- solves
    def second_derivatives(self, g):
        """Inner second derivatives of the natural interpolating spline of g: R^-1 Q^T g."""
        return cho_solve_banded((self.r_chol, False), _apply_qt(self.h, g), check_finite=False)

    def solve(self, y):
        """Knot values ``g`` and inner second derivatives ``gamma`` of the spline of
        `y` (shape (n+1, k)); shapes (n+1, k) and (n-1, k)."""
        lam = self.lam
        y = np.asarray(y, dtype=float)
        if self.n == 1:   # two points: the straight line through them
            return y.copy(), np.zeros((0, y.shape[1]))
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
        """Knot values ``g = S y`` of the smoothing spline of `y` (shape (n+1, k))."""
        return self.solve(y)[0]

    def knots(self, y):
        """Knot values ``g`` and second derivatives ``gamma`` (zero at both ends),
        shape (n+1, k) each."""
        g, gam_in = self.solve(y)
        gam = np.zeros_like(g)
        gam[1:-1] = gam_in
        return g, gam

    def slopes(self, y):
        """Knot values ``g`` and first derivatives ``dg`` at the knots, (n+1, k) each."""
        g, gam = self.knots(y)
        return g, knot_slopes(self.h, g, gam)

    def controls(self, y):
        """Bézier control points ``X`` (shape (2n+2, k)) of the spline of `y` (n+1, k)."""
        g, gam = self.knots(y)
        return controls_from_knots(self.t, g, gam)

    # ------------------------------------------------------------------ weights
    def weights(self):
        """The dense weights ``W`` with ``X = W @ y`` for every `y`; shape (2n+2, n+1).

        Each row sums to one (the rounding is added to the largest entry of the
        row, so that constants are reproduced exactly).  O(n^2) time and memory:
        for a few thousand data at most (beyond, :meth:`windowed`).
        """
        W = self.controls(np.eye(self.n + 1))
        rows = np.arange(W.shape[0])
        W[rows, np.argmax(np.abs(W), axis=1)] += 1.0 - W.sum(axis=1)
        return W

    def windowed(self, tol):
        """Rows of the weight matrix on the windows of data they weigh
        (:class:`manifit.engine.WindowedWeights`), truncated at `tol`."""
        from ._windowed import WindowedWeights

        return WindowedWeights(self, tol)

    def energy_matrix(self):
        r"""Dense ``G``: the optimal objective of data ``z`` is ``lam z^T G z`` for
        ``0 < lam < inf`` (``G = W (I - S) / lam = Q Gamma``, with ``Gamma`` the
        second derivatives of the spline of each unit datum times its weight, from
        the saddle-point solve), ``z^T G z`` at ``lam = inf`` (the straight-line
        residual) and the interpolation energy ``z^T Q R^{-1} Q^T z`` at
        ``lam = 0``.  O(n^2), for small problems.
        """
        if self.n == 1:
            return np.zeros((2, 2))
        lam = self.lam
        if 0.0 < lam < np.inf:
            _, gam = self.solve(np.diag(self.w))
            G = _apply_q(self.h, gam, self.n)
        elif lam == 0.0:
            G = _apply_q(self.h, self.second_derivatives(np.eye(self.n + 1)), self.n)
        else:   # weighted residual of the straight line: W - W X (X^T W X)^-1 X^T W
            w = self.w
            tc = self.t - np.average(self.t, weights=w)
            a, b = w / np.sqrt(np.sum(w)), w * tc / np.sqrt(np.sum(w * tc * tc))
            G = np.diag(w) - np.outer(a, a) - np.outer(b, b)
        return 0.5 * (G + G.T)

    # ------------------------------------------------------------- hat matrix
    def _hat_parts(self):
        if self._hat is None:
            self._hat = hat_parts(self.h, self.w, 1.0 / self.lam, self.blocks())
        return self._hat

    def complement(self):
        """``diag(I - S)`` (zeros at ``lam = 0``), computed without cancellation."""
        if self.n == 1 or self.lam == 0.0:
            return np.zeros(self.n + 1)
        if np.isinf(self.lam):
            return 1.0 - line_leverages(self.t, self.w)
        return self._hat_parts()[1].copy()

    def hat_diagonal(self):
        r"""``S_ii``, the diagonal of the hat matrix ``g = S y``, in O(n).

        ``S = Sigma_gg W`` with ``Sigma`` the inverse of the saddle-point matrix,
        whose entries on the block tridiagonal pattern come from its block
        :math:`LDL^T` factorisation by the backward recurrence of Takahashi
        (:mod:`manifit.engine._blocks`).  Absolute error at rounding level for
        ordinary spacings, weights and ``lam``; about ``eps * h_max / h_min`` for
        nearly coincident times.
        """
        if self.n == 1 or self.lam == 0.0:
            return np.ones(self.n + 1)
        if np.isinf(self.lam):
            return line_leverages(self.t, self.w)
        return self._hat_parts()[0].copy()

    def residual_parts(self, y):
        """``(r, c)``: residuals ``y - S y`` (shape (N, K)) and ``diag(I - S)``.

        At ``lam = 0`` both vanish and their limits ``r/lam``, ``c/lam`` are
        returned instead (the criteria are ratios of degree 0).  For
        ``0 < lam < inf`` the residual is ``W^{-1} Q eta`` from the refined
        saddle-point solve (no cancellation against ``y``).
        """
        lam = self.lam
        y = np.asarray(y, dtype=float)
        if np.isinf(lam) or self.n == 1:
            if self.n == 1:
                return np.zeros_like(y), np.zeros(2)
            r = y - _line_fit(self.t, y, self.w)[0]
            return r, 1.0 - line_leverages(self.t, self.w)
        if lam == 0.0:
            U = np.zeros((3, self.n - 1))
            U[1:] = self.r_chol                      # R = U^T U, bandwidth 1
            nu = selected_inverse_sandwich(self.h, self.d, U)
            x = cho_solve_banded((U, False), _apply_qt(self.h, y), check_finite=False)
            return self.d[:, None] * _apply_q(self.h, x, self.n), nu
        _, gam = self.solve(y)
        r = self.d[:, None] * _apply_q(self.h, gam * lam, self.n)
        return r, self.complement()


# ------------------------------------------------------------- module helpers
def knot_values_and_second(t, y, w, lam):
    """Knot values g and second derivatives gamma (zero at both ends), (n+1, k) each."""
    return SplineFactor(t, w, lam).knots(y)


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
    return SplineFactor(t, w, lam).slopes(y)


def fit_controls(t, y, w, lam):
    """Bézier control points of the smoothing spline of `y` (shape (n+1, k))."""
    return SplineFactor(t, w, lam).controls(y)


def weight_matrix(t, w, lam):
    """The dense weights ``W`` with ``X = W @ y`` (see :meth:`SplineFactor.weights`)."""
    return SplineFactor(t, w, lam).weights()
