"""SO(3) carried as unit quaternions (scalar last): the scalar primitives of the
compiled kernels for ``SO(3)``.

A point is a unit quaternion ``(x, y, z, w)`` (4-tuple), a tangent vector at
``p`` its body rotation vector ``omega = vee(p^T v)`` (3-tuple), so that

* ``exp(p, omega) = p Exp(omega)``, a quaternion product with SciPy's
  ``Rotation.from_rotvec`` (:func:`manifit.kernels._geometry.qexp`);
* ``log(p, q)`` is the principal rotation vector of ``p^-1 q`` (the canonical
  sign of :func:`manifit.kernels._geometry.qlog`);
* ``geo(p, q, t) = p (p^-1 q)^t``, the great circle of S^3 from ``p`` to the
  nearer of ``+-q``.

Jets (orders 1 and 2) are those of the unit sphere of R^4 with the nearer
representative (:mod:`manifit.kernels._sphere`, `flip` 1.0), where ``exp_p(omega)``
is the sphere's exponential of the tangent vector ``p (omega / 2, 0)``
(:func:`tangent`); :func:`rates` turns the jet of a point into the body angular
velocity ``omega = 2 vec(q^-1 q')`` and acceleration ``2 vec(q^-1 q'')`` (the
covariant acceleration of the bi-invariant metric is ``R hat(d omega / ds)``).
"""

from __future__ import annotations

import math

from numba import njit

from . import _geometry as g
from ._jit import HELPER

__all__: list[str] = []


@njit(**HELPER)
def exp(p, w):
    """``p Exp(w)``."""
    ex, ey, ez, ew = g.qexp(w[0], w[1], w[2])
    return g.qmul(p[0], p[1], p[2], p[3], ex, ey, ez, ew)


@njit(**HELPER)
def log(p, q):
    """The body rotation vector of ``log_p(q)``: the principal rotation vector of
    ``p^-1 q``."""
    x, y, z, w = g.qmul(-p[0], -p[1], -p[2], p[3], q[0], q[1], q[2], q[3])
    return g.qlog(x, y, z, w)


@njit(**HELPER)
def geo(p, q, t):
    """``exp_p(t log_p(q)) = p r``, ``r`` the rotation of :func:`log` scaled by `t`,
    by the half angle ``t atan2(|e_v|, e_w) |e|`` (``e = p^-1 q``, canonical sign)."""
    px, py, pz, pw = p
    x, y, z, w = g.qmul(-px, -py, -pz, pw, q[0], q[1], q[2], q[3])
    first = x if x != 0.0 else (y if y != 0.0 else z)
    if w < 0.0 or (w == 0.0 and first < 0.0):
        x, y, z, w = -x, -y, -z, -w
    nv = math.sqrt(x * x + y * y + z * z)
    if nv == 0.0:
        return p
    b = t * math.atan2(nv, w) * math.sqrt(nv * nv + w * w)
    f = math.sin(b) / nv
    return g.qmul(px, py, pz, pw, f * x, f * y, f * z, math.cos(b))


@njit(**HELPER)
def matrix(q):
    """The rotation matrix (row by row) of the quaternion `q`, normalised first."""
    x, y, z, w = q
    nq = math.sqrt(x * x + y * y + z * z + w * w)
    return g.rot9(x / nq, y / nq, z / nq, w / nq)


@njit(**HELPER)
def tangent(p, w):
    """The sphere tangent vector ``p (w / 2, 0)`` at the quaternion `p` of the
    body rotation vector `w`."""
    return g.qmul(p[0], p[1], p[2], p[3], 0.5 * w[0], 0.5 * w[1], 0.5 * w[2], 0.0)


@njit(**HELPER)
def rates(q, dq):
    """``2 vec(q^-1 dq)``: the body angular velocity of a unit quaternion `q`
    moving at `dq` (the angular acceleration for the second derivative)."""
    x, y, z, _ = g.qmul(-q[0], -q[1], -q[2], q[3], dq[0], dq[1], dq[2], dq[3])
    return 2.0 * x, 2.0 * y, 2.0 * z


@njit(**HELPER)
def hat_rows(m, w):
    """``R hat(w)`` row by row (row i is ``R_i x w``) of the 9-tuple `m`."""
    return (m[1] * w[2] - m[2] * w[1], m[2] * w[0] - m[0] * w[2], m[0] * w[1] - m[1] * w[0],
            m[4] * w[2] - m[5] * w[1], m[5] * w[0] - m[3] * w[2], m[3] * w[1] - m[4] * w[0],
            m[7] * w[2] - m[8] * w[1], m[8] * w[0] - m[6] * w[2], m[6] * w[1] - m[7] * w[0])
