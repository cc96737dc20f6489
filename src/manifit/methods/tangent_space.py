r"""The single-tangent-space baseline "TS" of the paper's Section 7: every datum
lifted into the tangent space at the middle data point, one Euclidean smoothing
spline there, mapped back by the exponential."""

from __future__ import annotations

import numpy as np

from ..engine import SplineFactor, bezier_eval, segment_controls
from ..kernels import curve_eval
from ._curve import ManifoldCurve, _readonly
from ._boundary import boundary_factor, lifted_ends
from ._derivatives import cubic_jets
from ._lift import CutLocusCheck

__all__ = ["TangentSpaceSpline", "fit_tangent"]

#: Method names of this family and what they are.
METHODS = {"tangent": "single tangent space at the middle data point (TS, Section 7)"}


def fit_tangent(M, t, y, w, lam, truncation, bc=None):
    """One tangent space: the control vectors are the Euclidean smoothing spline of
    the lifted data, solved directly by the banded engine (O(n)), with the end
    conditions `bc` (None: natural; end velocities lifted at the reference)."""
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
    factor = SplineFactor(t, w, lam)
    if bc is None:
        x = factor.controls(logs.reshape(n + 1, -1))
    else:
        ends = None
        if bc.has_values:
            lifted = lifted_ends(M, ref, y, bc)
            ends = np.stack([np.zeros(ref.size) if v is None else np.asarray(v).reshape(-1)
                             for v in lifted])
        x = boundary_factor(t, w, lam, bc, factor).controls(logs.reshape(n + 1, -1), ends)
    return TangentSpaceSpline(M, t, lam, ref, x.reshape((2 * n + 2,) + y.shape[1:]))


FITTERS = {"tangent": fit_tangent}


class TangentSpaceSpline(ManifoldCurve):
    """The single-tangent-space baseline "TS" of Section 7: the Euclidean smoothing
    spline of ``log_{d_mid}(d_j)`` mapped back by ``exp_{d_mid}``, with
    ``d_mid = d_{(n-1)/2}`` for an odd number n of data ``d_0`` to ``d_{n-1}`` and the
    geodesic midpoint of ``d_{n/2-1}`` and ``d_{n/2}`` for an even n (by index, also
    for non-uniform times).
    1 exp and 0 log per time.

    Parameters
    ----------
    manifold, t, lam
        As for :class:`~manifit.ManifoldCurve`.
    ref : ndarray, shape (*batch_shape, *point_shape)
        The reference point ``d_mid``.
    x : ndarray, shape (2n+2, *batch_shape, *point_shape)
        The knot values and slopes of the Euclidean smoothing spline of
        ``log_{d_mid}(d_j)``, tangent vectors at ``d_mid``.

    Examples
    --------
    No reference point but the middle datum, whose tangent space holds every control:

    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.linspace(0.0, 1.0, 6)
    >>> y = Sphere(2).projection(np.stack([np.ones_like(t), t, t * t], axis=-1))
    >>> curve = manifit.make_smoothing_spline(Sphere(2), t, y, lam=1e-3, method="tangent")
    >>> type(curve).__name__, curve.reference_index[:3]
    ('TangentSpaceSpline', array([-1, -1, -1]))
    >>> curve(np.array([0.0, 0.5, 1.0])).shape
    (3, 3)
    """

    method = "tangent"
    fit_cost = 0.2
    cubic_on_flat = True
    kernel_family = "tangent"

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
        """The compiled evaluation's arrays (:mod:`manifit.kernels`; its formula:
        ``kernel_family``)."""
        ref = self._ref
        return (layout.points(ref[None], 1)[0], layout.vectors(self._ctrl, ref, 2))

    def _eval(self, k, tau):
        out = curve_eval(self, k, tau)   # compiled kernel (None: NumPy path)
        if out is not None:
            return out
        return self._manifold.exp(self._ref, bezier_eval(self._ctrl, k, tau))

    def _jets(self, E, k, tau, frozen):
        """``B = exp_ref(x(tau))`` over the jets of `E` (:mod:`._derivatives`)."""
        return E.exp(E.point(self._ref), E.tangent(*cubic_jets(self._ctrl, k, tau)))

    def _cubic_values(self, k, tau):
        """The tangent-space polynomial (no offset of the reference point)."""
        return bezier_eval(self._ctrl, k, tau)

    def _control_points(self, i):
        return self._manifold.exp(self._ref, self._ctrl[i])


#: Method names of this family and their curve classes.
CURVES = {"tangent": TangentSpaceSpline}
