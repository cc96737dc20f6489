r"""Fitting functions: ``make_smoothing_spline`` and ``make_interp_spline``.

All methods of the paper follow one recipe (its equations (23), (29)): compute
the Euclidean weights ``W`` once (they depend only on ``t``, ``w`` and ``lam``),
lift the data into the tangent space of a reference point with the logarithm,
take the weighted sums there, and map back with the exponential.  The methods
differ in which control vectors they keep in which tangent space and in how a
segment is evaluated (see the curve classes in :mod:`manifit._curves`).
"""

from __future__ import annotations

import warnings

import numpy as np

from ._curves import (BezierLikeCurve, BlendedCubicSpline, CompositeBezierCurve,
                      TangentSpaceSpline)
from ._smoothing import weight_matrix
from ._validation import check_data, check_lam, check_times, check_weights
from ._warnings import CutLocusWarning
from .manifolds import as_manifold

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
}

# Data closer than this fraction of the injectivity radius to a cut locus warn.
_CUT_MARGIN = 0.999
# Lifting is done in blocks of about this many scalar entries.
_BLOCK = 1 << 22


def _coerce_data(M, y):
    """Accept scipy Rotation objects as data on SO(3) (or manifolds that convert them)."""
    try:
        from scipy.spatial.transform import Rotation
    except ImportError:  # pragma: no cover
        return y
    if isinstance(y, Rotation):
        conv = getattr(M, "from_rotation", None)
        if callable(conv):
            return conv(y)
        if tuple(M.point_shape) == (3, 3):
            return y.as_matrix()
        raise TypeError(f"`y` is a scipy Rotation, which {M!r} cannot take; use SO(3).")
    return y


