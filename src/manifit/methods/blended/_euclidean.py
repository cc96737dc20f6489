r"""The blended spline on a Euclidean space, directly (``method="blend"``).

On :math:`\mathbb R^d` the logarithm is a difference and the rows of the weight
matrix sum to one, so the smoothing spline lifted into every tangent space is the
Euclidean smoothing spline less the reference point: the left and right splines
of a segment, and their blend, are that spline (the paper's Euclidean reduction).
The fit solves for it once (:func:`manifit.engine.smoothing_knots`, O(n)) and
keeps its Bézier controls ``X`` (``_euclid_x``, ``2n+2`` rows); the arrays of
:class:`~manifit.BlendedCubicSpline` (``_tv``, ``_tv_ref``, ``_left``,
``_right``, about 14 rows per knot) are filled from them on first use, with the
values of the general construction (the same operations on the same controls),
and curve files hold them, not ``X``.  Evaluation is one compiled loop over the
times that computes a segment's left and right controls from ``X`` as the
arrays hold them, so that a curve and its saved copy evaluate bit for bit alike.

Only for the exact type :class:`manifit.manifolds.Euclidean`: subclasses,
wrappers such as :class:`~manifit.CountingManifold` and user objects keep the
general path (their ``exp`` and ``log`` are called as documented).  With the
kernels switched off the fit builds the arrays at once (NumPy path).
"""

from __future__ import annotations

import numpy as np

from ...engine import (blend_arrays, blend_call_flat, blend_eval_flat, controls_from_knots,
                       smoothing_knots, spline_controls)
from .._cubic import in_domain
from .._boundary import boundary_factor, flat_ends
from .._curve import ManifoldCurve

__all__ = []

# Controls and data below this size have finite differences and junctions.
_SAFE = 1e307

#: The arrays of a blended spline built from ``_euclid_x`` on first use.
LAZY = ("_tv", "_tv_ref", "_left", "_right")


def is_flat(M):
    """Whether `M` declares the flat layout of the compiled blend
    (``M.kernel_kind == "euclidean"``: exactly :class:`manifit.manifolds.Euclidean`,
    not a subclass)."""
    return M.kernel_kind == "euclidean"


def _rows(n):
    """Rows ``2i-2 .. 2i+3`` of X kept at each data point (``blend_rows``) and the mask."""
    rows = 2 * np.arange(n + 1)[:, None] - 2 + np.arange(6)
    valid = (rows >= 0) & (rows <= 2 * n + 1)
    return np.where(valid, rows, -1), valid


def _construct(cls, M, t, lam, y, X):
    """``cls(...)`` from the rows ``X[2i-2 .. 2i+3] - y_i`` (the NumPy path)."""
    n = len(t) - 1
    rows, valid = _rows(n)
    T = X.reshape((2 * n + 2,) + y.shape[1:])[np.clip(rows, 0, None)]
    T -= y[:, None]
    T[~valid] = 0.0
    return cls(M, t, lam, y, rows, T, valid)


def fit_flat(cls, M, t, y, w, lam, bc=None):
    """The blended spline `cls` (:class:`~manifit.BlendedCubicSpline`) of data `y`
    on the Euclidean space `M`, from one solve of the smoothing spline (and the
    correction of the end conditions `bc`, None for natural ends)."""
    n1 = len(t)
    tail = y.shape[1:]
    y2 = y.reshape(n1, -1)
    g, gam = smoothing_knots(t, w, lam, y2)
    if bc is not None:      # (g is y2 itself only at lam = 0, where it is not changed)
        bfac = boundary_factor(t, w, lam, bc)
        g, gam = bfac.correct(g, gam, y2, flat_ends(bc, y2.shape[1]))
    ctrl = spline_controls(t, g, gam)
    if ctrl is None:        # kernels off, or two points: the arrays at once
        return _construct(cls, M, t, lam, y, controls_from_knots(t, g, gam))
    X, size = ctrl
    curve = cls.__new__(cls)
    ManifoldCurve.__init__(curve, M, t, lam, tail[:len(tail) - M.point_ndim])
    curve._d = y
    curve._euclid_x = X
    if y2.size and not (size < _SAFE and -_SAFE < float(np.min(y2)) and float(np.max(y2)) < _SAFE):
        materialise(curve)     # (else the arrays built from X, differences with y, are finite)
    return curve


