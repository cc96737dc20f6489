"""The location of the evaluation times and the check of the values, inlined into
the serial and parallel drivers of the curve rows (at the end of
:mod:`manifit.kernels._curves_rows` and :mod:`manifit.kernels._curves_scalar`,
in the module of their rows: numba's cache of a function follows its own file).

Every driver walks the evaluation times in blocks of `step` (block ``b`` covers
``b step <= i < (b + 1) step``) and runs, per block: the location of the times
(``mode`` 1 or 2: finite check, domain check and clip (mode 1), the segment by
binary search, the local time; ``mode`` 0: `k` and `tau` are given), the rows
function of its curve family, and (modes 1 and 2) the finiteness check of the
values.  The parallel driver runs the same blocks in a ``prange``, so that its
values equal the serial ones bit for bit; each block writes only its own rows
and its own line of `err`: ``[first non-finite time, first time outside the
domain (-1: none), rows with a non-finite value]``.

``loc = (t, h, lo, hi, mode)``: the knots, their spacings and the domain bounds
with their tolerance (``t[0] - fuzz``, ``t[-1] + fuzz``); ``a`` the family's
arrays (see :func:`manifit.kernels._curves.prepare`); ``W`` the values per time.
A driver is ``family_serial(a, loc, s, k, tau, out, err, step, W)`` (and
``family_parallel``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit


__all__ = []

_OPT: dict[str, Any] = dict(cache=True, nogil=True, error_model="numpy")
_INL: dict[str, Any] = dict(_OPT, inline="always")


@njit(**_INL)
def _locate(loc, s, k, tau, step, err, b):
    """Segments and local times of the block `b`; returns its range of times."""
    t, h, lo, hi, mode = loc
    i0 = b * step
    i1 = min(k.size, i0 + step)
    err[b, 0] = -1
    err[b, 1] = -1
    err[b, 2] = 0
    if mode == 0:
        return i0, i1
    n = t.size - 1
    t0, tn = t[0], t[n]
    for i in range(i0, i1):
        x = s[i]
        if not np.isfinite(x):
            if err[b, 0] < 0:
                err[b, 0] = i
            k[i] = 0
            tau[i] = 0.0
            continue
        if mode == 1:
            if (x < lo or x > hi) and err[b, 1] < 0:
                err[b, 1] = i
            x = min(max(x, t0), tn)
        # searchsorted(t, x, side="right") - 1, clipped to [0, n - 1]: the
        # last knot <= x (branch-free halving)
        j, size = 0, n + 1
        while size > 1:
            half = size >> 1
            if t[j + half] <= x:
                j += half
            size -= half
        j = min(j, n - 1)
        k[i] = j
        tau[i] = (x - t[j]) / h[j]
    return i0, i1


@njit(**_INL)
def _check(loc, out, W, i0, i1, err, b):
    """Count the times of the block with a non-finite value."""
    if loc[4] == 0:
        return
    bad = 0
    for i in range(i0, i1):
        for c in range(i * W, (i + 1) * W):
            if not np.isfinite(out[c]):
                bad += 1
                break
    err[b, 2] = bad
