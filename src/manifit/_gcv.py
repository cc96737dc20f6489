r"""Choosing ``lam`` automatically: generalized and leave-one-out cross-validation.

Every fitting method of manifit applies, in tangent spaces, the weights of one
Euclidean smoothing spline, and these depend only on the times :math:`t`, the
weights :math:`w` and ``lam`` (:mod:`manifit._smoothing`).  So does the
*smoother (hat) matrix* :math:`S`, the linear map from data to knot values of
the Euclidean spline, :math:`g = S y`.  This module computes the diagonal of
:math:`S` in O(n), defines the cross-validation criteria on any manifold, and
searches ``lam``.

The hat matrix (Reinsch form)
-----------------------------
With the notation of :mod:`manifit._smoothing` (:math:`N = n + 1` points,
:math:`W = \mathrm{diag}(w)`, :math:`D = W^{-1}`, the banded :math:`Q` and
:math:`R`),

.. math::

    S = (W + \mathrm{lam}\, Q R^{-1} Q^T)^{-1} W
      = I - \mathrm{lam}\, D Q A^{-1} Q^T, \qquad
    A = R + \mathrm{lam}\, Q^T D Q ,

(Woodbury), :math:`A` symmetric positive definite and pentadiagonal.  Hence

.. math::

    (I - S)_{ii} = \mathrm{lam}\, d_i \sum_{|j - k| \le 2} Q_{ij}\, (A^{-1})_{jk}\, Q_{ik} ,

since row :math:`i` of :math:`Q` has its nonzeros in columns :math:`i-2, i-1, i`:
only the entries of :math:`A^{-1}` within bandwidth 2 are needed (a *selected
inverse*).  From the banded Cholesky factor :math:`A = U^T U`, the identity
:math:`U A^{-1} = U^{-T}` (lower triangular with diagonal :math:`1/U_{ii}`) gives,
for :math:`j \ge i` and :math:`a_i = U_{i,i+1}/U_{ii}`, :math:`b_i = U_{i,i+2}/U_{ii}`,

.. math::

    \Sigma_{ij} + a_i \Sigma_{i+1,j} + b_i \Sigma_{i+2,j} = \delta_{ij} / U_{ii}^2,
    \qquad \Sigma = A^{-1},

the recurrence of Hutchinson and de Hoog (1985), run backwards from
:math:`i = n-2` for :math:`j = i, i+1, i+2`.  It is a unit upper triangular
banded system (bandwidth 4) in the :math:`3(n-1)` unknowns
:math:`(\Sigma_{ii}, \Sigma_{i,i+1}, \Sigma_{i,i+2})`, solved by one call of
LAPACK ``dtbtrs``: O(n) work, no n x n matrix, and the same rounding as the
sequential recurrence.  (Orderings that vectorise the recurrence, such as cyclic
reduction, lose several more digits at large ``lam`` and were rejected.)  As in
the engine, large ``lam`` uses :math:`A' = R/\mathrm{lam} + Q^T D Q`, with
:math:`I - S = D Q A'^{-1} Q^T`.

Accuracy.  The criteria need :math:`1 - S_{ii}` and :math:`\operatorname{tr}(I - S)`,
which this computes directly (no cancellation against 1).  The relative error
grows with :math:`c = \mathrm{lam}/\mathrm{lam}_u`, :math:`\mathrm{lam}_u =
\bar h^3 / \overline{w^{-1}}`, as the banded system's conditioning does; measured
against columns of :math:`S` from the engine's refined solves (n = 1e4): 5e-13,
4e-10, 1e-8 at :math:`c` = 1e4, 1e8, 1e10 for uniform times, about 100 times
more for spacings varying 40-fold.
:func:`hat_diagonal` returns :math:`S_{ii} = 1 - (I - S)_{ii}`.

Limits: ``lam = 0`` gives :math:`S = I`; ``lam = inf`` the weighted least-squares
line, :math:`S_{ii} = w_i / \sum w + w_i \tau_i^2 / \sum_j w_j \tau_j^2` with
:math:`\tau = t - \bar t_w` (trace 2).

The criteria
------------
*GCV*, exactly as :func:`scipy.interpolate.make_smoothing_spline` defines it for
``lam=None`` (Craven and Wahba 1979; Wahba 1990, Chapter 4):

.. math::

    V(\mathrm{lam}) = \frac{\frac1N \sum_i \|r_i\|^2}{\big(1 - \operatorname{tr} S / N\big)^2}
    = \frac{N \sum_i \|r_i\|^2}{\big(\operatorname{tr}(I - S)\big)^2} .

Note SciPy's weighting convention: the residuals are **not** weighted (the
weights enter through the fit and :math:`S` only; Wahba's weighted GCV would use
:math:`\sum_i w_i \|r_i\|^2`).  We follow SciPy so that both choose the same
``lam`` on Euclidean data.

On a manifold the residual of data point :math:`d_i` is the tangent vector
:math:`r_i = \log_{B(t_i)} d_i` of the fitted curve :math:`B`, so
:math:`\|r_i\| = \operatorname{dist}(B(t_i), d_i)`.  The fits are linear in
tangent-space coordinates with the weights of :math:`S`: to first order in the
residuals, the data-to-fit map of every method is :math:`S` acting on each
coordinate, so :math:`\operatorname{tr} S` is its effective number of parameters
per coordinate and

.. math::

    V_M(\mathrm{lam}) = \frac{N \sum_i \sum_b \operatorname{dist}^2(B_b(t_i), d_{ib})}
                             {\big(\operatorname{tr}(I - S)\big)^2} ,

summed over the batch :math:`b` of curves fitted together: **one** ``lam`` for
the whole batch (for vector data Wahba's vector GCV divides both sums by the
dimension, which leaves the minimiser unchanged).  SciPy instead chooses one
``lam`` per column of a 2-D ``y``; the two agree for a single column.  In the
Euclidean case :math:`V_M = V` exactly (every method passes through the knot
values :math:`g` of the spline, also ``"bl1"`` and ``"bl2"``), and the residuals
:math:`y - g` are computed by the engine in O(n).

*Leave-one-out* (ordinary cross-validation),

.. math::

    V_0(\mathrm{lam}) = \frac1N \sum_i \sum_b
        \operatorname{dist}^2\big(B^{[-i]}_b(t_i), d_{ib}\big),

with :math:`B^{[-i]}` fitted without point :math:`i`.  In the Euclidean case,
for the methods equal to the cubic smoothing spline, the identity
:math:`y_i - f^{[-i]}(t_i) = r_i / (1 - S_{ii})` (Craven and Wahba 1979; Green
and Silverman 1994, Section 3.2) gives it in O(n).  It holds at the two end
points too, because :math:`f^{[-i]}`, the minimiser over the whole interval, is
the spline of the other points continued *linearly* beyond its end knots.
Held-out points outside the domain of a refitted curve are therefore predicted
along the geodesic with the end velocity,
:math:`\exp_{B(t_e)}\big((s - t_e)\, \dot B(t_e)\big)`, which is that linear
continuation in the Euclidean case (not ``curve(s, extrapolate=True)``, which
continues the end cubic).  On other manifolds, and for ``"bl1"``/``"bl2"``,
:math:`V_0` is computed by exact refits (``n`` fits per ``lam``) up to
``_LOO_EXACT_MAX`` = 40 points, and beyond that by the first-order identity
:math:`\operatorname{dist}^2(B(t_i), d_i) / (1 - S_{ii})^2`.

*k-fold*: the folds are interleaved, :math:`F_j = \{i : i \equiv j \pmod k\}`
(deterministic; each fold spans the whole time range, so held-out points are
mostly interpolated, whereas contiguous blocks would measure extrapolation over
gaps of :math:`N/k` points and favour large ``lam``), and

.. math::

    V_k(\mathrm{lam}) = \frac1N \sum_j \sum_{i \in F_j} \sum_b
        \operatorname{dist}^2\big(B^{[-F_j]}_b(t_i), d_{ib}\big).

``k = N`` is leave-one-out by exact refits.

The search
----------
The default range is log-spaced, two values per decade, from
:math:`10^{-4}\,\mathrm{lam}_u` (an equivalent-kernel bandwidth of
:math:`\bar h/10`; :math:`\operatorname{tr} S \approx N`) to
:math:`\mathrm{lam}_u \min((N-1)^4, 10^{12})`: :math:`(N-1)^4\, \mathrm{lam}_u`
is a bandwidth of the whole time span (:math:`\operatorname{tr} S \approx 2.002`),
and :math:`10^{12}` caps the condition number of the banded system (for
:math:`N \gtrsim 1000` the upper end then keeps a few degrees of freedom more
than the straight line).  The range scales with the data, so the choice is
equivariant: times scaled by :math:`c` give ``lam`` scaled by :math:`c^3`.  The
grid value chosen is refined by bounded Brent minimisation in
:math:`\log \mathrm{lam}` between its two neighbours
(:func:`scipy.optimize.minimize_scalar`, ``xatol`` 1e-4, far below the
statistical uncertainty of ``lam``); at an end of the grid
that end is returned.  The grid value chosen is the smallest of the local minima
of the scores, where the *lower* end counts only if there is no other local
minimum.  GCV tends to the finite limit
:math:`N \|D Q R^{-1} Q^T y\|^2 / \operatorname{tr}(D Q R^{-1} Q^T)^2` as
``lam -> 0``, and with a few dozen points this interpolating limit is sometimes
below the interior minimum (the known undersmoothing of GCV in small samples, Wahba 1990,
Chapter 4; here 1 of 5 random test sets of 8 to 80 points): a global
search would then interpolate the noise, where SciPy's local search from the
middle of its interval finds the interior minimum.  At the upper end no such
exception is made (data on a line with noise are best fitted by the line).  Ties
go to the larger ``lam``.

SciPy instead runs bounded Brent on ``lam`` itself in :math:`(0, N)` with its
default tolerance ``xatol = 1e-5`` (absolute), which is accurate to about
:math:`10^{-5}` in ``lam`` (1e-4 relative for typical ``lam`` ~ 1e-3), and is
not scale-equivariant (times in milliseconds need ``lam`` ~ 1e9 times larger,
outside its interval).  ``lams="scipy"`` replays that search exactly, so that
``lam`` matches SciPy's to rounding.

Degenerate data: if every score is zero to rounding (constant data, data on one
straight line or geodesic), every ``lam`` fits equally and the largest value of
the grid is returned.  Cross-validation needs at least 5 points (as SciPy); the
weights must be positive (zero weights are rejected by the input checks: drop
those points instead).  A ``lam`` for which the banded Cholesky factorisation
fails scores ``nan`` and is skipped.  At ``lam = 0`` the Euclidean GCV and LOO
scores are their limits as ``lam -> 0`` (both ratios are 0/0 at ``lam = 0``);
on other manifolds GCV and approximate LOO are ``nan`` there.

References
----------
M. F. Hutchinson, F. R. de Hoog, "Smoothing noisy data with spline functions",
Numer. Math. 47 (1985) 99-106.
P. Craven, G. Wahba, "Smoothing noisy data with spline functions: estimating the
correct degree of smoothing by the method of generalized cross-validation",
Numer. Math. 31 (1979) 377-403.
G. Wahba, *Spline Models for Observational Data*, SIAM (1990), Chapter 4.
P. J. Green, B. W. Silverman, *Nonparametric Regression and Generalized Linear
Models*, Chapman & Hall (1994), Chapter 3.
P.-Y. Gousenbourger, E. Massart, P.-A. Absil (2018), who leave lam to "the user
or the algorithm itself, e.g., through a cross-validation procedure".
"""

