"""Fused per-time values and exact velocities of the curve families "blend",
"unrolled", "tangent" and "bl2" on S^2 and SO(3): the chain rule of
:mod:`manifit.methods._derivatives` on scalars, one loop over the times.

Both manifolds are carried on a unit sphere of R^4: S^2 with a zero fourth
coordinate, SO(3) as unit quaternions, where ``exp_p(omega) = p qexp(omega)``
is the sphere exponential at ``p`` of the tangent vector ``p (omega / 2, 0)``
and the SO(3) geodesic ``p (p^-1 q)^t`` is the great circle from ``p`` to the
nearer of ``+-q``.  A tangent (dual) number per intermediate point is pushed
through the closed-form differentials of the sphere's

* exponential ``exp_p(v) = cos|v| p + sinc|v| v`` (then normalised; the
  derivative is that of the unnormalised point, tangent up to rounding), with
  ``d sinc(n) = g(n) (v . dv)``, ``g(n) = (n cos n - sin n) / n^3`` (a series
  near 0), and
* logarithm ``log_p(q) = F P``, ``P = D - (p . D) p``, ``D = q - p``,
  ``F = theta / sin theta``, with ``d log = F (dq - dc p - c dp) - dc G P``,
  ``c = p . q``, ``G = -g(theta) F^3`` (see :func:`_geo_d`).

The velocity leaves the kernel in ambient coordinates, divided by the knot
spacing: a 3-vector at B(s) for S^2, ``B(s) hat(omega)`` for SO(3) with the
body angular velocity ``omega = 2 vec(q^-1 dq)``.  The arrays are those of
:func:`manifit.kernels._curves.prepare` (S^2 / SO(3) scalar layout), the
controls rearranged once per curve by :func:`velocity_args`.

Compile time: one rows kernel per manifold (the other manifold's code pruned,
not compiled), the serial path a single call of it; the per-point maps are
helpers on floats and 4-tuples, compiled once and inlined by LLVM, without a
Python entry point; no constant integer arguments (each value would compile
another specialisation).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit, prange

from . import _geometry as g

__all__ = []

_OPT: dict[str, Any] = dict(cache=True, nogil=True, error_model="numpy")
# The helpers take and return floats and 4-tuples only (no arrays, no integer or
# bool constants, each of which would compile another specialisation): numba
# compiles each once and LLVM inlines it into the rows.  They are called from
# compiled code only: no Python (or C) entry point to generate and cache.
_HELPER: dict[str, Any] = dict(_OPT, no_cpython_wrapper=True, no_cfunc_wrapper=True)


def velocity_args(prep, method, so3):
    """``(ends, cubic, B, d, c)`` of the rows for a curve of `method` whose
    :class:`~manifit.kernels._curves.Prepared` is `prep` (kept on it): `ends`
    1 ("tangent") or 2; `cubic` 1, or 0 for bl2's quadratic polynomials; `d`
    the reference points; `c` the Bezier controls of the ends, four per
    segment (bl2's three and a zero), the left ends' then the right ends'
    (n, 4, B, 3) each, SO(3)'s body rotation vectors halved."""
    cached = getattr(prep, "_velocity_args", None)
    if cached is not None:
        return cached
    B, d = prep.args[0], prep.args[1]
    ctrl = [np.asarray(a).reshape(-1, 3 if method == "bl2" else 4, B * 3)
            for a in prep.args[2:]]
    if method == "bl2":
        ctrl = [np.concatenate([a, np.zeros_like(a[:, :1])], axis=1) for a in ctrl]
    c = np.concatenate([a.ravel() for a in ctrl]) * (0.5 if so3 else 1.0)
    prep._velocity_args = out = (len(ctrl), int(method != "bl2"), B, d, c)
    return out


@njit(**_HELPER)
def _gfun(n, c, sn):
    """``(n cos n - sin n) / n^3`` from ``c = cos n``, ``sn = sin n``:
    ``d sinc(n) / dn = n g(n)``."""
    if n < 0.1:
        n2 = n * n
        return -1.0 / 3.0 + n2 * (1.0 / 30.0 + n2 * (-1.0 / 840.0 + n2 * (
            1.0 / 45360.0 - n2 / 3991680.0)))
    return (n * c - sn) / (n * n * n)


@njit(**_HELPER)
def _exp_d(p, dp, v, dv):
    """``exp_p(v)`` and its derivative for moving `p`, `v`, both divided by
    ``|exp_p(v)|`` (= 1 up to rounding)."""
    p0, p1, p2, p3 = p
    q0, q1, q2, q3 = dp
    v0, v1, v2, v3 = v
    w0, w1, w2, w3 = dv
    n = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2 + v3 * v3)
    c = math.cos(n)
    sn = math.sin(n)
    s = 1.0
    if n != 0.0:
        s = sn / n
    vd = v0 * w0 + v1 * w1 + v2 * w2 + v3 * w3
    a = -s * vd
    b = _gfun(n, c, sn) * vd
    x0 = c * p0 + s * v0
    x1 = c * p1 + s * v1
    x2 = c * p2 + s * v2
    x3 = c * p3 + s * v3
    y0 = (c * q0 + a * p0) + (s * w0 + b * v0)
    y1 = (c * q1 + a * p1) + (s * w1 + b * v1)
    y2 = (c * q2 + a * p2) + (s * w2 + b * v2)
    y3 = (c * q3 + a * p3) + (s * w3 + b * v3)
    r = 1.0 / math.sqrt(x0 * x0 + x1 * x1 + x2 * x2 + x3 * x3)
    return (r * x0, r * x1, r * x2, r * x3), (r * y0, r * y1, r * y2, r * y3)


