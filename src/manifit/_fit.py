r"""Fitting functions: ``make_smoothing_spline`` and ``make_interp_spline``.

All methods of the paper follow one recipe (its equations (23), (29)): compute
the Euclidean weights ``W`` once (they depend only on ``t``, ``w`` and ``lam``),
lift the data into the tangent space of a reference point with the logarithm,
take the weighted sums there, and map back with the exponential.  The methods
differ in which control vectors they keep in which tangent space and in how a
segment is evaluated (see the curve classes in :mod:`manifit._curves`).
"""

from __future__ import annotations

import numpy as np

from ._curves import (BezierLikeCurve, BlendedCubicSpline, CompositeBezierCurve,
                      TangentSpaceSpline)
from ._smoothing import fit_controls, weight_matrix
from ._validation import (_stamp_time_origin, _times_to_seconds, check_data, check_lam,
                          check_times, check_weights)
from ._warnings import AccuracyWarning, CutLocusWarning
from ._warnings import warn as _warn
from .manifolds import Euclidean, as_manifold

__all__ = ["make_smoothing_spline", "make_interp_spline", "METHODS"]

#: The fitting methods, with the paper's definitions.
METHODS = {
    "blend": "blended cubic spline (Definition 5.5, Algorithms 3-4)",
    "bezier": "composite cubic Bezier curve, p_i by Proposition 4.6 (Definition 4.7; "
              "Definition 3.1 / Algorithm 1 at lam = 0)",
    "bezier-midpoint": "composite cubic Bezier curve, p_i the geodesic midpoint "
                       "(Definition 4.1, Algorithm 2)",
    "bl1": "Bezier-like curve of type I (Definition 6.4)",
    "bl2": "Bezier-like curve of type II (Definition 6.11, transfers of Remark 6.15)",
    "tangent": "single tangent space at the middle data point (TS, Section 7)",
    "unwrap": "exact minimiser on the circle Sphere(1) by optimal angle lifting "
              "(Opt, Section 7.1)",
    "unrolled": "blended cubic spline with data unrolled along the chain of reference "
                "points, which move onto the curve (beyond the paper, Section 8)",
}

# Data closer than this fraction of the injectivity radius to a cut locus warn.
_CUT_MARGIN = 0.999
# Up to this many data the dense weight matrix may be used (<= 36 MB); beyond,
# the windowed rows always (with windows spanning all data when they must).
_DENSE_MAX = 1500
# Lifting is done in blocks of about this many scalar entries.
_BLOCK = 1 << 22


def _coerce_data(M, y):
    """Accept scipy Rotation objects as data on SO(3) (or manifolds that convert them)."""
    try:
        from scipy.spatial.transform import Rotation
    except ImportError:  # pragma: no cover
        return y
    if isinstance(y, Rotation):
        from .manifolds import Quaternions, from_rotation

        if isinstance(M, Quaternions):
            return from_rotation(y)
        if tuple(M.point_shape) == (3, 3):
            return y.as_matrix()
        raise TypeError(f"`y` is a scipy Rotation, which {M!r} cannot take; use SO(3) or "
                        "Quaternions().")
    if isinstance(y, tuple):                      # (rotations, translations) on SE3()
        from ._rigid import _coerce_pose_data

        return _coerce_pose_data(M, y)
    return y


class _CutLocusCheck:
    """Collects (reference, datum, batch...) index tuples whose logarithm reaches
    the injectivity radius, and warns once."""

    def __init__(self, M):
        self.M = M
        self.offenders = []
        self.count = 0

    def ratio(self, refs, logs):
        """Lengths of `logs` relative to the injectivity radius at `refs`, or None
        when the radius is infinite.  refs (c, *batch, *ps), logs (c, m, *batch, *ps)."""
        radius = np.asarray(self.M.injectivity_radius(refs))
        if not np.any(np.isfinite(radius)):
            return None
        return np.asarray(self.M.norm(refs[:, None], logs)) / radius[:, None]

    def add(self, ratio, relevant, ref_ids, data_ids):
        """ratio (c, m, *batch); relevant (c, m): pairs whose weights matter;
        ref_ids (c,) and data_ids (c, m) name the pairs."""
        if ratio is None:
            return
        bad = ratio >= _CUT_MARGIN
        bad &= relevant.reshape(relevant.shape + (1,) * (bad.ndim - 2))
        self.count += int(np.count_nonzero(bad))
        for b in np.argwhere(bad)[:max(0, 5 - len(self.offenders))]:
            self.offenders.append((int(ref_ids[b[0]]), int(data_ids[b[0], b[1]]))
                                  + tuple(int(x) for x in b[2:]))

    def warn(self):
        if self.offenders:
            _warn_cut_locus(self.offenders, self.count)


