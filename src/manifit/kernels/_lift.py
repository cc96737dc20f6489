"""The lift with the Euclidean weights, fused: ``T[a, k] = sum_p wts[a, k, p]
log_{refs[a]}(y[lo[a] + p])`` accumulated in place, one logarithm at a time
(:func:`manifit.methods._lift`, whose NumPy blocks are the reference).

`kind` is 0 the sphere S^n, 1 the unit quaternions, 2 SO(3).  For SO(3) the
weighted sum is taken over the body rotation vectors ``w`` of ``p^T q`` and
mapped once to ``p hat(sum w)`` (``log`` is linear in ``w`` at a fixed ``p``).
Alongside, the largest ratio of a log's length to the injectivity radius over
the pairs whose weight matters (``max_k |wts| > cut``) is returned per
(reference, batch element), so that the caller can run its cut-locus checks
only where they can fire.

The SO(3) kernels can return the body rotation vectors themselves (``*_body_*``,
driven by ``manifit.methods._lift``): the compact storage of the blended spline on
SO(3), a third of the 3 x 3 matrices.
"""

from __future__ import annotations

import math

from typing import Any

import numpy as np
from numba import njit, prange

from . import _geometry as g

__all__ = []

_OPT: dict[str, Any] = dict(cache=True, nogil=True, error_model="numpy")
SPHERE, QUAT, SO3 = 0, 1, 2


_so3_body_log = g.so3_body_log


@njit(**_OPT)
def _lift_range(kind, B, P, refs, y, lo, wts, cut, out, rmax, i0, i1, buf, acc):
    """Pairs (a, b) = divmod(i, B) for i in i0 .. i1 - 1."""
    n1 = y.shape[0]
    r, U = wts.shape[1], wts.shape[2]
    T = 3 if kind == SO3 else P
    radius = math.pi if kind == SPHERE else (0.5 * math.pi if kind == QUAT else math.pi)
    yf = y.reshape(y.size)
    rf = refs.reshape(refs.size)
    for i in range(i0, i1):
        a = i // B
        b = i - a * B
        ro = (a * B + b) * P
        for k in range(r):
            for c in range(T):
                acc[k, c] = 0.0
        worst = 0.0
        for p in range(U):
            wmax = 0.0
            for k in range(r):
                wmax = max(wmax, abs(wts[a, k, p]))
            if wmax == 0.0:
                continue
            j = min(lo[a] + p, n1 - 1)
            yo = (j * B + b) * P
            if kind == SO3:
                w0, w1, w2 = _so3_body_log(rf, ro, yf, yo)
                buf[0], buf[1], buf[2] = w0, w1, w2
            elif kind == SPHERE and P == 3:
                w0, w1, w2 = g.s2_log(rf[ro], rf[ro + 1], rf[ro + 2],
                                      yf[yo], yf[yo + 1], yf[yo + 2])
                buf[0], buf[1], buf[2] = w0, w1, w2
            else:
                g.sphere_log1(rf, ro, yf, yo, buf, 0, P, kind == QUAT)
            if wmax > cut:
                s = 0.0
                for c in range(T):
                    s += buf[c] * buf[c]
                worst = max(worst, math.sqrt(s) / radius)
            for k in range(r):
                wk = wts[a, k, p]
                for c in range(T):
                    acc[k, c] += wk * buf[c]
        rmax[i] = worst
        if kind == SO3:
            for k in range(r):
                w0, w1, w2 = acc[k, 0], acc[k, 1], acc[k, 2]
                for row in range(3):
                    pa, pb, pc = rf[ro + 3 * row], rf[ro + 3 * row + 1], rf[ro + 3 * row + 2]
                    out[a, k, b * 9 + 3 * row] = pb * w2 - pc * w1
                    out[a, k, b * 9 + 3 * row + 1] = pc * w0 - pa * w2
                    out[a, k, b * 9 + 3 * row + 2] = pa * w1 - pb * w0
        else:
            for k in range(r):
                for c in range(P):
                    out[a, k, b * P + c] = acc[k, c]


@njit(**_OPT)
def lift_serial(kind, B, P, refs, y, lo, wts, cut, out, rmax):
    """refs (R, B*P), y (n1, B*P), lo (R,), wts (R, r, U); out (R, r, B*point size),
    rmax (R*B,)."""
    R = refs.shape[0]
    _lift_range(kind, B, P, refs, y, lo, wts, cut, out, rmax, 0, R * B,
                np.empty(P), np.empty((wts.shape[1], P)))


