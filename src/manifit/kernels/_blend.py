"""Compiled kernels of the blended spline on a Euclidean space
(:mod:`manifit.methods.blended._euclidean`, through :mod:`manifit.engine._direct`):
its arrays from the spline's Bézier controls, and its evaluation, from the arrays
or from the controls directly, with the operations of the NumPy path (imported
on first use, as :mod:`manifit.kernels._engine`)."""

from __future__ import annotations

import numpy as np
from numba import njit

from ._arrays import writable
from ._jit import OPT as _OPT, chunks_on_threads

__all__ = []


@njit(**_OPT)
def blend_state(h, X, y, tv, tv_ref, left, right):
    """The arrays of a blended spline on a Euclidean space from the Bézier controls
    ``X`` (2n+2, F) of the smoothing spline and the data ``y`` (n+1, F), in one pass:
    the kept rows ``2i-2 .. 2i+3`` of X less ``y_i`` (``tv``, ``tv_ref``, in the order
    of ``BlendedCubicSpline``), and the left and right Bézier controls (n, 4, F) of
    every segment, with the C^1 junctions of ``controls_from_rows`` (same operations,
    so the values equal the NumPy path's bit for bit); n >= 2.  Returns 0.0 when
    every value written is finite (NaN otherwise)."""
    n = h.shape[0]
    F = y.shape[1]
    acc = 0.0
    pos = 0
    for i in range(n + 1):
        for s in range(6):
            r = 2 * i - 2 + s
            if r < 0 or r > 2 * n + 1:
                continue
            for c in range(F):
                v = X[r, c] - y[i, c]
                tv[pos, c] = v
                acc += v * 0.0
            tv_ref[pos] = i
            pos += 1
    for k in range(n):
        for side in range(2):
            out = left if side == 0 else right
            i = k + side
            for c in range(F):
                x0 = X[2 * k, c] - y[i, c]
                x1 = X[2 * k + 1, c] - y[i, c]
                x2 = X[2 * k + 2, c] - y[i, c]
                x3 = X[2 * k + 3, c] - y[i, c]
                out[k, 1, c] = x1
                out[k, 2, c] = x2
                if k == 0:
                    out[k, 0, c] = x0
                else:
                    hl, hr = h[k - 1], h[k]
                    s = hl + hr
                    out[k, 0, c] = hr / s * x0 + hl / s * x1
                if k + 1 == n:
                    out[k, 3, c] = x3
                else:
                    hl, hr = h[k], h[k + 1]
                    s = hl + hr
                    out[k, 3, c] = hr / s * x2 + hl / s * x3
                acc += (out[k, 0, c] + out[k, 3, c]) * 0.0
    return acc


@njit(**_OPT)
def _blend_eval(d, left, right, k, tau, n, out, lo, hi):
    """A blended spline on a Euclidean space at segments `k`, local times `tau`:
    ``L = d_k + x(tau)``, ``R = d_{k+1} + y(tau)`` (the Bézier curves of ``left``
    and ``right``, (n, 4, F)) and ``L + w (R - L)``, with the operations of the
    NumPy path (``bezier_eval``, ``Euclidean.exp``/``log``, ``_smoothstep``, the
    weight held at 0 or 1 outside the domain).  d (n+1, F), out (m, F); the
    times ``lo .. hi-1``."""
    F = d.shape[1]
    for i in range(lo, hi):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        w0 = s * s * s
        w1 = 3.0 * s * s * t
        w2 = 3.0 * s * t * t
        w3 = t * t * t
        u = t
        if (kk == 0 and t < 0.0) or (kk == n - 1 and t > 1.0):
            u = min(max(t, 0.0), 1.0)
        wt = u * u * (3.0 - 2.0 * u)
        for c in range(F):
            xl = left[kk, 0, c] * w0
            xl += left[kk, 1, c] * w1
            xl += left[kk, 2, c] * w2
            xl += left[kk, 3, c] * w3
            xr = right[kk, 0, c] * w0
            xr += right[kk, 1, c] * w1
            xr += right[kk, 2, c] * w2
            xr += right[kk, 3, c] * w3
            L = d[kk, c] + xl
            R = d[kk + 1, c] + xr
            out[i, c] = L + wt * (R - L)


