"""The location of the evaluation times, the check of the values and the one
parallel driver of the fused curve evaluation, compiled once for every curve
family: the serial evaluation (:meth:`manifit.kernels._curves.Prepared.run`)
calls the location before the rows function of its family (and checks the
values in NumPy), the parallel driver (:func:`parallel`, one template
specialised per rows function) calls both once per block.

The evaluation times are walked in blocks of `step` (block ``b`` covers ``b
step <= i < (b + 1) step``; the serial evaluation is one block) and, per block:
the location of the times (``mode`` 1 or 2: finite check, domain check and
clip (mode 1), the segment by binary search, the local time; ``mode`` 0: `k`
and `tau` are given), the rows function of the curve family, and (modes 1 and
2) the finiteness check of the values.  The parallel driver runs the blocks in
a ``prange``; every value is computed by the same rows function whatever the
blocks, so that the parallel values equal the serial ones bit for bit.  Each
block writes only its own rows and its own line of `err`: ``[first non-finite
time, first time outside the domain (-1: none), rows with a non-finite value]``.

``loc = (t, h, lo, hi, mode)``: the knots, their spacings and the domain bounds
with their tolerance (``t[0] - fuzz``, ``t[-1] + fuzz``); ``a`` the family's
arrays (see :mod:`manifit.kernels._families`); ``W`` the values per time.
The parallel driver of a rows function is ``parallel(rows)(a, loc, s, k, tau,
out, err, step, W)``.
"""

from __future__ import annotations

import math

from numba import njit, prange

from ._jit import HELPER, OPT, specialise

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


@njit(**HELPER)
def _check(loc, out, W, i0, i1, err, b):
    """Count the times of the block with a non-finite value (the parallel
    drivers; the serial evaluation checks in NumPy)."""
    if loc[4] == 0:
        return
    bad = 0
    acc = 0.0
    left = W
    for c in range(i0 * W, i1 * W):
        acc += out[c] * 0.0           # +-0, or NaN from a non-finite value on
        left -= 1
        if left == 0:
            if acc != 0.0:
                bad += 1
            acc = 0.0
            left = W
    err[b, 2] = bad


def _parallel(a, loc, s, k, tau, out, err, step, W):
    """``ROWS`` in blocks of `step` times, in a ``prange``."""
    for b in prange(err.shape[0]):
        i0, i1 = _locate(loc, s, k, tau, step, err, b)
        ROWS(a, loc[1], k, tau, out, i0, i1)
        _check(loc, out, W, i0, i1, err, b)


def parallel(rows, name):
    """The parallel driver of the rows function `rows` (specialisation `name`),
    compiled on its first call."""
    return specialise(_parallel, name, dict(OPT, parallel=True), ROWS=rows)
