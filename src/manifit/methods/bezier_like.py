r"""Bézier-like curves built on blossoms (Section 6 of the paper): ``"bl1"``
(Definition 6.4) and ``"bl2"`` (Definition 6.11 with the transfers of Remark 6.15,
the reading that the paper's Section 7 numbers use; see the errata page)."""

from __future__ import annotations

import functools

import numpy as np

from ..engine import junction
from ..kernels import curve_eval
from ._curve import ManifoldCurve, _readonly, _smoothstep
from ._derivatives import column
from ._lift import pair_controls

__all__ = ["BezierLikeCurve", "fit_bezier_like"]

#: Method names of this family and what they are.
METHODS = {
    "bl1": "Bezier-like curve of type I (Definition 6.4)",
    "bl2": "Bezier-like curve of type II (Definition 6.11, transfers of Remark 6.15)",
}


def fit_bezier_like(M, t, y, w, lam, truncation, method="bl1", bc=None):
    """``method="bl1"`` or ``"bl2"`` for checked arguments; `bc` the end
    conditions (None: natural) of the tangent-space splines."""
    return BezierLikeCurve(M, t, lam, y, pair_controls(M, t, y, w, lam, truncation, bc), method)


FITTERS = {m: functools.partial(fit_bezier_like, method=m) for m in ("bl1", "bl2")}


