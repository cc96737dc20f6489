r"""``lam=None`` for ``method="variational"``: the exact criteria of the curve returned.

The minimiser of objective (1) has its own hat matrix, the influence of each
datum on its fitted value from the Gauss–Newton system at the optimum
(:mod:`manifit.methods._variational_cv`), so its GCV and leave-one-out scores
cost one O(n) selected inversion after the fit.  The search:

1. The developed criterion (:mod:`manifit.selection._developed`, O(n) per value,
   no manifold fit) is minimised over the default range: a first guess
   :math:`\mathrm{lam}_d`.
2. The exact criterion is scored at :math:`\mathrm{lam}_d\,10^{k/2}`,
   :math:`k = -2, \dots, 2`, each fit started from the fit of the nearest value
   already made (two or three Gauss–Newton steps); while the lowest score lies at
   an end of the values scored, one more value half a decade beyond is scored
   (at most :data:`MAX_EXTEND` of them).
3. Bounded Brent minimisation in :math:`\log \mathrm{lam}` between the
   neighbours of the lowest score (``xatol`` :data:`XATOL`).

Every value scored is recorded in ``curve.lam_search`` with its exact score, and
the ``lam`` returned is the one of lowest score among them (ties: the larger),
with its curve: the choice minimises the criterion it reports.  Where every score
is zero to rounding (data on one geodesic) the largest value scored is returned.
A ``lams`` given by the user is scored as it is (then refined the same way,
inside its range).
"""

from __future__ import annotations

import numpy as np

from ._criteria import _Criterion

__all__ = []

#: Most values scored beyond the first five while the lowest lies at an end.
MAX_EXTEND = 8
#: Tolerance of the refinement, in ``log(lam)`` (a few percent in ``lam``).
XATOL = 0.03
#: Most evaluations of the refinement.
REFINE_MAX = 8


class _Exact:
    """The exact criterion of the variational fit as a function of ``lam``, every
    fit started from the nearest one made; remembers the best curve."""

    def __init__(self, M, t, y, w, method, criterion, fit, progress=None):
        self.t, self.N, self.criterion, self.fit = t, len(t), criterion, fit
        self.own = _Criterion(M, t, y, w, method, criterion, 5)
        self.seen: dict[float, float] = {}
        self.starts: dict[float, tuple] = {}
        self.best = None                       # (score, lam, curve)
        self.progress = progress
        flat = y.reshape(len(t), -1)
        self.zero = _Criterion(None, t, flat, w, None, criterion, 5).zero

    def _start(self, lam):
        if not self.starts:
            return None
        if not 0 < lam < np.inf:              # the ends: the nearest fit made
            near = min(self.starts) if lam == 0 else max(self.starts)
        else:
            near = min(self.starts, key=lambda x: abs(np.log(x / lam)))
        return self.starts[near]

    def __call__(self, lam):
        from ..methods._variational_cv import combine_scores

        lam = float(lam)
        if lam in self.seen:
            return self.seen[lam]
        try:
            curve = self.fit(lam, self._start(lam))
        except ValueError:                     # a fit out of floating-point range
            self.seen[lam] = np.nan
            return np.nan
        parts = curve.__dict__.pop("_score_parts", None)   # not part of the curve's state
        if parts is None:                     # lam = inf: the least-squares geodesic
            v = self.own.of_curve(curve, lam)
        else:
            v = float(combine_scores(parts, self.N)[self.criterion])
        if not np.isfinite(v):
            v = np.nan
        self.seen[lam] = v
        self.starts[lam] = (np.array(curve.knots), np.array(curve.velocities))  # writeable
        if np.isfinite(v):
            key = (v if v > self.zero else 0.0, -lam)
            if self.best is None or key < self.best[0]:
                self.best = (key, lam, curve)
        if self.progress is not None:
            self.progress(len(self.seen), None, f"lam = {lam:.3g}, {self.criterion} = {v:.3g}")
        return v

    def record(self):
        lams = np.array(sorted(self.seen))
        return lams, np.array([self.seen[x] for x in lams])


def exact_scores_at(M, t, y, w, method, criterion, lams, fit):
    """The exact criterion of the variational fits at `lams` (the smoothest first,
    each fit started from the previous one), in the order of `lams`."""
    ex = _Exact(M, t, y, w, method, criterion, fit)
    for lam in np.sort(lams)[::-1]:
        ex(lam)
    return np.array([ex.seen[float(lam)] for lam in lams])


def _argmin(scores, zero):
    """Index of the lowest finite score (scores at rounding level count as zero;
    ties: the last, the larger lam)."""
    s = np.where(np.isfinite(scores), scores, np.inf)
    s = np.where(s <= zero, 0.0, s)
    return int(np.flatnonzero(s == s.min())[-1])


def exact_search(M, t, y, w, method, criterion, lams, grid, guess, fit, progress=None):
    """``(curve, lam, lams scored, scores)``: see the module notes.  `guess` is the
    first guess of ``lam`` (the developed choice; None: the middle of `grid`),
    `fit(lam, start)` the variational fit with its score parts."""
    ex = _Exact(M, t, y, w, method, criterion, fit, progress)
    if lams is not None:
        values = np.sort(np.asarray(lams, dtype=float))
        for lam in values[::-1]:               # the smoothest first: the best starts
            ex(lam)
        lo, hi = values[0], values[-1]
    else:
        lam0 = (guess if guess is not None and 0 < guess < np.inf
                else float(np.sqrt(grid[0] * grid[-1])))
        lo, hi = float(grid[0]) * 1e-2, float(grid[-1])
        for k in (0, 1, -1, 2, -2):
            ex(np.clip(lam0 * 10.0 ** (k / 2), lo, hi))
        for _ in range(MAX_EXTEND):
            g, s = ex.record()
            i = _argmin(s, ex.zero)
            if 0 < i < len(g) - 1 or not np.isfinite(s[i]) or s[i] <= ex.zero:
                break
            nxt = g[0] / 10 ** 0.5 if i == 0 else g[-1] * 10 ** 0.5
            if not lo <= nxt <= hi:
                break
            ex(nxt)
    _refine(ex, lo, hi)
    if ex.best is None:
        raise ValueError("`lams` must contain a value with a finite score; every lam gave nan "
                         "(lam = 0 has no GCV on a manifold, or the fits failed).")
    g, s = ex.record()
    _, lam, curve = ex.best
    return curve, lam, g, s


def _refine(ex, lo, hi):
    """Bounded Brent in log lam between the neighbours of the lowest score."""
    g, s = ex.record()
    i = _argmin(s, ex.zero)
    if not np.isfinite(s[i]) or s[i] <= ex.zero or not 0 < g[i] < np.inf:
        return
    a = g[i - 1] if i > 0 else max(g[i] / 10 ** 0.5, lo)
    b = g[i + 1] if i < len(g) - 1 else min(g[i] * 10 ** 0.5, hi)
    if not (0 < a < g[i] < b < np.inf):
        return
    from ._brent import bounded_min

    def f(x):
        v = ex(g[i] * np.exp(x))
        return v if np.isfinite(v) else np.inf

    bounded_min(f, np.log(a / g[i]), np.log(b / g[i]), xatol=XATOL, maxfev=REFINE_MAX)
