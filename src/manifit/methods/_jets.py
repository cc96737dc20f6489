r"""Second-order jets of the exponential, the logarithm and the geodesic: the
exact covariant accelerations (``nu = 2``) of the curve families.

A jet is a triple ``(x, x', x'')`` of a point or a tangent vector and its first
two derivatives along the curve parameter (arrays, or the float ``0.0`` for a
zero derivative).  The jets of the maps are the first-order differentials of
:mod:`manifit.manifolds._jacobi` differentiated once more:

* Spheres, the quaternions (S^3 with the nearest of ``+-q``) and the hyperboloid
  (sign ``sigma = -1``): ``exp_p(v) = C(a) p + S(a) v``, ``a = <v, v>``, with
  ``C' = -sigma S / 2``, ``S' = (C - S) / (2 a)``,
  ``S'' = -(sigma S + 6 S') / (4 a)`` (Taylor polynomials below ``th = 1e-3``),
  so that ``x'' = C'' p + 2 C' p' + C p'' + S'' v + 2 S' v' + S v''``; and
  ``log_p(q) = F(c) u``, ``u = q - c p``, ``c = sigma <p, q>``, ``F' = -G``
  (the ``g`` of ``SphereJacobi``), ``F'' = sigma (F - 3 c G) / sin^2 th``
  (``sinh`` on the hyperboloid).  The first derivative of a point is projected
  on its tangent space (as in ``SphereJacobi``), the covariant acceleration is
  the tangent part of ``x''``.
* ``SO(3)``: rotations as unit quaternions, where ``exp_p(p hat(w)) = p Exp(w)``
  is the S^3 exponential of the tangent vector ``q (w / 2, 0)`` and geodesics
  are great circles to the nearer of ``+-q``; the covariant acceleration of the
  bi-invariant metric is ``R hat(alpha)``, ``alpha = 2 vec(q^-1 q'')`` the body
  angular acceleration.  The bases of ``exp`` are constant (the data points of
  the families).
* ``SE3()``: SO(3) on the rotation block, R^3 on the translation.

:func:`jets2` returns the engine of a manifold's differentials ``M.jacobi()``
(None where there is none: the callers take the central difference of exact
velocities).  The compiled
kernels (:mod:`manifit.kernels._sphere`) compute the same formulas.
"""

from __future__ import annotations

import numpy as np

from ..manifolds import Quaternions
from ..manifolds._hyperbolic import HyperbolicJacobi
from ..manifolds._jacobi import _SMALL, _series
from ..manifolds._quaternion import QuaternionJacobi, matrix_from_quaternion, quaternion_from_matrix
from ..manifolds._se3 import SE3Jacobi
from ..manifolds._so3 import SO3Jacobi, _axial
from ..manifolds._sphere import SphereJacobi

__all__ = ["jets2"]


def _col(a, ndim):
    """Per-time scalars shaped to broadcast against (m, ...) arrays of `ndim` axes."""
    return np.asarray(a, dtype=float).reshape((len(a),) + (1,) * (ndim - 1))


