"""Curve objects returned by the fitting functions.

Every curve is piecewise: segment ``k`` covers ``[t_k, t_{k+1}]`` with local time
``tau = (s - t_k) / h_k``.  Each subclass implements one vectorised method,
``_eval(k, tau)``, that evaluates its segment formula for arrays of segment
indices and local times; the base class handles the domain, extrapolation, the
output shape and derivatives.  All evaluation is vectorised over times (grouped
by segment through fancy indexing): there is no Python loop per time.
"""

from __future__ import annotations

import numpy as np

from ._validation import _as_float_array, _eval_times_to_seconds, _time_origin

__all__ = [
    "ManifoldCurve",
    "BlendedCubicSpline",
    "CompositeBezierCurve",
    "BezierLikeCurve",
    "TangentSpaceSpline",
    "CircleSpline",
]

# Finite-difference steps in local time (see ManifoldCurve.__call__).
_FD_STEP = {1: 1e-3, 2: 5e-3}
# Evaluation is done in blocks of this many scalar entries to bound memory.
_BLOCK = 1 << 21


def _smoothstep(tau):
    """Blending weight w(tau) = 3 tau^2 - 2 tau^3 (the paper's Remark 5.2)."""
    return tau * tau * (3.0 - 2.0 * tau)


def _bezier_tangent(ctrl, k, tau):
    """Euclidean cubic Bézier curves in tangent spaces: ctrl (n, 4, ...) at (k, tau).

    Four row gathers from the flattened controls, combined with the Bernstein
    weights in place (about twice as fast as gathering (m, 4, ...) blocks)."""
    m = len(k)
    tail = ctrl.shape[2:]
    flat = ctrl.reshape(ctrl.shape[0] * 4, -1)
    s = 1.0 - tau
    weights = (s * s * s, 3.0 * s * s * tau, 3.0 * s * tau * tau, tau * tau * tau)
    k4 = 4 * np.asarray(k)
    out = np.take(flat, k4, axis=0)
    out *= weights[0][:, None]
    for j in (1, 2, 3):
        out += np.take(flat, k4 + j, axis=0) * weights[j][:, None]
    return out.reshape((m,) + tail)


def _readonly(a):
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