from __future__ import annotations

import operator

import numpy as np
from scipy.linalg import cho_solve_banded, cholesky_banded
from scipy.linalg.lapack import dtbtrs
from scipy.optimize import minimize_scalar

from ._smoothing import _apply_q, _apply_qt, _line_fit, _q_bands, _system_bands
from ._validation import _as_float_array, check_data, check_lam, check_times, check_weights

__all__ = ["cross_validate", "select_lam", "hat_diagonal"]

#: The criteria, for the messages.
CRITERIA = ("gcv", "loo", "kfold")
#: Fewest points for which ``lam`` is chosen by cross-validation (as SciPy).
MIN_POINTS = 5
# Default range, in units of lam_u = mean(h)^3 / mean(1/w), and its density.
_LAM_LO = 1e-4
_LAM_HI_CAP = 1e12
_PER_DECADE = 2
# Residuals get one step of iterative refinement above this lam / lam_u.
_REFINE_ABOVE = 1e3
# Tolerance of the refinement in log(lam).
_XATOL = 1e-4
# Leave-one-out by exact refits on manifolds up to this many points.
_LOO_EXACT_MAX = 40
# Methods that are exactly the cubic smoothing spline on Euclidean data.
_SPLINE_METHODS = ("blend", "bezier", "bezier-midpoint", "tangent")
# Scores below (this * eps)^2 times the data's squared size count as zero.
_ZERO_FACTOR = 1e3