class _SphereJets:
    """Second-order jets of a sphere, the quaternions or the hyperboloid."""

    order = 2

    def __init__(self, J):
        self.J = J
        self.M = J.M
        self.sign = J.sign
        self.flip = isinstance(J, QuaternionJacobi)

    def _dot(self, a, b):
        if np.ndim(a) == 0 or np.ndim(b) == 0:         # a zero derivative
            return 0.0
        return self.J._inner(a, b)

    def point(self, p):
        return (p, 0.0, 0.0)

    def tangent(self, x, dx, ddx):
        return (x, dx, ddx)

    def scalar(self, w, dw, ddw, nb):
        """A scalar jet per time, shaped for points of `nb` batch axes."""
        return tuple(_col(a, 2 + nb) for a in (w, dw, ddw))

    def _exp_coef(self, th):
        """``(cos, sinc, S', S'')`` in ``a = <v, v>`` (see the module)."""
        c, s, c2 = self.J._cs(th)
        sa = 0.5 * c2
        with np.errstate(invalid="ignore", divide="ignore"):
            closed = -(self.sign * s + 6.0 * sa) / (4.0 * th * th)
        saa = np.where(th < _SMALL, 1.0 / 60.0 - self.sign * th * th / 840.0, closed)
        return c, s, sa, saa

    def _fcc(self, th):
        """``F''(c)`` of ``F = th / sin th`` (``sinh`` on the hyperboloid)."""
        g, sign = self.J._g, self.sign
        if sign > 0:
            closed = lambda x: (x / np.sin(x) - 3.0 * np.cos(x) * g(x)) / np.sin(x) ** 2  # noqa: E731
        else:
            closed = lambda x: -(x / np.sinh(x) - 3.0 * np.cosh(x) * g(x)) / np.sinh(x) ** 2  # noqa: E731
        return _series(th, closed, (4 / 15, sign * 6 / 35, 13 / 210))

    def exp(self, p, v):
        """``exp_p(v)`` on jets."""
        (p0, p1, p2), (v0, v1, v2) = p, v
        J, sign = self.J, self.sign
        q = self.M.exp(p0, v0)
        th = J._norm(p0, v0)
        c, s, sa, saa = self._exp_coef(th)
        vd = self._dot(v0, v1)
        # the first derivative as _SphereJacobi.exp_jvp takes it
        dq = c * p1 + s * v1 + vd * (-sign * s * p0 + 2.0 * sa * v0)
        dq = J._project(q, dq + 0.0 * q)
        a1 = 2.0 * vd
        a2 = 2.0 * (self._dot(v1, v1) + self._dot(v0, v2))
        ca, caa = -0.5 * sign * s, -0.5 * sign * sa
        c1, s1 = ca * a1, sa * a1
        c2, s2 = caa * a1 * a1 + ca * a2, saa * a1 * a1 + sa * a2
        ddq = (c2 * p0 + 2.0 * c1 * p1 + c * p2) + (s2 * v0 + 2.0 * s1 * v1 + s * v2)
        return q, dq, ddq + 0.0 * q

    def log(self, p, q):
        """``log_p(q)`` on jets (the nearer of ``+-q`` on the quaternions)."""
        (p0, p1, p2), (q0, q1, q2) = p, q
        J, sign = self.J, self.sign
        if self.flip:
            f = np.where(np.sum(p0 * q0, axis=-1, keepdims=True) < 0, -1.0, 1.0)
            q0, q1, q2 = f * q0, f * q1, f * q2
        v0 = self.M.log(p0, q0)
        th = J._norm(p0, v0)
        f, s = J._f(th)
        g = J._g(th)
        u0 = s * v0
        c = sign * self._dot(p0, q0)
        c1 = sign * (self._dot(p1, q0) + self._dot(p0, q1))
        c2 = sign * (self._dot(p2, q0) + 2.0 * self._dot(p1, q1) + self._dot(p0, q2))
        u1 = q1 - c1 * p0 - c * p1
        v1 = f * u1 - c1 * g * u0
        u2 = q2 - c2 * p0 - 2.0 * c1 * p1 - c * p2
        v2 = f * u2 - 2.0 * g * c1 * u1 + (self._fcc(th) * c1 * c1 - g * c2) * u0
        return v0, v1 + 0.0 * v0, v2 + 0.0 * v0

    def geo(self, a, b, t):
        """``exp_a(t log_a b)`` on jets (`t` a scalar jet)."""
        v0, v1, v2 = self.log(a, b)
        t0, t1, t2 = t
        return self.exp(a, (t0 * v0, t1 * v0 + t0 * v1, t2 * v0 + 2.0 * t1 * v1 + t0 * v2))

    def output(self, x):
        """The value, its velocity and its covariant acceleration (per unit of the
        parameter)."""
        x0, x1, x2 = x
        return x0, x1, self.J._project(x0, x2)


