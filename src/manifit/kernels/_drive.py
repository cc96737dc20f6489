"""The location of the evaluation times, the check of the values and the one
driver of the fused curve evaluation (:meth:`manifit.kernels._curves.Prepared.run`):
:func:`parallel`, plain Python over the compiled pieces, calls the location, the
rows function of the family and the check once per block, the blocks shared out
over threads (one block on the calling thread for a serial evaluation).

The evaluation times are walked in blocks of `step` (block ``b`` covers ``b
step <= i < (b + 1) step``; the serial evaluation is one block) and, per block:
the location of the times (``mode`` 1 or 2: finite check, domain check and
clip (mode 1), the segment by binary search, the local time; ``mode`` 0: `k`
and `tau` are given), the rows function of the curve family, and (modes 1 and
2) the finiteness check of the values.  The parallel driver runs the blocks on
threads (:func:`manifit.kernels._pool.run_parts`: the compiled pieces release the
GIL, and nothing is compiled for the parallel case); every value is computed by the same rows function whatever the
blocks, so that the parallel values equal the serial ones bit for bit.  Each
block writes only its own rows and its own line of `err`: ``[first non-finite
time, first time outside the domain (-1: none), rows with a non-finite value]``.

``loc = (t, h, lo, hi, mode)``: the knots, their spacings and the domain bounds
with their tolerance (``t[0] - fuzz``, ``t[-1] + fuzz``); ``a`` the family's
arrays (see :mod:`manifit.kernels._families`); ``W`` the values per time.
The driver of a rows function is ``parallel(rows)(a, loc, s, k, tau, out, err,
step, W, threads)``; the serial evaluation is the same driver with one block.
"""

from __future__ import annotations

import math
import os

from numba import njit

from ._jit import OPT
from ._pool import run_parts

__all__: list[str] = []


@njit(**OPT)
def _locate(loc, s, k, tau, step, err, b):
    """Segments and local times of the block `b`; returns its range of times."""
    t, h, lo, hi, mode = loc
    i0 = b * step
    i1 = i0 + step
    if i1 > k.size:
        i1 = k.size
    err[b, 0] = -1
    err[b, 1] = -1
    err[b, 2] = 0
    if mode == 0:
        return i0, i1
    first = -1
    outside = -1
    n = t.size - 1
    t0, tn = t[0], t[n]
    for i in range(i0, i1):
        x = s[i]
        if not math.isfinite(x):
            if first < 0:
                first = i
            k[i] = 0
            tau[i] = 0.0
            continue
        if mode == 1:
            if (x < lo or x > hi) and outside < 0:
                outside = i
            if x < t0:
                x = t0
            elif x > tn:
                x = tn
        # searchsorted(t, x, side="right") - 1, clipped to [0, n - 1]: the
        # last knot <= x (branch-free halving)
        j, size = 0, n + 1
        while size > 1:
            half = size >> 1
            if t[j + half] <= x:
                j += half
            size -= half
        if j > n - 1:
            j = n - 1
        k[i] = j
        tau[i] = (x - t[j]) / h[j]
    err[b, 0] = first
    err[b, 1] = outside
    return i0, i1


@njit(**OPT)
def _nonfinite(out, W, i0, i1):
    """The times ``i0 <= i < i1`` with a non-finite value among their `W` entries of
    the flat `out` (one kernel for every family: the parallel driver's check)."""
    bad = 0
    for i in range(i0, i1):
        acc = 0.0
        for c in range(i * W, (i + 1) * W):
            acc += out[c] * 0.0           # +-0, or NaN from a non-finite value on
        if acc != 0.0:
            bad += 1
    return bad


def parallel(rows):
    """The driver of the rows function `rows`: ``drive(a, loc, s, k, tau, out, err,
    step, W, threads=None)`` runs the blocks of `step` times on `threads` threads
    (default: one per core; the compiled location, rows and check release the
    GIL; one thread: the blocks in turn, on the calling thread)."""

    def drive(a, loc, s, k, tau, out, err, step, W, threads=None):
        def block(b):
            i0, i1 = _locate(loc, s, k, tau, step, err, b)
            rows(a, loc[1], k, tau, out, i0, i1)
            if loc[4] != 0:
                err[b, 2] = _nonfinite(out, W, i0, i1)

        run_parts(block, err.shape[0], (os.cpu_count() or 1) if threads is None else threads)
    return drive
