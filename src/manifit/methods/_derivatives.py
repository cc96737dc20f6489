r"""Exact velocities and accelerations of the fitted curves by the chain rule
through the differentials of ``exp`` and ``log`` (``M.jacobi()``,
:mod:`manifit.manifolds._jacobi`, and :mod:`._jets` to second order).

Every segment formula of the curve families is a composition of cubic (or
linear, quadratic) polynomials in tangent spaces, exponentials, logarithms and
geodesics.  Given the closed-form differentials of ``exp_p(v)`` and
``log_p(q)`` (Sphere(n), Quaternions, SO(3), SE(3), Hyperbolic(n),
affine-invariant SPD(n)), the derivatives of a segment are propagated forward
along the evaluation, one jet per intermediate point: ``(x, x')`` with the
direction axis of :mod:`manifit.manifolds._jacobi` (order 1, :class:`First`)
or ``(x, x', x'')`` (order 2, :func:`._jets.jets2`).  Each family writes its
segment formula once, over jets, as its curve class's ``_jets(E, k, tau,
frozen)`` with the operations of the engine ``E`` (``point``, ``tangent``,
``scalar``, ``exp``, ``geo``):

* ``"tangent"``: ``B = exp_ref(x(tau))``;
* ``"blend"``, ``"unrolled"``, ``"bl2"``: ``B = exp_L(w log_L R)`` with
  ``L = exp_{d_k}(x(tau))`` and ``R = exp_{d_{k+1}}(y(tau))``
  (the weight ``w`` is held at 0 or 1 outside the domain, where ``_eval``
  clamps it, so that its derivatives are 0 there);
* ``"bezier"``, ``"bezier-midpoint"``, ``"bl1"``: the De Casteljau levels, each a
  geodesic ``exp_a(t log_a b)`` whose end points and parameter all move.

The velocity is exact up to rounding (about ``1e-15`` relative to the speed; on
segments of geodesic length ``1e-6`` as on segments longer than 2 radians, see
tests/test_derivatives.py), and so is the covariant acceleration (``nu = 2``)
on the spheres, the quaternions, the hyperboloid, SO(3) and SE(3).  On affine
SPD it is the fourth-order central difference of exact velocities, taken in
ambient coordinates with step ``2e-3`` of the segment and made covariant at
``B(s)`` (the Levi-Civita correction ``- V B^{-1} V``): relative error about
``1e-11``.

Manifolds without closed-form differentials (``M.jacobi()`` gives
``None``: products, Grassmann, user manifolds, wrappers such as
``CountingManifold``) keep the finite differences of
``ManifoldCurve._fd_derivative``.

On Sphere(2) and SO(3) the methods ``"blend"``, ``"unrolled"``, ``"tangent"``,
``"bl2"``, ``"bezier"``, ``"bezier-midpoint"`` and ``"bl1"`` run the same chain
rule in one compiled pass per time (:func:`manifit.kernels.curve_derivatives`:
values, velocities and accelerations together) when the kernels are on;
``manifit.set_kernels(False)`` keeps this NumPy code.
"""

from __future__ import annotations

import numpy as np

from ._jets import jets2

__all__ = ["derivative", "First", "cubic_jets", "column"]

#: Step of the central difference of exact velocities (nu = 2, affine SPD), in local time.
ACCEL_STEP = 2e-3


# ---------------------------------------------------------------- polynomials
def _bernstein(ctrl, k, weights):
    """``sum_j weights[j] * ctrl[k, j]`` for arrays of segment indices."""
    c = ctrl[k]                                          # (m, 4, ...)
    shp = (len(k),) + (1,) * (c.ndim - 2)
    return sum(wj.reshape(shp) * c[:, j] for j, wj in enumerate(weights))


def cubic_jets(ctrl, k, tau):
    """A cubic Bézier curve of tangent vectors (controls ``ctrl[k]``) and its
    first two tau-derivatives."""
    s = 1.0 - tau
    val = _bernstein(ctrl, k, (s ** 3, 3 * s * s * tau, 3 * s * tau * tau, tau ** 3))
    der = _bernstein(ctrl, k, (-3 * s * s, 3 * s * s - 6 * s * tau, 6 * s * tau - 3 * tau * tau,
                               3 * tau * tau))
    der2 = _bernstein(ctrl, k, (6 * s, 6 * tau - 12 * s, 6 * s - 12 * tau, 6 * tau))
    return val, der, der2


