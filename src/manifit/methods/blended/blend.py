r"""The blended cubic spline of the paper (Section 5, Definition 5.5, Algorithms 3-4).

For every data point :math:`d_i` the data are lifted into :math:`T_{d_i}\mathcal M`
by the logarithm and the Euclidean smoothing spline is taken there (rows
``2i-2 .. 2i+3`` of the weight matrix, Proposition 5.9); on segment ``k`` the
curve blends the splines of :math:`T_{d_k}` and :math:`T_{d_{k+1}}`.  Algorithm 3
as printed overwrites the vectors of one tangent space with those of the next,
and Algorithm 4 forgets to map the two Bézier values back to the manifold and
uses the global time for the local one; this module keeps each data point's own
vectors and evaluates :math:`\exp` of both (see the errata page).
"""

from __future__ import annotations

import numpy as np

from ...engine import bezier_eval, controls_from_rows
from ...kernels import curve_eval
from .._curve import ManifoldCurve, _smoothstep
from .._derivatives import derivative
from .._lift import tangent_controls
from ._euclidean import call_flat, eval_flat, fit_flat, is_flat, lazy_attribute, materialise

__all__ = ["BlendedCubicSpline", "fit_blend", "blend_rows"]


def blend_rows(n):
    """Rows ``2i-2 .. 2i+3`` of the weight matrix kept at each of the ``n+1``
    reference points, ``-1`` where they fall outside ``0 .. 2n+1``, and the mask."""
    rows = 2 * np.arange(n + 1)[:, None] - 2 + np.arange(6)
    valid = (rows >= 0) & (rows <= 2 * n + 1)
    return np.where(valid, rows, -1), valid


def fit_blend(M, t, y, w, lam, tol):
    """``method="blend"`` for validated arguments."""
    if is_flat(M):            # exactly Euclidean: the spline itself, once (._euclidean)
        return fit_flat(BlendedCubicSpline, M, t, y, w, lam)
    n = len(t) - 1
    rows, valid = blend_rows(n)
    tv = tangent_controls(M, t, y, w, lam, y, rows, np.arange(n + 1), tol)
    return BlendedCubicSpline(M, t, lam, y, rows, tv, valid)


