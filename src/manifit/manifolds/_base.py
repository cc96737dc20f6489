"""The manifold interface shared by every manifold of manifit.

A manifold is a small immutable object; points and tangent vectors are plain
NumPy arrays.  Points have shape ``(*batch, *point_shape)`` and tangent vectors
are stored in ambient coordinates with the point's shape.  Every operation
broadcasts along the leading (batch) axes.  The base point always comes first:
``exp(p, v)``, ``log(p, q)``, ``inner(p, u, v)``.

Only :meth:`Manifold.exp`, :meth:`Manifold.log` and ``point_shape`` are
required; everything else has a default built from them (``dist = norm(log)``,
``geodesic = exp(t log)``, ...).  There are no checks inside ``exp`` and
``log`` (they are the hot path): the fitting functions validate their input once,
at the API boundary, with :meth:`Manifold.check_point`.
"""

from __future__ import annotations

import abc
import math
from typing import Any, Protocol, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Manifold", "as_manifold"]


class Manifold(abc.ABC):
    """Abstract Riemannian manifold with exponential and logarithm maps.

    Subclasses must define ``point_shape`` (a tuple) and implement :meth:`exp`
    and :meth:`log`.  Optional methods that a subclass does not provide raise a
    :class:`NotImplementedError` naming the class and the method.

    Notes
    -----
    The default metric is the Euclidean inner product of the ambient
    coordinates, ``inner(p, u, v) = sum(u * v)`` over the point axes; a
    subclass with another metric overrides :meth:`inner`.

    Examples
    --------
    A user-defined manifold needs ``point_shape``, ``exp`` and ``log``:

    >>> import numpy as np
    >>> from manifit.manifolds import Manifold
    >>> class Plane(Manifold):
    ...     point_shape = (2,)
    ...     def exp(self, p, v):
    ...         return np.asarray(p, dtype=float) + v
    ...     def log(self, p, q):
    ...         return np.asarray(q, dtype=float) - p
    >>> float(Plane().dist(np.zeros(2), np.array([3.0, 4.0])))
    5.0
    """

    #: Shape of one point (and of one tangent vector, in ambient coordinates).
    point_shape: tuple = ()

    # ------------------------------------------------------------------ required
    @abc.abstractmethod
    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """Riemannian exponential ``exp_p(v)``.

        Parameters
        ----------
        p : array_like, shape=[..., *point_shape]
            Base points.
        v : array_like, shape=[..., *point_shape]
            Tangent vectors at `p` (broadcast against `p`).

        Returns
        -------
        q : ndarray, shape=[..., *point_shape]
            The end points at time 1 of the geodesics leaving `p` with velocity `v`.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> S2 = Sphere(2)
        >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
        >>> S2.exp(p, np.array([0., np.pi / 2, 0.])).round(12)
        array([0., 1., 0.])
        """

    @abc.abstractmethod
    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        """Riemannian logarithm ``log_p(q)``: the initial velocity of the
        minimizing geodesic from `p` to `q`.

        ``log(p, p)`` is exactly zero.  At the cut locus of `p` the result is a
        documented deterministic choice (see the subclass).

        Parameters
        ----------
        p, q : array_like, shape=[..., *point_shape]
            Base points and end points (broadcast against each other).

        Returns
        -------
        v : ndarray, shape=[..., *point_shape]
            Tangent vectors at `p`, with ``exp(p, v) = q``.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> S2 = Sphere(2)
        >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
        >>> (S2.log(p, q) / np.pi).round(12)
        array([0. , 0.5, 0. ])
        """

    # ---------------------------------------------------------------- defaults
    @property
    def point_ndim(self) -> int:
        """Number of trailing axes of one point."""
        return len(self.point_shape)

    @property
    def dim(self) -> int:
        """Intrinsic dimension of the manifold."""
        raise NotImplementedError(f"{type(self).__name__}.dim is not implemented.")

    def _point_axes(self):
        return tuple(range(-self.point_ndim, 0))

    def inner(self, p: ArrayLike, u: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """Riemannian inner product ``<u, v>_p``.

        Parameters
        ----------
        p : array_like, shape=[..., *point_shape]
            Base points.
        u, v : array_like, shape=[..., *point_shape]
            Tangent vectors at `p`.

        Returns
        -------
        ndarray, shape=[...]
            The inner products (the ambient ``sum(u * v)`` by default).

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> S2 = Sphere(2)
        >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
        >>> float(S2.inner(p, np.array([0., 1., 2.]), np.array([0., 3., 1.])))
        5.0
        """
        u = np.asarray(u, dtype=float)
        v = np.asarray(v, dtype=float)
        return np.sum(u * v, axis=self._point_axes())

    def norm(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """Riemannian norm ``||v||_p = sqrt(max(<v, v>_p, 0))``.

        Parameters
        ----------
        p : array_like, shape=[..., *point_shape]
            Base points.
        v : array_like, shape=[..., *point_shape]
            Tangent vectors at `p`.

        Returns
        -------
        ndarray, shape=[...]
            The norms, never NaN for a rounding-negative ``<v, v>``.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> S2 = Sphere(2)
        >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
        >>> float(S2.norm(p, np.array([0., 3., 4.])))
        5.0
        """
        return np.sqrt(np.maximum(self.inner(p, v, v), 0.0))

    def dist(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        """Riemannian distance, ``norm(p, log(p, q))`` by default.

        Parameters
        ----------
        p, q : array_like, shape=[..., *point_shape]
            Points (broadcast against each other).

        Returns
        -------
        ndarray, shape=[...]
            The geodesic distances.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> S2 = Sphere(2)
        >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
        >>> float(S2.dist(p, q) / np.pi)
        0.5
        """
        return self.norm(p, self.log(p, q))

    def geodesic(self, p: ArrayLike, q: ArrayLike, t: ArrayLike) -> NDArray[np.float64]:
        """Point at time `t` on the minimizing geodesic from `p` (t=0) to `q` (t=1).

        Parameters
        ----------
        p, q : array_like, shape=[..., *point_shape]
        t : array_like, shape=[...]
            Times, broadcast against the batch axes of `p` and `q`.

        Returns
        -------
        ndarray, shape=[..., *point_shape]
            ``exp(p, t * log(p, q))``.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> S2 = Sphere(2)
        >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
        >>> S2.geodesic(p, q, 0.5).round(6)
        array([0.707107, 0.707107, 0.      ])
        """
        t = np.asarray(t, dtype=float)
        v = self.log(p, q)
        return self.exp(p, t.reshape(t.shape + (1,) * self.point_ndim) * v)

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        """Which of the points `p` lie on the manifold, to within `atol`.

        Parameters
        ----------
        p : array_like, shape=[..., *point_shape]
            Candidate points.
        atol : float
            Absolute tolerance of the manifold's constraint.

        Returns
        -------
        ndarray of bool, shape=[...]
            True where the point is finite and on the manifold.  The default
            checks finiteness only; subclasses add their own constraint.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> S2 = Sphere(2)
        >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
        >>> S2.check_point(np.array([[1., 0., 0.], [1., 1., 0.]]))
        array([ True, False])
        """
        p = np.asarray(p, dtype=float)
        return np.all(np.isfinite(p), axis=self._point_axes())

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        """Closest point of the manifold to the ambient array `x`.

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
        >>> S2 = Sphere(2)
        >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
        >>> S2.projection(np.array([0., 3., 4.]))
        array([0. , 0.6, 0.8])
        """
        raise NotImplementedError(f"{type(self).__name__}.projection is not implemented.")

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        """Random points of shape ``(*size, *point_shape)``.

        Parameters
        ----------
        rng : int, numpy.random.Generator or None
            Seed or generator (``np.random.default_rng(rng)``).
        size : int, tuple of int or None
            Batch shape; ``()`` (the default) gives one point.

        Returns
        -------
        ndarray, shape=[*size, *point_shape]
            The points, drawn from a distribution documented by the subclass.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> S2 = Sphere(2)
        >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
        >>> x = S2.random_point(np.random.default_rng(0), size=4)
        >>> x.shape, bool(np.all(S2.check_point(x)))
        ((4, 3), True)
        """
        raise NotImplementedError(f"{type(self).__name__}.random_point is not implemented.")

    def random_tangent(self, p: ArrayLike, rng: int | np.random.Generator | None = None,
                       scale: float = 1.0) -> NDArray[np.float64]:
        """Random tangent vectors at `p`: an isotropic Gaussian whose coordinates
        in an orthonormal basis of the tangent space have standard deviation
        `scale`.

        Parameters
        ----------
        p : array_like, shape=[..., *point_shape]
            Base points.
        rng : int, numpy.random.Generator or None
            Seed or generator (``np.random.default_rng(rng)``).
        scale : float
            Standard deviation of each coordinate.

        Returns
        -------
        ndarray, shape=[..., *point_shape]
            Tangent vectors at `p`.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> S2 = Sphere(2)
        >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
        >>> v = S2.random_tangent(p, np.random.default_rng(0), scale=0.1)
        >>> float(S2.inner(p, p, v))
        0.0
        """
        raise NotImplementedError(f"{type(self).__name__}.random_tangent is not implemented.")

    def injectivity_radius(self, p: ArrayLike) -> NDArray[np.float64]:
        """Injectivity radius at `p` (``inf`` by default).

        Parameters
        ----------
        p : array_like, shape=[..., *point_shape]
            Points.

        Returns
        -------
        ndarray, shape=[...]
            The largest radius within which ``exp_p`` is a diffeomorphism.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> S2 = Sphere(2)
        >>> p, q = np.array([1., 0., 0.]), np.array([0., 1., 0.])
        >>> float(S2.injectivity_radius(p) / np.pi)
        1.0
        """
        p = np.asarray(p, dtype=float)
        return np.full(p.shape[: p.ndim - self.point_ndim], np.inf)

    def cut_locus_ratio(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """How close ``exp_p(v)`` comes to the cut locus, ``|v| / injectivity_radius(p)``
        (0 where the radius is infinite; SE3 and products measure their compact part,
        which their ``compact_parts(p)`` gives).

        Parameters
        ----------
        p, v : array_like, shape=[..., *point_shape]
            Base points and tangent vectors at them.

        Returns
        -------
        ndarray, shape=[...]
            The ratio, >= 1 on or beyond the cut locus.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> float(Sphere(2).cut_locus_ratio([1., 0., 0.], [0., np.pi / 2, 0.]))
        0.5
        """
        radius = np.asarray(self.injectivity_radius(p), dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.asarray(self.norm(p, v), dtype=float) / radius
        return np.where(np.isfinite(radius), r, 0.0)

    # ------------------------------------------------------------- conveniences
    def __eq__(self, other):
        return type(self) is type(other) and self.__dict__ == other.__dict__

    def __hash__(self):
        return hash((type(self).__name__, tuple(sorted(self.__dict__.items()))))

    def __repr__(self):
        args = ", ".join(repr(v) for k, v in self.__dict__.items() if k != "point_shape")
        return f"{type(self).__name__}({args})"


class _UserManifold(Manifold):
    """Adapter for a user object that provides ``exp``, ``log`` and ``point_shape``.

    Optional methods the object provides (``inner``, ``dist``, ``check_point``,
    ``injectivity_radius``, ...) are used; the others fall back to the defaults
    of :class:`Manifold` (Euclidean ambient inner product, infinite injectivity
    radius, finiteness check only).
    """

    _OPTIONAL = ("inner", "norm", "dist", "geodesic", "check_point", "projection",
                 "random_point", "random_tangent", "injectivity_radius", "transport")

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


class _SupportsExpLog(Protocol):
    """What a user object needs to be accepted as a manifold (see :func:`as_manifold`)."""

    @property
    def point_shape(self) -> tuple[int, ...]: ...

    def exp(self, p: Any, v: Any) -> Any: ...

    def log(self, p: Any, q: Any) -> Any: ...


#: A :class:`Manifold`, or any object with ``exp``, ``log`` and ``point_shape``
#: (wrapped by :func:`as_manifold`): the type of the fitting functions' `M`.
ManifoldLike = Union[Manifold, _SupportsExpLog]


def _expand(a, ndim):
    """Append `ndim` singleton axes to `a` (for broadcasting scalars per point)."""
    a = np.asarray(a)
    return a.reshape(a.shape + (1,) * ndim)


def _size_tuple(size):
    """Normalise a NumPy-style `size` (None, int or tuple of ints) to a tuple."""
    if size is None:
        return ()
    if np.ndim(size) == 0:
        return (int(size),)
    return tuple(int(s) for s in size)


def _check_int(value, name, minimum):
    """An integer argument of a manifold constructor, at least `minimum`."""
    import operator

    try:
        value = operator.index(value)
    except TypeError:
        raise TypeError(f"`{name}` must be an integer; got {value!r}.") from None
    if value < minimum:
        raise ValueError(f"`{name}` must be >= {minimum}; got {name} = {value}.")
    return value
