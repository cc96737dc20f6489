r"""The unrolled blended cubic spline (``method="unrolled"``).

The blended cubic spline of the paper (Definition 5.5) lifts every datum into the
tangent space of every data point :math:`d_i` by one logarithm,
:math:`\log_{d_i}(d_k)`.  On spread-out data that lift is a poor picture of the
data (a long logarithm distorts distances, and on the circle it even picks the
wrong turn), and the two tangent-space splines blended on a segment disagree:
the artefact of the paper's Section 7.1 (blend 66.7 against the optimum 17.8).
The paper leaves it open (Sections 7.1 and 8).

This module keeps the blend's evaluation (Algorithm 4, 3 exp + 1 log per time) and
its Euclidean weights, and changes two things:

1. *Unrolling.*  The data are carried into :math:`T_{q_i}\mathcal M` along the
   chain of reference points :math:`q_0, \dots, q_n` by parallel transport, as
   if the manifold were rolled without slipping along the chain (the discrete
   development of Cartan).  On a flat manifold this is exact; on the circle it
   is phase unwrapping.
2. *Moving references.*  The reference points start at the data and are moved
   onto the fitted curve, :math:`q_i \leftarrow \exp_{q_i}(P_{ii})`, where
   :math:`P_{ii}` is the tangent smoothing-spline value at :math:`t_i` in
   :math:`T_{q_i}\mathcal M`.

The fitting function is :func:`fit_unrolled`; the curve is an
:class:`UnrolledBlendedSpline`, a :class:`~manifit.BlendedCubicSpline` whose
references are the points :math:`q_i` instead of the data.
"""

from __future__ import annotations

import numbers
import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..._report import report
from ..._validation import check_convergence, check_problem
from ..._warnings import CutLocusWarning, ManifitWarning
from ...engine import SplineFactor, junction
from ...manifolds._base import ManifoldLike
from .._boundary import boundary_factor, refuse, transported_ends
from .._chain import _expand, chain
from .._curve import _readonly
from .._development import FRAME_MAX_DIM, compiled_kind, frame_dim
from ._developed_lift import compiled_lift, developed_lift, transported_lift
from ._pairwise import pairwise_lift
from .blend import BlendedCubicSpline, blend_rows

__all__ = ["fit_unrolled", "UnrolledBlendedSpline", "UnrollingConvergenceWarning"]

#: Most reference updates when ``passes=None`` ("iterate until converged").
MAX_PASSES = 20
#: Depth of the Anderson acceleration of the reference updates.
ANDERSON_DEPTH = 3
#: An accelerated step longer than this multiple of the plain one is not taken.
ANDERSON_MAX_RATIO = 10.0
# Logarithms reaching this fraction of the injectivity radius warn.
_CUT_MARGIN = 0.999


class UnrollingConvergenceWarning(ManifitWarning):
    """The reference points of :func:`fit_unrolled` did not settle (the last
    step was not below `tol`) within the allowed number of passes.

    Examples
    --------
    With ``tol=0`` the reference points can never settle:

    >>> import warnings
    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.arange(6.0)
    >>> y = np.stack([np.cos(t / 3), np.sin(t / 3), 0.1 * np.cos(t)], axis=-1)
    >>> y /= np.linalg.norm(y, axis=-1, keepdims=True)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always", manifit.UnrollingConvergenceWarning)
    ...     curve = manifit.fit_unrolled(Sphere(2), t, y, lam=0.1, passes=None, tol=0.0)
    >>> [w.category.__name__ for w in caught]
    ['UnrollingConvergenceWarning']
    """


def _lift_unrolled(M, t, q, y, ctx):
    """One pass: the chain, the tangent control vectors (n+1, 6, *batch, *ps)
    of the data unrolled into every T_{q_i}, and the cut-locus ratios."""
    T, cont, ratio, dratio = _lift_pass(M, t, q, y, ctx)
    if ctx.bc is not None and ctx.bc.has_values:
        # the end velocities, carried along the chain (frame coordinates unchanged)
        T = T + transported_ends(M, t, q, ctx.rows, ctx.valid, ctx.factor, ctx.bc,
                                 chain(M, q, t))
    return T, cont, ratio, dratio


