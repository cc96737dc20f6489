r"""The smoothing spline of Euclidean data in one pass: knot values, second
derivatives and the arrays of a blended spline, without a :class:`SplineFactor`.

A fit on a Euclidean space needs the spline of the data once, not rows of the
weight matrix.  :func:`smoothing_knots` solves for it in the Reinsch form with a
compiled ``L D L^T`` recurrence (:func:`manifit.kernels._engine.reinsch_knots`):
``R gamma = Q^T y`` (tridiagonal) for interpolation, and
``(R + lam Q^T W^{-1} Q) gamma = Q^T y`` (pentadiagonal) for ordinary spacings
and weights (ratios within 1e3 and 1e6, where the Reinsch form is as accurate as
the saddle-point solve, see :mod:`manifit.engine._windowed`).  Otherwise, and when
the kernels are switched off, it is :meth:`SplineFactor.knots` (LAPACK banded
solves).
"""

from __future__ import annotations

import warnings

import numpy as np

from .._warnings import AccuracyWarning
from ..kernels import engine_kernels, parallel_launch, parallel_release, writable
from ._factor import SplineFactor, check_spacings, effective_lam

__all__ = []

# Spacings and weights within these ratios use the Reinsch form for 0 < lam < inf
# (as manifit.engine._windowed does); beyond, the saddle-point solve.
_REGULAR_SPACING = 1e3
_REGULAR_WEIGHTS = 1e6


def smoothing_knots(t, w, lam, y):
    """Knot values ``g`` and second derivatives ``gamma`` (zero at both ends) of the
    smoothing spline of `y` (shape (n+1, F)); equal to ``SplineFactor(t, w,
    lam).knots(y)`` to rounding, with the same checks of the spacings.  For
    interpolation `g` may be `y` itself (not a copy)."""
    y = np.ascontiguousarray(y, dtype=np.float64)
    h = np.diff(t)
    n = len(h)
    kern = engine_kernels()
    lam = effective_lam(t, w, lam)
    if kern is None or n < 2 or np.isinf(lam):      # lam = inf: the straight line
        return SplineFactor(t, w, lam).knots(y)
    d = 1.0 / w
    if lam == 0.0:
        alpha, beta, kg, kgam = 1.0, 0.0, 0.0, 1.0
    else:
        if not (h.max() <= _REGULAR_SPACING * h.min() and w.max() <= _REGULAR_WEIGHTS * w.min()):
            return SplineFactor(t, w, lam).knots(y)
        unit = float(np.mean(h) ** 3 / np.mean(d))
        if lam <= unit:
            alpha, beta, kg, kgam = 1.0, lam, lam, 1.0
        else:
            alpha, beta, kg, kgam = 1.0 / lam, 1.0, 1.0, 1.0 / lam
    check_spacings(t, h)
    g = y if kg == 0.0 else np.empty(y.shape)       # interpolation: g = y (not copied)
    gam = np.empty(y.shape)
    with np.errstate(all="ignore"):
        kern.reinsch_knots(h, d, alpha, beta, kg, kgam, y, g, gam)
    if not (np.isfinite(np.sum(g)) and np.isfinite(np.sum(gam))):
        with warnings.catch_warnings():              # (check_spacings has warned)
            warnings.simplefilter("ignore", AccuracyWarning)
            return SplineFactor(t, w, lam).knots(y)  # its checks name the problem
    return g, gam


def _blend_kernels():
    """The compiled kernels of the blended spline (:mod:`manifit.kernels._blend`), or
    None when the kernels are off or numba is missing."""
    if engine_kernels() is None:
        return None
    from ..kernels import _blend

    return _blend


def spline_controls(t, g, gam):
    """``(X, size)``: the Bézier controls (2n+2, F) of the spline with knot values
    `g` and second derivatives `gam` (:func:`manifit.engine.controls_from_knots`,
    compiled, equal to rounding) and the largest ``|X|`` (NaN where one is not finite);
    None when the kernels are off or n < 2."""
    kern = engine_kernels()
    n = len(t) - 1
    if kern is None or n < 2:
        return None
    X = np.empty((2 * n + 2, g.shape[1]))
    with np.errstate(all="ignore"):
        size = kern.controls_from_knots(np.ascontiguousarray(np.diff(t)), np.ascontiguousarray(g),
                                        np.ascontiguousarray(gam), X)
    return X, float(size)


def blend_arrays(t, X, y):
    """``(tv, tv_ref, left, right)`` of a blended spline on a Euclidean space from
    the controls `X` (2n+2, F) of the smoothing spline of the data `y` (n+1, F), by
    the compiled :func:`manifit.kernels._engine.blend_state` (the values of
    ``BlendedCubicSpline(...)`` built from the rows ``X[2i-2 .. 2i+3] - y_i``);
    None when the kernels are off or n < 2."""
    kern = _blend_kernels()
    n = len(t) - 1
    if kern is None or n < 2:
        return None
    F = y.shape[1]
    tv = np.empty((6 * (n - 1) + 8, F))
    tv_ref = np.empty(len(tv), dtype=np.int64)
    left = np.empty((n, 4, F))
    right = np.empty((n, 4, F))
    with np.errstate(all="ignore"):
        kern.blend_state(np.ascontiguousarray(np.diff(t)), np.ascontiguousarray(X),
                         np.ascontiguousarray(y, dtype=np.float64), tv, tv_ref, left, right)
    return tv, tv_ref, left, right


