"""numba kernels of the manifold maps (exp, log, dist): the sphere, SO(3) (quaternions inside),
the unit quaternions and SE(3); their transport is in :mod:`manifit.kernels._transport`.

Each formula follows the NumPy code of the manifold it accelerates (the
reference; see ``manifit.manifolds``): the sphere's ``2 atan2(|q - p|, |q + p|)``
angle and its deterministic antipodal choice, Shepperd's quaternion of a
rotation matrix with the canonical sign, and SciPy's ``Rotation.from_rotvec``
(Taylor series of ``sin(theta/2)/theta`` below ``theta = 1e-3``).  Points are
rows of 2-d float64 arrays ``(N, point size)``; matrices are flattened row by
row.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from ._jit import HELPER as _HELPER, OPT as _OPT

__all__ = []

_CUT = 16 * np.finfo(np.float64).eps
# The per-point maps are inlined into the loops that call them (numba IR
# inlining: a call per point with array arguments costs as much as the map).
_INL: dict[str, Any] = dict(_OPT, inline="always")


# ----------------------------------------------------------------- the sphere
@njit(**_INL)
def sphere_exp1(p, po, v, vo, out, oo, n):
    """exp_p(v) = cos|v| p + sinc|v| v, renormalised, on the n entries at offsets
    po, vo, oo of the flat arrays p, v, out."""
    nv = 0.0
    for i in range(n):
        nv += v[vo + i] * v[vo + i]
    nv = math.sqrt(nv)
    c = math.cos(nv)
    s = 1.0 if nv == 0.0 else math.sin(nv) / nv
    nq = 0.0
    for i in range(n):
        x = c * p[po + i] + s * v[vo + i]
        out[oo + i] = x
        nq += x * x
    nq = math.sqrt(nq)
    for i in range(n):
        out[oo + i] /= nq


@njit(**_INL)
def _sphere_angle(p, po, q, qo, n, flip):
    """``(sgn, <p, q' - p>, angle, |q' - p|)`` of p and q' = sgn q (sgn = -1 for the
    quaternions' `flip` where <p, q> < 0): the angle by ``2 atan2(|q'-p|, |q'+p|)``,
    accurate near 0 and pi; the shared start of the log and the transport."""
    sgn = 1.0
    if flip:
        dot = 0.0
        for i in range(n):
            dot += p[po + i] * q[qo + i]
        if dot < 0.0:
            sgn = -1.0
    nd = 0.0
    ns = 0.0
    pd = 0.0
    for i in range(n):
        d = sgn * q[qo + i] - p[po + i]
        s = sgn * q[qo + i] + p[po + i]
        nd += d * d
        ns += s * s
        pd += p[po + i] * d
    nd = math.sqrt(nd)
    theta = 2.0 * math.atan2(nd, math.sqrt(ns))
    return sgn, pd, theta, nd


@njit(**_INL)
def sphere_log1(p, po, q, qo, out, oo, n, flip):
    """log_p(q) of the sphere (of the quaternions when `flip`: q replaced by -q
    where <p, q> < 0), with the antipodal choice of :class:`Sphere`."""
    sgn, pd, theta, nd = _sphere_angle(p, po, q, qo, n, flip)
    nu = 0.0
    for i in range(n):
        u = (sgn * q[qo + i] - p[po + i]) - pd * p[po + i]
        out[oo + i] = u
        nu += u * u
    nu = math.sqrt(nu)
    if nu < nd / 16.0:
        # near the antipode: a second Gram-Schmidt step (see Sphere.log)
        pu = 0.0
        for i in range(n):
            pu += p[po + i] * out[oo + i]
        nu = 0.0
        for i in range(n):
            u = out[oo + i] - pu * p[po + i]
            out[oo + i] = u
            nu += u * u
        nu = math.sqrt(nu)
    if nu <= _CUT and theta > 0.5 * math.pi:
        j = 0
        for i in range(1, n):
            if abs(p[po + i]) < abs(p[po + j]):
                j = i
        pe = p[po + j]
        ne = 0.0
        for i in range(n):
            e = (1.0 if i == j else 0.0) - pe * p[po + i]
            out[oo + i] = e
            ne += e * e
        ne = math.sqrt(ne)
        for i in range(n):
            out[oo + i] = math.pi * out[oo + i] / ne
    elif nu > 0.0:
        f = theta / nu
        for i in range(n):
            out[oo + i] *= f
    else:
        for i in range(n):
            out[oo + i] = 0.0


@njit(**_INL)
def sphere_dist1(p, po, q, qo, n, flip):
    sgn = 1.0
    if flip:
        dot = 0.0
        for i in range(n):
            dot += p[po + i] * q[qo + i]
        if dot < 0.0:
            sgn = -1.0
    nd = 0.0
    ns = 0.0
    for i in range(n):
        d = sgn * q[qo + i] - p[po + i]
        s = sgn * q[qo + i] + p[po + i]
        nd += d * d
        ns += s * s
    return 2.0 * math.atan2(math.sqrt(nd), math.sqrt(ns))


@njit(**_HELPER)
def s2_exp(px, py, pz, vx, vy, vz):
    """:func:`sphere_exp1` for S^2 on scalars."""
    nv = math.sqrt(vx * vx + vy * vy + vz * vz)
    c = math.cos(nv)
    s = 1.0 if nv == 0.0 else math.sin(nv) / nv
    x, y, z = c * px + s * vx, c * py + s * vy, c * pz + s * vz
    nq = math.sqrt(x * x + y * y + z * z)
    return x / nq, y / nq, z / nq


@njit(**_HELPER)
def s2_log(px, py, pz, qx, qy, qz):
    """:func:`sphere_log1` for S^2 on scalars (same operations, same order)."""
    dx, dy, dz = qx - px, qy - py, qz - pz
    sx, sy, sz = qx + px, qy + py, qz + pz
    nd = math.sqrt(dx * dx + dy * dy + dz * dz)
    theta = 2.0 * math.atan2(nd, math.sqrt(sx * sx + sy * sy + sz * sz))
    pd = px * dx + py * dy + pz * dz
    ux, uy, uz = dx - pd * px, dy - pd * py, dz - pd * pz
    nu = math.sqrt(ux * ux + uy * uy + uz * uz)
    if nu < nd / 16.0:
        # near the antipode: a second Gram-Schmidt step (see Sphere.log)
        pu = px * ux + py * uy + pz * uz
        ux, uy, uz = ux - pu * px, uy - pu * py, uz - pu * pz
        nu = math.sqrt(ux * ux + uy * uy + uz * uz)
    if nu <= _CUT and theta > 0.5 * math.pi:
        j = 0
        if abs(py) < abs(px):
            j = 1
        if abs(pz) < abs(py if j == 1 else px):
            j = 2
        pe = px if j == 0 else (py if j == 1 else pz)
        ex = (1.0 if j == 0 else 0.0) - pe * px
        ey = (1.0 if j == 1 else 0.0) - pe * py
        ez = (1.0 if j == 2 else 0.0) - pe * pz
        ne = math.sqrt(ex * ex + ey * ey + ez * ez)
        return math.pi * ex / ne, math.pi * ey / ne, math.pi * ez / ne
    if nu > 0.0:
        f = theta / nu
        return ux * f, uy * f, uz * f
    return 0.0, 0.0, 0.0


# ------------------------------------------------------------ quaternions of SO(3)
@njit(**_HELPER)
def qexp(wx, wy, wz):
    """Unit quaternion (x, y, z, w) of the rotation vector (SciPy's from_rotvec)."""
    a = math.sqrt(wx * wx + wy * wy + wz * wz)
    if a <= 1e-3:
        a2 = a * a
        s = 0.5 - a2 / 48.0 + a2 * a2 / 3840.0
    else:
        s = math.sin(0.5 * a) / a
    return s * wx, s * wy, s * wz, math.cos(0.5 * a)


@njit(**_HELPER)
def qmul(ax, ay, az, aw, bx, by, bz, bw):
    """Hamilton product a b of scalar-last quaternions."""
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


@njit(**_HELPER)
def qrel(px, py, pz, pw, qx, qy, qz, qw):
    """``conj(p) q`` (the rotation from `p` to `q`), the terms paired so that
    ``qrel(p, p)`` has a vector part of exactly zero (each pair cancels to the
    last bit; :func:`qmul` of ``conj(p)``, ``p`` leaves rounding there)."""
    return ((pw * qx - px * qw) + (pz * qy - py * qz),
            (pw * qy - py * qw) + (px * qz - pz * qx),
            (pw * qz - pz * qw) + (py * qx - px * qy),
            pw * qw + px * qx + py * qy + pz * qz)


@njit(**_HELPER)
def qlog(x, y, z, w):
    """Principal rotation vector (angle in [0, pi]) of a unit quaternion, with the
    canonical sign of :func:`manifit.manifolds.quaternion_from_matrix`."""
    first = x if x != 0.0 else (y if y != 0.0 else z)
    if w < 0.0 or (w == 0.0 and first < 0.0):
        x, y, z, w = -x, -y, -z, -w
    nv = math.sqrt(x * x + y * y + z * z)
    half = math.atan2(nv, w)
    # 2 half / sin(half) with sin(half) = nv / |q| (no sine needed)
    f = 2.0 if nv == 0.0 else 2.0 * half * math.sqrt(nv * nv + w * w) / nv
    return f * x, f * y, f * z


@njit(**_HELPER)
def quat_of_matrix(r00, r01, r02, r10, r11, r12, r20, r21, r22):
    """Shepperd's unit quaternion of a rotation matrix (the sign is left as
    computed; :func:`qlog` makes it canonical)."""
    tr = r00 + r11 + r22
    c = 0
    best = r00
    if r11 > best:
        c, best = 1, r11
    if r22 > best:
        c, best = 2, r22
    if tr > best:
        c = 3
    d01, d02, d12 = r01 + r10, r02 + r20, r12 + r21
    e0, e1, e2 = r21 - r12, r02 - r20, r10 - r01
    if c == 0:
        x, y, z, w = 1.0 - tr + 2.0 * r00, d01, d02, e0
    elif c == 1:
        x, y, z, w = d01, 1.0 - tr + 2.0 * r11, d12, e1
    elif c == 2:
        x, y, z, w = d02, d12, 1.0 - tr + 2.0 * r22, e2
    else:
        x, y, z, w = e0, e1, e2, 1.0 + tr
    n = math.sqrt(x * x + y * y + z * z + w * w)
    return x / n, y / n, z / n, w / n


# The SO(3) maps are computed on 9-tuples (3 x 3 matrices, row-major) by
# functions of scalars only, compiled once and inlined by LLVM into every
# caller; the kernels only load the blocks and store the results (by functions
# that are not inlined by numba either: an inlined call site costs ~0.1 s of
# compilation, however small the function).  Helpers that are not inlined take
# no arguments that are constants at the call sites: numba compiles such a
# function once per literal value.
@njit(**_HELPER)
def load9(a, o, st):
    """The 3 x 3 block of flat `a` at offset `o` (row stride `st`) as a 9-tuple."""
    return (a[o], a[o + 1], a[o + 2], a[o + st], a[o + st + 1], a[o + st + 2],
            a[o + 2 * st], a[o + 2 * st + 1], a[o + 2 * st + 2])


@njit(**_HELPER)
def store9(out, o, st, r):
    """Write the 9-tuple `r` into the 3 x 3 block of flat `out` at offset `o`."""
    out[o], out[o + 1], out[o + 2] = r[0], r[1], r[2]
    out[o + st], out[o + st + 1], out[o + st + 2] = r[3], r[4], r[5]
    out[o + 2 * st], out[o + 2 * st + 1], out[o + 2 * st + 2] = r[6], r[7], r[8]


@njit(**_HELPER)
def mtm9(p, q):
    """p^T q of 9-tuples."""
    return (p[0] * q[0] + p[3] * q[3] + p[6] * q[6], p[0] * q[1] + p[3] * q[4] + p[6] * q[7],
            p[0] * q[2] + p[3] * q[5] + p[6] * q[8], p[1] * q[0] + p[4] * q[3] + p[7] * q[6],
            p[1] * q[1] + p[4] * q[4] + p[7] * q[7], p[1] * q[2] + p[4] * q[5] + p[7] * q[8],
            p[2] * q[0] + p[5] * q[3] + p[8] * q[6], p[2] * q[1] + p[5] * q[4] + p[8] * q[7],
            p[2] * q[2] + p[5] * q[5] + p[8] * q[8])


@njit(**_HELPER)
def mm9(a, b):
    """a b of 9-tuples."""
    return (a[0] * b[0] + a[1] * b[3] + a[2] * b[6], a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
            a[0] * b[2] + a[1] * b[5] + a[2] * b[8], a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
            a[3] * b[1] + a[4] * b[4] + a[5] * b[7], a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
            a[6] * b[0] + a[7] * b[3] + a[8] * b[6], a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
            a[6] * b[2] + a[7] * b[5] + a[8] * b[8])


@njit(**_HELPER)
def rot9(x, y, z, w):
    """The rotation matrix of a unit quaternion (SciPy's as_matrix) as a 9-tuple."""
    x2, y2, z2, w2 = x * x, y * y, z * z, w * w
    xy, zw, xz, yw, yz, xw = x * y, z * w, x * z, y * w, y * z, x * w
    return (x2 - y2 - z2 + w2, 2.0 * (xy - zw), 2.0 * (xz + yw),
            2.0 * (xy + zw), -x2 + y2 - z2 + w2, 2.0 * (yz - xw),
            2.0 * (xz - yw), 2.0 * (yz + xw), -x2 - y2 + z2 + w2)


@njit(**_HELPER)
def rel_rotvec9(p, q):
    """Principal rotation vector of p^T q (9-tuples)."""
    a = mtm9(p, q)
    x, y, z, w = quat_of_matrix(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8])
    return qlog(x, y, z, w)