def _lift(M, refs, y, wsel, ref_index=None):
    """Weighted tangent-space sums ``T[a] = wsel[a] @ log_{refs[a]}(y)``.

    Parameters
    ----------
    refs : ndarray, shape (R, *batch, *ps)
    y : ndarray, shape (n+1, *batch, *ps)
    wsel : ndarray, shape (R, r, n+1)
    ref_index : ndarray of int, shape (R,), optional
        Data index of each reference (for warnings); -1 for a non-data point.

    Returns
    -------
    ndarray, shape (R, r, *batch, *ps)
    """
    R, r, n1 = wsel.shape
    tail = y.shape[1:]
    F = int(np.prod(tail))
    out = np.empty((R, r, F))
    step = max(1, _BLOCK // max(1, n1 * F))
    offenders = []
    for a in range(0, R, step):
        sl = slice(a, a + step)
        ref = refs[sl][:, None]
        logs = M.log(ref, y[None])                      # (c, n+1, *batch, *ps)
        radius = np.asarray(M.injectivity_radius(refs[sl]))
        if np.any(np.isfinite(radius)):
            ratio = np.asarray(M.norm(ref, logs)) / radius[:, None]
            bad = np.argwhere(ratio >= _CUT_MARGIN)
            offenders.extend((a + int(b[0]),) + tuple(int(x) for x in b[1:]) for b in bad[:20])
        out[sl] = wsel[sl] @ logs.reshape(logs.shape[0], n1, F)
    if offenders:
        _warn_cut_locus(offenders, ref_index)
    return out.reshape((R, r) + tail)


def _warn_cut_locus(offenders, ref_index):
    pairs = []
    for o in offenders[:5]:
        i = o[0] if ref_index is None else int(ref_index[o[0]])
        src = f"y[{i}]" if i >= 0 else "the reference point"
        batch = "" if len(o) <= 2 else f" (batch index {tuple(o[2:])})"
        pairs.append(f"log_{src}(y[{o[1]}]){batch}")
    more = f" and {len(offenders) - 5} more" if len(offenders) > 5 else ""
    warnings.warn(
        f"data at or near a cut locus: {', '.join(pairs)}{more} reach "
        f"{_CUT_MARGIN:g} of the injectivity radius; the minimizing geodesic is (nearly) "
        "not unique there, so the fitted curve depends on an arbitrary choice and may change "
        "abruptly under small perturbations of the data.",
        CutLocusWarning, stacklevel=4)


def _fit_blend(M, t, y, w, lam):
    n = len(t) - 1
    W = weight_matrix(t, w, lam)
    rows = 2 * np.arange(n + 1)[:, None] - 2 + np.arange(6)       # rows 2i-2 .. 2i+3
    valid = (rows >= 0) & (rows <= 2 * n + 1)
    wsel = W[np.clip(rows, 0, 2 * n + 1)] * valid[..., None]
    tv = _lift(M, y, y, wsel, np.arange(n + 1))
    return BlendedCubicSpline(M, t, lam, y, rows, tv, valid)


def _fit_pairs(M, t, y, w, lam):
    """Rows 2i, 2i+1 of W lifted at d_i: the 2(n+1) tangent vectors of Defs. 4.x, 6.x."""
    n = len(t) - 1
    W = weight_matrix(t, w, lam)
    rows = 2 * np.arange(n + 1)[:, None] + np.arange(2)
    return _lift(M, y, y, W[rows], np.arange(n + 1))


def _fit_bezier(M, t, y, w, lam, method):
    return CompositeBezierCurve(M, t, lam, y, _fit_pairs(M, t, y, w, lam), method)


def _fit_bezier_like(M, t, y, w, lam, method):
    return BezierLikeCurve(M, t, lam, y, _fit_pairs(M, t, y, w, lam), method)


def _fit_tangent(M, t, y, w, lam):
    n = len(t) - 1
    if n % 2 == 0:
        ref = y[n // 2]
    else:
        ref = M.geodesic(y[(n - 1) // 2], y[(n + 1) // 2], 0.5)
    W = weight_matrix(t, w, lam)
    x = _lift(M, ref[None], y, W[None], np.array([n // 2 if n % 2 == 0 else -1]))[0]
    return TangentSpaceSpline(M, t, lam, ref, x)


def _fit_unwrap(M, t, y, w, lam):
    from ._unwrap import fit_circle

    return fit_circle(M, t, y, w, lam)


_FITTERS = {
    "blend": _fit_blend,
    "bezier": lambda M, t, y, w, lam: _fit_bezier(M, t, y, w, lam, "bezier"),
    "bezier-midpoint": lambda M, t, y, w, lam: _fit_bezier(M, t, y, w, lam, "bezier-midpoint"),
    "bl1": lambda M, t, y, w, lam: _fit_bezier_like(M, t, y, w, lam, "bl1"),
    "bl2": lambda M, t, y, w, lam: _fit_bezier_like(M, t, y, w, lam, "bl2"),
    "tangent": _fit_tangent,
    "unwrap": _fit_unwrap,
}


def _check_method(method):
    if not isinstance(method, str):
        raise TypeError(f"`method` must be a string; got {type(method).__name__}.")
    if method not in _FITTERS:
        raise ValueError(f"`method` must be one of {', '.join(map(repr, _FITTERS))}; "
                         f"got method = {method!r}.")
    return method


def make_smoothing_spline(M, t, y, w=None, lam=None, *, method="blend"):
    r"""Fit a smooth curve on a manifold to time-labelled data.

    Parameters
    ----------
    M : Manifold
        The manifold (or any object with ``exp``, ``log`` and ``point_shape``).
    t : array_like, shape (n+1,)
        Strictly increasing times, at least two.
    y : array_like, shape (n+1, *batch, *M.point_shape)
        Data points; several curves sharing the same times are fitted at once
        along the batch axes.  A :class:`scipy.spatial.transform.Rotation` is
        accepted on ``SO(3)``.
    w : array_like, shape (n+1,), optional
        Positive weights of the data (default all ones).
    lam : float
        Smoothing parameter ``>= 0``: the weight of the roughness term, exactly as
        in :func:`scipy.interpolate.make_smoothing_spline`.  ``lam = 0``
        interpolates (solved exactly); ``lam = inf`` gives the weighted
        least-squares straight line in each tangent space.  The paper's λ with
        unit-spaced times is ``lam = 1/λ`` (``lam = h**3/λ`` for spacing ``h``).
    method : str, optional
        One of ``"blend"`` (default), ``"bezier"``, ``"bezier-midpoint"``,
        ``"bl1"``, ``"bl2"``, ``"tangent"``, ``"unwrap"`` (see Notes).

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
    ============= ==================================================== =========

    (exp/log per evaluation time; control points are computed at fit time.)
    Construction costs ``n(n+1)`` logarithms (one per data point per reference
    point) and O(n^2) memory for the weights.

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
    t = check_times(t)
    y = check_data(M, _coerce_data(M, y), len(t))
    w = check_weights(w, len(t))
    lam = check_lam(lam)
    return _FITTERS[method](M, t, y, w, lam)


def make_interp_spline(M, t, y, *, method="blend"):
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
    return make_smoothing_spline(M, t, y, lam=0.0, method=method)