def _lift_pass(M, t, q, y, ctx):
    if ctx.path == "compiled":
        return compiled_lift(ctx.kind, M, t, q, y, ctx.factor, ctx.rows, ctx.valid)
    links = chain(M, q, t)
    diag = M.log(q, y)                                         # V[k, k]
    dratio = np.asarray(M.cut_locus_ratio(q, diag), dtype=float)
    if ctx.path == "pairwise":
        T = pairwise_lift(M, t, q, y, ctx.wsel, links)
    elif ctx.path == "frames":
        T = developed_lift(M, t, q, diag, ctx.factor, ctx.rows, ctx.valid, links, ctx.d)[0]
    else:
        T = transported_lift(M, t, q, diag, ctx.factor, links)
    return T, links[3], links[4], dratio


def _knot_values(t, T):
    """P[i, i]: the tangent spline's value at t_i in T_{q_i} (junction (38))."""
    n = len(t) - 1
    P = np.empty((n + 1,) + T.shape[2:])
    P[0] = T[0, 2]
    P[n] = T[n, 3]
    if n > 1:
        inner = np.arange(1, n)
        P[1:n] = junction(t, T[1:n, 2], T[1:n, 3], inner)
    return P


def _anderson(M, q, P, history):
    r"""Anderson-accelerated reference update (type II, in the chart
    :math:`\log_{q}` at the current references).

    The plain update is the fixed-point map :math:`F(q) = \exp_q(P(q))`.  With
    :math:`x_j = \log_q q^{(j)}`, :math:`f_j = \log_q F(q^{(j)})` for the last
    iterates and :math:`r_j = f_j - x_j` (so :math:`x = 0`, :math:`f = r = P` now),
    the step is :math:`f - \sum_a \gamma_a (f - f_a)` with :math:`\gamma`
    minimising :math:`\|r - \sum_a \gamma_a (r - r_a)\|` in the metric
    (per batch element).  It falls back to the plain step :math:`P` without
    history or when the accelerated step is more than ``ANDERSON_MAX_RATIO``
    times longer.  Returns the tangent vectors at `q` to take.
    """
    if not history:
        return P
    k = M.point_ndim
    D, E = [], []
    for qj, fj in history:
        xj = M.log(q, qj)
        fj = M.log(q, fj)
        D.append(P - (fj - xj))
        E.append(P - fj)
    D = np.stack(D)                                               # (m, n+1, *b, *ps)
    E = np.stack(E)
    G = np.sum(np.asarray(M.inner(q, D[:, None], D[None])), axis=2)   # (m, m, *b)
    c = np.sum(np.asarray(M.inner(q, D, P)), axis=1)                  # (m, *b)
    G = np.moveaxis(G, (0, 1), (-2, -1))
    c = np.moveaxis(c, 0, -1)
    gamma = np.einsum("...ab,...b->...a", np.linalg.pinv(G, rcond=1e-10), c)
    gamma = np.moveaxis(gamma, -1, 0)                                 # (m, *b)
    x = P - np.einsum("a...,a...->...", _expand(gamma[:, None], k), E)
    ratio = np.sum(np.asarray(M.norm(q, x)) ** 2, axis=0) / np.maximum(
        np.sum(np.asarray(M.norm(q, P)) ** 2, axis=0), np.finfo(float).tiny)
    bad = ~np.isfinite(ratio) | (ratio > ANDERSON_MAX_RATIO ** 2)
    return np.where(_expand(bad, k), P, x)


