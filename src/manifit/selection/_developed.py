r"""``lam=None`` in O(n) per candidate: the criteria scored on the developed data.

The developed data :math:`D \in \mathbb R^{(n+1) \times \dim}` of
:mod:`manifit.methods._development` are the data carried along the
chain of references into one Euclidean space by transported frames.  Every
criterion (GCV, leave-one-out, k-fold) is scored as SciPy would score the
Euclidean smoothing spline of :math:`D` with the same times and weights: GCV and
leave-one-out with one O(n) hat diagonal per ``lam`` (residuals and
:math:`\operatorname{diag}(I - S)` in one compiled pass,
:func:`manifit.engine.score_parts`, or
:meth:`manifit.engine.SplineFactor.residual_parts` where it does not apply),
k-fold with ``k`` O(n) Euclidean refits.  No manifold fit is made per candidate.

What this is, per method (as its curve class declares ``moving_references``):

``"unrolled"`` (references that move)
    The choice of ``lam`` alternates with the reference updates: develop along
    the data, choose ``lam``, fit (moving the references onto the curve),
    develop along the new references, choose again, until ``lam`` settles
    (relative change below 1 %, at most :data:`OUTER_MAX` rounds; every fit
    starts from the data, so the curve is the fit at the returned ``lam``).  A
    later round first scores its development at ``lam`` and ``lam (1 -+ 1 %)``
    only: where ``lam`` is the least of the three, ``lam`` has settled (3 scores
    instead of a search).  From :data:`COARSE_MIN` points on, the first round
    scans every 8th value of the default grid (4 decades apart) before the bounded
    search refines in the bracket of the best (about 17 scores instead of 57).
    At a fixed point of the
    reference updates the tangent residual is the manifold residual,
    :math:`\|D_i - g_i\| = \|\log_{q_i} d_i\| = \operatorname{dist}(B(t_i), d_i)`
    (the curve passes through :math:`q_i` at :math:`t_i`), so the GCV score is
    the manifold GCV of the returned curve there, and the hat matrix is the
    Euclidean one the fit applies in frame coordinates.
``"blend"``, ``"bezier"``, ``"bezier-midpoint"``, ``"bl1"``, ``"bl2"``, ``"tangent"``, ``"unwrap"``, ``"variational"``
    The data are developed once, along the chain of the data themselves, and the
    Euclidean criterion of that development is minimised; the method is then fitted
    at the chosen ``lam``.  Approximated: the residuals are those of the
    Euclidean spline of the developed data, not :math:`\operatorname{dist}(B(t_i),
    d_i)` of the method's own curve.  The two agree on flat manifolds (for the
    spline methods exactly) and differ, on curved ones, by terms of order
    curvature x residual x (distance along the chain)^2; unlike the direct
    logarithms, the development does not wrap far data the short way round, so
    the choice is not thrown off by data that go round a closed geodesic.  The
    choice is then checked by the method's own criterion a decade below
    (:mod:`manifit.selection`, "The check").
    ``lam_search="refit"`` scores the method's own curve instead (one fit per
    candidate; for small n).

Manifolds without frames (dimension above ``FRAME_MAX_DIM``, user manifolds
without ``random_tangent``) fall back to the refits.
"""

from __future__ import annotations

import numpy as np

from ..methods import curve_class
from ..methods._development import develop_along

__all__ = []

#: Most rounds of (choose lam, move references) for ``method="unrolled"``.
OUTER_MAX = 4
# lam has settled when it changes by less than this, relatively.
_SETTLE = 1e-2
#: From this many data points on, the first scan of the default grid for
#: ``method="unrolled"`` takes every
#: ``COARSE_STEP``-th value (the bounded search then refines in the bracket of the
#: best one); below it every value is scored.
COARSE_MIN = 5000
#: Stride of the coarse scan (the default grid has 2 values a decade: 4 decades).
COARSE_STEP = 8


class _Memo:
    """A score that remembers its values (the searches revisit lams)."""

    def __init__(self, score):
        self.score, self.seen = score, {}

    def __getattr__(self, name):
        return getattr(self.score, name)

    def __call__(self, lam):
        key = float(lam)
        if key not in self.seen:
            self.seen[key] = self.score(lam)
        return self.seen[key]


def _local_min(score, lam):
    """True where `lam` scores no worse than ``lam (1 -+ _SETTLE)``: then (the
    score unimodal there) its minimiser moved by less than ``_SETTLE``."""
    s0 = score(lam)
    return bool(np.isfinite(s0) and s0 <= score(lam * (1.0 - _SETTLE))
                and s0 <= score(lam * (1.0 + _SETTLE)))


def developed_data(M, t, y, q=None):
    """The data developed along the chain of `q` (default: the data), shape
    (n+1, batch * dim), or None where the manifold has no frames."""
    if M.is_flat:
        return y.reshape(len(t), -1)
    D = develop_along(M, t, y, q)
    return None if D is None else D.reshape(len(t), -1)


def choose_and_fit(M, t, y, w, method, criterion, k, lams, grid, search, fit, progress=None):
    """``(curve, lam, grid, scores)`` with the criterion scored on the developed
    data; None where the manifold has no frames.  `lams` are the user's values
    (None: `grid`, the default range); `search(score, grid)` runs the search; `fit(lam)` fits the method."""
    from ._criteria import _Criterion

    D = developed_data(M, t, y)
    if D is None:
        return None
    moving = curve_class(method).moving_references     # rounds of (choose, fit)

    def choose(D, near=None):
        score = _Memo(_Criterion(None, t, D, w, None, criterion, k))
        if near is None and lams is None and moving and len(t) >= COARSE_MIN:
            # The first round on many points: every COARSE_STEP-th grid value (the
            # ends kept), then the bounded search in the bracket of the best.
            coarse = np.unique(np.concatenate([grid[::COARSE_STEP], grid[-1:]]))
            return search(score, coarse)
        if near is not None and lams is None and 0 < near < np.inf:
            if _local_min(score, near):
                return near, None, None             # settled: kept with no search
            # Later rounds: a local grid around the last choice (3 decades), the
            # full grid only if the best value lands on its edge.
            local = near * np.logspace(-1.5, 1.5, 7)
            lam, g, s = search(score, local)
            if local[0] < lam < local[-1]:
                return lam, g, s
        return search(score, grid)

    lam, g, s = choose(D)
    if progress is not None:
        progress(1, OUTER_MAX + 1 if moving else 2, f"lam = {lam:.3g}")
    if not moving:
        return fit(lam), lam, g, s
    curve = fit(lam)
    for r in range(OUTER_MAX - 1):
        D = developed_data(M, t, y, curve.reference_points)
        new, g2, s2 = choose(D, lam)
        if progress is not None:
            progress(r + 2, OUTER_MAX + 1, f"lam = {new:.3g}")
        if g2 is not None:
            g, s = g2, s2
        settled = new == lam or (lam > 0 and np.isfinite(lam) and abs(new / lam - 1) < _SETTLE)
        if settled:
            break
        lam = new
        curve = fit(lam)
    return curve, lam, g, s