# --------------------------------------------------------------------------- hat matrix
def _selected_inverse(U):
    """Bands 0, 1, 2 of A^-1 from the upper banded Cholesky factor U (3, m) of A.

    Hutchinson-de Hoog: for j >= i, Sigma_ij + a_i Sigma_{i+1,j} + b_i Sigma_{i+2,j}
    = delta_ij / U_ii^2.  The unknowns (Sigma_ii, Sigma_{i,i+1}, Sigma_{i,i+2}) at
    positions 3i, 3i+1, 3i+2 form a unit upper triangular system of bandwidth 4.
    """
    m = U.shape[1]
    u = U[2]
    a = np.zeros(m)
    b = np.zeros(m)
    a[:-1] = U[1, 1:] / u[:-1]
    b[:-2] = U[0, 2:] / u[:-2]
    kd = 4
    ab = np.zeros((kd + 1, 3 * m), order="F")   # ab[kd + r - c, c] = T[r, c]; no copy
    ab[kd] = 1.0
    ab[kd - 1, 1::3] = a                 # row 3i:   + a_i Sigma_{i,i+1}     (column 3i+1)
    ab[kd - 2, 2::3] = b                 #           + b_i Sigma_{i,i+2}     (column 3i+2)
    ab[kd - 2, 3::3] = a[:-1]            # row 3i+1: + a_i Sigma_{i+1,i+1}   (column 3i+3)
    ab[kd - 3, 4::3] = b[:-1]            #           + b_i Sigma_{i+1,i+2}   (column 3i+4)
    ab[kd - 2, 4::3] = a[:-1]            # row 3i+2: + a_i Sigma_{i+1,i+2}   (column 3i+4)
    ab[kd - 4, 6::3] = b[:-2]            #           + b_i Sigma_{i+2,i+2}   (column 3i+6)
    rhs = np.zeros((3 * m, 1))
    rhs[0::3, 0] = 1.0 / (u * u)
    x, info = dtbtrs(ab, rhs, uplo="U", trans="N", diag="U")
    if info != 0:  # pragma: no cover - unit diagonal: cannot be singular
        raise np.linalg.LinAlgError(f"dtbtrs failed with info = {info}")
    x = x[:, 0]
    return x[0::3], x[1::3][:m - 1], x[2::3][:max(m - 2, 0)]


