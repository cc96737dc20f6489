"""Fused per-time evaluation of the curve classes on the sphere, the quaternions
and SO(3): one loop over the evaluation times, every exp and log of the segment
formula inline, no intermediate arrays.

One kernel per curve family serves the three manifolds through an integer
`kind`: 0 the sphere S^n, 1 the unit quaternions (the sphere log after the
nearest-representative flip), 2 SO(3).  For SO(3) the points are carried as unit
quaternions and the tangent vectors as body rotation vectors ``vee(p^T v)``
(prepared once per curve), so that ``exp_p(v) = p exp(omega)`` is a quaternion
product and ``log_p(q)`` the rotation vector of ``p^{-1} q``; the values leave
the kernel as rotation matrices.  The formulas are those of the NumPy ``_eval``
methods (the reference), operation for operation where the order matters.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit, prange

from . import _geometry as g

__all__ = []

_OPT: dict[str, Any] = dict(cache=True, nogil=True, error_model="numpy")
SPHERE, QUAT, SO3 = 0, 1, 2
_INL: dict[str, Any] = dict(_OPT, inline="always")


# ------------------------------------------------------------ generic maps
# Every array is flat; a point or a vector is addressed by its offset (views per
# point would cost a reference count each).  P: entries of a point (4 for SO(3),
# a quaternion), T: of a tangent vector (3 for SO(3)).
@njit(**_INL)
def _exp(kind, P, p, po, v, vo, out, oo):
    """out = exp_p(v)."""
    if kind == SO3:
        x, y, z, w = g.qexp(v[vo], v[vo + 1], v[vo + 2])
        out[oo], out[oo + 1], out[oo + 2], out[oo + 3] = g.qmul(
            p[po], p[po + 1], p[po + 2], p[po + 3], x, y, z, w)
    else:
        g.sphere_exp1(p, po, v, vo, out, oo, P)


@njit(**_INL)
def _log(kind, P, p, po, q, qo, out, oo):
    """out = log_p(q)."""
    if kind == SO3:
        x, y, z, w = g.qmul(-p[po], -p[po + 1], -p[po + 2], p[po + 3],
                            q[qo], q[qo + 1], q[qo + 2], q[qo + 3])
        out[oo], out[oo + 1], out[oo + 2] = g.qlog(x, y, z, w)
    else:
        g.sphere_log1(p, po, q, qo, out, oo, P, kind == QUAT)


@njit(**_INL)
def _geodesic(kind, P, T, p, po, q, qo, t, tmp, out, oo):
    """out = exp_p(t log_p(q)) (`tmp` a tangent buffer)."""
    _log(kind, P, p, po, q, qo, tmp, 0)
    for c in range(T):
        tmp[c] *= t
    _exp(kind, P, p, po, tmp, 0, out, oo)


@njit(**_INL)
def _emit(kind, P, p, out, oo):
    """Write the point `p` (offset 0) into `out` at `oo` (a matrix for SO(3))."""
    if kind == SO3:
        n = np.sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3])
        g.matrix_of_quat(p[0] / n, p[1] / n, p[2] / n, p[3] / n, out, oo, 3)
    else:
        for c in range(P):
            out[oo + c] = p[c]


@njit(**_INL)
def _bez4(ctrl, o, step, T, b0, b1, b2, b3, a):
    """a = sum_r b_r ctrl[o + r step + c]: a cubic Bezier of 4 tangent vectors."""
    for c in range(T):
        a[c] = (ctrl[o + c] * b0 + ctrl[o + step + c] * b1
                + ctrl[o + 2 * step + c] * b2 + ctrl[o + 3 * step + c] * b3)


# ----------------------------------------------------------------- families
@njit(**_OPT)
def _blend_rows(kind, B, P, T, d, left, right, k, tau, out, i0, i1):
    """Blended spline (and unrolled): L = exp_{d_k}(Bezier(left)), R =
    exp_{d_{k+1}}(Bezier(right)), B = exp_L(w log_L R), w = smoothstep(tau) with tau
    clipped to [0, 1] outside the domain (first segment before, last after).
    d (n+1, B, P), left and right (n, 4, B, T), out (m, B, Q), all flat."""
    Q = 9 if kind == SO3 else P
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
        tc = min(max(t, 0.0), 1.0) if (kk == 0 and t < 0.0) or (kk == n - 1 and t > 1.0) else t
        w = tc * tc * (3.0 - 2.0 * tc)
        for j in range(B):
            _bez4(left, (4 * kk * B + j) * T, B * T, T, b0, b1, b2, b3, a)
            _exp(kind, P, d, (kk * B + j) * P, a, 0, L, 0)
            _bez4(right, (4 * kk * B + j) * T, B * T, T, b0, b1, b2, b3, a)
            _exp(kind, P, d, ((kk + 1) * B + j) * P, a, 0, R, 0)
            _geodesic(kind, P, T, L, 0, R, 0, w, a, X, 0)
            _emit(kind, P, X, out, (i * B + j) * Q)


@njit(**_OPT)
def _bez3(c, o, st, b0, b1, b2, b3):
    """Cubic Bezier of 4 three-vectors at flat offset `o` (stride `st` between them)."""
    return ((c[o] * b0 + c[o + st] * b1 + c[o + 2 * st] * b2 + c[o + 3 * st] * b3),
            (c[o + 1] * b0 + c[o + st + 1] * b1 + c[o + 2 * st + 1] * b2
             + c[o + 3 * st + 1] * b3),
            (c[o + 2] * b0 + c[o + st + 2] * b1 + c[o + 2 * st + 2] * b2
             + c[o + 3 * st + 2] * b3))


@njit(**_OPT)
def _blend_so3_rows(B, d, left, right, k, tau, out, i0, i1):
    """:func:`_blend_rows` for SO(3) on scalars (quaternions, body rotation vectors)."""
    n = left.size // (12 * B)
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        b0, b1, b2, b3 = s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t
        tc = min(max(t, 0.0), 1.0) if (kk == 0 and t < 0.0) or (kk == n - 1 and t > 1.0) else t
        w = tc * tc * (3.0 - 2.0 * tc)
        for j in range(B):
            o = (4 * kk * B + j) * 3
            ax, ay, az = _bez3(left, o, 3 * B, b0, b1, b2, b3)
            ex, ey, ez, ew = g.qexp(ax, ay, az)
            po = (kk * B + j) * 4
            lx, ly, lz, lw = g.qmul(d[po], d[po + 1], d[po + 2], d[po + 3], ex, ey, ez, ew)
            ax, ay, az = _bez3(right, o, 3 * B, b0, b1, b2, b3)
            ex, ey, ez, ew = g.qexp(ax, ay, az)
            po += 4 * B
            rx, ry, rz, rw = g.qmul(d[po], d[po + 1], d[po + 2], d[po + 3], ex, ey, ez, ew)
            ex, ey, ez, ew = g.qmul(-lx, -ly, -lz, lw, rx, ry, rz, rw)
            ax, ay, az = g.qlog(ex, ey, ez, ew)
            ex, ey, ez, ew = g.qexp(w * ax, w * ay, w * az)
            x, y, z, q = g.qmul(lx, ly, lz, lw, ex, ey, ez, ew)
            nq = math.sqrt(x * x + y * y + z * z + q * q)
            g.matrix_of_quat(x / nq, y / nq, z / nq, q / nq, out, (i * B + j) * 9, 3)


@njit(**_OPT)
def _blend_s2_rows(B, d, left, right, k, tau, out, i0, i1):
    """:func:`_blend_rows` for S^2 on scalars."""
    n = left.size // (12 * B)
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        b0, b1, b2, b3 = s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t
        tc = min(max(t, 0.0), 1.0) if (kk == 0 and t < 0.0) or (kk == n - 1 and t > 1.0) else t
        w = tc * tc * (3.0 - 2.0 * tc)
        for j in range(B):
            o = (4 * kk * B + j) * 3
            po = (kk * B + j) * 3
            ax, ay, az = _bez3(left, o, 3 * B, b0, b1, b2, b3)
            lx, ly, lz = g.s2_exp(d[po], d[po + 1], d[po + 2], ax, ay, az)
            ax, ay, az = _bez3(right, o, 3 * B, b0, b1, b2, b3)
            po += 3 * B
            rx, ry, rz = g.s2_exp(d[po], d[po + 1], d[po + 2], ax, ay, az)
            ax, ay, az = g.s2_log(lx, ly, lz, rx, ry, rz)
            oo = (i * B + j) * 3
            out[oo], out[oo + 1], out[oo + 2] = g.s2_exp(lx, ly, lz, w * ax, w * ay, w * az)


@njit(**_OPT)
def _tangent_rows(kind, B, P, T, ref, ctrl, k, tau, out, i0, i1):
    """Single tangent space: exp_ref(Bezier(ctrl)); ref (B, P), ctrl (n, 4, B, T)."""
    Q = 9 if kind == SO3 else P
    a = np.empty(T)
    X = np.empty(P)
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        b0, b1, b2, b3 = s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t
        for j in range(B):
            _bez4(ctrl, (4 * kk * B + j) * T, B * T, T, b0, b1, b2, b3, a)
            _exp(kind, P, ref, j * P, a, 0, X, 0)
            _emit(kind, P, X, out, (i * B + j) * Q)


@njit(**_OPT)
def _bezier_rows(kind, B, P, T, ctrl, k, tau, out, i0, i1):
    """Composite Bezier: De Casteljau by geodesics; ctrl (n, 4, B, P) points."""
    Q = 9 if kind == SO3 else P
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
                    _geodesic(kind, P, T, x, r * P, x, (r + 1) * P, t, a, y, 0)
                    for c in range(P):
                        x[r * P + c] = y[c]
            _emit(kind, P, x, out, (i * B + j) * Q)


@njit(**_OPT)
def _bl2_rows(kind, B, P, T, d, xl, xr, k, tau, out, i0, i1):
    """Bezier-like bl2: quadratic Bezier curves in T_{d_k} and T_{d_{k+1}} (xl, xr
    of shape (n, 3, B, T)), mapped by exp, joined by the geodesic at smoothstep(tau)."""
    Q = 9 if kind == SO3 else P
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
            _exp(kind, P, d, (kk * B + j) * P, a, 0, L, 0)
            for c in range(T):
                a[c] = xr[o + c] * c0 + xr[o + B * T + c] * c1 + xr[o + 2 * B * T + c] * c2
            _exp(kind, P, d, ((kk + 1) * B + j) * P, a, 0, R, 0)
            _geodesic(kind, P, T, L, 0, R, 0, w, a, X, 0)
            _emit(kind, P, X, out, (i * B + j) * Q)


@njit(**_OPT)
def _bl1_rows(kind, B, P, T, d, p, bp, bm, bpp, bmp, k, tau, out, i0, i1):
    """Bezier-like bl1: tangent lines at d_k and d_{k+1} around the geodesic
    b_k^+ -> b_{k+1}^-, then two levels of geodesic averages at smoothstep(tau).
    d (n+1, B, P), p (n+1, B, T), bp, bm (n, B, T), bpp, bmp (n, B, P)."""
    Q = 9 if kind == SO3 else P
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
            _exp(kind, P, d, (kk * B + j) * P, a, 0, x, 0)
            _geodesic(kind, P, T, bpp, (kk * B + j) * P, bmp, (kk * B + j) * P, t, a, x, P)
            for c in range(T):
                a[c] = bm[o + c] + t * (p[o1 + c] - bm[o + c])
            _exp(kind, P, d, ((kk + 1) * B + j) * P, a, 0, x, 2 * P)
            _geodesic(kind, P, T, x, 0, x, P, w, a, y, 0)
            _geodesic(kind, P, T, x, P, x, 2 * P, w, a, y, P)
            _geodesic(kind, P, T, y, 0, y, P, w, a, x, 0)
            _emit(kind, P, x, out, (i * B + j) * Q)


# Serial and parallel drivers: the parallel one splits the times into chunks
# (one buffer set per chunk) and runs the same rows function, so that the
# values agree bit for bit.
@njit(**_OPT)
def blend_serial(kind, B, P, T, d, left, right, k, tau, out):
    _blend_rows(kind, B, P, T, d, left, right, k, tau, out, 0, k.size)


@njit(parallel=True, **_OPT)
def blend_parallel(kind, B, P, T, d, left, right, k, tau, out, chunks):
    m = k.size
    step = (m + chunks - 1) // chunks
    for c in prange(chunks):
        _blend_rows(kind, B, P, T, d, left, right, k, tau, out, c * step,
                    min(m, (c + 1) * step))


# The scalar S^2 and SO(3) blends are separate dispatchers, so that each compiles
# only its own loop.
@njit(**_OPT)
def blend_so3_serial(kind, B, P, T, d, left, right, k, tau, out):
    _blend_so3_rows(B, d, left, right, k, tau, out, 0, k.size)


@njit(parallel=True, **_OPT)
def blend_so3_parallel(kind, B, P, T, d, left, right, k, tau, out, chunks):
    m = k.size
    step = (m + chunks - 1) // chunks
    for c in prange(chunks):
        _blend_so3_rows(B, d, left, right, k, tau, out, c * step, min(m, (c + 1) * step))


@njit(**_OPT)
def blend_s2_serial(kind, B, P, T, d, left, right, k, tau, out):
    _blend_s2_rows(B, d, left, right, k, tau, out, 0, k.size)


@njit(parallel=True, **_OPT)
def blend_s2_parallel(kind, B, P, T, d, left, right, k, tau, out, chunks):
    m = k.size
    step = (m + chunks - 1) // chunks
    for c in prange(chunks):
        _blend_s2_rows(B, d, left, right, k, tau, out, c * step, min(m, (c + 1) * step))


@njit(**_OPT)
def tangent_serial(kind, B, P, T, ref, ctrl, k, tau, out):
    _tangent_rows(kind, B, P, T, ref, ctrl, k, tau, out, 0, k.size)


@njit(**_OPT)
def bezier_serial(kind, B, P, T, ctrl, k, tau, out):
    _bezier_rows(kind, B, P, T, ctrl, k, tau, out, 0, k.size)


@njit(**_OPT)
def bl2_serial(kind, B, P, T, d, xl, xr, k, tau, out):
    _bl2_rows(kind, B, P, T, d, xl, xr, k, tau, out, 0, k.size)


@njit(**_OPT)
def bl1_serial(kind, B, P, T, d, p, bp, bm, bpp, bmp, k, tau, out):
    _bl1_rows(kind, B, P, T, d, p, bp, bm, bpp, bmp, k, tau, out, 0, k.size)


@njit(**_OPT)
def quats_of_matrices(r, out):
    """Unit quaternions (Shepperd) of the flattened 3 x 3 matrices r (N, 9)."""
    for i in range(r.shape[0]):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = g.quat_of_block(r[i], 0, 3)


# ---------------------------------------------------------------- preparation
class Prepared:
    """The arrays of one curve in the kernel's layout, and the kernel to run."""

    def __init__(self, serial, args, parallel=None):
        self.serial, self.args, self.parallel = serial, args, parallel

    def run(self, k, tau, out, nthreads):
        out = out.reshape(-1)
        if nthreads and self.parallel is not None:
            self.parallel(*self.args, k, tau, out, 4 * nthreads)
        else:
            self.serial(*self.args, k, tau, out)


