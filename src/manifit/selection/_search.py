"""The search over ``lam`` and the public functions :func:`select_lam` and
:func:`cross_validate` (see :mod:`manifit.selection`)."""

from __future__ import annotations

import operator
import warnings

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._types import DEFAULT_METHOD, Criterion, LamSearchMode, Method
from .._validation import _as_float_array, check_lam, check_problem, fit_checked
from ..manifolds._base import ManifoldLike
from ..methods import check_method, curve_class
from ._developed import choose_and_fit
from ._brent import bounded_min
from ._criteria import _LAM_HI_CAP, _LAM_LO, _PER_DECADE, _XATOL, CRITERIA, MIN_POINTS, _Criterion

__all__ = ["cross_validate", "select_lam"]

#: How ``lam=None`` scores a candidate: on the developed data (O(n), default) or
#: by refitting the method (one manifold fit per candidate).
LAM_SEARCHES = ("developed", "refit")
#: The developed choice ``lam`` is checked against the method's own criterion at
#: ``lam * REFINE_STEPS`` (and at ``lam``, with the fit made there anyway): below
#: only, where the approximation errs (see "The check" in :mod:`manifit.selection`).
REFINE_STEPS = (0.1,)
#: The criteria whose developed choice is so checked (their own score of a fit
#: costs no further fit; ``"kfold"`` would cost ``k`` fits per value).
REFINED = ("gcv", "loo")


# --------------------------------------------------------------------------- search
def _default_grid(t, w):
    """Log-spaced lams from 1e-4 lam_u to lam_u min((N-1)^4, 1e24), 2 per decade."""
    N = len(t)
    unit = np.mean(np.diff(t)) ** 3 / np.mean(1.0 / w)
    lo = _LAM_LO
    hi = min(float(N - 1) ** 4, _LAM_HI_CAP)
    num = int(np.ceil(_PER_DECADE * np.log10(hi / lo))) + 1
    return unit * np.logspace(np.log10(lo), np.log10(hi), num)


def _best_index(scores):
    """Index of the lowest finite score (see the module notes, "The search");
    ties go to the larger lam."""
    s = np.where(np.isfinite(scores), scores, np.inf)
    return int(np.flatnonzero(s == s.min())[-1])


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

        x, fx, _ = bounded_min(f, np.log(grid[i - 1] / lam), np.log(grid[i + 1] / lam),
                               xatol=_XATOL)
        if np.isfinite(fx) and fx <= scores[i]:
            # the refined value joins the record: the lam returned is its argmin
            lam = float(lam * np.exp(x))
            j = int(np.searchsorted(grid, lam))
            grid, scores = np.insert(grid, j, lam), np.insert(scores, j, float(fx))
    return lam, grid, scores


def _search_scipy(score):
    """SciPy's search: bounded Brent on lam in (0, N) with its default tolerance.

    On Euclidean data with a method that is the cubic smoothing spline, the
    score is SciPy's own, evaluated with its floating-point operations in its
    order (:class:`manifit.engine._scipy_gcv.ScipyGCV`): Brent then visits the
    same values and returns SciPy's ``lam`` bit for bit for one column (the
    engine's score agrees only to rounding, and on the flat GCV minimum that
    moved the result by up to Brent's tolerance, 1e-5 absolute).  For several
    columns the numerators add: one ``lam`` for the batch, where SciPy chooses
    one per column.  Other criteria, methods and manifolds use ``score``.
    """
    seen = {}
    replay = score.criterion == "gcv" and getattr(score, "spline", False)
    if replay:
        from ..engine._scipy_gcv import ScipyGCV
        exact = ScipyGCV(score.t, np.asarray(score.y).reshape(score.N, -1), score.w)

        def f(lam):
            v = exact(lam)
            seen[float(lam)] = v
            return v                      # nan as SciPy would see it
    else:
        def f(lam):
            v = score(lam)
            seen[float(lam)] = v
            return v if np.isfinite(v) else np.inf

    from scipy.optimize import minimize_scalar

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
    """The checked problem (datetime64 times: seconds from t[0]) and options."""
    method = check_method(method)
    criterion = _check_criterion(criterion)
    p = check_problem(M, t, y, w)
    if len(p.t) < MIN_POINTS:
        raise ValueError(f"`t` must have at least {MIN_POINTS} entries to choose `lam` by "
                         f"cross-validation (`lam=None`); got {len(p.t)}.")
    k = _check_k(k, len(p.t)) if criterion == "kfold" else k
    return p.M, p.t, p.y, p.w, method, criterion, k