def _sandwich(h, d, s0, s1, s2):
    """diag(D Q Sigma Q^T) from the bands of Sigma (lengths m, m-1, m-2)."""
    qa, qb, qc = _q_bands(h)
    m = len(qa)
    n1 = m + 2
    q2 = np.zeros(n1)
    q1 = np.zeros(n1)
    q0 = np.zeros(n1)
    q2[:m] = qa          # Q[i, i]     (column i)
    q1[1:m + 1] = qb     # Q[i, i - 1]
    q0[2:] = qc          # Q[i, i - 2]
    z = np.zeros
    p0 = np.concatenate([z(2), s0, z(2)])        # p0[j + 2] = Sigma_jj
    p1 = np.concatenate([z(2), s1, z(3)])        # p1[j + 2] = Sigma_{j,j+1}
    p2 = np.concatenate([z(2), s2, z(4)])        # p2[j + 2] = Sigma_{j,j+2}
    a0, a1, a2 = p0[:n1], p0[1:n1 + 1], p0[2:n1 + 2]
    val = (q0 * q0 * a0 + q1 * q1 * a1 + q2 * q2 * a2
           + 2.0 * (q0 * q1 * p1[:n1] + q1 * q2 * p1[1:n1 + 1] + q0 * q2 * p2[:n1]))
    return d * val


def _line_leverages(t, w):
    tc = t - np.average(t, weights=w)
    return w / np.sum(w) + w * tc * tc / np.sum(w * tc * tc)


