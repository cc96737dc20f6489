"""numba kernels of the parallel transport of the sphere, SO(3) (quaternions
inside), the unit quaternions and SE(3), in closed form (the NumPy reference:
the ``transport`` of each manifold in ``manifit.manifolds``).  Arrays are as in
:mod:`manifit.kernels._geometry`: rows of 2-d float64 arrays, read through flat
views.
"""

from __future__ import annotations

import math

from numba import njit

from ._geometry import _CUT, _HELPER, _INL, _OPT, _sphere_angle, load9, mm9, mtm9, qexp, rel_rotvec9, \
    rot9, store9

__all__ = []


@njit(**_HELPER)
def so3_transport9(p, q, v):
    """p E (p^T v) E with E = exp(hat(x) / 2), x the rotation vector of log_p(q)
    (the closed form of ``SO(n).transport``), of 9-tuples."""
    w0, w1, w2 = rel_rotvec9(p, q)
    x, y, z, w = qexp(0.5 * w0, 0.5 * w1, 0.5 * w2)
    E = rot9(x, y, z, w)
    return mm9(p, mm9(mm9(E, mtm9(p, v)), E))


@njit(**_INL)
def sphere_transport1(p, q, v, out, o, n, flip):
    """Transport of v from p to q along the great circle of ``log_p(q)`` (its
    antipodal choice included): the rotation of the plane (p, u), u the unit
    direction of the log, by the angle; of the quaternions when `flip` (q
    replaced by -q where <p, q> < 0, the result by its negative there)."""
    sgn, pd, theta, nd = _sphere_angle(p, o, q, o, n, flip)
    nu = 0.0
    for i in range(n):
        u = (sgn * q[o + i] - p[o + i]) - pd * p[o + i]
        nu += u * u
    nu = math.sqrt(nu)
    pu = 0.0
    if nu < nd / 16.0:
        # near the antipode: a second Gram-Schmidt step (the log's, Sphere.log)
        for i in range(n):
            pu += p[o + i] * ((sgn * q[o + i] - p[o + i]) - pd * p[o + i])
        nu = 0.0
        for i in range(n):
            u = ((sgn * q[o + i] - p[o + i]) - pd * p[o + i]) - pu * p[o + i]
            nu += u * u
        nu = math.sqrt(nu)
    anti = nu <= _CUT and theta > 0.5 * math.pi
    j = 0
    pe = 0.0
    if anti:
        for i in range(1, n):
            if abs(p[o + i]) < abs(p[o + j]):
                j = i
        pe = p[o + j]
        nu = 0.0
        for i in range(n):
            u = (1.0 if i == j else 0.0) - pe * p[o + i]
            nu += u * u
        nu = math.sqrt(nu)
    if nu == 0.0:
        for i in range(n):
            out[o + i] = sgn * v[o + i]
        return
    vu = 0.0
    vp = 0.0
    for i in range(n):
        if anti:
            u = (1.0 if i == j else 0.0) - pe * p[o + i]
        else:
            u = ((sgn * q[o + i] - p[o + i]) - pd * p[o + i]) - pu * p[o + i]
        vu += v[o + i] * u
        vp += v[o + i] * p[o + i]
    vu /= nu
    c1 = math.cos(theta) - 1.0
    sn = math.sin(theta)
    for i in range(n):
        if anti:
            u = ((1.0 if i == j else 0.0) - pe * p[o + i]) / nu
        else:
            u = (((sgn * q[o + i] - p[o + i]) - pd * p[o + i]) - pu * p[o + i]) / nu
        pi_ = p[o + i]
        out[o + i] = sgn * (v[o + i] + vu * (c1 * u - sn * pi_) + vp * (c1 * pi_ + sn * u))


@njit(**_INL)
def so3_transport1(p, q, v, out, o, st):
    """The transport of v from p to q on the 3 x 3 blocks at offset `o`."""
    store9(out, o, st, so3_transport9(load9(p, o, st), load9(q, o, st), load9(v, o, st)))


@njit(**_OPT)
def _sphere_transport(p, q, v, out, flip):
    n = p.shape[1]
    a, b, c, o = p.reshape(p.size), q.reshape(q.size), v.reshape(v.size), out.reshape(out.size)
    for i in range(p.shape[0]):
        sphere_transport1(a, b, c, o, i * n, n, flip)


def sphere_transport(p, q, v, out):
    _sphere_transport(p, q, v, out, False)


def quat_transport(p, q, v, out):
    _sphere_transport(p, q, v, out, True)


@njit(**_OPT)
def so3_transport(p, q, v, out):
    a, b, c, o = p.reshape(p.size), q.reshape(q.size), v.reshape(v.size), out.reshape(out.size)
    for i in range(p.shape[0]):
        so3_transport1(a, b, c, o, 9 * i, 3)


@njit(**_OPT)
def se3_transport(p, q, v, out):
    """The rotation block as SO(3), the translation column kept, bottom row 0."""
    a, b, c, o = p.reshape(p.size), q.reshape(q.size), v.reshape(v.size), out.reshape(out.size)
    for i in range(p.shape[0]):
        so3_transport1(a, b, c, o, 16 * i, 4)
        for j in range(3):
            out[i, 4 * j + 3] = v[i, 4 * j + 3]
        for j in range(12, 16):
            out[i, j] = 0.0


TRANSPORT = {"sphere": sphere_transport, "quat": quat_transport, "so3": so3_transport,
             "se3": se3_transport}