# ------------------------------------------------------------------------ public API
def select_lam(M: ManifoldLike, t: ArrayLike, y: ArrayLike, w: ArrayLike | None = None,
               method: Method = DEFAULT_METHOD, criterion: Criterion = "gcv", k: int = 5,
               lams: ArrayLike | str | None = None,
               lam_search: LamSearchMode = "developed") -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    r"""Choose the smoothing parameter by cross-validation.

    Parameters
    ----------
    M : Manifold
        The manifold of the data.
    t : array_like, shape (n,)
        Strictly increasing times, at least 5: real numbers or ``datetime64``
        (then seconds from ``t[0]``, the unit of ``lam`` as in the fit).
    y : array_like, shape (n, *batch, *M.point_shape)
        Data; one ``lam`` is chosen for the whole batch (the scores sum over it).
    w : array_like, shape (n,), optional
        Positive weights (default all ones); zero weights are not allowed.
    method : str, optional
        Fitting method of :func:`manifit.make_smoothing_spline` (default: its
        default).
    criterion : {"gcv", "loo", "kfold"}, optional
        Generalized cross-validation (default, SciPy's definition), leave-one-out,
        or k-fold cross-validation with interleaved folds.
    k : int, optional
        Number of folds for ``criterion="kfold"``, ``2 <= k <= n`` (default 5).
    lams : array_like or "scipy", optional
        Values to search.  Default: a log-spaced range derived from the times and
        weights (see Notes), then a bounded refinement.  An array is searched the
        same way (sorted; refined between the neighbours of its best value).
        ``"scipy"`` replays :func:`scipy.interpolate.make_smoothing_spline`'s
        search: bounded Brent on ``lam`` in ``(0, n)``, default tolerance.
    lam_search : {"developed", "refit"}, optional
        ``"developed"`` (default) scores each candidate on the data developed
        along the chain of references, O(n) per candidate (see
        :mod:`manifit.selection` for what is approximated);
        ``"refit"`` fits the method for every candidate and scores its own
        curve (O(n) per candidate too, with the constant of a manifold fit;
        ``"loo"`` then costs ``n`` fits up to 40 points).  With the default
        range and ``"gcv"`` or ``"loo"``, the developed choice is checked by
        the method's own criterion at ``lam`` and ``lam / 10`` (one more fit;
        see "The check" in :mod:`manifit.selection`); the returned
        ``lams`` and ``scores`` are those of the developed search.  For
        ``"variational"`` (the default method) with ``"gcv"`` or ``"loo"``
        on a curved manifold, the developed choice is only a first guess: the
        values searched are scored by the exact criterion of the minimiser
        itself (its hat matrix from the Gauss–Newton system at the optimum; see
        :mod:`manifit.selection`, "The exact search"), and the ``lam`` returned
        is the one of lowest score among the values returned.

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

    Warns
    -----
    CutLocusWarning, BranchWarning, AccuracyWarning, VariationalConvergenceWarning
        As :func:`manifit.make_smoothing_spline`, from the fits of the search.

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
    :math:`10^{-4}\,\mathrm{lam}_u` to :math:`\mathrm{lam}_u \min(n^4, 10^{24})`,
    :math:`\mathrm{lam}_u = \bar h^3 / \overline{w^{-1}}`, two values per decade;
    the best is refined by bounded Brent minimisation in :math:`\log\mathrm{lam}`
    between its neighbours.  The ``lam`` returned is the value of lowest score
    among those returned (ties: the larger).  If every score is zero to
    rounding (constant data), the largest value searched is returned.  Cost: on Euclidean data, and with
    ``lam_search="developed"`` on other manifolds, the scores cost O(n) each (one
    hat diagonal, no manifold fit; ``"kfold"``: ``k`` Euclidean refits), plus one
    to four fits of the method (``"unrolled"``: one per round) and the checking
    fit; with ``"refit"`` each score costs a fit (linear in n with the windowed
    weights, but with a large constant: about 2 s at n = 1e5 on S^2), and
    ``"loo"`` costs ``n`` fits up to 40 points.  The derivation is in
    :mod:`manifit.selection`.

    References
    ----------
    P. Craven, G. Wahba, Numer. Math. 31 (1979) 377-403; G. Wahba, *Spline Models
    for Observational Data*, SIAM (1990), Chapter 4.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit import select_lam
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
    return _select_lam(M, t, y, w, method, criterion, k, lams, _check_lam_search(lam_search))


def _run_search(score, grid):
    return _search_scipy(score) if isinstance(grid, str) else _search(score, grid)


def _select_lam(M, t, y, w, method, criterion="gcv", k=5, lams=None, lam_search="developed"):
    """:func:`select_lam` for validated arguments."""
    return _choose(M, t, y, w, method, criterion, k, lams, lam_search)[1:]


def _choose(M, t, y, w, method, criterion="gcv", k=5, lams=None, lam_search="developed",
            truncation=1e-15, progress=None, bc=None):
    """``(curve, lam, grid, scores)``: the chosen lam and the method's curve there
    (with the end conditions `bc`, None: natural)."""
    from ..methods import get_fitter

    method = _fitted_method(method, M, y, bc)

    def fit(lam):
        return fit_checked(get_fitter(method), M, t, y, w, float(lam), truncation, bc)

    grid = _default_grid(t, w) if lams is None else lams
    if (lam_search == "developed" and getattr(curve_class(method), "exact_criteria", False)
            and criterion in REFINED and not M.is_flat and not isinstance(lams, str)):
        return _variational_choice(M, t, y, w, method, criterion, k, lams, grid, truncation,
                                   progress)
    if lam_search == "developed":
        out = choose_and_fit(M, t, y, w, method, criterion, k, lams, grid, _run_search, fit,
                             progress)
        if out is not None:
            if lams is None and criterion in REFINED:
                out = _refine(_Criterion(M, t, y, w, method, criterion, k), out, fit, progress)
            return out
    score = _Criterion(M, t, y, w, method, criterion, k)
    if progress is not None:
        score = _Counted(score, progress)
    lam, grid, scores = _run_search(score, grid)
    return fit(lam), lam, grid, scores


def _variational_fit(M, t, y, w, truncation=1e-15):
    """``fit(lam, start)``: the variational fit with the parts of its exact criteria."""
    from ..methods.variational import variational_spline

    def fit(lam, start):
        return fit_checked(lambda *a: variational_spline(*a[:5], start=start, scores=True),
                           M, t, y, w, float(lam), truncation)
    return fit


def _fitted_method(method, M, y, bc):
    """The method whose fit `method` makes of these data (a family may hand some
    data to another: see its curve class's ``_delegate``)."""
    delegate = getattr(curve_class(method), "_delegate", None)
    return (delegate(M, y, bc) if delegate is not None else None) or method


def _variational_choice(M, t, y, w, method, criterion, k, lams, grid, truncation, progress):
    """``lam=None`` of ``method="variational"``: its exact criteria (see
    :mod:`manifit.selection._exact`)."""
    from ._developed import _Memo, developed_data
    from ._exact import exact_search

    fit = _variational_fit(M, t, y, w, truncation)
    D = developed_data(M, t, y) if lams is None else None
    guess = None
    if D is not None:
        guess = _search(_Memo(_Criterion(None, t, D, w, None, criterion, k)), grid)[0]
    return exact_search(M, t, y, w, method, criterion, lams, grid, guess, fit, progress)


def _refine(score, out, fit, progress=None):
    """The check of the developed choice by the method's own criterion.

    `out` is ``(curve, lam, grid, scores)`` from the developed search; the
    method's own score (``lam_search="refit"``) is taken of `curve` (no extra
    fit) and of the fit at ``lam * REFINE_STEPS`` (one fit), and the better is
    returned (ties keep the developed choice); the warnings of a checking fit
    are issued only if it is kept.  Skipped where the developed score is the
    method's own (Euclidean data) and at ``lam = 0`` or ``inf``.
    """
    curve, lam, grid, scores = out
    if score.euclid or not 0.0 < lam < np.inf:
        return out
    best, best_v = (curve, lam), score.of_curve(curve, lam)
    kept: list = []
    for i, f in enumerate(REFINE_STEPS):
        with warnings.catch_warnings(record=True) as caught:    # only the kept fit's count
            warnings.simplefilter("always")
            try:
                c = fit(lam * f)
            except ValueError:              # a fit out of floating-point range
                continue
        v = score.of_curve(c, lam * f)
        if progress is not None:
            progress(i + 1, len(REFINE_STEPS), f"check lam = {lam * f:.3g}")
        if np.isfinite(v) and not v >= best_v:
            best, best_v, kept = (c, lam * f), v, caught
    for wm in kept:
        warnings.warn_explicit(wm.message, wm.category, wm.filename, wm.lineno)
    return best[0], best[1], grid, scores


class _Counted:
    """A score that reports every evaluation to `progress(done, total, message)`."""

    def __init__(self, score, progress):
        self.score, self.progress, self.done = score, progress, 0
        self.N, self.zero, self.criterion = score.N, score.zero, score.criterion

    def __call__(self, lam):
        v = self.score(lam)
        self.done += 1
        self.progress(self.done, None, f"lam = {lam:.3g}")
        return v


def _check_lam_search(lam_search):
    if lam_search not in LAM_SEARCHES:
        raise ValueError(f"`lam_search` must be one of {', '.join(map(repr, LAM_SEARCHES))}; "
                         f"got lam_search = {lam_search!r}.")
    return lam_search


def cross_validate(M: ManifoldLike, t: ArrayLike, y: ArrayLike, w: ArrayLike | None = None,
                   lams: ArrayLike | None = None, method: Method = DEFAULT_METHOD,
                   criterion: Criterion = "gcv", k: int = 5,
                   lam_search: LamSearchMode = "developed") -> NDArray[np.float64]:
    r"""Cross-validation scores of the smoothing parameter, for plotting.

    Parameters
    ----------
    M : Manifold
        The manifold of the data.
    t : array_like, shape (n,)
        Strictly increasing times, at least 5: real numbers or ``datetime64``
        (then seconds from ``t[0]``, the unit of ``lam`` as in the fit).
    y : array_like, shape (n, *batch, *M.point_shape)
        Data; the scores sum over the batch.
    w : array_like, shape (n,), optional
        Positive weights (default all ones).
    lams : array_like, optional
        Values of ``lam >= 0`` to score (``inf`` allowed).  Default: the range
        that :func:`select_lam` searches (its second return value).
    method : str, optional
        Fitting method of :func:`manifit.make_smoothing_spline` (default: its
        default).
    criterion : {"gcv", "loo", "kfold"}, optional
        See :func:`select_lam`.
    k : int, optional
        Number of interleaved folds for ``"kfold"`` (default 5).
    lam_search : {"developed", "refit"}, optional
        ``"developed"`` (default): the scores that ``lam=None`` minimises: for
        ``"variational"`` (the default method) with ``"gcv"`` or ``"loo"``, the
        exact scores of its curves (one fit per value, each started from the
        last, the smoothest first; see :func:`select_lam`); for the other
        methods the O(n) scores of the data developed along their own chain (for
        ``"unrolled"``, the first round of its search).  ``"refit"``: the scores
        of the method's own curves with the hat diagonal of the Euclidean
        spline, one fit per value.

    Returns
    -------
    ndarray, shape (len(lams),)
        The score of each ``lam`` (mean squared distance for ``"loo"`` and
        ``"kfold"``), in the order given; ``nan`` where undefined (GCV at
        ``lam = 0`` on a manifold other than Euclidean space).

    Warns
    -----
    AccuracyWarning
        For nearly coincident times (as :func:`manifit.make_smoothing_spline`).
    CutLocusWarning, BranchWarning, VariationalConvergenceWarning
        As :func:`manifit.make_smoothing_spline`, from the fits of
        ``lam_search="refit"``.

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
    >>> scores = manifit.cross_validate(Sphere(2), t, y, lams=[1e-4, 1e-2, 1.0, 1e2])
    >>> scores.shape, bool(np.argmin(scores) in (1, 2))
    ((4,), True)
    """
    M, t, y, w, method, criterion, k = _prepare(M, t, y, w, method, criterion, k)
    lams = _check_lams(lams)
    if lams is None:
        lams = _default_grid(t, w)
    score = None
    method = _fitted_method(method, M, y, None)
    exact = getattr(curve_class(method), "exact_criteria", False)
    if (_check_lam_search(lam_search) == "developed" and exact and criterion in REFINED
            and not M.is_flat):
        from ._exact import exact_scores_at

        return exact_scores_at(M, t, y, w, method, criterion, lams,
                               _variational_fit(M, t, y, w))
    if lam_search == "developed":
        from ._developed import developed_data

        D = developed_data(M, t, y)
        if D is not None:
            score = _Criterion(None, t, D, w, None, criterion, k)
    if score is None:
        score = _Criterion(M, t, y, w, method, criterion, k)
    return np.array([score(lam) for lam in lams])