class _Reinsch:
    """The Reinsch system for fixed (t, w); factored for each lam on demand."""

    def __init__(self, t, w):
        self.t, self.w = t, w
        self.h = np.diff(t)
        self.d = 1.0 / w
        self.n = len(self.h)                     # segments; N = n + 1 points
        self.unit = np.mean(self.h) ** 3 / np.mean(self.d)   # lam_u
        self._r_chol = None

    @property
    def r_chol(self):
        if self._r_chol is None:
            rb = _system_bands(self.h, self.d, 1.0, 0.0)[1:]
            self._r_chol = cholesky_banded(rb, check_finite=False)
        return self._r_chol

    def factor(self, lam):
        """(U, eta): Cholesky factor of A (gamma form, lam = 0 included) or A' (eta form)."""
        eta = lam > self.unit        # the engine's switch: lam mean(d) / mean(h)^3 > 1
        if lam == 0.0:
            ab = _system_bands(self.h, self.d, 1.0, 0.0)
        elif eta:
            ab = _system_bands(self.h, self.d, 1.0 / lam, 1.0)
        else:
            ab = _system_bands(self.h, self.d, 1.0, lam)
        return cholesky_banded(ab, check_finite=False), eta

    def nu(self, U):
        """diag(D Q A^-1 Q^T) for the factor U."""
        return _sandwich(self.h, self.d, *_selected_inverse(U))

    def complement(self, lam):
        """diag(I - S) (zeros at lam = 0)."""
        if self.n == 1 or lam == 0.0:
            return np.zeros(self.n + 1)
        if np.isinf(lam):
            return 1.0 - _line_leverages(self.t, self.w)
        U, eta = self.factor(lam)
        return self.nu(U) * (1.0 if eta else lam)

    def _i_minus_s(self, U, eta, lam, z):
        """(I - S) z = coef D Q A^-1 Q^T z for z of shape (N, K)."""
        x = cho_solve_banded((U, False), _apply_qt(self.h, z), check_finite=False)
        out = self.d[:, None] * _apply_q(self.h, x, self.n)
        return out if eta else lam * out

    def parts(self, lam, y):
        """(r, c): residuals y - S y (shape (N, K)) and diag(I - S).

        At lam = 0 both vanish and their limits r/lam, c/lam are returned instead
        (the criteria are ratios of degree 0).  Above 1e3 lam_u the residual gets
        one step of iterative refinement on (W + lam K) g = W y, as the engine does
        (relative error of sum(r**2) 1e-9 -> 5e-13 at lam = 1e8 lam_u).
        """
        if np.isinf(lam):
            r = y - _line_fit(self.t, y, self.w)[0]
            return r, 1.0 - _line_leverages(self.t, self.w)
        U, eta = self.factor(lam)
        nu = self.nu(U)
        if lam == 0.0:
            x = cho_solve_banded((U, False), _apply_qt(self.h, y), check_finite=False)
            return self.d[:, None] * _apply_q(self.h, x, self.n), nu
        r = self._i_minus_s(U, eta, lam, y)
        if not eta:
            return r, nu * lam
        if lam <= _REFINE_ABOVE * self.unit:   # error without refinement <= 1e-13 here
            return r, nu
        kg = _apply_q(self.h, cho_solve_banded((self.r_chol, False), _apply_qt(self.h, y - r),
                                               check_finite=False), self.n)
        z = self.d[:, None] * (self.w[:, None] * r - lam * kg)
        return r - (z - self._i_minus_s(U, eta, lam, z)), nu


