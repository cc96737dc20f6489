"""Progress reports of long fits and ``lam`` searches (``progress=`` argument).

``progress`` is ``None`` (default: a bar from :mod:`tqdm`, if installed, when
the work is expected to take more than about 2 s), ``False`` (never), ``True``
(always: the tqdm bar, or one line per step on stderr without tqdm), or a
callable ``progress(done, total, message)`` (``total`` may be None).
"""

from __future__ import annotations

import math
import sys

__all__ = []

# Expected seconds per datum, per batch element and per tangent dimension of one
# unrolled fit, and the rounds of a lam search (measured on 2 cores: 1.5 s for
# 1e5 points on S^2).
_PER_POINT = 5e-6
_AUTO_ABOVE = 2.0


def expected_seconds(M, y, n1, rounds=1):
    try:
        dim = int(M.dim)
    except (NotImplementedError, AttributeError, TypeError):
        dim = math.prod(M.point_shape)
    batch = math.prod(y.shape[1:len(y.shape) - M.point_ndim])
    return _PER_POINT * n1 * batch * max(1.0, dim / 2.0) * rounds


class _Bar:
    def __init__(self, label, use_tqdm):
        self.label, self.bar = label, None
        if use_tqdm:
            try:
                from tqdm.auto import tqdm
            except ImportError:
                tqdm = None
            if tqdm is not None:
                self.bar = tqdm(desc=label, leave=False)

    def __call__(self, done, total, message):
        if self.bar is not None:
            if total is not None and self.bar.total != total:
                self.bar.total = total
            self.bar.n = done
            self.bar.set_postfix_str(message, refresh=True)
        else:
            tot = "" if total is None else f"/{total}"
            print(f"{self.label}: {done}{tot} {message}", file=sys.stderr, flush=True)


def make_progress(progress, M, y, n1, label, rounds=1):
    """A callable ``(done, total, message)`` or None."""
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
