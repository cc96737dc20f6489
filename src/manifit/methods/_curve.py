"""The base class of every fitted curve, :class:`ManifoldCurve`.

Every curve is piecewise: segment ``k`` covers ``[t_k, t_{k+1}]`` with local time
``tau = (s - t_k) / h_k``.  Each subclass implements one vectorised method,
``_eval(k, tau)``, that evaluates its segment formula for arrays of segment
indices and local times; the base class handles the domain, extrapolation, the
output shape and derivatives.  All evaluation is vectorised over times (grouped
by segment through fancy indexing): there is no Python loop per time.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, BinaryIO

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._times import eval_times_to_seconds, time_origin
from .._types import LamSearch
from .._validation import _as_float_array
from ..kernels import LAZY_EVAL_MAX, curve_locate_eval, small_on_numpy, work_size
from . import _cubic
from ._derivatives import derivative
from ._rigid import RigidMotionMixin

__all__ = ["ManifoldCurve"]

_FD_STEP = {1: 1e-3, 2: 5e-3}     # finite-difference steps in local time (see __call__)
_BLOCK = 1 << 21                  # evaluation in blocks of this many scalars (memory)
def _smoothstep(tau):
    """Blending weight w(tau) = 3 tau^2 - 2 tau^3 (the paper's Remark 5.2)."""
    return tau * tau * (3.0 - 2.0 * tau)


def _not_finite(flat, i):
    return ValueError(f"`s` must be finite; s.flat[{i}] = {flat[i]}.")


def _outside(t, flat, i):
    return ValueError(
        f"`s` must lie in the domain [{float(t[0])!r}, {float(t[-1])!r}] of the "
        f"curve (or pass extrapolate=True); s.flat[{i}] = {float(flat[i])!r}.")


def _readonly(a):
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


class ManifoldCurve(RigidMotionMixin):
    """Base class of the fitted curves: a callable ``curve(s, nu=0, extrapolate=None)``.

    Curves are built by the fitting functions (:func:`manifit.make_smoothing_spline`,
    :func:`manifit.make_interp_spline`, :func:`manifit.fit_unrolled`, ...), not by
    hand; the subclass depends on the method.  The base class holds the knots and
    evaluates: it locates each time in its segment, extrapolates, shapes the output
    and computes derivatives.

    Parameters
    ----------
    manifold : Manifold
        The manifold the curve lies on.
    t : array_like, shape (n,)
        The knots (the data times, strictly increasing); stored read-only.
    lam : float
        The smoothing parameter the curve was fitted with.
    batch_shape : tuple of int
        Shape of the batch of curves fitted at once.

    Attributes
    ----------
    manifold : Manifold
        The manifold the curve lies on.
    t : ndarray, shape (n,)
        The knots (data times).
    lam : float
        The smoothing parameter (SciPy's convention: weight of the roughness term).
    method : str
        The fitting method.
    batch_shape : tuple
        Shape of the batch of curves fitted at once (``y.shape[1:-point_ndim]``).

    See Also
    --------
    manifit.make_smoothing_spline : Fit a curve.
    manifit.save, manifit.load : Curve files.

    Examples
    --------
    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> y = np.stack([np.cos(t), np.sin(t), np.zeros(5)], axis=-1)
    >>> curve = manifit.make_smoothing_spline(Sphere(2), t, y, lam=1e-3)
    >>> isinstance(curve, manifit.ManifoldCurve), curve.method, curve.domain
    (True, 'variational', (0.0, 1.0))
    >>> curve([0.25, 0.5]).shape
    (2, 3)
    """

    #: The fitting method (the name given to ``method=``); set by each subclass.
    method: str | None = None

    # What a family declares for the shared machinery (class attributes of its
    # curve class; the defaults are those of a plain curve).
    #: Cost of a fixed-``lam`` fit in blend fits at small ``lam`` (progress estimates).
    fit_cost: float = 1.0
    #: The fit lifts the data with the windowed weight rows: its cost grows with ``lam``.
    windowed_lift: bool = False
    #: On a flat manifold (``M.is_flat``) the curve is the cubic smoothing spline of
    #: the data: cubic segments (exact derivatives, ``PPoly``) and the O(n)
    #: cross-validation identities.
    cubic_on_flat: bool = False
    #: The fit moves its reference points onto the curve (``lam=None`` alternates
    #: choosing ``lam`` with the fits, :mod:`manifit.selection._developed`).
    moving_references: bool = False
    #: The family of compiled curve kernels that evaluate it (:mod:`manifit.kernels`)
    #: on the manifolds that declare a ``kernel_kind``, or None.
    kernel_family: str | None = None
    #: ``_jets(E, k, tau, frozen)``: the segment formula over the jets of the engine
    #: `E` (:mod:`._derivatives`: order 1 by the differentials ``M.jacobi()``,
    #: order 2 by :mod:`._jets`), giving the values and exact tau-derivatives by the
    #: chain rule; None: none.
    _jets: Any = None

    if TYPE_CHECKING:
        # Attached at import by :mod:`manifit` (the core never imports the
        # applications, where curve files live); declared here for type checkers.
        def save(self, path: str | os.PathLike[str] | BinaryIO) -> None:
            """Write the curve to a curve file (see :func:`manifit.save`)."""

        def _control_points(self, i: int) -> NDArray[np.float64]:
            """Control points of segment `i` (each subclass defines it)."""

    def __init__(self, manifold: Any, t: ArrayLike, lam: float,
                 batch_shape: tuple[int, ...]) -> None:
        self._manifold = manifold
        self._t = _readonly(t)
        self._h = np.diff(self._t)
        self._lam = float(lam)
        self._batch_shape = tuple(batch_shape)

    # ---------------------------------------------------------------- attributes
    manifold = property(lambda self: self._manifold, doc="The manifold of the curve.")
    t = property(lambda self: self._t, doc="The knots, shape (n+1,).")
    lam = property(lambda self: self._lam, doc="Smoothing parameter (SciPy convention).")
    batch_shape = property(lambda self: self._batch_shape, doc="Shape of the batch of curves.")

    @property
    def bc_type(self) -> tuple[str, str]:
        """The end conditions of the fit, ``(start, end)``: each ``"natural"``,
        ``"clamped"`` (zero first derivative), ``"first"`` or ``"second"`` (a given
        derivative), ``"not-a-knot"`` or ``"periodic"`` (:func:`manifit.make_interp_spline`)."""
        return self.__dict__.get("_bc_kinds", ("natural", "natural"))

    @property
    def lam_search(self) -> LamSearch | None:
        """How ``lam`` was chosen when it was selected automatically (``lam=None``):
        a :class:`manifit.LamSearch` ``(lams, scores, criterion)``, a named tuple;
        ``None`` when ``lam`` was given."""
        grid = self.__dict__.get("_lam_grid")
        if grid is None:
            return None
        return LamSearch(grid, self.__dict__["_lam_scores"], self.__dict__["_lam_criterion"])

    @property
    def time_origin(self):
        """The ``datetime64`` of time 0 when the curve was fitted to ``datetime64``
        times (the knots are then seconds from it, and evaluation also takes
        ``datetime64``); ``None`` for float times."""
        return time_origin(self)

    @property
    def domain(self) -> tuple[float, float]:
        """The interval ``(t[0], t[-1])`` of the knots, as two floats.

        Returns
        -------
        tuple of float
            ``(t[0], t[-1])``; evaluation outside raises unless ``extrapolate``
            is given.

        Examples
        --------
        >>> import numpy as np
        >>> import manifit
        >>> from manifit.manifolds import Euclidean
        >>> t = np.array([1.0, 2.0, 4.0])
        >>> curve = manifit.make_interp_spline(Euclidean(1), t, np.array([[0.0], [1.0], [0.0]]))
        >>> curve.domain
        (1.0, 4.0)
        """
        return float(self._t[0]), float(self._t[-1])

    @property
    def n_segments(self) -> int:
        """The number of segments, ``len(t) - 1``."""
        return len(self._t) - 1

    def __repr__(self):
        return (f"<{type(self).__name__} method={self.method!r} on {self._manifold!r}, "
                f"{len(self._t)} knots on [{self._t[0]:g}, {self._t[-1]:g}], lam={self._lam:g}, "
                f"batch_shape={self._batch_shape}>")

    # ---------------------------------------------------------------- evaluation
    def _eval(self, k, tau):  # pragma: no cover - abstract
        raise NotImplementedError(f"{type(self).__name__}._eval is not implemented.")

    def _times(self, s):
        """The evaluation times as a float array (seconds for ``datetime64``)."""
        return _as_float_array(eval_times_to_seconds(s, self.time_origin), "s")

    def _locate(self, s, extrapolate):
        t = self._t
        s = self._times(s)
        flat = s.ravel()
        bad = ~np.isfinite(flat)
        if bad.any():
            raise _not_finite(flat, int(np.argmax(bad)))
        if not extrapolate:
            fuzz = 1e-12 * (t[-1] - t[0])
            out = (flat < t[0] - fuzz) | (flat > t[-1] + fuzz)
            if out.any():
                raise _outside(t, flat, int(np.argmax(out)))
            flat = np.clip(flat, t[0], t[-1])
        k = np.clip(np.searchsorted(t, flat, side="right") - 1, 0, len(t) - 2)
        tau = (flat - t[k]) / self._h[k]
        return s.shape, k, tau

    def _overflow(self, k, tau, bad):
        """The error for the times `bad` (a mask) where the values are not finite."""
        flat = (self._t[k] + tau * self._h[k])
        first = flat[bad][:3]
        return ValueError(
            f"the curve leaves floating-point range at {int(bad.sum())} of the "
            f"evaluation times (first: s = {', '.join(f'{x:.6g}' for x in first)}): "
            f"the exponential of {self._manifold!r} overflows there (far extrapolation "
            "on a manifold of negative curvature, or a tangent-space spline that "
            "overshoots between nearly coincident or noisy data); evaluate closer to "
            "the data, use extrapolate='geodesic', or smooth more (larger `lam`).")

    def _fused(self, s, extrapolate, rates=None):
        """Points (`rates` "body", "space": angular velocities) at the times `s` from one
        compiled pass (location, evaluation, the checks of :meth:`_locate` and
        :meth:`__call__`, the same errors), or None when the curve has no kernel (or
        is a class defined outside manifit, whose ``_eval`` may differ)."""
        if not type(self).__module__.startswith("manifit."):
            return None
        s = self._times(s)
        res = curve_locate_eval(self, s.ravel(), extrapolate, rates)
        if res is None:
            return None
        out, k, tau, nonfinite, outside, bad = res
        if nonfinite >= 0:
            raise _not_finite(s.ravel(), nonfinite)
        if outside >= 0:
            raise _outside(self._t, s.ravel(), outside)
        if bad:
            raise self._overflow(k, tau, ~np.isfinite(out.reshape(len(k), -1)).all(axis=1))
        return out.reshape(s.shape + out.shape[1:])

    def __call__(self, s: ArrayLike, nu: int = 0,
                 extrapolate: bool | str | None = None) -> NDArray[np.float64]:
        """Evaluate the curve, its velocity or its acceleration.

        Parameters
        ----------
        s : array_like
            Evaluation times, any shape.
        nu : {0, 1, 2}, optional
            0: points on the manifold; 1: the velocity ``dB/ds`` as a tangent
            vector at ``B(s)``; 2: the covariant acceleration ``D^2 B/ds^2`` at
            ``B(s)``.
        extrapolate : bool, "geodesic" or "periodic", optional
            If True, times outside ``[t[0], t[-1]]`` are evaluated by extending the
            first or last segment's formula.  ``"geodesic"``: by the geodesic
            leaving the end point with the end velocity, the natural spline's
            own extension (zero acceleration beyond the ends; a straight line on
            Euclidean data, as the natural smoothing spline of SciPy).
            ``"periodic"``: at ``t[0] + (s - t[0]) mod (t[-1] - t[0])``, as
            SciPy's ``CubicSpline``; the default for a curve fitted with
            ``bc_type="periodic"``.  If False or None (default otherwise), they
            raise a ``ValueError``.

        Returns
        -------
        ndarray, shape ``s.shape + batch_shape + manifold.point_shape``
            Points (``nu = 0``) or tangent vectors at them (``nu = 1, 2``).

        Raises
        ------
        ValueError
            If `nu` is not 0, 1 or 2, or `s` is not finite or (without
            `extrapolate`) lies outside :attr:`domain`.
        TypeError
            If `extrapolate` is not a bool, None, ``"geodesic"`` or ``"periodic"``.

        Notes
        -----
        On a Euclidean manifold the segments of the methods ``"blend"``,
        ``"unrolled"``, ``"bezier"``, ``"bezier-midpoint"`` and ``"tangent"`` are
        cubic polynomials and their derivatives are exact (from the segment's
        values at ``tau = 0, 1/3, 2/3, 1``; rounding about ``eps * |B| / h**nu``,
        as for the coefficients of a B-spline); for at least as many times as
        segments they are evaluated as a piecewise polynomial by
        :class:`scipy.interpolate.PPoly`, as fast as ``CubicSpline``'s.  Where the manifold has closed-form
        differentials of exp and log (``Sphere``, ``SO(3)``, ``Quaternions()``,
        ``SE3()``, ``Hyperbolic``, affine ``SPD``), ``nu=1`` is exact up to
        rounding (the chain rule through the segment formula, about 1e-15
        relative), and so is ``nu=2`` (the chain rule to second order) except on
        affine ``SPD``, where it is the fourth-order central difference of exact
        velocities, made covariant at ``B(s)`` (about 1e-11).  Otherwise derivatives are
        computed within the segment that contains ``s`` (its
        formula is smooth, so the stencil never straddles a knot), in normal
        coordinates at ``B(s)``: with ``u_j = log_{B(s)}(B(s + j delta))``, the
        velocity is the fourth-order central difference
        ``(u_{-2} - 8 u_{-1} + 8 u_1 - u_2) / (12 delta)`` and the covariant
        acceleration ``(-u_{-2} + 16 u_{-1} + 16 u_1 - u_2) / (12 delta^2)`` (the
        Christoffel symbols vanish at the origin of normal coordinates).  With
        ``delta`` = 1e-3 and 5e-3 of the segment length the relative error is
        about 1e-11 and 1e-8.  At a knot, the right-hand segment is used.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit import make_interp_spline
        >>> from manifit.manifolds import Sphere
        >>> t = np.linspace(0.0, 1.0, 5)
        >>> y = np.stack([np.cos(t), np.sin(t)], axis=-1)      # on the unit circle
        >>> curve = make_interp_spline(Sphere(1), t, y)
        >>> p, v = curve(0.5), curve(0.5, nu=1)                # a tangent vector at p
        >>> bool(np.allclose(curve(t), y)), abs(float(p @ v)) < 1e-8
        (True, True)
        >>> curve([[1.5]], extrapolate="geodesic").shape       # s.shape + point_shape
        (1, 1, 2)
        """
        if isinstance(nu, (bool, np.bool_)) or nu not in (0, 1, 2):
            raise ValueError(f"`nu` must be 0, 1 or 2; got nu = {nu!r}.")
        if extrapolate is None and self.bc_type[0] == "periodic":
            extrapolate = "periodic"
        if isinstance(extrapolate, str) and extrapolate == "periodic":
            s, extrapolate = self._wrap(s), False
        geodesic = isinstance(extrapolate, str) and extrapolate == "geodesic"
        if not (geodesic or extrapolate is None or isinstance(extrapolate, (bool, np.bool_))):
            raise TypeError("`extrapolate` must be a bool or None (or 'geodesic', "
                            f"'periodic'); got {extrapolate!r}.")
        tail = self._batch_shape + tuple(self._manifold.point_shape)
        if 0 in self._batch_shape:                  # an empty batch: the times checked only
            return np.empty(self._locate(s, bool(extrapolate))[0] + tail)
        size = work_size(s) * max(1, int(np.prod(tail))) * (1 + nu)
        with small_on_numpy(size, LAZY_EVAL_MAX):
            return self._evaluate(s, nu, extrapolate, geodesic)   # small: NumPy first

    def _evaluate(self, s, nu, extrapolate, geodesic):
        """The fast paths in order where they apply (None where not): the family's own,
        one compiled pass of the values, the piecewise cubic of flat data."""
        out = None if geodesic else self._direct(s, nu, bool(extrapolate))
        if out is None and not geodesic:
            out = (self._fused(s, bool(extrapolate)) if nu == 0
                   else _cubic.call(self, s, nu, bool(extrapolate)))
        return self._general(s, nu, extrapolate, geodesic) if out is None else out

    def _direct(self, s, nu, extrapolate):
        """The family's own evaluation of ``curve(s, nu)`` where it has one (the blend
        on Euclidean data), else None."""
        return None

    def _general(self, s, nu, extrapolate, geodesic):
        """``curve(s, nu, extrapolate)`` segment by segment, in blocks bounded in
        memory (the reference path, for every curve)."""
        shape, k, tau = self._locate(s, bool(extrapolate))
        m = k.size
        per = max(1, int(np.prod(self._batch_shape + tuple(self._manifold.point_shape))))
        block = max(1, _BLOCK // (per * (1 if nu == 0 else 5)))
        out = np.empty((m,) + self._batch_shape + tuple(self._manifold.point_shape))
        outside = ((tau < 0) | (tau > 1)) if geodesic else np.zeros(m, dtype=bool)
        inside = np.flatnonzero(~outside)
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                coef = None
                if nu and len(inside) >= self.n_segments and _cubic.on_flat(self):
                    # once for every block
                    coef = _cubic.coefficients(self, np.arange(self.n_segments))
                for a in range(0, len(inside), block):
                    sl = inside[a:a + block]
                    out[sl] = (self._eval_derivative(k[sl], tau[sl], nu) if coef is None
                               else _cubic.at(coef, self._h, k[sl], tau[sl], nu))
                if outside.any():
                    out[outside] = self._geodesic_extension(k[outside], tau[outside], nu)
            bad = ~np.isfinite(out.reshape(m, int(np.prod(out.shape[1:])))).all(axis=1)
        except np.linalg.LinAlgError:
            # a decomposition of overflowed values: the finite differences of
            # nu = 1, 2 take logs of points that are not finite
            with np.errstate(over="ignore", invalid="ignore"):
                val = self._eval(k, tau)
            bad = ~np.isfinite(val.reshape(m, int(np.prod(val.shape[1:])))).all(axis=1)
            if not bad.any():
                raise
        if bad.any():
            raise self._overflow(k, tau, bad)
        return out.reshape(shape + out.shape[1:])

    def _cubic_values(self, k, tau):
        """Values whose derivatives are the curve's, on a flat manifold with cubic
        segments (:mod:`._cubic`): the curve's own by default."""
        return self._eval(k, tau)

    def _wrap(self, s):
        """Times `s` taken into ``[t[0], t[-1])`` modulo the period ``t[-1] - t[0]``."""
        t, s = self._t, self._times(s)
        bad = ~np.isfinite(s.ravel())
        if bad.any():
            raise _not_finite(s.ravel(), int(np.argmax(bad)))
        return t[0] + np.mod(s - t[0], t[-1] - t[0])

    def _geodesic_extension(self, k, tau, nu):
        """The geodesic leaving the nearer end with the end velocity."""
        M = self._manifold
        n = self.n_segments
        right = tau > 1
        kk = np.where(right, n - 1, 0)
        te = np.where(right, 1.0, 0.0)
        p = self._eval(kk, te)
        v = self._eval_derivative(kk, te, 1)
        ds = (self._t[k] + tau * self._h[k]) - np.where(right, self._t[-1], self._t[0])
        shp = (len(k),) + (1,) * (p.ndim - 1)
        x = M.exp(p, ds.reshape(shp) * v)
        if nu == 0:
            return x
        if nu == 2:
            return np.zeros_like(x)
        # Velocity: along a geodesic, log_x(exp_p((ds + d) v)) = d * (v transported to x)
        # for |d v| below the injectivity radius; central in d to cancel rounding.
        speed = np.sqrt(np.maximum(np.asarray(M.inner(p, v, v), dtype=float), 0.0))
        speed = speed.reshape(len(k), -1).max(axis=1)
        d = np.where(speed > 0, 0.05 / np.maximum(speed, 1e-300), 1.0).reshape(shp)
        up = M.log(x, M.exp(p, (ds.reshape(shp) + d) * v))
        dn = M.log(x, M.exp(p, (ds.reshape(shp) - d) * v))
        return (up - dn) / (2.0 * d)

    def _eval_derivative(self, k, tau, nu):
        """Derivative `nu` at segments `k`, local times `tau`: exact for cubic
        segments on a flat manifold, by the chain rule where the family writes
        its velocity and the manifold has closed-form differentials, else by
        finite differences."""
        if nu == 0:
            return self._eval(k, tau)
        if _cubic.on_flat(self):
            return _cubic.derivative(self, k, tau, nu)
        out = derivative(self, k, tau, nu)       # None: no closed form
        return self._fd_derivative(k, tau, nu) if out is None else out

    def _fd_derivative(self, k, tau, nu):
        M = self._manifold
        delta = _FD_STEP[nu]
        m = len(k)
        offs = np.array([-2.0, -1.0, 1.0, 2.0]) * delta
        kk = np.concatenate([k, np.repeat(k, 4)])
        tt = np.concatenate([tau, (tau[:, None] + offs).ravel()])
        pts = self._eval(kk, tt)
        base, nb = pts[:m], pts[m:].reshape((m, 4) + pts.shape[1:])
        u = M.log(base[:, None], nb)
        h = self._h[k].reshape((m,) + (1,) * (u.ndim - 2))
        if nu == 1:
            return (u[:, 0] - 8.0 * u[:, 1] + 8.0 * u[:, 2] - u[:, 3]) / (12.0 * delta * h)
        return (-u[:, 0] + 16.0 * u[:, 1] + 16.0 * u[:, 2] - u[:, 3]) / (12.0 * (delta * h) ** 2)

    # ------------------------------------------------------------ serialisation
    def _state(self):
        """The curve's full state as plain values: arrays and scalars by attribute
        name (the manifold excluded).  ``type(curve)._from_state(M, state)``
        rebuilds an identical curve (used by the curve files)."""
        state = {}
        for key, val in self.__dict__.items():
            if key == "_manifold":
                continue
            if isinstance(val, np.ndarray):
                state[key] = np.array(val)
            elif isinstance(val, (bool, int, float, str, tuple)):
                state[key] = val
            else:  # pragma: no cover - a new attribute type must be handled explicitly
                raise TypeError(f"cannot serialise attribute {key!r} of type {type(val).__name__}")
        return state

    @classmethod
    def _from_state(cls, manifold, state):
        obj = cls.__new__(cls)
        obj._manifold = manifold
        for key, val in state.items():
            if isinstance(val, np.ndarray):
                val = np.array(val)
                if key in ("_t", "_tv", "_tv_ref", "_angles", "_tv_body", "_tv_valid",
                           "_left_body", "_right_body"):
                    val.setflags(write=False)
            obj.__dict__[key] = tuple(val) if key == "_batch_shape" else val
        return obj

    # ------------------------------------------------------------ representation
    @property
    def tangent_vectors(self):
        """The stored representation: tangent vectors of shape
        ``(count, *batch_shape, *point_shape)`` (see :attr:`reference_index` for
        the tangent space of each)."""
        return self._tv

    @property
    def reference_index(self):
        """For each of :attr:`tangent_vectors`, the index of the data point whose
        tangent space it lies in (``-1`` for a reference point that is not a
        data point, such as the mid point of the ``"tangent"`` method)."""
        return self._tv_ref

    def control_points(self, i: int) -> NDArray[np.float64]:
        """Control points of segment `i` as points of the manifold.

        Parameters
        ----------
        i : int
            Segment index, in ``[-n_segments, n_segments)`` (negative from the end).

        Returns
        -------
        ndarray, shape ``(4, *batch_shape, *point_shape)``
            The four control points of the segment (for the blended spline, the
            control points of its two Bézier halves as the paper defines them).

        Raises
        ------
        TypeError
            If `i` is not an integer.
        ValueError
            If `i` is out of range.

        Examples
        --------
        >>> import numpy as np
        >>> import manifit
        >>> from manifit.manifolds import Euclidean
        >>> t, y = np.arange(4.0), np.array([[0.0], [1.0], [0.0], [1.0]])
        >>> curve = manifit.make_interp_spline(Euclidean(1), t, y, method="bezier")
        >>> b = curve.control_points(0)
        >>> b.shape
        (4, 1)
        >>> np.allclose(b[[0, 3]], y[:2])                       # the end points are data
        True
        """
        i = self._check_segment(i)
        return self._control_points(i)

    def _check_segment(self, i):
        n = self.n_segments
        if isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)):
            raise TypeError(f"`i` must be an integer segment index; got {type(i).__name__}.")
        if not -n <= i < n:
            raise ValueError(f"`i` must be a segment index in [0, {n - 1}]; got i = {i}.")
        return int(i) % n
