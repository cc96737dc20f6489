r"""Choosing ``lam`` automatically: generalized and leave-one-out cross-validation.

Every fitting method of manifit applies, in tangent spaces, the weights of one
Euclidean smoothing spline, and these depend only on the times :math:`t`, the
weights :math:`w` and ``lam``.  So does the
*smoother (hat) matrix* :math:`S`, the linear map from data to knot values of
the Euclidean spline, :math:`g = S y`.  This module computes the diagonal of
:math:`S` in O(n), defines the cross-validation criteria on any manifold, and
searches ``lam``.

The hat matrix
--------------
:math:`\operatorname{diag}(S)` and :math:`\operatorname{diag}(I - S)` come from
a selected inverse of the banded smoothing system in O(n), no n x n matrix
(:func:`manifit.hat_diagonal`).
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
40 points, and beyond that by the first-order identity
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
:math:`\mathrm{lam}_u \min((N-1)^4, 10^{24})`: :math:`(N-1)^4\, \mathrm{lam}_u`
is a bandwidth of the whole time span (:math:`\operatorname{tr} S \approx 2.002`),
and :math:`10^{24}` only bounds the grid's length (for :math:`N > 10^6`; the
saddle-point factorisation keeps the scores accurate for any ``lam``, and a cap
of :math:`10^{12}` cut the range short of the minimum for :math:`N \gtrsim 10^4`).  The range scales with the data, so the choice is
equivariant: times scaled by :math:`c` give ``lam`` scaled by :math:`c^3`.  The
grid value of lowest score is refined by bounded Brent minimisation in
:math:`\log \mathrm{lam}` between its two neighbours
(the algorithm of :func:`scipy.optimize.minimize_scalar`'s ``"bounded"``
method, visiting the same values; ``xatol`` 1e-4, far below the
statistical uncertainty of ``lam``), and the refined value joins the values
returned: the ``lam`` returned is always the one of lowest score among the
values recorded (ties go to the larger ``lam``); at an end of the grid that end
is returned.  GCV tends to the finite limit
:math:`N \|D Q R^{-1} Q^T y\|^2 / \operatorname{tr}(D Q R^{-1} Q^T)^2` as
``lam -> 0``, and with a few dozen points this interpolating limit is sometimes
below the interior minimum (the known undersmoothing of GCV in small samples,
Wahba 1990, Chapter 4): the search then returns it, where SciPy's local search
from the middle of its interval finds the interior minimum (``lams="scipy"``
replays SciPy's search).

SciPy instead runs bounded Brent on ``lam`` itself in :math:`(0, N)` with its
default tolerance ``xatol = 1e-5`` (absolute), which is accurate to about
:math:`10^{-5}` in ``lam`` (1e-4 relative for typical ``lam`` ~ 1e-3), and is
not scale-equivariant (times in milliseconds need ``lam`` ~ 1e9 times larger,
outside its interval).  ``lams="scipy"`` replays that search exactly, so that
``lam`` matches SciPy's to rounding.

The exact search
----------------
For ``method="variational"`` (the default) with ``"gcv"`` or ``"loo"`` on a
curved manifold, the scores are those of the curve returned: the minimiser of
objective (1) has its own hat matrix, the influence of each datum on its fitted
value from the Gauss–Newton system at the optimum (a selected inversion of the
block-tridiagonal system, O(n)), and with it exact GCV and leave-one-out scores
(at small n the leave-one-out score equals brute-force refits to first order in
the residuals).  The developed choice below gives a first guess; the exact
criterion is scored half a decade apart around it, extended while the lowest
score lies at an end, and refined by bounded Brent minimisation (each fit
started from the nearest fit made, two to four Gauss–Newton steps; about 15
fits).  :func:`manifit.cross_validate` scores the same way.

The check
---------
``lam_search="developed"`` (the default of ``lam=None``) runs this search on the
scores of the data developed along the chain of references (parallel
transport of each datum's logarithm into one Euclidean space), O(n) per
candidate.  What is
approximated: for the direct-log methods (``"blend"``, ``"bezier"``, ...) the
residuals are those of the Euclidean spline of the developed data, not
:math:`\operatorname{dist}(B(t_i), d_i)` of the method's curve; on a curved
manifold that curve degrades faster with ``lam`` than the developed spline (its
tangent spaces see ever wider windows of data through the logarithm, with
errors of order curvature x residual x window^2), so the developed score
underestimates the method's own the more the larger ``lam``, and its minimum
lies above the method's: 4 to 50 times above on the curves of
``benchmarks/lam_fast_vs_refit.py`` that turn by more than their sampling
resolves.  For ``"unrolled"`` the score of a round is exact only at the ``lam``
whose references it developed along; where the reference updates have not
settled (strong smoothing of a curve turning on the sphere) the fixed point of
the rounds can again lie above the minimum of the method's own criterion.  The
error is thus one-sided, and for ``"gcv"`` and ``"loo"`` with the default range
the developed choice :math:`\mathrm{lam}_d` is checked on that side: the
method's own criterion (that of ``lam_search="refit"``) is scored at
:math:`\mathrm{lam}_d` (with the fit made there anyway) and at
:math:`\mathrm{lam}_d / 10` (one more fit), and the better is returned (ties
keep :math:`\mathrm{lam}_d`); where the check moves ``lam``, the value
returned is the method's own better score, not the lowest of the developed
scores recorded (the exact search above has no such exception).  Not checked: Euclidean data (the developed score
is then the method's own), ``"kfold"`` (its own score costs ``k`` fits per
value), a ``lams`` given by the user, and ``lam`` at 0 or ``inf``.  On the 100
datasets of the benchmark the mean held-out error of the checked choice is
below that of ``lam_search="refit"``, whose search of the whole range with the
method's own score sometimes lands on the line or on interpolation.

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

from ._criteria import CRITERIA, MIN_POINTS, hat_diagonal
from ._search import (_check_criterion, _check_k, _select_lam, cross_validate,  # noqa: F401
                      select_lam)

__all__ = ["cross_validate", "select_lam", "hat_diagonal", "CRITERIA", "MIN_POINTS"]
