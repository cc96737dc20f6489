r"""Closed-form differentials of the exponential and logarithm maps (Jacobi fields).

For the manifolds below, :func:`jacobi` returns an object with the forward
(tangent) derivatives of

* ``exp(p, v)`` with respect to the base point and the tangent vector,
* ``log(p, q)`` with respect to both points,
* ``geodesic(p, q, tau) = exp(p, tau log(p, q))`` (chain rule of the two),

in ambient coordinates: for a direction ``dp`` tangent at ``p`` (and ``dv``, the
ambient derivative of the tangent vector field ``v``), ``exp_jvp`` returns the
ambient derivative ``dq``, tangent at ``q = exp(p, v)``; ``log_jvp`` returns the
ambient derivative of ``v = log(p, q)`` (not tangent in general: the tangent
space moves with ``p``).  ``covariant`` turns the ambient derivative of a
tangent field into its covariant derivative where the metric is not the ambient
one (affine-invariant SPD), so that ``d/de <s, s> = 2 <Ds, s>`` holds with the
manifold's inner product.

Every derivative argument carries one more leading axis than the points (the
directions), so that the values (trigonometric functions, eigen-decompositions)
are computed once for all directions; ``None`` stands for a zero direction.

* ``Sphere(n)`` and ``Quaternions()`` (S^3 with the nearest representative):
  differentiated from ``q = cos|v| p + sinc|v| v`` and
  ``log_p q = theta/sin(theta) (q - <p, q> p)`` (curvature +1).
* ``Hyperbolic(n)``: the same with cosh/sinh and the Minkowski product
  (curvature -1).
* ``SO(3)`` (Frobenius metric, ``exp_X(X hat(w)) = X Exp(w)``, so that the
  Frobenius norm is sqrt(2) times the angle while the maps themselves carry no
  factor): body perturbations and the right/left Jacobians,
  ``d Log(R)[R hat(b)] = J_r^{-1} b``, ``d Exp(w)[dw] = Exp(w) hat(J_r(w) dw)``.
* ``SE3()``: SO(3) on the rotation block, identity on the translation.
* ``SPD(n)`` affine-invariant: ``exp_P(V) = P expm(P^{-1} V)`` differentiated by
  the Daleckii–Krein formula (divided differences of ``exp`` and ``log``) in
  the eigenbasis of the whitened matrix.

Other manifolds get ``None`` and the callers fall back to finite differences.

References
----------
J. Cheeger, D. Ebin, "Comparison theorems in Riemannian geometry" (Jacobi
fields of symmetric spaces); T. D. Barfoot, "State estimation for robotics"
(2017), Section 7.1 (SO(3) Jacobians); R. Bhatia, "Matrix analysis" (1997),
Theorem V.3.3 (Daleckii–Krein).
"""

from __future__ import annotations

import numpy as np

from ..manifolds import SE3, SO, SPD, Hyperbolic, Quaternions, Sphere
from ..manifolds._hyperbolic import _minkowski, _tangent_norm
from ..manifolds._so import _rodrigues, _rotvec_from_matrix
from ..manifolds._spd import _log_divided_difference

__all__ = ["jacobi"]

# Below this argument the coefficient functions use their Taylor polynomials
# (truncation error below theta^6 < 1e-18); above, the closed forms lose at most
# eps / theta^2 relative accuracy in terms that are O(theta^2) themselves.
_SMALL = 1e-3


def _dot(a, b):
    return np.sum(a * b, axis=-1, keepdims=True)


def _series(th, closed, coeffs):
    """``closed(th)`` (evaluated where ``th >= _SMALL``), or the even polynomial."""
    small = th < _SMALL
    ts = np.where(small, 1.0, th)
    with np.errstate(invalid="ignore", divide="ignore"):
        val = closed(ts)
    t2 = th * th
    poly = sum(c * t2 ** k for k, c in enumerate(coeffs))
    return np.where(small, poly, val)


def _or_zero(x):
    """`x`, or 0 for a missing (None) direction."""
    return 0.0 if x is None else x


