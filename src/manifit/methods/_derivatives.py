r"""Exact velocities of the fitted curves by the chain rule through the
differentials of ``exp`` and ``log`` (``M.jacobi()``, :mod:`manifit.manifolds._jacobi`).

Every segment formula of the curve families is a composition of cubic (or
linear, quadratic) polynomials in tangent spaces, exponentials, logarithms and
geodesics.  Given the closed-form differentials of ``exp_p(v)`` and
``log_p(q)`` (Sphere(n), Quaternions, SO(3), SE(3), Hyperbolic(n),
affine-invariant SPD(n)), the velocity ``dB/dtau`` of a segment is propagated
forward along the evaluation, one tangent (dual) number per intermediate point
(each family writes its segment formula so, as its curve class's ``_velocity``,
with the dual operations of this module):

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

Manifolds without closed-form differentials (``M.jacobi()`` gives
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

__all__ = ["derivative", "bezier_dual", "exp_dual", "log_dual", "geodesic_dual", "column"]

#: Step of the central difference of exact velocities (nu = 2), in local time.
ACCEL_STEP = 2e-3


# ---------------------------------------------------------------- polynomials
def _bernstein(ctrl, k, weights):
    """``sum_j weights[j] * ctrl[k, j]`` for arrays of segment indices."""
    c = ctrl[k]                                          # (m, 4, ...)
    shp = (len(k),) + (1,) * (c.ndim - 2)
    return sum(wj.reshape(shp) * c[:, j] for j, wj in enumerate(weights))


def bezier_dual(ctrl, k, tau):
    """A cubic Bézier curve of tangent vectors (controls ``ctrl[k]``) and its
    tau-derivative."""
    s = 1.0 - tau
    val = _bernstein(ctrl, k, (s ** 3, 3 * s * s * tau, 3 * s * tau * tau, tau ** 3))
    der = _bernstein(ctrl, k, (-3 * s * s, 3 * s * s - 6 * s * tau, 6 * s * tau - 3 * tau * tau,
                               3 * tau * tau))
    return val, der


def column(a, ndim):
    """Per-time scalars shaped to broadcast against (m, ...) arrays of `ndim` axes."""
    return np.asarray(a, dtype=float).reshape((len(a),) + (1,) * (ndim - 1))


# ------------------------------------------------------------ dual operations
# A "dual" is (value, derivative) with the derivative carrying one leading
# direction axis of length 1 (the convention of manifolds._jacobi), or None when zero.
def exp_dual(J, p, dp, v, dv):
    """``exp_p(v)`` and its derivative."""
    if dp is None and dv is None:
        return J.M.exp(p, v), None
    return J.exp_jvp(p, v, dp, dv)


def log_dual(J, p, dp, q, dq):
    """``log_p(q)`` and its derivative."""
    if dp is None and dq is None:
        return J.M.log(p, q), None
    return J.log_jvp(p, q, dp, dq)


def geodesic_dual(J, a, da, b, db, t, dt):
    """``exp_a(t log_a b)`` and its derivative; `t`, `dt` per time, shaped (m, 1, ...)."""
    v, dv = log_dual(J, a, da, b, db)
    arg = dt * v
    if dv is not None:
        arg = arg + t * dv
    else:
        arg = arg[None]
    return exp_dual(J, a, da, t * v, arg)


# ------------------------------------------------------------ acceleration
def _frozen(c, k, tau):
    """The blending weight that ``_eval`` holds outside the domain (0 before it,
    1 after it), NaN inside.  A difference stencil takes its centre's value, so
    that it never straddles the switch."""
    n = c.n_segments
    out = ((k == 0) & (tau < 0.0)) | ((k == n - 1) & (tau > 1.0))
    return np.where(out, np.where(tau > 1.0, 1.0, 0.0), np.nan)


def _velocities(curve, J, k, tau, frozen):
    """Values and velocities per unit of local time (no direction axis): the
    compiled kernel where there is one, else the curve's ``_velocity``."""
    from .. import kernels

    out = kernels.curve_velocity(curve, k, tau, frozen)
    if out is not None:
        B, V = out
        return B, V * column(curve._h[k], V.ndim)
    B, dB = curve._velocity(J, k, tau, frozen)
    return B, dB[0]


def derivative(curve, k, tau, nu):
    """``d^nu B / ds^nu`` (nu = 1: velocity, 2: covariant acceleration) at
    segments `k`, local times `tau` from the exact velocity (the curve class's
    ``_velocity``), or ``None`` where there is no closed form (the caller falls
    back to finite differences)."""
    if nu not in (1, 2) or type(curve)._velocity is None:
        return None
    J = curve._manifold.jacobi()
    if J is None:
        return None
    k = np.asarray(k)
    tau = np.asarray(tau, dtype=float)
    frozen = _frozen(curve, k, tau)
    h = curve._h[k]
    if nu == 1:
        from .. import kernels

        out = kernels.curve_velocity(curve, k, tau, frozen)
        if out is not None:
            return out[1]
        _, dB = curve._velocity(J, k, tau, frozen)
        return dB[0] / column(h, dB.ndim - 1)
    d = ACCEL_STEP
    offs = np.array([0.0, -2.0, -1.0, 1.0, 2.0]) * d
    m = len(k)
    kk = np.tile(k, 5)
    tt = (tau[None, :] + offs[:, None]).ravel()
    B, V = _velocities(curve, J, kk, tt, np.tile(frozen, 5))
    V = V.reshape((5, m) + V.shape[1:])
    a = (V[1] - 8.0 * V[2] + 8.0 * V[3] - V[4]) / (12.0 * d)
    acc = J.acceleration(B[:m], V[0], a)
    return acc / column(h * h, acc.ndim)