@njit(parallel=True, **_OPT)
def lift_parallel(kind, B, P, refs, y, lo, wts, cut, out, rmax, chunks):
    R = refs.shape[0]
    N = R * B
    step = (N + chunks - 1) // chunks
    for c in prange(chunks):
        i0 = c * step
        i1 = min(N, i0 + step)
        if i0 < i1:
            _lift_range(kind, B, P, refs, y, lo, wts, cut, out, rmax, i0, i1,
                        np.empty(P), np.empty((wts.shape[1], P)))


# ------------------------------------------- SO(3), references = the data
# With the data as references (the dense lift of the blend), the body vectors are
# antisymmetric: vee(log(y_a^T y_j)) = -vee(log(y_j^T y_a)).  Each pair is taken
# once, as the rotation vector of the quaternion product conj(q_a) q_j (the n1
# quaternions of a batch element converted once, by Shepperd's method), and
# negated for the other order; near a half turn (|scalar part| < _NEAR_PI) the
# matrix path decides the canonical sign of both orders separately, as the
# NumPy code does (at exactly pi the sign does not flip).  The weights that
# matter are tabulated once per call (they do not depend on the batch element).
_NEAR_PI = 1e-6


@njit(**_OPT)
def _so3_body_log_w(p, po, q, qo):
    """:func:`_so3_body_log` and whether the quaternion's scalar part is zero."""
    x, y, z, w = g.so3_rel_quat(p, po, q, qo, 3)
    a, b, c = g.qlog(x, y, z, w)
    return a, b, c, w == 0.0


@njit(**_OPT)
def _weight_table(wts, cut):
    """0 where no weight of the pair (a, p) is nonzero, 1 where some is, 2 where
    one exceeds `cut` (the pairs the cut-locus screen measures)."""
    R, r, U = wts.shape
    use = np.zeros((R, U), dtype=np.int8)
    for a in range(R):
        for p in range(U):
            wmax = 0.0
            for k in range(r):
                wmax = max(wmax, abs(wts[a, k, p]))
            use[a, p] = 0 if wmax == 0.0 else (2 if wmax > cut else 1)
    return use


@njit(**_OPT)
def _write(acc, rf, ro, out, a, b, r, body):
    """The accumulated body vectors of reference (a, b): as they are (`body`,
    out (R, r, B*3)) or as ``p hat(w)``, the rows ``p_i x w`` (out (R, r, B*9))."""
    if body:
        for k in range(r):
            out[a, k, b * 3] = acc[k, 0]
            out[a, k, b * 3 + 1] = acc[k, 1]
            out[a, k, b * 3 + 2] = acc[k, 2]
        return
    for k in range(r):
        _write_hat(acc[k, 0], acc[k, 1], acc[k, 2], rf, ro, out, a, k, b)


@njit(**_OPT)
def _write_hat(w0, w1, w2, rf, ro, out, a, k, b):
    for row in range(3):
        pa, pb, pc = rf[ro + 3 * row], rf[ro + 3 * row + 1], rf[ro + 3 * row + 2]
        out[a, k, b * 9 + 3 * row] = pb * w2 - pc * w1
        out[a, k, b * 9 + 3 * row + 1] = pc * w0 - pa * w2
        out[a, k, b * 9 + 3 * row + 2] = pa * w1 - pb * w0


@njit(**_OPT)
def _qlog_unit(x, y, z, w):
    """:func:`g.qlog` of a product of unit quaternions away from a half turn
    (``w != 0``): the norm taken as 1 (it is, to rounding), and the half angle
    ``atan2(|v|, w)`` by ``atan`` of the smaller ratio (a quarter cheaper)."""
    if w < 0.0:
        x, y, z, w = -x, -y, -z, -w
    nv = math.sqrt(x * x + y * y + z * z)
    if nv == 0.0:
        return 2.0 * x, 2.0 * y, 2.0 * z
    if nv < w:
        half = math.atan(nv / w)
    else:
        half = 0.5 * math.pi - math.atan(w / nv)
    f = 2.0 * half / nv
    return f * x, f * y, f * z


# Batch elements lifted together: the weighted sums run over this many at once
# (contiguous, so that they vectorise).
_NB = 16


