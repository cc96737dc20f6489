"""The adapter that lets any object with ``exp``, ``log`` and ``point_shape`` be
a manifold of manifit (:func:`as_manifold`)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ._base import Manifold

__all__ = ["as_manifold"]


class _UserManifold(Manifold):
    """Adapter for a user object that provides ``exp``, ``log`` and ``point_shape``.

    Optional methods the object provides (``inner``, ``dist``, ``check_point``,
    ``injectivity_radius``, ...) are used; the others fall back to the defaults
    of :class:`Manifold` (Euclidean ambient inner product, infinite injectivity
    radius, finiteness check only).
    """

    _OPTIONAL = ("inner", "norm", "dist", "geodesic", "check_point", "projection",
                 "random_point", "random_tangent", "injectivity_radius", "transport")

    #: No tangent bases for the developed lift: the object's ``dim`` is not verified.
    basis_dim = None

    def __init__(self, obj):
        self.obj = obj
        self.point_shape = tuple(int(s) for s in obj.point_shape)
        for name in self._OPTIONAL:
            if callable(getattr(obj, name, None)):
                setattr(self, "_user_" + name, getattr(obj, name))

    def exp(self, p, v):
        return np.asarray(self.obj.exp(p, v), dtype=float)

    def log(self, p, q):
        return np.asarray(self.obj.log(p, q), dtype=float)

    @property
    def dim(self):
        if hasattr(self.obj, "dim"):
            return int(self.obj.dim)
        return math.prod(self.point_shape)

    def __getattribute__(self, name):
        if name in _UserManifold._OPTIONAL:
            d = object.__getattribute__(self, "__dict__")
            if "_user_" + name in d:
                return d["_user_" + name]
        return object.__getattribute__(self, name)

    def __eq__(self, other):
        return isinstance(other, _UserManifold) and other.obj is self.obj

    def __hash__(self):
        return id(self.obj)

    def __repr__(self):
        return f"as_manifold({self.obj!r})"


def as_manifold(obj: Any) -> Manifold:
    """Return `obj` as a :class:`Manifold`.

    A :class:`Manifold` is returned unchanged; any other object with ``exp``,
    ``log`` and ``point_shape`` is wrapped so that every fitting method accepts it.

    Parameters
    ----------
    obj : Manifold or object
        A manifold, or an object with ``exp(p, v)``, ``log(p, q)`` and
        ``point_shape``; its optional methods (``inner``, ``dist``,
        ``check_point``, ``injectivity_radius``, ...) are used where present.

    Returns
    -------
    Manifold
        `obj` itself, or an adapter whose missing methods fall back to the
        defaults of :class:`Manifold`.

    Raises
    ------
    TypeError
        If `obj` lacks ``exp``, ``log`` or ``point_shape``.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import as_manifold
    >>> class Line:
    ...     point_shape = (1,)
    ...     def exp(self, p, v):
    ...         return np.asarray(p) + v
    ...     def log(self, p, q):
    ...         return np.asarray(q) - p
    >>> M = as_manifold(Line())
    >>> float(M.dist(np.array([1.0]), np.array([4.0])))
    3.0
    >>> as_manifold(M) is M
    True
    """
    if isinstance(obj, Manifold):
        return obj
    missing = [a for a in ("exp", "log", "point_shape") if not hasattr(obj, a)]
    if missing:
        raise TypeError(
            f"`M` must be a manifit Manifold or provide exp, log and point_shape; "
            f"{type(obj).__name__!r} lacks {', '.join(missing)}."
        )
    return _UserManifold(obj)