def hat_diagonal(t, w, lam):
    r"""Diagonal of the smoother (hat) matrix of the cubic smoothing spline, in O(n).

    The hat matrix :math:`S` maps data to the knot values of the smoothing spline
    (SciPy's ``lam`` convention), :math:`g = S y`; it depends only on the times,
    the weights and ``lam``, and it is shared by every method of manifit.

    Parameters
    ----------
    t : array_like, shape (n+1,)
        Strictly increasing times, at least two.
    w : array_like, shape (n+1,) or None
        Positive weights (None: all ones).
    lam : float
        Smoothing parameter, ``0 <= lam <= inf``.

    Returns
    -------
    ndarray, shape (n+1,)
        :math:`S_{ii}`.  ``lam = 0`` gives ones; ``lam = inf`` the leverages of
        the weighted least-squares line (they sum to 2).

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
    :math:`\bar h^3 / \overline{w^{-1}}`, see :mod:`manifit._gcv`).

    References
    ----------
    M. F. Hutchinson, F. R. de Hoog, Numer. Math. 47 (1985) 99-106.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit._gcv import hat_diagonal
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
        return _line_leverages(t, w)
    return 1.0 - _Reinsch(t, w).complement(lam)


# ------------------------------------------------------------------------ predictions
def _spline_predict(t, y, w, lam, s):
    """Euclidean smoothing spline of (t, y) at s, continued linearly outside [t0, tn]."""
    from ._smoothing import knot_values_and_slopes

    g, dg = knot_values_and_slopes(t, y, w, lam)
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
class _Criterion:
    """Score of one criterion as a function of lam, for validated data."""

    def __init__(self, M, t, y, w, method, criterion, k):
        from .manifolds import Euclidean

        self.M, self.t, self.y, self.w = M, t, y, w
        self.method, self.criterion, self.k = method, criterion, k
        self.N = len(t)
        self.reinsch = _Reinsch(t, w)
        self.euclid = isinstance(M, Euclidean) and method != "unwrap"
        self.spline = self.euclid and method in _SPLINE_METHODS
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
        from ._fit import make_smoothing_spline

        return make_smoothing_spline(self.M, self.t[idx], self.y[idx], self.w[idx], lam=lam,
                                     method=self.method)

    def _sq_dist(self, p, q):
        """Squared distances summed over the batch, one per time; shape (m,)."""
        d2 = np.asarray(self.M.dist(p, q)) ** 2
        return d2.reshape(len(d2), -1).sum(axis=1)

    def _fit_residuals(self, lam):
        curve = self._fit(slice(None), lam)
        return self._sq_dist(curve(self.t), self.y)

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

    def _score(self, lam):
        N = self.N
        if self.criterion == "gcv":
            if self.euclid:
                r, c = self.reinsch.parts(lam, self.yf)
                num = float(np.sum(r * r))
            else:
                if lam == 0.0:
                    return np.nan
                c = self.reinsch.complement(lam)
                num = float(np.sum(self._fit_residuals(lam)))
            den = float(np.sum(c))
            return N * num / den ** 2 if den > 0 else np.nan
        if self.criterion == "loo":
            if self.spline:
                r, c = self.reinsch.parts(lam, self.yf)
                return float(np.mean(np.sum(r * r, axis=1) / c ** 2)) if np.all(c > 0) else np.nan
            if N <= _LOO_EXACT_MAX:
                return self._heldout(lam, [np.array([i]) for i in range(N)])
            if lam == 0.0:
                return np.nan
            c = self.reinsch.complement(lam)
            return float(np.mean(self._fit_residuals(lam) / c ** 2)) if np.all(c > 0) else np.nan
        return self._heldout(lam, [np.arange(j, N, self.k) for j in range(self.k)])


# --------------------------------------------------------------------------- search
def _default_grid(t, w):
    """Log-spaced lams from 1e-4 lam_u to lam_u min((N-1)^4, 1e12), 2 per decade."""
    N = len(t)
    unit = np.mean(np.diff(t)) ** 3 / np.mean(1.0 / w)
    lo = _LAM_LO
    hi = min(float(N - 1) ** 4, _LAM_HI_CAP)
    num = int(np.ceil(_PER_DECADE * np.log10(hi / lo))) + 1
    return unit * np.logspace(np.log10(lo), np.log10(hi), num)


def _best_index(scores):
    """Index of the chosen grid value (see the module notes, "The search").

    The smallest of the local minima of the scores, where the lower end of the
    grid only counts if there is no other local minimum; ties go to the larger lam.
    """
    s = np.where(np.isfinite(scores), scores, np.inf)
    left = np.concatenate([[np.inf], s[:-1]])
    right = np.concatenate([s[1:], [np.inf]])
    cand = np.flatnonzero(np.isfinite(s) & (s <= left) & (s <= right))
    if len(cand) > 1 and cand[0] == 0:
        cand = cand[1:]
    best = s[cand].min()
    return int(cand[s[cand] == best][-1])


def _search(score, grid):
    grid = np.sort(np.asarray(grid, dtype=float))
    scores = np.array([score(lam) for lam in grid])
    finite = np.isfinite(scores)
    if not finite.any():
        raise ValueError("`lams` must contain a value with a finite score; every lam gave nan "
                         "(lam = 0 has no GCV on a manifold, or the fits failed).")
    if np.max(scores[finite]) <= score.zero:
        return float(grid[finite][-1]), grid, scores      # every lam fits to rounding
    i = _best_index(scores)
    lam = float(grid[i])
    if 0 < i < len(grid) - 1 and grid[i - 1] > 0 and np.isfinite(grid[i + 1]):
        def f(x):
            v = score(lam * np.exp(x))
            return v if np.isfinite(v) else np.inf

        res = minimize_scalar(f, bounds=(np.log(grid[i - 1] / lam), np.log(grid[i + 1] / lam)),
                              method="bounded", options={"xatol": _XATOL})
        if np.isfinite(res.fun) and res.fun <= scores[i]:
            lam = float(lam * np.exp(res.x))
    return lam, grid, scores


def _search_scipy(score):
    """SciPy's search: bounded Brent on lam in (0, N) with its default tolerance."""
    seen = {}

    def f(lam):
        v = score(lam)
        seen[float(lam)] = v
        return v if np.isfinite(v) else np.inf

    res = minimize_scalar(f, bounds=(0, score.N), method="bounded")
    if not res.success:  # pragma: no cover - SciPy raises the same way
        raise ValueError(f"Unable to find minimum of the {score.criterion} function: {res.message}")
    grid = np.array(sorted(seen))
    return float(res.x), grid, np.array([seen[g] for g in grid])