@njit(**_HELPER)
def so3_exp9(p, v):
    """exp_p(v) = p exp(skew(p^T v)) of 9-tuples."""
    a = mtm9(p, v)
    x, y, z, w = qexp(0.5 * (a[7] - a[5]), 0.5 * (a[2] - a[6]), 0.5 * (a[3] - a[1]))
    return mm9(p, rot9(x, y, z, w))


@njit(**_HELPER)
def so3_log9(p, q):
    """log_p(q) = p hat(w) of 9-tuples: row i is p_i x w."""
    w0, w1, w2 = rel_rotvec9(p, q)
    return (p[1] * w2 - p[2] * w1, p[2] * w0 - p[0] * w2, p[0] * w1 - p[1] * w0,
            p[4] * w2 - p[5] * w1, p[5] * w0 - p[3] * w2, p[3] * w1 - p[4] * w0,
            p[7] * w2 - p[8] * w1, p[8] * w0 - p[6] * w2, p[6] * w1 - p[7] * w0)


@njit(**_INL)
def so3_exp1(p, v, out, o, st):
    """exp_p(v) on the 3 x 3 blocks at offset `o` of flat p, v, out."""
    store9(out, o, st, so3_exp9(load9(p, o, st), load9(v, o, st)))


@njit(**_HELPER)
def so3_body_log(p, po, q, qo):
    """Principal rotation vector of p^T q for the 3 x 3 blocks of flat p, q at
    offsets po, qo (rows contiguous): the body vector of ``log_p(q)``."""
    return rel_rotvec9((p[po], p[po + 1], p[po + 2], p[po + 3], p[po + 4], p[po + 5],
                        p[po + 6], p[po + 7], p[po + 8]),
                       (q[qo], q[qo + 1], q[qo + 2], q[qo + 3], q[qo + 4], q[qo + 5],
                        q[qo + 6], q[qo + 7], q[qo + 8]))


