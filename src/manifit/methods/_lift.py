r"""Lifting data into tangent spaces with the Euclidean weights (the paper's (23), (29)).

Every direct-log method of the paper computes, for reference points ``refs[a]``
(data points, or the midpoint of ``"tangent"``), tangent control vectors

.. math::

    T[a, k] = \sum_j W[\mathrm{rows}[a, k], j] \, \log_{\mathrm{refs}[a]}(y_j),

with the Euclidean weight matrix ``W`` of :class:`manifit.engine.SplineFactor`.
:func:`tangent_controls` picks the path: Euclidean manifolds go through the
banded solve directly (``log`` is a difference and the rows of ``W`` sum to one);
otherwise the windowed rows (linear in n, truncated at ``truncation``, the
``tol`` of the fit), or, for at most
1500 data whose weights do not decay, the dense weight matrix.  Logarithms that
reach the cut locus are reported by one :class:`~manifit.CutLocusWarning`.
"""

from __future__ import annotations

import numpy as np

from .. import kernels as _kernels
from .._warnings import BranchWarning, CutLocusWarning
from .._warnings import warn as _warn
from ..engine import SplineFactor, reference_blocks
from ..manifolds import SO
from ..manifolds._so3 import _vee3
from ._boundary import boundary_factor, flat_ends, lifted_ends

__all__ = []

# Data closer than this fraction of the injectivity radius to a cut locus warn.
_CUT_MARGIN = 0.999
# ... when their weight exceeds this: a datum at the cut locus moves a control
# by at most 2 r |weight| (r the injectivity radius, the data's scale there), so
# below 5e-9 the effect on the curve is under 1e-8 of that scale.
_CUT_WEIGHT = 5e-9


# The fused lift (manifit.kernels) runs the checks on a block only where a weighted
# log reaches this fraction of the injectivity radius (0.9, the lowest threshold of
# CutLocusCheck.add, less a margin for the rounding of the two paths).
_SCREEN = 0.9 * (1.0 - 1e-9)


# Up to this many data the dense weight matrix may be used (<= 36 MB); beyond,
# the windowed rows always (with windows spanning all data when they must).
_DENSE_MAX = 1500


# Lifting is done in blocks of about this many scalar entries.
_BLOCK = 1 << 22

# The manifold of the body-vector lift.
_SO3 = SO(3)


class CutLocusCheck:
    """Collects (reference, datum, batch...) index tuples whose logarithm reaches
    the injectivity radius, and warns once."""

    def __init__(self, M, t=None, y=None):
        self.M = M
        self.offenders = []
        self.count = 0
        self.branch = []
        self.branch_count = 0
        self.dev = None
        self._t, self._y = t, y

    def ratio(self, refs, logs):
        """Lengths of `logs` relative to the injectivity radius at `refs`, or None
        when the radius is infinite.  refs (c, *batch, *ps), logs (c, m, *batch, *ps)."""
        radius = np.asarray(self.M.injectivity_radius(refs))
        if not np.any(np.isfinite(radius)):
            return None
        # per factor on products and SE3 (their compact part only)
        return np.asarray(self.M.cut_locus_ratio(refs[:, None], logs), dtype=float)

    def add(self, ratio, relevant, ref_ids, data_ids):
        """ratio (c, m, *batch); relevant (c, m): pairs whose weights matter;
        ref_ids (c,) and data_ids (c, m) name the pairs."""
        if ratio is None:
            return
        rel = relevant.reshape(relevant.shape + (1,) * (ratio.ndim - 2))
        if self.dev is None and self._t is not None and np.any(rel & (ratio >= 0.9)):
            # Far data whose weight matters (0.9 of the injectivity radius): develop
            # the data along their chain once (O(n)), to compare branches; on the
            # compact parts only (the rotations of SE3, the compact factors of a
            # product: a flat part has one branch).
            from ._development import develop_along

            split = getattr(self.M, "compact_parts", lambda y: [(self.M, y)])
            parts = [(P, y, develop_along(P, self._t, y)) for P, y in split(self._y)]
            self.dev = [part for part in parts if part[2] is not None] or None
            if self.dev is None:
                self._t = None                        # no frames: no branch check
        if self.dev is not None and np.all(ref_ids >= 0):
            # The development reaches beyond the cut locus of the reference, where
            # no logarithm can follow it: the direct log is on another branch.
            far = np.zeros(ratio.shape, dtype=bool)
            for P, y, dev in self.dev:
                d = np.linalg.norm(dev[data_ids] - dev[ref_ids][:, None], axis=-1)
                radius = np.asarray(P.injectivity_radius(y[ref_ids]))
                far |= d > radius[:, None] * (1.0 + 1e-9)
            far &= rel
            self.branch_count += int(np.count_nonzero(far))
            for b in np.argwhere(far)[:max(0, 5 - len(self.branch))]:
                self.branch.append((int(ref_ids[b[0]]), int(data_ids[b[0], b[1]]))
                                   + tuple(int(x) for x in b[2:]))
        bad = ratio >= _CUT_MARGIN
        bad &= rel
        self.count += int(np.count_nonzero(bad))
        for b in np.argwhere(bad)[:max(0, 5 - len(self.offenders))]:
            self.offenders.append((int(ref_ids[b[0]]), int(data_ids[b[0], b[1]]))
                                  + tuple(int(x) for x in b[2:]))

    def warn(self):
        if self.offenders:
            _warn_cut_locus(self.offenders, self.count)
        if self.branch:
            _warn_branch(self.branch, self.branch_count)


