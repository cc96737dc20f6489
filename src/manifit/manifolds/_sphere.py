"""The unit sphere S^n embedded in R^(n+1), with the round metric."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import kernels as _kernels
from ._base import Manifold, _check_int, _size_tuple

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
        Intrinsic dimension (n >= 1).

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

    _kernel = "sphere"   # compiled kernels for this exact type (manifit.kernels)

    def __init__(self, n):
        self.n = n = _check_int(n, "n", 1)
        self.point_shape = (n + 1,)

    @property
    def dim(self):
        return self.n

    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind(self) == "sphere":
            return _kernels.manifold_op("sphere", "exp", p, v)
        p = np.asarray(p, dtype=float)
        v = np.asarray(v, dtype=float)
        nv = _norm(v)
        q = np.cos(nv) * p + np.sinc(nv / np.pi) * v
        return q / _norm(q)

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind(self) == "sphere":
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

        Parameters
        ----------
        p, q : array_like, shape (..., n+1)
            Points (broadcast).
        v : array_like, shape (..., n+1)
            Tangent vectors at `p` (leading axes broadcast against `p`).

        Returns
        -------
        ndarray
            The transported vectors, tangent at `q`.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> M = Sphere(2)
        >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
        >>> M.transport(p, q, np.array([0., 1., 0.])).round(12)   # the geodesic's velocity
        array([-1.,  0.,  0.])
        >>> M.transport(p, q, np.array([0., 0., 1.])).round(12)   # normal to it: kept
        array([0., 0., 1.])
        """
        if _kernels.kind(self) == "sphere":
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
        if _kernels.kind(self) == "sphere":
            return _kernels.manifold_op("sphere", "dist", p, q)
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        return 2.0 * np.arctan2(_norm(q - p, False), _norm(q + p, False))

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        p = np.asarray(p, dtype=float)
        with np.errstate(invalid="ignore"):
            return np.all(np.isfinite(p), axis=-1) & (np.abs(_norm(p, False) - 1.0) <= atol)

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        """Normalise `x` to unit length (a zero vector maps to the first axis).

        Parameters
        ----------
        x : array_like, shape=[..., *point_shape]
            Ambient arrays.

        Returns
        -------
        ndarray, shape=[..., *point_shape]
            Points of the manifold.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> M = Sphere(2)
        >>> p = M.random_point(0)
        >>> q = M.projection(p + 1e-3 * np.random.default_rng(1).standard_normal(p.shape))
        >>> bool(M.check_point(q)), bool(M.dist(M.projection(p), p) < 1e-8)
        (True, True)
        """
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