@njit(**_INL)
def so3_log1(p, q, out, o, st):
    """log_p(q) on the 3 x 3 blocks at offset `o` of flat p, q, out."""
    store9(out, o, st, so3_log9(load9(p, o, st), load9(q, o, st)))


# --------------------------------------------------------- array-level maps
# The sphere's and the quaternions' maps are one kernel each, `flip` passed at
# run time from Python (a literal argument from a compiled caller would compile
# one specialisation per value).
# p, q, v, out are 2-d (N, point size); they are read through flat views (no
# array view per row: those cost a reference count each).
@njit(**_OPT)
def sphere_exp(p, v, out):
    n = p.shape[1]
    a, b, o = p.reshape(p.size), v.reshape(v.size), out.reshape(out.size)
    for i in range(p.shape[0]):
        sphere_exp1(a, i * n, b, i * n, o, i * n, n)


@njit(**_OPT)
def _sphere_log(p, q, out, flip):
    n = p.shape[1]
    a, b, o = p.reshape(p.size), q.reshape(q.size), out.reshape(out.size)
    for i in range(p.shape[0]):
        sphere_log1(a, i * n, b, i * n, o, i * n, n, flip)


def sphere_log(p, q, out):
    _sphere_log(p, q, out, False)


def quat_log(p, q, out):
    _sphere_log(p, q, out, True)