class ManifoldCurve:
    """Base class of the fitted curves: a callable ``curve(s, nu=0, extrapolate=None)``.

    Attributes
    ----------
    manifold : Manifold
        The manifold the curve lies on.
    t : ndarray, shape (n+1,)
        The knots (data times).
    lam : float
        The smoothing parameter (SciPy's convention: weight of the roughness term).
    method : str
        The fitting method.
    batch_shape : tuple
        Shape of the batch of curves fitted at once (``y.shape[1:-point_ndim]``).
    """

    method = None

    def __init__(self, manifold, t, lam, batch_shape):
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
    def lam_search(self):
        """How ``lam`` was chosen when it was selected automatically (``lam=None``):
        ``(lams, scores, criterion)``; ``None`` when ``lam`` was given."""
        grid = self.__dict__.get("_lam_grid")
        if grid is None:
            return None
        return grid, self.__dict__["_lam_scores"], self.__dict__["_lam_criterion"]

    @property
    def time_origin(self):
        """The ``datetime64`` of time 0 when the curve was fitted to ``datetime64``
        times (the knots are then seconds from it, and evaluation also takes
        ``datetime64``); ``None`` for float times."""
        return _time_origin(self)

    @property
    def domain(self):
        """``(t[0], t[-1])``."""
        return float(self._t[0]), float(self._t[-1])

    @property
    def n_segments(self):
        return len(self._t) - 1

    def __repr__(self):
        return (f"<{type(self).__name__} method={self.method!r} on {self._manifold!r}, "
                f"{len(self._t)} knots on [{self._t[0]:g}, {self._t[-1]:g}], lam={self._lam:g}, "
                f"batch_shape={self._batch_shape}>")

    # ---------------------------------------------------------------- evaluation
    def _eval(self, k, tau):  # pragma: no cover - abstract
        raise NotImplementedError(f"{type(self).__name__}._eval is not implemented.")

    def _locate(self, s, extrapolate):
        t = self._t
        s = _as_float_array(_eval_times_to_seconds(s, self.time_origin), "s")
        flat = s.ravel()
        bad = ~np.isfinite(flat)
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(f"`s` must be finite; s.flat[{i}] = {flat[i]}.")
        if not extrapolate:
            fuzz = 1e-12 * (t[-1] - t[0])
            out = (flat < t[0] - fuzz) | (flat > t[-1] + fuzz)
            if out.any():
                i = int(np.argmax(out))
                raise ValueError(
                    f"`s` must lie in the domain [{float(t[0])!r}, {float(t[-1])!r}] of the "
                    f"curve (or pass extrapolate=True); s.flat[{i}] = {float(flat[i])!r}.")
            flat = np.clip(flat, t[0], t[-1])
        k = np.clip(np.searchsorted(t, flat, side="right") - 1, 0, len(t) - 2)
        tau = (flat - t[k]) / self._h[k]
        return s.shape, k, tau

    def __call__(self, s, nu=0, extrapolate=None):
        """Evaluate the curve, its velocity or its acceleration.

        Parameters
        ----------
        s : array_like
            Evaluation times, any shape.
        nu : {0, 1, 2}, optional
            0: points on the manifold; 1: the velocity ``dB/ds`` as a tangent
            vector at ``B(s)``; 2: the covariant acceleration ``D^2 B/ds^2`` at
            ``B(s)``.
        extrapolate : bool, optional
            If True, times outside ``[t[0], t[-1]]`` are evaluated by extending the
            first or last segment's formula.  If False or None (default), they
            raise a ``ValueError``.

        Returns
        -------
        ndarray, shape ``s.shape + batch_shape + manifold.point_shape``

        Notes
        -----
        Derivatives are computed within the segment that contains ``s`` (its
        formula is smooth, so the stencil never straddles a knot), in normal
        coordinates at ``B(s)``: with ``u_j = log_{B(s)}(B(s + j delta))``, the
        velocity is the fourth-order central difference
        ``(u_{-2} - 8 u_{-1} + 8 u_1 - u_2) / (12 delta)`` and the covariant
        acceleration ``(-u_{-2} + 16 u_{-1} + 16 u_1 - u_2) / (12 delta^2)`` (the
        Christoffel symbols vanish at the origin of normal coordinates).  With
        ``delta`` = 1e-3 and 5e-3 of the segment length the relative error is
        about 1e-11 and 1e-8.  At a knot, the right-hand segment is used.
        """
        if isinstance(nu, (bool, np.bool_)) or nu not in (0, 1, 2):
            raise ValueError(f"`nu` must be 0, 1 or 2; got nu = {nu!r}.")
        if extrapolate is not None and not isinstance(extrapolate, (bool, np.bool_)):
            raise TypeError(f"`extrapolate` must be a bool or None; got {type(extrapolate).__name__}.")
        shape, k, tau = self._locate(s, bool(extrapolate))
        m = k.size
        per = max(1, int(np.prod(self._batch_shape + tuple(self._manifold.point_shape))))
        block = max(1, _BLOCK // (per * (1 if nu == 0 else 5)))
        out = np.empty((m,) + self._batch_shape + tuple(self._manifold.point_shape))
        for a in range(0, m, block):
            sl = slice(a, a + block)
            out[sl] = self._eval_derivative(k[sl], tau[sl], nu)
        return out.reshape(shape + out.shape[1:])

    def _eval_derivative(self, k, tau, nu):
        if nu == 0:
            return self._eval(k, tau)
        return self._fd_derivative(k, tau, nu)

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

    # ------------------------------------------------------- rotations and poses
    def angular_velocity(self, s, frame="body", extrapolate=None):
        """Angular velocity in rad/s on SO(3), Quaternions() or SE3(); see
        :func:`manifit.angular_velocity`."""
        from ._rigid import angular_velocity
        return angular_velocity(self, s, frame, extrapolate)

    def angular_acceleration(self, s, frame="body", extrapolate=None):
        """Angular acceleration in rad/s^2 on SO(3), Quaternions() or SE3(); see
        :func:`manifit.angular_acceleration`."""
        from ._rigid import angular_acceleration
        return angular_acceleration(self, s, frame, extrapolate)

    def rotation(self, s, extrapolate=None):
        """A scipy ``Rotation`` on SO(3), Quaternions() or SE3(); see :func:`manifit.rotation`."""
        from ._rigid import rotation
        return rotation(self, s, extrapolate)

    def translation(self, s, nu=0, extrapolate=None):
        """Translations (or their derivatives) on SE3(); see :func:`manifit.translation`."""
        from ._rigid import translation
        return translation(self, s, nu, extrapolate)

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
                if key in ("_t", "_tv", "_tv_ref", "_angles"):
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

    def control_points(self, i):
        """Control points of segment `i` as points of the manifold, shape
        ``(4, *batch_shape, *point_shape)``."""
        i = self._check_segment(i)
        return self._control_points(i)

    def _check_segment(self, i):
        n = self.n_segments
        if isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)):
            raise TypeError(f"`i` must be an integer segment index; got {type(i).__name__}.")
        if not -n <= i < n:
            raise ValueError(f"`i` must be a segment index in [0, {n - 1}]; got i = {i}.")
        return int(i) % n


