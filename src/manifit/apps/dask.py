"""The Dask functions of :mod:`manifit.dask` (described there)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._api import make_smoothing_spline
from .._times import eval_times_to_seconds as _eval_times_to_seconds
from .._times import stamp_time_origin as _stamp_time_origin
from .._times import times_to_seconds as _times_to_seconds
from .._types import DEFAULT_METHOD, Method
from .. import kernels
from ..manifolds import Euclidean, as_manifold
from ..manifolds._base import ManifoldLike
from ..methods._curve import ManifoldCurve
from ..selection._search import REFINE_STEPS, REFINED
from ._core import (_SETTLE, _ZERO_FACTOR, OUTER_MAX, _Criterion, _default_grid, _search,
                    developed_data)

__all__ = ["fit", "resample", "DaskCurves"]


def _require_dask():
    try:
        import dask
        import dask.array as da
    except ImportError as exc:  # pragma: no cover - exercised only without dask
        raise ImportError("manifit.dask needs dask: pip install 'manifit[dask]' "
                          "(or pip install 'dask[array,distributed]').") from exc
    return dask, da


def _one_lam(lam):
    if isinstance(lam, (tuple, list)):
        raise TypeError("`lam` must be one number or None for manifit.dask (one lam for the "
                        "whole batch); fit per-factor lams in memory with "
                        "manifit.make_smoothing_spline.")
    return lam


def _as_dask(M, y, n):
    dask, da = _require_dask()
    if not isinstance(y, da.Array):
        y = da.asarray(np.asarray(y))
    k = M.point_ndim
    if y.ndim < 2 + k or y.shape[0] != n:
        raise ValueError(f"`y` must be a dask array of shape (n, B, *point_shape) with n = {n}; "
                         f"got y.shape = {y.shape}.")
    if y.ndim != 2 + k:
        raise ValueError(f"`y` must have exactly one batch axis (reshape others into it); "
                         f"got y.shape = {y.shape}.")
    # One chunk along the time and point axes: each block holds whole curves.
    return y.rechunk({0: -1, **{i: -1 for i in range(2, y.ndim)}})


class DaskCurves:
    """A batch of fitted curves, one in-memory curve object per chunk of the batch axis.

    Built by :func:`fit`, not by hand: the arguments are the fit's validated
    inputs and the delayed results of its chunks.

    Parameters
    ----------
    M : Manifold
        The manifold of the data.
    t : ndarray, shape (n,)
        The knots (data times).
    lam : float
        The smoothing parameter (one for the whole batch).
    method : str
        The fitting method.
    delayed_curves : list of dask.delayed.Delayed
        One delayed curve object per chunk.
    chunks : sequence of int
        Number of curves per chunk (the chunks of the batch axis).
    point_shape : tuple of int
        The manifold's point shape.
    tv_count : int
        Number of stored tangent vectors per curve (:attr:`tangent_vectors`).

    Attributes
    ----------
    manifold, t, lam, method
        As for the curve objects.
    chunks : tuple of int
        Number of curves per chunk.

    Examples
    --------
    >>> import numpy as np, dask.array as da, manifit, manifit.dask
    >>> from manifit.manifolds import Sphere
    >>> a = 0.3 * np.arange(5.0)[:, None] + np.arange(4.0)   # 5 times, 4 curves
    >>> y = np.stack([np.cos(a), np.sin(a), np.ones_like(a)], axis=-1) / np.sqrt(2.0)
    >>> curves = manifit.dask.fit(Sphere(2), np.arange(5.0), da.from_array(y, chunks=(5, 2, 3)),
    ...                           lam=1e-2)
    >>> type(curves).__name__, curves.chunks
    ('DaskCurves', (2, 2))
    >>> [type(c).__name__ for c in curves.compute_curves()]
    ['VariationalSpline', 'VariationalSpline']
    """

    def __init__(self, M, t, lam, method, delayed_curves, chunks, point_shape, tv_count,
                 time_origin=None):
        self.manifold, self.t, self.lam, self.method = M, t, lam, method
        #: The ``datetime64`` of time 0 when fitted to ``datetime64`` times, else None.
        self.time_origin = time_origin
        self._curves = delayed_curves
        self.chunks = tuple(chunks)
        self._point_shape = tuple(point_shape)
        self._tv_count = tv_count

    def __call__(self, s: ArrayLike, nu: int = 0, extrapolate: bool | str | None = None) -> Any:
        """Evaluate every curve lazily, chunk by chunk.

        Parameters
        ----------
        s : array_like
            Evaluation times, any shape.
        nu : {0, 1, 2}, optional
            Order of the derivative, as for :meth:`ManifoldCurve.__call__`.
        extrapolate : bool or "geodesic", optional
            As for :meth:`ManifoldCurve.__call__`.

        Returns
        -------
        dask.array.Array, shape ``s.shape + (B, *point_shape)``
            The values, chunked along the batch axis as the data; nothing is
            computed until ``.compute()``.

        Examples
        --------
        >>> import numpy as np, dask.array as da, manifit, manifit.dask
        >>> from manifit.manifolds import Sphere
        >>> a = 0.3 * np.arange(5.0)[:, None] + np.arange(4.0)   # 5 times, 4 curves
        >>> y = Sphere(2).projection(np.stack([np.cos(a), np.sin(a), np.ones_like(a)], axis=-1))
        >>> curves = manifit.dask.fit(Sphere(2), np.arange(5.0), da.from_array(y, chunks=(5, 2, 3)),
        ...                           lam=1e-2)
        >>> out = curves(np.array([0.5, 1.5]), nu=1)
        >>> out.shape, out.chunks[1]
        ((2, 4, 3), (2, 2))
        >>> p = curves(np.array([0.5, 1.5])).compute()
        >>> bool(np.allclose(np.sum(p * out.compute(), axis=-1), 0.0, atol=1e-8))   # tangent
        True
        """
        dask, da = _require_dask()
        s = np.asarray(_eval_times_to_seconds(s, self.time_origin), dtype=float)
        parts = [da.from_delayed(dask.delayed(lambda c, s=s: c(s, nu=nu, extrapolate=extrapolate))(c),
                                 shape=s.shape + (b,) + self._point_shape, dtype=float)
                 for c, b in zip(self._curves, self.chunks)]
        return da.concatenate(parts, axis=s.ndim)

    @property
    def tangent_vectors(self):
        """Dask array ``(count, B, *point_shape)`` of the stored representation."""
        dask, da = _require_dask()
        parts = [da.from_delayed(dask.delayed(lambda c: c.tangent_vectors)(c),
                                 shape=(self._tv_count, b) + self._point_shape, dtype=float)
                 for c, b in zip(self._curves, self.chunks)]
        return da.concatenate(parts, axis=1)

    def compute_curves(self) -> list[ManifoldCurve]:
        """The in-memory curve objects, one per chunk (computed).

        Returns
        -------
        list of ManifoldCurve
            One curve object per chunk, its ``batch_shape`` the chunk's size.

        Examples
        --------
        >>> import numpy as np, dask.array as da, manifit, manifit.dask
        >>> from manifit.manifolds import SO
        >>> y = da.from_array(SO(3).random_point(0, (5, 4)), chunks=(5, 3, 3, 3))
        >>> curves = manifit.dask.fit(SO(3), np.arange(5.0), y, lam=1e-2)
        >>> [c.batch_shape for c in curves.compute_curves()]
        [(3,), (1,)]
        """
        dask, _ = _require_dask()
        return list(dask.compute(*self._curves))


class _BatchScore:
    """The cross-validation score of the whole batch: the sum of the chunks' scores
    (every criterion of :func:`manifit.select_lam` is a sum over the curves)."""

    def __init__(self, dask, criteria, zero, N, criterion):
        self._dask, self._criteria = dask, criteria
        self.zero, self.N, self.criterion = zero, N, criterion

    def __call__(self, lam):
        dask = self._dask
        parts = dask.compute(*[dask.delayed(_score_of)(c, float(lam)) for c in self._criteria])
        return float(sum(parts))


def _score_of(criterion, lam):
    return criterion(lam)


def _offsets(y):
    """The global batch index of the first curve of each chunk of `y`."""
    return [int(o) for o in np.cumsum((0,) + tuple(y.chunks[1]))[:-1]]


def _check_block(M, yb, off, loaded=False):
    """Check one chunk's data as in memory; a bad datum is named by its index in
    the whole ``y`` (``y[i, b]`` with ``b`` counted over every chunk).  With
    `loaded` (the caller's :func:`manifit.kernels.loaded`), the worker loads the
    kernels first: a chunk takes the caller's path, so the values equal the
    in-memory ones, where small work would take the NumPy path on a fresh worker."""
    import re

    from .._validation import check_data

    if loaded:
        kernels.load()

    try:
        check_data(M, yb, len(yb))
    except ValueError as exc:
        msg = re.sub(r"\by\[(\d+), (\d+)", lambda m: f"y[{m.group(1)}, {int(m.group(2)) + off}",
                     str(exc))
        raise type(exc)(msg) from None
    return yb


def _criterion_of(M, t, yb, off, w, method, criterion, k, loaded=False):
    return _Criterion(M, t, _check_block(M, yb, off, loaded), w, method, criterion, k)


def _choose_lam(dask, M, t, y, w, method, kwargs):
    """One lam for the whole batch, by the in-memory rule of ``lam_search``:
    ``"developed"`` (default) scores the Euclidean criterion of the developed data,
    chunk by chunk (for ``"unrolled"`` alternating with the reference updates, as in
    memory), then checks the choice by the sum of the chunks' own scores a decade
    below; ``"refit"`` sums the chunks' refit scores.  Both then search the same
    grid with the same refinement."""
    criterion, k = kwargs.get("criterion", "gcv"), kwargs.get("k", 5)
    ww = np.ones(len(t)) if w is None else np.asarray(w, dtype=float)
    blocks = list(zip(y.to_delayed().reshape(-1), _offsets(y)))
    developed = None
    if kwargs.get("lam_search", "developed") == "developed":
        developed = _choose_developed(dask, M, t, blocks, ww, method, criterion, k, kwargs)
        if developed is not None and not (criterion in REFINED and 0.0 < developed < np.inf
                                          and not isinstance(M, Euclidean)):
            return developed
    crits = dask.persist(*[dask.delayed(_criterion_of)(M, t, b, off, ww, method, criterion, k,
                                                       kernels.loaded()) for b, off in blocks])
    if developed is not None:
        # The check of the developed choice, as in memory: the batch's own score
        # (the sum of the chunks' refit scores) at lam and lam * REFINE_STEPS.
        score = _BatchScore(dask, crits, 0.0, len(t), criterion)
        best, best_v = developed, score(developed)
        for f in REFINE_STEPS:
            v = score(developed * f)
            if np.isfinite(v) and not v >= best_v:
                best, best_v = developed * f, v
        return best
    flat = y.reshape((y.shape[0], -1)).astype(float)
    rows = float((flat * flat).sum(axis=1).max().compute())
    zero = (_ZERO_FACTOR * np.finfo(float).eps) ** 2 * rows
    score = _BatchScore(dask, crits, zero, len(t), criterion)
    return _search(score, _default_grid(t, ww))[0]


def _developed_criterion(M, t, yb, off, w, criterion, k, q=None, loaded=False):
    """The Euclidean criterion of one chunk's developed data, and its rows' squares."""
    D = developed_data(M, t, _check_block(M, yb, off, loaded), q)
    if D is None:
        return None, None
    return _Criterion(Euclidean(D.shape[1]), t, D, w, "blend", criterion, k), (D * D).sum(axis=1)


def _choose_developed(dask, M, t, blocks, w, method, criterion, k, kwargs):
    """:func:`_choose_lam` on the developed data; None where there are no frames."""
    fit_kw = {key: v for key, v in kwargs.items() if key not in ("criterion", "k", "lam_search")}
    grid = _default_grid(t, w)

    def choose(parts, near=None):
        if any(c is None for c, _ in parts):
            return None
        zero = (_ZERO_FACTOR * np.finfo(float).eps) ** 2 * float(
            np.max(sum(r for _, r in parts)))
        score = _BatchScore(dask, [dask.delayed(c) for c, _ in parts], zero, len(t), criterion)
        if near is not None and 0 < near < np.inf:
            local = near * np.logspace(-1.5, 1.5, 7)       # as in memory: a local grid
            lam = _search(score, local)[0]
            if local[0] < lam < local[-1]:
                return lam
        return _search(score, grid)[0]

    make = dask.delayed(_developed_criterion, nout=2)
    loaded = kernels.loaded()
    lam = choose(dask.compute(*[make(M, t, b, off, w, criterion, k, loaded=loaded)
                                for b, off in blocks]))
    if lam is None or method != "unrolled":
        return lam
    for _ in range(OUTER_MAX - 1):
        def refs(yb, lam=lam):
            if loaded:
                kernels.load()
            return make_smoothing_spline(M, t, yb, w, lam, method=method, **fit_kw).reference_points

        parts = dask.compute(*[make(M, t, b, off, w, criterion, k, dask.delayed(refs)(b),
                                    loaded=loaded) for b, off in blocks])
        new = choose(parts, lam)
        settled = new == lam or (lam > 0 and np.isfinite(lam) and abs(new / lam - 1) < _SETTLE)
        if settled:
            break
        lam = new
    return lam


def fit(M: ManifoldLike, t: ArrayLike, y: Any, w: ArrayLike | None = None,
        lam: float | None = None, *, method: Method = DEFAULT_METHOD, **kwargs: Any) -> DaskCurves:
    """Fit every curve of a dask array ``y`` of shape ``(n, B, *point_shape)``.

    The work is lazy and distributed over the chunks of the batch axis ``B``.
    With ``lam=None`` one ``lam`` is chosen for the whole batch, as in memory
    (this step computes: one pass over the chunks per score evaluation).

    Parameters
    ----------
    M : Manifold
        The manifold (see :func:`manifit.make_smoothing_spline`).
    t : array_like, shape (n,)
        Data times: real numbers or ``datetime64`` (then seconds from ``t[0]``,
        and the curves are evaluated at ``datetime64`` times).
    y : dask.array.Array, shape (n, B, *point_shape)
        The data, chunked along ``B`` only (time and point axes in one chunk).
    w : array_like, shape (n,), optional
        Weights (default ones), shared by every curve.
    lam : float, optional
        Smoothing parameter; None chooses one for the whole batch.
    method : str, optional
        The fitting method (default: that of :func:`manifit.make_smoothing_spline`).
    **kwargs
        Further keywords of :func:`manifit.make_smoothing_spline`.

    Returns
    -------
    DaskCurves
        Call it with times to get a dask array of the curves at those times.

    Warns
    -----
    CutLocusWarning, BranchWarning, AccuracyWarning, VariationalConvergenceWarning
        As :func:`manifit.make_smoothing_spline`, from the fits of the chunks.

    Examples
    --------
    >>> import numpy as np, dask.array as da, manifit, manifit.dask
    >>> from manifit.manifolds import Sphere
    >>> y = Sphere(2).random_point(0, (5, 6))            # 5 times, 6 curves
    >>> curves = manifit.dask.fit(Sphere(2), np.arange(5.0), da.from_array(y, chunks=(5, 3, 3)),
    ...                           lam=0.1)
    >>> curves(np.linspace(0, 4, 9)).compute().shape
    (9, 6, 3)
    """
    dask, _ = _require_dask()
    M = as_manifold(M)
    t, origin = _times_to_seconds(t)
    t = np.asarray(t, dtype=float)
    y = _as_dask(M, y, len(t))
    lam = _one_lam(lam)
    # Validate eagerly on a tiny slice so that bad input fails here, not at compute time.
    probe = make_smoothing_spline(M, t, np.asarray(y[:, :1].compute()), w, lam,
                                  method=method, **kwargs)
    if lam is None:
        lam = _choose_lam(dask, M, t, y, w, method, kwargs)
    fit_kw = {key: v for key, v in kwargs.items() if key not in ("criterion", "k", "lam_search")}
    blocks = y.to_delayed().reshape(-1)
    fit_one = dask.delayed(_fit_stamped, pure=True)
    curves = [fit_one(origin, (off, kernels.loaded()), M, t, b, w, lam, method=method, **fit_kw)
              for b, off in zip(blocks, _offsets(y))]
    return DaskCurves(M, t, float(lam), method, curves, y.chunks[1], M.point_shape,
                      len(probe.tangent_vectors), origin)


def _fit_stamped(origin, where, M, t, yb, *args, **kwargs):
    """One chunk's curve, carrying the ``datetime64`` origin of the times (`where`:
    the chunk's offset and the caller's kernel state, see :func:`_check_block`)."""
    yb = _check_block(M, yb, *where)
    return _stamp_time_origin(make_smoothing_spline(M, t, yb, *args, **kwargs), origin)


def resample(M: ManifoldLike, t: ArrayLike, y: Any, s: ArrayLike, w: ArrayLike | None = None,
             lam: float | None = None, *, method: Method = DEFAULT_METHOD, nu: int = 0,
             **kwargs: Any) -> Any:
    """Fit the curves of ``y`` (dask, ``(n, B, *point_shape)``) and evaluate them at `s`.

    Parameters
    ----------
    M, t, y, w, lam, method, **kwargs
        As for :func:`fit`.
    s : array_like
        Evaluation times (``datetime64`` when `t` is).
    nu : {0, 1, 2}, optional
        Derivative order of the evaluation.

    Returns
    -------
    dask.array.Array, shape ``s.shape + (B, *point_shape)``
        The curves at `s`, chunked like ``y`` along ``B``.

    Warns
    -----
    CutLocusWarning, BranchWarning, AccuracyWarning, VariationalConvergenceWarning
        As for :func:`fit`.

    Examples
    --------
    >>> import numpy as np, dask.array as da, manifit, manifit.dask
    >>> from manifit.manifolds import SO
    >>> y = SO(3).random_point(1, (4, 10))                # 4 times, 10 curves
    >>> out = manifit.dask.resample(SO(3), [0, 1, 2, 3], da.from_array(y, chunks=(4, 5, 3, 3)),
    ...                             np.linspace(0, 3, 7), lam=0.0, method="unrolled")
    >>> out.shape, out.chunks[1]
    ((7, 10, 3, 3), (5, 5))
    """
    dask, da = _require_dask()
    M = as_manifold(M)
    t, origin = _times_to_seconds(t)
    t = np.asarray(t, dtype=float)
    s = np.asarray(_eval_times_to_seconds(s, origin), dtype=float)
    y = _as_dask(M, y, len(t))
    lam = _one_lam(lam)
    # Validate eagerly on one curve so that bad input fails here, not at compute time.
    make_smoothing_spline(M, t, np.asarray(y[:, :1].compute()), w, lam, method=method, **kwargs)
    if lam is None:
        lam = _choose_lam(dask, M, t, y, w, method, kwargs)
    kwargs = {key: v for key, v in kwargs.items() if key not in ("criterion", "k", "lam_search")}
    flat = s.ravel()
    loaded = kernels.loaded()

    def block(yb, block_info=None):
        off = block_info[0]["array-location"][1][0] if block_info else 0
        yb = _check_block(M, yb, off, loaded)
        return make_smoothing_spline(M, t, yb, w, lam, method=method, **kwargs)(flat, nu=nu)

    out = da.map_blocks(block, y, dtype=float,
                        chunks=((flat.size,), y.chunks[1]) + tuple((c,) for c in M.point_shape))
    return out.reshape(s.shape + out.shape[1:]) if s.ndim != 1 else out