@njit(**_HELPER)
def _geo_d(p, dp, q, dq, t, dt, flip):
    """``exp_p(t log_p q')`` and its derivative for moving `p`, `q` and `t`
    (derivative `dt`); ``q' = -q`` where ``flip p . q < 0`` (`flip` 1: the
    nearer of ``+-q``, SO(3)), else `q` (not antipodal to `p`).

    ``log_p(q) = F P``, ``P = D - (p . D) p``, ``D = q - p``,
    ``F = theta / sin(theta)``, ``theta = 2 atan2(|D|, |q + p|)``; with
    ``c = p . q`` and ``u = q - c p`` (= P):
    ``d log = F (dq - dc p - c dp) - dc G P``,
    ``G = (sin theta - theta cos theta) / sin^3 theta = -g(theta) F^3``."""
    p0, p1, p2, p3 = p
    u0, u1, u2, u3 = dp
    q0, q1, q2, q3 = q
    e0, e1, e2, e3 = dq
    if flip * (p0 * q0 + p1 * q1 + p2 * q2 + p3 * q3) < 0.0:
        q0, q1, q2, q3 = -q0, -q1, -q2, -q3
        e0, e1, e2, e3 = -e0, -e1, -e2, -e3
    D0 = q0 - p0
    D1 = q1 - p1
    D2 = q2 - p2
    D3 = q3 - p3
    S0 = q0 + p0
    S1 = q1 + p1
    S2 = q2 + p2
    S3 = q3 + p3
    theta = 2.0 * math.atan2(math.sqrt(D0 * D0 + D1 * D1 + D2 * D2 + D3 * D3),
                             math.sqrt(S0 * S0 + S1 * S1 + S2 * S2 + S3 * S3))
    ld = p0 * D0 + p1 * D1 + p2 * D2 + p3 * D3
    P0 = D0 - ld * p0
    P1 = D1 - ld * p1
    P2 = D2 - ld * p2
    P3 = D3 - ld * p3
    # F = theta / sin(theta) (= theta / |P| up to rounding, but not where the
    # rounding of p and q leaves D along p: |P| << theta ~ eps)
    sth = math.sin(theta)
    F = 1.0
    if theta != 0.0:
        F = theta / sth
    c = 1.0 + ld
    dc = (u0 * q0 + u1 * q1 + u2 * q2 + u3 * q3) + (p0 * e0 + p1 * e1 + p2 * e2 + p3 * e3)
    # the argument a P = t log and its derivative b P + a (dq - dc p - c dp)
    # = dt log + t d log
    a = t * F
    b = dt * F + t * dc * _gfun(theta, math.cos(theta), sth) * (F * F * F)
    y0 = b * P0 + a * ((e0 - dc * p0) - c * u0)
    y1 = b * P1 + a * ((e1 - dc * p1) - c * u1)
    y2 = b * P2 + a * ((e2 - dc * p2) - c * u2)
    y3 = b * P3 + a * ((e3 - dc * p3) - c * u3)
    return _exp_d((p0, p1, p2, p3), (u0, u1, u2, u3), (a * P0, a * P1, a * P2, a * P3),
                  (y0, y1, y2, y3))


@njit(**_HELPER)
def _so3_out(q, dq, rh):
    """The rotation matrix of the unit quaternion `q` (SciPy's as_matrix) and
    the velocity ``B hat(omega) rh``, ``omega = 2 vec(q^-1 dq)``, row by row."""
    x, y, z, w = q
    x2 = x * x
    y2 = y * y
    z2 = z * z
    w2 = w * w
    m00 = x2 - y2 - z2 + w2
    m01 = 2.0 * (x * y - z * w)
    m02 = 2.0 * (x * z + y * w)
    m10 = 2.0 * (x * y + z * w)
    m11 = -x2 + y2 - z2 + w2
    m12 = 2.0 * (y * z - x * w)
    m20 = 2.0 * (x * z - y * w)
    m21 = 2.0 * (y * z + x * w)
    m22 = -x2 - y2 + z2 + w2
    ox, oy, oz, _ = g.qmul(-x, -y, -z, w, dq[0], dq[1], dq[2], dq[3])
    f = 2.0 * rh
    ox *= f
    oy *= f
    oz *= f
    return (m00, m01, m02, m10, m11, m12, m20, m21, m22,
            m01 * oz - m02 * oy, m02 * ox - m00 * oz, m00 * oy - m01 * ox,
            m11 * oz - m12 * oy, m12 * ox - m10 * oz, m10 * oy - m11 * ox,
            m21 * oz - m22 * oy, m22 * ox - m20 * oz, m20 * oy - m21 * ox)


