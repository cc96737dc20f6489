"""Kendall's shape space of k landmarks in R^m."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._base import Manifold, _check_int, _size_tuple
from ._linalg import _finite_or_zero, _horizontal, _mT, _procrustes, _require_point_shape, _sym
from ._sphere import Sphere

__all__ = ["Kendall"]


class Kendall(Manifold):
    r"""Kendall's shape space :math:`\Sigma^k_m`: configurations of k landmarks
    in R^m modulo translation, scale and rotation.

    A point is a *pre-shape*: a ``(k, m)`` array ``X`` with centred columns
    (``X.sum(axis=0) == 0``) and unit Frobenius norm, standing for its orbit
    ``{X R : R in SO(m)}``.  Tangent vectors at ``X`` are horizontal ``(k, m)``
    arrays ``v``: centred, orthogonal to ``X`` and to the vertical space
    ``{X A : A skew}``, i.e. ``X^T v`` symmetric.  The metric is the Frobenius
    inner product, that of the pre-shape sphere.

    Parameters
    ----------
    k : int
        Number of landmarks (k >= 3).
    m : int
        Dimension of the ambient space (m >= 2).

    Notes
    -----
    * ``log_X(Y)``: `Y` is first rotated onto `X` by the optimal rotation
      ``R`` (orthogonal Procrustes with ``det R = +1``: the SVD of ``Y^T X`` with
      the smallest singular direction flipped when needed, refined by one Newton
      step for accuracy at tiny distances; for m = 2 this is the usual complex
      closed form, computed the same way); then the :class:`Sphere` logarithm
      of the pre-shape sphere from `X` to ``Y R`` is taken and projected onto the
      horizontal space (which removes only rounding: the aligned log is
      horizontal).
    * ``exp_X(v)`` is the pre-shape sphere exponential; for horizontal `v` it
      traces the horizontal lift of the shape-space geodesic and returns that
      particular pre-shape representative.
    * ``dist(X, Y) = arccos(max_R <X, Y R>_F)``, the (full) Procrustes distance
      (Kendall's rho), evaluated as ``2 atan2(|YR - X|, |YR + X|)``, accurate
      for nearby and for far shapes.  Its maximum is pi/2.
    * Injectivity radius: pi/2 for m = 2 (:math:`\Sigma^k_2` is the complex
      projective space :math:`CP^{k-2}` with the Fubini--Study metric of
      diameter pi/2).  For m >= 3 the shape space is singular at degenerate
      shapes and a horizontal geodesic from `X` stays minimizing only while
      ``X^T exp_X(t v)`` keeps every sum of two eigenvalues >= 0 (the
      optimality condition of ``R = I``).  By Ky Fan's inequality this holds for
      ``tan t < (mu_1 + mu_2) / (c sqrt(mu_m))``, with ``mu_1 <= mu_2 <= ... <= mu_m``
      the eigenvalues of ``X^T X`` and ``c = sqrt(2 (m - 2) / m)`` (the sum of the
      two smallest eigenvalues of the traceless symmetric ``X^T v`` is at least
      ``-c ||X^T v||_F >= -c sqrt(mu_m)`` for unit `v`);
      `injectivity_radius` returns this guaranteed lower bound (it tends to
      zero at degenerate, e.g. collinear, shapes).
    * At the cut locus (ties in the optimal rotation) the rotation is the one
      selected by LAPACK's SVD.  ``log(X, X)`` and ``dist(X, X)`` are exactly 0.

    References
    ----------
    .. [1] D. G. Kendall, D. Barden, T. K. Carne, H. Le, *Shape and Shape
       Theory*, Wiley (1999), Chapters 1 and 6.
    .. [2] N. Guigui, E. Maignant, A. Trouve, X. Pennec, "Parallel transport on
       Kendall shape spaces", GSI 2021, Section 2.

    Examples
    --------
    A configuration moved, scaled and rotated has the same shape:

    >>> import numpy as np
    >>> from manifit.manifolds import Kendall
    >>> M = Kendall(3, 2)
    >>> X = M.projection([[0., 0.], [1., 0.], [0., 1.]])
    >>> c, s = np.cos(0.3), np.sin(0.3)
    >>> Y = 2.0 * X @ np.array([[c, -s], [s, c]]) + 5.0     # same shape
    >>> bool(M.dist(X, M.projection(Y)) < 1e-7)
    True
    >>> Z = M.projection([[0., 0.], [1., 0.], [0.5, 1.]])
    >>> bool(np.isclose(M.dist(X, Z), np.linalg.norm(M.log(X, Z))))
    True
    """

    def __init__(self, k: int, m: int) -> None:
        k, m = _check_int(k, "k", 3), _check_int(m, "m", 2)
        self.k = k
        self.m = m
        self.point_shape = (k, m)
        self._sphere = Sphere(k * m - 1)

    def __repr__(self):
        return f"Kendall({self.k}, {self.m})"

    def __eq__(self, other):
        return type(self) is type(other) and (self.k, self.m) == (other.k, other.m)

    def __hash__(self):
        return hash(("Kendall", self.k, self.m))

    @property
    def dim(self):
        m = min(self.m, self.k - 1)      # k landmarks span at most k - 1 dimensions
        return m * (self.k - 1) - 1 - m * (m - 1) // 2

    # ------------------------------------------------------------ helpers
    def _flat(self, x):
        return x.reshape(x.shape[:-2] + (self.k * self.m,))

    def _unflat(self, x):
        return x.reshape(x.shape[:-1] + self.point_shape)

    def _align(self, x, y):
        """`y` rotated by the optimal R in SO(m): maximises <x, y R>."""
        x, y = np.broadcast_arrays(x, y)
        dr = _procrustes(_sym(_mT(x) @ x), _mT(y - x) @ x, special=True)   # R - I
        return y + y @ dr, x

    # ---------------------------------------------------------- interface
    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        v = np.asarray(v, dtype=float)
        return self._unflat(self._sphere.exp(self._flat(p), self._flat(v)))

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        ys, x = self._align(p, q)
        v = self._unflat(self._sphere.log(self._flat(x), self._flat(ys)))
        v = _horizontal(x, v)
        return np.where(np.all(x == q, axis=(-2, -1))[..., None, None], 0.0, v)

    def dist(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        ys, x = self._align(p, q)
        d = self._sphere.dist(self._flat(x), self._flat(ys))
        return np.where(np.all(x == q, axis=(-2, -1)), 0.0, d)[()]

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        """True where `p` is finite, centred (``max |column sum| <= atol``) and
        of unit Frobenius norm to within `atol`."""
        p = _require_point_shape(p, self.point_shape)
        finite, p = _finite_or_zero(p, 2)
        centred = np.max(np.abs(np.sum(p, axis=-2)), axis=-1) <= atol
        unit = np.abs(np.sqrt(np.sum(p * p, axis=(-2, -1))) - 1.0) <= atol
        return finite & centred & unit

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        """The pre-shape of a configuration: centred, then scaled to unit
        Frobenius norm (a configuration with all landmarks equal has none; it
        maps to NaN)."""
        x = np.asarray(x, dtype=float)
        x = x - np.mean(x, axis=-2, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            return x / np.sqrt(np.sum(x * x, axis=(-2, -1), keepdims=True))

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        """Pre-shapes of configurations with independent standard Gaussian
        landmarks (uniform on the pre-shape sphere)."""
        rng = np.random.default_rng(rng)
        return self.projection(rng.standard_normal(_size_tuple(size) + self.point_shape))

    def random_tangent(self, p: ArrayLike, rng: int | np.random.Generator | None = None,
                       scale: float = 1.0) -> NDArray[np.float64]:
        """Isotropic Gaussian in the horizontal space at `p` (a Gaussian matrix,
        centred, made orthogonal to `p`, then to the vertical space)."""
        rng = np.random.default_rng(rng)
        p = np.asarray(p, dtype=float)
        g = rng.standard_normal(p.shape)
        g = g - np.mean(g, axis=-2, keepdims=True)
        g = g - np.sum(p * g, axis=(-2, -1), keepdims=True) * p
        return scale * _horizontal(p, g)

    def injectivity_radius(self, p: ArrayLike) -> NDArray[np.float64]:
        """pi/2 for m = 2; for m >= 3 the lower bound of the class's Notes."""
        p = np.asarray(p, dtype=float)
        if self.m == 2:
            return np.full(p.shape[:-2], 0.5 * np.pi)
        mu = np.maximum(np.linalg.eigvalsh(_sym(_mT(p) @ p)), 0.0)
        c = np.sqrt(2.0 * (self.m - 2) / self.m)
        return np.arctan2(mu[..., 0] + mu[..., 1], c * np.sqrt(mu[..., -1]))