class BlendedCubicSpline(ManifoldCurve):
    r"""Blended cubic spline (Definition 5.5; Algorithms 3 and 4, corrected).

    On segment ``k`` the curve is the weighted geodesic average

    .. math::

        B(t) = \mathrm{av}[(L(\tau), R(\tau)), (1 - w(\tau), w(\tau))],\quad
        w(\tau) = 3\tau^2 - 2\tau^3,

    of ``L = exp_{d_k}(x~(tau))`` and ``R = exp_{d_{k+1}}(y^(tau))``, the
    smoothing splines of the data lifted to the tangent spaces at ``d_k`` and
    ``d_{k+1}``.  Evaluation costs 3 exp and 1 log per time.

    The representation (Proposition 5.9) keeps, for every data point ``d_i``, its
    own control vectors: rows ``2i-2 .. 2i+3`` of the weight matrix applied to
    ``log_{d_i}(d_j)`` (6 for an inner point, 4 at the ends: ``6(n-1) + 8`` in all).
    """

    method = "blend"

    def __init__(self, manifold, t, lam, y, rows, tv, valid):
        super().__init__(manifold, t, lam, y.shape[1:len(y.shape) - manifold.point_ndim])
        from ._smoothing import controls_from_rows

        n = len(t) - 1
        self._d = y
        self._tv = _readonly(tv[valid])
        self._tv_ref = np.repeat(np.arange(n + 1), valid.sum(axis=1))
        self._tv_ref.setflags(write=False)
        k = np.arange(n)
        # Left controls of segment k: rows 2k..2k+3 at d_k (slots 2..5);
        # right controls: the same rows at d_{k+1} (slots 0..3).
        self._left = controls_from_rows(self._t, tv[k, 2:6], k)
        self._right = controls_from_rows(self._t, tv[k + 1, 0:4], k)

    def _eval(self, k, tau):
        M = self._manifold
        L = M.exp(self._d[k], _bezier_tangent(self._left, k, tau))
        R = M.exp(self._d[k + 1], _bezier_tangent(self._right, k, tau))
        w = _smoothstep(tau).reshape((len(k),) + (1,) * (L.ndim - 1))
        return M.exp(L, w * M.log(L, R))

    def _control_points(self, i):
        """Control points of the left Bézier curve, exp at d_i of its control vectors."""
        return self._manifold.exp(self._d[i], self._left[i])


