"""Products of manifolds, with points stored as flat concatenated arrays."""

from __future__ import annotations

from collections.abc import Sequence

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._base import Manifold, _size_tuple

__all__ = ["Product"]


class Product(Manifold):
    r"""The Riemannian product :math:`M_1 \times M_2 \times \cdots`.

    Parameters
    ----------
    *factors : Manifold
        The factor manifolds (at least one).

    Notes
    -----
    * Layout: a point (and a tangent vector) is a flat array of shape
      ``(N,)``, ``N = sum(prod(M_i.point_shape))``, concatenating the points
      of the factors, each ravelled in C order:
      ``x = concatenate([x_1.ravel(), x_2.ravel(), ...])`` per batch entry.
      :meth:`split` returns the factor arrays with their own shapes,
      :meth:`join` builds a product array from them.
    * Every operation acts factorwise: ``exp``, ``log``, ``projection``, random
      sampling; ``inner = sum_i inner_i``, ``dist = sqrt(sum_i dist_i^2)``;
      ``check_point`` is the conjunction and ``injectivity_radius`` the minimum
      over the factors.  Cut-locus choices are those of the factors.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import Product, Sphere, Euclidean
    >>> M = Product(Sphere(2), Euclidean(2))
    >>> M.point_shape
    (5,)
    >>> x = M.join([np.array([1., 0., 0.]), np.array([3., 4.])])
    >>> x
    array([1., 0., 0., 3., 4.])
    >>> [a.shape for a in M.split(np.stack([x, x]))]
    [(2, 3), (2, 2)]
    >>> y = M.join([np.array([0., 1., 0.]), np.array([0., 0.])])
    >>> bool(np.isclose(M.dist(x, y), np.hypot(np.pi / 2, 5.)))
    True
    """

    def __init__(self, *factors: Manifold) -> None:
        if len(factors) == 0:
            raise ValueError("`factors` must contain at least one manifold, e.g. Product(Sphere(2), SO(3)).")
        for i, f in enumerate(factors):
            if not isinstance(f, Manifold):
                raise TypeError(
                    f"`factors` must be manifit Manifolds; factors[{i}] is {type(f).__name__!r}."
                )
        self.factors = tuple(factors)
        sizes = [math.prod(f.point_shape) for f in self.factors]
        self._offsets = tuple(int(o) for o in np.cumsum([0] + sizes))
        self.point_shape = (self._offsets[-1],)

    def __repr__(self):
        return f"Product({', '.join(map(repr, self.factors))})"

    def __eq__(self, other):
        return type(self) is type(other) and self.factors == other.factors

    def __hash__(self):
        return hash(("Product", self.factors))

    @property
    def dim(self):
        return sum(f.dim for f in self.factors)

    # ------------------------------------------------------------ layout
    def split(self, x: ArrayLike) -> list[NDArray[np.float64]]:
        """The factor arrays of `x`.

        Parameters
        ----------
        x : array_like, shape=[..., N]

        Returns
        -------
        list of ndarray
            The i-th has shape ``(..., *factors[i].point_shape)`` (views of `x`
            where possible).

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Product, SO, Euclidean
        >>> M = Product(SO(3), Euclidean(3))
        >>> x = M.random_point(0, size=4)
        >>> [a.shape for a in M.split(x)]
        [(4, 3, 3), (4, 3)]
        >>> np.array_equal(M.join(M.split(x)), x)
        True
        """
        x = np.asarray(x, dtype=float)
        if x.ndim < 1 or x.shape[-1] != self.point_shape[0]:
            raise ValueError(
                f"`x` must have shape (..., {self.point_shape[0]}) (point_shape = "
                f"{self.point_shape}); got x.shape = {x.shape}."
            )
        o = self._offsets
        return [x[..., o[i]:o[i + 1]].reshape(x.shape[:-1] + f.point_shape)
                for i, f in enumerate(self.factors)]

    def join(self, parts: Sequence[ArrayLike], tangent: bool = False) -> NDArray[np.float64]:
        """The product array of the factor arrays `parts` (batch axes broadcast).

        Parameters
        ----------
        parts : sequence of array_like
            ``parts[i]`` of shape ``(..., *factors[i].point_shape)``.
        tangent : bool, optional
            Whether the parts are tangent vectors (the same layout as points on
            a product; :meth:`SE3.join` differs).

        Returns
        -------
        ndarray, shape=[..., N]
            The factor arrays ravelled and concatenated along the last axis.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Product, SO, Euclidean
        >>> M = Product(SO(3), Euclidean(3))
        >>> x = M.join([np.eye(3), np.array([[1., 2., 3.], [4., 5., 6.]])])   # broadcast
        >>> x.shape
        (2, 12)
        >>> x[1, 9:]
        array([4., 5., 6.])
        """
        if len(parts) != len(self.factors):
            raise ValueError(
                f"`parts` must have one array per factor ({len(self.factors)}); got {len(parts)}."
            )
        arrays = [np.asarray(a, dtype=float) for a in parts]
        batch = []
        for i, (a, f) in enumerate(zip(arrays, self.factors)):
            k = len(f.point_shape)
            if a.ndim < k or a.shape[a.ndim - k:] != f.point_shape:
                raise ValueError(
                    f"`parts[{i}]` must have shape (..., {', '.join(map(str, f.point_shape))}); "
                    f"got parts[{i}].shape = {a.shape}."
                )
            batch.append(a.shape[:a.ndim - k])
        shape = np.broadcast_shapes(*batch)
        return np.concatenate(
            [np.broadcast_to(a, shape + f.point_shape).reshape(shape + (math.prod(f.point_shape),))
             for a, f in zip(arrays, self.factors)], axis=-1)

    def _map(self, fun, *arrays):
        split = [self.split(a) for a in arrays]
        return [fun(f, *(s[i] for s in split)) for i, f in enumerate(self.factors)]

    # --------------------------------------------------------- interface
    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        return self.join(self._map(lambda f, a, b: f.exp(a, b), p, v))

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        return self.join(self._map(lambda f, a, b: f.log(a, b), p, q))

    def inner(self, p: ArrayLike, u: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        parts = self._map(lambda f, a, b, c: f.inner(a, b, c), p, u, v)
        out = np.asarray(parts[0], dtype=float)
        for part in parts[1:]:
            out = out + part
        return out

    def dist(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        d = self._map(lambda f, a, b: f.dist(a, b), p, q)
        return np.sqrt(sum(di * di for di in d))

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        """Conjunction of the factors' checks."""
        ok = self._map(lambda f, a: f.check_point(a, atol), p)
        return np.logical_and.reduce(ok) if len(ok) > 1 else ok[0]

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        return self.join(self._map(lambda f, a: f.projection(a), x))

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        rng = np.random.default_rng(rng)
        size = _size_tuple(size)
        return self.join([f.random_point(rng, size) for f in self.factors])

    def random_tangent(self, p: ArrayLike, rng: int | np.random.Generator | None = None,
                       scale: float = 1.0) -> NDArray[np.float64]:
        rng = np.random.default_rng(rng)
        return self.join(self._map(lambda f, a: f.random_tangent(a, rng, scale), p))

    def injectivity_radius(self, p: ArrayLike) -> NDArray[np.float64]:
        r = self._map(lambda f, a: np.asarray(f.injectivity_radius(a), dtype=float), p)
        return np.minimum.reduce(r) if len(r) > 1 else r[0]

    def cut_locus_ratio(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """Largest, over the factors, of each factor's ``|v_i| / r_i(p_i)``: how
        close ``exp_p(v)`` is to the cut locus (which, on a product, is reached
        when one factor reaches its own; a long Euclidean factor never does).
        Shapes as :meth:`norm`; 0 where every factor's radius is infinite."""
        return np.maximum.reduce(self._map(_factor_ratio, p, v))

    def compact_parts(self, p: ArrayLike) -> list[tuple[Manifold, NDArray[np.float64]]]:
        """The parts of the factors where a geodesic can reach a cut locus (those of
        finite injectivity radius, the rotations of SE3), with the points' components."""
        out: list[tuple[Manifold, NDArray[np.float64]]] = []
        for f, a in zip(self.factors, self.split(p)):
            parts = getattr(f, "compact_parts", None)
            if parts is not None:
                out.extend(parts(a))
            elif np.any(np.isfinite(np.asarray(f.injectivity_radius(a), dtype=float))):
                out.append((f, np.asarray(a, dtype=float)))
        return out


def _factor_ratio(M, p, v):
    """``|v| / injectivity_radius(p)`` on `M` (per factor on products)."""
    own = getattr(M, "cut_locus_ratio", None)
    if own is not None:
        return np.asarray(own(p, v), dtype=float)
    radius = np.asarray(M.injectivity_radius(p), dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.asarray(M.norm(p, v), dtype=float) / radius
    return np.where(np.isfinite(radius), r, 0.0)
