r"""Fitting functions: ``make_smoothing_spline`` and ``make_interp_spline``.

All methods of the paper follow one recipe (its equations (23), (29)): compute
the Euclidean weights ``W`` once (they depend only on ``t``, ``w`` and ``lam``),
lift the data into the tangent space of a reference point with the logarithm,
take the weighted sums there, and map back with the exponential.  The methods
differ in which control vectors they keep in which tangent space and in how a
segment is evaluated: each family of :mod:`manifit.methods` owns its fit
function and its curve class; this module validates the input and dispatches.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from ._validation import (_fit_checked, _stamp_time_origin, _times_to_seconds, check_data, check_lam,
                          check_times, check_weights, coerce_data)
from ._progress import close as close_progress
from ._progress import fit_rounds, lam_relative, make_progress, reporting, search_rounds
from .manifolds import as_manifold
from .methods import METHODS, check_method, get_fitter
from .manifolds._base import ManifoldLike
from .methods._curve import ManifoldCurve

__all__ = ["make_smoothing_spline", "make_interp_spline", "METHODS"]


#: The method of :func:`make_smoothing_spline` and :func:`make_interp_spline`
#: when none is named.  ``"unrolled"`` does not yet meet the bar for the default
#: (``benchmarks/default_method.py``: its objective is <= the blend's on 91 % of
#: 540 random datasets, not 95 %, and 331 fits have not settled after the
#: default 3 reference updates).
DEFAULT_METHOD = "blend"


def make_smoothing_spline(M: ManifoldLike, t: ArrayLike, y: ArrayLike, w: ArrayLike | None = None,
                          lam: float | None = None, *, method: str = DEFAULT_METHOD,
                          tol: float = 1e-15, criterion: str = "gcv", k: int = 5,
                          lam_search: str = "developed",
                          progress: bool | Callable[..., Any] | None = None) -> ManifoldCurve:
    r"""Fit a smooth curve on a manifold to time-labelled data.

    Parameters
    ----------
    M : Manifold
        The manifold (or any object with ``exp``, ``log`` and ``point_shape``).
    t : array_like, shape (n+1,)
        Strictly increasing times, at least two; ``datetime64`` times become
        seconds from the first one (``curve.time_origin``).
    y : array_like, shape (n+1, *batch, *M.point_shape)
        Data points; several curves sharing the same times are fitted at once
        along the batch axes.  A :class:`scipy.spatial.transform.Rotation` is
        accepted on ``SO(3)`` and ``Quaternions()``
        (:func:`manifit.manifolds.to_rotation` turns the curve's values back),
        and a pair ``(rotations, translations)`` on ``SE3()``.  float32 (or
        float16) data are taken in float64 and projected onto the manifold.
    w : array_like, shape (n+1,), optional
        Positive weights of the data (default all ones).
    lam : float or None
        Smoothing parameter ``>= 0``: the weight of the roughness term, exactly as
        in :func:`scipy.interpolate.make_smoothing_spline`.  ``None`` (default)
        chooses it by cross-validation (`criterion`); the choice and the scores
        are then in ``curve.lam`` and ``curve.lam_search``.  ``lam = 0``
        interpolates (solved exactly); ``lam = inf`` gives the weighted
        least-squares straight line in each tangent space.  The paper's λ with
        unit-spaced times is ``lam = 1/λ`` (``lam = h**3/λ`` for spacing ``h``).
    method : str, optional
        One of ``"blend"`` (default), ``"bezier"``, ``"bezier-midpoint"``,
        ``"bl1"``, ``"bl2"``, ``"tangent"``, ``"unwrap"``, ``"unrolled"`` (see Notes).
    tol : float, optional
        Truncation of the Euclidean weights, relative to the largest weight of
        each row (default 1e-15): each tangent space only receives the data whose
        weights exceed it, which makes fitting linear in n (the weights decay
        exponentially away from the diagonal).  The curve then agrees with the
        full construction to about 1e-13 relative; ``tol=0`` uses every datum
        in every tangent space (the paper's n(n+1) logarithms).
    criterion : {"gcv", "loo", "kfold"}, optional
        How ``lam=None`` chooses ``lam`` (see :func:`manifit.select_lam`):
        generalized cross-validation (default, SciPy's criterion with manifold
        residuals ``dist(B(t_i), y_i)``), leave-one-out, or k-fold.
    k : int, optional
        Number of folds for ``criterion="kfold"`` (default 5).
    lam_search : {"developed", "refit"}, optional
        How ``lam=None`` scores a candidate ``lam``: on the data developed along
        the chain of references, O(n) per candidate (default; for
        ``"unrolled"`` alternated with the reference updates, for the other
        methods an approximation of their own criterion, see
        :mod:`manifit.selection._developed`), or by fitting the method for every
        candidate (``"refit"``, for small n).  With the default range and
        ``criterion="gcv"`` or ``"loo"``, the developed choice is then checked:
        the method's own criterion (that of ``"refit"``) is scored at the chosen
        ``lam`` and at ten times less (one more fit), where the approximation
        errs, and the better is kept; ``curve.lam_search`` holds the developed
        scores.
    progress : None, bool or callable, optional
        Progress reports of a long fit or search: ``None`` (default) shows a
        :mod:`tqdm` bar, if installed, when the work is *estimated* (from the
        number of data, the batch, the dimension and the method, not timed) to
        take more than about 2 s; ``True`` always (tqdm, or lines on stderr),
        ``False`` never; a callable is called as ``progress(done, total,
        message)`` (``total`` may be None).  A fixed-``lam`` fit reports its
        start, then the steps of its long loops (``"unrolled"``: each lift
        along the chain; ``"variational"``: each Levenberg-Marquardt iteration); ``lam=None`` reports each round of the
        search and the checking fit (``lam_search="refit"``: each candidate).

    Returns
    -------
    ManifoldCurve
        A callable ``curve(s, nu=0, extrapolate=None)`` with output shape
        ``s.shape + y.shape[1:]``.

    Raises
    ------
    ValueError
        For non-increasing, duplicate or non-finite times, data of the wrong shape,
        non-finite or off the manifold, non-positive weights, ``lam < 0``, an
        unknown method or ``"unwrap"`` on another manifold than ``Sphere(1)``.
    TypeError
        For arguments of the wrong type.

    Warns
    -----
    CutLocusWarning
        If a logarithm between data points reaches 0.999 of the injectivity
        radius (antipodal points on a sphere, rotations by pi, ...).

    See Also
    --------
    make_interp_spline : the interpolating curve (``lam = 0``).
    scipy.interpolate.make_smoothing_spline : the Euclidean counterpart.

    Notes
    -----
    In the Euclidean case every method but ``"bl1"`` and ``"bl2"`` returns the
    cubic smoothing spline, the minimiser over :math:`H^2(t_0, t_n)` of

    .. math::

        \sum_{i=0}^n w_i\, d^2(B(t_i), y_i) + \mathrm{lam} \int_{t_0}^{t_n}
        \Big\| \frac{D^2 B}{dt^2} \Big\|^2 dt .

    On a manifold each method generalises its optimality conditions with exp and
    log, as in the paper:

    ============= ==================================================== =========
    method        definition                                           exp/log
    ============= ==================================================== =========
    blend         Def. 5.5 (Algorithms 3-4 corrected)                  3 / 1
    bezier        Def. 4.7 (Def. 3.1 at lam = 0); not C^1 in general   6 / 6
    bezier-midpoint Def. 4.1, Alg. 2; may fail to interpolate          6 / 6
    bl1           Def. 6.4                                             6 / 4
    bl2           Def. 6.11 with the transfers of Remark 6.15          3 / 1
    tangent       TS of Section 7, one tangent space at the middle     1 / 0
    unwrap        Sphere(1) only: exact minimiser (Opt, Section 7.1)   closed form
    unrolled      blend with unrolled lifts and moving references      3 / 1
    ============= ==================================================== =========

    (exp/log per evaluation time; control points are computed at fit time.)
    ``"unrolled"`` (:func:`manifit.fit_unrolled` for its options) carries each
    datum to every tangent space along the chain of reference points by parallel
    transport and moves the references onto the curve: it keeps the blend's
    properties and removes its reference-point artefact (the circle example of
    Section 7.1 reaches the exact optimum); it costs O(n) exp/log per pass at
    every ``lam`` (one Euclidean spline of the developed data).  Cost of
    ``lam=None``: O(n) per candidate ``lam`` on the developed data (about 40
    candidates), one to four fits of the method, and one fit that checks the
    choice by the method's own criterion (see `lam_search`).  Measured costs
    (O(n) each; S^2, 5000 data, 2 shared cores): a blend fit takes 0.2 s at
    ``lam = 0.01 lam_u`` (``lam_u = mean(h)^3 / mean(1/w)``), growing about like
    ``1 + 2 sqrt(lam / lam_u)`` with the window of its lifts (the other
    direct-log methods alike); ``"unrolled"`` about 4.5 such fits at any
    ``lam``; ``"variational"`` about 100 (Levenberg-Marquardt iterations of
    O(n) each); the developed search of ``lam=None`` about 7 such fits besides
    its fits; ``lam_search="refit"`` one fit per candidate (about 50, and ``n``
    fits per candidate for ``"loo"`` up to 40 points, ``k`` for ``"kfold"``).
    These estimates decide when ``progress=None`` shows a bar.
    The paper's construction costs ``n(n+1)`` logarithms (every datum in every
    tangent space).  With ``tol > 0`` only the data whose weights exceed ``tol``
    are lifted: a window of about 50 data at ``lam = 0``, growing like
    ``(lam/mean(w))^(1/4)/mean(h)``, chosen per reference from the weights
    themselves (see :class:`manifit.engine.WindowedWeights`), so time and memory are
    O(n x window).  When the weights do not decay within the data (heavy smoothing,
    ``lam = inf``, few points) the full weights are used.  Euclidean manifolds and
    ``"tangent"`` go through the banded solve directly, O(n).

    References
    ----------
    P.-Y. Gousenbourger, E. Massart, P.-A. Absil, "Data fitting on manifolds with
    composite Bézier-like curves and blended cubic splines", J. Math. Imaging
    Vis. (2019); preprint 2018, Sections 3-7.

    Examples
    --------
    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> S2 = Sphere(2)
    >>> t = np.arange(5.0)
    >>> a = 0.4 * t
    >>> y = np.stack([np.cos(a), np.sin(a), np.zeros(5)], axis=-1)   # a great circle
    >>> curve = manifit.make_smoothing_spline(S2, t, y, lam=0.1)
    >>> curve(np.array([0.5, 2.5])).shape
    (2, 3)
    >>> bool(np.allclose(curve(1.7), [np.cos(0.68), np.sin(0.68), 0]))   # geodesic data
    True
    """
    M = as_manifold(M)
    method = check_method(method)
    t, origin = _times_to_seconds(t)
    t = check_times(t)
    y = check_data(M, coerce_data(M, y), len(t))
    w = check_weights(w, len(t))
    tol = _check_tol(tol)
    if lam is None:
        from .selection import MIN_POINTS, _check_criterion, _check_k
        from .selection._search import _check_lam_search, _choose

        criterion = _check_criterion(criterion)
        if len(t) < MIN_POINTS:
            raise ValueError(f"`t` must have at least {MIN_POINTS} entries to choose `lam` by "
                             f"cross-validation (`lam=None`); got {len(t)}.  Pass `lam`.")
        k = _check_k(k, len(t)) if criterion == "kfold" else k
        progress = make_progress(progress, M, y, len(t), "manifit lam search",
                                 rounds=search_rounds(method))
        try:
            curve, chosen, grid, scores = _choose(M, t, y, w, method, criterion, k, None,
                                                  _check_lam_search(lam_search), tol, progress)
        finally:
            close_progress(progress)
        curve._lam_grid, curve._lam_scores = np.asarray(grid), np.asarray(scores)
        curve._lam_criterion = criterion
        return _stamp_time_origin(curve, origin)
    lam = check_lam(lam)
    bar = make_progress(progress, M, y, len(t), f"manifit fit ({method})",
                        rounds=fit_rounds(method, lam_relative(t, w, lam)))
    with reporting(bar):
        if bar is not None:
            bar(0, None, f"{method}, {len(t)} data, lam = {lam:.3g}")
        curve = _fit_checked(get_fitter(method), M, t, y, w, lam, tol)
    return _stamp_time_origin(curve, origin)


def _check_tol(tol):
    if isinstance(tol, (bool, np.bool_)) or not isinstance(tol, (int, float, np.floating, np.integer)):
        raise TypeError(f"`tol` must be a real number; got {type(tol).__name__}.")
    if not (0.0 <= tol < 1.0):
        raise ValueError(f"`tol` must be in [0, 1); got tol = {tol}.")
    return float(tol)


def make_interp_spline(M: ManifoldLike, t: ArrayLike, y: ArrayLike, *,
                       method: str = DEFAULT_METHOD, tol: float = 1e-15) -> ManifoldCurve:
    """The interpolating curve: :func:`make_smoothing_spline` with ``lam = 0``.

    With ``lam = 0`` the Euclidean weights are those of the natural cubic
    interpolating spline (solved exactly, not as a limit).  Every method but
    ``"bezier-midpoint"`` passes through the data; ``"bezier"`` is then the curve
    of Definition 3.1 (Algorithm 1).

    Parameters
    ----------
    M : Manifold
        The manifold, or any object with ``exp``, ``log`` and ``point_shape``.
    t : array_like, shape (n+1,)
        Strictly increasing data times (float or ``datetime64``).
    y : array_like, shape (n+1, *batch, *M.point_shape)
        Data points, time on axis 0.
    method : str, optional
        The fitting method (see :func:`make_smoothing_spline`), default ``"blend"``.
    tol : float, optional
        Truncation tolerance of the linear-time weights (see
        :func:`make_smoothing_spline`).

    Returns
    -------
    ManifoldCurve
        The interpolating curve; ``curve(t)`` reproduces `y` for every method
        but ``"bezier-midpoint"``.

    See Also
    --------
    make_smoothing_spline

    Examples
    --------
    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import SO
    >>> from scipy.spatial.transform import Rotation
    >>> y = Rotation.from_rotvec([[0, 0, 0], [0, 0, 0.5], [0.3, 0, 0.9]]).as_matrix()
    >>> curve = manifit.make_interp_spline(SO(3), [0.0, 1.0, 3.0], y)
    >>> bool(np.allclose(curve([0.0, 1.0, 3.0]), y))
    True
    """
    return make_smoothing_spline(M, t, y, lam=0.0, method=method, tol=tol)