class CompositeBezierCurve(ManifoldCurve):
    r"""C^1 composite cubic Bézier curve evaluated by the manifold De Casteljau
    algorithm (Definition 2.8) from control points on the manifold.

    ``method="bezier"`` (Definition 4.7): the junction points are
    ``p_i = exp_{d_i}((h_i b~_i^- + h_{i-1} b~_i^+)/(h_{i-1} + h_i))``
    (Proposition 4.6 with non-uniform times): interpolates as ``lam -> 0`` (with
    ``lam = 0`` it is the interpolating curve of Definition 3.1 / Algorithm 1) but
    is in general not differentiable at the knots (Proposition 4.11).

    ``method="bezier-midpoint"`` (Definition 4.1, Algorithm 2): ``p_i`` on the
    geodesic from ``b_i^-`` to ``b_i^+`` at ``h_{i-1}/(h_{i-1}+h_i)`` (the
    midpoint for uniform times): C^1, but may fail to interpolate when the data are
    spread out (Theorem 4.3, Example 4.5).

    Control points are precomputed at fit time, so an evaluation costs the 6 exp
    and 6 log of De Casteljau (Table 2 counts 10 exp and 6 log from the minimal
    representation of ``2(n+1)`` tangent vectors).
    """

    def __init__(self, manifold, t, lam, y, tv, method):
        super().__init__(manifold, t, lam, y.shape[1:len(y.shape) - manifold.point_ndim])
        from ._smoothing import junction

        M = manifold
        self.method = method
        n = len(t) - 1
        self._tv = _readonly(tv.reshape((2 * (n + 1),) + tv.shape[2:]))
        self._tv_ref = np.repeat(np.arange(n + 1), 2)
        self._tv_ref.setflags(write=False)
        pts = M.exp(y[:, None], tv)             # (n+1, 2): rows 2i, 2i+1 mapped at d_i
        p = np.empty((n + 1,) + y.shape[1:])
        p[0], p[n] = pts[0, 0], pts[n, 1]
        if n > 1:
            inner = np.arange(1, n)
            if method == "bezier":
                p[1:n] = M.exp(y[1:n], junction(self._t, tv[1:n, 0], tv[1:n, 1], inner))
            else:
                h = self._h
                a = h[inner - 1] / (h[inner - 1] + h[inner])
                p[1:n] = M.geodesic(pts[1:n, 0], pts[1:n, 1],
                                    a.reshape((n - 1,) + (1,) * (len(self._batch_shape))))
        k = np.arange(n)
        self._ctrl = np.stack([p[:-1], pts[k, 1], pts[k + 1, 0], p[1:]], axis=1)

    def _eval(self, k, tau):
        M = self._manifold
        x = [self._ctrl[k, j] for j in range(4)]
        tt = tau.reshape((len(k),) + (1,) * len(self._batch_shape))
        for level in range(3):
            x = [M.geodesic(x[j], x[j + 1], tt) for j in range(3 - level)]
        return x[0]

    def _control_points(self, i):
        return self._ctrl[i]


