"""Symmetric positive definite matrices with the affine-invariant or the
log-Euclidean metric."""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._base import Manifold, _check_int, _size_tuple
from ._jacobi import Jacobi, _series
from ._linalg import _finite_or_zero, _mT, _require_point_shape, _sym

__all__ = ["SPD"]

_METRICS = ("affine", "log-euclidean")


def _x_over_sinh(x):
    """``x / sinh(x)``, 1 at 0, without overflow for large ``|x|``."""
    x = np.minimum(np.abs(x), 700.0)
    with np.errstate(invalid="ignore"):
        return np.where(x == 0, 1.0, x / np.sinh(np.where(x == 0, 1.0, x)))


def _log_divided_difference(lam, mu=None):
    """``F_ij = (log a_i - log b_j) / (a_i - b_j)`` for ``a = lam``, ``b = mu``
    (default ``mu = lam``; ``1 / a_i`` where ``a_i == b_j``).

    Written as ``F_ij = (x / sinh x) / sqrt(a_i b_j)`` with
    ``x = (log a_i - log b_j) / 2``, which needs no branch for close
    eigenvalues and keeps full relative accuracy.
    """
    la = np.log(lam)
    lb = la if mu is None else np.log(mu)
    x = 0.5 * (la[..., :, None] - lb[..., None, :])
    return _x_over_sinh(x) * np.exp(-0.5 * (la[..., :, None] + lb[..., None, :]))


# A stored SPD matrix keeps its smallest eigenvalue positive only above about
# n * eps * (largest eigenvalue): exp clamps its eigenvalues to this floor.
_FLOOR = 16 * np.finfo(float).eps


def _floor(lam, n):
    """Eigenvalues raised to ``_FLOOR * n * max(lam)``; ``nan`` where even that
    floor underflows (a matrix that floating point cannot store as SPD)."""
    top = np.max(lam, axis=-1, keepdims=True)
    low = _FLOOR * n * top
    return np.where(low >= np.finfo(float).tiny, np.maximum(lam, low), np.nan)


def _positive(lam):
    # Eigenvalues of SPD input are positive; rounding of a numerically singular
    # matrix may not be.  Clamp so that no NaN (or warning) appears.
    return np.maximum(lam, np.finfo(float).tiny)


