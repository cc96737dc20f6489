"""The Grassmann manifold Gr(n, p) of p-dimensional subspaces of R^n."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._base import Manifold, _check_int, _size_tuple
from ._linalg import _finite_or_zero, _mT, _require_point_shape

__all__ = ["Grassmann"]


class Grassmann(Manifold):
    r"""The Grassmann manifold :math:`\mathrm{Gr}(n, p)` of p-planes in R^n.

    A point is an ``(n, p)`` array ``Y`` with orthonormal columns, standing
    for the subspace ``span(Y)``: ``Y`` and ``Y R`` (``R`` orthogonal) are the
    same point, and every operation depends only on the subspaces (`dist`,
    `log`) or returns one particular basis (`exp`).  Tangent vectors at ``Y`` are
    horizontal ``(n, p)`` arrays ``H`` with ``Y^T H = 0``; the metric is the
    Frobenius inner product ``trace(H1^T H2)``.

    Parameters
    ----------
    n : int
        Ambient dimension.
    p : int
        Subspace dimension, ``1 <= p < n``.

    Notes
    -----
    * ``exp_Y(H) = Y V cos(S) V^T + U sin(S) V^T`` with the thin SVD
      ``H = U S V^T`` [1]_; it is written as
      ``Y + Y V (cos S - I) V^T + U sin S V^T`` with
      ``cos S - I = -2 sin^2(S/2)``, so that ``exp(Y, 0)`` is exactly ``Y``.  The
      result is the basis given by this formula (it is a function of ``H``: the
      sign and rotation freedom of the SVD cancels).
    * ``log_Y(Z)``: the basis of ``Z`` is first aligned to ``Y`` by orthogonal
      Procrustes, ``Z* = Z R Q^T`` with ``Y^T Z = Q C R^T`` (SVD), which makes
      ``Y^T Z*`` symmetric positive semidefinite and removes the dependence on
      the basis of ``span(Z)`` [2]_.  The columns of
      ``L = (I - Y Y^T) Z* Q = (I - Y Y^T)(Z - Y) R`` (the last form loses
      nothing to cancellation for nearby subspaces) are orthogonal with norms
      ``sin(theta_i)``, where
      ``cos(theta_i) = C_i``, so ``theta_i = atan2(|L_i|, C_i)`` (accurate for
      every angle, unlike ``arccos``/``arcsin``) and
      ``log_Y(Z) = L diag(theta_i / |L_i|) Q^T``.  This equals the classical
      ``U arctan(S) V^T`` of ``(I - Y Y^T) Z (Y^T Z)^{-1} = U S V^T`` without
      inverting a matrix that is singular at the cut locus.
    * The distance is ``sqrt(sum theta_i^2)`` over the principal angles
      ``theta_i`` between the subspaces, computed as in `log`.
    * The injectivity radius is pi/2.  At the cut locus (a principal angle equal
      to pi/2, ``Y^T Z`` singular) every pairing of the orthogonal directions is
      a minimizing geodesic; the result is the one selected by LAPACK's SVD of
      ``Y^T Z``: deterministic for given arrays, but not invariant under a change
      of basis of `Z`.
    * ``log(Y, Y)`` and ``dist(Y, Y)`` are exactly zero.

    References
    ----------
    .. [1] P.-A. Absil, R. Mahony, R. Sepulchre, "Riemannian geometry of
       Grassmann manifolds with a view on algorithmic computation", Acta Appl.
       Math. 80 (2004); and *Optimization Algorithms on Matrix Manifolds*,
       Princeton University Press (2008), Example 5.4.3.
    .. [2] T. Bendokat, R. Zimmermann, P.-A. Absil, "A Grassmann manifold
       handbook: basic geometry and computational aspects", Adv. Comput. Math.
       50 (2024), Algorithm 5.3.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import Grassmann
    >>> M = Grassmann(3, 1)
    >>> Y, Z = np.array([[1.], [0.], [0.]]), np.array([[1.], [1.], [0.]]) / np.sqrt(2)
    >>> bool(np.isclose(M.dist(Y, Z), np.pi / 4))
    True
    >>> bool(np.isclose(M.dist(Y, -Z), np.pi / 4))   # -Z spans the same line
    True
    >>> bool(M.dist(M.exp(Y, M.log(Y, -Z)), Z) < 1e-15)
    True
    """

    def __init__(self, n: int, p: int) -> None:
        n, p = _check_int(n, "n", 2), _check_int(p, "p", 1)
        if not p < n:
            raise ValueError(f"`p` must satisfy 1 <= p < n; got n = {n}, p = {p}.")
        self.n = n
        self.p = p
        self.point_shape = (n, p)

    def __repr__(self) -> str:
        return f"Grassmann({self.n}, {self.p})"

    @property
    def dim(self) -> int:
        return self.p * (self.n - self.p)

    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        y = np.asarray(p, dtype=float)
        h = np.asarray(v, dtype=float)
        # Far out (|h| >> 1) the rounding of h, about eps |h|, is no longer small:
        # its non-horizontal part is projected out, and singular values at the
        # rounding level (their singular vectors are noise, not horizontal) are
        # dropped, so the result stays orthonormal to about eps for any |h|.
        h = h - y @ (_mT(y) @ h)
        u, s, vt = np.linalg.svd(h, full_matrices=False)
        s = np.where(s > 4 * max(self.n, 2) * np.finfo(float).eps * s[..., :1], s, 0.0)
        c = -2.0 * np.sin(0.5 * s) ** 2                  # cos(s) - 1
        yv = y @ _mT(vt)
        return y + (yv * c[..., None, :] + u * np.sin(s)[..., None, :]) @ vt

    def _angles(self, y, z):
        """(L, theta, Q) of the Notes: principal angles after Procrustes alignment."""
        q, c, rt = np.linalg.svd(_mT(y) @ z)
        d = z - y                                        # (I - Y Y^T) Z = (I - Y Y^T) D
        ell = (d - y @ (_mT(y) @ d)) @ _mT(rt)           # (I - Y Y^T) Z* Q = (I - Y Y^T) Z R
        s = np.sqrt(np.sum(ell * ell, axis=-2))
        return ell, np.arctan2(s, c), s, q

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        y = np.asarray(p, dtype=float)
        z = np.asarray(q, dtype=float)
        ell, theta, s, qm = self._angles(y, z)
        ok = s > 0
        scale = np.where(ok, theta / np.where(ok, s, 1.0), 0.0)
        v = (ell * scale[..., None, :]) @ _mT(qm)
        return np.where(np.all(y == z, axis=(-2, -1))[..., None, None], 0.0, v)

    def dist(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        y = np.asarray(p, dtype=float)
        z = np.asarray(q, dtype=float)
        theta = self._angles(y, z)[1]
        d = np.sqrt(np.sum(theta * theta, axis=-1))
        return np.where(np.all(y == z, axis=(-2, -1)), 0.0, d)[()]

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        """True where `p` is finite with orthonormal columns,
        ``max |Y^T Y - I| <= atol``."""
        p = _require_point_shape(p, self.point_shape)
        finite, y = _finite_or_zero(p, 2)
        err = np.max(np.abs(_mT(y) @ y - np.eye(self.p)), axis=(-2, -1))
        return finite & (err <= atol)

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        """Orthonormal basis nearest to `x` in the Frobenius norm (polar factor
        ``U V^T`` of ``x = U S V^T``); it spans the same subspace when `x` has
        full column rank."""
        u, _, vt = np.linalg.svd(np.asarray(x, dtype=float), full_matrices=False)
        return u @ vt

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        """Uniformly distributed subspaces (Q factor of a Gaussian matrix, with
        the signs of the columns fixed by ``diag(R) > 0``)."""
        rng = np.random.default_rng(rng)
        g = rng.standard_normal(_size_tuple(size) + self.point_shape)
        q, r = np.linalg.qr(g)
        return q * np.where(np.diagonal(r, axis1=-2, axis2=-1) < 0, -1.0, 1.0)[..., None, :]

    def random_tangent(self, p: ArrayLike, rng: int | np.random.Generator | None = None,
                       scale: float = 1.0) -> NDArray[np.float64]:
        rng = np.random.default_rng(rng)
        y = np.asarray(p, dtype=float)
        g = rng.standard_normal(y.shape)
        return scale * (g - y @ (_mT(y) @ g))

    def injectivity_radius(self, p: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        return np.full(p.shape[:-2], 0.5 * np.pi)
