r"""numba kernels of the developed lift of the unrolled spline on ``SO(3)`` and
``Sphere(n)``: the chain of references with branch continuation, the frames
transported along it and the developed data, in one sequential sweep per curve
of the batch; and the tangent controls from the Euclidean spline of the
developed data.

They follow :mod:`manifit.methods.blended._chain` and
:mod:`manifit.methods.blended._development` (the NumPy reference):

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

from ._geometry import _OPT, qexp, so3_body_log, sphere_log1

__all__ = []

_SQ2 = math.sqrt(2.0)
_TWO_PI = 2.0 * math.pi


# -------------------------------------------------------------------- SO(3)
_rel_rotvec = so3_body_log      # principal rotation vector of a^T b


@njit(**_OPT)
def _rotate_frame(U, o, x0, x1, x2):
    """U <- R(x) U for the 3 x 3 block of flat U at offset o (R = exp(hat x))."""
    x, y, z, w = qexp(x0, x1, x2)
    x2_, y2, z2, w2 = x * x, y * y, z * z, w * w
    xy, zw, xz, yw, yz, xw = x * y, z * w, x * z, y * w, y * z, x * w
    r00, r01, r02 = x2_ - y2 - z2 + w2, 2.0 * (xy - zw), 2.0 * (xz + yw)
    r10, r11, r12 = 2.0 * (xy + zw), -x2_ + y2 - z2 + w2, 2.0 * (yz - xw)
    r20, r21, r22 = 2.0 * (xz - yw), 2.0 * (yz + xw), -x2_ - y2 + z2 + w2
    for j in range(3):
        a, b, c = U[o + j], U[o + 3 + j], U[o + 6 + j]
        U[o + j] = r00 * a + r01 * b + r02 * c
        U[o + 3 + j] = r10 * a + r11 * b + r12 * c
        U[o + 6 + j] = r20 * a + r21 * b + r22 * c


@njit(**_OPT)
def so3_develop(q, y, h, P, D, U, cont, ratio, dratio):
    """The chain, frames and developed data of SO(3) curves.

    q, y (n1, B, 9) references and data; h (n,) spacings.  Writes P, D (n1, B, 3)
    the developed references and data, U (n1, B, 9) the body frames (row-major
    3 x 3, columns the frame vectors), cont (n, B) the continued edges, ratio
    (n, B) the principal edge lengths over the injectivity radius and dratio
    (n1, B) those of the datum logarithms.
    """
    n1, B = q.shape[0], q.shape[1]
    n = n1 - 1
    qf, yf, Uf = q.reshape(q.size), y.reshape(y.size), U.reshape(U.size)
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
            for j in range(9):
                Uf[on + j] = Uf[oi + j]
            c0 = Uf[oi] * x0 + Uf[oi + 3] * x1 + Uf[oi + 6] * x2
            c1 = Uf[oi + 1] * x0 + Uf[oi + 4] * x1 + Uf[oi + 7] * x2
            c2 = Uf[oi + 2] * x0 + Uf[oi + 5] * x1 + Uf[oi + 8] * x2
            p0 += _SQ2 * c0
            p1 += _SQ2 * c1
            p2 += _SQ2 * c2
            _rotate_frame(Uf, on, -0.5 * x0, -0.5 * x1, -0.5 * x2)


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
@njit(**_OPT)
def sphere_develop(q, y, h, F0, P, D, F, cont, ratio, dratio):
    """The chain, frames and developed data of Sphere(n) curves.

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
            sphere_log1(qf, oi, yf, oi, g, 0, m1, False)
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
            sphere_log1(qf, oi, qf, oi + B * m1, e, 0, m1, False)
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
