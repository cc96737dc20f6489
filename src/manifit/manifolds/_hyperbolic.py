"""Hyperbolic space H^n in the hyperboloid model."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._base import Manifold, _check_int, _size_tuple
from ._jacobi import _series
from ._linalg import _finite_or_zero, _require_point_shape
from ._sphere import SphereJacobi

__all__ = ["Hyperbolic"]


def _minkowski(x, y):
    """``-x0 y0 + sum_i xi yi`` over the last axis."""
    return np.sum(x[..., 1:] * y[..., 1:], axis=-1) - x[..., 0] * y[..., 0]


def _tangent_norm(p, u):
    """``|u|_L`` for `u` tangent at `p`, from the spatial parts only.

    With ``u0 = ps.us / p0`` (tangency) and ``|ps|^2 = p0^2 - 1``,
    ``<u, u>_L = |us - (a / |ps|^2) ps|^2 + a^2 / (|ps|^2 p0^2)``, ``a = ps.us``:
    a sum of squares, free of the cancellation in ``|us|^2 - u0^2`` that costs
    ``eps * p0^2`` far from the origin.
    """
    ps, p0, us = p[..., 1:], p[..., 0], u[..., 1:]
    n2 = np.sum(ps * ps, axis=-1)
    a = np.sum(ps * us, axis=-1)
    ok = n2 > 0
    n2s = np.where(ok, n2, 1.0)
    perp = us - np.where(ok, a / n2s, 0.0)[..., None] * ps
    sq = np.sum(perp * perp, axis=-1) + np.where(ok, (a / p0) ** 2 / n2s, 0.0)
    return np.sqrt(sq)


def _sinhc(r):
    """``sinh(r) / r`` (1 at 0): Taylor polynomial below 1e-3, where its
    truncation error ``r^6 / 5040`` is below 1e-22."""
    small = r < 1e-3
    rs = np.where(small, 1.0, r)
    r2 = r * r
    return np.where(small, 1.0 + r2 / 6.0 * (1.0 + r2 / 20.0), np.sinh(rs) / rs)


class Hyperbolic(Manifold):
    r"""Hyperbolic space :math:`H^n` as the upper sheet of the hyperboloid.

    Points are ``(n + 1,)`` arrays ``x`` with :math:`\langle x, x\rangle_L = -1`
    and ``x0 > 0``, where
    :math:`\langle x, y\rangle_L = -x_0 y_0 + \sum_{i \ge 1} x_i y_i` is the
    Minkowski product; tangent vectors at ``p`` are the ``v`` with
    :math:`\langle p, v\rangle_L = 0`, and the metric is the Minkowski product
    restricted to them (positive definite there).

    Parameters
    ----------
    n : int
        Dimension (n >= 1).

    Notes
    -----
    * ``exp_p(v) = cosh(r) p + (sinh(r) / r) v`` with ``r = |v|_L``; ``sinh(r)/r``
      uses a Taylor branch below ``r = 1e-3``; ``r`` is evaluated stably as in
      ``log`` (below).  The result is put back on the
      hyperboloid by recomputing ``x0 = sqrt(1 + |x_{1:}|^2)`` from the spatial
      part, which is exact to rounding even far from the origin (where the
      residual ``<x, x>_L + 1`` itself cannot be evaluated accurately).
    * ``log_p(q) = d u / |u|_L`` with ``u = (q - p) + <p, q - p>_L p`` the
      projection of ``q - p`` onto the tangent space at `p` and
      ``d = asinh(|u|_L)``, since ``|u|_L = sinh(d)``.  This equals
      ``arccosh(-<p, q>_L)`` but keeps full relative accuracy for nearby points
      (``arccosh`` near 1 loses half the digits) as well as for far ones.  It is
      written with ``q - p`` (its time component recomputed from the spatial
      parts, consistently with the constraint) and ``|u|_L`` is evaluated as a
      sum of squares, so the rounding of coordinates of size ``p0`` costs
      ``eps * p0`` rather than ``eps * p0^2``.  ``dist`` is the same ``d``, so
      ``norm(p, log(p, q)) == dist(p, q)`` to rounding; ``log(p, p)`` and
      ``dist(p, p)`` are exactly zero.
    * Hadamard manifold: no cut locus, injectivity radius ``inf``.  Coordinates
      grow like ``exp(d)`` with the distance ``d`` from the origin; at
      ``d = 20`` they are about ``2.4e8`` and the round trips still hold to about
      1e-15 relative; ``x0`` is computed without overflow wherever the spatial
      coordinates are finite, and points farther than ``d ~ 709`` overflow
      (``exp`` gives ``inf``, which the curves report as leaving floating-point range).

    References
    ----------
    .. [1] J. W. Cannon, W. J. Floyd, R. Kenyon, W. R. Parry, "Hyperbolic
       geometry", in *Flavors of Geometry*, MSRI Publ. 31 (1997), Section 7.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import Hyperbolic
    >>> M = Hyperbolic(2)
    >>> o = np.array([1., 0., 0.])                       # the origin
    >>> x = M.exp(o, np.array([0., 2., 0.]))
    >>> bool(np.isclose(x[0], np.cosh(2.))), bool(np.isclose(M.dist(o, x), 2.))
    (True, True)
    """

    def __init__(self, n: int) -> None:
        self.n = n = _check_int(n, "n", 1)
        self.point_shape = (n + 1,)

    @property
    def dim(self) -> int:
        return self.n

    def jacobi(self):
        return HyperbolicJacobi(self)

    @staticmethod
    def _lift(xs):
        """The point of the hyperboloid with spatial part `xs`; ``x0`` is scaled
        by ``m = max(1, max|xs|)`` so that it is finite wherever `xs` is."""
        m = np.maximum(1.0, np.max(np.abs(xs), axis=-1, keepdims=True))
        m = np.where(np.isfinite(m), m, 1.0)
        z = xs / m
        x0 = m * np.sqrt((1.0 / m) ** 2 + np.sum(z * z, axis=-1, keepdims=True))
        return np.concatenate([x0, xs], axis=-1)

    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        v = np.asarray(v, dtype=float)
        r = _tangent_norm(p, v)[..., None]
        xs = np.cosh(r) * p[..., 1:] + _sinhc(r) * v[..., 1:]
        return self._lift(xs)

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        u = self._tangent_part(p, q)
        nu = _tangent_norm(p, u)[..., None]
        ok = nu > 0
        return np.where(ok, u * (np.arcsinh(nu) / np.where(ok, nu, 1.0)), 0.0)

    def inner(self, p: ArrayLike, u: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        return _minkowski(np.asarray(u, dtype=float), np.asarray(v, dtype=float))

    @staticmethod
    def _tangent_part(p, q):
        """``u = dq + <p, dq>_L p``, the projection of ``dq = q - p`` onto the
        tangent space at `p` (``|u|_L = sinh(dist)``).  ``dq0`` is recomputed from
        the spatial parts as ``(dqs . (qs + ps)) / (q0 + p0)``, consistent with the
        constraint, so that the rounding of the stored coordinates cancels in
        ``<p, dq>_L`` instead of being amplified by ``p0^2``."""
        ps, qs = p[..., 1:], q[..., 1:]
        dqs = qs - ps
        dq0 = np.sum(dqs * (qs + ps), axis=-1, keepdims=True) / (q[..., :1] + p[..., :1])
        dq = np.concatenate([np.broadcast_to(dq0, dqs.shape[:-1] + (1,)), dqs], axis=-1)
        return dq + _minkowski(p, dq)[..., None] * p

    def dist(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        return np.arcsinh(_tangent_norm(p, self._tangent_part(p, q)))

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        """True where `p` is finite with ``x0 > 0`` and
        ``|x0 - sqrt(1 + |x_{1:}|^2)| <= atol * x0`` (a relative form of
        ``<x, x>_L = -1`` that stays meaningful far from the origin)."""
        p = _require_point_shape(p, self.point_shape)
        finite, p = _finite_or_zero(p, 1)
        x0 = p[..., 0]
        err = np.abs(x0 - self._lift(p[..., 1:])[..., 0])
        return finite & (x0 > 0) & (err <= atol * x0)

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        """The point of the hyperboloid with the same spatial coordinates
        ``x[..., 1:]`` (``x0`` recomputed)."""
        return self._lift(np.asarray(x, dtype=float)[..., 1:])

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        """``exp`` at the origin ``(1, 0, ..., 0)`` of a Gaussian tangent vector
        with coordinates of standard deviation ``1 / sqrt(n)``: the expected
        squared distance from the origin is 1 in every dimension, which keeps the
        coordinates (and their rounding) moderate."""
        rng = np.random.default_rng(rng)
        g = rng.standard_normal(_size_tuple(size) + (self.n,)) / np.sqrt(self.n)
        v = np.concatenate([np.zeros(g.shape[:-1] + (1,)), g], axis=-1)
        o = np.zeros(self.point_shape)
        o[0] = 1.0
        return self.exp(o, v)

    def random_tangent(self, p: ArrayLike, rng: int | np.random.Generator | None = None,
                       scale: float = 1.0) -> NDArray[np.float64]:
        """A standard Gaussian vector at the origin carried to `p` by the boost
        (Lorentz transformation) that maps the origin to `p`; isotropic because
        the boost is an isometry."""
        rng = np.random.default_rng(rng)
        p = np.asarray(p, dtype=float)
        g = rng.standard_normal(p.shape[:-1] + (self.n,))
        ps, p0 = p[..., 1:], p[..., :1]
        a = np.sum(ps * g, axis=-1, keepdims=True)
        return scale * np.concatenate([a, g + ps * (a / (1.0 + p0))], axis=-1)


class HyperbolicJacobi(SphereJacobi):
    """The differentials of :class:`~manifit.manifolds._sphere.SphereJacobi`
    with cosh/sinh and the Minkowski product (curvature -1)."""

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