@njit(**_OPT)
def _so3_sym_range(B, y, wts, cut, out, rmax, b0, b1, body):
    n1 = y.shape[0]
    r = wts.shape[1]
    NB = min(_NB, b1 - b0)      # lanes per component (fewer for a small batch)
    L = 3 * NB
    yf = y.reshape(y.size)
    use = _weight_table(wts, cut)
    # Body vectors of the block's pairs, lane c * NB + bb for component c of
    # element blk + bb (stale lanes past the block's end are summed, not written).
    wb = np.zeros((n1, n1, L))
    qb = np.empty((n1, 4))
    acc = np.empty(L)
    worst = np.empty(NB)
    for blk in range(b0, b1, NB):
        nb = min(NB, b1 - blk)
        for bb in range(nb):
            b = blk + bb
            for a in range(n1):
                qb[a, 0], qb[a, 1], qb[a, 2], qb[a, 3] = g.quat_of_block(yf, (a * B + b) * 9, 3)
            for a in range(n1):
                wb[a, a, bb], wb[a, a, NB + bb], wb[a, a, 2 * NB + bb] = 0.0, 0.0, 0.0
                px, py, pz, pw = qb[a, 0], qb[a, 1], qb[a, 2], qb[a, 3]
                for j in range(a + 1, n1):
                    if use[a, j] == 0 and use[j, a] == 0:
                        continue
                    x, yy, z, w = g.qmul(-px, -py, -pz, pw,
                                         qb[j, 0], qb[j, 1], qb[j, 2], qb[j, 3])
                    if abs(w) < _NEAR_PI:
                        ao, jo = (a * B + b) * 9, (j * B + b) * 9
                        w0, w1, w2, tie = _so3_body_log_w(yf, ao, yf, jo)
                        if tie:
                            v0, v1, v2 = _so3_body_log(yf, jo, yf, ao)
                        else:
                            v0, v1, v2 = -w0, -w1, -w2
                    else:
                        w0, w1, w2 = _qlog_unit(x, yy, z, w)
                        v0, v1, v2 = -w0, -w1, -w2
                    wb[a, j, bb], wb[a, j, NB + bb], wb[a, j, 2 * NB + bb] = w0, w1, w2
                    wb[j, a, bb], wb[j, a, NB + bb], wb[j, a, 2 * NB + bb] = v0, v1, v2
        for a in range(n1):
            wa = wb[a]
            # the largest |log| over the pairs the screen measures (squared: the
            # square root and the division are monotone, so taken once)
            for bb in range(NB):
                worst[bb] = 0.0
            for p in range(n1):
                if use[a, p] == 2:
                    wp = wa[p]
                    for bb in range(NB):
                        s = wp[bb] * wp[bb] + wp[NB + bb] * wp[NB + bb] \
                            + wp[2 * NB + bb] * wp[2 * NB + bb]
                        worst[bb] = max(worst[bb], s)
            for bb in range(nb):
                rmax[a * B + blk + bb] = math.sqrt(worst[bb]) / math.pi
            for k in range(r):
                for lane in range(L):
                    acc[lane] = 0.0
                for p in range(n1):
                    wk = wts[a, k, p]
                    if wk == 0.0:
                        continue
                    wp = wa[p]
                    if nb == NB:
                        for lane in range(L):
                            acc[lane] += wk * wp[lane]
                    else:       # a partial block (few curves): its lanes only
                        for c3 in range(3):
                            o3 = c3 * NB
                            for bb in range(nb):
                                acc[o3 + bb] += wk * wp[o3 + bb]
                if body:
                    for bb in range(nb):
                        o = (blk + bb) * 3
                        out[a, k, o], out[a, k, o + 1], out[a, k, o + 2] = \
                            acc[bb], acc[NB + bb], acc[2 * NB + bb]
                else:
                    for bb in range(nb):
                        b = blk + bb
                        _write_hat(acc[bb], acc[NB + bb], acc[2 * NB + bb], yf,
                                   (a * B + b) * 9, out, a, k, b)


@njit(**_OPT)
def so3_sym_serial(B, y, wts, cut, out, rmax):
    """The dense lift of SO(3) data at the data themselves: y (n1, B*9), wts
    (n1, r, n1); out (n1, r, B*9), rmax (n1*B,)."""
    _so3_sym_range(B, y, wts, cut, out, rmax, 0, B, False)


@njit(parallel=True, **_OPT)
def so3_sym_parallel(B, y, wts, cut, out, rmax, chunks):
    step = (B + chunks - 1) // chunks
    for c in prange(chunks):
        b0 = c * step
        b1 = min(B, b0 + step)
        if b0 < b1:
            _so3_sym_range(B, y, wts, cut, out, rmax, b0, b1, False)


@njit(**_OPT)
def so3_sym_body_serial(B, y, wts, cut, out, rmax):
    """:func:`so3_sym_serial` with the body vectors themselves: out (n1, r, B*3)."""
    _so3_sym_range(B, y, wts, cut, out, rmax, 0, B, True)


@njit(parallel=True, **_OPT)
def so3_sym_body_parallel(B, y, wts, cut, out, rmax, chunks):
    step = (B + chunks - 1) // chunks
    for c in prange(chunks):
        b0 = c * step
        b1 = min(B, b0 + step)
        if b0 < b1:
            _so3_sym_range(B, y, wts, cut, out, rmax, b0, b1, True)