def _qmul(a, b):
    """Hamilton products of scalar-last quaternions (broadcast)."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz],
                    axis=-1)


def _conj(q):
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


def _pure(w):
    """The quaternions ``(w, 0)``."""
    return np.concatenate([w, np.zeros(w.shape[:-1] + (1,))], axis=-1)


def _hat_rows(r, w):
    """``R hat(w)``: row ``i`` is ``R_i x w``."""
    return np.cross(r, w[..., None, :])


class _SO3Jets:
    """Second-order jets of SO(3) through unit quaternions (see the module)."""

    order = 2

    def __init__(self):
        self.S = _SphereJets(QuaternionJacobi(Quaternions()))

    point_shape = (3, 3)

    def point(self, p):
        return (quaternion_from_matrix(p), 0.0, 0.0)

    def tangent(self, x, dx, ddx):
        return (x, dx, ddx)

    def scalar(self, w, dw, ddw, nb):
        return self.S.scalar(w, dw, ddw, nb)

    def exp(self, p, v):
        """``exp_p(v)`` for a constant base `p` (a quaternion jet) and ambient
        tangent jets `v` at its rotation ``R``: the body vectors ``vee(R^T v)``
        mapped to the quaternion tangents ``q (w / 2, 0)``."""
        q = p[0]
        rt = np.swapaxes(matrix_from_quaternion(q), -1, -2)
        vq = tuple(0.5 * _qmul(q, _pure(_axial(rt @ a))) if np.ndim(a) else 0.0 for a in v)
        return self.S.exp(p, vq)

    def geo(self, a, b, t):
        return self.S.geo(a, b, t)

    def output(self, x):
        """Rotation matrices, ``R hat(omega)`` and ``R hat(alpha)``."""
        q, dq, ddq = x
        r = matrix_from_quaternion(q)
        qi = _conj(q)
        omega = 2.0 * _qmul(qi, dq)[..., :3]
        alpha = 2.0 * _qmul(qi, ddq)[..., :3]
        return r, _hat_rows(r, omega), _hat_rows(r, alpha)


class _SE3Jets:
    """SO(3) jets on the rotation block, R^3 jets on the translation."""

    order = 2
    _so3 = _SO3Jets()

    @staticmethod
    def _t(a):
        return a[..., :3, 3] if np.ndim(a) else 0.0

    @staticmethod
    def _r(a):
        return a[..., :3, :3] if np.ndim(a) else 0.0

    def point(self, p):
        return (self._so3.point(p[..., :3, :3]), (p[..., :3, 3], 0.0, 0.0))

    def tangent(self, x, dx, ddx):
        return (x, dx, ddx)

    def scalar(self, w, dw, ddw, nb):
        return self._so3.scalar(w, dw, ddw, nb)

    def exp(self, p, v):
        (rot, tr) = p
        return (self._so3.exp(rot, tuple(self._r(a) for a in v)),
                tuple(a + self._t(b) for a, b in zip(tr, v)))

    def geo(self, a, b, t):
        (ra, ta), (rb, tb) = a, b
        t0, t1, t2 = t
        d0, d1, d2 = tb[0] - ta[0], tb[1] - ta[1], tb[2] - ta[2]
        tr = (ta[0] + t0 * d0, ta[1] + t1 * d0 + t0 * d1,
              ta[2] + t2 * d0 + 2.0 * t1 * d1 + t0 * d2)
        return (self._so3.geo(ra, rb, t), tr)

    def output(self, x):
        (rot, tr) = x
        r = self._so3.output(rot)
        out = []
        for j, (rj, tj) in enumerate(zip(r, tr)):
            a = np.zeros(rj.shape[:-2] + (4, 4))
            a[..., :3, :3] = rj
            a[..., :3, 3] = tj
            if j == 0:
                a[..., 3, 3] = 1.0
            out.append(a)
        return tuple(out)


def jets2(J):
    """The second-order engine of the differentials `J` (``M.jacobi()``, its
    exact class), or None (affine SPD)."""
    kind = type(J)
    if kind in (SphereJacobi, QuaternionJacobi, HyperbolicJacobi):
        return _SphereJets(J)
    if kind is SO3Jacobi:
        return _SO3Jets()
    if kind is SE3Jacobi:
        return _SE3Jets()
    return None
