r"""Exact velocities and accelerations of the fitted curves by the chain rule
through the differentials of ``exp`` and ``log`` (:mod:`._jacobi`, and
:mod:`._jets` to second order).

Every segment formula of the curve families is a composition of cubic (or
linear, quadratic) polynomials in tangent spaces, exponentials, logarithms and
geodesics.  Given the closed-form differentials of ``exp_p(v)`` and
``log_p(q)`` (Sphere(n), Quaternions, SO(3), SE(3), Hyperbolic(n),
affine-invariant SPD(n)), the velocity ``dB/dtau`` of a segment is propagated
forward along the evaluation, one tangent (dual) number per intermediate point:

* ``"tangent"``: ``B = exp_ref(x(tau))``, ``B' = d exp_ref(x)[x']``;
* ``"blend"``, ``"unrolled"``, ``"bl2"``: ``B = exp_L(w log_L R)`` with
  ``L = exp_{d_k}(x(tau))`` and ``R = exp_{d_{k+1}}(y(tau))``;
  ``v' = d log(L, R)[L', R']`` and ``B' = d exp(L, w v)[L', w' v + w v']``
  (the weight ``w`` is held at 0 or 1 outside the domain, where ``_eval``
  clamps it, so ``w' = 0`` there);
* ``"bezier"``, ``"bezier-midpoint"``, ``"bl1"``: the De Casteljau levels, each a
  geodesic ``exp_a(t log_a b)`` whose end points and parameter all move.

The velocity is exact up to rounding (about ``1e-15`` relative to the speed; on
segments of geodesic length ``1e-6`` as on segments longer than 2 radians, see
tests/test_derivatives.py).  Each family's formula is written once, over jets:
``(x, x')`` with the direction axis of :mod:`._jacobi` (order 1) or
``(x, x', x'')`` (order 2, :mod:`._jets`), so that the covariant acceleration
(``nu = 2``) is exact as well on the spheres, the quaternions, the hyperboloid,
SO(3) and SE(3).  On affine SPD it is the fourth-order central difference of
exact velocities, taken in ambient coordinates with step ``2e-3`` of the
segment and made covariant at ``B(s)`` (the Levi-Civita correction
``- V B^{-1} V``): relative error about ``1e-11``.

Manifolds without closed-form differentials (:func:`._jacobi.jacobi` gives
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

from ._curve import _smoothstep
from ._jacobi import _SPDJacobi, jacobi
from ._jets import jets2

__all__ = ["derivative"]

#: Step of the central difference of exact velocities (nu = 2, affine SPD), in local time.
ACCEL_STEP = 2e-3


# ---------------------------------------------------------------- polynomials
def _bernstein(ctrl, k, weights):
    """``sum_j weights[j] * ctrl[k, j]`` for arrays of segment indices."""
    c = ctrl[k]                                          # (m, 4, ...)
    shp = (len(k),) + (1,) * (c.ndim - 2)
    return sum(wj.reshape(shp) * c[:, j] for j, wj in enumerate(weights))


def _cubic(ctrl, k, tau):
    """A cubic Bézier curve of tangent vectors and its first two tau-derivatives."""
    s = 1.0 - tau
    val = _bernstein(ctrl, k, (s ** 3, 3 * s * s * tau, 3 * s * tau * tau, tau ** 3))
    der = _bernstein(ctrl, k, (-3 * s * s, 3 * s * s - 6 * s * tau, 6 * s * tau - 3 * tau * tau,
                               3 * tau * tau))
    der2 = _bernstein(ctrl, k, (6 * s, 6 * tau - 12 * s, 6 * s - 12 * tau, 6 * tau))
    return val, der, der2


def _col(a, ndim):
    """Per-time scalars shaped to broadcast against (m, ...) arrays of `ndim` axes."""
    return np.asarray(a, dtype=float).reshape((len(a),) + (1,) * (ndim - 1))


# ------------------------------------------------------------ dual operations
# A "dual" is (value, derivative) with the derivative carrying one leading
# direction axis of length 1 (the convention of ._jacobi), or None when zero.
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


def _geodesic(J, a, da, b, db, t, dt):
    """``exp_a(t log_a b)`` and its derivative; `t`, `dt` per time, shaped (m, 1, ...)."""
    v, dv = _log(J, a, da, b, db)
    arg = dt * v
    if dv is not None:
        arg = arg + t * dv
    else:
        arg = arg[None]
    return _exp(J, a, da, t * v, arg)


class _First:
    """Jets of order 1, ``(x, x')``, by the closed-form differentials of :mod:`._jacobi`."""

    order = 1

    def __init__(self, J):
        self.J = J
        self.pndim = len(J.M.point_shape)

    def point(self, p):
        return (p, None)

    def tangent(self, x, dx, ddx):
        return (x, dx[None])

    def scalar(self, w, dw, ddw, nb):
        nd = 1 + nb + self.pndim
        return _col(w, nd), _col(dw, nd)

    def exp(self, p, v):
        return _exp(self.J, p[0], p[1], v[0], v[1])

    def geo(self, a, b, t):
        return _geodesic(self.J, a[0], a[1], b[0], b[1], t[0], t[1])

    def output(self, x):
        return x[0], x[1][0]


# ------------------------------------------------------------ the families
def _tangent_jets(c, E, k, tau, frozen):
    return E.exp(E.point(c._ref), E.tangent(*_cubic(c._ctrl, k, tau)))


def _blend_weight(c, k, tau, frozen):
    """The blending weight as ``_eval`` takes it and its first two tau-derivatives
    (`frozen`: the weight held outside the domain, NaN inside)."""
    held = ~np.isnan(frozen)
    w = np.where(held, frozen, _smoothstep(tau))
    dw = np.where(held, 0.0, 6.0 * tau * (1.0 - tau))
    ddw = np.where(held, 0.0, 6.0 - 12.0 * tau)
    return w, dw, ddw


def _blend_jets(c, E, k, tau, frozen):
    L = E.exp(E.point(c._d[k]), E.tangent(*_cubic(c._left, k, tau)))
    R = E.exp(E.point(c._d[k + 1]), E.tangent(*_cubic(c._right, k, tau)))
    return E.geo(L, R, E.scalar(*_blend_weight(c, k, tau, frozen), len(c._batch_shape)))


def _casteljau_jets(c, E, k, tau, frozen):
    t = E.scalar(tau, np.ones_like(tau), np.zeros_like(tau), len(c._batch_shape))
    x = [E.point(c._ctrl[k, j]) for j in range(4)]
    for level in range(3):
        x = [E.geo(x[j], x[j + 1], t) for j in range(3 - level)]
    return x[0]


def _bezier_like_jets(c, E, k, tau, frozen):
    nb = len(c._batch_shape)
    tt = _col(tau, c._d.ndim)                                 # for tangent vectors
    w = E.scalar(_smoothstep(tau), 6.0 * tau * (1.0 - tau), 6.0 - 12.0 * tau, nb)
    d0, d1 = E.point(c._d[k]), E.point(c._d[k + 1])
    if c.method == "bl1":
        t = E.scalar(tau, np.ones_like(tau), np.zeros_like(tau), nb)
        p0, bp, bm, p1 = c._p[k], c._bplus[k], c._bminus[k], c._p[k + 1]
        x0 = E.exp(d0, E.tangent(p0 + tt * (bp - p0), bp - p0, 0.0 * bp))
        x1 = E.geo(E.point(c._bplus_pt[k]), E.point(c._bminus_pt[k]), t)
        x2 = E.exp(d1, E.tangent(bm + tt * (p1 - bm), p1 - bm, 0.0 * bm))
        return E.geo(E.geo(x0, x1, w), E.geo(x1, x2, w), w)
    s = 1.0 - tt
    a0, a1, a2 = c._p[k], c._bplus[k], c._bminus_tr[k]
    b0, b1, b2 = c._bplus_tr[k], c._bminus[k], c._p[k + 1]
    xl = s * s * a0 + 2 * s * tt * a1 + tt * tt * a2
    xr = s * s * b0 + 2 * s * tt * b1 + tt * tt * b2
    dxl = 2 * s * (a1 - a0) + 2 * tt * (a2 - a1)
    dxr = 2 * s * (b1 - b0) + 2 * tt * (b2 - b1)
    L = E.exp(d0, E.tangent(xl, dxl, 2.0 * ((a2 - a1) - (a1 - a0))))
    R = E.exp(d1, E.tangent(xr, dxr, 2.0 * ((b2 - b1) - (b1 - b0))))
    return E.geo(L, R, w)


_FAMILY = {"tangent": _tangent_jets, "blend": _blend_jets, "unrolled": _blend_jets,
           "bezier": _casteljau_jets, "bezier-midpoint": _casteljau_jets,
           "bl1": _bezier_like_jets, "bl2": _bezier_like_jets}


# ------------------------------------------------------------ acceleration
def _frozen(c, k, tau):
    """The blending weight that ``_eval`` holds outside the domain (0 before it,
    1 after it), NaN inside.  A difference stencil takes its centre's value, so
    that it never straddles the switch."""
    n = c.n_segments
    out = ((k == 0) & (tau < 0.0)) | ((k == n - 1) & (tau > 1.0))
    return np.where(out, _smoothstep(np.clip(tau, 0.0, 1.0)), np.nan)


def _spd_acceleration(curve, J, fam, k, tau, frozen):
    """The covariant acceleration per unit of local time on affine SPD: the
    central difference of exact velocities, made covariant."""
    d = ACCEL_STEP
    offs = np.array([0.0, -2.0, -1.0, 1.0, 2.0]) * d
    m = len(k)
    B, V = _First(J).output(fam(curve, _First(J), np.tile(k, 5),
                                (tau[None, :] + offs[:, None]).ravel(), np.tile(frozen, 5)))
    V = V.reshape((5, m) + V.shape[1:])
    a = (V[1] - 8.0 * V[2] + 8.0 * V[3] - V[4]) / (12.0 * d)
    return J.covariant(B[:m], V[0], V[0], a)


def derivative(curve, k, tau, nu):
    """``d^nu B / ds^nu`` (nu = 1: velocity, 2: covariant acceleration) at
    segments `k`, local times `tau` from the exact velocity, or ``None`` where
    there is no closed form (the caller falls back to finite differences)."""
    if nu not in (1, 2):
        return None
    J = jacobi(curve._manifold)
    fam = _FAMILY.get(curve.method)
    if J is None or fam is None:
        return None
    k = np.asarray(k)
    tau = np.asarray(tau, dtype=float)
    from .. import kernels

    out = kernels.curve_derivatives(curve, k, tau, nu)
    if out is not None:
        return out[nu]
    frozen = _frozen(curve, k, tau)
    h = curve._h[k]
    E = _First(J) if nu == 1 else jets2(curve._manifold)
    if E is not None:
        out = E.output(fam(curve, E, k, tau, frozen))[nu]
    elif isinstance(J, _SPDJacobi):
        out = _spd_acceleration(curve, J, fam, k, tau, frozen)
    else:  # pragma: no cover - every manifold with first-order jets has one of the two
        return None
    return out / _col(h ** nu, out.ndim)