class _Jacobi:
    """Generic chain rule; subclasses provide ``exp_jvp`` and ``log_jvp``."""

    def __init__(self, M):
        self.M = M

    def geodesic_jvp(self, p, q, tau, dp, dq):
        """``(g, dg)`` for ``g = exp(p, tau log(p, q))``; `tau` broadcasts against the
        batch axes of the points (shaped with trailing ones)."""
        v, dv = self.log_jvp(p, q, dp, dq)
        return self.exp_jvp(p, tau * v, dp, tau * dv)

    def covariant(self, c, dc, s, ds):
        """Covariant derivative of the tangent field ``s`` (ambient derivative ``ds``)."""
        return ds


class _SphereJacobi(_Jacobi):
    sign = 1.0      # curvature

    def _inner(self, a, b):
        return _dot(a, b)

    def _norm(self, p, v):
        return np.sqrt(np.maximum(_dot(v, v), 0.0))

    def _cs(self, th):
        """``cos th``, ``sin th / th``, ``(cos th - sinc th) / th^2``."""
        c = np.cos(th)
        s = np.sinc(th / np.pi)
        c2 = _series(th, lambda x: (np.cos(x) - np.sin(x) / x) / (x * x), (-1 / 3, 1 / 30))
        return c, s, c2

    def _g(self, th):
        """``(sin th - th cos th) / sin^3 th`` (the log's radial coefficient)."""
        return _series(th, lambda x: (np.sin(x) - x * np.cos(x)) / np.sin(x) ** 3,
                       (1 / 3, 2 / 15, 2 / 63))

    def _f(self, th):
        """``th / sin th`` and ``sin th / th``."""
        s = np.sinc(th / np.pi)
        return 1.0 / s, s

    def _project(self, q, dq):
        return dq - _dot(q, dq) * q

    def exp_jvp(self, p, v, dp, dv):
        M = self.M
        q = M.exp(p, v)
        th = self._norm(p, v)
        c, s, c2 = self._cs(th)
        dq = c * _or_zero(dp) + s * _or_zero(dv)
        if dv is not None:
            vd = self._inner(v, dv)
            dq = dq + vd * (-self.sign * s * p + c2 * v)
        return q, self._project(q, dq + 0.0 * q)

    def _log_parts(self, p, q):
        v = self.M.log(p, q)
        th = self._norm(p, v)
        f, s = self._f(th)
        return v, th, f, s * v                        # u = q - <p, q> p  (sin th / th) v

    def log_jvp(self, p, q, dp, dq):
        v, th, f, u = self._log_parts(p, q)
        # c = cos th = <p, q> (sphere) or cosh th = -<p, q>_L (hyperboloid); u = q - c p
        c = self.sign * self._inner(p, q)
        dc = 0.0
        if dp is not None:
            dc = dc + self._inner(dp, q)
        if dq is not None:
            dc = dc + self._inner(p, dq)
        dc = self.sign * dc
        du = _or_zero(dq) - dc * p - c * _or_zero(dp)
        dv = f * du - dc * self._g(th) * u
        return v, dv


class _QuaternionJacobi(_SphereJacobi):
    def log_jvp(self, p, q, dp, dq):
        flip = np.where(_dot(p, q) < 0, -1.0, 1.0)
        return super().log_jvp(p, flip * q, dp, None if dq is None else flip * dq)


class _HyperbolicJacobi(_SphereJacobi):
    sign = -1.0

    def _inner(self, a, b):
        return _minkowski(a, b)[..., None]

    def _norm(self, p, v):
        return _tangent_norm(p, v)[..., None]

    def _cs(self, th):
        c = np.cosh(th)
        s = _series(th, lambda x: np.sinh(x) / x, (1.0, 1 / 6, 1 / 120))
        c2 = _series(th, lambda x: (np.cosh(x) - np.sinh(x) / x) / (x * x), (1 / 3, 1 / 30))
        return c, s, c2

    def _g(self, th):
        """``(th cosh th - sinh th) / sinh^3 th``."""
        return _series(th, lambda x: (x * np.cosh(x) - np.sinh(x)) / np.sinh(x) ** 3,
                       (1 / 3, -2 / 15, 2 / 63))

    def _f(self, th):
        s = _series(th, lambda x: np.sinh(x) / x, (1.0, 1 / 6, 1 / 120))
        return 1.0 / s, s

    def _project(self, q, dq):
        return dq + self._inner(q, dq) * q


# ------------------------------------------------------------------------ SO(3)
def _hat(w):
    z = np.zeros(w.shape[:-1])
    x, y, t = w[..., 0], w[..., 1], w[..., 2]
    return np.stack([np.stack([z, -t, y], -1), np.stack([t, z, -x], -1),
                     np.stack([-y, x, z], -1)], -2)