@njit(**_OPT)
def _blend_eval_controls(h, X, d, k, tau, out, lo, hi):
    """:func:`blend_eval` with the left and right controls of each segment computed
    on the fly from the spline's controls ``X`` (2n+2, F) and the data ``d``
    (n+1, F) by the operations of :func:`blend_state`: the same values, bit for
    bit, as the evaluation of the arrays that :func:`blend_state` fills; n >= 2;
    the times ``lo .. hi-1``."""
    n = h.shape[0]
    F = d.shape[1]
    for i in range(lo, hi):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        w0 = s * s * s
        w1 = 3.0 * s * s * t
        w2 = 3.0 * s * t * t
        w3 = t * t * t
        u = t
        if (kk == 0 and t < 0.0) or (kk == n - 1 and t > 1.0):
            u = min(max(t, 0.0), 1.0)
        wt = u * u * (3.0 - 2.0 * u)
        a0 = b0 = a3 = b3 = 0.0
        if kk > 0:
            hl, hr = h[kk - 1], h[kk]
            sm = hl + hr
            a0, b0 = hr / sm, hl / sm
        if kk + 1 < n:
            hl, hr = h[kk], h[kk + 1]
            sm = hl + hr
            a3, b3 = hr / sm, hl / sm
        for c in range(F):
            X0, X1, X2, X3 = X[2 * kk, c], X[2 * kk + 1, c], X[2 * kk + 2, c], X[2 * kk + 3, c]
            dl, dr = d[kk, c], d[kk + 1, c]
            # left controls (at d_k), right controls (at d_{k+1}): as blend_state
            x0, x1, x2, x3 = X0 - dl, X1 - dl, X2 - dl, X3 - dl
            c0 = x0 if kk == 0 else a0 * x0 + b0 * x1
            c3 = x3 if kk + 1 == n else a3 * x2 + b3 * x3
            xl = c0 * w0
            xl += x1 * w1
            xl += x2 * w2
            xl += c3 * w3
            x0, x1, x2, x3 = X0 - dr, X1 - dr, X2 - dr, X3 - dr
            c0 = x0 if kk == 0 else a0 * x0 + b0 * x1
            c3 = x3 if kk + 1 == n else a3 * x2 + b3 * x3
            xr = c0 * w0
            xr += x1 * w1
            xr += x2 * w2
            xr += c3 * w3
            L = dl + xl
            R = dr + xr
            out[i, c] = L + wt * (R - L)


def blend_eval(d, left, right, k, tau, n, out):
    """:func:`_blend_eval` at every time (a Python call: a compiled wrapper would
    compile the kernel's code a second time)."""
    _blend_eval(d, left, right, k, tau, n, out, 0, k.shape[0])


def blend_eval_parallel(d, left, right, k, tau, n, out, chunks):
    """:func:`_blend_eval` in `chunks` ranges of times on threads."""
    chunks_on_threads(lambda lo, hi: _blend_eval(d, left, right, k, tau, n, out, lo, hi),
                      k.shape[0], chunks)


def blend_eval_controls(h, X, d, k, tau, out):
    """:func:`_blend_eval_controls` at every time (a Python call)."""
    _blend_eval_controls(h, X, d, k, tau, out, 0, k.shape[0])


def blend_eval_controls_parallel(h, X, d, k, tau, out, chunks):
    """:func:`_blend_eval_controls` in `chunks` ranges of times on threads."""
    chunks_on_threads(lambda lo, hi: _blend_eval_controls(h, X, d, k, tau, out, lo, hi),
                      k.shape[0], chunks)