def _fused(M, refs, y, lo, wts, body):
    """The fused lift of :mod:`manifit.kernels` (None: none for `M`); `body`:
    the SO(3) body rotation vectors (the caller checked the kernel kind)."""
    return _kernels.lift(M, refs, y, lo, wts, _CUT_WEIGHT, body=body)


def lift_body(refs, y, lo, wts, cut):
    """:func:`manifit.kernels.lift` for ``SO(3)`` with the body rotation vectors
    ``w`` (``log_p q = p hat(w)``) as the result: T (R, r, B*3) and rmax (R, B).

    refs (R, *batch, 3, 3), y (n1, *batch, 3, 3), lo (R,), wts (R, r, U); only
    where ``manifit.kernels.kind(M) == "so3"``.  The kernels and launch rules of
    ``lift`` (data lifted at themselves with dense weights: the antisymmetric
    kernel)."""
    return _kernels.lift(_SO3, refs, y, lo, wts, cut, body=True)


def _lift_full(M, refs, y, W, rows, valid, check, ref_ids, body=False):
    """Dense weights: T[a, k] = W[rows[a, k]] @ log_{refs[a]}(y) (O(n^2))."""
    R, r = rows.shape
    n1 = len(y)
    tail = y.shape[1:]
    F = int(np.prod(tail))
    wsel = W[np.clip(rows, 0, None)] * valid[..., None]
    step = max(1, _BLOCK // max(1, n1 * F))
    fused = _fused(M, refs, y, np.zeros(R, dtype=int), wsel, body)
    if fused is not None:
        out, rmax = fused
        for a in range(0, R, step):
            sl = slice(a, a + step)
            c = len(range(R)[sl])
            _screened_check(M, check, refs[sl], y, np.zeros(c, dtype=int), wsel[sl], rmax[sl],
                            ref_ids[sl])
        return out.reshape((R, r) + (tail[:-2] + (3,) if body else tail))
    out = np.empty((R, r, F))
    for a in range(0, R, step):
        sl = slice(a, a + step)
        c = len(range(R)[sl])
        logs = M.log(refs[sl][:, None], y[None])            # (c, n+1, *batch, *ps)
        relevant = np.abs(wsel[sl]).max(axis=1) > _CUT_WEIGHT  # (c, n+1): weights that matter
        check.add(check.ratio(refs[sl], logs), relevant, ref_ids[sl],
                  np.broadcast_to(np.arange(n1), (c, n1)))
        out[sl] = wsel[sl] @ logs.reshape(c, n1, F)
    return out.reshape((R, r) + tail)


def _screened_check(M, check, refs, y, lo, wts, rmax, ref_ids):
    """The cut-locus and branch checks of one block lifted by the fused kernel:
    the NumPy logs of the block and :meth:`CutLocusCheck.add` exactly as on the
    NumPy path, run only where they can report (a weighted pair at 0.9 of the
    injectivity radius, less a margin for rounding, or a development in use)."""
    if check.dev is None and not (rmax.size and rmax.max() >= _SCREEN):
        return
    U = wts.shape[2]
    j = np.minimum(lo[:, None] + np.arange(U), len(y) - 1)
    logs = M.log(refs[:, None], y[j])
    check.add(check.ratio(refs, logs), np.abs(wts).max(axis=1) > _CUT_WEIGHT, ref_ids, j)


def _lift_windowed(M, refs, y, ww, rows, check, ref_ids, body=False):
    """Windowed weights: only the data each reference's rows weigh (O(n window))."""
    R, r = rows.shape
    tail = y.shape[1:]
    F = int(np.prod(tail))
    if body:
        tail = tail[:-2] + (3,)
    out = np.empty((R, r, int(np.prod(tail))))
    step = max(1, _BLOCK // max(1, 4 * ww.width * F))
    for a in range(0, R, step):
        sl = slice(a, min(R, a + step))
        lo, wts = reference_blocks(ww, rows[sl])              # (c,), (c, r, U)
        c, _, U = wts.shape
        fused = _fused(M, refs[sl], y, lo, wts, body)
        if fused is not None:                                 # no (c, U, ...) logs
            out[sl] = fused[0]
            _screened_check(M, check, refs[sl], y, lo, wts, fused[1], ref_ids[sl])
            continue
        j = np.minimum(lo[:, None] + np.arange(U), len(y) - 1)  # padding: zero weights
        logs = M.log(refs[sl][:, None], y[j])                  # (c, U, *batch, *ps)
        check.add(check.ratio(refs[sl], logs), np.abs(wts).max(axis=1) > _CUT_WEIGHT, ref_ids[sl], j)
        out[sl] = wts @ logs.reshape(c, U, F)
    return out.reshape((R, r) + tail)


def tangent_controls(M, t, y, w, lam, refs, rows, ref_ids, truncation, body=False, bc=None):
    """Tangent control vectors ``T[a, k] = sum_j W[rows[a, k], j] log_{refs[a]}(y_j)``.

    Three exact-or-controlled paths: Euclidean manifolds use the banded solve
    directly (``log`` is a difference and the rows of W sum to one); otherwise the
    windowed weights of :class:`manifit.engine.WindowedWeights` (linear in n, truncated at
    `truncation`),
    or, for at most 1500 data whose weights do not decay (``truncation = 0``,
    ``lam = inf``, heavy smoothing, few data), the dense weight matrix.  Beyond
    1500 data the windowed rows are always used, spanning all data if they must,
    so memory stays bounded by the lifting blocks.

    ``body=True`` (only where ``manifit.kernels.kind(M) == "so3"``, i.e. the
    exact ``SO(3)`` with the kernels on) returns the body rotation vectors ``w``
    of the controls, ``T = refs hat(w)``: shape ``(R, r, *batch, 3)``, from the
    fused kernels (the same sums, without the 3 x 3 matrices).

    `bc` (a :class:`manifit.engine.BoundaryCondition`, None for natural ends)
    adds the correction of the end conditions, ``W -> W + C A^T`` and the end
    velocities (:func:`_boundary_lift`).
    """
    rows = np.asarray(rows)
    valid = rows >= 0
    n1 = len(t)
    if y.size == 0:                                   # an empty batch: no logarithms
        tail = y.shape[1:-2] + (3,) if body else y.shape[1:]
        return np.zeros(rows.shape + tail)
    factor = SplineFactor(t, w, lam)
    bfac = None if bc is None else boundary_factor(t, w, lam, bc, factor)
    if M.is_flat:
        y2 = y.reshape(n1, -1)
        x = (factor.controls(y2) if bfac is None else
             bfac.controls(y2, flat_ends(bc, y2.shape[1])))
        x = x.reshape((2 * n1,) + y.shape[1:])
        T = x[np.clip(rows, 0, None)]                  # a fresh gather, updated in place
        T -= refs[:, None]
        T[~valid] = 0.0
        return T
    check = CutLocusCheck(M, t, y) if refs is y else CutLocusCheck(M)
    h = np.diff(t)
    uneven = h.max() / h.min() if len(h) else 1.0
    dense_max = _DENSE_MAX if uneven <= 1e3 or lam == 0 else 2 * _DENSE_MAX
    ww = None
    if n1 > dense_max or truncation > 0:
        ww = factor.windowed(truncation)
        good = ww.worthwhile and np.isfinite(lam) and (uneven <= 1e3 or lam == 0)
        if n1 <= dense_max and not good:
            ww = None   # few data, weights that do not decay, or very uneven times: dense
    if ww is not None:
        T = _lift_windowed(M, refs, y, ww, rows, check, ref_ids, body)
    else:
        T = _lift_full(M, refs, y, factor.weights(), rows, valid, check, ref_ids, body)
    if bfac is not None:
        T = _boundary_lift(M, refs, y, rows, valid, T, bfac, bc, truncation, check, ref_ids,
                           body)
    check.warn()
    return T


def _boundary_lift(M, refs, y, rows, valid, T, bfac, bc, truncation, check, ref_ids, body):
    r"""`T` plus the lifted correction of the end conditions:
    ``C[rows[a, k]] . nu_a`` with ``nu_a = A^T log_{refs[a]}(y) + N e_a``, ``e_a`` the
    end velocities lifted into :math:`T_{refs[a]}` (:func:`._boundary.dlog`).

    Only the references whose rows the correction reaches (it decays away from
    the ends like the natural weights from the diagonal: about 27 references at
    each end for interpolation) and only the data its functionals weigh, both
    beyond `truncation` (relative to the natural weights, whose largest entries
    are about one; 0: all), so O(window^2) logarithms.
    """
    # The correction lives on the support of the engine's correction (knots near
    # the ends): the control rows 2s-1 .. 2s+2 of its knots s, and the data s.
    sup = bfac.support
    near = np.zeros(2 * bfac.n + 2, dtype=bool)
    for off in range(-1, 3):
        near[np.clip(2 * sup + off, 0, 2 * bfac.n + 1)] = True
    cand = np.flatnonzero((near[np.clip(rows, 0, None)] & valid).any(axis=1))
    idx = np.clip(rows[cand], 0, None)
    Cr = bfac.C[idx] * valid[cand][..., None]                        # (R', r, m)
    A = bfac.A[sup]                                                  # (|sup|, m)
    reach = (np.abs(Cr) * np.abs(A).max(axis=0)).sum(axis=2).max(axis=1)
    cut = 0.01 * truncation
    Br = None
    if bc.has_values:
        Br = bfac.end_controls()[idx] * valid[cand][..., None]       # (R', r, 2)
        reach = np.maximum(reach, np.abs(Br).max(axis=(1, 2)) / np.mean(np.diff(bfac.t)))
    keep = reach > cut
    sel, Cr = cand[keep], Cr[keep]
    Br = None if Br is None else Br[keep]
    if not len(sel):
        return T
    Cmax = np.abs(Cr).max(axis=(0, 1))                               # (m,)
    inJ = (np.abs(A) * Cmax).max(axis=1) > cut
    J, A = sup[inJ], A[inJ]
    tail = y.shape[1:]
    F = int(np.prod(tail))
    out = T if T.flags.writeable and T.dtype == float else np.array(T, dtype=float)
    step = max(1, _BLOCK // max(1, len(J) * F * rows.shape[1]))
    for a in range(0, len(sel), step):
        part = slice(a, a + step)
        blk = sel[part]
        c = len(blk)
        p = refs[blk]
        corr = np.zeros((c, rows.shape[1], F))
        if len(J):
            logs = M.log(p[:, None], y[J][None])                     # (c, |J|, *batch, *ps)
            eff = np.abs(np.einsum("ckm,jm->ckj", Cr[part], A)).max(axis=1)
            check.add(check.ratio(p, logs), eff > _CUT_WEIGHT, ref_ids[blk],
                      np.broadcast_to(J, (c, len(J))))
            nu = np.einsum("jm,cjf->cmf", A, logs.reshape(c, len(J), F))
            corr += np.einsum("ckm,cmf->ckf", Cr[part], nu)
        if Br is not None:
            for e, lifted in enumerate(lifted_ends(M, p, y, bc)):
                if lifted is not None:
                    corr += Br[part][:, :, e, None] * np.asarray(lifted).reshape(c, 1, F)
        corr = corr.reshape((c, rows.shape[1]) + tail)
        if body:        # SO(3) body vectors: vee(p^T D) of the ambient correction D
            pt = np.swapaxes(p, -1, -2)[:, None]
            corr = _vee3(pt @ corr)
        out[blk] += corr
    return out


def _warn_cut_locus(offenders, count):
    pairs = []
    for o in offenders[:5]:
        i = o[0]
        src = f"y[{i}]" if i >= 0 else "the reference point"
        batch = "" if len(o) <= 2 else f" (batch index {tuple(o[2:])})"
        pairs.append(f"log_{src}(y[{o[1]}]){batch}")
    more = f" and {count - len(pairs)} more" if count > len(pairs) else ""
    _warn(
        f"data at or near a cut locus: {', '.join(pairs)}{more} reach "
        f"{_CUT_MARGIN:g} of the injectivity radius; the minimizing geodesic is (nearly) "
        "not unique there, so the fitted curve depends on an arbitrary choice and may change "
        "abruptly under small perturbations of the data.", CutLocusWarning)


def _warn_branch(offenders, count):
    pairs = []
    for o in offenders[:5]:
        batch = "" if len(o) <= 2 else f" (batch index {tuple(o[2:])})"
        pairs.append(f"log_y[{o[0]}](y[{o[1]}]){batch}")
    more = f" and {count - len(pairs)} more" if count > len(pairs) else ""
    _warn(
        f"data lifted on another branch than the development along the chain of data: "
        f"{', '.join(pairs)}{more} are further from the reference along the chain than "
        "the injectivity radius, and the direct logarithm wraps them the short way round "
        "(data going round a closed geodesic); use method=\"unrolled\", which carries the "
        "data along the chain.", BranchWarning)


def pair_controls(M, t, y, w, lam, truncation, bc=None):
    """Rows ``2i, 2i+1`` of the weight matrix lifted at ``d_i``: the ``2(n+1)``
    tangent vectors of Definitions 4.x and 6.x; shape (n+1, 2, *batch, *ps)."""
    n = len(t) - 1
    rows = 2 * np.arange(n + 1)[:, None] + np.arange(2)
    return tangent_controls(M, t, y, w, lam, y, rows, np.arange(n + 1), truncation, bc=bc)