def _vee(a):
    """Rotation vector of the skew part of 3 x 3 matrices."""
    return 0.5 * np.stack([a[..., 2, 1] - a[..., 1, 2], a[..., 0, 2] - a[..., 2, 0],
                           a[..., 1, 0] - a[..., 0, 1]], axis=-1)


def _angle(w):
    return np.sqrt(np.sum(w * w, axis=-1))[..., None]


def _jr(w, dw):
    r"""``J_r(w) dw = dw - (1 - cos th)/th^2 w x dw + (th - sin th)/th^3 w x (w x dw)``."""
    th = _angle(w)
    a = 0.5 * np.sinc(th / (2 * np.pi)) ** 2
    b = _series(th, lambda x: (x - np.sin(x)) / x ** 3, (1 / 6, -1 / 120, 1 / 5040))
    wx = np.cross(w, dw)
    return dw - a * wx + b * np.cross(w, wx)


def _jr_inv(w, b):
    r"""``J_r(w)^{-1} b = b + w x b / 2 + (1/th^2 - (1 + cos th)/(2 th sin th)) w x (w x b)``."""
    th = _angle(w)
    beta = _series(th, lambda x: 1 / x ** 2 - (1 + np.cos(x)) / (2 * x * np.sin(x)),
                   (1 / 12, 1 / 720, 1 / 30240))
    wb = np.cross(w, b)
    return b + 0.5 * wb + beta * np.cross(w, wb)


def _body(p, dp):
    return None if dp is None else _vee(np.swapaxes(p, -1, -2) @ dp)


class _SO3Jacobi(_Jacobi):
    def exp_jvp(self, p, v, dp, dv):
        w = _vee(np.swapaxes(p, -1, -2) @ v)
        R = _rodrigues(w)
        q = p @ R
        b = 0.0
        if dp is not None:
            a = _body(p, dp)
            b = b + (a[..., None, :] @ R)[..., 0, :]                   # R^T a
        m = 0.0
        if dp is not None:
            m = m + np.swapaxes(dp, -1, -2) @ v
        if dv is not None:
            m = m + np.swapaxes(p, -1, -2) @ dv
        if dp is not None or dv is not None:
            b = b + _jr(w, _vee(m))
        else:
            b = np.zeros_like(w)
        return q, q @ _hat(b)

    def log_jvp(self, p, q, dp, dq):
        z = _rotvec_from_matrix(np.swapaxes(p, -1, -2) @ q)
        v = p @ _hat(z)
        a, b = _body(p, dp), _body(q, dq)
        dz = 0.0
        if b is not None:
            dz = dz + _jr_inv(z, b)
        if a is not None:
            dz = dz - _jr_inv(-z, a)                                   # J_l^{-1}(z) a
        dz = dz + np.zeros_like(z)
        dv = p @ _hat(dz)
        if a is not None:
            dv = dv + p @ (_hat(a) @ _hat(z))
        return v, dv


class _SE3Jacobi(_Jacobi):
    _so3 = _SO3Jacobi(SO(3))

    @staticmethod
    def _split(x):
        return (None, None) if x is None else (x[..., :3, :3], x[..., :3, 3])

    @staticmethod
    def _join(r, t):
        out = np.zeros(np.broadcast_shapes(r.shape[:-2], t.shape[:-1]) + (4, 4))
        out[..., :3, :3] = r
        out[..., :3, 3] = t
        return out

    def exp_jvp(self, p, v, dp, dv):
        (rp, tp), (rv, _) = self._split(p), self._split(v)
        (dr, dt), (dvr, dvt) = self._split(dp), self._split(dv)
        _, drq = self._so3.exp_jvp(rp, rv, dr, dvr)
        q = self.M.exp(p, v)
        return q, self._join(drq, _or_zero(dt) + _or_zero(dvt) + 0.0 * tp)

    def log_jvp(self, p, q, dp, dq):
        (rp, tp), (rq, _) = self._split(p), self._split(q)
        (dr, dt), (dqr, dqt) = self._split(dp), self._split(dq)
        _, dw = self._so3.log_jvp(rp, rq, dr, dqr)
        return self.M.log(p, q), self._join(dw, _or_zero(dqt) - _or_zero(dt) + 0.0 * tp)


