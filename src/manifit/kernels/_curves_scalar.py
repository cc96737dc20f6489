"""The curve families of :mod:`manifit.kernels._curves` on scalars for S^2
(3-vectors) and SO(3) (unit quaternions, body rotation vectors), without the
per-point buffers and offsets of the generic loops (the S^2 loops compute what
the generic ones do, operation for operation); and the circle's lifted spline.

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
# Called from compiled code only: no Python (or C) entry point to compile.
_HELPER: dict[str, Any] = dict(_OPT, no_cpython_wrapper=True, no_cfunc_wrapper=True)
_CUT = 16 * np.finfo(np.float64).eps


# Weights are tuples indexed in short loops (LLVM unrolls them), sums start from
# -0.0 (exact: -0.0 + x == x), so that a Bezier sum is the left-to-right sum of
# its terms without one copy of the formula per component and per side.

@njit(**_HELPER)
def q_mat(x, y, z, w):
    """The rotation matrix (row by row) of the normalised quaternion
    (:func:`manifit.kernels._geometry.rot9`)."""
    nq = math.sqrt(x * x + y * y + z * z + w * w)
    return g.rot9(x / nq, y / nq, z / nq, w / nq)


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


@njit(**_HELPER)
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
    st = 3 * B
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        bb = (s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t)
        # smoothstep(tau), tau clipped to [0, 1] outside the domain
        tc = t
        if kk == 0 and t < 0.0:
            tc = 0.0
        elif kk == n - 1 and t > 1.0:
            tc = 1.0
        w = tc * tc * (3.0 - 2.0 * tc)
        for j in range(B):
            lx = ly = lz = x = y = z = 0.0
            for side in range(2):
                c = left if side == 0 else right
                o = (4 * kk * B + j) * 3
                ax = ay = az = -0.0
                for r in range(4):
                    br = bb[r]
                    ax += c[o] * br
                    ay += c[o + 1] * br
                    az += c[o + 2] * br
                    o += st
                po = ((kk + side) * B + j) * 3
                x, y, z = s2_exp(d[po], d[po + 1], d[po + 2], ax, ay, az)
                if side == 0:
                    lx, ly, lz = x, y, z
            oo = (i * B + j) * 3
            out[oo], out[oo + 1], out[oo + 2] = s2_geo(lx, ly, lz, x, y, z, w)


@njit(**_OPT)
def tangent_s2_rows(B, ref, ctrl, k, tau, out, i0, i1):
    st = 3 * B
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        bb = (s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t)
        for j in range(B):
            o = (4 * kk * B + j) * 3
            ax = ay = az = -0.0
            for r in range(4):
                br = bb[r]
                ax += ctrl[o] * br
                ay += ctrl[o + 1] * br
                az += ctrl[o + 2] * br
                o += st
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
        cc = (s * s, 2.0 * s * t, t * t)
        w = t * t * (3.0 - 2.0 * t)
        for j in range(B):
            lx = ly = lz = x = y = z = 0.0
            for side in range(2):
                c = xl if side == 0 else xr
                o = (3 * kk * B + j) * 3
                ax = ay = az = -0.0
                for r in range(3):
                    cr = cc[r]
                    ax += c[o] * cr
                    ay += c[o + 1] * cr
                    az += c[o + 2] * cr
                    o += st
                po = ((kk + side) * B + j) * 3
                x, y, z = s2_exp(d[po], d[po + 1], d[po + 2], ax, ay, az)
                if side == 0:
                    lx, ly, lz = x, y, z
            oo = (i * B + j) * 3
            out[oo], out[oo + 1], out[oo + 2] = s2_geo(lx, ly, lz, x, y, z, w)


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
        t = tau[i]
        s = 1.0 - t
        b0, b1, b2, b3 = s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t
        for j in range(B):
            o = 4 * kk * B + j
            a = ctrl[o] * b0 + ctrl[o + B] * b1 + ctrl[o + 2 * B] * b2 + ctrl[o + 3 * B] * b3
            oo = (i * B + j) * 2
            out[oo] = math.cos(a)
            out[oo + 1] = math.sin(a)


# ------------------------------------------------------------------ SO(3)
@njit(**_HELPER)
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
def blend_so3_rows(B, d, left, right, k, tau, out, i0, i1):
    n = left.size // (12 * B)
    st = 3 * B
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        bb = (s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t)
        # smoothstep(tau), tau clipped to [0, 1] outside the domain
        tc = t
        if kk == 0 and t < 0.0:
            tc = 0.0
        elif kk == n - 1 and t > 1.0:
            tc = 1.0
        w = tc * tc * (3.0 - 2.0 * tc)
        for j in range(B):
            lx = ly = lz = lw = x = y = z = q = 0.0
            for side in range(2):
                c = left if side == 0 else right
                o = (4 * kk * B + j) * 3
                ax = ay = az = -0.0
                for r in range(4):
                    br = bb[r]
                    ax += c[o] * br
                    ay += c[o + 1] * br
                    az += c[o + 2] * br
                    o += st
                po = ((kk + side) * B + j) * 4
                ex, ey, ez, ew = g.qexp(ax, ay, az)
                x, y, z, q = g.qmul(d[po], d[po + 1], d[po + 2], d[po + 3], ex, ey, ez, ew)
                if side == 0:
                    lx, ly, lz, lw = x, y, z, q
            m = q_mat(*q_geo(lx, ly, lz, lw, x, y, z, q, w))
            oo = (i * B + j) * 9
            for c9 in range(9):
                out[oo + c9] = m[c9]


@njit(**_OPT)
def tangent_so3_rows(B, ref, ctrl, k, tau, out, i0, i1):
    st = 3 * B
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        bb = (s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t)
        for j in range(B):
            o = (4 * kk * B + j) * 3
            ax = ay = az = -0.0
            for r in range(4):
                br = bb[r]
                ax += ctrl[o] * br
                ay += ctrl[o + 1] * br
                az += ctrl[o + 2] * br
                o += st
            ex, ey, ez, ew = g.qexp(ax, ay, az)
            m = q_mat(*g.qmul(ref[4 * j], ref[4 * j + 1], ref[4 * j + 2], ref[4 * j + 3],
                              ex, ey, ez, ew))
            oo = (i * B + j) * 9
            for c9 in range(9):
                out[oo + c9] = m[c9]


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
            m = q_mat(*q_geo(x0, y0, z0, w0, x1, y1, z1, w1, t))
            oo = (i * B + j) * 9
            for c9 in range(9):
                out[oo + c9] = m[c9]


@njit(**_OPT)
def bl2_so3_rows(B, d, xl, xr, k, tau, out, i0, i1):
    st = 3 * B
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        cc = (s * s, 2.0 * s * t, t * t)
        w = t * t * (3.0 - 2.0 * t)
        for j in range(B):
            lx = ly = lz = lw = x = y = z = q = 0.0
            for side in range(2):
                c = xl if side == 0 else xr
                o = (3 * kk * B + j) * 3
                ax = ay = az = -0.0
                for r in range(3):
                    cr = cc[r]
                    ax += c[o] * cr
                    ay += c[o + 1] * cr
                    az += c[o + 2] * cr
                    o += st
                po = ((kk + side) * B + j) * 4
                ex, ey, ez, ew = g.qexp(ax, ay, az)
                x, y, z, q = g.qmul(d[po], d[po + 1], d[po + 2], d[po + 3], ex, ey, ez, ew)
                if side == 0:
                    lx, ly, lz, lw = x, y, z, q
            m = q_mat(*q_geo(lx, ly, lz, lw, x, y, z, q, w))
            oo = (i * B + j) * 9
            for c9 in range(9):
                out[oo + c9] = m[c9]


@njit(**_OPT)
def bl1_so3_rows(B, d, p, bp, bm, bpp, bmp, k, tau, out, i0, i1):
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        w = t * t * (3.0 - 2.0 * t)
        for j in range(B):
            o, o1 = (kk * B + j) * 3, ((kk + 1) * B + j) * 3
            po, po1 = (kk * B + j) * 4, ((kk + 1) * B + j) * 4
            ex, ey, ez, ew = g.qexp(p[o] + t * (bp[o] - p[o]),
                                    p[o + 1] + t * (bp[o + 1] - p[o + 1]),
                                    p[o + 2] + t * (bp[o + 2] - p[o + 2]))
            x0, y0, z0, w0 = g.qmul(d[po], d[po + 1], d[po + 2], d[po + 3], ex, ey, ez, ew)
            x1, y1, z1, w1 = q_geo(bpp[po], bpp[po + 1], bpp[po + 2], bpp[po + 3],
                                   bmp[po], bmp[po + 1], bmp[po + 2], bmp[po + 3], t)
            ex, ey, ez, ew = g.qexp(bm[o] + t * (p[o1] - bm[o]),
                                    bm[o + 1] + t * (p[o1 + 1] - bm[o + 1]),
                                    bm[o + 2] + t * (p[o1 + 2] - bm[o + 2]))
            x2, y2, z2, w2 = g.qmul(d[po1], d[po1 + 1], d[po1 + 2], d[po1 + 3],
                                    ex, ey, ez, ew)
            x0, y0, z0, w0 = q_geo(x0, y0, z0, w0, x1, y1, z1, w1, w)
            x1, y1, z1, w1 = q_geo(x1, y1, z1, w1, x2, y2, z2, w2, w)
            m = q_mat(*q_geo(x0, y0, z0, w0, x1, y1, z1, w1, w))
            oo = (i * B + j) * 9
            for c9 in range(9):
                out[oo + c9] = m[c9]


# Parallel drivers (see :mod:`manifit.kernels._curves_drive`); the serial
# evaluation calls the rows functions directly.

@njit(parallel=True, **_OPT)
def blend_s2_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        blend_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def tangent_s2_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        tangent_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bezier_s2_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bezier_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bl2_s2_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl2_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bl1_s2_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl1_s2_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def blend_so3_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        blend_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def tangent_so3_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        tangent_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bezier_so3_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bezier_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bl2_so3_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl2_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bl1_so3_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl1_so3_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def circle_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        circle_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)