def column(a, ndim):
    """Per-time scalars shaped to broadcast against (m, ...) arrays of `ndim` axes."""
    return np.asarray(a, dtype=float).reshape((len(a),) + (1,) * (ndim - 1))


# ------------------------------------------------------------ order 1
def _exp(J, p, dp, v, dv):
    """``exp_p(v)`` and its derivative."""
    if dp is None and dv is None:
        return J.M.exp(p, v), None
    return J.exp_jvp(p, v, dp, dv)


def _log(J, p, dp, q, dq):
    """``log_p(q)`` and its derivative."""
    if dp is None and dq is None:
        return J.M.log(p, q), None
    return J.log_jvp(p, q, dp, dq)


class First:
    """Jets of order 1, ``(x, x')`` (the derivative with one leading direction
    axis of length 1, the convention of :mod:`manifit.manifolds._jacobi`, or None
    when zero), by the closed-form differentials ``J = M.jacobi()``."""

    order = 1

    def __init__(self, J):
        self.J = J
        self.pndim = len(J.M.point_shape)

    def point(self, p):
        """A point that does not move."""
        return (p, None)

    def tangent(self, x, dx, ddx):
        """A tangent vector and its derivatives (the second unused)."""
        return (x, dx[None])

    def scalar(self, w, dw, ddw, nb):
        """A scalar per time, shaped for points of `nb` batch axes."""
        nd = 1 + nb + self.pndim
        return column(w, nd), column(dw, nd)

    def exp(self, p, v):
        """``exp_p(v)``."""
        return _exp(self.J, p[0], p[1], v[0], v[1])

    def geo(self, a, b, t):
        """``exp_a(t log_a b)``, `t` a scalar jet."""
        v, dv = _log(self.J, a[0], a[1], b[0], b[1])
        arg = t[1] * v
        arg = arg[None] if dv is None else arg + t[0] * dv
        return _exp(self.J, a[0], a[1], t[0] * v, arg)

    def output(self, x):
        """The value and its velocity (per unit of the parameter)."""
        return x[0], x[1][0]


# ------------------------------------------------------------ derivatives
def _frozen(c, k, tau):
    """The blending weight that ``_eval`` holds outside the domain (0 before it,
    1 after it), NaN inside.  A difference stencil takes its centre's value, so
    that it never straddles the switch."""
    n = c.n_segments
    out = ((k == 0) & (tau < 0.0)) | ((k == n - 1) & (tau > 1.0))
    return np.where(out, np.where(tau > 1.0, 1.0, 0.0), np.nan)


def _difference_acceleration(curve, J, k, tau, frozen):
    """The covariant acceleration per unit of local time where there are no
    second-order jets (affine SPD): the central difference of exact velocities,
    made covariant (``J.acceleration``)."""
    d = ACCEL_STEP
    offs = np.array([0.0, -2.0, -1.0, 1.0, 2.0]) * d
    m = len(k)
    E = First(J)
    B, V = E.output(curve._jets(E, np.tile(k, 5), (tau[None, :] + offs[:, None]).ravel(),
                                np.tile(frozen, 5)))
    V = V.reshape((5, m) + V.shape[1:])
    a = (V[1] - 8.0 * V[2] + 8.0 * V[3] - V[4]) / (12.0 * d)
    return J.acceleration(B[:m], V[0], a)


def derivative(curve, k, tau, nu):
    """``d^nu B / ds^nu`` (nu = 1: velocity, 2: covariant acceleration) at
    segments `k`, local times `tau` by the chain rule through the segment formula
    (the curve class's ``_jets``), or ``None`` where there is no closed form (the
    caller falls back to finite differences)."""
    if nu not in (1, 2) or type(curve)._jets is None:
        return None
    J = curve._manifold.jacobi()
    if J is None:
        return None
    k = np.asarray(k)
    tau = np.asarray(tau, dtype=float)
    from .. import kernels

    out = kernels.curve_derivatives(curve, k, tau, nu)
    if out is not None:
        return out[nu]
    frozen = _frozen(curve, k, tau)
    E = First(J) if nu == 1 else jets2(J)
    if E is not None:
        out = E.output(curve._jets(E, k, tau, frozen))[nu]
    else:
        out = _difference_acceleration(curve, J, k, tau, frozen)
    return out / column(curve._h[k] ** nu, out.ndim)
