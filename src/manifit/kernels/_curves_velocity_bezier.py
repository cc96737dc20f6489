"""Fused per-time values and exact velocities of the curve families "bezier",
"bezier-midpoint" (De Casteljau on the manifold) and "bl1" on S^2 and SO(3):
the chain rule of :mod:`manifit.methods._derivatives` on scalars, one loop
over the times, with the scalar differentials of
:mod:`manifit.kernels._curves_velocity` (``_exp_d``, ``_geo_d``; both
manifolds carried on the unit sphere of R^4, SO(3) as unit quaternions, its
geodesics to the nearer of ``+-q``).

* "bezier", "bezier-midpoint": the three De Casteljau levels, each a geodesic
  ``exp_a(tau log_a b)`` whose end points move, with parameter derivative 1;
* "bl1": ``x0 = exp_{d_k}(p_k + tau (b_k^+ - p_k))``, ``x1`` the geodesic from
  ``b_k^+`` to ``b_{k+1}^-`` at ``tau``, ``x2 = exp_{d_{k+1}}(b_{k+1}^- +
  tau (p_{k+1} - b_{k+1}^-))``, then two levels of geodesics at the
  smoothstep ``w(tau)`` (not held outside the domain, as in ``_eval``).

The arrays are made once per curve by :func:`velocity_args` from those of
:func:`manifit.kernels._curves.prepare` ("bezier_s2", "bezier_so3", "bl1_s2",
"bl1_so3"), points as 4-vectors: the geodesics between fixed points (the first
De Casteljau level, bl1's ``x1``) get their logarithm ``V = log_a b`` there
(the formula of ``_geo_d``, in NumPy), so that the kernel computes
``exp_a(tau V)`` with derivative ``V``; bl1's tangent lines as start and
direction, SO(3)'s body rotation vectors halved (exact).  The velocity leaves
the kernel in ambient coordinates, divided by the knot spacing, as in
:mod:`manifit.kernels._curves_velocity`.

Compile time: one rows kernel per method and manifold (a separate module, so
that the blend's derivative kernel compiles none of this), the serial path a
single call of it; the parallel drivers only compiled for large batches.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from . import _geometry as g
from ._curves_velocity import _OPT, _exp_d, _geo_d, _so3_out

__all__ = []


def _log4(p, q, flip):
    """``log_p q`` on the unit sphere of R^4 (rows of 4-vectors), the formula
    of ``_geo_d``: ``F P``, ``P = D - (p . D) p``, ``D = q - p``,
    ``F = theta / sin(theta)``, ``theta = 2 atan2(|D|, |q + p|)``; `flip`: the
    nearer of ``+-q`` (SO(3))."""
    if flip:
        q = np.where((p * q).sum(axis=-1, keepdims=True) < 0.0, -q, q)
    D = q - p
    S = q + p
    theta = 2.0 * np.arctan2(np.sqrt((D * D).sum(axis=-1)), np.sqrt((S * S).sum(axis=-1)))
    P = D - (p * D).sum(axis=-1)[..., None] * p
    sth = np.sin(theta)
    F = np.ones_like(theta)
    nz = theta != 0.0
    F[nz] = theta[nz] / sth[nz]
    return F[..., None] * P


def velocity_args(prep, method, so3):
    """The arrays of the rows for a curve of `method` ("bezier",
    "bezier-midpoint" or "bl1") whose :class:`~manifit.kernels._curves.Prepared`
    is `prep` (kept on it):

    * De Casteljau: ``(B, c, V)``, `c` the (n, 4, B, 4) control points, `V` the
      (n, 3, B, 4) logarithms ``log_{c_j} c_{j+1}``;
    * "bl1": ``(B, d, lines, a, V)``, `d` the (n+1, B, 4) data, `lines` (n, 2,
      B, 6) the start and direction of the two tangent lines (``p_k``,
      ``b_k^+ - p_k`` at ``d_k``; ``b_{k+1}^-``, ``p_{k+1} - b_{k+1}^-`` at
      ``d_{k+1}``), `a` the (n, B, 4) points ``b_k^+``, `V` their logarithms
      ``log_{b_k^+} b_{k+1}^-``.
    """
    cached = getattr(prep, "_velocity_args", None)
    if cached is not None:
        return cached
    B = prep.args[0]

    def four(a):
        a = np.asarray(a, dtype=np.float64)
        a = a.reshape(-1, B, 4 if so3 else 3)
        if not so3:
            a = np.concatenate([a, np.zeros_like(a[..., :1])], axis=-1)
        return a

    flip = bool(so3)
    if method == "bl1":
        d, p, bp, bm, a, b = (np.asarray(x) for x in prep.args[1:])
        d = four(d)
        p = p.reshape(len(d), B, 3)
        bp = bp.reshape(-1, B, 3)
        bm = bm.reshape(-1, B, 3)
        half = 0.5 if so3 else 1.0
        left = np.concatenate([p[:-1], bp - p[:-1]], axis=-1)
        right = np.concatenate([bm, p[1:] - bm], axis=-1)
        lines = np.stack([left, right], axis=1) * half
        a, b = four(a), four(b)
        out = (B, d.ravel(), np.ascontiguousarray(lines).ravel(), a.ravel(),
               _log4(a, b, flip).ravel())
    else:
        c = four(prep.args[1]).reshape(-1, 4, B, 4)
        V = _log4(c[:, :3], c[:, 1:], flip)
        out = (B, c.ravel(), np.ascontiguousarray(V).ravel())
    prep._velocity_args = out
    return out


def _bezier_for(so3):
    """The De Casteljau rows kernel of S^2 (`so3` False) or SO(3) (`so3` a
    constant of the closure: the other manifold's branches are pruned)."""
    Q = 9 if so3 else 3
    flip = 1.0 if so3 else 0.0

    @njit(**_OPT)
    def rows(B, c, V, h, k, tau, vals, vel, i0, i1):
        """Values and velocities of the times ``i0 <= i < i1`` (see
        :func:`velocity_args`)."""
        zero = (0.0, 0.0, 0.0, 0.0)
        one = 1.0
        st = 4 * B
        for i in range(i0, i1):
            kk = k[i]
            t = tau[i]
            rh = 1.0 / h[kk]
            for j in range(B):
                # the first level: exp_{c_r}(t V_r), derivative V_r
                o = (4 * kk * B + j) * 4
                ov = (3 * kk * B + j) * 4
                a = da = x = dx = y = dy = zero
                for r in range(3):
                    v = (V[ov], V[ov + 1], V[ov + 2], V[ov + 3])
                    x = y
                    dx = dy
                    y, dy = _exp_d((c[o], c[o + 1], c[o + 2], c[o + 3]), zero,
                                   (t * v[0], t * v[1], t * v[2], t * v[3]), v)
                    if r == 0:
                        a, da = y, dy
                    o += st
                    ov += st
                # x, dx the second point, y, dy the third
                a, da = _geo_d(a, da, x, dx, t, one, flip)
                b, db = _geo_d(x, dx, y, dy, t, one, flip)
                R, dR = _geo_d(a, da, b, db, t, one, flip)
                oo = (i * B + j) * Q
                if so3:
                    m = _so3_out(R, dR, rh)
                    for r in range(9):
                        vals[oo + r] = m[r]
                        vel[oo + r] = m[9 + r]
                else:
                    vals[oo] = R[0]
                    vals[oo + 1] = R[1]
                    vals[oo + 2] = R[2]
                    vel[oo] = dR[0] * rh
                    vel[oo + 1] = dR[1] * rh
                    vel[oo + 2] = dR[2] * rh

    return rows


def _bl1_for(so3):
    """The "bl1" rows kernel of S^2 (`so3` False) or SO(3)."""
    Q = 9 if so3 else 3
    flip = 1.0 if so3 else 0.0

    @njit(**_OPT)
    def rows(B, d, lines, a, V, h, k, tau, vals, vel, i0, i1):
        """Values and velocities of the times ``i0 <= i < i1`` (see
        :func:`velocity_args`)."""
        zero = (0.0, 0.0, 0.0, 0.0)
        for i in range(i0, i1):
            kk = k[i]
            t = tau[i]
            rh = 1.0 / h[kk]
            w = t * t * (3.0 - 2.0 * t)
            dw = 6.0 * t * (1.0 - t)
            for j in range(B):
                # x0 = exp_{d_k}(u + t y) at e = 0, x2 = exp_{d_{k+1}}(...) at e = 1
                L = dL = R = dR = zero
                for e in range(2):
                    lo = ((2 * kk + e) * B + j) * 6
                    y0 = lines[lo + 3]
                    y1 = lines[lo + 4]
                    y2 = lines[lo + 5]
                    x0 = lines[lo] + t * y0
                    x1 = lines[lo + 1] + t * y1
                    x2 = lines[lo + 2] + t * y2
                    do = ((kk + e) * B + j) * 4
                    q0 = d[do]
                    q1 = d[do + 1]
                    q2 = d[do + 2]
                    q3 = d[do + 3]
                    L = R
                    dL = dR
                    if so3:
                        R, dR = _exp_d((q0, q1, q2, q3), zero,
                                       g.qmul(q0, q1, q2, q3, x0, x1, x2, 0.0),
                                       g.qmul(q0, q1, q2, q3, y0, y1, y2, 0.0))
                    else:
                        R, dR = _exp_d((q0, q1, q2, q3), zero, (x0, x1, x2, 0.0),
                                       (y0, y1, y2, 0.0))
                # x1 = exp_{b_k^+}(t V), derivative V
                o = (kk * B + j) * 4
                v = (V[o], V[o + 1], V[o + 2], V[o + 3])
                M, dM = _exp_d((a[o], a[o + 1], a[o + 2], a[o + 3]), zero,
                               (t * v[0], t * v[1], t * v[2], t * v[3]), v)
                L, dL = _geo_d(L, dL, M, dM, w, dw, flip)
                M, dM = _geo_d(M, dM, R, dR, w, dw, flip)
                R, dR = _geo_d(L, dL, M, dM, w, dw, flip)
                oo = (i * B + j) * Q
                if so3:
                    m = _so3_out(R, dR, rh)
                    for r in range(9):
                        vals[oo + r] = m[r]
                        vel[oo + r] = m[9 + r]
                else:
                    vals[oo] = R[0]
                    vals[oo + 1] = R[1]
                    vals[oo + 2] = R[2]
                    vel[oo] = dR[0] * rh
                    vel[oo + 1] = dR[1] * rh
                    vel[oo + 2] = dR[2] * rh

    return rows


bezier_s2_rows = _bezier_for(False)
bezier_so3_rows = _bezier_for(True)
bl1_s2_rows = _bl1_for(False)
bl1_so3_rows = _bl1_for(True)


@njit(parallel=True, **_OPT)
def bezier_s2_parallel(B, c, V, h, k, tau, vals, vel, step):
    """:func:`bezier_s2_rows` in blocks of `step` times, in a ``prange``."""
    for b in prange(-(-k.size // step)):
        bezier_s2_rows(B, c, V, h, k, tau, vals, vel, b * step, min(k.size, (b + 1) * step))


@njit(parallel=True, **_OPT)
def bezier_so3_parallel(B, c, V, h, k, tau, vals, vel, step):
    """:func:`bezier_so3_rows` in blocks of `step` times, in a ``prange``."""
    for b in prange(-(-k.size // step)):
        bezier_so3_rows(B, c, V, h, k, tau, vals, vel, b * step, min(k.size, (b + 1) * step))


@njit(parallel=True, **_OPT)
def bl1_s2_parallel(B, d, lines, a, V, h, k, tau, vals, vel, step):
    """:func:`bl1_s2_rows` in blocks of `step` times, in a ``prange``."""
    for b in prange(-(-k.size // step)):
        bl1_s2_rows(B, d, lines, a, V, h, k, tau, vals, vel, b * step,
                    min(k.size, (b + 1) * step))


@njit(parallel=True, **_OPT)
def bl1_so3_parallel(B, d, lines, a, V, h, k, tau, vals, vel, step):
    """:func:`bl1_so3_rows` in blocks of `step` times, in a ``prange``."""
    for b in prange(-(-k.size // step)):
        bl1_so3_rows(B, d, lines, a, V, h, k, tau, vals, vel, b * step,
                     min(k.size, (b + 1) * step))


#: (method family, so3) -> (rows, parallel)
KERNELS = {("bezier", False): (bezier_s2_rows, bezier_s2_parallel),
           ("bezier", True): (bezier_so3_rows, bezier_so3_parallel),
           ("bl1", False): (bl1_s2_rows, bl1_s2_parallel),
           ("bl1", True): (bl1_so3_rows, bl1_so3_parallel)}