def _warn_cut(ratio, dratio):
    bad_e = np.argwhere(np.asarray(ratio) >= _CUT_MARGIN)
    bad_d = np.argwhere(np.asarray(dratio) >= _CUT_MARGIN)
    if len(bad_e) == 0 and len(bad_d) == 0:
        return
    parts = [f"log_q[{int(b[0])}](q[{int(b[0]) + 1}])" for b in bad_e[:3]]
    parts += [f"log_q[{int(b[0])}](y[{int(b[0])}])" for b in bad_d[:3]]
    warnings.warn(
        f"data or reference points at or near a cut locus: {', '.join(parts)} reach "
        f"{_CUT_MARGIN:g} of the injectivity radius; the minimizing geodesic is (nearly) "
        "not unique there, so the unrolled curve depends on an arbitrary choice of branch.",
        CutLocusWarning, stacklevel=3)


class UnrolledBlendedSpline(BlendedCubicSpline):
    r"""Unrolled blended cubic spline (``method="unrolled"``), see :func:`fit_unrolled`.

    Evaluated exactly as the blended cubic spline (Algorithm 4): on segment
    ``k``, ``L = exp_{q_k}(x~(tau))``, ``R = exp_{q_{k+1}}(y^(tau))`` and the
    geodesic average with weight ``w(tau) = 3 tau^2 - 2 tau^3``: 3 exp and 1 log
    per time.  The references are the :attr:`reference_points` ``q_i`` (points on
    the curve) instead of the data, and :attr:`reference_index` ``i`` means the
    tangent space at ``q_i``.  Stored: ``6n - 4`` tangent vectors and the
    ``n`` reference points.

    Parameters
    ----------
    manifold, t, lam
        As for :class:`~manifit.ManifoldCurve`.
    q : ndarray, shape (n, *batch_shape, *point_shape)
        The reference points ``q_i`` (points on the curve after the sweeps).
    rows, tv, valid : ndarray
        As for :class:`BlendedCubicSpline`, with the tangent spaces at ``q_i``.
    steps : array_like of float
        The largest move of a reference point in each pass
        (:attr:`reference_steps`).
    continued : array_like of bool, shape (n,)
        Which chain edges were continued past the cut locus
        (:attr:`continued_edges`).

    Examples
    --------
    Its reference points move onto the curve, sweep after sweep:

    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.arange(6.0)
    >>> y = Sphere(2).projection(np.stack([np.cos(t), np.sin(t), np.full(6, 0.3)], axis=-1))
    >>> curve = manifit.fit_unrolled(Sphere(2), t, y, lam=1e-3)
    >>> type(curve).__name__, curve.reference_points.shape
    ('UnrolledBlendedSpline', (6, 3))
    >>> bool(curve.reference_steps[-1] < 1e-6)          # the sweeps have converged
    True
    >>> bool(np.allclose(curve(curve.t), curve.reference_points))
    True
    """

    method = "unrolled"
    fit_cost = 4.5
    windowed_lift = False
    moving_references = True

    def __init__(self, manifold, t, lam, q, rows, tv, valid, steps, continued):
        super().__init__(manifold, t, lam, q, rows, tv, valid)
        self._steps = _readonly(steps)
        cont = np.array(continued, dtype=bool, copy=True)
        cont.setflags(write=False)
        self._continued = cont

    @property
    def reference_points(self):
        """The reference points ``q_i``, shape ``(n, *batch_shape, *point_shape)``:
        the curve's values at the knots at convergence."""
        return self._d

    @property
    def reference_steps(self):
        """``max_i d(q_i_new, q_i)`` of every reference update, in order (its
        length is the number of updates; the last entry is below `tol` when the
        iteration converged)."""
        return self._steps

    @property
    def continued_edges(self):
        """Where the chain edge from ``q_i`` to ``q_{i+1}`` is a continued
        (non-minimizing) geodesic branch; shape ``(n, *batch_shape)``."""
        return self._continued


def _check_passes(passes):
    if passes is None:
        return None
    if isinstance(passes, (bool, np.bool_)) or not isinstance(passes, numbers.Integral):
        raise TypeError(f"`passes` must be an integer or None; got {type(passes).__name__}.")
    if passes < 0:
        raise ValueError(f"`passes` must be >= 0; got passes = {passes}.")
    return int(passes)