class BlendedCubicSpline(ManifoldCurve):
    r"""Blended cubic spline (Definition 5.5; Algorithms 3 and 4, corrected).

    On segment ``k`` the curve is the weighted geodesic average

    .. math::

        B(t) = \mathrm{av}[(L(\tau), R(\tau)), (1 - w(\tau), w(\tau))],\quad
        w(\tau) = 3\tau^2 - 2\tau^3,

    of ``L = exp_{d_k}(x~(tau))`` and ``R = exp_{d_{k+1}}(y^(tau))``, the
    smoothing splines of the data lifted to the tangent spaces at ``d_k`` and
    ``d_{k+1}``.  Evaluation costs 3 exp and 1 log per time.

    The representation (Proposition 5.9) keeps, for every data point ``d_i``, its
    own control vectors: rows ``2i-2 .. 2i+3`` of the weight matrix applied to
    ``log_{d_i}(d_j)`` (6 for an inner point, 4 at the ends: ``6(n-1) + 8`` in all).

    Built by the fitting functions (:func:`manifit.make_smoothing_spline`,
    :func:`manifit.make_interp_spline`), not by hand; the arguments are
    the validated data and the quantities computed from them.

    Parameters
    ----------
    manifold : Manifold
        The manifold of the data.
    t : ndarray, shape (n+1,)
        The knots (data times).
    lam : float
        The smoothing parameter of the fit.
    y : ndarray, shape (n+1, *batch_shape, *point_shape)
        The data points ``d_i``, the reference points of the tangent spaces.
    rows : ndarray of int, shape (n+1, 6)
        The rows ``2i-2 .. 2i+3`` of the weight matrix kept at each ``d_i``
        (``-1`` outside ``0 .. 2n+1``), from ``blend_rows(n)``.
    tv : ndarray, shape (n+1, 6, *batch_shape, *point_shape)
        Those rows applied to ``log_{d_i}(d_j)``: the control vectors at ``d_i``.
    valid : ndarray of bool, shape (n+1, 6)
        Which of the six rows exist.

    Examples
    --------
    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.linspace(0.0, 1.0, 6)
    >>> y = np.stack([np.cos(t), np.sin(t), 0.3 * t], axis=-1)
    >>> y /= np.linalg.norm(y, axis=-1, keepdims=True)          # data on S^2
    >>> curve = manifit.make_smoothing_spline(Sphere(2), t, y, lam=1e-3)
    >>> type(curve).__name__, curve.method
    ('BlendedCubicSpline', 'blend')
    >>> s = np.linspace(0.0, 1.0, 11)
    >>> bool(np.allclose(np.linalg.norm(curve(s), axis=-1), 1.0))   # stays on S^2
    True
    >>> curve.tangent_vectors.shape                     # 6(n-1) + 8 vectors
    (32, 3)
    """

    method = "blend"

    def __init__(self, manifold, t, lam, y, rows, tv, valid):
        super().__init__(manifold, t, lam, y.shape[1:len(y.shape) - manifold.point_ndim])
        n = len(t) - 1
        self._d = y
        self._tv = tv[valid]                  # a fresh float array (boolean index)
        self._tv.setflags(write=False)
        self._tv_ref = np.repeat(np.arange(n + 1), valid.sum(axis=1))
        self._tv_ref.setflags(write=False)
        k = np.arange(n)
        # Left controls of segment k: rows 2k..2k+3 at d_k (slots 2..5);
        # right controls: the same rows at d_{k+1} (slots 0..3).
        self._left = controls_from_rows(self._t, tv[:n, 2:6], k)     # views: k = 0 .. n-1
        self._right = controls_from_rows(self._t, tv[1:, 0:4], k)

    def _eval(self, k, tau):
        out = curve_eval(self, k, tau)   # compiled kernel (None: NumPy path)
        if out is None:
            out = eval_flat(self, k, tau)    # exactly Euclidean, compiled (._euclidean)
        if out is not None:
            return out
        M = self._manifold
        L = M.exp(self._d[k], bezier_eval(self._left, k, tau))
        R = M.exp(self._d[k + 1], bezier_eval(self._right, k, tau))
        # Outside the domain the weight stays at 0 or 1 (the end's tangent cubic
        # continues); inside, tau stays unclipped so that the segment formula is
        # smooth across the knots for the finite-difference stencils.
        n = self.n_segments
        out = ((k == 0) & (tau < 0.0)) | ((k == n - 1) & (tau > 1.0))
        w = _smoothstep(np.where(out, np.clip(tau, 0.0, 1.0), tau))
        w = w.reshape((len(k),) + (1,) * (L.ndim - 1))
        return M.exp(L, w * M.log(L, R))

    def _eval_derivative(self, k, tau, nu):
        out = derivative(self, k, tau, nu)   # exact velocity (None: no closed form)
        return super()._eval_derivative(k, tau, nu) if out is None else out

    def _control_points(self, i):
        """Control points of the left Bézier curve, exp at d_i of its control vectors."""
        return self._manifold.exp(self._d[i], self._left[i])

    def __call__(self, s, nu=0, extrapolate=None):
        out = call_flat(self, s, nu, extrapolate)     # exactly Euclidean (._euclidean)
        return super().__call__(s, nu, extrapolate) if out is None else out

    __call__.__doc__ = ManifoldCurve.__call__.__doc__

    # A fit on exactly Euclidean data keeps the spline's controls and builds the
    # arrays above on first use (._euclidean); curve files hold the arrays.
    def __getattr__(self, name):
        return lazy_attribute(self, name)

    def _state(self):
        materialise(self)
        state = super()._state()
        state.pop("_euclid_x", None)
        return state