# ----------------------------------------------------------------------- validation
def _check_criterion(criterion):
    if not isinstance(criterion, str):
        raise TypeError(f"`criterion` must be a string; got {type(criterion).__name__}.")
    if criterion not in CRITERIA:
        raise ValueError(f"`criterion` must be one of {', '.join(map(repr, CRITERIA))}; "
                         f"got criterion = {criterion!r}.")
    return criterion


def _check_k(k, n):
    if isinstance(k, (bool, np.bool_)):
        raise TypeError("`k` must be an integer; got bool.")
    try:
        k = operator.index(k)
    except TypeError:
        raise TypeError(f"`k` must be an integer; got {type(k).__name__}.") from None
    if not 2 <= k <= n:
        raise ValueError(f"`k` must satisfy 2 <= k <= n = {n} (the number of points); got k = {k}.")
    return k


def _check_lams(lams, allow_scipy=False):
    if lams is None:
        return None
    if isinstance(lams, str):
        if allow_scipy and lams == "scipy":
            return lams
        extra = ", None or 'scipy'" if allow_scipy else " or None"
        raise ValueError(f"`lams` must be an array of values >= 0{extra}; got lams = {lams!r}.")
    a = _as_float_array(lams, "lams")
    if a.ndim != 1 or a.size == 0:
        raise ValueError(f"`lams` must be a non-empty 1-D array; got lams.shape = {a.shape}.")
    return np.array([check_lam(x, name=f"lams[{i}]") for i, x in enumerate(a)])


def _prepare(M, t, y, w, method, criterion, k):
    from ._fit import _check_method, _coerce_data
    from .manifolds import as_manifold

    M = as_manifold(M)
    method = _check_method(method)
    criterion = _check_criterion(criterion)
    t = check_times(t)
    if len(t) < MIN_POINTS:
        raise ValueError(f"`t` must have at least {MIN_POINTS} entries to choose `lam` by "
                         f"cross-validation (`lam=None`); got {len(t)}.")
    y = check_data(M, _coerce_data(M, y), len(t))
    w = check_weights(w, len(t))
    k = _check_k(k, len(t)) if criterion == "kfold" else k
    return M, t, y, w, method, criterion, k


# ------------------------------------------------------------------------ public API
def select_lam(M, t, y, w=None, method="blend", criterion="gcv", k=5, lams=None):
    r"""Choose the smoothing parameter by cross-validation.

    Parameters
    ----------
    M : Manifold
        The manifold of the data.
    t : array_like, shape (n+1,)
        Strictly increasing times, at least 5.
    y : array_like, shape (n+1, *batch, *M.point_shape)
        Data; one ``lam`` is chosen for the whole batch (the scores sum over it).
    w : array_like, shape (n+1,), optional
        Positive weights (default all ones); zero weights are not allowed.
    method : str, optional
        Fitting method of :func:`manifit.make_smoothing_spline` (default
        ``"blend"``).
    criterion : {"gcv", "loo", "kfold"}, optional
        Generalized cross-validation (default, SciPy's definition), leave-one-out,
        or k-fold cross-validation with interleaved folds.
    k : int, optional
        Number of folds for ``criterion="kfold"``, ``2 <= k <= n+1`` (default 5).
    lams : array_like or "scipy", optional
        Values to search.  Default: a log-spaced range derived from the times and
        weights (see Notes), then a bounded refinement.  An array is searched the
        same way (sorted; refined between the neighbours of its best value).
        ``"scipy"`` replays :func:`scipy.interpolate.make_smoothing_spline`'s
        search: bounded Brent on ``lam`` in ``(0, n+1)``, default tolerance.

    Returns
    -------
    lam : float
        The chosen smoothing parameter.
    lams : ndarray
        The searched values (sorted; for ``"scipy"``, the values Brent evaluated).
    scores : ndarray
        The criterion at ``lams`` (``nan`` where undefined).

    Raises
    ------
    ValueError
        For fewer than 5 points, an unknown criterion, ``k`` out of range, bad
        ``lams`` and the errors of :func:`manifit.make_smoothing_spline`.

    See Also
    --------
    cross_validate : the scores alone, for plotting.
    hat_diagonal : the diagonal of the smoother matrix.
    scipy.interpolate.make_smoothing_spline : GCV on Euclidean data.

    Notes
    -----
    The GCV score is SciPy's, with manifold residuals
    :math:`\operatorname{dist}(B(t_i), d_i)` and the trace of the Euclidean hat
    matrix :math:`S(t, w, \mathrm{lam})`:

    .. math::

        V(\mathrm{lam}) = \frac{N \sum_i \sum_b \operatorname{dist}^2(B_b(t_i), d_{ib})}
                               {\big(N - \operatorname{tr} S\big)^2} ,

    unweighted residuals as in SciPy.  The default range runs from
    :math:`10^{-4}\,\mathrm{lam}_u` to :math:`\mathrm{lam}_u \min(n^4, 10^{12})`,
    :math:`\mathrm{lam}_u = \bar h^3 / \overline{w^{-1}}`, two values per decade;
    the best is refined by bounded Brent minimisation in :math:`\log\mathrm{lam}`
    between its neighbours.  If every score is zero to rounding (constant data),
    the largest value searched is returned.  On Euclidean data the scores cost
    O(n) each; on other manifolds each costs a fit (linear in n with the
    windowed weights, but with a large constant: about 2 s at n = 1e5 on S^2),
    and ``"loo"`` costs ``n`` fits up to 40 points.  The derivation is in :mod:`manifit._gcv`.

    References
    ----------
    P. Craven, G. Wahba, Numer. Math. 31 (1979) 377-403; G. Wahba, *Spline Models
    for Observational Data*, SIAM (1990), Chapter 4.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit._gcv import select_lam
    >>> from manifit.manifolds import Euclidean
    >>> rng = np.random.default_rng(0)
    >>> t = np.sort(rng.uniform(0, 4, 60))
    >>> y = np.sin(2 * t)[:, None] + 0.1 * rng.standard_normal((60, 1))
    >>> lam, lams, scores = select_lam(Euclidean(1), t, y)
    >>> bool(lams[0] < lam < lams[-1]), lams.shape == scores.shape
    (True, True)
    """
    M, t, y, w, method, criterion, k = _prepare(M, t, y, w, method, criterion, k)
    lams = _check_lams(lams, allow_scipy=True)
    return _select_lam(M, t, y, w, method, criterion, k, lams)


