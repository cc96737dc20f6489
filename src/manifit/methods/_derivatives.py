r"""Exact velocities of the fitted curves by the chain rule through the
differentials of ``exp`` and ``log`` (:mod:`._jacobi`).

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
tests/test_derivatives.py).  The covariant acceleration (``nu = 2``) is the
fourth-order central difference of these exact velocities, taken in ambient
coordinates with step ``2e-3`` of the segment and made covariant at ``B(s)``
(tangent projection for the embedded manifolds with the induced metric, the
Levi-Civita correction ``- V B^{-1} V`` for affine SPD): relative error about
``1e-11`` (truncation ``delta^4 / 30`` of the fifth derivative, rounding
``eps / delta``), against ``1e-8`` for the second difference of points.

Manifolds without closed-form differentials (:func:`._jacobi.jacobi` gives
``None``: products, Grassmann, user manifolds, wrappers such as
``CountingManifold``) keep the finite differences of
``ManifoldCurve._fd_derivative``.

On Sphere(2) and SO(3) the methods ``"blend"``, ``"unrolled"``, ``"tangent"``,
``"bl2"``, ``"bezier"``, ``"bezier-midpoint"`` and ``"bl1"`` run the same chain
rule in one compiled pass per time
(:func:`manifit.kernels.curve_velocity`, values and velocities together) when
the kernels are on; ``manifit.set_kernels(False)`` keeps this NumPy code.
"""

from __future__ import annotations

import numpy as np

from ._curve import _smoothstep
from ._jacobi import _SE3Jacobi, _SO3Jacobi, _SPDJacobi, jacobi

__all__ = ["derivative"]

#: Step of the central difference of exact velocities (nu = 2), in local time.
ACCEL_STEP = 2e-3


# ---------------------------------------------------------------- polynomials
def _bernstein(ctrl, k, weights):
    """``sum_j weights[j] * ctrl[k, j]`` for arrays of segment indices."""
    c = ctrl[k]                                          # (m, 4, ...)
    shp = (len(k),) + (1,) * (c.ndim - 2)
    return sum(wj.reshape(shp) * c[:, j] for j, wj in enumerate(weights))


def _cubic(ctrl, k, tau):
    """A cubic Bézier curve of tangent vectors and its tau-derivative."""
    s = 1.0 - tau
    val = _bernstein(ctrl, k, (s ** 3, 3 * s * s * tau, 3 * s * tau * tau, tau ** 3))
    der = _bernstein(ctrl, k, (-3 * s * s, 3 * s * s - 6 * s * tau, 6 * s * tau - 3 * tau * tau,
                               3 * tau * tau))
    return val, der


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


# ------------------------------------------------------------------ velocities
def _tangent_velocity(c, J, k, tau, frozen):
    x, dx = _cubic(c._ctrl, k, tau)
    return _exp(J, c._ref, None, x, dx[None])


def _blend_weight(c, k, tau, frozen):
    """The blending weight as ``_eval`` takes it, and its tau-derivative
    (`frozen`: the weight held outside the domain, NaN inside)."""
    held = ~np.isnan(frozen)
    w = np.where(held, frozen, _smoothstep(tau))
    dw = np.where(held, 0.0, 6.0 * tau * (1.0 - tau))
    return w, dw


def _blend_velocity(c, J, k, tau, frozen):
    xl, dxl = _cubic(c._left, k, tau)
    xr, dxr = _cubic(c._right, k, tau)
    L, dL = _exp(J, c._d[k], None, xl, dxl[None])
    R, dR = _exp(J, c._d[k + 1], None, xr, dxr[None])
    w, dw = _blend_weight(c, k, tau, frozen)
    return _geodesic(J, L, dL, R, dR, _col(w, L.ndim), _col(dw, L.ndim))


def _casteljau_velocity(c, J, k, tau, frozen):
    ndim = c._ctrl.ndim - 1
    t, one = _col(tau, ndim), np.ones((len(k),) + (1,) * (ndim - 1))
    x = [(c._ctrl[k, j], None) for j in range(4)]
    for level in range(3):
        x = [_geodesic(J, *x[j], *x[j + 1], t, one) for j in range(3 - level)]
    return x[0]


