"""Adapter from geomstats spaces to manifit manifolds (geomstats is optional)."""

from __future__ import annotations

from typing import Any

import math

import numpy as np

from ._base import Manifold, _size_tuple

__all__ = ["from_geomstats"]


def _require_geomstats():
    try:
        import geomstats  # noqa: F401
    except ImportError as exc:  # a broken install raises ImportError too
        raise ImportError(
            "from_geomstats needs the optional dependency geomstats "
            "(pip install geomstats); importing it failed: " + str(exc)
        ) from exc


class _GeomstatsManifold(Manifold):
    """A geomstats space seen through the manifit interface (base point first).

    geomstats writes the base point last (``metric.exp(tangent_vec,
    base_point)``, ``metric.log(point, base_point)``); the adapter swaps the
    arguments and converts the results to float ndarrays.
    """

    def __init__(self, space: Any) -> None:
        self.space = space
        self.point_shape = tuple(int(s) for s in space.shape)

    def __repr__(self):
        return f"from_geomstats({self.space!r})"

    def __eq__(self, other):
        return isinstance(other, _GeomstatsManifold) and other.space is self.space

    def __hash__(self):
        return id(self.space)

    @property
    def dim(self):
        d = getattr(self.space, "dim", None)
        return int(d) if d is not None else math.prod(self.point_shape)

    @property
    def _metric(self):
        return self.space.metric

    def _broadcast(self, *arrays):
        # geomstats broadcasts one point against a stack, not general shapes:
        # broadcast here, flatten the batch axes, restore them afterwards.
        arrays = [np.asarray(a, dtype=float) for a in arrays]
        k = self.point_ndim
        batch = np.broadcast_shapes(*(a.shape[:a.ndim - k] for a in arrays))
        flat = [np.broadcast_to(a, batch + self.point_shape).reshape((-1,) + self.point_shape)
                for a in arrays]
        if batch == ():
            flat = [f[0] for f in flat]
        return batch, flat

    def _out(self, batch, x, trailing):
        return np.asarray(x, dtype=float).reshape(batch + trailing)

    def exp(self, p, v):
        batch, (p, v) = self._broadcast(p, v)
        return self._out(batch, self._metric.exp(v, p), self.point_shape)

    def log(self, p, q):
        batch, (p, q) = self._broadcast(p, q)
        v = self._out(batch, self._metric.log(q, p), self.point_shape)
        same = np.all((p == q).reshape(batch + self.point_shape), axis=self._point_axes())
        return np.where(same.reshape(same.shape + (1,) * self.point_ndim), 0.0, v)

    def inner(self, p, u, v):
        if not hasattr(self._metric, "inner_product"):
            return super().inner(p, u, v)
        batch, (p, u, v) = self._broadcast(p, u, v)
        return self._out(batch, self._metric.inner_product(u, v, p), ())

    def dist(self, p, q):
        if not hasattr(self._metric, "dist"):
            return super().dist(p, q)
        batch, (p, q) = self._broadcast(p, q)
        d = self._out(batch, self._metric.dist(p, q), ())
        same = np.all((p == q).reshape(batch + self.point_shape), axis=self._point_axes())
        return np.where(same, 0.0, d)[()]

    def check_point(self, p, atol=1e-8):
        p = np.asarray(p, dtype=float)
        finite = super().check_point(p)
        if not hasattr(self.space, "belongs"):
            return finite
        batch, (ps,) = self._broadcast(np.where(
            finite.reshape(finite.shape + (1,) * self.point_ndim), p, 0.0))
        return finite & self._out(batch, self.space.belongs(ps, atol=atol), ()).astype(bool)

    def projection(self, x):
        if not hasattr(self.space, "projection"):
            return super().projection(x)
        batch, (x,) = self._broadcast(x)
        return self._out(batch, self.space.projection(x), self.point_shape)

    def random_point(self, rng=None, size=()):
        """``space.projection`` of a standard Gaussian ambient array drawn from
        `rng` (geomstats' own samplers use a global random state)."""
        rng = np.random.default_rng(rng)
        return self.projection(rng.standard_normal(_size_tuple(size) + self.point_shape))

    def random_tangent(self, p, rng=None, scale=1.0):
        """``space.to_tangent`` of a standard Gaussian ambient array, times
        `scale` (isotropic only where ``to_tangent`` is the orthogonal
        projection for the metric)."""
        if not hasattr(self.space, "to_tangent"):
            return super().random_tangent(p, rng, scale)
        rng = np.random.default_rng(rng)
        batch, (p,) = self._broadcast(p)
        g = rng.standard_normal(batch + self.point_shape).reshape(np.shape(p))
        return scale * self._out(batch, self.space.to_tangent(g, p), self.point_shape)

    def injectivity_radius(self, p):
        if not hasattr(self._metric, "injectivity_radius"):
            return super().injectivity_radius(p)
        batch, (p,) = self._broadcast(p)
        r = np.asarray(self._metric.injectivity_radius(p), dtype=float)
        return np.broadcast_to(r, batch).copy() if r.size == 1 else r.reshape(batch)


def from_geomstats(space: Any) -> Manifold:
    """Wrap a geomstats space as a manifit :class:`~manifit.manifolds.Manifold`.

    Parameters
    ----------
    space : geomstats space
        Any object with ``shape`` and ``metric.exp(tangent_vec, base_point)``,
        ``metric.log(point, base_point)`` (geomstats' argument order, base
        point last).  When present, ``metric.inner_product``, ``metric.dist``,
        ``metric.injectivity_radius``, ``belongs``, ``projection`` and
        ``to_tangent`` are used as well; otherwise manifit's defaults apply.

    Returns
    -------
    Manifold
        ``exp(p, v)``, ``log(p, q)``, ``inner(p, u, v)`` with the base point
        first, batched along any leading axes; ``log(p, p)`` exactly zero.

    Raises
    ------
    ImportError
        If geomstats is not installed (``pip install geomstats``).
    TypeError
        If `space` lacks ``shape`` or ``metric.exp``/``metric.log``.

    Notes
    -----
    geomstats is an optional dependency, imported only here.  Random points are
    drawn from the given `rng` and projected with ``space.projection`` (not
    geomstats' samplers, which use a global random state).

    Examples
    --------
    >>> from manifit.manifolds import from_geomstats
    >>> from geomstats.geometry.hypersphere import Hypersphere  # doctest: +SKIP
    >>> M = from_geomstats(Hypersphere(2))                      # doctest: +SKIP
    >>> M.dist([1., 0., 0.], [0., 1., 0.])                      # doctest: +SKIP
    np.float64(1.5707963267948966)
    """
    _require_geomstats()
    metric = getattr(space, "metric", None)
    missing = [name for name, ok in (
        ("shape", hasattr(space, "shape")),
        ("metric.exp", callable(getattr(metric, "exp", None))),
        ("metric.log", callable(getattr(metric, "log", None))),
    ) if not ok]
    if missing:
        raise TypeError(
            f"`space` must be a geomstats space with shape, metric.exp and metric.log; "
            f"{type(space).__name__!r} lacks {', '.join(missing)}."
        )
    return _GeomstatsManifold(space)