# ------------------------------------------------------------------------ SPD
def _mT(a):
    return np.swapaxes(a, -1, -2)


def _sym(a):
    return 0.5 * (a + _mT(a))


def _exp_divided_difference(s):
    """``(e^a - e^b) / (a - b) = e^{(a+b)/2} sinh(x)/x``, ``x = (a - b)/2``."""
    x = 0.5 * (s[..., :, None] - s[..., None, :])
    ax = np.abs(x)
    shc = _series(ax, lambda y: np.sinh(y) / y, (1.0, 1 / 6, 1 / 120))
    return np.exp(0.5 * (s[..., :, None] + s[..., None, :])) * shc


class _SPDJacobi(_Jacobi):
    """Affine-invariant metric: ``exp_P(V) = P expm(P^{-1} V)``, ``log_P(Q) = P logm(P^{-1} Q)``;
    with ``P = G G^T`` and ``G^{-1} X G^{-T} = W diag(s) W^T``, ``K = G W``, every
    derivative is ``K (F o (Ki dX Ki^T) + H o (Ki dP Ki^T)) K^T`` (``Ki = K^{-1}``)."""

    @staticmethod
    def _factor(p):
        lam, u = np.linalg.eigh(_sym(p))
        lam = np.maximum(lam, np.finfo(float).tiny)
        return u * np.sqrt(lam)[..., None, :], _mT(u) / np.sqrt(lam)[..., :, None]

    @staticmethod
    def _eig(gi, x):
        s, w = np.linalg.eigh(_sym(gi @ x @ _mT(gi)))
        return s, w

    def _apply(self, K, Ki, F, H, dx, dp):
        inner = 0.0
        if dx is not None:
            inner = inner + F * (Ki @ dx @ _mT(Ki))
        if dp is not None:
            inner = inner + H * (Ki @ dp @ _mT(Ki))
        inner = inner + np.zeros_like(K)
        return _sym(K @ inner @ _mT(K))

    def exp_jvp(self, p, v, dp, dv):
        g, gi = self._factor(p)
        s, w = self._eig(gi, v)
        K, Ki = g @ w, _mT(w) @ gi
        F = _exp_divided_difference(s)
        H = np.exp(s)[..., None, :] - s[..., None, :] * F
        e = K * np.exp(0.5 * s)[..., None, :]
        return _sym(e @ _mT(e)), self._apply(K, Ki, F, H, dv, dp)

    def log_jvp(self, p, q, dp, dq):
        g, gi = self._factor(p)
        mu, w = self._eig(gi, q)
        mu = np.maximum(mu, np.finfo(float).tiny)
        K, Ki = g @ w, _mT(w) @ gi
        L = _log_divided_difference(mu)
        H = np.log(mu)[..., None, :] - mu[..., None, :] * L
        return self.M.log(p, q), self._apply(K, Ki, L, H, dq, dp)

    def covariant(self, c, dc, s, ds):
        """``Ds = ds - (dc c^{-1} s + s c^{-1} dc) / 2`` (Levi-Civita connection)."""
        if dc is None:
            return ds
        cis = np.linalg.solve(c, s)                                     # c^{-1} s
        a = dc @ cis
        return ds - 0.5 * (a + _mT(a))


def jacobi(M):
    """The closed-form differentials of `M`'s exp and log, or ``None``.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import Sphere
    >>> from manifit.methods._jacobi import jacobi
    >>> S2 = Sphere(2); J = jacobi(S2)
    >>> p, v = np.array([0., 0., 1.]), np.array([0.3, 0., 0.])
    >>> dv = np.array([[0., 1., 0.]])                    # one direction
    >>> q, dq = J.exp_jvp(p, v, None, dv)
    >>> fd = (S2.exp(p, v + 1e-6 * dv[0]) - S2.exp(p, v - 1e-6 * dv[0])) / 2e-6
    >>> bool(np.allclose(dq[0], fd, atol=1e-9))
    True
    """
    kind = type(M)
    if kind is Sphere:
        return _SphereJacobi(M)
    if kind is Quaternions:
        return _QuaternionJacobi(M)
    if kind is Hyperbolic:
        return _HyperbolicJacobi(M)
    if kind is SO and M.n == 3:
        return _SO3Jacobi(M)
    if kind is SE3:
        return _SE3Jacobi(M)
    if kind is SPD and M.metric == "affine":
        return _SPDJacobi(M)
    return None