def _bezier_like_velocity(c, J, k, tau, frozen):
    ndim = c._d.ndim
    t, one = _col(tau, ndim), np.ones((len(k),) + (1,) * (ndim - 1))
    w, dw = _col(_smoothstep(tau), ndim), _col(6.0 * tau * (1.0 - tau), ndim)
    d0, d1 = c._d[k], c._d[k + 1]
    if c.method == "bl1":
        p0, bp, bm, p1 = c._p[k], c._bplus[k], c._bminus[k], c._p[k + 1]
        x0 = _exp(J, d0, None, p0 + t * (bp - p0), (bp - p0)[None])
        x1 = _geodesic(J, c._bplus_pt[k], None, c._bminus_pt[k], None, t, one)
        x2 = _exp(J, d1, None, bm + t * (p1 - bm), (p1 - bm)[None])
        y0 = _geodesic(J, *x0, *x1, w, dw)
        y1 = _geodesic(J, *x1, *x2, w, dw)
        return _geodesic(J, *y0, *y1, w, dw)
    s = 1.0 - t
    a0, a1, a2 = c._p[k], c._bplus[k], c._bminus_tr[k]
    b0, b1, b2 = c._bplus_tr[k], c._bminus[k], c._p[k + 1]
    xl = s * s * a0 + 2 * s * t * a1 + t * t * a2
    xr = s * s * b0 + 2 * s * t * b1 + t * t * b2
    dxl = 2 * s * (a1 - a0) + 2 * t * (a2 - a1)
    dxr = 2 * s * (b1 - b0) + 2 * t * (b2 - b1)
    L = _exp(J, d0, None, xl, dxl[None])
    R = _exp(J, d1, None, xr, dxr[None])
    return _geodesic(J, *L, *R, w, dw)


_VELOCITY = {"tangent": _tangent_velocity, "blend": _blend_velocity,
             "unrolled": _blend_velocity, "bezier": _casteljau_velocity,
             "bezier-midpoint": _casteljau_velocity, "bl1": _bezier_like_velocity,
             "bl2": _bezier_like_velocity}


# ------------------------------------------------------------ acceleration
def _skew(a):
    return 0.5 * (a - np.swapaxes(a, -1, -2))


def _covariant(J, p, v, a):
    """Covariant derivative at `p` of a velocity field with value `v` whose
    ambient derivative is `a` (all without direction axis)."""
    if isinstance(J, _SO3Jacobi):
        return p @ _skew(np.swapaxes(p, -1, -2) @ a)
    if isinstance(J, _SE3Jacobi):
        r = p[..., :3, :3]
        out = np.zeros_like(a)
        out[..., :3, :3] = r @ _skew(np.swapaxes(r, -1, -2) @ a[..., :3, :3])
        out[..., :3, 3] = a[..., :3, 3]
        return out
    if isinstance(J, _SPDJacobi):
        return J.covariant(p, v, v, a)
    return J._project(p, a)            # Sphere, Quaternions, Hyperbolic


def _frozen(c, k, tau):
    """The blending weight that ``_eval`` holds outside the domain (0 before it,
    1 after it), NaN inside.  A difference stencil takes its centre's value, so
    that it never straddles the switch."""
    n = c.n_segments
    out = ((k == 0) & (tau < 0.0)) | ((k == n - 1) & (tau > 1.0))
    return np.where(out, _smoothstep(np.clip(tau, 0.0, 1.0)), np.nan)


def _velocities(curve, J, vel, k, tau, frozen):
    """Values and velocities per unit of local time (no direction axis)."""
    B, dB = vel(curve, J, k, tau, frozen)
    return B, dB[0]


def derivative(curve, k, tau, nu):
    """``d^nu B / ds^nu`` (nu = 1: velocity, 2: covariant acceleration) at
    segments `k`, local times `tau` from the exact velocity, or ``None`` where
    there is no closed form (the caller falls back to finite differences)."""
    if nu not in (1, 2):
        return None
    J = jacobi(curve._manifold)
    vel = _VELOCITY.get(curve.method)
    if J is None or vel is None:
        return None
    k = np.asarray(k)
    tau = np.asarray(tau, dtype=float)
    frozen = _frozen(curve, k, tau)
    h = curve._h[k]
    if nu == 1:
        from .. import kernels

        out = kernels.curve_velocity(curve, k, tau)
        if out is not None:
            return out[1]
        _, dB = vel(curve, J, k, tau, frozen)
        return dB[0] / _col(h, dB.ndim - 1)
    d = ACCEL_STEP
    offs = np.array([0.0, -2.0, -1.0, 1.0, 2.0]) * d
    m = len(k)
    kk = np.tile(k, 5)
    tt = (tau[None, :] + offs[:, None]).ravel()
    B, V = _velocities(curve, J, vel, kk, tt, np.tile(frozen, 5))
    V = V.reshape((5, m) + V.shape[1:])
    a = (V[1] - 8.0 * V[2] + 8.0 * V[3] - V[4]) / (12.0 * d)
    acc = _covariant(J, B[:m], V[0], a)
    return acc / _col(h * h, acc.ndim)

