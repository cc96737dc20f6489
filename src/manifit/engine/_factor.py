r"""The factorisation object of the Euclidean engine: :class:`SplineFactor`.

One object per ``(t, w, lam)`` factors the smoothing-spline system once and
offers everything the methods and the ``lam`` selection need from it: knot values
and second derivatives, Bézier controls, the dense or windowed rows of the
weight matrix, the hat diagonal and the residuals of the cross-validation
scores.  The derivation is in :mod:`manifit.engine`.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_solve_banded, cholesky_banded
from scipy.linalg.lapack import dgbtrf, dgbtrs

from ._bands import (_apply_q, _apply_qt, _band_matvec, _kkt_bands, _line_fit, _system_bands,
                     line_leverages)
from ._bezier import controls_from_knots
from ._hat import selected_inverse_sandwich

__all__ = ["SplineFactor"]

# Residuals of the Reinsch form get one step of iterative refinement above this lam / lam_u.
_REFINE_ABOVE = 1e3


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

    The hat diagonal and the windowed weight rows use the Reinsch form
    (:meth:`reinsch_factor`), whose banded Cholesky factor gives the selected
    inverse of Hutchinson and de Hoog; that form is accurate for ordinary
    spacings (see :meth:`hat_diagonal`).
    """

    def __init__(self, t, w, lam):
        h = np.diff(t)
        self.t, self.h, self.n, self.w, self.d, self.lam = t, h, len(h), w, 1.0 / w, float(lam)
        #: lam_u = mean(h)^3 / mean(1/w): the natural unit of lam for these times.
        self.unit = float(np.mean(h) ** 3 / np.mean(self.d))
        self._r_chol = None
        self._reinsch = None
        if self.n >= 2 and 0.0 < lam < np.inf:
            self.kkt, self.pg, self.pc = _kkt_bands(h, w, 1.0 / lam)
            # LU with partial pivoting, once (LAPACK gbtrf needs 3 extra rows for fill-in).
            ab = np.zeros((10, self.kkt.shape[1]))
            ab[3:] = self.kkt
            self._lu, self._piv, info = dgbtrf(ab, 3, 3)
            if info != 0:  # pragma: no cover - the saddle-point matrix is nonsingular
                raise np.linalg.LinAlgError(f"banded LU failed (info = {info})")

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
        h = self.h
        g, gam = self.knots(y)
        slope = np.diff(g, axis=0) / h[:, None]
        dg = np.empty_like(g)
        dg[:-1] = slope - h[:, None] * (2.0 * gam[:-1] + gam[1:]) / 6.0
        dg[-1] = slope[-1] + h[-1] * (gam[-2] + 2.0 * gam[-1]) / 6.0
        return g, dg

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
        r"""Dense ``G = Q A^{-1} Q^T`` (Reinsch form): the optimal objective of data
        ``z`` is ``lam z^T G z`` for ``0 < lam < inf`` (``G = W (I - S) / lam``),
        ``z^T G z`` at ``lam = inf`` (the straight-line residual) and the
        interpolation energy ``z^T Q R^{-1} Q^T z`` at ``lam = 0``.  Computed
        without cancellation; O(n^2), for small problems.
        """
        if self.n == 1:
            return np.zeros((2, 2))
        U, kg, _ = self.reinsch_factor()
        scale = 1.0 if self.lam == 0.0 or np.isinf(self.lam) else kg / self.lam
        x = cho_solve_banded((U, False), _apply_qt(self.h, np.eye(self.n + 1)),
                             check_finite=False)
        G = scale * _apply_q(self.h, x, self.n)
        return 0.5 * (G + G.T)

    # ------------------------------------------------------------- hat matrix
    def complement(self):
        """``diag(I - S)`` (zeros at ``lam = 0``), computed without cancellation."""
        if self.n == 1 or self.lam == 0.0:
            return np.zeros(self.n + 1)
        if np.isinf(self.lam):
            return 1.0 - line_leverages(self.t, self.w)
        U, kg, _ = self.reinsch_factor()
        return selected_inverse_sandwich(self.h, self.d, U) * kg

    def hat_diagonal(self):
        r"""``S_ii``, the diagonal of the hat matrix ``g = S y``, in O(n).

        :math:`S = I - k_g D Q A^{-1} Q^T` (Reinsch form, :meth:`reinsch_factor`);
        the entries of :math:`A^{-1}` within bandwidth 2 come from its banded
        Cholesky factor by the recurrence of Hutchinson and de Hoog (1985).  The
        error grows with ``lam`` as the conditioning of :math:`A` does (about
        1e-10 absolute at ``lam = 1e8 lam_u``).
        """
        if self.n == 1 or self.lam == 0.0:
            return np.ones(self.n + 1)
        if np.isinf(self.lam):
            return line_leverages(self.t, self.w)
        return 1.0 - self.complement()

    def _i_minus_s(self, z):
        """(I - S) z = kg D Q A^-1 Q^T z for z of shape (N, K)."""
        U, kg, _ = self.reinsch_factor()
        x = cho_solve_banded((U, False), _apply_qt(self.h, z), check_finite=False)
        return kg * self.d[:, None] * _apply_q(self.h, x, self.n)

    def residual_parts(self, y):
        """``(r, c)``: residuals ``y - S y`` (shape (N, K)) and ``diag(I - S)``.

        At ``lam = 0`` both vanish and their limits ``r/lam``, ``c/lam`` are
        returned instead (the criteria are ratios of degree 0).  Above 1e3 lam_u
        the residual gets one step of iterative refinement on
        ``(W + lam K) g = W y`` (relative error of ``sum(r**2)`` 1e-9 -> 5e-13 at
        ``lam = 1e8 lam_u``).
        """
        lam = self.lam
        if np.isinf(lam):
            r = y - _line_fit(self.t, y, self.w)[0]
            return r, 1.0 - line_leverages(self.t, self.w)
        U, kg, _ = self.reinsch_factor()
        nu = selected_inverse_sandwich(self.h, self.d, U)
        if lam == 0.0:
            x = cho_solve_banded((U, False), _apply_qt(self.h, y), check_finite=False)
            return self.d[:, None] * _apply_q(self.h, x, self.n), nu
        r = self._i_minus_s(y)
        if lam <= _REFINE_ABOVE * self.unit:   # error without refinement <= 1e-13 here
            return r, nu * kg
        kgv = _apply_q(self.h, cho_solve_banded((self.r_chol, False), _apply_qt(self.h, y - r),
                                                check_finite=False), self.n)
        z = self.d[:, None] * (self.w[:, None] * r - lam * kgv)
        return r - (z - self._i_minus_s(z)), nu * kg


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