class SPD(Manifold):
    r"""Symmetric positive definite n x n matrices.

    Points are ``(n, n)`` SPD arrays; tangent vectors are symmetric ``(n, n)``
    arrays.

    Parameters
    ----------
    n : int
        Matrix size (n >= 1).
    metric : {"affine", "log-euclidean"}
        The Riemannian metric.

        * ``"affine"`` (affine-invariant, Fisher--Rao of centred Gaussians):
          :math:`\langle U, V\rangle_P = \operatorname{tr}(P^{-1} U P^{-1} V)`,
          :math:`\exp_P(V) = P^{1/2} \operatorname{expm}(P^{-1/2} V P^{-1/2}) P^{1/2}`,
          :math:`\log_P(Q) = P^{1/2} \operatorname{logm}(P^{-1/2} Q P^{-1/2}) P^{1/2}`,
          :math:`d(P, Q) = (\sum_i \log^2 \mu_i)^{1/2}` with :math:`\mu_i`
          the eigenvalues of :math:`P^{-1} Q`.
        * ``"log-euclidean"``: the pullback of the Frobenius metric through
          the matrix logarithm,
          :math:`\langle U, V\rangle_P = \langle D\log_P[U], D\log_P[V]\rangle_F`,
          :math:`\exp_P(V) = \operatorname{expm}(\log P + D\log_P[V])`,
          :math:`\log_P(Q) = D\exp_{\log P}[\log Q - \log P]`,
          :math:`d(P, Q) = \|\log Q - \log P\|_F`, so that
          ``norm(P, log(P, Q)) == dist(P, Q)``.

    Notes
    -----
    * Both metrics make SPD(n) a complete, simply connected manifold of
      non-positive curvature (Hadamard; flat for log-Euclidean): ``log`` is
      defined everywhere, there is no cut locus, and the injectivity radius is
      ``inf``.
    * Affine: with ``P = U diag(l) U^T`` (``eigh``) and ``G = U diag(sqrt l)``,
      so that ``P = G G^T``, the whitened matrix ``W = G^{-1} Q G^{-T}`` (which is
      ``P^{-1/2} Q P^{-1/2}`` up to the orthogonal similarity ``U``) is
      diagonalised by ``eigh`` and ``log_P(Q) = (G V) diag(log mu) (G V)^T``.
      ``exp`` returns ``F F^T`` with ``F = G V diag(exp(s/2))``, hence a symmetric
      positive semidefinite matrix by construction.  Only ``eigh`` of symmetric
      matrices is used (no inverse, no Cholesky of a near-singular matrix), and
      every output is symmetrised exactly.  For condition numbers of `P` up to
      about 1e8 the round trips hold to about ``eps * cond(P)``.
    * Log-Euclidean: the differential of the matrix logarithm is the
      Daleckii--Krein formula ``D log_P[V] = U (F o (U^T V U)) U^T`` with the
      divided differences ``F_ij = (log l_i - log l_j) / (l_i - l_j)``,
      evaluated as ``(x / sinh x) / sqrt(l_i l_j)``, ``x = (log l_i - log l_j)/2``,
      so that equal or close eigenvalues need no special branch; ``D exp`` at
      ``log P`` is the inverse, a division by the same ``F``.
    * ``log(P, P)`` and ``dist(P, P)`` are exactly zero.
    * Storing a point as a floating-point matrix limits what any algorithm can
      recover: a geodesic of length ``L`` can reach matrices whose eigenvalues
      relative to ``P`` span ``exp(L)``; their smallest eigenvalue, hence the
      logarithm, is known only to about ``eps * exp(spread)``.  Where the
      eigenvalues of ``exp_P(V)`` span more than about ``1 / (16 n eps)``
      (a spread of ``|V|`` near 30 and beyond), a stored matrix would be
      singular or indefinite to rounding; ``exp`` raises its eigenvalues to
      ``16 n eps`` times the largest, a change within the rounding of the
      largest, so that its result is always SPD.  Past ``exp(709)`` the
      eigenvalues overflow to ``inf``, and where all of them underflow the
      result is ``nan``: the curves report both as leaving floating-point
      range.

    References
    ----------
    .. [1] X. Pennec, P. Fillard, N. Ayache, "A Riemannian framework for tensor
       computing", Int. J. Comput. Vis. 66 (2006), Section 3.
    .. [2] V. Arsigny, P. Fillard, X. Pennec, N. Ayache, "Geometric means in a
       novel vector space structure on symmetric positive-definite matrices",
       SIAM J. Matrix Anal. Appl. 29 (2007), Section 3.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import SPD
    >>> M = SPD(2)
    >>> P, Q = np.eye(2), np.diag([np.e, 1 / np.e])
    >>> M.log(P, Q)
    array([[ 1.,  0.],
           [ 0., -1.]])
    >>> bool(np.isclose(M.dist(P, Q), np.sqrt(2)))
    True
    >>> L = SPD(2, metric="log-euclidean")
    >>> bool(np.isclose(L.dist(2 * P, 2 * Q), np.sqrt(2)))
    True
    """

    def __init__(self, n: int, metric: Literal["affine", "log-euclidean"] = "affine") -> None:
        n = _check_int(n, "n", 1)
        if metric not in _METRICS:
            raise ValueError(f"`metric` must be one of {_METRICS}; got metric = {metric!r}.")
        self.n = n
        self.metric = metric
        self.point_shape = (n, n)

    def __repr__(self) -> str:
        return f"SPD({self.n}, metric={self.metric!r})"

    @property
    def dim(self) -> int:
        return self.n * (self.n + 1) // 2

    def jacobi(self):
        return SPDJacobi(self) if self.metric == "affine" else None

    # -------------------------------------------------------------- helpers
    @staticmethod
    def _eig(p):
        lam, u = np.linalg.eigh(_sym(p))
        return _positive(lam), u

    @staticmethod
    def _fun(lam, u, f):
        """``U diag(f(lam)) U^T``, exactly symmetric."""
        return _sym((u * f(lam)[..., None, :]) @ _mT(u))

    def _log_difference(self, q, p, lam, u):
        """``U^T (log q - log p) U`` for ``p = U diag(lam) U^T``, from the exact
        identity ``log q - log p = V (F(mu, lam) o (V^T (q - p) U)) U^T`` with
        ``q = V diag(mu) V^T`` (the integral ``int_0^inf (q + s)^{-1} (q - p)
        (p + s)^{-1} ds`` in the two eigenbases).  It works from ``q - p``, so
        nearby points lose no accuracy to the cancellation of two logarithms."""
        mu, w = self._eig(q)
        k = _log_divided_difference(mu, lam) * (_mT(w) @ (q - p) @ u)
        return (_mT(u) @ w) @ k

    # ------------------------------------------------------------ interface
    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        v = np.asarray(v, dtype=float)
        lam, u = self._eig(p)
        if self.metric == "affine":
            g = u * np.sqrt(lam)[..., None, :]              # P = G G^T
            gi = _mT(u) / np.sqrt(lam)[..., :, None]         # G^{-1}
            s, w = np.linalg.eigh(_sym(gi @ v @ _mT(gi)))
            f = (g @ w) * np.exp(0.5 * s)[..., None, :]
            x = _sym(f @ _mT(f))
            # cond(x) <= cond(p) exp(s_max - s_min): beyond 1 / (_FLOOR n), x may be
            # singular to rounding; there its eigenvalues are floored (a change
            # within the rounding of its largest eigenvalue).
            logc = (np.log(lam[..., -1] / lam[..., 0]) + s[..., -1] - s[..., 0])
            risky = (((logc > -np.log(4 * _FLOOR * self.n)) | (s[..., 0] < -600))
                     & np.all(np.isfinite(x), axis=(-2, -1)))
            if np.any(risky):
                x = np.array(x, copy=True)
                mu, z = np.linalg.eigh(x[risky])
                x[risky] = self._fun(_floor(mu, self.n), z, lambda a: a)
            return x
        dlog = _log_divided_difference(lam) * (_mT(u) @ v @ u)
        s, w = np.linalg.eigh(_sym(u @ (np.log(lam)[..., None] * _mT(u)) + u @ dlog @ _mT(u)))
        return self._fun(s, w, lambda a: _floor(np.exp(a), self.n))

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        lam, u = self._eig(p)
        if self.metric == "affine":
            g = u * np.sqrt(lam)[..., None, :]
            gi = _mT(u) / np.sqrt(lam)[..., :, None]
            mu, w = np.linalg.eigh(_sym(gi @ q @ _mT(gi)))
            gw = g @ w
            v = _sym((gw * np.log(_positive(mu))[..., None, :]) @ _mT(gw))
        else:
            ud = self._log_difference(q, p, lam, u)       # U^T (log q - log p) U
            v = _sym(u @ (ud / _log_divided_difference(lam)) @ _mT(u))
        same = np.all(p == q, axis=(-2, -1))
        return np.where(same[..., None, None], 0.0, v)

    def inner(self, p: ArrayLike, u: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        u = np.asarray(u, dtype=float)
        v = np.asarray(v, dtype=float)
        lam, w = self._eig(p)
        if self.metric == "affine":
            gi = _mT(w) / np.sqrt(lam)[..., :, None]
            a, b = gi @ u @ _mT(gi), gi @ v @ _mT(gi)
        else:
            f = _log_divided_difference(lam)
            a, b = f * (_mT(w) @ u @ w), f * (_mT(w) @ v @ w)
        return np.sum(a * b, axis=(-2, -1))

    def dist(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        if self.metric == "affine":
            lam, u = self._eig(p)
            gi = _mT(u) / np.sqrt(lam)[..., :, None]
            mu = np.linalg.eigvalsh(_sym(gi @ q @ _mT(gi)))
            d = np.sqrt(np.sum(np.log(_positive(mu)) ** 2, axis=-1))
        else:
            e = self._log_difference(q, p, *self._eig(p))
            d = np.sqrt(np.sum(e * e, axis=(-2, -1)))
        return np.where(np.all(p == q, axis=(-2, -1)), 0.0, d)[()]

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        """True where `p` is finite, symmetric to within ``atol * max(1, max|p|)``
        and positive definite (smallest eigenvalue > 0)."""
        p = _require_point_shape(p, self.point_shape)
        finite, p = _finite_or_zero(p, 2)
        scale = np.maximum(1.0, np.max(np.abs(p), axis=(-2, -1)))
        sym = np.max(np.abs(p - _mT(p)), axis=(-2, -1)) <= atol * scale
        return finite & sym & (np.linalg.eigvalsh(_sym(p))[..., 0] > 0)

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        """Nearest SPD matrix in the Frobenius norm, to a floor: the symmetric
        part with its eigenvalues raised to at least ``n * eps * max|eigenvalue|``
        (the closest symmetric positive *semi*definite matrix would be singular)."""
        x = _sym(np.asarray(x, dtype=float))
        lam, u = np.linalg.eigh(x)
        floor = self.n * np.finfo(float).eps * np.max(np.abs(lam), axis=-1, keepdims=True)
        floor = np.maximum(floor, np.finfo(float).tiny)
        lam_c = np.maximum(lam, floor)
        return np.where(np.all(lam == lam_c, axis=-1)[..., None, None], x,
                        self._fun(lam_c, u, lambda a: a))

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        """``expm(S)`` with ``S`` a symmetric Gaussian matrix (entries of
        standard deviation 1 in an orthonormal basis of the symmetric matrices)."""
        rng = np.random.default_rng(rng)
        a = rng.standard_normal(_size_tuple(size) + self.point_shape)
        s, w = np.linalg.eigh(_sym(a))
        return self._fun(s, w, np.exp)

    def random_tangent(self, p: ArrayLike, rng: int | np.random.Generator | None = None,
                       scale: float = 1.0) -> NDArray[np.float64]:
        rng = np.random.default_rng(rng)
        p = np.asarray(p, dtype=float)
        s = _sym(rng.standard_normal(p.shape))   # Frobenius-isotropic symmetric
        lam, u = self._eig(p)
        if self.metric == "affine":
            g = u * np.sqrt(lam)[..., None, :]
            v = g @ s @ _mT(g)
        else:
            v = u @ ((_mT(u) @ s @ u) / _log_divided_difference(lam)) @ _mT(u)
        return scale * _sym(v)


def _exp_divided_difference(s):
    """``(e^a - e^b) / (a - b) = e^{(a+b)/2} sinh(x)/x``, ``x = (a - b)/2``."""
    x = 0.5 * (s[..., :, None] - s[..., None, :])
    ax = np.abs(x)
    shc = _series(ax, lambda y: np.sinh(y) / y, (1.0, 1 / 6, 1 / 120))
    return np.exp(0.5 * (s[..., :, None] + s[..., None, :])) * shc


class SPDJacobi(Jacobi):
    """Affine-invariant metric: ``exp_P(V) = P expm(P^{-1} V)``, ``log_P(Q) = P logm(P^{-1} Q)``
    differentiated by the Daleckii–Krein formula (divided differences of ``exp`` and
    ``log``): with ``P = G G^T`` and ``G^{-1} X G^{-T} = W diag(s) W^T``, ``K = G W``,
    every derivative is ``K (F o (Ki dX Ki^T) + H o (Ki dP Ki^T)) K^T`` (``Ki = K^{-1}``)."""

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

    def acceleration(self, p, v, a):
        """The Levi-Civita correction ``a - (v p^{-1} v + v p^{-1} v) / 2``."""
        return self.covariant(p, v, v, a)
