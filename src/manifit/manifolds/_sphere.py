"""The unit sphere S^n embedded in R^(n+1), with the round metric."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import kernels as _kernels
from ._base import Manifold, _check_int, _size_tuple
from ._jacobi import Jacobi, _dot, _or_zero, _series

__all__ = ["Sphere"]


def _norm(x, keepdims=True):
    # einsum is 2-3 times faster than sum(x * x) over a short last axis
    r = np.sqrt(np.einsum("...i,...i->...", x, x))
    return r[..., None] if keepdims else r


class Sphere(Manifold):
    r"""The unit sphere :math:`S^n = \{x \in \mathbb{R}^{n+1} : \|x\| = 1\}`.

    ``Sphere(1)`` is the unit circle (points ``(cos a, sin a)``), ``Sphere(2)``
    the usual 2-sphere.  Tangent vectors at `p` are the vectors orthogonal to `p`.

    Parameters
    ----------
    n : int
        Intrinsic dimension (n >= 1): the sphere lies in R^(n+1).

    Notes
    -----
    * ``exp_p(v) = cos(|v|) p + sinc(|v|) v`` with ``np.sinc``, so there is no
      division by ``|v|`` near zero; the result is renormalised to unit norm.
    * The distance is computed as ``2 atan2(|p - q|, |p + q|)``, accurate both
      for nearby and for nearly antipodal points (``arccos(p.q)`` is not).
    * ``log_p(q) = theta u / |u|`` with ``u = (q - p) - <p, q - p> p`` the
      component of ``q - p`` orthogonal to `p` (taken twice where
      ``|u| < |q - p| / 16``, near the antipode, so that the log stays tangent);
      ``log(p, p)`` is exactly 0.
    * At the cut locus (``q = -p`` to rounding, ``|u| <= 16 eps``) every direction is
      a minimizing geodesic; the deterministic choice is ``pi e``, where ``e`` is
      the coordinate axis on which `p` has its smallest absolute component
      (lowest index on ties), made orthogonal to `p` and normalised.  The fitting
      functions issue a :class:`manifit.CutLocusWarning` when data reach it.
    * The injectivity radius is pi everywhere.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import Sphere
    >>> S2 = Sphere(2)
    >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
    >>> S2.dist(p, q) / np.pi
    np.float64(0.5)
    >>> np.allclose(S2.exp(p, S2.log(p, q)), q)
    True
    """

    ambient_metric = True
    kernel_kind = "sphere"

    def __init__(self, n: int) -> None:
        self.n = n = _check_int(n, "n", 1)
        self.point_shape = (n + 1,)

    @property
    def dim(self):
        return self.n

    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind_for(self, p, v) == "sphere":
            return _kernels.manifold_op("sphere", "exp", p, v)
        p = np.asarray(p, dtype=float)
        v = np.asarray(v, dtype=float)
        nv = _norm(v)
        q = np.cos(nv) * p + np.sinc(nv / np.pi) * v
        return q / _norm(q)

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind_for(self, p, q) == "sphere":
            return _kernels.manifold_op("sphere", "log", p, q)
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        d = q - p
        nd = _norm(d)
        theta = 2.0 * np.arctan2(nd, _norm(q + p))
        u = d - np.einsum("...i,...i->...", p, d)[..., None] * p
        nu = _norm(u)
        # Near the antipode u is a small difference of vectors of length ~2: its
        # component along p is rounding, eps |d| / |u| relative; a second
        # Gram-Schmidt step there keeps the log tangent (the kernels take it too).
        again = nu < nd / 16
        if np.any(again):
            u = np.where(again, u - np.einsum("...i,...i->...", p, u)[..., None] * p, u)
            nu = _norm(u)
        with np.errstate(invalid="ignore", divide="ignore"):
            v = np.where(nu > 0.0, u * (theta / np.where(nu > 0.0, nu, 1.0)), 0.0)
        # Antipodal points (to rounding): u is zero or pure rounding noise while
        # theta = pi.  Deterministic choice instead of a noise direction.
        cut = (nu[..., 0] <= 16 * np.finfo(float).eps) & (theta[..., 0] > 0.5 * np.pi)
        if np.any(cut):
            pb = np.broadcast_to(p, v.shape)[cut]
            e = np.zeros_like(pb)
            e[np.arange(len(pb)), np.argmin(np.abs(pb), axis=-1)] = 1.0
            e = e - np.sum(pb * e, axis=-1, keepdims=True) * pb
            v = np.array(v, copy=True)
            v[cut] = np.pi * e / _norm(e)
        return v

    def transport(self, p: ArrayLike, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        r"""Parallel transport of `v` from :math:`T_p` to :math:`T_q` along the
        great circle of :math:`\log_p q` (its antipodal choice included).

        With :math:`\theta u = \log_p q` (:math:`|u| = 1`) the transport is the
        rotation of the plane :math:`(p, u)` by :math:`\theta`,

        .. math::

            \mathrm{PT}(v) = v + \langle v, u\rangle \big((\cos\theta - 1) u
            - \sin\theta\, p\big) + \langle v, p\rangle \big((\cos\theta - 1) p
            + \sin\theta\, u\big)

        (the last term vanishes for tangent `v`); the identity where ``q = p``.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> M = Sphere(2)
        >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
        >>> M.transport(p, q, np.array([0., 1., 0.])).round(12)   # the geodesic's velocity
        array([-1.,  0.,  0.])
        >>> M.transport(p, q, np.array([0., 0., 1.])).round(12)   # normal to it: kept
        array([0., 0., 1.])"""
        if _kernels.kind_for(self, p, q, v) == "sphere":
            return _kernels.manifold_transport("sphere", p, q, v)
        p = np.asarray(p, dtype=float)
        v = np.asarray(v, dtype=float)
        e = self.log(p, q)
        theta = _norm(e)
        u = e / np.where(theta > 0.0, theta, 1.0)
        c1, s = np.cos(theta) - 1.0, np.sin(theta)
        vu = np.einsum("...i,...i->...", v, u)[..., None]
        vp = np.einsum("...i,...i->...", v, np.broadcast_to(p, v.shape))[..., None]
        return v + vu * (c1 * u - s * p) + vp * (c1 * p + s * u)

    def inner(self, p: ArrayLike, u: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        u, v = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(v, dtype=float))
        return np.einsum("...i,...i->...", u, v)

    def dist(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind_for(self, p, q) == "sphere":
            return _kernels.manifold_op("sphere", "dist", p, q)
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        return 2.0 * np.arctan2(_norm(q - p, False), _norm(q + p, False))

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        p = np.asarray(p, dtype=float)
        with np.errstate(invalid="ignore"):
            return np.all(np.isfinite(p), axis=-1) & (np.abs(_norm(p, False) - 1.0) <= atol)

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        """Normalise `x` to unit length (a zero vector maps to the first axis)."""
        x = np.asarray(x, dtype=float)
        nx = _norm(x)
        e0 = np.zeros(self.point_shape)
        e0[0] = 1.0
        return np.where(nx > 0, x / np.where(nx > 0, nx, 1.0), e0)

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        rng = np.random.default_rng(rng)
        x = rng.standard_normal(_size_tuple(size) + self.point_shape)
        return x / _norm(x)

    def random_tangent(self, p: ArrayLike, rng: int | np.random.Generator | None = None,
                       scale: float = 1.0) -> NDArray[np.float64]:
        rng = np.random.default_rng(rng)
        p = np.asarray(p, dtype=float)
        g = rng.standard_normal(p.shape)
        return scale * (g - np.sum(p * g, axis=-1, keepdims=True) * p)

    def injectivity_radius(self, p: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        return np.full(p.shape[:-1], np.pi)

    # geometry (see Manifold)
    def jacobi(self):
        return SphereJacobi(self)

    def regression_model(self):
        return SphereModel(self)

    def tangent_basis(self, p: ArrayLike, d: int | None = None) -> NDArray[np.float64]:
        # Householder frames of p^perp: the columns l != j of H = I - 2 u u^T / |u|^2,
        # u = p + sign(p_j) e_j, j = argmax |p_l|
        p = np.asarray(p, dtype=float)
        m1 = p.shape[-1]
        j = np.argmax(np.abs(p), axis=-1)
        u = p.copy()
        pj = np.take_along_axis(p, j[..., None], axis=-1)[..., 0]
        sgn = np.where(pj >= 0, 1.0, -1.0)
        np.put_along_axis(u, j[..., None], (pj + sgn)[..., None], axis=-1)
        uu = np.sum(u * u, axis=-1)
        others = (j[..., None] + 1 + np.arange(m1 - 1)) % m1              # (..., m)
        ul = np.take_along_axis(u, others, axis=-1)                        # (..., m)
        eye = np.eye(m1)[others]                                           # (..., m, m1)
        H = eye - 2.0 * (ul / uu[..., None])[..., None] * u[..., None, :]
        return np.moveaxis(H, -2, 0)                                       # (m, ..., m1)


class SphereJacobi(Jacobi):
    """Differentials on the unit sphere, from ``q = cos|v| p + sinc|v| v`` and
    ``log_p q = theta/sin(theta) (q - <p, q> p)`` (curvature +1); the
    hyperboloid (:mod:`._hyperbolic`) and the quaternions reuse them."""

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

    def acceleration(self, p, v, a):
        """The tangent part at `p` of the ambient derivative `a` (induced metric)."""
        return self._project(p, a)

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


def _transported(p, v, s, x):
    """Transport of x along s' -> exp_p(s' v), s' in [0, s] (s per data time)."""
    nv = np.sqrt(np.sum(v * v, axis=-1, keepdims=True))
    u = np.where(nv > 0, v / np.where(nv > 0, nv, 1.0), 0.0)
    th = s * nv
    ux = np.sum(u * x, axis=-1, keepdims=True)
    return x + ux * ((np.cos(th) - 1.0) * u - np.sin(th) * p)