def prepare(curve, kind):
    """A :class:`Prepared` for `curve` on a manifold of kernel `kind`, or None."""
    code = {"sphere": SPHERE, "quat": QUAT, "so3": SO3}[kind]
    B = int(np.prod(curve._batch_shape, dtype=np.int64))
    ps = tuple(curve._manifold.point_shape)

    def pts(a, lead):
        """Points with `lead` leading axes to (..., B, P) (quaternions for SO(3))."""
        a = np.asarray(a, dtype=np.float64)
        shape = a.shape[:lead]
        if code != SO3:
            return np.ascontiguousarray(a.reshape(shape + (B, -1)))
        flat = np.array(a.reshape(-1, 9), dtype=np.float64)
        q = np.empty((flat.shape[0], 4))
        quats_of_matrices(flat, q)
        return q.reshape(shape + (B, 4))

    def vecs(v, base, lead):
        """Tangent vectors at `base` (broadcast) to (..., B, T) (body rotation
        vectors for SO(3))."""
        v = np.asarray(v, dtype=np.float64)
        shape = v.shape[:lead]
        if code != SO3:
            return np.ascontiguousarray(v.reshape(shape + (B, -1)))
        m = np.swapaxes(base, -1, -2) @ v
        w = 0.5 * np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                            m[..., 1, 0] - m[..., 0, 1]], axis=-1)
        return np.ascontiguousarray(w.reshape(shape + (B, 3)))

    P = 4 if code == SO3 else ps[-1]
    T = 3 if code == SO3 else ps[-1]

    def flat(*arrays):
        # copies: writeable (one compiled specialisation) and owned by the kernel
        return (code, B, P, T) + tuple(np.array(a, dtype=np.float64).reshape(-1) for a in arrays)

    method = curve.method
    n = len(curve._t) - 1
    if method in ("blend", "unrolled"):
        d = curve._d
        dk = d[:n, None]
        d1 = d[1:, None]
        args = flat(pts(d, 1), vecs(curve._left, dk, 2), vecs(curve._right, d1, 2))
        if code == SO3:
            prep = Prepared(blend_so3_serial, args, blend_so3_parallel)
        elif P == 3:
            prep = Prepared(blend_s2_serial, args, blend_s2_parallel)
        else:
            prep = Prepared(blend_serial, args, blend_parallel)
    elif method == "tangent":
        ref = curve._ref
        args = flat(pts(ref[None], 1)[0], vecs(curve._ctrl, ref, 2))
        prep = Prepared(tangent_serial, args)
    elif method in ("bezier", "bezier-midpoint"):
        prep = Prepared(bezier_serial, flat(pts(curve._ctrl, 2)))
    elif method == "bl2":
        d = curve._d
        dk, d1 = d[:n], d[1:]
        xl = np.stack([vecs(curve._p[:n], dk, 1), vecs(curve._bplus, dk, 1),
                       vecs(curve._bminus_tr, dk, 1)], axis=1)
        xr = np.stack([vecs(curve._bplus_tr, d1, 1), vecs(curve._bminus, d1, 1),
                       vecs(curve._p[1:], d1, 1)], axis=1)
        prep = Prepared(bl2_serial, flat(pts(d, 1), xl, xr))
    elif method == "bl1":
        d = curve._d
        dk, d1 = d[:n], d[1:]
        p = vecs(curve._p, d, 1)
        args = flat(pts(d, 1), p, vecs(curve._bplus, dk, 1), vecs(curve._bminus, d1, 1),
                pts(curve._bplus_pt, 1), pts(curve._bminus_pt, 1))
        prep = Prepared(bl1_serial, args)
    else:
        return None
    return prep