class BezierLikeCurve(ManifoldCurve):
    r"""Bézier-like curves built on blossoms (Section 6).

    ``method="bl1"`` (Definition 6.4): first De Casteljau level made of the
    tangent-space straight lines ``exp_{d_k}(p~_k + tau (b~_k^+ - p~_k))`` and
    ``exp_{d_{k+1}}(b~_{k+1}^- + tau (p~_{k+1} - b~_{k+1}^-))`` around the
    geodesic from ``b_k^+`` to ``b_{k+1}^-``; the next two levels are weighted
    geodesic averages with weight ``w(tau) = 3 tau^2 - 2 tau^3``.  At the two ends
    the same straight line is used (the paper leaves gamma_0, gamma_n undefined).
    6 exp and 4 log per time (Table 2: 8 and 4, with 2 exp of control points that
    are precomputed here).

    ``method="bl2"`` (Definition 6.11 with the transfers of Remark 6.15): quadratic
    Bézier curves in ``T_{d_k}`` on ``(p~_k, b~_k^+, b~_{k+1}^-)`` and in
    ``T_{d_{k+1}}`` on ``(b^_k^+, b^_{k+1}^-, p^_{k+1})``, mapped by exp and
    blended with ``w(tau)``, where ``b~_{k+1}^- = log_{d_k}(exp_{d_{k+1}}(.))`` and
    ``b^_k^+ = log_{d_{k+1}}(exp_{d_k}(.))`` are transferred once at fit time.
    3 exp and 1 log per time (Table 2: 5 and 3 with the transfers).

    Both are C^1 and interpolate as ``lam -> 0``, but are not the natural
    smoothing spline in R^m (Remark 6.17).  With non-uniform times the junction
    points are ``(h_k b~^- + h_{k-1} b~^+)/(h_{k-1} + h_k)`` so that the
    tangent-space lines keep one velocity across each knot.
    """

    def __init__(self, manifold, t, lam, y, tv, method):
        super().__init__(manifold, t, lam, y.shape[1:len(y.shape) - manifold.point_ndim])
        from ._smoothing import junction

        M = manifold
        self.method = method
        n = len(t) - 1
        self._d = y
        self._tv = _readonly(tv.reshape((2 * (n + 1),) + tv.shape[2:]))
        self._tv_ref = np.repeat(np.arange(n + 1), 2)
        self._tv_ref.setflags(write=False)
        # Native vectors at d_i: junction p~_i, b~_i^- (row 2i), b~_i^+ (row 2i+1).
        pt = np.empty((n + 1,) + y.shape[1:])
        pt[0], pt[n] = tv[0, 0], tv[n, 1]
        if n > 1:
            inner = np.arange(1, n)
            pt[1:n] = junction(self._t, tv[1:n, 0], tv[1:n, 1], inner)
        k = np.arange(n)
        self._p = pt
        self._bplus = tv[k, 1]             # b~_k^+ in T_{d_k}
        self._bminus = tv[k + 1, 0]        # b~_{k+1}^- in T_{d_{k+1}}
        if method == "bl1":
            self._bplus_pt = M.exp(y[k], self._bplus)
            self._bminus_pt = M.exp(y[k + 1], self._bminus)
        else:
            # Transfers of Remark 6.15 (the ERRATA's reading of Definition 6.11).
            self._bminus_tr = M.log(y[k], M.exp(y[k + 1], self._bminus))   # in T_{d_k}
            self._bplus_tr = M.log(y[k + 1], M.exp(y[k], self._bplus))     # in T_{d_{k+1}}

    def _eval(self, k, tau):
        M = self._manifold
        m = len(k)
        tt = tau.reshape((m,) + (1,) * (self._d.ndim - 1))        # for tangent vectors
        wb = _smoothstep(tau).reshape((m,) + (1,) * len(self._batch_shape))  # for geodesics
        d0, d1 = self._d[k], self._d[k + 1]
        if self.method == "bl1":
            p0, bp, bm, p1 = self._p[k], self._bplus[k], self._bminus[k], self._p[k + 1]
            x0 = M.exp(d0, p0 + tt * (bp - p0))
            x1 = M.geodesic(self._bplus_pt[k], self._bminus_pt[k],
                            tau.reshape((m,) + (1,) * len(self._batch_shape)))
            x2 = M.exp(d1, bm + tt * (p1 - bm))
            y0 = M.geodesic(x0, x1, wb)
            y1 = M.geodesic(x1, x2, wb)
            return M.geodesic(y0, y1, wb)
        s = 1.0 - tt
        xl = s * s * self._p[k] + 2 * s * tt * self._bplus[k] + tt * tt * self._bminus_tr[k]
        xr = s * s * self._bplus_tr[k] + 2 * s * tt * self._bminus[k] + tt * tt * self._p[k + 1]
        return M.geodesic(M.exp(d0, xl), M.exp(d1, xr), wb)

    def _control_points(self, i):
        M = self._manifold
        d0, d1 = self._d[i], self._d[i + 1]
        return np.stack([M.exp(d0, self._p[i]), M.exp(d0, self._bplus[i]),
                         M.exp(d1, self._bminus[i]), M.exp(d1, self._p[i + 1])])