class _Context:
    """What every pass of one fit shares: the factor (with the end conditions
    `bc`, None for natural ends), the rows and the lift path."""

    def __init__(self, M, t, w, lam, path, bc=None):
        n = len(t) - 1
        self.bc = bc
        self.factor = SplineFactor(t, w, lam)
        if bc is not None:
            if not M.is_flat:
                refuse(bc if bc.periodic else None, "unrolled",
                       "its data are developed along the open chain of references, which "
                       "does not close on a curved manifold: use method='blend'",
                       "'natural', 'clamped', 'not-a-knot' or given end derivatives")
            self.factor = boundary_factor(t, w, lam, bc, self.factor)
        self.rows, self.valid = blend_rows(n)
        self.d = frame_dim(M)
        if path == "auto":
            path = "frames" if self.d is not None else "transported"
        if path == "transported":
            refuse(bc, "unrolled", f"on {M!r} its lift is the banded solve carried by transport, "
                   "which has natural ends only (the frames' lift needs dimension <= "
                   f"{FRAME_MAX_DIM} and random_tangent)")
        self.kind = compiled_kind(M) if path == "frames" else None
        if self.kind is not None:
            path = "compiled"       # the frames' lift by the compiled kernels
        self.path = path
        if path == "pairwise":
            W = self.factor.weights()
            self.wsel = W[np.clip(self.rows, 0, 2 * n + 1)] * self.valid[..., None]


