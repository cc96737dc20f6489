r"""Composite cubic Bézier curves (Sections 3 and 4 of the paper).

``"bezier"`` is Definition 4.7 (Definition 3.1 / Algorithm 1 at ``lam = 0``):
junction points by Proposition 4.6; ``"bezier-midpoint"`` is Definition 4.1 /
Algorithm 2: the junction on the geodesic between the two inner control points.
Both lift rows ``2i, 2i+1`` of the Euclidean weights at each data point.
"""

from __future__ import annotations

import functools

import numpy as np

from ..engine import junction
from ..kernels import curve_eval
from ._curve import ManifoldCurve, _readonly
from ._lift import pair_controls

__all__ = ["CompositeBezierCurve", "fit_bezier"]

#: Method names of this family and what they are.
METHODS = {
    "bezier": "composite cubic Bezier curve, p_i by Proposition 4.6 (Definition 4.7; "
              "Definition 3.1 / Algorithm 1 at lam = 0)",
    "bezier-midpoint": "composite cubic Bezier curve, p_i the geodesic midpoint "
                       "(Definition 4.1, Algorithm 2)",
}


def fit_bezier(M, t, y, w, lam, truncation, method="bezier", bc=None):
    """``method="bezier"`` or ``"bezier-midpoint"`` for checked arguments; `bc`
    the end conditions (None: natural) of the tangent-space splines."""
    return CompositeBezierCurve(M, t, lam, y, pair_controls(M, t, y, w, lam, truncation, bc),
                                method)


FITTERS = {m: functools.partial(fit_bezier, method=m) for m in ("bezier", "bezier-midpoint")}


class CompositeBezierCurve(ManifoldCurve):
    r"""C^1 composite cubic Bézier curve evaluated by the manifold De Casteljau
    algorithm (Definition 2.8) from control points on the manifold.

    ``method="bezier"`` (Definition 4.7): the junction points are
    ``p_i = exp_{d_i}((h_i b~_i^- + h_{i-1} b~_i^+)/(h_{i-1} + h_i))``
    (Proposition 4.6 with non-uniform times): interpolates as ``lam -> 0`` (with
    ``lam = 0`` it is the interpolating curve of Definition 3.1 / Algorithm 1) but
    is in general not differentiable at the knots (Proposition 4.11).

    ``method="bezier-midpoint"`` (Definition 4.1, Algorithm 2): ``p_i`` on the
    geodesic from ``b_i^-`` to ``b_i^+`` at ``h_{i-1}/(h_{i-1}+h_i)`` (the
    midpoint for uniform times): C^1, but may fail to interpolate when the data are
    spread out (Theorem 4.3, Example 4.5).

    Control points are precomputed at fit time, so an evaluation costs the 6 exp
    and 6 log of De Casteljau (Table 2 counts 10 exp and 6 log from the minimal
    representation of ``2n`` tangent vectors).

    Parameters
    ----------
    manifold, t, lam
        As for :class:`~manifit.ManifoldCurve`.
    y : ndarray, shape (n, *batch_shape, *point_shape)
        The data points ``d_i``.
    tv : ndarray, shape (n, 2, *batch_shape, *point_shape)
        The control vectors ``b~_i^-, b~_i^+`` at each ``d_i`` (rows ``2i`` and
        ``2i+1`` of the weight matrix applied to ``log_{d_i}(d_j)``).
    method : {"bezier", "bezier-midpoint"}
        How the junction points ``p_i`` are placed (see above).

    Examples
    --------
    Each segment is a cubic Bézier curve between two junction points:

    >>> import numpy as np
    >>> from manifit import make_smoothing_spline
    >>> from manifit.manifolds import Sphere
    >>> t = np.arange(5.0)
    >>> y = Sphere(2).projection(np.stack([np.ones(5), 0.3 * t, 0.1 * t ** 2], axis=-1))
    >>> curve = make_smoothing_spline(Sphere(2), t, y, lam=1e-3, method="bezier")
    >>> type(curve).__name__, curve.method
    ('CompositeBezierCurve', 'bezier')
    >>> b = curve.control_points(0)                     # (p_0, b_0^+, b_1^-, p_1)
    >>> bool(np.allclose(b[0], curve(0.0)) and np.allclose(b[3], curve(t[1])))
    True
    """

    windowed_lift = True
    cubic_on_flat = True
    kernel_family: str | None = "bezier"

    def __init__(self, manifold, t, lam, y, tv, method):
        super().__init__(manifold, t, lam, y.shape[1:len(y.shape) - manifold.point_ndim])
        M = manifold
        self.method = method
        n = len(t) - 1
        self._tv = _readonly(tv.reshape((2 * (n + 1),) + tv.shape[2:]))
        self._tv_ref = np.repeat(np.arange(n + 1), 2)
        self._tv_ref.setflags(write=False)
        pts = M.exp(y[:, None], tv)             # (n+1, 2): rows 2i, 2i+1 mapped at d_i
        p = np.empty((n + 1,) + y.shape[1:])
        p[0], p[n] = pts[0, 0], pts[n, 1]
        if n > 1:
            inner = np.arange(1, n)
            if method == "bezier":
                p[1:n] = M.exp(y[1:n], junction(self._t, tv[1:n, 0], tv[1:n, 1], inner))
            else:
                h = self._h
                a = h[inner - 1] / (h[inner - 1] + h[inner])
                p[1:n] = M.geodesic(pts[1:n, 0], pts[1:n, 1],
                                    a.reshape((n - 1,) + (1,) * (len(self._batch_shape))))
        k = np.arange(n)
        self._ctrl = np.stack([p[:-1], pts[k, 1], pts[k + 1, 0], p[1:]], axis=1)

    def _kernel_arrays(self, layout):
        """The compiled evaluation's arrays (:mod:`manifit.kernels`; its formula:
        ``kernel_family``)."""
        return (layout.points(self._ctrl, 2),)

    def _eval(self, k, tau):
        out = curve_eval(self, k, tau)   # compiled kernel (None: NumPy path)
        if out is not None:
            return out
        M = self._manifold
        x = [self._ctrl[k, j] for j in range(4)]
        tt = tau.reshape((len(k),) + (1,) * len(self._batch_shape))
        for level in range(3):
            x = [M.geodesic(x[j], x[j + 1], tt) for j in range(3 - level)]
        return x[0]

    def _jets(self, E, k, tau, frozen):
        """The De Casteljau levels over the jets of `E` (:mod:`._derivatives`),
        each a geodesic ``exp_a(t log_a b)`` whose end points and parameter all
        move."""
        t = E.scalar(tau, np.ones_like(tau), np.zeros_like(tau), len(self._batch_shape))
        x = [E.point(self._ctrl[k, j]) for j in range(4)]
        for level in range(3):
            x = [E.geo(x[j], x[j + 1], t) for j in range(3 - level)]
        return x[0]

    def _control_points(self, i):
        return self._ctrl[i]


#: Method names of this family and their curve classes.
CURVES = {"bezier": CompositeBezierCurve, "bezier-midpoint": CompositeBezierCurve}