def blend_eval_flat(h, d, k, tau, left=None, right=None, X=None):
    """``L + w (R - L)`` of a blended spline on a Euclidean space (d (n+1, F)) at
    segments `k`, local times `tau`, compiled: from its `left` and `right` controls
    (n, 4, F), or from the spline's controls `X` (2n+2, F) (the same values, bit for
    bit); None when the kernels are off or n < 2."""
    kern = _blend_kernels()
    n = len(h)
    if kern is None or n < 2:
        return None
    out = np.empty((len(k), d.shape[1]))
    k = np.ascontiguousarray(k, dtype=np.int64)
    tau = np.ascontiguousarray(tau, dtype=np.float64)
    nthreads = parallel_launch(out.size)
    try:
        if X is not None and nthreads:
            kern.blend_eval_controls_parallel(h, X, d, k, tau, out, 4 * nthreads)
        elif X is not None:
            kern.blend_eval_controls(h, X, d, k, tau, out)
        elif nthreads:
            kern.blend_eval_parallel(d, left, right, k, tau, n, out, 4 * nthreads)
        else:
            kern.blend_eval(d, left, right, k, tau, n, out)
    finally:
        if nthreads:
            parallel_release()
    return out


def blend_call_flat(t, h, d, s, clip, left=None, right=None, X=None):
    """:func:`blend_eval_flat` at times `s` (1-D, finite), located in the compiled
    loop as :meth:`manifit.ManifoldCurve._locate` locates them (clipped to the
    domain when `clip`): the same values, bit for bit; None when the kernels are
    off or n < 2."""
    kern = _blend_kernels()
    n = len(h)
    if kern is None or n < 2:
        return None
    out = np.empty((len(s), d.shape[1]))
    empty = np.empty((0, 4, d.shape[1]))
    args = tuple(writable(a) for a in (
        t, h, np.empty((0, d.shape[1])) if X is None else X, d,
        empty if left is None else left, empty if right is None else right,
        np.asarray(s, dtype=np.float64))) + (bool(clip), out)
    nthreads = parallel_launch(out.size)
    try:
        if nthreads:
            kern.blend_call_parallel(*args, 4 * nthreads)
        else:
            kern.blend_call(*args)
    finally:
        if nthreads:
            parallel_release()
    return out


#: Fewest points for which :func:`score_parts` uses the compiled pass (below, the
#: exact path costs little).
SCORE_FAST_MIN = 64


def score_parts(t, w, lam, y=None, refine=1):
    r"""The pieces of the GCV and leave-one-out scores in one compiled O(n) pass.

    Parameters
    ----------
    t : ndarray, shape (n+1,)
        Strictly increasing times (validated by the caller).
    w : ndarray, shape (n+1,)
        Positive weights.
    lam : float
        Roughness weight, ``0 <= lam <= inf``.
    y : ndarray, shape (n+1, F), optional
        Data; None for the complement alone.
    refine : int, optional
        Steps of iterative refinement of the solve (default 1).

    Returns
    -------
    (rr, c) or None
        ``rr[i] = sum_k (y - S y)_ik^2`` (None for ``y=None``) and
        ``c = diag(I - S)``, both shape (n+1,); None where the exact path of
        :meth:`SplineFactor.residual_parts` is to be taken: the kernels off,
        fewer than :data:`SCORE_FAST_MIN` points, ``lam`` (effectively) 0 or
        inf, spacings or weights spread beyond the ratios of the Reinsch path
        (1e3, 1e6), or a pivot out of floating-point range (the exact path then
        names the problem).

    Notes
    -----
    :func:`manifit.kernels._engine.score_parts` runs the block factorisation
    of the saddle-point matrix and its selected inverse
    (:mod:`manifit.engine._blocks`, the operations of
    :meth:`SplineFactor.complement`: `c` is equal bit for bit), then solves
    :math:`K (g, \eta) = (W y, 0)` with the same block factors plus `refine`
    steps of iterative refinement, and forms the residuals
    :math:`W^{-1} Q \eta` without cancellation against `y`.  The scores
    (sums) agree with those of :meth:`SplineFactor.residual_parts` to about
    1e-13 relative for ``lam / lam_u`` up to 1e8 and within 1e-9 at 1e20
    (both are refined solves; the difference is the conditioning of the
    problem).  About 8 times faster at n = 1e5 (no LAPACK band storage, one
    pass, no Python loop over the pieces).

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.engine import SplineFactor, score_parts
    >>> rng = np.random.default_rng(0)
    >>> t = np.cumsum(rng.uniform(0.5, 1.5, 200))
    >>> w = np.ones(200)
    >>> y = np.sin(t / 10)[:, None] + 0.1 * rng.standard_normal((200, 1))
    >>> parts = score_parts(t, w, 2.0, y)
    >>> r, c = SplineFactor(t, w, 2.0).residual_parts(y)
    >>> parts is None or bool(np.allclose(parts[0], (r * r)[:, 0], rtol=1e-12)
    ...                       and np.array_equal(parts[1], c))
    True
    """
    kern = engine_kernels()
    n = len(t) - 1
    if kern is None or n + 1 < SCORE_FAST_MIN:
        return None
    lam = effective_lam(t, w, lam)
    if not 0.0 < lam < np.inf:
        return None
    h = np.ascontiguousarray(np.diff(t), dtype=np.float64)
    w = np.ascontiguousarray(w, dtype=np.float64)
    if not (h.max() <= _REGULAR_SPACING * h.min() and w.max() <= _REGULAR_WEIGHTS * w.min()):
        return None
    yc = (np.empty((n + 1, 0)) if y is None
          else np.ascontiguousarray(np.asarray(y, dtype=np.float64).reshape(n + 1, -1)))
    rr = np.empty(n + 1)
    c = np.empty(n + 1)
    with np.errstate(all="ignore"):
        ok = kern.score_parts(h, w, 1.0 / lam, yc, int(refine), rr, c)
    if not (ok and np.isfinite(np.sum(c))):
        return None
    if y is None:
        return None, c
    if not np.isfinite(np.sum(rr)):
        return None
    return rr, c
