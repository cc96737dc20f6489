"""Euclidean space R^shape: exp(p, v) = p + v, log(p, q) = q - p."""

from __future__ import annotations

import math
import operator

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._base import Manifold, _size_tuple

__all__ = ["Euclidean"]


class Euclidean(Manifold):
    """Euclidean space of arrays of a given shape.

    Parameters
    ----------
    *shape : int
        Shape of one point, e.g. ``Euclidean(3)`` for R^3 or ``Euclidean(2, 2)``
        for 2x2 matrices with the Frobenius metric.

    Examples
    --------
    >>> from manifit.manifolds import Euclidean
    >>> M = Euclidean(3)
    >>> M.log([0., 0., 0.], [1., 2., 2.]), M.dist([0., 0., 0.], [1., 2., 2.])
    (array([1., 2., 2.]), np.float64(3.0))
    """

    def __init__(self, *shape: int) -> None:
        if len(shape) == 0:
            raise ValueError("`shape` must have at least one dimension, e.g. Euclidean(3).")
        try:
            shape = tuple(operator.index(s) for s in shape)
        except TypeError:
            raise TypeError(f"`shape` must be integers; got {shape!r}.") from None
        if any(s < 1 for s in shape):
            raise ValueError(f"`shape` must be positive; got {shape!r}.")
        self.point_shape = shape

    # geometry (see Manifold)
    is_flat = True
    ambient_metric = True
    kernel_kind = "euclidean"

    def __repr__(self):
        return f"Euclidean({', '.join(map(str, self.point_shape))})"

    @property
    def dim(self):
        return math.prod(self.point_shape)

    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        return np.asarray(p, dtype=float) + np.asarray(v, dtype=float)

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        return np.asarray(q, dtype=float) - np.asarray(p, dtype=float)

    def dist(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        d = np.asarray(q, dtype=float) - np.asarray(p, dtype=float)
        return np.sqrt(np.sum(d * d, axis=self._point_axes()))

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        return np.asarray(x, dtype=float)

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        rng = np.random.default_rng(rng)
        return rng.standard_normal(_size_tuple(size) + self.point_shape)

    def random_tangent(self, p: ArrayLike, rng: int | np.random.Generator | None = None,
                       scale: float = 1.0) -> NDArray[np.float64]:
        rng = np.random.default_rng(rng)
        p = np.asarray(p, dtype=float)
        return scale * rng.standard_normal(p.shape)

    def regression_model(self):
        return EuclideanModel(self)

    def tangent_basis(self, p: ArrayLike, d: int | None = None) -> NDArray[np.float64]:
        # the unit vectors of the ambient coordinates
        p = np.asarray(p, dtype=float)
        ps = self.point_shape
        D = math.prod(ps)
        E = np.eye(D).reshape((D,) + (1,) * (p.ndim - len(ps)) + tuple(ps))
        return np.broadcast_to(E, (D,) + p.shape).copy()


class EuclideanModel:
    """Geodesic regression on a Euclidean space: the straight line ``p + tau v``,
    exactly linear in its parameters."""

    def __init__(self, M):
        self.M = M

    def basis(self, p):
        return self.M.tangent_basis(p)

    def columns(self, p, v, tau, E, gam):
        tt = np.asarray(tau).reshape(np.shape(tau) + (1,) * (p.ndim + 1))
        a = np.broadcast_to(E[None], (len(tau),) + E.shape)
        return np.concatenate([a, tt * E[None]], axis=1)

    def update(self, p, v, xi, eta):
        return p + xi, v + eta
