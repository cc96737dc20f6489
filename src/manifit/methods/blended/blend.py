r"""The blended cubic spline of the paper (Section 5, Definition 5.5, Algorithms 3-4).

For every data point :math:`d_i` the data are lifted into :math:`T_{d_i}\mathcal M`
by the logarithm and the Euclidean smoothing spline is taken there (rows
``2i-2 .. 2i+3`` of the weight matrix, Proposition 5.9); on segment ``k`` the
curve blends the splines of :math:`T_{d_k}` and :math:`T_{d_{k+1}}`.  Algorithm 3
as printed overwrites the vectors of one tangent space with those of the next,
and Algorithm 4 forgets to map the two Bézier values back to the manifold and
uses the global time for the local one; this module keeps each data point's own
vectors and evaluates :math:`\exp` of both (see the errata page).
"""

from __future__ import annotations

import functools

import numpy as np

from ... import kernels as _kernels
from ...engine import bezier_eval, controls_from_rows
from ...kernels import curve_eval
from .._curve import ManifoldCurve, _smoothstep
from .._derivatives import cubic_jets
from .._lift import tangent_controls
from ._euclidean import call_flat, eval_flat, fit_flat, is_flat, lazy_attribute, materialise

__all__ = ["BlendedCubicSpline", "fit_blend", "blend_rows"]


def blend_rows(n):
    """Rows ``2i-2 .. 2i+3`` of the weight matrix kept at each of the ``n+1``
    reference points, ``-1`` where they fall outside ``0 .. 2n+1``, and the mask."""
    rows = 2 * np.arange(n + 1)[:, None] - 2 + np.arange(6)
    valid = (rows >= 0) & (rows <= 2 * n + 1)
    return np.where(valid, rows, -1), valid


def fit_blend(M, t, y, w, lam, truncation, bc=None):
    """``method="blend"`` for checked arguments; `bc` the end conditions (None:
    natural), applied in every tangent space."""
    if is_flat(M):            # exactly Euclidean: the spline itself, once (._euclidean)
        return fit_flat(BlendedCubicSpline, M, t, y, w, lam, bc)
    n = len(t) - 1
    rows, valid = blend_rows(n)
    body = _kernels.kind(M) == "so3"    # SO(3), kernels on: body rotation vectors
    tv = tangent_controls(M, t, y, w, lam, y, rows, np.arange(n + 1), truncation, body=body,
                          bc=bc)
    return BlendedCubicSpline(M, t, lam, y, rows, tv, valid, body=body)


def _ambient(p, w):
    """``p hat(w)``: the SO(3) tangent vectors at rotations `p` (..., 3, 3) of body
    rotation vectors `w` (..., 3), row by row ``p_i x w`` (the operations of
    ``SO(3).log`` and of the lift kernels, so the same bits)."""
    return np.cross(p, np.asarray(w)[..., None, :])