def _rows_for(so3):
    """The rows kernel of S^2 (`so3` False) or SO(3).  `so3` is a constant of
    the closure, not an argument: numba prunes the branches of the other
    manifold, and each manifold compiles only its own code."""
    P = 4 if so3 else 3           # entries of a reference point in `d`
    Q = 9 if so3 else 3           # entries of a value
    flip = 1.0 if so3 else 0.0    # SO(3): the nearer of +-R

    @njit(**_OPT)
    def rows(ends, cubic, B, d, c, h, k, tau, frozen, vals, vel, i0, i1):
        """Values and velocities of the times ``i0 <= i < i1`` (see the module)."""
        st = 3 * B
        co = c.size // ends            # offset of the right ends' controls
        zero = (0.0, 0.0, 0.0, 0.0)
        for i in range(i0, i1):
            kk = k[i]
            t = tau[i]
            s = 1.0 - t
            if cubic:
                # the cubic Bernstein weights and their derivatives (the
                # operations of the NumPy path)
                bw = (s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t)
                ew = (-3.0 * s * s, 3.0 * s * s - 6.0 * s * t, 6.0 * s * t - 3.0 * t * t,
                      3.0 * t * t)
            else:
                bw = (s * s, 2.0 * s * t, t * t, 0.0)
                ew = (-2.0 * s, 2.0 * s - 2.0 * t, 2.0 * t, 0.0)
            w = frozen[i]
            dw = 0.0
            if math.isnan(w):
                w = t * t * (3.0 - 2.0 * t)
                dw = 6.0 * t * s
            rh = 1.0 / h[kk]
            pk = kk * (ends - 1)           # "tangent" (one end): the one reference
            for j in range(B):
                L = dL = R = dR = zero
                for e in range(ends):
                    # x: the Bezier polynomial of the end's controls, y = dx / dtau
                    o = e * co + (4 * kk * B + j) * 3
                    x0 = x1 = x2 = y0 = y1 = y2 = 0.0
                    for r in range(4):
                        br = bw[r]
                        er = ew[r]
                        a0 = c[o]
                        a1 = c[o + 1]
                        a2 = c[o + 2]
                        x0 += br * a0
                        x1 += br * a1
                        x2 += br * a2
                        y0 += er * a0
                        y1 += er * a1
                        y2 += er * a2
                        o += st
                    # the end exp_p(x), p fixed; after the loop R is the last
                    # end, L the first of two
                    po = ((pk + e) * B + j) * P
                    L = R
                    dL = dR
                    if so3:
                        p0 = d[po]
                        p1 = d[po + 1]
                        p2 = d[po + 2]
                        p3 = d[po + 3]
                        R, dR = _exp_d((p0, p1, p2, p3), zero,
                                       g.qmul(p0, p1, p2, p3, x0, x1, x2, 0.0),
                                       g.qmul(p0, p1, p2, p3, y0, y1, y2, 0.0))
                    else:
                        R, dR = _exp_d((d[po], d[po + 1], d[po + 2], 0.0), zero,
                                       (x0, x1, x2, 0.0), (y0, y1, y2, 0.0))
                if ends == 2:
                    # exp_L(w log_L R)
                    R, dR = _geo_d(L, dL, R, dR, w, dw, flip)
                oo = (i * B + j) * Q
                x, y, z, ww = R
                if so3:
                    m = _so3_out(R, dR, rh)
                    for r in range(9):
                        vals[oo + r] = m[r]
                        vel[oo + r] = m[9 + r]
                else:
                    vals[oo] = x
                    vals[oo + 1] = y
                    vals[oo + 2] = z
                    vel[oo] = dR[0] * rh
                    vel[oo + 1] = dR[1] * rh
                    vel[oo + 2] = dR[2] * rh

    return rows


s2_rows = _rows_for(False)
so3_rows = _rows_for(True)


@njit(parallel=True, **_OPT)
def s2_parallel(ends, cubic, B, d, c, h, k, tau, frozen, vals, vel, step):
    """:func:`s2_rows` in blocks of `step` times, in a ``prange``."""
    for b in prange(-(-k.size // step)):
        s2_rows(ends, cubic, B, d, c, h, k, tau, frozen, vals, vel, b * step,
                min(k.size, (b + 1) * step))


@njit(parallel=True, **_OPT)
def so3_parallel(ends, cubic, B, d, c, h, k, tau, frozen, vals, vel, step):
    """:func:`so3_rows` in blocks of `step` times, in a ``prange``."""
    for b in prange(-(-k.size // step)):
        so3_rows(ends, cubic, B, d, c, h, k, tau, frozen, vals, vel, b * step,
                 min(k.size, (b + 1) * step))