# ------------------------------------- SO(3) by quaternions (windowed lift)
# Away from a half turn the body vector of p^T q is the rotation vector of the
# quaternion product conj(q_p) q_q (the points converted once), the same up to
# rounding; near a half turn (|scalar part| < _NEAR_PI) the matrix path decides
# the canonical sign as the NumPy code does.


@njit(**_OPT)
def quats(m, out):
    """Unit quaternions (x, y, z, w) of the rotation matrices m (N, 9)."""
    f = m.reshape(m.size)
    for i in range(m.shape[0]):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = g.quat_of_block(f, 9 * i, 3)


@njit(**_OPT)
def _so3q_range(B, refs, y, qr, qy, lo, wts, cut, out, rmax, i0, i1, body):
    n1 = y.shape[0]
    r, U = wts.shape[1], wts.shape[2]
    yf = y.reshape(y.size)
    rf = refs.reshape(refs.size)
    acc = np.empty((r, 3))
    for i in range(i0, i1):
        a = i // B
        b = i - a * B
        ro = (a * B + b) * 9
        px, py, pz, pw = qr[a * B + b, 0], qr[a * B + b, 1], qr[a * B + b, 2], qr[a * B + b, 3]
        for k in range(r):
            for c in range(3):
                acc[k, c] = 0.0
        worst = 0.0
        for p in range(U):
            wmax = 0.0
            for k in range(r):
                wmax = max(wmax, abs(wts[a, k, p]))
            if wmax == 0.0:
                continue
            j = min(lo[a] + p, n1 - 1)
            jb = j * B + b
            x, yy, z, w = g.qmul(-px, -py, -pz, pw, qy[jb, 0], qy[jb, 1], qy[jb, 2], qy[jb, 3])
            if abs(w) < _NEAR_PI:
                w0, w1, w2 = _so3_body_log(rf, ro, yf, jb * 9)
            else:
                w0, w1, w2 = g.qlog(x, yy, z, w)
            if wmax > cut:
                worst = max(worst, math.sqrt(w0 * w0 + w1 * w1 + w2 * w2) / math.pi)
            for k in range(r):
                wk = wts[a, k, p]
                acc[k, 0] += wk * w0
                acc[k, 1] += wk * w1
                acc[k, 2] += wk * w2
        rmax[i] = worst
        _write(acc, rf, ro, out, a, b, r, body)


@njit(**_OPT)
def so3q_serial(B, refs, y, qr, qy, lo, wts, cut, out, rmax):
    """refs (R, B*9), y (n1, B*9), their quaternions qr (R*B, 4), qy (n1*B, 4);
    out (R, r, B*9), rmax (R*B,)."""
    _so3q_range(B, refs, y, qr, qy, lo, wts, cut, out, rmax, 0, refs.shape[0] * B, False)


@njit(parallel=True, **_OPT)
def so3q_parallel(B, refs, y, qr, qy, lo, wts, cut, out, rmax, chunks):
    N = refs.shape[0] * B
    step = (N + chunks - 1) // chunks
    for c in prange(chunks):
        i0 = c * step
        i1 = min(N, i0 + step)
        if i0 < i1:
            _so3q_range(B, refs, y, qr, qy, lo, wts, cut, out, rmax, i0, i1, False)


@njit(**_OPT)
def so3q_body_serial(B, refs, y, qr, qy, lo, wts, cut, out, rmax):
    """:func:`so3q_serial` with the body vectors themselves: out (R, r, B*3)."""
    _so3q_range(B, refs, y, qr, qy, lo, wts, cut, out, rmax, 0, refs.shape[0] * B, True)


@njit(parallel=True, **_OPT)
def so3q_body_parallel(B, refs, y, qr, qy, lo, wts, cut, out, rmax, chunks):
    N = refs.shape[0] * B
    step = (N + chunks - 1) // chunks
    for c in prange(chunks):
        i0 = c * step
        i1 = min(N, i0 + step)
        if i0 < i1:
            _so3q_range(B, refs, y, qr, qy, lo, wts, cut, out, rmax, i0, i1, True)


@njit(parallel=True, **_OPT)
def quats_parallel(m, out, chunks):
    """:func:`quats` in `chunks` parallel ranges."""
    N = m.shape[0]
    f = m.reshape(m.size)
    step = (N + chunks - 1) // chunks
    for c in prange(chunks):
        for i in range(c * step, min(N, c * step + step)):
            out[i, 0], out[i, 1], out[i, 2], out[i, 3] = g.quat_of_block(f, 9 * i, 3)
