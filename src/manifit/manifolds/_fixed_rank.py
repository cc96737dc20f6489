"""Positive semidefinite matrices of fixed rank, S+(p, q) = R*^{p x q} / O(q)."""

from __future__ import annotations

import operator

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._base import Manifold, _check_int, _size_tuple
from ._linalg import _finite_or_zero, _horizontal, _mT, _procrustes, _require_point_shape, _sym

__all__ = ["FixedRankPSD", "factor_from_covariance", "covariance_from_factor"]


def factor_from_covariance(C: ArrayLike, rank: int) -> NDArray[np.float64]:
    """Full-rank factor ``Y`` (``C ~ Y Y^T``) of symmetric PSD matrices `C`.

    Parameters
    ----------
    C : array_like, shape=[..., p, p]
        Symmetric positive semidefinite matrices (the symmetric part is used).
    rank : int
        Number of eigenpairs kept, ``1 <= rank <= p``.

    Returns
    -------
    Y : ndarray, shape=[..., p, rank]
        ``U sqrt(L)`` from the `rank` largest eigenpairs ``(L, U)`` of `C`, in
        decreasing order of eigenvalue; each column's sign is fixed so that its
        entry of largest magnitude is positive.  ``Y Y^T`` is the best rank-`rank`
        approximation of `C` (Eckart--Young); it equals `C` when ``rank(C) == rank``.
        Eigenvalues below zero (rounding) are set to zero.

    See Also
    --------
    covariance_from_factor, FixedRankPSD

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import factor_from_covariance, covariance_from_factor
    >>> Y = np.array([[2., 0.], [1., 1.], [0., 3.]])
    >>> C = covariance_from_factor(Y)
    >>> np.allclose(covariance_from_factor(factor_from_covariance(C, 2)), C)
    True
    """
    C = np.asarray(C, dtype=float)
    if C.ndim < 2 or C.shape[-1] != C.shape[-2]:
        raise ValueError(f"`C` must have shape (..., p, p); got C.shape = {C.shape}.")
    try:
        rank = operator.index(rank)
    except TypeError:
        raise TypeError(f"`rank` must be an integer; got {rank!r}.") from None
    if not 1 <= rank <= C.shape[-1]:
        raise ValueError(f"`rank` must satisfy 1 <= rank <= {C.shape[-1]}; got rank = {rank}.")
    lam, u = np.linalg.eigh(_sym(C))
    lam, u = lam[..., ::-1][..., :rank], u[..., ::-1][..., :rank]
    big = np.take_along_axis(u, np.argmax(np.abs(u), axis=-2)[..., None, :], axis=-2)
    u = u * np.where(big < 0, -1.0, 1.0)
    return u * np.sqrt(np.maximum(lam, 0.0))[..., None, :]


def covariance_from_factor(Y: ArrayLike) -> NDArray[np.float64]:
    """The PSD matrices ``Y Y^T`` of factors `Y` of shape ``[..., p, q]``
    (exactly symmetric).

    Parameters
    ----------
    Y : array_like, shape=[..., p, q]
        Factors.

    Returns
    -------
    ndarray, shape=[..., p, p]
        The matrices ``Y Y^T``.

    See Also
    --------
    factor_from_covariance : A factor of each covariance matrix.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import covariance_from_factor
    >>> covariance_from_factor(np.array([[1.], [2.]]))
    array([[1., 2.],
           [2., 4.]])
    """
    Y = np.asarray(Y, dtype=float)
    return _sym(Y @ _mT(Y))