class SphereModel:
    r"""Geodesic regression on the unit sphere: Jacobi fields in closed form
    (curvature 1).  With :math:`u = v/|v|`, the components of a direction along
    :math:`u` move rigidly (:math:`J = \xi_\parallel + \tau \eta_\parallel`), the
    normal ones as :math:`\cos(\tau|v|)\,\xi_\perp + \sin(\tau|v|)/|v|\,\eta_\perp`,
    all transported along the geodesic."""

    def __init__(self, M):
        self.M = M

    def basis(self, p):
        return self.M.tangent_basis(p)

    def columns(self, p, v, tau, E, gam):
        nv = np.sqrt(np.sum(v * v, axis=-1, keepdims=True))         # (B, 1)
        u = np.where(nv > 0, v / np.where(nv > 0, nv, 1.0), 0.0)
        ue = np.sum(u[None] * E, axis=-1, keepdims=True)            # (d, B, 1)
        par = ue * u[None]
        perp = E - par
        s = tau.reshape(-1, 1, 1, 1)                                 # (n+1, 1, 1, 1)
        th = s * nv[None, None]
        c, sn = np.cos(th), s * np.sinc(th / np.pi)                 # sin(s|v|)/|v|
        ja = par[None] + c * perp[None]                              # (n+1, d, B, m)
        jb = s * par[None] + sn * perp[None]
        cols = np.concatenate([ja, jb], axis=1)
        return _transported(p[None, None], v[None, None], s, cols)

    def update(self, p, v, xi, eta):
        return self.M.exp(p, xi), _transported(p, xi, 1.0, v + eta)