def fit_unrolled(M: ManifoldLike, t: ArrayLike, y: ArrayLike, w: ArrayLike | None = None,
                 lam: float | None = None, *, passes: int | None = 3, tol: float = 1e-10,
                 accelerate: bool = True, bc_type: Any = "natural",
                 _lift: str = "auto") -> UnrolledBlendedSpline:
    r"""Fit the unrolled blended cubic spline to time-labelled manifold data.

    Parameters
    ----------
    M : Manifold
        The manifold (or any object with ``exp``, ``log`` and ``point_shape``).
    t : array_like, shape (n,)
        Strictly increasing times, at least two.
    y : array_like, shape (n, *batch, *M.point_shape)
        Data points (several curves at once along the batch axes).
    w : array_like, shape (n,), optional
        Positive weights (default all ones).
    lam : float
        Smoothing parameter ``>= 0`` (SciPy's convention, weight of the roughness
        term): ``0`` interpolates, ``np.inf`` gives the regression limit.
    passes : int or None, optional
        Number ``K`` of reference updates (default 3): the lift is computed at
        most ``K + 1`` times, fewer if an update moves no reference point by
        `tol` or more.  ``None`` iterates until that happens, at most
        ``MAX_PASSES = 20`` updates, and warns if it does not.
    tol : float, optional
        Convergence threshold on ``max_i d(q_i_new, q_i)`` (default 1e-10); not
        the truncation of the weights (the ``tol`` of
        :func:`manifit.make_smoothing_spline`), which the unrolled lift has no
        use for.
    accelerate : bool, optional
        If True (default), the reference updates after the first are
        Anderson-accelerated (depth ``ANDERSON_DEPTH = 3``, see Notes); if False,
        the plain fixed-point iteration :math:`q_i \leftarrow \exp_{q_i}(P_{ii})`.
        Both have the same fixed points.
    bc_type : str or pair, optional
        End conditions of the tangent-space splines, as in
        :func:`manifit.make_interp_spline` (default ``"natural"``); not
        ``"periodic"`` on a curved manifold (the development along the chain of
        references does not close there).

    Returns
    -------
    UnrolledBlendedSpline
        A callable ``curve(s, nu=0, extrapolate=None)``; output shape
        ``s.shape + y.shape[1:]``.

    Raises
    ------
    ValueError, TypeError
        For invalid input (as :func:`manifit.make_smoothing_spline`), ``passes < 0``
        or ``tol < 0``.

    Warns
    -----
    UnrollingConvergenceWarning
        With ``passes=None``, if the references have not settled after 20 updates.
    CutLocusWarning
        If a principal chain edge or a datum's logarithm reaches 0.999 of the
        injectivity radius.
    AccuracyWarning
        For nearly coincident times (as :func:`manifit.make_smoothing_spline`).

    See Also
    --------
    manifit.make_smoothing_spline : ``method="blend"``, the paper's blended spline.
    manifit.geodesic_regression : the ``lam = inf`` reference.

    Notes
    -----
    The Euclidean problem solved in every tangent space is the one of
    :func:`scipy.interpolate.make_smoothing_spline`,

    .. math::

        \min_f \sum_{k=0}^n w_k \|V_{ik} - f(t_k)\|^2 + \mathrm{lam} \int_{t_0}^{t_n}
        \|f''(t)\|^2 dt ,

    with Bézier controls :math:`X = W V_i` (the weight matrix :math:`W` of the
    blend, rows summing to one).  The data :math:`V_{ik} \in T_{q_i}\mathcal M`
    are the developed data.  With edges :math:`e_i` from :math:`q_i` to
    :math:`q_{i+1}`, midpoints :math:`m_i = \exp_{q_i}(e_i/2)`, reverse edges
    :math:`\bar e_i = -\mathrm{PT}_{i \to i+1}(e_i)` and

    .. math::

        V_{kk} = \log_{q_k} d_k, \qquad
        V_{ik} = e_i + \mathrm{PT}_{i+1 \to i}(V_{i+1,k})\ (k > i), \qquad
        V_{ik} = \bar e_{i-1} + \mathrm{PT}_{i-1 \to i}(V_{i-1,k})\ (k < i),

    each datum is carried to :math:`T_{q_i}` along the chain.  The control vectors
    at :math:`q_i` are rows :math:`2i-2, \dots, 2i+3` of :math:`W V_i` (as the
    blend's), and, except on the last pass, :math:`q_i \leftarrow \exp_{q_i}(P_{ii})`
    with :math:`P_{ii}` the junction (38) of rows :math:`2i, 2i+1` (the spline's
    value at :math:`t_i`).  The references start at the data.

    *Properties.*  On a flat manifold the development is exact and every tangent
    space holds the same spline: the Euclidean smoothing spline in
    :math:`\mathbb R^m`.  At ``lam = 0`` the tangent spline interpolates
    :math:`V_{ii} = \log_{q_i} d_i`, so the references stay at the data and the
    curve interpolates.  The curve is :math:`C^1` at the knots (both sides are the
    spline in :math:`T_{q_k}`) and costs 3 exp + 1 log per evaluation.  At a fixed
    point (:math:`P_{ii} = 0`) the developments at neighbouring references are
    related by :math:`V_{i+1,\cdot} = \mathrm{PT}(V_{i\cdot} - e_i)`, so the
    tangent spline at :math:`q_i` reaches :math:`e_i` at :math:`t_{i+1}`; with
    ``lam = inf`` (a straight line in each tangent space) this makes the chain
    one geodesic and :math:`L = R` on it: the curve is an exact geodesic.

    *Why it cannot be geodesic regression.*  At that geodesic
    :math:`\gamma` the line fit makes the transported residuals
    :math:`\mathrm{PT}_{\gamma(t_k) \to \gamma(t_i)} \log_{\gamma(t_k)} d_k` sum to
    zero with the weights :math:`w_k` and :math:`w_k t_k`.  Least-squares geodesic
    regression (Fletcher 2013) instead makes :math:`\sum_k w_k (d\exp)_k^*
    \log_{\gamma(t_k)} d_k` vanish, where the adjoint differentials of
    :math:`(p, v) \mapsto \exp_p((t_k - \bar t) v)` are Jacobi fields: on the unit
    sphere the residual component normal to :math:`\gamma` is weighted by
    :math:`\cos((t_k - \bar t)|v|)` and :math:`\sin((t_k - \bar t)|v|)/|v|`
    instead of :math:`1` and :math:`t_k - \bar t`.  Any per-datum lift with
    Euclidean weights (weights that depend on ``t``, ``w``, ``lam`` only) applies
    the same weights to every residual whatever its direction, so the two sets of
    equations coincide only when the residuals vanish or the manifold is flat.
    With three or more data points (``n >= 2`` here; two points are always fitted
    exactly) the residuals are generically nonzero, and the curves differ, by
    an amount of order curvature x residual x length^2 (small: see the tests).

    *Branch continuation* (on the circle this is phase unwrapping).  For
    ``i >= 1`` and a finite injectivity radius ``r`` at :math:`q_i`, the principal
    edge :math:`e = \log_{q_i} q_{i+1}` is replaced by the other way round the
    closed geodesic through it, :math:`e' = e - 2r\,e/|e|` (exact on spheres and
    SO(n) one-parameter subgroups), when (a) :math:`e'` reaches :math:`q_{i+1}`,
    :math:`d(\exp_{q_i} e', q_{i+1}) \le` ``REACH_RTOL`` :math:`|e'|` (2 %), and
    (b) it lowers the discrete acceleration of the development,
    :math:`\|e'/h_i - v_{i-1}\| < \|e/h_i - v_{i-1}\|` with :math:`v_{i-1}` the
    previous edge's velocity at :math:`q_i`.  Otherwise the principal logarithm
    is kept (always for ``i = 0`` and on manifolds with infinite injectivity
    radius).  Transport along a continued edge uses the pole ladder through that
    branch's midpoint.

    *Convergence.*  The plain update :math:`q \leftarrow F(q) = \exp_q(P(q))` is
    exact in one step on a flat manifold and contracts linearly otherwise, at a
    rate that grows with the curvature times the squared length of the data
    (about 0.25 per pass for geodesics of length 3 on the unit sphere at
    ``lam = inf``, which then needs up to 20+ passes to reach 1e-10).  With
    ``accelerate=True`` every update after the first is Anderson's type-II
    mixing of the last ``ANDERSON_DEPTH = 3`` iterates in the chart
    :math:`\log_q` (see :func:`_anderson`); it has the same fixed points and in
    the tests reaches 1e-10 within 11 passes.  ``reference_steps`` records the
    steps.

    *Transport.*  ``M.transport(p, q, v)`` if the manifold provides it (along the
    minimizing geodesic: closed forms on spheres, SO(n), the quaternions and
    SE(3)), else :func:`_pole_ladder` (2 exp + 2 log, exact on symmetric spaces).

    *Cost.*  Each pass is O(n) at every ``lam`` for n data: the chain (about n
    logs, 2n exps and n transports, vectorised with the branch choice as a prefix
    scan), n datum logs, and the lift.  On manifolds of dimension up to
    ``FRAME_MAX_DIM = 32`` with frames (all of the zoo: spheres, SO(n), SPD,
    Grassmann, hyperbolic, Kendall, SE(3), quaternions, products) the lift is
    one Euclidean smoothing spline of the data developed with transported frames
    (``n dim`` transports, no loop over n; :mod:`._developed_lift`); above it
    (e.g. ``FixedRankPSD(3024, 20)``, dim ~ 6e4) and on user manifolds without
    ``random_tangent``, the same spline solved with the banded substitutions
    carried by transport (about 8n transports, one Python step per knot).  Both
    equal the pairwise sweep of the definition above to rounding where the
    transports are linear isometries inverse to each other (symmetric spaces);
    on FixedRankPSD, where the pole ladder is not linear, they differ from it by
    that ladder's error.  On ``SO(3)`` and ``Sphere(n)`` (exact types) with the
    compiled kernels on, the chain, the frames and the developed data are one
    compiled sweep (body rotations as the frames of SO(3)), leaving the banded solve and the reference update.
    Measured on 2 cores: about 0.6 s for 1e5 points on S^2 and 1 s on SO(3) at
    ``lam > 0`` (a third of that at ``lam = 0``, where 2 passes settle).  The
    default (3 updates, 4 passes) costs 4 passes.

    References
    ----------
    P.-Y. Gousenbourger, E. Massart, P.-A. Absil, "Data fitting on manifolds with
    composite Bézier-like curves and blended cubic splines", preprint 2018:
    Section 5 (Definition 5.5, the blend reused here), Section 7.1 (the circle
    example and the reference-point artefact), Section 8 (the open problems).
    P. T. Fletcher, "Geodesic regression and the theory of least squares on
    Riemannian manifolds", IJCV 105 (2013).  M. Lorenzi, X. Pennec, "Efficient
    parallel transport of deformations in time series of images: from Schild's to
    pole ladder", JMIV 50 (2014).

    Examples
    --------
    The circle example of Section 7.1, where the blend's references distort the
    data: the unrolled spline is the exact optimum there (17.74 in the paper's
    metric, against 66.7 for the blend).

    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> a = np.deg2rad([-120.0, 179.0, 0.0, 181.0, 120.0])
    >>> y = np.stack([np.cos(a), np.sin(a)], axis=-1)
    >>> curve = fit_unrolled(Sphere(1), np.arange(5.0), y, lam=1e-8)
    >>> round(float(manifit.acceleration_norm(curve, 100)), 2)
    17.74
    >>> bool(np.allclose(curve(np.arange(5.0)), y, atol=1e-6))
    True
    """
    p = check_problem(M, t, y, w, lam, need_lam=True, bc_type=bc_type)
    passes = _check_passes(passes)
    tol = check_convergence(tol)
    if not isinstance(accelerate, (bool, np.bool_)):
        raise TypeError(f"`accelerate` must be a bool; got {type(accelerate).__name__}.")
    return p.stamp(unrolled_spline(p.M, p.t, p.y, p.w, p.lam, passes, tol, accelerate, _lift,
                                   p.bc))


