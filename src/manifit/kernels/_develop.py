r"""numba kernels of the developed lift of the unrolled spline on ``SO(3)`` and
``Sphere(n)``: the chain of references with branch continuation, the frames
transported along it and the developed data, in one sequential sweep per curve
of the batch; and the tangent controls from the Euclidean spline of the
developed data.

They follow :mod:`manifit.methods._chain`,
:mod:`manifit.methods._development` and
:mod:`manifit.methods.blended._developed_lift` (the NumPy reference):

* ``SO(3)``: a tangent vector at ``q`` is ``q hat(w)`` (body coordinates ``w``);
  the transport along ``q -> q exp(hat(x))`` maps ``w`` to ``R(-x/2) w``, so the
  frames are kept as 3 x 3 rotations ``U_i`` of body vectors (columns ``e3, -e2,
  e1`` at ``q_0``: the NumPy frames ``q (E_ba - E_ab) / sqrt 2``), and the frame
  coordinates of ``q hat(w)`` are ``sqrt 2 U_i^T w``.
* ``Sphere(n)``: the frame vectors (the Householder frame at ``q_0``) are carried
  by the rotation of the plane of the edge that maps ``q_i`` to ``q_{i+1}``; it
  is the same rotation for the continued branch (the other way round the same
  great circle).

Branch continuation is the rule of ``_chain``: for ``i >= 1`` the other way
round the closed geodesic, ``e' = e (1 - 2 pi / |x|)`` (``|x|`` the rotation
angle, or the sphere's arc), is taken when it lowers the discrete acceleration;
on these spaces ``e'`` reaches ``q_{i+1}`` exactly, so the reach test always
passes, and its reverse edge is ``(1 - 2 pi / |x|)`` times the principal one.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._arrays import writable
from ._geometry import _HELPER, _OPT, qexp, s2_log, so3_body_log, sphere_log1

__all__ = []

_SQ2 = math.sqrt(2.0)
_TWO_PI = 2.0 * math.pi


# -------------------------------------------------------------------- SO(3)
_rel_rotvec = so3_body_log      # principal rotation vector of a^T b


def so3_develop(q, y, h, P, D, U, cont, ratio, dratio):
    """The chain, frames and developed data of SO(3) curves.

    q, y (n1, B, 9) references and data; h (n,) spacings.  Writes P, D (n1, B, 3)
    the developed references and data, U (n1, B, 9) the body frames (row-major
    3 x 3, columns the frame vectors), cont (n, B) the continued edges, ratio
    (n, B) the principal edge lengths over the injectivity radius and dratio
    (n1, B) those of the datum logarithms.  q, y and U C-contiguous: the kernel
    reads them through flat views (made here, not in the kernel, where each
    reshape costs compile time).
    """
    _so3_develop(writable(q).reshape(-1), writable(y).reshape(-1), writable(h), P, D,
                 U.reshape(-1), cont, ratio, dratio)


@njit(**_OPT)
def _so3_develop(qf, yf, h, P, D, Uf, cont, ratio, dratio):
    """:func:`so3_develop` on the flat views qf, yf, Uf."""
    n1, B = P.shape[0], P.shape[1]
    n = n1 - 1
    for b in range(B):
        o = 9 * b
        for k in range(9):
            Uf[o + k] = 0.0
        Uf[o + 2] = 1.0      # column 0: e3
        Uf[o + 4] = -1.0     # column 1: -e2
        Uf[o + 6] = 1.0      # column 2: e1
        p0 = p1 = p2 = 0.0   # P_i
        v0 = v1 = v2 = 0.0   # previous chosen edge / h (body, at the current point)
        for i in range(n1):
            oi = (i * B + b) * 9
            d0, d1, d2 = _rel_rotvec(qf, oi, yf, oi)
            dratio[i, b] = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) / math.pi
            P[i, b, 0], P[i, b, 1], P[i, b, 2] = p0, p1, p2
            for j in range(3):
                D[i, b, j] = P[i, b, j] + _SQ2 * (Uf[oi + j] * d0 + Uf[oi + 3 + j] * d1
                                                  + Uf[oi + 6 + j] * d2)
            if i == n:
                break
            x0, x1, x2 = _rel_rotvec(qf, oi, qf, oi + 9 * B)
            a = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
            ratio[i, b] = a / math.pi
            c = False
            if i >= 1 and a > 0.0:
                s = 1.0 - _TWO_PI / a
                hi = h[i]
                ap = (x0 / hi - v0) ** 2 + (x1 / hi - v1) ** 2 + (x2 / hi - v2) ** 2
                aa = (s * x0 / hi - v0) ** 2 + (s * x1 / hi - v1) ** 2 + (s * x2 / hi - v2) ** 2
                if math.sqrt(aa) < math.sqrt(ap):
                    c = True
                    x0, x1, x2 = s * x0, s * x1, s * x2
            cont[i, b] = c
            hi = h[i]
            v0, v1, v2 = x0 / hi, x1 / hi, x2 / hi
            # the edge's frame coordinates (the same before and after transport)
            on = oi + 9 * B
            c0 = Uf[oi] * x0 + Uf[oi + 3] * x1 + Uf[oi + 6] * x2
            c1 = Uf[oi + 1] * x0 + Uf[oi + 4] * x1 + Uf[oi + 7] * x2
            c2 = Uf[oi + 2] * x0 + Uf[oi + 5] * x1 + Uf[oi + 8] * x2
            p0 += _SQ2 * c0
            p1 += _SQ2 * c1
            p2 += _SQ2 * c2
            # U_{i+1} = R(-x/2) U_i (R = exp(hat x), the matrix of its quaternion)
            x, y_, z, w = qexp(-0.5 * x0, -0.5 * x1, -0.5 * x2)
            xx, yy, zz, ww = x * x, y_ * y_, z * z, w * w
            xy, zw, xz, yw, yz, xw = x * y_, z * w, x * z, y_ * w, y_ * z, x * w
            r00, r01, r02 = xx - yy - zz + ww, 2.0 * (xy - zw), 2.0 * (xz + yw)
            r10, r11, r12 = 2.0 * (xy + zw), -xx + yy - zz + ww, 2.0 * (yz - xw)
            r20, r21, r22 = 2.0 * (xz - yw), 2.0 * (yz + xw), -xx - yy + zz + ww
            for j in range(3):
                f0, f1, f2 = Uf[oi + j], Uf[oi + 3 + j], Uf[oi + 6 + j]
                Uf[on + j] = r00 * f0 + r01 * f1 + r02 * f2
                Uf[on + 3 + j] = r10 * f0 + r11 * f1 + r12 * f2
                Uf[on + 6 + j] = r20 * f0 + r21 * f1 + r22 * f2


@njit(**_OPT)
def so3_controls(q, U, P, X, rows, valid, T):
    """T[i, r] = q_i hat(U_i (X[rows[i, r]] - P_i) / sqrt 2) where valid, else 0.

    q, U (n1, B, 9); P (n1, B, 3); X (m, B, 3); rows, valid (n1, 6); T (n1, 6, B, 9).
    """
    n1, B = q.shape[0], q.shape[1]
    m = X.shape[0]
    for i in range(n1):
        for r in range(6):
            if not valid[i, r]:
                for b in range(B):
                    for k in range(9):
                        T[i, r, b, k] = 0.0
                continue
            R = min(max(rows[i, r], 0), m - 1)
            for b in range(B):
                c0 = (X[R, b, 0] - P[i, b, 0]) / _SQ2
                c1 = (X[R, b, 1] - P[i, b, 1]) / _SQ2
                c2 = (X[R, b, 2] - P[i, b, 2]) / _SQ2
                w0 = U[i, b, 0] * c0 + U[i, b, 1] * c1 + U[i, b, 2] * c2
                w1 = U[i, b, 3] * c0 + U[i, b, 4] * c1 + U[i, b, 5] * c2
                w2 = U[i, b, 6] * c0 + U[i, b, 7] * c1 + U[i, b, 8] * c2
                for k in range(3):
                    a, bb, cc = q[i, b, 3 * k], q[i, b, 3 * k + 1], q[i, b, 3 * k + 2]
                    T[i, r, b, 3 * k] = bb * w2 - cc * w1
                    T[i, r, b, 3 * k + 1] = cc * w0 - a * w2
                    T[i, r, b, 3 * k + 2] = a * w1 - bb * w0


# ------------------------------------------------------------------ spheres
def sphere_develop(q, y, h, F0, P, D, F, cont, ratio, dratio):
    """The chain, frames and developed data of Sphere(n) curves.

    q, y (n1, B, m1); h (n,); F0 (B, d, m1) the frames at q_0.  Writes P, D
    (n1, B, d), F (n1, B, d, m1) the transported frames, cont, ratio (n, B),
    dratio (n1, B).  S^2 has its own kernel on scalars (the same operations
    in the same order), so that it compiles neither the loops over n nor the
    logarithm of every n.
    """
    fn = _s2_develop if q.shape[2] == 3 else _sphere_develop
    fn(writable(q), writable(y), writable(h), writable(F0), P, D, F, cont, ratio, dratio)


@njit(**_OPT)
def _s2_develop(q, y, h, F0, P, D, F, cont, ratio, dratio):
    """:func:`sphere_develop` on S^2: the two frame vectors (a, c) and the
    previous chosen edge over its spacing (v) are kept in scalars."""
    n1, B = q.shape[0], q.shape[1]
    n = n1 - 1
    for b in range(B):
        a0, a1, a2 = F0[b, 0, 0], F0[b, 0, 1], F0[b, 0, 2]
        c0, c1, c2 = F0[b, 1, 0], F0[b, 1, 1], F0[b, 1, 2]
        p0 = p1 = 0.0
        v0 = v1 = v2 = 0.0
        for i in range(n1):
            F[i, b, 0, 0], F[i, b, 0, 1], F[i, b, 0, 2] = a0, a1, a2
            F[i, b, 1, 0], F[i, b, 1, 1], F[i, b, 1, 2] = c0, c1, c2
            P[i, b, 0], P[i, b, 1] = p0, p1
            x0, x1, x2 = q[i, b, 0], q[i, b, 1], q[i, b, 2]
            g0, g1, g2 = s2_log(x0, x1, x2, y[i, b, 0], y[i, b, 1], y[i, b, 2])
            dratio[i, b] = math.sqrt(0.0 + g0 * g0 + g1 * g1 + g2 * g2) / math.pi
            D[i, b, 0] = p0 + (0.0 + a0 * g0 + a1 * g1 + a2 * g2)
            D[i, b, 1] = p1 + (0.0 + c0 * g0 + c1 * g1 + c2 * g2)
            if i == n:
                break
            e0, e1, e2 = s2_log(x0, x1, x2, q[i + 1, b, 0], q[i + 1, b, 1], q[i + 1, b, 2])
            th = math.sqrt(0.0 + e0 * e0 + e1 * e1 + e2 * e2)
            ratio[i, b] = th / math.pi
            hi = h[i]
            c = False
            if i >= 1 and th > 0.0:
                s = 1.0 - _TWO_PI / th
                ap = 0.0 + (e0 / hi - v0) ** 2 + (e1 / hi - v1) ** 2 + (e2 / hi - v2) ** 2
                aa = (0.0 + (s * e0 / hi - v0) ** 2 + (s * e1 / hi - v1) ** 2
                      + (s * e2 / hi - v2) ** 2)
                c = math.sqrt(aa) < math.sqrt(ap)
            scale = 1.0 - _TWO_PI / th if c else 1.0
            cont[i, b] = c
            ea = 0.0 + a0 * e0 + a1 * e1 + a2 * e2
            ec = 0.0 + c0 * e0 + c1 * e1 + c2 * e2
            p0 = p0 + scale * ea
            p1 = p1 + scale * ec
            # rotation of the plane (q_i, u), u = e / th, by the angle th
            ct, st = math.cos(th), math.sin(th)
            u0 = u1 = u2 = 0.0
            if th > 0.0:
                ea /= th
                ec /= th
                u0, u1, u2 = e0 / th, e1 / th, e2 / th
            else:
                ea = ec = 0.0
            pa = 0.0 + a0 * x0 + a1 * x1 + a2 * x2
            pc = 0.0 + c0 * x0 + c1 * x1 + c2 * x2
            cm = ct - 1.0
            r0, r1, r2 = cm * u0 - st * x0, cm * u1 - st * x1, cm * u2 - st * x2
            s0, s1, s2 = cm * x0 + st * u0, cm * x1 + st * u1, cm * x2 + st * u2
            a0, a1, a2 = a0 + ea * r0 + pa * s0, a1 + ea * r1 + pa * s1, a2 + ea * r2 + pa * s2
            c0, c1, c2 = c0 + ec * r0 + pc * s0, c1 + ec * r1 + pc * s1, c2 + ec * r2 + pc * s2
            # the transported chosen edge over h: -ebar / h = scale PT(e) / h
            tst = th * st
            v0 = scale * (ct * e0 - tst * x0) / hi
            v1 = scale * (ct * e1 - tst * x1) / hi
            v2 = scale * (ct * e2 - tst * x2) / hi


@njit(**_HELPER)
def _log_into(p, po, q, qo, out, n):
    """log_p(q) of Sphere(n - 1) into out[0:n] (flat p, q at offsets po, qo)."""
    sphere_log1(p, po, q, qo, out, 0, n, False)


# ------------------------------------------------------------------ spheres
@njit(**_OPT)
def _sphere_develop(q, y, h, F0, P, D, F, cont, ratio, dratio):
    """:func:`sphere_develop` for any n (the logarithms by :func:`_log_into`).

    q, y (n1, B, m1); h (n,); F0 (B, d, m1) the frames at q_0.  Writes P, D
    (n1, B, d), F (n1, B, d, m1) the transported frames, cont, ratio (n, B),
    dratio (n1, B).
    """
    n1, B, m1 = q.shape[0], q.shape[1], q.shape[2]
    e = np.empty(m1)        # the edge
    g = np.empty(m1)        # the datum's logarithm
    v = np.zeros(m1)        # the previous chosen edge over its spacing, at q_i
    d = F0.shape[1]
    n = n1 - 1
    qf, yf = q.reshape(q.size), y.reshape(y.size)
    for b in range(B):
        for j in range(d):
            for k in range(m1):
                F[0, b, j, k] = F0[b, j, k]
        for j in range(d):
            P[0, b, j] = 0.0
        for i in range(n1):
            oi = (i * B + b) * m1
            _log_into(qf, oi, yf, oi, g, m1)
            nd = 0.0
            for k in range(m1):
                nd += g[k] * g[k]
            dratio[i, b] = math.sqrt(nd) / math.pi
            for j in range(d):
                acc = 0.0
                for k in range(m1):
                    acc += F[i, b, j, k] * g[k]
                D[i, b, j] = P[i, b, j] + acc
            if i == n:
                break
            _log_into(qf, oi, qf, oi + B * m1, e, m1)
            th = 0.0
            for k in range(m1):
                th += e[k] * e[k]
            th = math.sqrt(th)
            ratio[i, b] = th / math.pi
            c = False
            if i >= 1 and th > 0.0:
                s = 1.0 - _TWO_PI / th
                hi = h[i]
                ap = 0.0
                aa = 0.0
                for k in range(m1):
                    ap += (e[k] / hi - v[k]) ** 2
                    aa += (s * e[k] / hi - v[k]) ** 2
                if math.sqrt(aa) < math.sqrt(ap):
                    c = True
            scale = 1.0 - _TWO_PI / th if c else 1.0
            cont[i, b] = c
            for j in range(d):
                acc = 0.0
                for k in range(m1):
                    acc += F[i, b, j, k] * e[k]
                P[i + 1, b, j] = P[i, b, j] + scale * acc
            # rotation of the plane (q_i, u), u = e / th, by the angle th
            ct, st = math.cos(th), math.sin(th)
            hi = h[i]
            for j in range(d):
                vu = 0.0
                vp = 0.0
                for k in range(m1):
                    if th > 0.0:
                        vu += F[i, b, j, k] * e[k]
                    vp += F[i, b, j, k] * qf[oi + k]
                if th > 0.0:
                    vu /= th
                for k in range(m1):
                    u = e[k] / th if th > 0.0 else 0.0
                    p = qf[oi + k]
                    F[i + 1, b, j, k] = (F[i, b, j, k] + vu * ((ct - 1.0) * u - st * p)
                                         + vp * ((ct - 1.0) * p + st * u))
            # the transported chosen edge over h: -ebar / h = scale PT(e) / h
            for k in range(m1):
                p = qf[oi + k]
                v[k] = scale * (ct * e[k] - th * st * p) / hi


@njit(**_OPT)
def sphere_controls(F, P, X, rows, valid, T):
    """T[i, r] = sum_j (X[rows[i, r]] - P_i)_j F_i[j] where valid, else 0.

    F (n1, B, d, m1); P (n1, B, d); X (m, B, d); rows, valid (n1, 6); T (n1, 6, B, m1).
    """
    n1, B, d, m1 = F.shape[0], F.shape[1], F.shape[2], F.shape[3]
    m = X.shape[0]
    for i in range(n1):
        for r in range(6):
            for b in range(B):
                for k in range(m1):
                    T[i, r, b, k] = 0.0
            if not valid[i, r]:
                continue
            R = min(max(rows[i, r], 0), m - 1)
            for b in range(B):
                for j in range(d):
                    c = X[R, b, j] - P[i, b, j]
                    for k in range(m1):
                        T[i, r, b, k] += c * F[i, b, j, k]
