"""Progress reports of long fits and ``lam`` searches (``progress=`` argument).

``progress`` is ``None`` (default: a bar from :mod:`tqdm`, if installed, when
the work is expected to take more than about 2 s), ``False`` (never), ``True``
(always: the tqdm bar, or one line per step on stderr without tqdm), or a
callable ``progress(done, total, message)`` (``total`` may be None).

"Expected" is an estimate from the size of the problem, not a clock:
:func:`expected_seconds` (data x batch x dimension x the method's cost in
units of one blend fit, which its curve class declares: ``fit_cost``,
``windowed_lift``, ``moving_references``), compared with ``_AUTO_ABOVE``.

Fit functions report the steps of their long loops through
:func:`manifit._report.report`, which forwards to the progress of the innermost
:func:`reporting` block of the current thread (context).
"""

from __future__ import annotations

import math
import sys
from contextlib import contextmanager
from typing import Iterator

from ._report import ACTIVE, Progress, report  # noqa: F401 (report: the loops' channel)
from .methods import curve_class

__all__: list[str] = []

# Expected seconds per datum, per batch element and per tangent dimension of one
# blend fit at small lam (measured on 2 shared cores, load about 2.5, S^2, 5000
# data: 0.2 s at lam = 0.01 lam_u, 0.5 s at lam_u, 3.6 s at 100 lam_u; unrolled
# 0.7-0.9 s at any lam, variational 18 s; the developed scores of lam=None about
# 5e-6 s per datum each, some 50 of them).
_PER_POINT = 3.3e-5
_AUTO_ABOVE = 2.0
# lam / lam_u beyond which the window factor no longer grows (the full weights).
_LAM_REL_MAX = 2500.0
# Cost of the developed lam search apart from the fits (O(n) Euclidean scores).
_SEARCH_ROUNDS = 7.5
# Rounds of the developed search for a method whose references move
# (manifit.selection._developed.OUTER_MAX).
_MOVING_ROUNDS = 4


def expected_seconds(M, y, n1, rounds=1.0):
    """Estimated seconds of `rounds` blend fits of `n1` data `y` on `M`."""
    try:
        dim = int(M.dim)
    except (NotImplementedError, AttributeError, TypeError):
        dim = math.prod(M.point_shape)
    batch = math.prod(y.shape[1:len(y.shape) - M.point_ndim])
    return _PER_POINT * n1 * batch * max(1.0, dim / 2.0) * rounds


def lam_relative(t, w, lam):
    """``lam`` in units of ``lam_u = mean(h)^3 / mean(1/w)`` (the unit of the default range)."""
    import numpy as np

    if len(t) < 2:
        return 0.0
    unit = float(np.mean(np.diff(t)) ** 3 / np.mean(1.0 / np.asarray(w)))
    return min(float(lam) / unit, _LAM_REL_MAX) if unit > 0 else _LAM_REL_MAX


def fit_rounds(method, lam_rel=1.0):
    """Cost of one fixed-``lam`` fit of `method` at ``lam = lam_rel * lam_u``, in blend
    fits at small ``lam`` (its curve class's ``fit_cost``): the windowed lifts grow
    with ``lam`` (measured: about ``1 + 2 sqrt(lam_rel)``), the others do not."""
    cls = curve_class(method)
    base = cls.fit_cost
    if cls.windowed_lift:
        base *= 1.0 + 2.0 * math.sqrt(min(max(lam_rel, 0.0), _LAM_REL_MAX))
    return base


def search_rounds(method, checks=1):
    """Cost of ``lam=None`` with `method`, in blend fits: the developed scores, the
    fits of the search (one per round where the references move: up to 4) and
    `checks` checking fits, at a typical ``lam = lam_u``."""
    fits = (_MOVING_ROUNDS if curve_class(method).moving_references else 1) + checks
    return _SEARCH_ROUNDS + fits * fit_rounds(method, 1.0)


class _Bar:
    def __init__(self, label, use_tqdm):
        self.label, self.bar = label, None
        if use_tqdm:
            self.bar = _tqdm(label)

    def __call__(self, done, total, message):
        if self.bar is not None:
            if total is not None and self.bar.total != total:
                self.bar.total = total
            self.bar.n = done
            self.bar.set_postfix_str(message, refresh=True)
        else:
            tot = "" if total is None else f"/{total}"
            print(f"{self.label}: {done}{tot} {message}", file=sys.stderr, flush=True)

    def close(self):
        if self.bar is not None:
            self.bar.close()


_NO_TQDM: list[bool] = []     # set once tqdm failed to import (a failed import is not cached)


def _tqdm(label):
    """A tqdm bar, or None where tqdm is not installed."""
    if _NO_TQDM:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        _NO_TQDM.append(True)
        return None
    return tqdm(desc=label, leave=False)


def make_progress(progress, M, y, n1, label, rounds=1.0):
    """A callable ``(done, total, message)`` or None; `rounds` is the expected cost
    in blend fits (:func:`fit_rounds`, :func:`search_rounds`)."""
    if progress is None:
        if expected_seconds(M, y, n1, rounds) <= _AUTO_ABOVE:
            return None
        bar = _Bar(label, True)
        return bar if bar.bar is not None else None
    if progress is False:
        return None
    if progress is True:
        return _Bar(label, True)
    if callable(progress):
        return progress
    raise TypeError(f"`progress` must be None, a bool or a callable; got {type(progress).__name__}.")


@contextmanager
def reporting(progress: Progress | None) -> Iterator[Progress | None]:
    """Within the block, :func:`report` forwards to `progress` (None: silences the
    reports of an outer block); a bar is closed at the end."""
    token = ACTIVE.set(progress)
    try:
        yield progress
    finally:
        ACTIVE.reset(token)
        close(progress)


def close(progress: Progress | None) -> None:
    """Close the bar of :func:`make_progress` (a user's callable is left alone)."""
    if isinstance(progress, _Bar):
        progress.close()
