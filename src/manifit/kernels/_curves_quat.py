"""The curve families of :mod:`manifit.kernels._curves` on scalars for the unit
quaternions (4-vectors): the generic loops of :mod:`manifit.kernels._curves_rows`
with ``kind`` 1 (the sphere S^3 after the nearest-representative flip) without
their per-point buffers and offsets, operation for operation (the same values).

Every rows function evaluates the times ``i0 <= i < i1`` of the segment indices
`k` and local times `tau` into the flat output ``(m, B, 4)``; the arrays are laid
out as in :func:`manifit.kernels._curves.prepare`.  Two scalar helpers, compiled
once and shared by every family: the exponential and the geodesic.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit, prange

from ._curves_drive import _check, _locate

__all__ = []

_OPT: dict[str, Any] = dict(cache=True, nogil=True, error_model="numpy")
# Called from compiled code only: no Python (or C) entry point to compile.
_HELPER: dict[str, Any] = dict(_OPT, no_cpython_wrapper=True, no_cfunc_wrapper=True)
_CUT = 16 * np.finfo(np.float64).eps


# Sums start from -0.0 (exact: -0.0 + x == x), so that a Bezier sum is the
# left-to-right sum of its terms, as in the generic loops.

@njit(**_HELPER)
def q4_exp(px, py, pz, pw, vx, vy, vz, vw):
    """exp_p(v) on S^3 (:func:`manifit.kernels._geometry.sphere_exp1`, same operations)."""
    nv = math.sqrt(vx * vx + vy * vy + vz * vz + vw * vw)
    c = math.cos(nv)
    s = 1.0 if nv == 0.0 else math.sin(nv) / nv
    x, y, z, w = c * px + s * vx, c * py + s * vy, c * pz + s * vz, c * pw + s * vw
    nq = math.sqrt(x * x + y * y + z * z + w * w)
    return x / nq, y / nq, z / nq, w / nq


@njit(**_HELPER)
def q4_geo(px, py, pz, pw, qx, qy, qz, qw, t):
    """exp_p(t log_p(q')) with q' the representative +-q nearest to p: the
    logarithm of :func:`manifit.kernels._geometry.sphere_log1` (flip, angle,
    antipodal choice) scaled by `t`, then :func:`q4_exp`; same operations."""
    if px * qx + py * qy + pz * qz + pw * qw < 0.0:
        qx, qy, qz, qw = -qx, -qy, -qz, -qw
    dx, dy, dz, dw = qx - px, qy - py, qz - pz, qw - pw
    sx, sy, sz, sw = qx + px, qy + py, qz + pz, qw + pw
    theta = 2.0 * math.atan2(math.sqrt(dx * dx + dy * dy + dz * dz + dw * dw),
                             math.sqrt(sx * sx + sy * sy + sz * sz + sw * sw))
    pd = px * dx + py * dy + pz * dz + pw * dw
    ux, uy, uz, uw = dx - pd * px, dy - pd * py, dz - pd * pz, dw - pd * pw
    nu = math.sqrt(ux * ux + uy * uy + uz * uz + uw * uw)
    if nu <= _CUT and theta > 0.5 * math.pi:
        # antipodal: the unit vector along the smallest |p_i|, pi long
        pe, j = px, 0
        if abs(py) < abs(pe):
            pe, j = py, 1
        if abs(pz) < abs(pe):
            pe, j = pz, 2
        if abs(pw) < abs(pe):
            pe, j = pw, 3
        ux = (1.0 if j == 0 else 0.0) - pe * px
        uy = (1.0 if j == 1 else 0.0) - pe * py
        uz = (1.0 if j == 2 else 0.0) - pe * pz
        uw = (1.0 if j == 3 else 0.0) - pe * pw
        ne = math.sqrt(ux * ux + uy * uy + uz * uz + uw * uw)
        ux, uy, uz, uw = (math.pi * ux / ne * t, math.pi * uy / ne * t,
                          math.pi * uz / ne * t, math.pi * uw / ne * t)
    elif nu > 0.0:
        f = theta / nu
        ux, uy, uz, uw = ux * f * t, uy * f * t, uz * f * t, uw * f * t
    else:
        ux = uy = uz = uw = 0.0 * t
    return q4_exp(px, py, pz, pw, ux, uy, uz, uw)


# ----------------------------------------------------------------- families
@njit(**_OPT)
def blend_quat_rows(B, d, left, right, k, tau, out, i0, i1):
    """Blended spline (and unrolled); see :func:`manifit.kernels._curves_rows.blend_rows`."""
    n = left.size // (16 * B)
    st = 4 * B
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
                o = (4 * kk * B + j) * 4
                ax = ay = az = aw = -0.0
                for r in range(4):
                    br = bb[r]
                    ax += c[o] * br
                    ay += c[o + 1] * br
                    az += c[o + 2] * br
                    aw += c[o + 3] * br
                    o += st
                po = ((kk + side) * B + j) * 4
                x, y, z, q = q4_exp(d[po], d[po + 1], d[po + 2], d[po + 3], ax, ay, az, aw)
                if side == 0:
                    lx, ly, lz, lw = x, y, z, q
            oo = (i * B + j) * 4
            out[oo], out[oo + 1], out[oo + 2], out[oo + 3] = q4_geo(lx, ly, lz, lw,
                                                                    x, y, z, q, w)


@njit(parallel=True, **_OPT)
def blend_quat_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        blend_quat_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(**_OPT)
def tangent_quat_rows(B, ref, ctrl, k, tau, out, i0, i1):
    """Single tangent space; see :func:`manifit.kernels._curves_rows.tangent_rows`."""
    st = 4 * B
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        bb = (s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t)
        for j in range(B):
            o = (4 * kk * B + j) * 4
            ax = ay = az = aw = -0.0
            for r in range(4):
                br = bb[r]
                ax += ctrl[o] * br
                ay += ctrl[o + 1] * br
                az += ctrl[o + 2] * br
                aw += ctrl[o + 3] * br
                o += st
            oo = (i * B + j) * 4
            out[oo], out[oo + 1], out[oo + 2], out[oo + 3] = q4_exp(
                ref[4 * j], ref[4 * j + 1], ref[4 * j + 2], ref[4 * j + 3], ax, ay, az, aw)


@njit(**_OPT)
def bezier_quat_rows(B, ctrl, k, tau, out, i0, i1):
    """Composite Bezier by De Casteljau; see :func:`manifit.kernels._curves_rows.bezier_rows`."""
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
            x0, y0, z0, w0 = q4_geo(x0, y0, z0, w0, x1, y1, z1, w1, t)
            x1, y1, z1, w1 = q4_geo(x1, y1, z1, w1, x2, y2, z2, w2, t)
            x2, y2, z2, w2 = q4_geo(x2, y2, z2, w2, x3, y3, z3, w3, t)
            x0, y0, z0, w0 = q4_geo(x0, y0, z0, w0, x1, y1, z1, w1, t)
            x1, y1, z1, w1 = q4_geo(x1, y1, z1, w1, x2, y2, z2, w2, t)
            oo = (i * B + j) * 4
            out[oo], out[oo + 1], out[oo + 2], out[oo + 3] = q4_geo(x0, y0, z0, w0,
                                                                    x1, y1, z1, w1, t)


@njit(**_OPT)
def bl2_quat_rows(B, d, xl, xr, k, tau, out, i0, i1):
    """Bezier-like bl2; see :func:`manifit.kernels._curves_rows.bl2_rows`."""
    st = 4 * B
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
                o = (3 * kk * B + j) * 4
                ax = ay = az = aw = -0.0
                for r in range(3):
                    cr = cc[r]
                    ax += c[o] * cr
                    ay += c[o + 1] * cr
                    az += c[o + 2] * cr
                    aw += c[o + 3] * cr
                    o += st
                po = ((kk + side) * B + j) * 4
                x, y, z, q = q4_exp(d[po], d[po + 1], d[po + 2], d[po + 3], ax, ay, az, aw)
                if side == 0:
                    lx, ly, lz, lw = x, y, z, q
            oo = (i * B + j) * 4
            out[oo], out[oo + 1], out[oo + 2], out[oo + 3] = q4_geo(lx, ly, lz, lw,
                                                                    x, y, z, q, w)


@njit(**_OPT)
def bl1_quat_rows(B, d, p, bp, bm, bpp, bmp, k, tau, out, i0, i1):
    """Bezier-like bl1; see :func:`manifit.kernels._curves_rows.bl1_rows`."""
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        w = t * t * (3.0 - 2.0 * t)
        for j in range(B):
            o, o1 = (kk * B + j) * 4, ((kk + 1) * B + j) * 4
            x0, y0, z0, w0 = q4_exp(d[o], d[o + 1], d[o + 2], d[o + 3],
                                    p[o] + t * (bp[o] - p[o]),
                                    p[o + 1] + t * (bp[o + 1] - p[o + 1]),
                                    p[o + 2] + t * (bp[o + 2] - p[o + 2]),
                                    p[o + 3] + t * (bp[o + 3] - p[o + 3]))
            x1, y1, z1, w1 = q4_geo(bpp[o], bpp[o + 1], bpp[o + 2], bpp[o + 3],
                                    bmp[o], bmp[o + 1], bmp[o + 2], bmp[o + 3], t)
            x2, y2, z2, w2 = q4_exp(d[o1], d[o1 + 1], d[o1 + 2], d[o1 + 3],
                                    bm[o] + t * (p[o1] - bm[o]),
                                    bm[o + 1] + t * (p[o1 + 1] - bm[o + 1]),
                                    bm[o + 2] + t * (p[o1 + 2] - bm[o + 2]),
                                    bm[o + 3] + t * (p[o1 + 3] - bm[o + 3]))
            x0, y0, z0, w0 = q4_geo(x0, y0, z0, w0, x1, y1, z1, w1, w)
            x1, y1, z1, w1 = q4_geo(x1, y1, z1, w1, x2, y2, z2, w2, w)
            oo = (i * B + j) * 4
            out[oo], out[oo + 1], out[oo + 2], out[oo + 3] = q4_geo(x0, y0, z0, w0,
                                                                    x1, y1, z1, w1, w)


@njit(parallel=True, **_OPT)
def tangent_quat_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        tangent_quat_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bezier_quat_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bezier_quat_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bl2_quat_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl2_quat_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


@njit(parallel=True, **_OPT)
def bl1_quat_parallel(a, loc, s, k, tau, out, err, step, W):
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        bl1_quat_rows(*a, k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)