class TangentSpaceSpline(ManifoldCurve):
    """The single-tangent-space baseline "TS" of Section 7: the Euclidean smoothing
    spline of ``log_{d_mid}(d_j)`` mapped back by ``exp_{d_mid}``, with
    ``d_mid = d_{n/2}`` for even n and the geodesic midpoint of ``d_{(n-1)/2}``
    and ``d_{(n+1)/2}`` for odd n (by index, also for non-uniform times).
    1 exp and 0 log per time.
    """

    method = "tangent"

    def __init__(self, manifold, t, lam, ref, x):
        super().__init__(manifold, t, lam, ref.shape[:ref.ndim - manifold.point_ndim])
        from ._smoothing import segment_controls

        self._ref = ref
        self._tv = _readonly(x)
        self._tv_ref = np.full(len(x), -1)
        self._tv_ref.setflags(write=False)
        self._ctrl = segment_controls(self._t, x)

    @property
    def reference_point(self):
        """The point ``d_mid`` whose tangent space holds the whole curve."""
        return self._ref

    def _eval(self, k, tau):
        return self._manifold.exp(self._ref, _bezier_tangent(self._ctrl, k, tau))

    def _control_points(self, i):
        return self._manifold.exp(self._ref, self._ctrl[i])


class CircleSpline(ManifoldCurve):
    """The exact minimiser of the smoothing problem on the circle ``Sphere(1)``
    (Section 7.1, "Opt"): the Euclidean smoothing spline of the optimal lift of
    the data angles to the real line, mapped back by ``(cos, sin)``.

    Attributes
    ----------
    angles : ndarray, shape (n+1, *batch_shape)
        The chosen lift (radians): the data angles plus multiples of 2 pi.
    """

    method = "unwrap"

    def __init__(self, manifold, t, lam, angles, x):
        super().__init__(manifold, t, lam, angles.shape[1:])
        from ._smoothing import segment_controls

        self._angles = _readonly(angles)
        self._tv = _readonly(x)
        self._tv_ref = np.full(len(x), -1)
        self._tv_ref.setflags(write=False)
        self._ctrl = segment_controls(self._t, x)

    angles = property(lambda self: self._angles)

    def _eval(self, k, tau):
        a = _bezier_tangent(self._ctrl, k, tau)
        return np.stack([np.cos(a), np.sin(a)], axis=-1)

    def _eval_derivative(self, k, tau, nu):
        if nu == 0:
            return self._eval(k, tau)
        # Exact: the curve is (cos a(s), sin a(s)) with a a cubic on each segment.
        c = self._ctrl[k]
        h = self._h[k].reshape((len(k),) + (1,) * (c.ndim - 2))
        s = 1.0 - tau
        db = np.stack([-3 * s * s, 3 * s * s - 6 * s * tau, 6 * s * tau - 3 * tau * tau,
                       3 * tau * tau], axis=-1)
        a = _bezier_tangent(self._ctrl, k, tau)
        da = np.einsum("mj,mj...->m...", db, c) / h
        tangent = np.stack([-np.sin(a), np.cos(a)], axis=-1)
        if nu == 1:
            return da[..., None] * tangent
        d2b = np.stack([6 * s, -12 * s + 6 * tau, 6 * s - 12 * tau, 6 * tau], axis=-1)
        dda = np.einsum("mj,mj...->m...", d2b, c) / h ** 2
        return dda[..., None] * tangent

    def _control_points(self, i):
        a = self._ctrl[i]
        return np.stack([np.cos(a), np.sin(a)], axis=-1)
