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

from ._progress import close as close_progress
from ._progress import fit_rounds, lam_relative, make_progress, reporting, search_rounds
from ._types import DEFAULT_METHOD, BCType, Criterion, LamSearchMode, Method
from ._validation import check_problem, fit_checked
from .kernels import LAZY_MAX, LAZY_SEARCH_MAX, small_on_numpy, work_size
from .methods import METHODS, check_method, get_fitter
from .manifolds._base import ManifoldLike
from .methods._curve import ManifoldCurve

__all__ = ["make_smoothing_spline", "make_interp_spline", "METHODS", "DEFAULT_METHOD"]


def make_smoothing_spline(M: ManifoldLike, t: ArrayLike, y: ArrayLike, w: ArrayLike | None = None,
                          lam: float | None | list[float | None] | tuple[float | None, ...]
                          = None, *, method: Method = DEFAULT_METHOD,
                          tol: float = 1e-15, criterion: Criterion = "gcv", k: int = 5,
                          lam_search: LamSearchMode = "developed",
                          progress: bool | Callable[..., Any] | None = None,
                          bc_type: BCType = "natural") -> ManifoldCurve:
    r"""Fit a smooth curve on a manifold to time-labelled data.

    Parameters
    ----------
    M : Manifold
        The manifold (or any object with ``exp``, ``log`` and ``point_shape``).
    t : array_like, shape (n,)
        Strictly increasing times, at least two; ``datetime64`` times (any unit,
        years to attoseconds) become seconds from the first one
        (``curve.time_origin``), ``timedelta64`` times durations in seconds.
    y : array_like, shape (n, *batch, *M.point_shape)
        Data points, time on axis 0; several curves sharing the same times are
        fitted at once along the batch axes.  A :class:`scipy.spatial.transform.Rotation` is
        accepted on ``SO(3)`` and ``Quaternions()``
        (:func:`manifit.manifolds.to_rotation` turns the curve's values back),
        and a pair ``(rotations, translations)`` on ``SE3()``.  float32 (or
        float16) data are taken in float64 and projected onto the manifold.
    w : array_like, shape (n,), optional
        Positive weights of the data (default all ones).
    lam : float, None or list
        Smoothing parameter ``>= 0``: the weight of the roughness term, exactly as
        in :func:`scipy.interpolate.make_smoothing_spline`; one number for every
        curve of a batch.  ``None`` (default) chooses it by cross-validation
        (`criterion`), **one** ``lam`` for the whole batch: the criterion sums
        the residuals of all its curves (see :func:`manifit.select_lam`); curves
        that need a ``lam`` of their own are fitted one by one (``y[:, b]``).
        The choice and its scores are then ``curve.lam`` and
        ``curve.lam_search``.  ``lam = 0`` interpolates (solved exactly);
        ``lam = inf`` gives the weighted least-squares straight line in each
        tangent space.  The paper's λ with unit-spaced times is ``lam = 1/λ``
        (``lam = h**3/λ`` for spacing ``h``).
        On ``SE3()`` and :class:`~manifit.manifolds.Product` manifolds, a list
        with one entry per factor (``[lam_R, lam_p]`` on ``SE3()``; each a float
        or None) smooths each factor on its own scale, ``None`` entries chosen
        by cross-validation on that factor alone (rotation in rad, translation
        in its own units); the result is a :class:`manifit.FactorCurve`.
    method : str, optional
        The construction, a key of :data:`manifit.METHODS` (see Notes):
        ``"blend"``, ``"bezier"``, ``"bezier-midpoint"``, ``"bl1"``, ``"bl2"``,
        ``"tangent"``, ``"unwrap"``, ``"unrolled"`` or ``"variational"``; the
        default is ``"variational"``, the minimiser of objective (1) itself: it
        follows data that wrap (rotations and directions turning by up to pi
        between samples, a great circle traversed several times) exactly, and
        with ``lam=None`` it scores the curve it returns.  ``"blend"`` is the
        paper's blended cubic spline (faster: no iteration), also what
        ``"variational"`` fits on a manifold given by ``exp`` and ``log`` alone
        (a user's object without ``random_tangent`` or ``tangent_basis``: no
        tangent coordinates for the minimiser) and on one of dimension above 64
        (``FixedRankPSD`` of large factors: dense Gauss–Newton blocks).
    tol : float, optional
        Truncation of the Euclidean weights, relative to the largest weight of
        each row (default 1e-15): each tangent space only receives the data whose
        weights exceed it, which makes fitting linear in n (the weights decay
        exponentially away from the diagonal).  The curve then stays within
        about 1e-14 of the full construction (measured: at most 3e-15 on unit
        S² and SO(3) data of 80 to 2000 points, ``lam`` from 0 to 1e4);
        ``tol=0`` uses every datum in every tangent space (the paper's
        construction, n² logarithms).  (Not a convergence tolerance: that is the
        ``tol`` of :func:`manifit.fit_unrolled` and :func:`manifit.geodesic_regression`.)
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
        :mod:`manifit.selection`), or by fitting the method for every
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
    bc_type : str or pair, optional
        End conditions (default ``"natural"``), spelled and applied as for
        :func:`make_interp_spline`.  With ``0 < lam < inf`` the curve is the
        minimiser of the objective below over the cubic splines that meet them
        (SciPy's ``make_smoothing_spline`` has natural ends only; in
        :math:`\mathbb R^m` "periodic" takes ``y[0]`` and ``y[-1]`` as two
        observations of one point).  ``lam=None`` and ``lam=inf`` take
        ``"natural"`` only; on a manifold that is not Euclidean, given end
        velocities ``(1, v)`` need ``lam = 0`` (they are tangent at the data,
        where only the interpolating curve starts), while ``"clamped"`` (zero
        velocities) applies at any ``lam``.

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
        unknown method or ``"unwrap"`` on another manifold than ``Sphere(1)``, and
        for an invalid `bc_type` or one the method cannot honour (see
        :func:`make_interp_spline`).
    TypeError
        For arguments of the wrong type (``lam`` an array: one ``lam`` serves
        the whole batch).

    Warns
    -----
    CutLocusWarning
        If a logarithm between data points whose weight matters reaches 0.999 of
        the injectivity radius (antipodal points on a sphere, rotations by pi, ...).
    BranchWarning
        If a direct-log method lifts a datum whose weight matters on another
        branch than the development along the chain of data (data going round a
        closed geodesic): ``"unrolled"`` and ``"variational"`` follow the chain.
    AccuracyWarning
        For nearly coincident times (spacings spread by more than about 5e9),
        which limit the accuracy of the Euclidean solves, or an exact lift of the
        circle (``"unwrap"``) whose search stopped short.
    VariationalConvergenceWarning
        If ``method="variational"`` stopped before reaching its gradient
        tolerance (see :func:`manifit.fit_variational`).

    See Also
    --------
    make_interp_spline : the interpolating curve (``lam = 0``).
    scipy.interpolate.make_smoothing_spline : the Euclidean counterpart.

    Notes
    -----
    In the Euclidean case every method but ``"bl1"`` and ``"bl2"`` returns the
    cubic smoothing spline, the minimiser over :math:`H^2(t_1, t_n)` of

    .. math::

        \sum_{i=1}^n w_i\, d^2(B(t_i), y_i) + \mathrm{lam} \int_{t_1}^{t_n}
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
    variational   minimiser of the objective over C^1 Bezier curves    6 / 6
    ============= ==================================================== =========

    (exp/log per evaluation time; control points are computed at fit time.)
    ``"variational"`` (:func:`manifit.fit_variational`) minimises the objective
    above on the manifold itself, over C^1 composite cubic Bézier curves, by a
    Riemannian Levenberg-Marquardt iteration with O(n) steps started from the
    unrolled spline; it measures how far the other methods are from the
    minimiser (:func:`manifit.objective_value`).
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
    The paper's construction costs ``n**2`` logarithms (every datum in every
    tangent space).  With ``tol > 0`` only the data whose weights exceed ``tol``
    are lifted: a window of about 50 data at ``lam = 0``, growing like
    ``(lam/mean(w))^(1/4)/mean(h)``, chosen per reference from the weights
    themselves (windowed substitutions in one banded factorisation), so time and
    memory are O(n x window).  When the weights do not decay within the data (heavy smoothing,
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
    method = check_method(method)
    per_factor = isinstance(lam, (tuple, list))        # one lam per factor (SE3, Product)
    # a small fit before the kernels are loaded: the NumPy path
    size = LAZY_MAX + 1 if per_factor else work_size(y)
    with small_on_numpy(size, LAZY_MAX if lam is not None else LAZY_SEARCH_MAX):
        return _fit_problem(M, t, y, w, lam, method, per_factor, tol, criterion, k,
                            lam_search, progress, bc_type)


def _fit_problem(M, t, y, w, lam, method, per_factor, tol, criterion, k, lam_search,
                 progress, bc_type):
    """:func:`make_smoothing_spline` after the method is checked."""
    p = check_problem(M, t, y, w, None if per_factor else lam, truncation=tol,
                      bc_type="natural" if per_factor else bc_type)
    if per_factor:
        return p.stamp(_fit_factorwise(p, lam, method, criterion, k, lam_search, progress,
                                       bc_type))
    if p.lam is None:
        return p.stamp(_choose_lam(p, method, criterion, k, lam_search, progress))
    bar = make_progress(progress, p.M, p.y, len(p.t), f"manifit fit ({method})",
                        rounds=fit_rounds(method, lam_relative(p.t, p.w, p.lam)))
    with reporting(bar):
        if bar is not None:
            bar(0, None, f"{method}, {len(p.t)} data, lam = {p.lam:.3g}")
        curve = fit_checked(get_fitter(method), p.M, p.t, p.y, p.w, p.lam, p.truncation, p.bc)
    return p.stamp(curve)


def _fit_factorwise(p, lams, method, criterion, k, lam_search, progress, bc_type):
    """The :class:`~manifit.FactorCurve` of one `lam` per factor: each factor of the
    checked problem `p` fitted by :func:`make_smoothing_spline` with its own entry
    (and its part of the end conditions `bc_type`)."""
    from .methods._factorwise import check_lams, fit_factorwise

    return fit_factorwise(make_smoothing_spline, p.M, p.t, p.y, p.w, check_lams(p.M, lams),
                          method, bc_type, tol=p.truncation, criterion=criterion, k=k,
                          lam_search=lam_search, progress=progress)


def _choose_lam(p, method, criterion, k, lam_search, progress):
    """The curve of ``lam=None``: `lam` chosen by `criterion` (the search records its
    scores on the curve, ``curve.lam_search``)."""
    from .selection import MIN_POINTS, _check_criterion, _check_k
    from .selection._search import _check_lam_search, _choose

    criterion = _check_criterion(criterion)
    n1 = len(p.t)
    if n1 < MIN_POINTS:
        raise ValueError(f"`t` must have at least {MIN_POINTS} entries to choose `lam` by "
                         f"cross-validation (`lam=None`); got {n1}.  Pass `lam`.")
    k = _check_k(k, n1) if criterion == "kfold" else k
    lam_search = _check_lam_search(lam_search)
    progress = make_progress(progress, p.M, p.y, n1, "manifit lam search",
                             rounds=search_rounds(method))
    try:
        curve, chosen, grid, scores = _choose(p.M, p.t, p.y, p.w, method, criterion, k, None,
                                              lam_search, p.truncation, progress, p.bc)
    finally:
        close_progress(progress)
    curve._lam_grid, curve._lam_scores = np.asarray(grid), np.asarray(scores)
    curve._lam_criterion = criterion
    return curve


def make_interp_spline(M: ManifoldLike, t: ArrayLike, y: ArrayLike, *,
                       method: Method = DEFAULT_METHOD, tol: float = 1e-15,
                       bc_type: BCType = "natural") -> ManifoldCurve:
    r"""The interpolating curve: :func:`make_smoothing_spline` with ``lam = 0``.

    With ``lam = 0`` the Euclidean weights are those of the interpolating cubic
    spline with the end conditions `bc_type` (solved exactly, not as a limit).
    Every method but ``"bezier-midpoint"`` passes through the data; ``"bezier"``
    is then the curve of Definition 3.1 (Algorithm 1).

    Parameters
    ----------
    M : Manifold
        The manifold, or any object with ``exp``, ``log`` and ``point_shape``.
    t : array_like, shape (n,)
        Strictly increasing data times (float or ``datetime64``).
    y : array_like, shape (n, *batch, *M.point_shape)
        Data points, time on axis 0.
    method : str, optional
        The construction, a key of :data:`manifit.METHODS`: ``"blend"``,
        ``"bezier"``, ``"bezier-midpoint"``, ``"bl1"``, ``"bl2"``,
        ``"tangent"``, ``"unwrap"``, ``"unrolled"`` or ``"variational"`` (see
        :func:`make_smoothing_spline`); the default is that of
        :func:`make_smoothing_spline`.
    tol : float, optional
        Truncation tolerance of the linear-time weights (see
        :func:`make_smoothing_spline`).
    bc_type : str or pair, optional
        End conditions, with the spellings of
        :class:`scipy.interpolate.CubicSpline` and
        :func:`scipy.interpolate.make_interp_spline`:

        * ``"natural"`` (default): zero second derivatives (SciPy's default is
          ``"not-a-knot"``; ``None`` is refused rather than read either way);
        * ``"not-a-knot"``: the third derivative is continuous at ``t[1]`` and
          ``t[-2]`` (at least 4 data; 3 when only one end is not-a-knot);
        * ``"clamped"``: zero velocity at both ends;
        * ``"periodic"``: a closed curve; ``y[-1]`` must equal ``y[0]`` to within
          1e-9 (relative to the data on a Euclidean space, in the manifold's
          distance elsewhere; it is then set to ``y[0]``), and the curve
          extrapolates periodically by default;
        * a pair ``(start, end)``, each ``"natural"``, ``"clamped"``,
          ``"not-a-knot"``, ``(1, v)`` (velocity ``v``), ``(2, a)`` (second
          derivative ``a``, on Euclidean spaces only; zero elsewhere), or
          make_interp_spline's one-pair list ``[(1, v)]``.

        ``v`` has the shape of one datum, ``y.shape[1:]``: on a manifold a
        tangent vector at ``y[0]`` (start) or ``y[-1]`` (end) in ambient
        coordinates, as ``curve(s, nu=1)`` returns (on ``SO(3)`` the matrix
        :math:`R\,\hat\omega`, on ``Quaternions()`` :math:`\dot q`).  On ``SO(3)``
        and ``Quaternions()`` the body angular velocity :math:`\omega` (shape
        ``(*batch, 3)``, rad per unit of `t`, as :func:`manifit.angular_velocity`
        returns) is accepted too.  See Notes.

    Returns
    -------
    ManifoldCurve
        The interpolating curve; ``curve(t)`` reproduces `y` for every method
        but ``"bezier-midpoint"``; ``curve.bc_type`` names its end conditions.

    Raises
    ------
    ValueError
        As :func:`make_smoothing_spline`; for a `bc_type` of unknown spelling,
        end vectors of the wrong shape, not finite or not tangent, periodic data
        that do not close, too few data for not-a-knot, and methods that cannot
        honour `bc_type` (``"unwrap"``: natural ends only; ``"unrolled"``: not
        ``"periodic"`` on a curved manifold, whose chain of references does not
        close).  ``"variational"`` (the default) minimises (1) with natural ends:
        with other end conditions it fits the blend, which honours them all.

    Warns
    -----
    CutLocusWarning, BranchWarning, AccuracyWarning, VariationalConvergenceWarning
        As :func:`make_smoothing_spline`.

    See Also
    --------
    make_smoothing_spline
    scipy.interpolate.CubicSpline : the Euclidean counterpart of `bc_type`.

    Notes
    -----
    *End conditions on a manifold.*  The Euclidean engine writes the spline
    with end conditions as the natural one plus a rank-2 correction of its
    weights; every method that lifts the data into tangent spaces with these
    weights (``"blend"``, ``"unrolled"``, ``"tangent"``, ``"bezier"``, ``"bezier-midpoint"``,
    ``"bl1"``, ``"bl2"``) gets the condition in each of its tangent spaces: the
    spline of the lifted data :math:`\log_p(y_j)` in :math:`T_p\mathcal M`
    meets it, a given end velocity entering as the velocity of the lifted data,
    :math:`d(\log_p)_{y_0}[v]` (the differential of the logarithm; along the
    chain of references for ``"unrolled"``).  So

    * ``"clamped"`` and ``(1, v)``: the curve leaves ``y[0]`` with velocity
      ``v`` (zero for clamped); with the velocity of a uniform rotation at both
      ends the curve is that rotation;
    * ``"not-a-knot"``: in each tangent space the third derivative is
      continuous at ``t[1]`` and ``t[-2]``; a geodesic traversed with a cubic
      phase lifts to a cubic in every tangent space and is reproduced exactly;
    * ``"periodic"``: the tangent-space splines are periodic, and the curve
      closes with its value and velocity, and with its covariant acceleration
      where the method is :math:`C^2` at its knots (``"blend"`` at
      ``lam = 0``, ``"tangent"``).

    In :math:`\mathbb R^m` each kind equals ``CubicSpline(t, y, bc_type=...)``.

    Examples
    --------
    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import SO, Euclidean
    >>> from scipy.interpolate import CubicSpline
    >>> from scipy.spatial.transform import Rotation
    >>> y = Rotation.from_rotvec([[0, 0, 0], [0, 0, 0.5], [0.3, 0, 0.9]]).as_matrix()
    >>> curve = manifit.make_interp_spline(SO(3), [0.0, 1.0, 3.0], y)
    >>> bool(np.allclose(curve([0.0, 1.0, 3.0]), y))
    True

    SciPy's end conditions, in :math:`\mathbb R^m` exactly SciPy's spline:

    >>> t = np.array([0.0, 0.5, 1.5, 2.0, 3.5])
    >>> x = np.sin(t)[:, None]
    >>> curve = manifit.make_interp_spline(Euclidean(1), t, x, bc_type="not-a-knot")
    >>> bool(np.allclose(curve(1.2, nu=1), CubicSpline(t, x)(1.2, 1), rtol=1e-12, atol=0))
    True

    A uniform rotation about z, clamped with its body angular velocity:

    >>> om = np.array([0.0, 0.0, 0.5])
    >>> t = np.arange(5.0)
    >>> curve = manifit.make_interp_spline(SO(3), t, Rotation.from_rotvec(np.outer(t, om)),
    ...                                    bc_type=((1, om), (1, om)))
    >>> np.round(manifit.angular_velocity(curve, [0.0, 2.5]), 12) + 0.0
    array([[0. , 0. , 0.5],
           [0. , 0. , 0.5]])

    A closed loop: the curve closes with its velocity, and repeats.

    >>> a = np.linspace(0.0, 2 * np.pi, 9)
    >>> loop = Rotation.from_rotvec(0.6 * np.stack([np.cos(a), np.sin(a), 0 * a], -1)).as_matrix()
    >>> loop[-1] = loop[0]
    >>> curve = manifit.make_interp_spline(SO(3), a, loop, bc_type="periodic")
    >>> bool(np.allclose(curve(0.0, nu=1), curve(a[-1], nu=1, extrapolate=True)))
    True
    >>> bool(np.allclose(curve(1.0), curve(1.0 + 2 * np.pi)))
    True
    """
    return make_smoothing_spline(M, t, y, lam=0.0, method=method, tol=tol, bc_type=bc_type)
