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

What the fitting methods may know of a manifold beyond its maps -- its
closed-form differentials, tangent bases, regression model, flatness, what its
points are as rotations and the compiled layout of a point -- is declared by its
class (the "geometry" section of :class:`Manifold`) and read off the manifold
itself: no code outside :mod:`manifit.manifolds` asks for a manifold's class.
"""

from __future__ import annotations

import abc
from typing import Any, Protocol, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._docs import inherit_docs
from ._linalg import gram_basis

__all__ = ["Manifold"]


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
            The tangent vectors to measure, at `p`.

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
            True where the point is finite and on the manifold (the default
            checks finiteness only).

        Raises
        ------
        ValueError
            If the trailing axes of `p` are not ``point_shape`` (the default
            does not check them).

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Sphere
        >>> S2 = Sphere(2)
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
        """How close ``exp_p(v)`` comes to the cut locus: ``|v| / injectivity_radius(p)``.

        Parameters
        ----------
        p, v : array_like, shape=[..., *point_shape]
            Base points and tangent vectors at them.

        Returns
        -------
        ndarray, shape=[...]
            The ratio: >= 1 on or beyond the cut locus, 0 where the radius is infinite.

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

    # ------------------------------------------------------------- geometry
    # What a class declares of its geometry, read off the manifold by the methods;
    # inherited like exp and log, except ``kernel_kind`` (see below).

    #: True where ``exp(p, v) = p + v`` and ``log(p, q) = q - p`` with the ambient
    #: inner product (Euclidean space): the fits are the Euclidean spline itself.
    is_flat: bool = False
    #: True where the metric is the ambient inner product, up to a constant factor
    #: (an embedded manifold with the induced metric, or a flat one).
    ambient_metric: bool = False
    #: What the points are as rotations: ``"so3"`` (3 x 3 matrices), ``"quat"`` (unit
    #: quaternions ``(x, y, z, w)``), ``"se3"`` (4 x 4 rigid motions), or None.
    rotation_kind: str | None = None
    #: The layout of a point for the compiled kernels (:mod:`manifit.kernels`):
    #: ``"sphere"``, ``"quat"``, ``"so3"``, ``"se3"`` or ``"euclidean"`` (flat
    #: arrays, the blend's direct path), or None: the NumPy path.  Declared by a
    #: class for itself: a subclass, which may redefine any method, gets None.
    kernel_kind: str | None = None

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "kernel_kind" not in cls.__dict__:
            cls.kernel_kind = None
        inherit_docs(cls)

    def jacobi(self) -> Any:
        """The closed-form differentials of :meth:`exp` and :meth:`log`, or None.

        Returns
        -------
        object or None
            An object with ``exp_jvp(p, v, dp, dv)``, ``log_jvp(p, q, dp, dq)``,
            ``geodesic_jvp``, ``covariant`` and ``acceleration``; None (the
            default) where the manifold has none: the callers take finite differences.

        Examples
        --------
        >>> from manifit.manifolds import Grassmann, Sphere
        >>> Sphere(2).jacobi() is not None, Grassmann(4, 2).jacobi()
        (True, None)
        """
        return None

    def regression_model(self) -> Any:
        """The Jacobi fields of geodesic regression in closed form, or None.

        Returns
        -------
        object or None
            An object with ``basis(p)``, ``columns(p, v, tau, E, gam)`` and ``update(p,
            v, xi, eta)`` (see :func:`manifit.geodesic_regression`); None (the
            default): central finite differences and transport by the pole ladder.

        Examples
        --------
        >>> from manifit.manifolds import SO, Sphere
        >>> Sphere(2).regression_model() is not None, SO(4).regression_model()
        (True, None)
        """
        return None

    @property
    def basis_dim(self) -> int | None:
        """The number of vectors of :meth:`tangent_basis` (the dimension) where it is
        known without a point, else None (no ``dim``, or no ``random_tangent``)."""
        try:
            d = int(self.dim)
        except (NotImplementedError, AttributeError, TypeError):
            return None
        return None if type(self).random_tangent is Manifold.random_tangent else d

    def tangent_basis(self, p: ArrayLike, d: int | None = None) -> NDArray[np.float64]:
        """Orthonormal bases of the tangent spaces at `p`.

        Generic: ``d + 2`` tangent vectors :meth:`random_tangent` (fixed seed)
        orthonormalised with :meth:`inner` by the eigen-decomposition of their
        Gram matrix; without `d` (and ``dim``) the rank is found numerically
        (eigenvalues above 1e-10 of the largest).  Subclasses with closed forms
        override it.  The bases need not vary smoothly with `p`.

        Parameters
        ----------
        p : array_like, shape=[..., *point_shape]
            Base points.
        d : int, optional
            The number of vectors (default ``dim``; where that is unknown, the
            numerical rank).

        Returns
        -------
        ndarray, shape=[d, ..., *point_shape]
            ``E[j]`` the j-th basis vector at each point.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import SPD
        >>> M, p = SPD(2), np.eye(2)
        >>> E = M.tangent_basis(p)
        >>> G = [[float(M.inner(p, a, b)) for b in E] for a in E]
        >>> E.shape, bool(np.allclose(G, np.eye(3)))
        ((3, 2, 2), True)
        """
        return gram_basis(self, p, d)

    # ------------------------------------------------------------- conveniences
    def __eq__(self, other):
        return type(self) is type(other) and self.__dict__ == other.__dict__

    def __hash__(self):
        return hash((type(self).__name__, tuple(sorted(self.__dict__.items()))))

    def __repr__(self):
        args = ", ".join(repr(v) for k, v in self.__dict__.items() if k != "point_shape")
        return f"{type(self).__name__}({args})"


class _SupportsExpLog(Protocol):
    """What a user object needs to be accepted as a manifold (see :func:`as_manifold`)."""

    @property
    def point_shape(self) -> tuple[int, ...]: ...

    def exp(self, p: Any, v: Any) -> Any: ...

    def log(self, p: Any, q: Any) -> Any: ...


#: A :class:`Manifold`, or any object with ``exp``, ``log`` and ``point_shape``
#: (wrapped by :func:`as_manifold`): the type of the fitting functions' `M`.
ManifoldLike = Union[Manifold, _SupportsExpLog]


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
