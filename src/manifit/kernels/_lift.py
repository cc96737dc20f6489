"""The lift with the Euclidean weights, fused: ``T[a, k] = sum_p wts[a, k, p]
log_{refs[a]}(y[lo[a] + p])`` accumulated in place, one logarithm at a time
(:func:`manifit.methods._lift`, whose NumPy blocks are the reference).

One kernel per kind of manifold, so that a fit compiles only its own: S^2
(:func:`s2_lift`, the scalar logarithm), the other spheres and the unit
quaternions (:func:`sphere_lift`, `flip` and the injectivity radius as run-time
arguments), SO(3) with any references (:func:`so3q_lift`, by quaternions) and
SO(3) lifted at the data themselves (:func:`so3_sym_lift`, by antisymmetry).
For SO(3) the weighted sum is taken over the body rotation vectors ``w`` of
``p^T q`` and written either as they are (the compact storage of the blended
spline on SO(3), a third of the 3 x 3 matrices) or, with `hat`, mapped once to
``p hat(sum w)`` (``log`` is linear in ``w`` at a fixed ``p``); `hat` is a
run-time switch of :func:`so3q_lift`, so that both callers share one compiled
kernel, and :func:`so3_sym_lift` writes the body vectors only (:func:`run`
makes the ``p hat(w)`` rows from them in NumPy).  Alongside,
the largest ratio of a log's length to the injectivity radius over the pairs
whose weight matters (``max_k |wts| > cut``) is returned per (reference, batch
element), so that the caller can run its cut-locus checks only where they can
fire.

Each kernel covers the items ``i0 <= i < i1`` and takes its scratch arrays as
arguments: the serial lift is the kernel itself, called over all items (no
allocation compiled), the parallel one runs it on ranges (:func:`run` drives
both).  Comparisons are written out (``if x > m``) rather than through the
``min``/``max`` builtins, which cost a compilation of their own.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import _geometry as g
from ._jit import HELPER as _HELPER, OPT as _OPT, chunks_on_threads
from ._kinds import KIND_CODES

__all__ = []

SPHERE, QUAT, SO3 = KIND_CODES["sphere"], KIND_CODES["quat"], KIND_CODES["so3"]


# ---------------------------------------------------------------- spheres
@njit(**_OPT)
def s2_lift(B, refs, y, lo, wts, cut, out, rmax, acc, i0, i1):
    """S^2: refs (R, B*3), y (n1, B*3), lo (R,), wts (R, r, U); out (R, r, B*3),
    rmax (R*B,), acc (r, 3) scratch; the items (a, b) = divmod(i, B), i0 <= i < i1."""
    n1 = y.shape[0]
    r, U = wts.shape[1], wts.shape[2]
    yf = y.reshape(y.size)
    rf = refs.reshape(refs.size)
    for i in range(i0, i1):
        a = i // B
        b = i - a * B
        ro = i * 3
        px, py, pz = rf[ro], rf[ro + 1], rf[ro + 2]
        for k in range(r):
            acc[k, 0], acc[k, 1], acc[k, 2] = 0.0, 0.0, 0.0
        worst = 0.0
        for p in range(U):
            wmax = 0.0
            for k in range(r):
                x = abs(wts[a, k, p])
                if x > wmax:
                    wmax = x
            if wmax == 0.0:
                continue
            j = lo[a] + p
            if j > n1 - 1:
                j = n1 - 1
            yo = (j * B + b) * 3
            w0, w1, w2 = g.s2_log(px, py, pz, yf[yo], yf[yo + 1], yf[yo + 2])
            if wmax > cut:
                s = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2) / math.pi
                if s > worst:
                    worst = s
            for k in range(r):
                wk = wts[a, k, p]
                acc[k, 0] += wk * w0
                acc[k, 1] += wk * w1
                acc[k, 2] += wk * w2
        rmax[i] = worst
        for k in range(r):
            out[a, k, b * 3], out[a, k, b * 3 + 1], out[a, k, b * 3 + 2] = \
                acc[k, 0], acc[k, 1], acc[k, 2]


def s2_lift_parallel(B, refs, y, lo, wts, cut, out, rmax, chunks):
    """:func:`s2_lift` in `chunks` ranges on threads."""
    chunks_on_threads(lambda i0, i1: s2_lift(B, refs, y, lo, wts, cut, out, rmax,
                                             np.empty((wts.shape[1], 3)), i0, i1),
                      refs.shape[0] * B, chunks)


@njit(**_OPT)
def sphere_lift(B, P, flip, radius, refs, y, lo, wts, cut, out, rmax, acc, buf, i0, i1):
    """S^n (P = n + 1 entries a point) or, with `flip`, the unit quaternions (the
    nearest representative); `radius` the injectivity radius.  The layout of
    :func:`s2_lift` with P entries; acc (r, P), buf (P,) scratch."""
    n1 = y.shape[0]
    r, U = wts.shape[1], wts.shape[2]
    yf = y.reshape(y.size)
    rf = refs.reshape(refs.size)
    for i in range(i0, i1):
        a = i // B
        b = i - a * B
        ro = i * P
        for k in range(r):
            for c in range(P):
                acc[k, c] = 0.0
        worst = 0.0
        for p in range(U):
            wmax = 0.0
            for k in range(r):
                x = abs(wts[a, k, p])
                if x > wmax:
                    wmax = x
            if wmax == 0.0:
                continue
            j = lo[a] + p
            if j > n1 - 1:
                j = n1 - 1
            g.sphere_log1(rf, ro, yf, (j * B + b) * P, buf, 0, P, flip)
            if wmax > cut:
                s = 0.0
                for c in range(P):
                    s += buf[c] * buf[c]
                s = math.sqrt(s) / radius
                if s > worst:
                    worst = s
            for k in range(r):
                wk = wts[a, k, p]
                for c in range(P):
                    acc[k, c] += wk * buf[c]
        rmax[i] = worst
        for k in range(r):
            for c in range(P):
                out[a, k, b * P + c] = acc[k, c]


def sphere_lift_parallel(B, P, flip, radius, refs, y, lo, wts, cut, out, rmax, chunks):
    """:func:`sphere_lift` in `chunks` ranges on threads."""
    chunks_on_threads(lambda i0, i1: sphere_lift(B, P, flip, radius, refs, y, lo, wts, cut,
                                                 out, rmax, np.empty((wts.shape[1], P)),
                                                 np.empty(P), i0, i1),
                      refs.shape[0] * B, chunks)


# ------------------------------------------------------------------- SO(3)
# Away from a half turn the body vector of p^T q is the rotation vector of the
# quaternion product conj(q_p) q_q (the points converted once, by Shepperd's
# method), the same up to rounding; near a half turn (|scalar part| < _NEAR_PI)
# the matrix path (:func:`manifit.kernels._geometry.so3_body_log`, shared with the
# development) decides the canonical sign as the NumPy code does.
_NEAR_PI = 1e-6
_body_log = g.so3_body_log


@njit(**_HELPER)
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


@njit(**_OPT)
def quats(m, out, i0, i1):
    """Unit quaternions (x, y, z, w) of the rotation matrices m (N, 9), rows
    i0 <= i < i1."""
    f = m.reshape(m.size)
    for i in range(i0, i1):
        o = 9 * i
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = g.quat_of_matrix(
            f[o], f[o + 1], f[o + 2], f[o + 3], f[o + 4], f[o + 5], f[o + 6], f[o + 7], f[o + 8])


def quats_parallel(m, out, chunks):
    """:func:`quats` in `chunks` ranges on threads."""
    chunks_on_threads(lambda i0, i1: quats(m, out, i0, i1), m.shape[0], chunks)


@njit(**_OPT)
def so3q_lift(B, refs, y, qr, qy, lo, wts, cut, hat, out, rmax, i0, i1):
    """refs (R, B*9), y (n1, B*9), their quaternions qr (R*B, 4), qy (n1*B, 4);
    out (R, r, B*9) with `hat`, else the body vectors (R, r, B*3); rmax (R*B,);
    the items i0 <= i < i1 as in :func:`s2_lift`."""
    n1 = y.shape[0]
    r, U = wts.shape[1], wts.shape[2]
    acc = np.empty((r, 3))  # local: provably apart from the other arrays
    yf = y.reshape(y.size)
    rf = refs.reshape(refs.size)
    for i in range(i0, i1):
        a = i // B
        b = i - a * B
        ro = i * 9
        px, py, pz, pw = qr[i, 0], qr[i, 1], qr[i, 2], qr[i, 3]
        for k in range(r):
            acc[k, 0], acc[k, 1], acc[k, 2] = 0.0, 0.0, 0.0
        worst = 0.0
        for p in range(U):
            wmax = 0.0
            for k in range(r):
                x = abs(wts[a, k, p])
                if x > wmax:
                    wmax = x
            if wmax == 0.0:
                continue
            j = lo[a] + p
            if j > n1 - 1:
                j = n1 - 1
            jb = j * B + b
            x, yy, z, w = g.qrel(px, py, pz, pw, qy[jb, 0], qy[jb, 1], qy[jb, 2], qy[jb, 3])
            if abs(w) < _NEAR_PI:
                w0, w1, w2 = _body_log(rf, ro, yf, jb * 9)
            else:
                w0, w1, w2 = g.qlog(x, yy, z, w)
            if wmax > cut:
                s = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2) / math.pi
                if s > worst:
                    worst = s
            for k in range(r):
                wk = wts[a, k, p]
                acc[k, 0] += wk * w0
                acc[k, 1] += wk * w1
                acc[k, 2] += wk * w2
        rmax[i] = worst
        for k in range(r):
            w0, w1, w2 = acc[k, 0], acc[k, 1], acc[k, 2]
            if not hat:
                out[a, k, b * 3], out[a, k, b * 3 + 1], out[a, k, b * 3 + 2] = w0, w1, w2
                continue
            for row in range(3):        # the rows p_i x w of p hat(w)
                pa, pb, pc = rf[ro + 3 * row], rf[ro + 3 * row + 1], rf[ro + 3 * row + 2]
                o = b * 9 + 3 * row
                out[a, k, o] = pb * w2 - pc * w1
                out[a, k, o + 1] = pc * w0 - pa * w2
                out[a, k, o + 2] = pa * w1 - pb * w0


def so3q_lift_parallel(B, refs, y, qr, qy, lo, wts, cut, hat, out, rmax, chunks):
    """:func:`so3q_lift` in `chunks` ranges on threads."""
    chunks_on_threads(lambda i0, i1: so3q_lift(B, refs, y, qr, qy, lo, wts, cut, hat, out,
                                               rmax, i0, i1),
                      refs.shape[0] * B, chunks)


# ------------------------------------------- SO(3), references = the data
# With the data as references (the dense lift of the blend), the body vectors are
# antisymmetric: vee(log(y_a^T y_j)) = -vee(log(y_j^T y_a)).  Each pair is taken
# once, as the rotation vector of the quaternion product conj(q_a) q_j (the n1
# quaternions of a batch element converted once), and negated for the other
# order; near a half turn the matrix path takes both orders, as the NumPy code
# does (``y_j^T y_a`` is the transpose of ``y_a^T y_j``, so that its log is the
# negated one to the last bit, except at exactly pi, where the canonical sign of
# each order is taken separately: it does not flip).  The weights that
# matter are tabulated once per call (:func:`weight_use`: they do not depend on
# the batch element).

# Batch elements lifted together: the weighted sums run over this many at once
# (contiguous, so that they vectorise).
_NB = 16


def weight_use(wts, cut):
    """(R, U) int8: 0 where no weight of the pair (a, p) is nonzero, 1 where some
    is, 2 where one exceeds `cut` (the pairs the cut-locus screen measures)."""
    wmax = np.abs(wts).max(axis=1)
    return ((wmax != 0.0).astype(np.int8) + (wmax > cut)).astype(np.int8)


@njit(**_OPT)
def so3_sym_lift(B, y, wts, use, out, rmax, b0, b1, wb, qb, worst):
    """The dense lift of SO(3) data at the data themselves: y (n1, B*9), wts
    (n1, r, n1), use (n1, n1) of :func:`weight_use`; out the body vectors
    (n1, r, B*3) (the ``p hat(w)`` form is made from them by :func:`run`); rmax
    (n1*B,); the batch elements
    b0 <= b < b1.  Scratch: wb (n1, n1, L) zeros, L = 3 NB for the NB <= b1 - b0
    elements lifted together, qb (n1, 4), worst (NB,)."""
    n1 = y.shape[0]
    r = wts.shape[1]
    L = wb.shape[2]
    NB = L // 3
    acc = np.empty(L)       # local: provably apart from the other arrays (vectorised sums)
    yf = y.reshape(y.size)
    # Body vectors of the block's pairs (a, j) at wb[a, j, c NB + bb] for
    # component c of element blk + bb (stale lanes past the block's end are
    # summed, not written; the diagonal stays zero).
    for blk in range(b0, b1, NB):
        nb = b1 - blk
        if nb > NB:
            nb = NB
        for bb in range(nb):
            b = blk + bb
            for a in range(n1):
                o = (a * B + b) * 9
                qb[a, 0], qb[a, 1], qb[a, 2], qb[a, 3] = g.quat_of_matrix(
                    yf[o], yf[o + 1], yf[o + 2], yf[o + 3], yf[o + 4], yf[o + 5],
                    yf[o + 6], yf[o + 7], yf[o + 8])
            for a in range(n1):
                px, py, pz, pw = qb[a, 0], qb[a, 1], qb[a, 2], qb[a, 3]
                for j in range(a + 1, n1):
                    if use[a, j] == 0 and use[j, a] == 0:
                        continue
                    x, yy, z, w = g.qrel(px, py, pz, pw,
                                         qb[j, 0], qb[j, 1], qb[j, 2], qb[j, 3])
                    if abs(w) < _NEAR_PI:
                        ao, jo = (a * B + b) * 9, (j * B + b) * 9
                        w0, w1, w2 = _body_log(yf, ao, yf, jo)
                        v0, v1, v2 = _body_log(yf, jo, yf, ao)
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
                        if s > worst[bb]:
                            worst[bb] = s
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
                    for lane in range(L):
                        acc[lane] += wk * wp[lane]
                for bb in range(nb):
                    o = (blk + bb) * 3
                    out[a, k, o], out[a, k, o + 1], out[a, k, o + 2] = \
                        acc[bb], acc[NB + bb], acc[2 * NB + bb]


def so3_sym_lift_parallel(B, y, wts, use, out, rmax, chunks):
    """:func:`so3_sym_lift` in `chunks` ranges of the batch on threads."""
    n1 = y.shape[0]

    def part(b0, b1):
        L = 3 * min(_NB, b1 - b0)
        so3_sym_lift(B, y, wts, use, out, rmax, b0, b1, np.zeros((n1, n1, L)),
                     np.empty((n1, 4)), np.empty(L // 3))

    chunks_on_threads(part, B, chunks)


# ------------------------------------------------------------------ driver
def so3_sym(same, lo, wts, sym_max):
    """Whether the antisymmetric kernel applies: SO(3) data lifted at themselves
    (`same`), at most `sym_max` of them, with dense weights."""
    n1 = wts.shape[0]
    return bool(same and n1 <= sym_max and wts.shape[2] == n1 and not np.any(lo))


def run(code, sym, same, B, P, a, b, lo, wts, cut, out, rmax, hat, nthreads):
    """One fused lift: `code` 0 the sphere, 1 the quaternions, 2 SO(3); `sym` (of
    :func:`so3_sym`), `same` (references = data), a refs (R, B*P), b y (n1, B*P),
    out and rmax as the kernels take them; `hat` (SO(3)): ``p hat(w)`` rather
    than the body vectors; `nthreads` 0 for the serial kernels."""
    R, r, n1 = a.shape[0], wts.shape[1], b.shape[0]
    cut = float(cut)
    hat = bool(hat)
    chunks = 4 * nthreads
    if sym:
        use = weight_use(wts, cut)
        body = np.empty((n1, r, B * 3)) if hat else out
        if nthreads:
            so3_sym_lift_parallel(B, b, wts, use, body, rmax, chunks)
        else:
            L = 3 * min(_NB, B)
            so3_sym_lift(B, b, wts, use, body, rmax, 0, B, np.zeros((n1, n1, L)),
                         np.empty((n1, 4)), np.empty(L // 3))
        if hat:
            # p hat(w): its rows are p_i x w (the operations of the NumPy path)
            out.reshape(n1, r, B, 3, 3)[...] = np.cross(b.reshape(n1, 1, B, 3, 3),
                                                       body.reshape(n1, r, B, 1, 3))
    elif code == SO3:
        qr = np.empty((R * B, 4))
        qy = qr if same else np.empty((n1 * B, 4))
        for m, q in ((a, qr), (b, qy)) if not same else ((a, qr),):
            if nthreads:
                quats_parallel(m.reshape(-1, 9), q, chunks)
            else:
                quats(m.reshape(-1, 9), q, 0, len(q))
        if nthreads:
            so3q_lift_parallel(B, a, b, qr, qy, lo, wts, cut, hat, out, rmax, chunks)
        else:
            so3q_lift(B, a, b, qr, qy, lo, wts, cut, hat, out, rmax, 0, R * B)
    elif P == 3 and code == SPHERE:
        if nthreads:
            s2_lift_parallel(B, a, b, lo, wts, cut, out, rmax, chunks)
        else:
            s2_lift(B, a, b, lo, wts, cut, out, rmax, np.empty((r, 3)), 0, R * B)
    else:
        flip = code == QUAT
        radius = 0.5 * math.pi if flip else math.pi
        if nthreads:
            sphere_lift_parallel(B, P, flip, radius, a, b, lo, wts, cut, out, rmax, chunks)
        else:
            sphere_lift(B, P, flip, radius, a, b, lo, wts, cut, out, rmax, np.empty((r, P)),
                        np.empty(P), 0, R * B)