@njit(**_OPT)
def _sphere_dist(p, q, out, flip):
    n = p.shape[1]
    a, b = p.reshape(p.size), q.reshape(q.size)
    for i in range(p.shape[0]):
        out[i] = sphere_dist1(a, i * n, b, i * n, n, flip)


def sphere_dist(p, q, out):
    _sphere_dist(p, q, out, False)


def quat_dist(p, q, out):
    _sphere_dist(p, q, out, True)


@njit(**_OPT)
def so3_exp(p, v, out):
    a, b, o = p.reshape(p.size), v.reshape(v.size), out.reshape(out.size)
    for i in range(p.shape[0]):
        so3_exp1(a, b, o, 9 * i, 3)


@njit(**_OPT)
def so3_log(p, q, out):
    a, b, o = p.reshape(p.size), q.reshape(q.size), out.reshape(out.size)
    for i in range(p.shape[0]):
        so3_log1(a, b, o, 9 * i, 3)


@njit(**_OPT)
def so3_dist(p, q, out):
    a, b = p.reshape(p.size), q.reshape(q.size)
    for i in range(p.shape[0]):
        w0, w1, w2 = rel_rotvec9(load9(a, 9 * i, 3), load9(b, 9 * i, 3))
        out[i] = math.sqrt(2.0 * (w0 * w0 + w1 * w1 + w2 * w2))


