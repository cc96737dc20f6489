r"""The single-tangent-space baseline "TS" of the paper's Section 7: every datum
lifted into the tangent space at the middle data point, one Euclidean smoothing
spline there, mapped back by the exponential."""

from __future__ import annotations

import numpy as np

from ..engine import SplineFactor, bezier_eval, segment_controls
from ..kernels import curve_eval
from ._curve import ManifoldCurve, _readonly
from ._derivatives import derivative
from ._lift import CutLocusCheck

__all__ = ["TangentSpaceSpline", "fit_tangent"]

#: Method names of this family and what they are.
METHODS = {"tangent": "single tangent space at the middle data point (TS, Section 7)"}


def fit_tangent(M, t, y, w, lam, tol):
    """One tangent space: the control vectors are the Euclidean smoothing spline of
    the lifted data, solved directly by the banded engine (O(n))."""
    n = len(t) - 1
    if n % 2 == 0:
        ref = y[n // 2]
    else:
        ref = M.geodesic(y[(n - 1) // 2], y[(n + 1) // 2], 0.5)
    logs = M.log(ref[None], y)[None]                       # (1, n+1, *batch, *ps)
    check = CutLocusCheck(M)
    check.add(check.ratio(ref[None], logs), np.ones((1, n + 1), dtype=bool),
              np.array([n // 2 if n % 2 == 0 else -1]), np.arange(n + 1)[None])
    check.warn()
    logs = logs[0]
    x = SplineFactor(t, w, lam).controls(logs.reshape(n + 1, -1))
    return TangentSpaceSpline(M, t, lam, ref, x.reshape((2 * n + 2,) + y.shape[1:]))


FITTERS = {"tangent": fit_tangent}


class TangentSpaceSpline(ManifoldCurve):
    """The single-tangent-space baseline "TS" of Section 7: the Euclidean smoothing
    spline of ``log_{d_mid}(d_j)`` mapped back by ``exp_{d_mid}``, with
    ``d_mid = d_{n/2}`` for even n and the geodesic midpoint of ``d_{(n-1)/2}``
    and ``d_{(n+1)/2}`` for odd n (by index, also for non-uniform times).
    1 exp and 0 log per time.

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
    ref : ndarray, shape (*batch_shape, *point_shape)
        The reference point ``d_mid``.
    x : ndarray, shape (2n+2, *batch_shape, *point_shape)
        The knot values and slopes of the Euclidean smoothing spline of
        ``log_{d_mid}(d_j)``, tangent vectors at ``d_mid``.

    Examples
    --------
    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.linspace(0.0, 1.0, 6)
    >>> y = np.stack([np.cos(t), np.sin(t), 0.3 * t], axis=-1)
    >>> y /= np.linalg.norm(y, axis=-1, keepdims=True)          # data on S^2
    >>> curve = manifit.make_smoothing_spline(Sphere(2), t, y, lam=1e-3, method="tangent")
    >>> type(curve).__name__, curve.reference_index[:3]
    ('TangentSpaceSpline', array([-1, -1, -1]))
    >>> curve(np.array([0.0, 0.5, 1.0])).shape
    (3, 3)
    """

    method = "tangent"

    def __init__(self, manifold, t, lam, ref, x):
        super().__init__(manifold, t, lam, ref.shape[:ref.ndim - manifold.point_ndim])
        self._ref = ref
        self._tv = _readonly(x)
        self._tv_ref = np.full(len(x), -1)
        self._tv_ref.setflags(write=False)
        self._ctrl = segment_controls(self._t, x)

    @property
    def reference_point(self):
        """The point ``d_mid`` whose tangent space holds the whole curve."""
        return self._ref

    def _kernel_arrays(self, layout):
        """The compiled evaluation's family and arrays (:mod:`manifit.kernels`)."""
        ref = self._ref
        return "tangent", (layout.points(ref[None], 1)[0], layout.vectors(self._ctrl, ref, 2))

    def _eval(self, k, tau):
        out = curve_eval(self, k, tau)   # compiled kernel (None: NumPy path)
        if out is not None:
            return out
        return self._manifold.exp(self._ref, bezier_eval(self._ctrl, k, tau))

    def _eval_derivative(self, k, tau, nu):
        out = derivative(self, k, tau, nu)   # exact velocity (None: no closed form)
        return super()._eval_derivative(k, tau, nu) if out is None else out

    def _control_points(self, i):
        return self._manifold.exp(self._ref, self._ctrl[i])