def unrolled_spline(M, t, y, w, lam, passes=3, convergence=1e-10, accelerate=True, lift="auto",
                    bc=None):
    """:func:`fit_unrolled` for checked arguments (`convergence`: its `tol`; `bc` the
    checked end conditions, None for natural ends)."""
    tol = convergence
    converge = passes is None
    max_updates = MAX_PASSES if converge else passes

    ctx = _Context(M, t, w, lam, lift, bc)
    rows, valid = ctx.rows, ctx.valid

    q = np.array(y, dtype=float, copy=True)
    steps: list[float] = []
    history: list[Any] = []          # (q^j, F(q^j)) of the last updates
    while True:
        T, cont, ratio, dratio = _lift_unrolled(M, t, q, y, ctx)
        report(len(steps) + 1, max_updates + 1, f"unrolled lift {len(steps) + 1}")
        if len(steps) == max_updates or (steps and steps[-1] < tol):
            break
        P = _knot_values(t, T)
        x = _anderson(M, q, P, history) if accelerate else P
        q_new = M.exp(q, x)
        steps.append(float(np.max(M.dist(q_new, q), initial=0.0)))
        if accelerate:
            history = (history + [(q, M.exp(q, P))])[-ANDERSON_DEPTH:]
        q = q_new
    _warn_cut(ratio, dratio)
    if converge and not (steps and steps[-1] < tol):
        warnings.warn(
            f"the reference points of the unrolled spline did not settle within "
            f"{MAX_PASSES} passes: the last step was {steps[-1]:.3g} >= tol = {tol:g}; "
            "the curve is still C^1 and well defined but depends on the number of passes.",
            UnrollingConvergenceWarning, stacklevel=3)
    T = T * valid.reshape(valid.shape + (1,) * (T.ndim - 2))
    return UnrolledBlendedSpline(M, t, lam, q, rows, T, valid, np.asarray(steps), cont)