def _ambient_rows(p, w, out):
    """``out[i] = p[i] hat(w[i])`` one leading index at a time (bounded temporaries);
    `p` (m, *batch, 3, 3), `w` (m, j, *batch, 3), `out` (m, j, *batch, 3, 3)."""
    for i in range(len(w)):
        out[i] = _ambient(p[i], w[i])
    out.setflags(write=False)
    return out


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
    ``log_{d_i}(d_j)`` (6 for an inner point, 4 at the ends: ``6n - 4`` in all).

    Parameters
    ----------
    manifold, t, lam
        As for :class:`~manifit.ManifoldCurve`.
    y : ndarray, shape (n, *batch_shape, *point_shape)
        The data points ``d_i``, the reference points of the tangent spaces.
    rows : ndarray of int, shape (n, 6)
        The rows ``2i-2 .. 2i+3`` of the weight matrix kept at each ``d_i``
        (``-1`` outside the ``2n`` control points ``0 .. 2n-1``), from
        ``blend_rows(n - 1)``.
    tv : ndarray, shape (n, 6, *batch_shape, *point_shape)
        Those rows applied to ``log_{d_i}(d_j)``: the control vectors at ``d_i``.
    valid : ndarray of bool, shape (n, 6)
        Which of the six rows exist.
    body : bool, optional
        `tv` holds body rotation vectors, shape ``(n, 6, *batch_shape, 3)``
        (``SO(3)`` with the compiled kernels; ``log_{d_i} = d_i hat(tv)``).

    Notes
    -----
    Storage.  On the exact ``SO(3)`` with the compiled kernels on, the curve keeps
    its tangent controls as body rotation vectors ``w`` (3 numbers, the vector
    ``d hat(w)``, a third of the 3 x 3 matrices): the private attributes
    ``_tv_body`` ``(n, 6, *batch, 3)`` (zero in the missing slots, mask
    ``_tv_valid``), ``_left_body`` and ``_right_body`` ``(n, 4, *batch, 3)``, the
    body vectors at ``d_k`` and ``d_{k+1}`` of the Bézier controls of each
    segment.  The ambient arrays :attr:`tangent_vectors` (``_tv``), ``_left`` and
    ``_right`` are then computed on first access and cached (read-only); the
    curve files store them with the body vectors, and a loaded curve keeps both
    (the same values, bit for bit).  Elsewhere (other manifolds, the NumPy path) ``_tv``, ``_left`` and ``_right`` are stored
    and the ``*_body`` attributes are None.

    Examples
    --------
    A blended spline of data on S^2 stays on the sphere:

    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.linspace(0.0, 1.0, 6)
    >>> y = np.stack([np.cos(t), np.sin(t), 0.3 * t], axis=-1)
    >>> y /= np.linalg.norm(y, axis=-1, keepdims=True)          # data on S^2
    >>> curve = manifit.make_smoothing_spline(Sphere(2), t, y, lam=1e-3, method="blend")
    >>> type(curve).__name__, curve.method
    ('BlendedCubicSpline', 'blend')
    >>> s = np.linspace(0.0, 1.0, 11)
    >>> bool(np.allclose(np.linalg.norm(curve(s), axis=-1), 1.0))   # stays on S^2
    True
    >>> curve.tangent_vectors.shape                     # 6n - 4 vectors
    (32, 3)
    """

    method = "blend"
    windowed_lift = True
    cubic_on_flat = True
    kernel_family = "blend"

    # The compact SO(3) storage (see Notes); None: the ambient arrays are stored.
    _tv_body = None
    _tv_valid = None
    _left_body = None
    _right_body = None

    def __init__(self, manifold, t, lam, y, rows, tv, valid, body=False):
        super().__init__(manifold, t, lam, y.shape[1:len(y.shape) - manifold.point_ndim])
        n = len(t) - 1
        self._d = y
        self._tv_ref = np.repeat(np.arange(n + 1), valid.sum(axis=1))
        self._tv_ref.setflags(write=False)
        k = np.arange(n)
        # Left controls of segment k: rows 2k..2k+3 at d_k (slots 2..5);
        # right controls: the same rows at d_{k+1} (slots 0..3).
        left = controls_from_rows(self._t, tv[:n, 2:6], k)     # views: k = 0 .. n-1
        right = controls_from_rows(self._t, tv[1:, 0:4], k)
        if body:
            # Kept whole (no packed copy); _tv is derived from it on demand.
            self._tv_body = tv
            self._tv_valid = np.array(valid, dtype=bool)
            for a in (tv, self._tv_valid, left, right):
                a.setflags(write=False)
            self._left_body, self._right_body = left, right
            return
        self._tv = tv[valid]                  # a fresh float array (boolean index)
        self._tv.setflags(write=False)
        self._left, self._right = left, right

    # The ambient arrays of the compact storage, on first access (cached_property:
    # where __init__ or a curve file stored them, the stored arrays are used).
    @functools.cached_property
    def _tv(self):
        if self._tv_body is None:          # exactly Euclidean data (._euclidean)
            return lazy_attribute(self, "_tv")
        w, valid, d = self._tv_body, self._tv_valid, self._d
        out = np.empty((int(valid.sum()),) + w.shape[2:] + (3,))
        pos = 0
        for i in range(len(w)):
            m = int(valid[i].sum())
            out[pos:pos + m] = _ambient(d[i], w[i][valid[i]])
            pos += m
        out.setflags(write=False)
        return out

    @functools.cached_property
    def _left(self):
        if self._left_body is None:
            return lazy_attribute(self, "_left")
        w = self._left_body
        return _ambient_rows(self._d[:-1], w, np.empty(w.shape + (3,)))

    @functools.cached_property
    def _right(self):
        if self._right_body is None:
            return lazy_attribute(self, "_right")
        w = self._right_body
        return _ambient_rows(self._d[1:], w, np.empty(w.shape + (3,)))

    def _tangents(self, k, tau):
        """The two Bézier curves of segments `k` at `tau` in T_{d_k} and T_{d_{k+1}}."""
        if self._left_body is None:
            return bezier_eval(self._left, k, tau), bezier_eval(self._right, k, tau)
        return (_ambient(self._d[k], bezier_eval(self._left_body, k, tau)),
                _ambient(self._d[k + 1], bezier_eval(self._right_body, k, tau)))

    def _kernel_arrays(self, layout):
        """The compiled evaluation's arrays (:mod:`manifit.kernels`; its formula:
        ``kernel_family``);
        the compact SO(3) storage holds the body vectors already."""
        d, n = self._d, self.n_segments
        if layout.so3 and self._left_body is not None:
            left, right = self._left_body, self._right_body
        else:
            left = layout.vectors(self._left, d[:n, None], 2)
            right = layout.vectors(self._right, d[1:, None], 2)
        return (layout.points(d, 1), left, right)

    def _eval(self, k, tau):
        out = curve_eval(self, k, tau)   # compiled kernel (None: NumPy path)
        if out is None:
            out = eval_flat(self, k, tau)    # exactly Euclidean, compiled (._euclidean)
        if out is not None:
            return out
        M = self._manifold
        xl, xr = self._tangents(k, tau)
        L = M.exp(self._d[k], xl)
        R = M.exp(self._d[k + 1], xr)
        # Outside the domain the weight stays at 0 or 1 (the end's tangent cubic
        # continues); inside, tau stays unclipped so that the segment formula is
        # smooth across the knots for the finite-difference stencils.
        n = self.n_segments
        out = ((k == 0) & (tau < 0.0)) | ((k == n - 1) & (tau > 1.0))
        w = _smoothstep(np.where(out, np.clip(tau, 0.0, 1.0), tau))
        w = w.reshape((len(k),) + (1,) * (L.ndim - 1))
        return M.exp(L, w * M.log(L, R))

    def _jets(self, E, k, tau, frozen):
        """``B = exp_L(w log_L R)`` with ``L = exp_{d_k}(x(tau))``, ``R =
        exp_{d_{k+1}}(y(tau))`` over the jets of `E` (:mod:`.._derivatives`; the
        weight held at 0 or 1 outside the domain, where ``_eval`` clamps it)."""
        L = E.exp(E.point(self._d[k]), E.tangent(*cubic_jets(self._left, k, tau)))
        R = E.exp(E.point(self._d[k + 1]), E.tangent(*cubic_jets(self._right, k, tau)))
        return E.geo(L, R, E.scalar(*_blend_weight(tau, frozen), len(self._batch_shape)))

    def _control_points(self, i):
        """Control points of the left Bézier curve, exp at d_i of its control vectors."""
        if self._left_body is None:
            return self._manifold.exp(self._d[i], self._left[i])
        return self._manifold.exp(self._d[i], _ambient(self._d[i], self._left_body[i]))

    def _direct(self, s, nu, extrapolate):
        return call_flat(self, s, nu, extrapolate)     # exactly Euclidean (._euclidean)

    # A fit on exactly Euclidean data keeps the spline's controls and builds the
    # arrays above on first use (._euclidean); curve files hold the arrays.
    def __getattr__(self, name):
        return lazy_attribute(self, name)

    def _state(self):
        if self._left_body is not None:
            # The curve files keep the ambient arrays (materialised, not cached
            # here) and the body vectors, so that a loaded curve evaluates to the
            # same bits.
            plain = object.__new__(type(self))
            plain.__dict__.update(self.__dict__)
            for key in ("_tv", "_left", "_right"):
                if key not in plain.__dict__:
                    plain.__dict__[key] = getattr(type(self), key).func(self)
            return super(BlendedCubicSpline, plain)._state()
        materialise(self)
        state = super()._state()
        state.pop("_euclid_x", None)
        return state


def _blend_weight(tau, frozen):
    """The blending weight ``3 tau^2 - 2 tau^3`` as ``_eval`` takes it and its first
    two tau-derivatives (`frozen`: the weight held outside the domain, NaN inside)."""
    held = ~np.isnan(frozen)
    w = np.where(held, frozen, _smoothstep(tau))
    dw = np.where(held, 0.0, 6.0 * tau * (1.0 - tau))
    ddw = np.where(held, 0.0, 6.0 - 12.0 * tau)
    return w, dw, ddw