class BezierLikeCurve(ManifoldCurve):
    r"""Bézier-like curves built on blossoms (Section 6).

    ``method="bl1"`` (Definition 6.4): first De Casteljau level made of the
    tangent-space straight lines ``exp_{d_k}(p~_k + tau (b~_k^+ - p~_k))`` and
    ``exp_{d_{k+1}}(b~_{k+1}^- + tau (p~_{k+1} - b~_{k+1}^-))`` around the
    geodesic from ``b_k^+`` to ``b_{k+1}^-``; the next two levels are weighted
    geodesic averages with weight ``w(tau) = 3 tau^2 - 2 tau^3``.  At the two ends
    the same straight line is used (the paper leaves gamma_0, gamma_n undefined).
    6 exp and 4 log per time (Table 2: 8 and 4, with 2 exp of control points that
    are precomputed here).

    ``method="bl2"`` (Definition 6.11 with the transfers of Remark 6.15): quadratic
    Bézier curves in ``T_{d_k}`` on ``(p~_k, b~_k^+, b~_{k+1}^-)`` and in
    ``T_{d_{k+1}}`` on ``(b^_k^+, b^_{k+1}^-, p^_{k+1})``, mapped by exp and
    blended with ``w(tau)``, where ``b~_{k+1}^- = log_{d_k}(exp_{d_{k+1}}(.))`` and
    ``b^_k^+ = log_{d_{k+1}}(exp_{d_k}(.))`` are transferred once at fit time.
    3 exp and 1 log per time (Table 2: 5 and 3 with the transfers).

    Both are C^1 and interpolate as ``lam -> 0``, but are not the natural
    smoothing spline in R^m (Remark 6.17).  With non-uniform times the junction
    points are ``(h_k b~^- + h_{k-1} b~^+)/(h_{k-1} + h_k)`` so that the
    tangent-space lines keep one velocity across each knot.

    Parameters
    ----------
    manifold, t, lam
        As for :class:`~manifit.ManifoldCurve`.
    y, tv
        As for :class:`~manifit.CompositeBezierCurve`: the data points ``d_i`` and
        the control vectors ``b~_i^-, b~_i^+`` at each.
    method : {"bl1", "bl2"}
        The type of Bézier-like curve (see above).

    Examples
    --------
    Data along a wave near the north pole; the velocity is tangent to the sphere:

    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> M, p = Sphere(2), np.array([0.0, 0.0, 1.0])
    >>> t = np.linspace(0.0, 1.0, 7)
    >>> y = M.exp(p, np.stack([t, 0.3 * np.sin(3 * t), 0 * t], axis=-1))
    >>> curve = manifit.make_smoothing_spline(M, t, y, lam=1e-3, method="bl2")
    >>> type(curve).__name__, curve.method
    ('BezierLikeCurve', 'bl2')
    >>> v = curve(0.3, nu=1)                            # velocity, tangent at curve(0.3)
    >>> abs(float(curve(0.3) @ v)) < 1e-8
    True
    """

    windowed_lift = True

    @property
    def kernel_family(self):
        """The compiled kernels of its type, ``"bl1"`` or ``"bl2"``."""
        return self.method

    def __init__(self, manifold, t, lam, y, tv, method):
        super().__init__(manifold, t, lam, y.shape[1:len(y.shape) - manifold.point_ndim])
        M = manifold
        self.method = method
        n = len(t) - 1
        self._d = y
        self._tv = _readonly(tv.reshape((2 * (n + 1),) + tv.shape[2:]))
        self._tv_ref = np.repeat(np.arange(n + 1), 2)
        self._tv_ref.setflags(write=False)
        # Native vectors at d_i: junction p~_i, b~_i^- (row 2i), b~_i^+ (row 2i+1).
        pt = np.empty((n + 1,) + y.shape[1:])
        pt[0], pt[n] = tv[0, 0], tv[n, 1]
        if n > 1:
            inner = np.arange(1, n)
            pt[1:n] = junction(self._t, tv[1:n, 0], tv[1:n, 1], inner)
        k = np.arange(n)
        self._p = pt
        self._bplus = tv[k, 1]             # b~_k^+ in T_{d_k}
        self._bminus = tv[k + 1, 0]        # b~_{k+1}^- in T_{d_{k+1}}
        if method == "bl1":
            self._bplus_pt = M.exp(y[k], self._bplus)
            self._bminus_pt = M.exp(y[k + 1], self._bminus)
        else:
            # Transfers of Remark 6.15 (the reading of Definition 6.11 on the errata page, docs/errata.md).
            self._bminus_tr = M.log(y[k], M.exp(y[k + 1], self._bminus))   # in T_{d_k}
            self._bplus_tr = M.log(y[k + 1], M.exp(y[k], self._bplus))     # in T_{d_{k+1}}

    def _kernel_arrays(self, layout):
        """The compiled evaluation's arrays (:mod:`manifit.kernels`; its formula:
        ``kernel_family``)."""
        d, n = self._d, self.n_segments
        dk, d1 = d[:n], d[1:]
        vec = layout.vectors
        if self.method == "bl2":
            xl = np.stack([vec(self._p[:n], dk, 1), vec(self._bplus, dk, 1),
                           vec(self._bminus_tr, dk, 1)], axis=1)
            xr = np.stack([vec(self._bplus_tr, d1, 1), vec(self._bminus, d1, 1),
                           vec(self._p[1:], d1, 1)], axis=1)
            return (layout.points(d, 1), xl, xr)
        return (layout.points(d, 1), vec(self._p, d, 1), vec(self._bplus, dk, 1),
                       vec(self._bminus, d1, 1), layout.points(self._bplus_pt, 1),
                       layout.points(self._bminus_pt, 1))

    def _eval(self, k, tau):
        out = curve_eval(self, k, tau)   # compiled kernel (None: NumPy path)
        if out is not None:
            return out
        M = self._manifold
        m = len(k)
        tt = tau.reshape((m,) + (1,) * (self._d.ndim - 1))        # for tangent vectors
        wb = _smoothstep(tau).reshape((m,) + (1,) * len(self._batch_shape))  # for geodesics
        d0, d1 = self._d[k], self._d[k + 1]
        if self.method == "bl1":
            p0, bp, bm, p1 = self._p[k], self._bplus[k], self._bminus[k], self._p[k + 1]
            x0 = M.exp(d0, p0 + tt * (bp - p0))
            x1 = M.geodesic(self._bplus_pt[k], self._bminus_pt[k],
                            tau.reshape((m,) + (1,) * len(self._batch_shape)))
            x2 = M.exp(d1, bm + tt * (p1 - bm))
            y0 = M.geodesic(x0, x1, wb)
            y1 = M.geodesic(x1, x2, wb)
            return M.geodesic(y0, y1, wb)
        s = 1.0 - tt
        xl = s * s * self._p[k] + 2 * s * tt * self._bplus[k] + tt * tt * self._bminus_tr[k]
        xr = s * s * self._bplus_tr[k] + 2 * s * tt * self._bminus[k] + tt * tt * self._p[k + 1]
        return M.geodesic(M.exp(d0, xl), M.exp(d1, xr), wb)

    def _jets(self, E, k, tau, frozen):
        """The segment formula of ``_eval`` over the jets of `E`
        (:mod:`._derivatives`): its tangent-space polynomials, exponentials and
        geodesics, the weight ``w(tau)`` moving."""
        nb = len(self._batch_shape)
        tt = column(tau, self._d.ndim)                           # for tangent vectors
        w = E.scalar(_smoothstep(tau), 6.0 * tau * (1.0 - tau), 6.0 - 12.0 * tau, nb)
        d0, d1 = E.point(self._d[k]), E.point(self._d[k + 1])
        if self.method == "bl1":
            t = E.scalar(tau, np.ones_like(tau), np.zeros_like(tau), nb)
            p0, bp, bm, p1 = self._p[k], self._bplus[k], self._bminus[k], self._p[k + 1]
            x0 = E.exp(d0, E.tangent(p0 + tt * (bp - p0), bp - p0, 0.0 * bp))
            x1 = E.geo(E.point(self._bplus_pt[k]), E.point(self._bminus_pt[k]), t)
            x2 = E.exp(d1, E.tangent(bm + tt * (p1 - bm), p1 - bm, 0.0 * bm))
            return E.geo(E.geo(x0, x1, w), E.geo(x1, x2, w), w)
        s = 1.0 - tt
        a0, a1, a2 = self._p[k], self._bplus[k], self._bminus_tr[k]
        b0, b1, b2 = self._bplus_tr[k], self._bminus[k], self._p[k + 1]
        xl = s * s * a0 + 2 * s * tt * a1 + tt * tt * a2
        xr = s * s * b0 + 2 * s * tt * b1 + tt * tt * b2
        dxl = 2 * s * (a1 - a0) + 2 * tt * (a2 - a1)
        dxr = 2 * s * (b1 - b0) + 2 * tt * (b2 - b1)
        L = E.exp(d0, E.tangent(xl, dxl, 2.0 * ((a2 - a1) - (a1 - a0))))
        R = E.exp(d1, E.tangent(xr, dxr, 2.0 * ((b2 - b1) - (b1 - b0))))
        return E.geo(L, R, w)

    def _control_points(self, i):
        M = self._manifold
        d0, d1 = self._d[i], self._d[i + 1]
        return np.stack([M.exp(d0, self._p[i]), M.exp(d0, self._bplus[i]),
                         M.exp(d1, self._bminus[i]), M.exp(d1, self._p[i + 1])])


#: Method names of this family and their curve classes.
CURVES = {"bl1": BezierLikeCurve, "bl2": BezierLikeCurve}