@njit(**_OPT)
def _blend_call(t, h, X, d, left, right, s, clip, out, lo, hi, cc):
    """Times ``s[lo:hi]`` located as ``ManifoldCurve._locate`` does (clipped to the
    domain when `clip`; a binary search after trying the previous time's segment)
    and evaluated as :func:`_blend_eval_controls` (X given) or :func:`_blend_eval`
    (X with no rows: `left` and `right` given) do: the same operations, with a
    segment's left and right controls computed once for consecutive times in it
    (into the workspace cc (8, F): left, then right)."""
    n = h.shape[0]
    F = d.shape[1]
    rows = X.shape[0] == 0
    kc = -1
    for i in range(lo, hi):
        x = s[i]
        if clip:
            x = min(max(x, t[0]), t[n])
        # kk = clip(searchsorted(t, x, "right") - 1, 0, n - 1), trying the
        # previous time's segment and the next one first
        hint = max(kc, 0)
        if x < t[1]:
            kk = 0
        elif x >= t[n - 1]:
            kk = n - 1
        elif t[hint] <= x and x < t[hint + 1]:
            kk = hint
        elif t[hint] <= x and hint + 2 <= n and x < t[hint + 2]:
            kk = hint + 1
        else:
            a, b = 1, n - 1                 # t[a] <= x < t[b]
            while b - a > 1:
                mid = (a + b) // 2
                if t[mid] <= x:
                    a = mid
                else:
                    b = mid
            kk = a
        tt = (x - t[kk]) / h[kk]
        if kk != kc:
            kc = kk
            if rows:
                for j in range(4):
                    for c in range(F):
                        cc[j, c] = left[kk, j, c]
                        cc[4 + j, c] = right[kk, j, c]
            else:
                a0 = b0 = a3 = b3 = 0.0
                if kk > 0:
                    hl, hr = h[kk - 1], h[kk]
                    sm = hl + hr
                    a0, b0 = hr / sm, hl / sm
                if kk + 1 < n:
                    hl, hr = h[kk], h[kk + 1]
                    sm = hl + hr
                    a3, b3 = hr / sm, hl / sm
                for side in range(2):
                    o = 4 * side
                    for c in range(F):
                        dd = d[kk + side, c]
                        x0 = X[2 * kk, c] - dd
                        x1 = X[2 * kk + 1, c] - dd
                        x2 = X[2 * kk + 2, c] - dd
                        x3 = X[2 * kk + 3, c] - dd
                        cc[o, c] = x0 if kk == 0 else a0 * x0 + b0 * x1
                        cc[o + 1, c] = x1
                        cc[o + 2, c] = x2
                        cc[o + 3, c] = x3 if kk + 1 == n else a3 * x2 + b3 * x3
        q = 1.0 - tt
        w0 = q * q * q
        w1 = 3.0 * q * q * tt
        w2 = 3.0 * q * tt * tt
        w3 = tt * tt * tt
        u = tt
        if (kk == 0 and tt < 0.0) or (kk == n - 1 and tt > 1.0):
            u = min(max(tt, 0.0), 1.0)
        wt = u * u * (3.0 - 2.0 * u)
        for c in range(F):
            xl = cc[0, c] * w0
            xl += cc[1, c] * w1
            xl += cc[2, c] * w2
            xl += cc[3, c] * w3
            xr = cc[4, c] * w0
            xr += cc[5, c] * w1
            xr += cc[6, c] * w2
            xr += cc[7, c] * w3
            L = d[kk, c] + xl
            R = d[kk + 1, c] + xr
            out[i, c] = L + wt * (R - L)


def blend_call(t, h, X, d, left, right, s, clip, out):
    """:func:`_blend_call` at every time (a Python call: a compiled wrapper would
    compile the kernel's code a second time)."""
    t, h, X, d, left, right, s = (writable(a) for a in (t, h, X, d, left, right, s))
    _blend_call(t, h, X, d, left, right, s, clip, out, 0, s.shape[0], np.empty((8, d.shape[1])))


def blend_call_parallel(t, h, X, d, left, right, s, clip, out, chunks):
    """:func:`blend_call` in `chunks` ranges of times on threads (the same values)."""
    t, h, X, d, left, right, s = (writable(a) for a in (t, h, X, d, left, right, s))
    chunks_on_threads(lambda lo, hi: _blend_call(t, h, X, d, left, right, s, clip, out, lo, hi,
                                                 np.empty((8, d.shape[1]))),
                      s.shape[0], chunks)
