"""The curve families of :mod:`manifit.kernels._curves` on scalars for S^2
(3-vectors) and SO(3) (unit quaternions, body rotation vectors): the same
formulas as the generic rows, operation for operation, without the per-point
buffers and offsets of the generic loops; and the circle's lifted spline.

Every rows function evaluates the times ``i0 <= i < i1`` of the segment indices
`k` and local times `tau` into the flat output (``(m, B, 3)`` points for S^2,
``(m, B, 3, 3)`` matrices for SO(3)); the arrays are laid out as in
:func:`manifit.kernels._curves.prepare`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit, prange

from . import _geometry as g
from ._curves_drive import _check, _locate

__all__ = []

_OPT: dict[str, Any] = dict(cache=True, nogil=True, error_model="numpy")
_CUT = 16 * np.finfo(np.float64).eps


@njit(**_OPT)
def bez3(c, o, st, b0, b1, b2, b3):
    """Cubic Bezier of 4 three-vectors at flat offset `o` (stride `st` between them)."""
    return ((c[o] * b0 + c[o + st] * b1 + c[o + 2 * st] * b2 + c[o + 3 * st] * b3),
            (c[o + 1] * b0 + c[o + st + 1] * b1 + c[o + 2 * st + 1] * b2
             + c[o + 3 * st + 1] * b3),
            (c[o + 2] * b0 + c[o + st + 2] * b1 + c[o + 2 * st + 2] * b2
             + c[o + 3 * st + 2] * b3))


@njit(**_OPT)
def _quad3(c, o, st, c0, c1, c2):
    """Quadratic Bezier of 3 three-vectors (as the generic bl2 loop sums them)."""
    return (c[o] * c0 + c[o + st] * c1 + c[o + 2 * st] * c2,
            c[o + 1] * c0 + c[o + st + 1] * c1 + c[o + 2 * st + 1] * c2,
            c[o + 2] * c0 + c[o + st + 2] * c1 + c[o + 2 * st + 2] * c2)


@njit(**_OPT)
def _bern(t):
    s = 1.0 - t
    return s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t


@njit(**_OPT)
def _blend_weight(kk, n, t):
    """smoothstep(tau), tau clipped to [0, 1] outside the domain."""
    tc = min(max(t, 0.0), 1.0) if (kk == 0 and t < 0.0) or (kk == n - 1 and t > 1.0) else t
    return tc * tc * (3.0 - 2.0 * tc)


# ----------------------------------------------------------------------- S^2
@njit(**_OPT)
def s2_exp(px, py, pz, vx, vy, vz):
    """exp_p(v) on S^2 (:func:`manifit.kernels._geometry.s2_exp`, one division)."""
    nv = math.sqrt(vx * vx + vy * vy + vz * vz)
    c = math.cos(nv)
    s = 1.0 if nv == 0.0 else math.sin(nv) / nv
    x, y, z = c * px + s * vx, c * py + s * vy, c * pz + s * vz
    r = 1.0 / math.sqrt(x * x + y * y + z * z)
    return x * r, y * r, z * r


@njit(**_OPT)
def s2_geo(px, py, pz, qx, qy, qz, t):
    """exp_p(t log_p(q)) on S^2: the logarithm of :func:`manifit.kernels._geometry.s2_log`
    (its angle, its antipodal choice) and the exponential in one, ``cos(t theta) p +
    sin(t theta) u / |u|`` for the direction ``u`` of the logarithm."""
    dx, dy, dz = qx - px, qy - py, qz - pz
    sx, sy, sz = qx + px, qy + py, qz + pz
    theta = 2.0 * math.atan2(math.sqrt(dx * dx + dy * dy + dz * dz),
                             math.sqrt(sx * sx + sy * sy + sz * sz))
    pd = px * dx + py * dy + pz * dz
    ux, uy, uz = dx - pd * px, dy - pd * py, dz - pd * pz
    nu = math.sqrt(ux * ux + uy * uy + uz * uz)
    if nu <= _CUT and theta > 0.5 * math.pi:
        ax, ay, az = g.s2_log(px, py, pz, qx, qy, qz)       # antipodal: its choice
        return s2_exp(px, py, pz, t * ax, t * ay, t * az)
    if nu == 0.0:
        return s2_exp(px, py, pz, 0.0, 0.0, 0.0)
    a = t * theta
    c = math.cos(a)
    s = math.sin(a) / nu
    x, y, z = c * px + s * ux, c * py + s * uy, c * pz + s * uz
    r = 1.0 / math.sqrt(x * x + y * y + z * z)
    return x * r, y * r, z * r


@njit(**_OPT)
def blend_s2_rows(B, d, left, right, k, tau, out, i0, i1):
    n = left.size // (12 * B)
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        b0, b1, b2, b3 = _bern(t)
        w = _blend_weight(kk, n, t)
        for j in range(B):
            o = (4 * kk * B + j) * 3
            po = (kk * B + j) * 3
            ax, ay, az = bez3(left, o, 3 * B, b0, b1, b2, b3)
            lx, ly, lz = s2_exp(d[po], d[po + 1], d[po + 2], ax, ay, az)
            ax, ay, az = bez3(right, o, 3 * B, b0, b1, b2, b3)
            po += 3 * B
            rx, ry, rz = s2_exp(d[po], d[po + 1], d[po + 2], ax, ay, az)
            oo = (i * B + j) * 3
            out[oo], out[oo + 1], out[oo + 2] = s2_geo(lx, ly, lz, rx, ry, rz, w)


@njit(**_OPT)
def tangent_s2_rows(B, ref, ctrl, k, tau, out, i0, i1):
    for i in range(i0, i1):
        kk = k[i]
        b0, b1, b2, b3 = _bern(tau[i])
        for j in range(B):
            ax, ay, az = bez3(ctrl, (4 * kk * B + j) * 3, 3 * B, b0, b1, b2, b3)
            oo = (i * B + j) * 3
            out[oo], out[oo + 1], out[oo + 2] = s2_exp(ref[3 * j], ref[3 * j + 1],
                                                         ref[3 * j + 2], ax, ay, az)


@njit(**_OPT)
def bezier_s2_rows(B, ctrl, k, tau, out, i0, i1):
    st = 3 * B
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        for j in range(B):
            o = (4 * kk * B + j) * 3
            x0, y0, z0 = ctrl[o], ctrl[o + 1], ctrl[o + 2]
            x1, y1, z1 = ctrl[o + st], ctrl[o + st + 1], ctrl[o + st + 2]
            x2, y2, z2 = ctrl[o + 2 * st], ctrl[o + 2 * st + 1], ctrl[o + 2 * st + 2]
            x3, y3, z3 = ctrl[o + 3 * st], ctrl[o + 3 * st + 1], ctrl[o + 3 * st + 2]
            x0, y0, z0 = s2_geo(x0, y0, z0, x1, y1, z1, t)
            x1, y1, z1 = s2_geo(x1, y1, z1, x2, y2, z2, t)
            x2, y2, z2 = s2_geo(x2, y2, z2, x3, y3, z3, t)
            x0, y0, z0 = s2_geo(x0, y0, z0, x1, y1, z1, t)
            x1, y1, z1 = s2_geo(x1, y1, z1, x2, y2, z2, t)
            oo = (i * B + j) * 3
            out[oo], out[oo + 1], out[oo + 2] = s2_geo(x0, y0, z0, x1, y1, z1, t)


@njit(**_OPT)
def bl2_s2_rows(B, d, xl, xr, k, tau, out, i0, i1):
    st = 3 * B
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        c0, c1, c2 = s * s, 2.0 * s * t, t * t
        w = t * t * (3.0 - 2.0 * t)
        for j in range(B):
            o = (3 * kk * B + j) * 3
            po = (kk * B + j) * 3
            ax, ay, az = _quad3(xl, o, st, c0, c1, c2)
            lx, ly, lz = s2_exp(d[po], d[po + 1], d[po + 2], ax, ay, az)
            ax, ay, az = _quad3(xr, o, st, c0, c1, c2)
            po += st
            rx, ry, rz = s2_exp(d[po], d[po + 1], d[po + 2], ax, ay, az)
            oo = (i * B + j) * 3
            out[oo], out[oo + 1], out[oo + 2] = s2_geo(lx, ly, lz, rx, ry, rz, w)


@njit(**_OPT)
def bl1_s2_rows(B, d, p, bp, bm, bpp, bmp, k, tau, out, i0, i1):
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        w = t * t * (3.0 - 2.0 * t)
        for j in range(B):
            o, o1 = (kk * B + j) * 3, ((kk + 1) * B + j) * 3
            ax = p[o] + t * (bp[o] - p[o])
            ay = p[o + 1] + t * (bp[o + 1] - p[o + 1])
            az = p[o + 2] + t * (bp[o + 2] - p[o + 2])
            x0, y0, z0 = s2_exp(d[o], d[o + 1], d[o + 2], ax, ay, az)
            x1, y1, z1 = s2_geo(bpp[o], bpp[o + 1], bpp[o + 2],
                                bmp[o], bmp[o + 1], bmp[o + 2], t)
            ax = bm[o] + t * (p[o1] - bm[o])
            ay = bm[o + 1] + t * (p[o1 + 1] - bm[o + 1])
            az = bm[o + 2] + t * (p[o1 + 2] - bm[o + 2])
            x2, y2, z2 = s2_exp(d[o1], d[o1 + 1], d[o1 + 2], ax, ay, az)
            x0, y0, z0 = s2_geo(x0, y0, z0, x1, y1, z1, w)
            x1, y1, z1 = s2_geo(x1, y1, z1, x2, y2, z2, w)
            oo = (i * B + j) * 3
            out[oo], out[oo + 1], out[oo + 2] = s2_geo(x0, y0, z0, x1, y1, z1, w)


@njit(**_OPT)
def circle_rows(B, ctrl, k, tau, out, i0, i1):
    """The circle's lifted spline (method "unwrap"): (cos a, sin a) of the cubic
    Bezier angle a; ctrl (n, 4, B), out (m, B, 2)."""
    for i in range(i0, i1):
        kk = k[i]
        b0, b1, b2, b3 = _bern(tau[i])
        for j in range(B):
            o = 4 * kk * B + j
            a = ctrl[o] * b0 + ctrl[o + B] * b1 + ctrl[o + 2 * B] * b2 + ctrl[o + 3 * B] * b3
            oo = (i * B + j) * 2
            out[oo] = math.cos(a)
            out[oo + 1] = math.sin(a)


# ------------------------------------------------------------------ SO(3)
@njit(**_OPT)
def q_exp(p, po, ax, ay, az):
    """exp_p(omega) = p qexp(omega), p the quaternion at flat offset `po`."""
    ex, ey, ez, ew = g.qexp(ax, ay, az)
    return g.qmul(p[po], p[po + 1], p[po + 2], p[po + 3], ex, ey, ez, ew)


@njit(**_OPT)
def q_geo(px, py, pz, pw, qx, qy, qz, qw, t):
    """exp_p(t log_p(q)) on unit quaternions (SO(3)): ``p r`` with ``r`` the
    rotation of :func:`manifit.kernels._geometry.qlog` ``(p^-1 q)`` scaled by
    `t`, by half-angle ``t atan2(|e_v|, e_w) |e|`` (``e = p^-1 q``, canonical sign)."""
    x, y, z, w = g.qmul(-px, -py, -pz, pw, qx, qy, qz, qw)
    first = x if x != 0.0 else (y if y != 0.0 else z)
    if w < 0.0 or (w == 0.0 and first < 0.0):
        x, y, z, w = -x, -y, -z, -w
    nv = math.sqrt(x * x + y * y + z * z)
    if nv == 0.0:
        return px, py, pz, pw
    b = t * math.atan2(nv, w) * math.sqrt(nv * nv + w * w)
    f = math.sin(b) / nv
    return g.qmul(px, py, pz, pw, f * x, f * y, f * z, math.cos(b))


@njit(**_OPT)
def q_emit(x, y, z, w, out, oo):
    """The rotation matrix of the (normalised) quaternion into `out` at `oo`."""
    nq = math.sqrt(x * x + y * y + z * z + w * w)
    g.matrix_of_quat(x / nq, y / nq, z / nq, w / nq, out, oo, 3)


@njit(**_OPT)
def blend_so3_rows(B, d, left, right, k, tau, out, i0, i1):
    n = left.size // (12 * B)
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        b0, b1, b2, b3 = _bern(t)
        w = _blend_weight(kk, n, t)
        for j in range(B):
            o = (4 * kk * B + j) * 3
            ax, ay, az = bez3(left, o, 3 * B, b0, b1, b2, b3)
            lx, ly, lz, lw = q_exp(d, (kk * B + j) * 4, ax, ay, az)
            ax, ay, az = bez3(right, o, 3 * B, b0, b1, b2, b3)
            rx, ry, rz, rw = q_exp(d, ((kk + 1) * B + j) * 4, ax, ay, az)
            x, y, z, q = q_geo(lx, ly, lz, lw, rx, ry, rz, rw, w)
            q_emit(x, y, z, q, out, (i * B + j) * 9)


@njit(**_OPT)
def tangent_so3_rows(B, ref, ctrl, k, tau, out, i0, i1):
    for i in range(i0, i1):
        kk = k[i]
        b0, b1, b2, b3 = _bern(tau[i])
        for j in range(B):
            ax, ay, az = bez3(ctrl, (4 * kk * B + j) * 3, 3 * B, b0, b1, b2, b3)
            x, y, z, q = q_exp(ref, 4 * j, ax, ay, az)
            q_emit(x, y, z, q, out, (i * B + j) * 9)


@njit(**_OPT)
def bezier_so3_rows(B, ctrl, k, tau, out, i0, i1):
    st = 4 * B
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        for j in range(B):
            o = (4 * kk * B + j) * 4
            x0, y0, z0, w0 = ctrl[o], ctrl[o + 1], ctrl[o + 2], ctrl[o + 3]
            o += st
            x1, y1, z1, w1 = ctrl[o], ctrl[o + 1], ctrl[o + 2], ctrl[o + 3]
            o += st
            x2, y2, z2, w2 = ctrl[o], ctrl[o + 1], ctrl[o + 2], ctrl[o + 3]
            o += st
            x3, y3, z3, w3 = ctrl[o], ctrl[o + 1], ctrl[o + 2], ctrl[o + 3]
            x0, y0, z0, w0 = q_geo(x0, y0, z0, w0, x1, y1, z1, w1, t)
            x1, y1, z1, w1 = q_geo(x1, y1, z1, w1, x2, y2, z2, w2, t)
            x2, y2, z2, w2 = q_geo(x2, y2, z2, w2, x3, y3, z3, w3, t)
            x0, y0, z0, w0 = q_geo(x0, y0, z0, w0, x1, y1, z1, w1, t)
            x1, y1, z1, w1 = q_geo(x1, y1, z1, w1, x2, y2, z2, w2, t)
            x0, y0, z0, w0 = q_geo(x0, y0, z0, w0, x1, y1, z1, w1, t)
            q_emit(x0, y0, z0, w0, out, (i * B + j) * 9)


@njit(**_OPT)
def bl2_so3_rows(B, d, xl, xr, k, tau, out, i0, i1):
    st = 3 * B
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        c0, c1, c2 = s * s, 2.0 * s * t, t * t
        w = t * t * (3.0 - 2.0 * t)
        for j in range(B):
            o = (3 * kk * B + j) * 3
            ax, ay, az = _quad3(xl, o, st, c0, c1, c2)
            lx, ly, lz, lw = q_exp(d, (kk * B + j) * 4, ax, ay, az)
            ax, ay, az = _quad3(xr, o, st, c0, c1, c2)
            rx, ry, rz, rw = q_exp(d, ((kk + 1) * B + j) * 4, ax, ay, az)
            x, y, z, q = q_geo(lx, ly, lz, lw, rx, ry, rz, rw, w)
            q_emit(x, y, z, q, out, (i * B + j) * 9)


@njit(**_OPT)
def bl1_so3_rows(B, d, p, bp, bm, bpp, bmp, k, tau, out, i0, i1):
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        w = t * t * (3.0 - 2.0 * t)
        for j in range(B):
            o, o1 = (kk * B + j) * 3, ((kk + 1) * B + j) * 3
            po = (kk * B + j) * 4
            ax = p[o] + t * (bp[o] - p[o])
            ay = p[o + 1] + t * (bp[o + 1] - p[o + 1])
            az = p[o + 2] + t * (bp[o + 2] - p[o + 2])
            x0, y0, z0, w0 = q_exp(d, po, ax, ay, az)
            x1, y1, z1, w1 = q_geo(bpp[po], bpp[po + 1], bpp[po + 2], bpp[po + 3],
                                   bmp[po], bmp[po + 1], bmp[po + 2], bmp[po + 3], t)
            ax = bm[o] + t * (p[o1] - bm[o])
            ay = bm[o + 1] + t * (p[o1 + 1] - bm[o + 1])
            az = bm[o + 2] + t * (p[o1 + 2] - bm[o + 2])
            x2, y2, z2, w2 = q_exp(d, ((kk + 1) * B + j) * 4, ax, ay, az)
            x0, y0, z0, w0 = q_geo(x0, y0, z0, w0, x1, y1, z1, w1, w)
            x1, y1, z1, w1 = q_geo(x1, y1, z1, w1, x2, y2, z2, w2, w)
            x0, y0, z0, w0 = q_geo(x0, y0, z0, w0, x1, y1, z1, w1, w)
            q_emit(x0, y0, z0, w0, out, (i * B + j) * 9)


# Serial and parallel drivers (see :mod:`manifit.kernels._curves_drive`): the
# same blocks in a range or a prange, so that the values agree bit for bit.

@njit(**_OPT)
def blend_s2_serial(a, loc, s, k, tau, out, err, step, W):
    for b in range(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        blend_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def blend_s2_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        blend_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(**_OPT)
def tangent_s2_serial(a, loc, s, k, tau, out, err, step, W):
    for b in range(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        tangent_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def tangent_s2_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        tangent_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(**_OPT)
def bezier_s2_serial(a, loc, s, k, tau, out, err, step, W):
    for b in range(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bezier_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bezier_s2_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bezier_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(**_OPT)
def bl2_s2_serial(a, loc, s, k, tau, out, err, step, W):
    for b in range(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl2_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bl2_s2_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl2_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(**_OPT)
def bl1_s2_serial(a, loc, s, k, tau, out, err, step, W):
    for b in range(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl1_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bl1_s2_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl1_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(**_OPT)
def blend_so3_serial(a, loc, s, k, tau, out, err, step, W):
    for b in range(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        blend_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def blend_so3_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        blend_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(**_OPT)
def tangent_so3_serial(a, loc, s, k, tau, out, err, step, W):
    for b in range(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        tangent_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def tangent_so3_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        tangent_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(**_OPT)
def bezier_so3_serial(a, loc, s, k, tau, out, err, step, W):
    for b in range(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bezier_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bezier_so3_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bezier_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(**_OPT)
def bl2_so3_serial(a, loc, s, k, tau, out, err, step, W):
    for b in range(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl2_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bl2_so3_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl2_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(**_OPT)
def bl1_so3_serial(a, loc, s, k, tau, out, err, step, W):
    for b in range(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl1_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bl1_so3_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl1_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(**_OPT)
def circle_serial(a, loc, s, k, tau, out, err, step, W):
    for b in range(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        circle_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def circle_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        circle_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)