def _lift_full(M, refs, y, W, rows, valid, check, ref_ids):
    """Dense weights: T[a, k] = W[rows[a, k]] @ log_{refs[a]}(y) (O(n^2))."""
    R, r = rows.shape
    n1 = len(y)
    tail = y.shape[1:]
    F = int(np.prod(tail))
    wsel = W[np.clip(rows, 0, None)] * valid[..., None]
    out = np.empty((R, r, F))
    step = max(1, _BLOCK // max(1, n1 * F))
    for a in range(0, R, step):
        sl = slice(a, a + step)
        c = len(range(R)[sl])
        logs = M.log(refs[sl][:, None], y[None])            # (c, n+1, *batch, *ps)
        relevant = np.abs(wsel[sl]).max(axis=1) > 1e-15     # (c, n+1): weights that matter
        check.add(check.ratio(refs[sl], logs), relevant, ref_ids[sl],
                  np.broadcast_to(np.arange(n1), (c, n1)))
        out[sl] = wsel[sl] @ logs.reshape(c, n1, F)
    return out.reshape((R, r) + tail)


def _lift_windowed(M, refs, y, ww, rows, check, ref_ids):
    """Windowed weights: only the data each reference's rows weigh (O(n window))."""
    from ._windowed import reference_blocks

    R, r = rows.shape
    tail = y.shape[1:]
    F = int(np.prod(tail))
    out = np.empty((R, r, F))
    step = max(1, _BLOCK // max(1, 4 * ww.width * F))
    for a in range(0, R, step):
        sl = slice(a, min(R, a + step))
        lo, wts = reference_blocks(ww, rows[sl])              # (c,), (c, r, U)
        c, _, U = wts.shape
        j = np.minimum(lo[:, None] + np.arange(U), len(y) - 1)  # padding: zero weights
        logs = M.log(refs[sl][:, None], y[j])                  # (c, U, *batch, *ps)
        check.add(check.ratio(refs[sl], logs), np.abs(wts).max(axis=1) > 0, ref_ids[sl], j)
        out[sl] = wts @ logs.reshape(c, U, F)
    return out.reshape((R, r) + tail)


def _tangent_controls(M, t, y, w, lam, refs, rows, ref_ids, tol):
    """Tangent control vectors ``T[a, k] = sum_j W[rows[a, k], j] log_{refs[a]}(y_j)``.

    Three exact-or-controlled paths: Euclidean manifolds use the banded solve
    directly (``log`` is a difference and the rows of W sum to one); otherwise the
    windowed weights of :mod:`manifit._windowed` (linear in n, truncated at `tol`),
    or, for at most 1500 data whose weights do not decay (``tol = 0``,
    ``lam = inf``, heavy smoothing, few data), the dense weight matrix.  Beyond
    1500 data the windowed rows are always used, spanning all data if they must,
    so memory stays bounded by the lifting blocks.
    """
    rows = np.asarray(rows)
    valid = rows >= 0
    n1 = len(t)
    if isinstance(M, Euclidean):
        x = fit_controls(t, y.reshape(n1, -1), w, lam).reshape((2 * n1,) + y.shape[1:])
        T = x[np.clip(rows, 0, None)] - refs[:, None]
        return np.where(valid.reshape(valid.shape + (1,) * (T.ndim - 2)), T, 0.0)
    check = _CutLocusCheck(M)
    h = np.diff(t)
    uneven = h.max() / h.min() if len(h) else 1.0
    dense_max = _DENSE_MAX if uneven <= 1e3 or lam == 0 else 2 * _DENSE_MAX
    ww = None
    if n1 > dense_max or tol > 0:
        from ._windowed import WindowedWeights

        ww = WindowedWeights(t, w, lam, tol)
        good = ww.worthwhile and np.isfinite(lam) and (uneven <= 1e3 or lam == 0)
        if n1 <= dense_max and not good:
            ww = None   # few data, weights that do not decay, or very uneven times: dense
        elif uneven > 1e5 and 0 < lam < np.inf:
            _warn(f"`t` is very unevenly spaced (largest / smallest spacing = {uneven:.1e}); "
                  "the linear-time weights come from the Reinsch normal equations, which lose "
                  "accuracy there (about 1e-5 relative at 2.5e7).  Merge nearly coincident "
                  "times or fit fewer than 3000 points at once for full accuracy.",
                  AccuracyWarning)
    if ww is not None:
        T = _lift_windowed(M, refs, y, ww, rows, check, ref_ids)
    else:
        T = _lift_full(M, refs, y, weight_matrix(t, w, lam), rows, valid, check, ref_ids)
    check.warn()
    return T


def _warn_cut_locus(offenders, count):
    pairs = []
    for o in offenders[:5]:
        i = o[0]
        src = f"y[{i}]" if i >= 0 else "the reference point"
        batch = "" if len(o) <= 2 else f" (batch index {tuple(o[2:])})"
        pairs.append(f"log_{src}(y[{o[1]}]){batch}")
    more = f" and {count - len(pairs)} more" if count > len(pairs) else ""
    _warn(
        f"data at or near a cut locus: {', '.join(pairs)}{more} reach "
        f"{_CUT_MARGIN:g} of the injectivity radius; the minimizing geodesic is (nearly) "
        "not unique there, so the fitted curve depends on an arbitrary choice and may change "
        "abruptly under small perturbations of the data.", CutLocusWarning)


def _fit_blend(M, t, y, w, lam, tol):
    n = len(t) - 1
    rows = 2 * np.arange(n + 1)[:, None] - 2 + np.arange(6)       # rows 2i-2 .. 2i+3
    valid = (rows >= 0) & (rows <= 2 * n + 1)
    rows = np.where(valid, rows, -1)
    tv = _tangent_controls(M, t, y, w, lam, y, rows, np.arange(n + 1), tol)
    return BlendedCubicSpline(M, t, lam, y, rows, tv, valid)


def _fit_pairs(M, t, y, w, lam, tol):
    """Rows 2i, 2i+1 of W lifted at d_i: the 2(n+1) tangent vectors of Defs. 4.x, 6.x."""
    n = len(t) - 1
    rows = 2 * np.arange(n + 1)[:, None] + np.arange(2)
    return _tangent_controls(M, t, y, w, lam, y, rows, np.arange(n + 1), tol)


def _fit_bezier(M, t, y, w, lam, tol, method):
    return CompositeBezierCurve(M, t, lam, y, _fit_pairs(M, t, y, w, lam, tol), method)


def _fit_bezier_like(M, t, y, w, lam, tol, method):
    return BezierLikeCurve(M, t, lam, y, _fit_pairs(M, t, y, w, lam, tol), method)


def _fit_tangent(M, t, y, w, lam, tol):
    """One tangent space: the control vectors are the Euclidean smoothing spline of
    the lifted data, solved directly by the banded engine (O(n))."""
    n = len(t) - 1
    if n % 2 == 0:
        ref = y[n // 2]
    else:
        ref = M.geodesic(y[(n - 1) // 2], y[(n + 1) // 2], 0.5)
    logs = M.log(ref[None], y)[None]                       # (1, n+1, *batch, *ps)
    check = _CutLocusCheck(M)
    check.add(check.ratio(ref[None], logs), np.ones((1, n + 1), dtype=bool),
              np.array([n // 2 if n % 2 == 0 else -1]), np.arange(n + 1)[None])
    check.warn()
    logs = logs[0]
    x = fit_controls(t, logs.reshape(n + 1, -1), w, lam).reshape((2 * n + 2,) + y.shape[1:])
    return TangentSpaceSpline(M, t, lam, ref, x)


def _fit_unwrap(M, t, y, w, lam, tol):
    from ._unwrap import fit_circle

    return fit_circle(M, t, y, w, lam)


def _fit_unrolled(M, t, y, w, lam, tol):
    from ._unrolled import fit_unrolled

    return fit_unrolled(M, t, y, w, lam)


_FITTERS = {
    "blend": _fit_blend,
    "bezier": lambda M, t, y, w, lam, tol: _fit_bezier(M, t, y, w, lam, tol, "bezier"),
    "bezier-midpoint": lambda M, t, y, w, lam, tol: _fit_bezier(M, t, y, w, lam, tol,
                                                                 "bezier-midpoint"),
    "bl1": lambda M, t, y, w, lam, tol: _fit_bezier_like(M, t, y, w, lam, tol, "bl1"),
    "bl2": lambda M, t, y, w, lam, tol: _fit_bezier_like(M, t, y, w, lam, tol, "bl2"),
    "tangent": _fit_tangent,
    "unwrap": _fit_unwrap,
    "unrolled": _fit_unrolled,
}


def _check_method(method):
    if not isinstance(method, str):
        raise TypeError(f"`method` must be a string; got {type(method).__name__}.")
    if method not in _FITTERS:
        raise ValueError(f"`method` must be one of {', '.join(map(repr, _FITTERS))}; "
                         f"got method = {method!r}.")
    return method


def make_smoothing_spline(M, t, y, w=None, lam=None, *, method="blend", tol=1e-15,
                          criterion="gcv", k=5):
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
        and a pair ``(rotations, translations)`` on ``SE3()``.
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
    Section 7.1 reaches the exact optimum); it costs O(n^2) exp/log per pass.
    The paper's construction costs ``n(n+1)`` logarithms (every datum in every
    tangent space).  With ``tol > 0`` only the data whose weights exceed ``tol``
    are lifted: a window of about 50 data at ``lam = 0``, growing like
    ``(lam/mean(w))^(1/4)/mean(h)``, chosen per reference from the weights
    themselves (see :mod:`manifit._windowed`), so time and memory are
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
    method = _check_method(method)
    t, origin = _times_to_seconds(t)
    t = check_times(t)
    y = check_data(M, _coerce_data(M, y), len(t))
    w = check_weights(w, len(t))
    tol = _check_tol(tol)
    if lam is None:
        from ._gcv import MIN_POINTS, _check_criterion, _check_k, _select_lam

        criterion = _check_criterion(criterion)
        if len(t) < MIN_POINTS:
            raise ValueError(f"`t` must have at least {MIN_POINTS} entries to choose `lam` by "
                             f"cross-validation (`lam=None`); got {len(t)}.  Pass `lam`.")
        k = _check_k(k, len(t)) if criterion == "kfold" else k
        chosen, grid, scores = _select_lam(M, t, y, w, method, criterion, k)
        curve = _FITTERS[method](M, t, y, w, float(chosen), tol)
        curve._lam_grid, curve._lam_scores = np.asarray(grid), np.asarray(scores)
        curve._lam_criterion = criterion
        return _stamp_time_origin(curve, origin)
    lam = check_lam(lam)
    return _stamp_time_origin(_FITTERS[method](M, t, y, w, lam, tol), origin)


def _check_tol(tol):
    if isinstance(tol, (bool, np.bool_)) or not isinstance(tol, (int, float, np.floating, np.integer)):
        raise TypeError(f"`tol` must be a real number; got {type(tol).__name__}.")
    if not (0.0 <= tol < 1.0):
        raise ValueError(f"`tol` must be in [0, 1); got tol = {tol}.")
    return float(tol)


def make_interp_spline(M, t, y, *, method="blend", tol=1e-15):
    """The interpolating curve: :func:`make_smoothing_spline` with ``lam = 0``.

    With ``lam = 0`` the Euclidean weights are those of the natural cubic
    interpolating spline (solved exactly, not as a limit).  Every method but
    ``"bezier-midpoint"`` passes through the data; ``"bezier"`` is then the curve
    of Definition 3.1 (Algorithm 1).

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