def _select_lam(M, t, y, w, method, criterion="gcv", k=5, lams=None):
    """:func:`select_lam` for validated arguments."""
    score = _Criterion(M, t, y, w, method, criterion, k)
    if isinstance(lams, str):
        return _search_scipy(score)
    return _search(score, _default_grid(t, w) if lams is None else lams)


def cross_validate(M, t, y, w=None, lams=None, method="blend", criterion="gcv", k=5):
    r"""Cross-validation scores of the smoothing parameter, for plotting.

    Parameters
    ----------
    M : Manifold
        The manifold of the data.
    t : array_like, shape (n+1,)
        Strictly increasing times, at least 5.
    y : array_like, shape (n+1, *batch, *M.point_shape)
        Data; the scores sum over the batch.
    w : array_like, shape (n+1,), optional
        Positive weights (default all ones).
    lams : array_like, optional
        Values of ``lam >= 0`` to score (``inf`` allowed).  Default: the range
        that :func:`select_lam` searches (its second return value).
    method : str, optional
        Fitting method (default ``"blend"``).
    criterion : {"gcv", "loo", "kfold"}, optional
        See :func:`select_lam`.
    k : int, optional
        Number of interleaved folds for ``"kfold"`` (default 5).

    Returns
    -------
    ndarray, shape (len(lams),)
        The score of each ``lam`` (mean squared distance for ``"loo"`` and
        ``"kfold"``), in the order given; ``nan`` where undefined (GCV at
        ``lam = 0`` on a manifold other than Euclidean space).

    See Also
    --------
    select_lam : the minimiser of these scores.

    Examples
    --------
    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> rng = np.random.default_rng(1)
    >>> t = np.linspace(0, 3, 12)
    >>> p = np.stack([np.cos(t), np.sin(t), 0.3 + 0 * t], axis=-1)
    >>> y = p / np.linalg.norm(p, axis=-1, keepdims=True)
    >>> y = Sphere(2).exp(y, Sphere(2).random_tangent(y, rng, 0.05))
    >>> scores = manifit._gcv.cross_validate(Sphere(2), t, y, lams=[1e-4, 1e-2, 1.0, 1e2])
    >>> scores.shape, bool(np.argmin(scores) in (1, 2))
    ((4,), True)
    """
    M, t, y, w, method, criterion, k = _prepare(M, t, y, w, method, criterion, k)
    lams = _check_lams(lams)
    if lams is None:
        lams = _default_grid(t, w)
    score = _Criterion(M, t, y, w, method, criterion, k)
    return np.array([score(lam) for lam in lams])