@njit(**_HELPER)
def _equal(a, b, o):
    for j in range(16):
        if a[o + j] != b[o + j]:
            return False
    return True


@njit(**_OPT)
def se3_exp(p, v, out):
    a, b, o = p.reshape(p.size), v.reshape(v.size), out.reshape(out.size)
    for i in range(p.shape[0]):
        so3_exp1(a, b, o, 16 * i, 4)
        for j in range(3):
            out[i, 4 * j + 3] = p[i, 4 * j + 3] + v[i, 4 * j + 3]
            out[i, 12 + j] = 0.0
        out[i, 15] = 1.0


@njit(**_OPT)
def se3_log(p, q, out):
    a, b, o = p.reshape(p.size), q.reshape(q.size), out.reshape(out.size)
    for i in range(p.shape[0]):
        if _equal(a, b, 16 * i):
            for j in range(16):
                out[i, j] = 0.0
            continue
        so3_log1(a, b, o, 16 * i, 4)
        for j in range(3):
            out[i, 4 * j + 3] = q[i, 4 * j + 3] - p[i, 4 * j + 3]
            out[i, 12 + j] = 0.0
        out[i, 15] = 0.0


@njit(**_OPT)
def se3_dist(p, q, out):
    a, b = p.reshape(p.size), q.reshape(q.size)
    for i in range(p.shape[0]):
        if _equal(a, b, 16 * i):
            out[i] = 0.0
            continue
        w0, w1, w2 = rel_rotvec9(load9(a, 16 * i, 4), load9(b, 16 * i, 4))
        d = 2.0 * (w0 * w0 + w1 * w1 + w2 * w2)
        for j in range(3):
            t = q[i, 4 * j + 3] - p[i, 4 * j + 3]
            d += t * t
        out[i] = math.sqrt(d)


OPS = {("sphere", "exp"): sphere_exp, ("sphere", "log"): sphere_log,
       ("sphere", "dist"): sphere_dist,
       ("quat", "exp"): sphere_exp, ("quat", "log"): quat_log, ("quat", "dist"): quat_dist,
       ("so3", "exp"): so3_exp, ("so3", "log"): so3_log, ("so3", "dist"): so3_dist,
       ("se3", "exp"): se3_exp, ("se3", "log"): se3_log, ("se3", "dist"): se3_dist}