def materialise(curve):
    """Build the arrays of :data:`LAZY` from ``_euclid_x`` if they are missing."""
    d = curve.__dict__
    X = d.get("_euclid_x")
    if X is None or "_tv" in d:
        return
    y = d["_d"]
    n = len(y) - 1
    tail = y.shape[1:]
    with np.errstate(over="ignore", invalid="ignore"):
        arrays = blend_arrays(d["_t"], X, y.reshape(n + 1, -1))
        if arrays is None:            # kernels off since the fit: the constructor's arrays
            full = _construct(type(curve), curve._manifold, d["_t"], d["_lam"], y, X)
            for key in LAZY:
                d[key] = full.__dict__[key]
            return
    tv, tv_ref, left, right = arrays
    tv = tv.reshape((len(tv),) + tail)
    tv.setflags(write=False)
    tv_ref.setflags(write=False)
    d["_tv"], d["_tv_ref"] = tv, tv_ref
    d["_left"] = left.reshape((n, 4) + tail)
    d["_right"] = right.reshape((n, 4) + tail)


def lazy_attribute(curve, name):
    """``curve.name`` for an attribute that is not set: one of :data:`LAZY` of a
    curve fitted on exactly Euclidean data (built now); AttributeError otherwise."""
    if name in LAZY and "_euclid_x" in curve.__dict__:
        materialise(curve)
        return curve.__dict__[name]
    raise AttributeError(f"{type(curve).__name__!r} object has no attribute {name!r}")


def eval_flat(curve, k, tau):
    """Values of a blended spline on exactly :class:`~manifit.manifolds.Euclidean`
    at segments `k`, local times `tau` (compiled, the operations of the NumPy
    path), or None (another manifold, or the kernels switched off)."""
    if not is_flat(curve._manifold):
        return None
    d = curve.__dict__
    y = d["_d"]
    n = len(y) - 1
    y2 = y.reshape(n + 1, -1)
    X = d.get("_euclid_x")
    if X is not None:
        out = blend_eval_flat(curve._h, y2, k, tau, X=X)
    else:
        out = blend_eval_flat(curve._h, y2, k, tau, left=curve._left.reshape(n, 4, -1),
                              right=curve._right.reshape(n, 4, -1))
    return None if out is None else out.reshape((len(k),) + y.shape[1:])


def call_flat(curve, s, nu, extrapolate):
    """``curve(s)`` on exactly :class:`~manifit.manifolds.Euclidean` in one compiled
    loop (locating and evaluating; the values of :meth:`ManifoldCurve.__call__`, bit
    for bit), or None where that method must run: derivatives, ``"geodesic"``
    extrapolation, times that are not real numbers, not finite or (without
    `extrapolate`) outside the domain (it raises), kernels off, values that may
    not be finite."""
    if (not is_flat(curve._manifold) or isinstance(nu, (bool, np.bool_))
            or not isinstance(nu, (int, np.integer)) or nu != 0
            or not (extrapolate is None or isinstance(extrapolate, (bool, np.bool_)))
            or isinstance(s, (str, bytes))):
        return None
    a = np.asarray(s)
    if a.dtype.kind not in "fiu" or a.size == 0:
        return None
    flat = a.astype(float, copy=False).ravel()
    t = curve._t
    if not in_domain(t, flat, extrapolate):
        return None
    d = curve.__dict__
    y = d["_d"]
    n = len(y) - 1
    y2 = y.reshape(n + 1, -1)
    X = d.get("_euclid_x")
    if X is not None:
        out = blend_call_flat(t, curve._h, y2, flat, not extrapolate, X=X)
    else:
        out = blend_call_flat(t, curve._h, y2, flat, not extrapolate,
                              left=curve._left.reshape(n, 4, -1),
                              right=curve._right.reshape(n, 4, -1))
    if out is None:
        return None
    with np.errstate(over="ignore", invalid="ignore"):
        if not np.isfinite(np.sum(out)):
            return None              # (the general method names the times)
    return out.reshape(a.shape + y.shape[1:])