class FixedRankPSD(Manifold):
    r"""Symmetric PSD p x p matrices of rank q, as the quotient
    :math:`\mathcal{S}_+(p, q) = \mathbb{R}_*^{p\times q} / \mathcal{O}(q)`.

    A point is a full-rank factor ``Y`` (``(p, q)`` array) of ``C = Y Y^T``;
    ``Y`` and ``Y Q`` (``Q`` orthogonal) are the same point.  The metric is the
    Euclidean (Frobenius) metric of the total space ``R*^{p x q}``, restricted to
    horizontal vectors ``xi`` (those with ``Y^T xi`` symmetric) [1]_.  See
    :func:`factor_from_covariance` and :func:`covariance_from_factor` to move
    between ``C`` and ``Y``.

    Parameters
    ----------
    p : int
        Matrix size.
    q : int
        Rank, ``1 <= q <= p``.

    Notes
    -----
    * Horizontal geodesics are straight lines: ``exp_Y(xi) = Y + xi``.
    * ``log_Y(Z) = Z Q - Y`` with ``Q`` the orthogonal Procrustes factor, the
      polar factor of ``Z^T Y``, which minimises ``||Z Q - Y||_F``; then
      ``Y^T (Z Q - Y)`` is symmetric (the result is horizontal) and independent of
      the representative ``Z``.  ``Q`` comes from an SVD refined by one Newton
      step that works with ``Z - Y`` (see the code), so that the log of nearby
      points is accurate relative to their distance; it is evaluated as
      ``(Z - Y) + Z (Q - I)``.
    * ``dist(Y, Z) = min_Q ||Z Q - Y||_F``, which is also the Bures--Wasserstein
      distance ``(tr C1 + tr C2 - 2 tr (C1^{1/2} C2 C1^{1/2})^{1/2})^{1/2}``
      between ``C1 = Y Y^T`` and ``C2 = Z Z^T``.
    * The space is not complete (a straight line can reach a rank-deficient
      matrix).  The local injectivity radius at ``Y`` is its smallest singular
      value ``sigma_min(Y)`` (the square root of the smallest nonzero eigenvalue
      of ``C``) [2]_, [3]_: for horizontal ``xi`` with ``||xi||_F < sigma_min(Y)``,
      ``Y^T (Y + xi)`` is symmetric positive definite, so ``Q = I`` and
      ``log_Y(Y + xi) = xi``.  Beyond it the straight line may stop being
      minimizing, and when ``Z^T Y`` is singular (the cut locus) the Procrustes
      factor is the one chosen by LAPACK's SVD.
    * ``log(Y, Y)`` and ``dist(Y, Y)`` are exactly zero.

    References
    ----------
    .. [1] E. Massart, P.-A. Absil, "Quotient geometry with simple geodesics for
       the manifold of fixed-rank positive-semidefinite matrices", SIAM J.
       Matrix Anal. Appl. 41 (2020); technical report UCL-INMA-2018.06.
    .. [2] P.-Y. Gousenbourger, E. Massart, P.-A. Absil, "Data fitting on
       manifolds with composite Bezier-like curves and blended cubic splines",
       J. Math. Imaging Vis. (2018), Section 4.3, Example 4.4.
    .. [3] B. Vandereycken, P.-A. Absil, S. Vandewalle, "Embedded geometry of
       the set of symmetric positive semidefinite matrices of fixed rank",
       IEEE SSP (2009).

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import FixedRankPSD
    >>> M = FixedRankPSD(3, 2)
    >>> Y = np.array([[2., 0.], [0., 1.], [0., 0.]])
    >>> R = np.array([[0., -1.], [1., 0.]])          # Y @ R is the same point
    >>> bool(M.dist(Y, Y @ R) < 1e-15)
    True
    >>> xi = np.array([[0., 0.], [0., 0.], [0.5, 0.]])   # horizontal: Y^T xi = 0
    >>> np.allclose(M.log(Y @ R, M.exp(Y, xi) @ R.T), xi @ R)
    True
    >>> float(M.injectivity_radius(Y))
    1.0
    """

    def __init__(self, p: int, q: int) -> None:
        p, q = _check_int(p, "p", 1), _check_int(q, "q", 1)
        if not q <= p:
            raise ValueError(f"`q` must satisfy 1 <= q <= p; got p = {p}, q = {q}.")
        self.p = p
        self.q = q
        self.point_shape = (p, q)

    def __repr__(self):
        return f"FixedRankPSD({self.p}, {self.q})"

    @property
    def dim(self):
        return self.p * self.q - self.q * (self.q - 1) // 2

    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        return np.asarray(p, dtype=float) + np.asarray(v, dtype=float)

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        y = np.asarray(p, dtype=float)
        z = np.asarray(q, dtype=float)
        y, z = np.broadcast_arrays(y, z)
        d = z - y
        dq = _procrustes(_sym(_mT(y) @ y), _mT(d) @ y)   # Q - I, Q polar factor of Z^T Y
        v = d + z @ dq
        return np.where(np.all(y == z, axis=(-2, -1))[..., None, None], 0.0, v)

    def dist(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        v = self.log(p, q)
        return np.sqrt(np.sum(v * v, axis=(-2, -1)))

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        """True where `p` is finite and of full column rank,
        ``sigma_min(p) > atol * sigma_max(p)``."""
        p = _require_point_shape(p, self.point_shape)
        finite, y = _finite_or_zero(p, 2)
        s = np.linalg.svd(y, compute_uv=False)
        return finite & (s[..., 0] > 0) & (s[..., -1] > atol * s[..., 0])

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        """`x` itself: every full-rank factor is a point (a rank-deficient one
        has no nearest point on the manifold)."""
        return np.asarray(x, dtype=float)

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        """Factors with independent standard Gaussian entries (full rank with
        probability one)."""
        rng = np.random.default_rng(rng)
        return rng.standard_normal(_size_tuple(size) + self.point_shape)

    def random_tangent(self, p: ArrayLike, rng: int | np.random.Generator | None = None,
                       scale: float = 1.0) -> NDArray[np.float64]:
        """Isotropic Gaussian in the horizontal space: the orthogonal projection
        of a Gaussian matrix onto ``{xi : Y^T xi symmetric}``."""
        rng = np.random.default_rng(rng)
        y = np.asarray(p, dtype=float)
        return scale * _horizontal(y, rng.standard_normal(y.shape))

    def injectivity_radius(self, p: ArrayLike) -> NDArray[np.float64]:
        """Local injectivity radius ``sigma_min(Y)``; shape ``[...]``."""
        return np.linalg.svd(np.asarray(p, dtype=float), compute_uv=False)[..., -1]
