"""The generic rows of the fused curve evaluation (any sphere S^n and the unit
quaternions through an integer `kind`): one loop over the evaluation times
``i0 <= i < i1``, no intermediate arrays.  See :mod:`manifit.kernels._curves`
for the layout (S^2 and SO(3) have their own loops on scalars,
:mod:`manifit.kernels._curves_scalar`).

`kind`: 0 the sphere S^n, 1 the unit quaternions (the sphere log after the
nearest-representative flip).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit, prange

from . import _geometry as g
from ._kinds import KIND_CODES
from ._curves_drive import _check, _locate

__all__ = []

_OPT: dict[str, Any] = dict(cache=True, nogil=True, error_model="numpy")
SPHERE, QUAT = KIND_CODES["sphere"], KIND_CODES["quat"]
_INL: dict[str, Any] = dict(_OPT, inline="always")

# ------------------------------------------------------------ generic maps
# Every array is flat; a point or a vector is addressed by its offset (views per
# point would cost a reference count each).  P: entries of a point and of a
# tangent vector.  The exponential and the geodesic are compiled once (not
# inlined at every call site): a real call per point, a fraction of the map's
# own time, for a fraction of the compile time.
@njit(**_OPT)
def _exp(P, p, po, v, vo, out, oo):
    """out = exp_p(v)."""
    g.sphere_exp1(p, po, v, vo, out, oo, P)


@njit(**_OPT)
def _geodesic(flip, P, p, po, q, qo, t, tmp, out, oo):
    """out = exp_p(t log_p(q)) (`tmp` a tangent buffer; `flip`: the quaternions'
    nearest representative of q)."""
    g.sphere_log1(p, po, q, qo, tmp, 0, P, flip)
    for c in range(P):
        tmp[c] *= t
    g.sphere_exp1(p, po, tmp, 0, out, oo, P)


@njit(**_INL)
def _bez4(ctrl, o, step, T, b0, b1, b2, b3, a):
    """a = sum_r b_r ctrl[o + r step + c]: a cubic Bezier of 4 tangent vectors."""
    for c in range(T):
        a[c] = (ctrl[o + c] * b0 + ctrl[o + step + c] * b1
                + ctrl[o + 2 * step + c] * b2 + ctrl[o + 3 * step + c] * b3)


# ----------------------------------------------------------------- families
@njit(**_OPT)
def blend_rows(kind, B, P, T, d, left, right, k, tau, out, i0, i1):
    """Blended spline (and unrolled): L = exp_{d_k}(Bezier(left)), R =
    exp_{d_{k+1}}(Bezier(right)), B = exp_L(w log_L R), w = smoothstep(tau) with tau
    clipped to [0, 1] outside the domain (first segment before, last after).
    d (n+1, B, P), left and right (n, 4, B, T), out (m, B, P), all flat."""
    flip = kind == QUAT
    z = i0 - i0            # a run-time 0: a literal would compile the helpers again
    n = left.size // (4 * B * T)
    a = np.empty(T)
    L = np.empty(P)
    R = np.empty(P)
    X = np.empty(P)
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        b0, b1, b2, b3 = s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t
        tc = t
        if kk == 0 and t < 0.0:
            tc = 0.0
        elif kk == n - 1 and t > 1.0:
            tc = 1.0
        w = tc * tc * (3.0 - 2.0 * tc)
        for j in range(B):
            _bez4(left, (4 * kk * B + j) * T, B * T, T, b0, b1, b2, b3, a)
            _exp(P, d, (kk * B + j) * P, a, z, L, z)
            _bez4(right, (4 * kk * B + j) * T, B * T, T, b0, b1, b2, b3, a)
            _exp(P, d, ((kk + 1) * B + j) * P, a, z, R, z)
            _geodesic(flip, P, L, z, R, z, w, a, X, z)
            for c in range(P):
                out[(i * B + j) * P + c] = X[c]


@njit(**_OPT)
def tangent_rows(kind, B, P, T, ref, ctrl, k, tau, out, i0, i1):
    """Single tangent space: exp_ref(Bezier(ctrl)); ref (B, P), ctrl (n, 4, B, T)."""
    z = i0 - i0            # a run-time 0: a literal would compile the helpers again
    a = np.empty(T)
    X = np.empty(P)
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        b0, b1, b2, b3 = s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t
        for j in range(B):
            _bez4(ctrl, (4 * kk * B + j) * T, B * T, T, b0, b1, b2, b3, a)
            _exp(P, ref, j * P, a, z, X, z)
            for c in range(P):
                out[(i * B + j) * P + c] = X[c]


@njit(**_OPT)
def bezier_rows(kind, B, P, T, ctrl, k, tau, out, i0, i1):
    """Composite Bezier: De Casteljau by geodesics; ctrl (n, 4, B, P) points."""
    flip = kind == QUAT
    z = i0 - i0            # a run-time 0: a literal would compile the helpers again
    a = np.empty(T)
    x = np.empty(4 * P)
    y = np.empty(P)
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        for j in range(B):
            for r in range(4):
                o = ((4 * kk + r) * B + j) * P
                for c in range(P):
                    x[r * P + c] = ctrl[o + c]
            for level in range(3):
                for r in range(3 - level):
                    _geodesic(flip, P, x, r * P, x, (r + 1) * P, t, a, y, z)
                    for c in range(P):
                        x[r * P + c] = y[c]
            for c in range(P):
                out[(i * B + j) * P + c] = x[c]


@njit(**_OPT)
def bl2_rows(kind, B, P, T, d, xl, xr, k, tau, out, i0, i1):
    """Bezier-like bl2: quadratic Bezier curves in T_{d_k} and T_{d_{k+1}} (xl, xr
    of shape (n, 3, B, T)), mapped by exp, joined by the geodesic at smoothstep(tau)."""
    flip = kind == QUAT
    z = i0 - i0            # a run-time 0: a literal would compile the helpers again
    a = np.empty(T)
    L = np.empty(P)
    R = np.empty(P)
    X = np.empty(P)
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        c0, c1, c2 = s * s, 2.0 * s * t, t * t
        w = t * t * (3.0 - 2.0 * t)
        for j in range(B):
            o = (3 * kk * B + j) * T
            for c in range(T):
                a[c] = xl[o + c] * c0 + xl[o + B * T + c] * c1 + xl[o + 2 * B * T + c] * c2
            _exp(P, d, (kk * B + j) * P, a, z, L, z)
            for c in range(T):
                a[c] = xr[o + c] * c0 + xr[o + B * T + c] * c1 + xr[o + 2 * B * T + c] * c2
            _exp(P, d, ((kk + 1) * B + j) * P, a, z, R, z)
            _geodesic(flip, P, L, z, R, z, w, a, X, z)
            for c in range(P):
                out[(i * B + j) * P + c] = X[c]


@njit(**_OPT)
def bl1_rows(kind, B, P, T, d, p, bp, bm, bpp, bmp, k, tau, out, i0, i1):
    """Bezier-like bl1: tangent lines at d_k and d_{k+1} around the geodesic
    b_k^+ -> b_{k+1}^-, then two levels of geodesic averages at smoothstep(tau).
    d (n+1, B, P), p (n+1, B, T), bp, bm (n, B, T), bpp, bmp (n, B, P)."""
    flip = kind == QUAT
    z = i0 - i0            # a run-time 0: a literal would compile the helpers again
    a = np.empty(T)
    x = np.empty(3 * P)
    y = np.empty(2 * P)
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        w = t * t * (3.0 - 2.0 * t)
        for j in range(B):
            o, o1 = (kk * B + j) * T, ((kk + 1) * B + j) * T
            for c in range(T):
                a[c] = p[o + c] + t * (bp[o + c] - p[o + c])
            _exp(P, d, (kk * B + j) * P, a, z, x, z)
            _geodesic(flip, P, bpp, (kk * B + j) * P, bmp, (kk * B + j) * P, t, a, x, P)
            for c in range(T):
                a[c] = bm[o + c] + t * (p[o1 + c] - bm[o + c])
            _exp(P, d, ((kk + 1) * B + j) * P, a, z, x, 2 * P)
            _geodesic(flip, P, x, z, x, P, w, a, y, z)
            _geodesic(flip, P, x, P, x, 2 * P, w, a, y, P)
            _geodesic(flip, P, y, z, y, P, w, a, x, z)
            for c in range(P):
                out[(i * B + j) * P + c] = x[c]


# Parallel drivers (see :mod:`manifit.kernels._curves_drive`); the serial
# evaluation calls the rows functions directly.

@njit(parallel=True, **_OPT)
def blend_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        blend_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def tangent_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        tangent_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bezier_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bezier_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bl2_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bl1_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl1_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)
