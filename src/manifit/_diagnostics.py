"""Diagnostics: accelerations, the objective, and an exp/log counting manifold."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validation import check_problem
from .manifolds import Manifold, as_manifold
from .methods._curve import ManifoldCurve

__all__ = ["finite_difference_acceleration", "mean_squared_acceleration",
           "acceleration_norm", "objective", "CountingManifold"]


def _check_curve(curve):
    if not isinstance(curve, ManifoldCurve):
        raise TypeError(f"`curve` must be a manifit curve; got {type(curve).__name__}.")


def _check_num(num):
    if isinstance(num, (bool, np.bool_)) or not isinstance(num, (int, np.integer)):
        raise TypeError(f"`num` must be an integer; got {type(num).__name__}.")
    if num < 3:
        raise ValueError(f"`num` must be >= 3; got num = {num}.")
    return int(num)


def finite_difference_acceleration(curve: ManifoldCurve,
                                   num: int = 1000) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    r"""Second-order manifold finite differences of Section 7.3 (Boumal & Absil 2011).

    On the grid ``s = linspace(t[0], t[-1], num)``, at the interior points,

    .. math::

        \ddot B(s_i) \approx \frac{\log_{B(s_i)} B(s_{i+1}) + \log_{B(s_i)} B(s_{i-1})}{\Delta s^2}.

    Parameters
    ----------
    curve : ManifoldCurve
        A fitted curve.
    num : int, optional
        Number of grid points (at least 3), default 1000.

    Returns
    -------
    s : ndarray, shape (num - 2,)
        The interior grid points.
    acc : ndarray, shape (num - 2, *batch_shape, *point_shape)
        The accelerations, tangent vectors at ``B(s)``.

    Examples
    --------
    Of a grid of 9 points, the 7 inner ones:

    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Euclidean
    >>> t = np.arange(5.0)
    >>> curve = manifit.make_interp_spline(Euclidean(1), t, (t ** 2)[:, None])
    >>> s, acc = manifit.finite_difference_acceleration(curve, num=9)
    >>> s.shape, acc.shape
    ((7,), (7, 1))
    """
    _check_curve(curve)
    num = _check_num(num)
    lo, hi = curve.domain
    s = np.linspace(lo, hi, num)
    b = curve(s)
    M = curve.manifold
    ds = s[1] - s[0]
    acc = (M.log(b[1:-1], b[2:]) + M.log(b[1:-1], b[:-2])) / ds ** 2
    return s[1:-1], acc


def mean_squared_acceleration(curve: ManifoldCurve, num: int = 1000) -> NDArray[np.float64]:
    r"""Estimate of :math:`\int_{t_0}^{t_n} \|D^2 B/dt^2\|^2\,dt`.

    The finite-difference accelerations of :func:`finite_difference_acceleration`
    on ``num`` points are squared (Riemannian norm) and summed times the step
    ``Δs``.  The error is O(Δs) because the acceleration jumps at the knots of a
    C^1 curve.

    Parameters
    ----------
    curve, num
        As for :func:`finite_difference_acceleration`.

    Returns
    -------
    ndarray, shape ``batch_shape``
        The estimated integral of the squared acceleration.

    Examples
    --------
    A straight line has none:

    >>> import manifit
    >>> from manifit.manifolds import Euclidean
    >>> curve = manifit.make_interp_spline(Euclidean(1), [0.0, 1.0, 2.0], [[0.0], [1.0], [2.0]])
    >>> float(manifit.mean_squared_acceleration(curve)) < 1e-12
    True
    """
    s, acc = finite_difference_acceleration(curve, num)
    M = curve.manifold
    b = curve(s)
    return np.sum(M.norm(b, acc) ** 2, axis=0) * (s[1] - s[0])


def acceleration_norm(curve: ManifoldCurve, num: int = 100) -> NDArray[np.float64]:
    r"""The acceleration metric of the paper's Section 7.1:
    :math:`\sqrt{\sum_i \|\ddot B(s_i)\|^2}` over the interior points of
    ``linspace(t[0], t[-1], num)`` (neither an integral nor a mean; with
    ``num = 100`` it reproduces the paper's numbers).

    Parameters
    ----------
    curve, num
        As for :func:`finite_difference_acceleration` (here `num` defaults to 100).

    Returns
    -------
    ndarray, shape ``batch_shape``
        The root sum of squared finite-difference accelerations.

    Examples
    --------
    That of a parabola:

    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Euclidean
    >>> t = np.arange(5.0)
    >>> curve = manifit.make_interp_spline(Euclidean(1), t, (t ** 2)[:, None])
    >>> float(manifit.acceleration_norm(curve, num=20)) > 0
    True
    """
    s, acc = finite_difference_acceleration(curve, num)
    M = curve.manifold
    return np.sqrt(np.sum(M.norm(curve(s), acc) ** 2, axis=0))


def objective(curve: ManifoldCurve, t: ArrayLike, y: ArrayLike, w: ArrayLike | None = None,
              lam: float | None = None, num: int = 2000) -> NDArray[np.float64]:
    r"""Value of the smoothing objective for `curve` and the data (SciPy convention):

    .. math::

        \sum_i w_i\, d^2(B(t_i), y_i) + \mathrm{lam} \int \|D^2 B/dt^2\|^2 dt,

    with the integral estimated by :func:`mean_squared_acceleration` on `num`
    points.

    Parameters
    ----------
    curve : ManifoldCurve
        A fitted curve.
    t : array_like, shape (n,)
        Data times.
    y : array_like, shape (n, *batch, *point_shape)
        Data points.
    w : array_like, shape (n,), optional
        Weights (default ones).
    lam : float, optional
        Weight of the roughness term; defaults to ``curve.lam``.
    num : int, optional
        Grid points of the acceleration integral (default 2000).

    Returns
    -------
    ndarray, shape ``batch_shape``
        The objective value.

    Examples
    --------
    An interpolating curve has zero data term, so with ``lam=0`` the objective
    vanishes:

    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.arange(4.0)
    >>> y = np.stack([np.cos(t / 2), np.sin(t / 2)], axis=-1)
    >>> curve = manifit.make_interp_spline(Sphere(1), t, y)
    >>> float(manifit.objective(curve, t, y, lam=0.0)) < 1e-20
    True
    """
    _check_curve(curve)
    p = check_problem(curve.manifold, t, y, w, lam, origin=curve.time_origin)
    M, t, y, w = p.M, p.t, p.y, p.w
    lam = curve.lam if p.lam is None else p.lam
    d2 = M.dist(curve(t), y) ** 2
    fit = np.tensordot(w, d2, axes=(0, 0))
    if lam == 0:
        return fit
    return fit + lam * mean_squared_acceleration(curve, num)


class CountingManifold(Manifold):
    """Wrap a manifold and count the points passed through ``exp`` and ``log``.

    Each call adds the number of points it processes (the broadcast batch size),
    so that ``counts / number_of_times`` is the cost per evaluation time (the
    paper's Table 2).  Every other method is delegated.

    Parameters
    ----------
    base : Manifold or manifold-like
        The manifold whose ``exp`` and ``log`` are counted.

    Examples
    --------
    >>> import numpy as np, manifit
    >>> from manifit.manifolds import Sphere
    >>> M = CountingManifold(Sphere(2))
    >>> _ = M.exp(np.array([[1., 0, 0]] * 4), np.zeros((4, 3)))
    >>> M.counts
    {'exp': 4, 'log': 0}
    """

    def __init__(self, base):
        self.base = as_manifold(base)
        self.point_shape = tuple(self.base.point_shape)
        self.counts = {"exp": 0, "log": 0}
        if callable(getattr(self.base, "transport", None)):
            self.transport = self.base.transport   # passed through, not counted

    def reset(self) -> None:
        """Set both counts to zero.

        Returns
        -------
        None

        Examples
        --------
        >>> import numpy as np
        >>> from manifit import CountingManifold
        >>> from manifit.manifolds import Sphere
        >>> M = CountingManifold(Sphere(2))
        >>> _ = M.log(np.array([1., 0, 0]), np.array([0., 1, 0]))
        >>> M.reset()
        >>> M.counts
        {'exp': 0, 'log': 0}
        """
        self.counts = {"exp": 0, "log": 0}

    def _count(self, key, a, b):
        k = self.base.point_ndim
        shp = np.broadcast_shapes(np.shape(a)[:np.ndim(a) - k], np.shape(b)[:np.ndim(b) - k])
        self.counts[key] += int(np.prod(shp))

    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        self._count("exp", p, v)
        return self.base.exp(p, v)

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        self._count("log", p, q)
        return self.base.log(p, q)

    @property
    def dim(self):
        return self.base.dim

    @property
    def rotation_kind(self):
        return self.base.rotation_kind

    def inner(self, p: ArrayLike, u: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        return self.base.inner(p, u, v)

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        return self.base.check_point(p, atol)

    def injectivity_radius(self, p: ArrayLike) -> NDArray[np.float64]:
        return self.base.injectivity_radius(p)

    def cut_locus_ratio(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        return self.base.cut_locus_ratio(p, v)

    def compact_parts(self, p: ArrayLike) -> list[tuple[Manifold, NDArray[np.float64]]]:
        """The wrapped manifold's parts where a geodesic can reach a cut locus.

        Parameters
        ----------
        p : array_like, shape=[..., *point_shape]

        Returns
        -------
        list of (Manifold, ndarray)
            ``base.compact_parts(p)`` (``SE3``, ``Product``), else ``[(base, p)]``.

        Examples
        --------
        >>> import numpy as np, manifit
        >>> from manifit.manifolds import SE3
        >>> [M for M, _ in manifit.CountingManifold(SE3()).compact_parts(np.eye(4))]
        [SO(3)]
        """
        own = getattr(self.base, "compact_parts", None)
        return own(p) if own is not None else [(self.base, np.asarray(p, dtype=float))]

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        return self.base.projection(x)

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        return self.base.random_point(rng, size)

    def random_tangent(self, p: ArrayLike, rng: int | np.random.Generator | None = None,
                       scale: float = 1.0) -> NDArray[np.float64]:
        return self.base.random_tangent(p, rng, scale)

    def __eq__(self, other):
        return self is other

    def __hash__(self):
        return id(self)

    def __repr__(self):
        return f"CountingManifold({self.base!r})"
