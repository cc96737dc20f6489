"""Fused per-time values and exact velocities of the curve families "blend",
"unrolled", "tangent" and "bl2" on S^2 and SO(3): the chain rule of
:mod:`manifit.methods._derivatives` on scalars, one loop over the times.

Both manifolds are carried on a unit sphere of R^4: S^2 with a zero fourth
coordinate, SO(3) as unit quaternions, where ``exp_p(omega) = p qexp(omega)``
is the sphere exponential at ``p`` of the tangent vector ``p (omega / 2, 0)``
and the SO(3) geodesic ``p (p^-1 q)^t`` is the great circle from ``p`` to the
nearer of ``+-q``.  A tangent (dual) number per intermediate point is pushed
through the closed-form differentials of the sphere's

* exponential ``exp_p(v) = cos|v| p + sinc|v| v`` (then normalised), with
  ``d sinc(n) = g(n) (v . dv)``, ``g(n) = (n cos n - sin n) / n^3`` (a series
  near 0), and
* logarithm ``log_p(q) = F P``, ``P = D - (p . D) p``, ``D = q - p``,
  ``F = theta / sin theta``, with
  ``dF = -g(theta) / sinc(theta)^2 * theta dtheta`` and ``theta dtheta`` from
  ``|q - p|`` and ``|q + p|`` (no cancellation on short segments).

The velocity leaves the kernel in ambient coordinates, divided by the knot
spacing: a 3-vector at B(s) for S^2, ``B(s) hat(omega)`` for SO(3) with the
body angular velocity ``omega = 2 vec(q^-1 dq)``.  The arrays are those of
:func:`manifit.kernels._curves.prepare` (S^2 / SO(3) scalar layout).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit, prange

from . import _geometry as g

__all__ = []

_OPT: dict[str, Any] = dict(cache=True, nogil=True, error_model="numpy")
BLEND, TANGENT, BL2 = 0, 1, 2


@njit(**_OPT)
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]


@njit(**_OPT)
def _comb(a, s, b, t):
    """``s a + t b`` of 4-tuples."""
    return (s * a[0] + t * b[0], s * a[1] + t * b[1], s * a[2] + t * b[2],
            s * a[3] + t * b[3])


@njit(**_OPT)
def _gfun(n, c, sn):
    """``(n cos n - sin n) / n^3`` from ``c = cos n``, ``sn = sin n``:
    ``d sinc(n) / dn = n g(n)``."""
    if n < 0.1:
        n2 = n * n
        return -1.0 / 3.0 + n2 * (1.0 / 30.0 + n2 * (-1.0 / 840.0 + n2 * (
            1.0 / 45360.0 - n2 / 3991680.0)))
    return (n * c - sn) / (n * n * n)


@njit(**_OPT)
def _exp_d(p, dp, v, dv):
    """``exp_p(v)`` (normalised) and its derivative for moving `p`, `v`."""
    n = math.sqrt(_dot(v, v))
    c = math.cos(n)
    sn = math.sin(n)
    s = 1.0 if n == 0.0 else sn / n
    vd = _dot(v, dv)
    x = _comb(p, c, v, s)
    dx = _comb(_comb(dp, c, p, -s * vd), 1.0, _comb(dv, s, v, _gfun(n, c, sn) * vd), 1.0)
    r = 1.0 / math.sqrt(_dot(x, x))
    x = _comb(x, r, x, 0.0)
    return x, _comb(dx, r, x, -r * _dot(x, dx))


@njit(**_OPT)
def _log_d(p, dp, q, dq):
    """``log_p(q)`` and its derivative for moving `p`, `q` (not antipodal)."""
    D = _comb(q, 1.0, p, -1.0)
    S = _comb(q, 1.0, p, 1.0)
    dD = _comb(dq, 1.0, dp, -1.0)
    dS = _comb(dq, 1.0, dp, 1.0)
    a = math.sqrt(_dot(D, D))
    b = math.sqrt(_dot(S, S))
    theta = 2.0 * math.atan2(a, b)
    ld = _dot(p, D)
    P = _comb(D, 1.0, p, -ld)
    dP = _comb(_comb(dD, 1.0, p, -(_dot(dp, D) + _dot(p, dD))), 1.0, dp, -ld)
    # F = theta / sin(theta) (= theta / |P| up to rounding, but not where the
    # rounding of p and q leaves D along p: |P| << theta ~ eps)
    sth = math.sin(theta)
    sc = 1.0 if theta == 0.0 else sth / theta
    F = 1.0 / sc
    # theta dtheta = (theta / a) (b a da - a^2 db) / 2 (theta / a -> 1 as a -> 0)
    tdt = 0.0
    if b > 0.0:
        tdt = 0.5 * (theta / a if a > 0.0 else 1.0) * (b * _dot(D, dD) - a * a * _dot(S, dS) / b)
    dF = -_gfun(theta, math.cos(theta), sth) / (sc * sc) * tdt
    return _comb(P, F, P, 0.0), _comb(P, dF, dP, F)


@njit(**_OPT)
def _vec(c, o, so3, half):
    """The tangent 3-vector at flat offset `o`, as a 4-tuple (S^2)."""
    return (half * c[o], half * c[o + 1], half * c[o + 2], 0.0)


@njit(**_OPT)
def _point(d, o, so3):
    if so3:
        return (d[o], d[o + 1], d[o + 2], d[o + 3])
    return (d[o], d[o + 1], d[o + 2], 0.0)


@njit(**_OPT)
def _at(p, x, so3):
    """The tangent vector at `p` of the body rotation vector ``2 x`` (SO(3):
    ``p (x, 0)``) or of the 3-vector `x` (S^2)."""
    if so3:
        return g.qmul(p[0], p[1], p[2], p[3], x[0], x[1], x[2], 0.0)
    return x


@njit(**_OPT)
def _end(d, po, c, o, st, nc, b0, b1, b2, b3, e0, e1, e2, e3, so3, half):
    """``exp_{d}(x(tau))`` and its derivative, x the Bezier polynomial of the
    `nc` (3 or 4) controls at `o` (stride `st`) with weights `b` and derivative
    weights `e`."""
    p = _point(d, po, so3)
    c0, c1, c2 = _vec(c, o, so3, half), _vec(c, o + st, so3, half), _vec(c, o + 2 * st, so3, half)
    x = _comb(_comb(c0, b0, c1, b1), 1.0, c2, b2)
    dx = _comb(_comb(c0, e0, c1, e1), 1.0, c2, e2)
    if nc == 4:
        c3 = _vec(c, o + 3 * st, so3, half)
        x = _comb(x, 1.0, c3, b3)
        dx = _comb(dx, 1.0, c3, e3)
    return _exp_d(p, (0.0, 0.0, 0.0, 0.0), _at(p, x, so3), _at(p, dx, so3))


@njit(**_OPT)
def velocity_rows(fam, so3, B, d, c1, c2, h, k, tau, frozen, vals, vel, i0, i1):
    """Values and velocities of the times ``i0 <= i < i1``.  `fam`: BLEND (left,
    right controls (n, 4, B, 3)), TANGENT (`d` the reference, `c1` the controls)
    or BL2 (xl, xr (n, 3, B, 3)); `frozen`: the weight held outside the domain
    (NaN: smoothstep); `vals`, `vel` flat (m, B, 3) or (m, B, 3, 3)."""
    P = 4 if so3 else 3
    Q = 9 if so3 else 3
    half = 0.5 if so3 else 1.0
    st = 3 * B
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        if fam == BL2:
            b0, b1, b2, b3 = s * s, 2.0 * s * t, t * t, 0.0
            e0, e1, e2, e3 = -2.0 * s, 2.0 * s - 2.0 * t, 2.0 * t, 0.0
            w = t * t * (3.0 - 2.0 * t)
            dw = 6.0 * t * s
        else:
            b0, b1, b2, b3 = s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t
            e0, e1 = -3.0 * s * s, 3.0 * s * s - 6.0 * s * t
            e2, e3 = 6.0 * s * t - 3.0 * t * t, 3.0 * t * t
            fz = frozen[i]
            if np.isnan(fz):
                w = t * t * (3.0 - 2.0 * t)
                dw = 6.0 * t * s
            else:
                w = fz
                dw = 0.0
        hk = h[kk]
        for j in range(B):
            if fam == TANGENT:
                q, dq = _end(d, j * P, c1, (4 * kk * B + j) * 3, st, 4, b0, b1, b2, b3,
                             e0, e1, e2, e3, so3, half)
            else:
                nc = 3 if fam == BL2 else 4
                o = (nc * kk * B + j) * 3
                L, dL = _end(d, (kk * B + j) * P, c1, o, st, nc, b0, b1, b2, b3,
                             e0, e1, e2, e3, so3, half)
                R, dR = _end(d, ((kk + 1) * B + j) * P, c2, o, st, nc, b0, b1, b2, b3,
                             e0, e1, e2, e3, so3, half)
                if so3 and _dot(L, R) < 0.0:
                    R = _comb(R, -1.0, R, 0.0)
                    dR = _comb(dR, -1.0, dR, 0.0)
                v, dv = _log_d(L, dL, R, dR)
                q, dq = _exp_d(L, dL, _comb(v, w, v, 0.0), _comb(v, dw, dv, w))
            oo = (i * B + j) * Q
            if so3:
                g.matrix_of_quat(q[0], q[1], q[2], q[3], vals, oo, 3)
                # omega = 2 vec(q^-1 dq), velocity B hat(omega) / h
                ox, oy, oz, _ = g.qmul(-q[0], -q[1], -q[2], q[3], dq[0], dq[1], dq[2], dq[3])
                ox, oy, oz = 2.0 * ox, 2.0 * oy, 2.0 * oz
                for r in range(3):
                    m0, m1, m2 = vals[oo + 3 * r], vals[oo + 3 * r + 1], vals[oo + 3 * r + 2]
                    vel[oo + 3 * r] = (m1 * oz - m2 * oy) / hk
                    vel[oo + 3 * r + 1] = (m2 * ox - m0 * oz) / hk
                    vel[oo + 3 * r + 2] = (m0 * oy - m1 * ox) / hk
            else:
                for c in range(3):
                    vals[oo + c] = q[c]
                    vel[oo + c] = dq[c] / hk


@njit(**_OPT)
def velocity_serial(fam, so3, a, h, k, tau, frozen, vals, vel, step):
    B, d, c1, c2 = a
    for b in range(-(-k.size // step)):
        velocity_rows(fam, so3, B, d, c1, c2, h, k, tau, frozen, vals, vel, b * step,
                      min(k.size, (b + 1) * step))


@njit(parallel=True, **_OPT)
def velocity_parallel(fam, so3, a, h, k, tau, frozen, vals, vel, step):
    B, d, c1, c2 = a
    for b in prange(-(-k.size // step)):
        velocity_rows(fam, so3, B, d, c1, c2, h, k, tau, frozen, vals, vel, b * step,
                      min(k.size, (b + 1) * step))
