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

The arrays are those of :func:`manifit.kernels._curves.prepare` ("bezier_s2",
"bezier_so3", "bl1_s2", "bl1_so3"); SO(3)'s body rotation vectors are halved
in the kernel (exact).  The velocity leaves the kernel in ambient coordinates,
divided by the knot spacing, as in :mod:`manifit.kernels._curves_velocity`.

Compile time: one rows kernel per method and manifold (a separate module, so
that the blend's derivative kernel compiles none of this), the serial path a
single call of it; the parallel drivers only compiled for large batches.
"""

from __future__ import annotations

from numba import njit, prange

from . import _geometry as g
from ._curves_velocity import _OPT, _exp_d, _geo_d, _so3_out

__all__ = []


def _bezier_for(so3):
    """The De Casteljau rows kernel of S^2 (`so3` False) or SO(3) (`so3` a
    constant of the closure: the other manifold's branches are pruned)."""
    P = 4 if so3 else 3
    Q = 9 if so3 else 3
    flip = 1.0 if so3 else 0.0

    @njit(**_OPT)
    def rows(B, ctrl, h, k, tau, vals, vel, i0, i1):
        """Values and velocities of the times ``i0 <= i < i1``; `ctrl` the
        (n, 4, B, P) control points."""
        zero = (0.0, 0.0, 0.0, 0.0)
        one = 1.0
        for i in range(i0, i1):
            kk = k[i]
            t = tau[i]
            rh = 1.0 / h[kk]
            for j in range(B):
                o = (4 * kk * B + j) * P
                st = B * P
                if so3:
                    a = (ctrl[o], ctrl[o + 1], ctrl[o + 2], ctrl[o + 3])
                    o += st
                    b = (ctrl[o], ctrl[o + 1], ctrl[o + 2], ctrl[o + 3])
                    o += st
                    c = (ctrl[o], ctrl[o + 1], ctrl[o + 2], ctrl[o + 3])
                    o += st
                    e = (ctrl[o], ctrl[o + 1], ctrl[o + 2], ctrl[o + 3])
                else:
                    a = (ctrl[o], ctrl[o + 1], ctrl[o + 2], 0.0)
                    o += st
                    b = (ctrl[o], ctrl[o + 1], ctrl[o + 2], 0.0)
                    o += st
                    c = (ctrl[o], ctrl[o + 1], ctrl[o + 2], 0.0)
                    o += st
                    e = (ctrl[o], ctrl[o + 1], ctrl[o + 2], 0.0)
                a, da = _geo_d(a, zero, b, zero, t, one, flip)
                b, db = _geo_d(b, zero, c, zero, t, one, flip)
                c, dc = _geo_d(c, zero, e, zero, t, one, flip)
                a, da = _geo_d(a, da, b, db, t, one, flip)
                b, db = _geo_d(b, db, c, dc, t, one, flip)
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
    P = 4 if so3 else 3
    Q = 9 if so3 else 3
    flip = 1.0 if so3 else 0.0
    half = 0.5 if so3 else 1.0     # SO(3): exp_p(w) = p qexp(w), the sphere exp of p (w/2, 0)

    @njit(**_OPT)
    def rows(B, d, p, bp, bm, bp_pt, bm_pt, h, k, tau, vals, vel, i0, i1):
        """Values and velocities of the times ``i0 <= i < i1``: `d` (n+1, B, P)
        data, `p` (n+1, B, 3) junction vectors at them, `bp`, `bm` (n, B, 3)
        ``b_k^+`` at ``d_k`` and ``b_{k+1}^-`` at ``d_{k+1}``, `bp_pt`, `bm_pt`
        (n, B, P) their points."""
        zero = (0.0, 0.0, 0.0, 0.0)
        one = 1.0
        for i in range(i0, i1):
            kk = k[i]
            t = tau[i]
            rh = 1.0 / h[kk]
            w = t * t * (3.0 - 2.0 * t)
            dw = 6.0 * t * (1.0 - t)
            for j in range(B):
                # x0: exp_{d_k}(p_k + t (b_k^+ - p_k)), x2: exp_{d_{k+1}}(b_{k+1}^- +
                # t (p_{k+1} - b_{k+1}^-)); the same operations for both
                L = dL = R = dR = zero
                for e in range(2):
                    ko = kk + e
                    vo = (kk * B + j) * 3
                    po = (ko * B + j) * 3
                    if e == 0:
                        u0, u1, u2 = p[po], p[po + 1], p[po + 2]
                        z0, z1, z2 = bp[vo], bp[vo + 1], bp[vo + 2]
                    else:
                        u0, u1, u2 = bm[vo], bm[vo + 1], bm[vo + 2]
                        z0, z1, z2 = p[po], p[po + 1], p[po + 2]
                    y0 = z0 - u0
                    y1 = z1 - u1
                    y2 = z2 - u2
                    x0 = half * (u0 + t * y0)
                    x1 = half * (u1 + t * y1)
                    x2 = half * (u2 + t * y2)
                    y0 *= half
                    y1 *= half
                    y2 *= half
                    do = (ko * B + j) * P
                    if so3:
                        q0 = d[do]
                        q1 = d[do + 1]
                        q2 = d[do + 2]
                        q3 = d[do + 3]
                        X, dX = _exp_d((q0, q1, q2, q3), zero,
                                       g.qmul(q0, q1, q2, q3, x0, x1, x2, 0.0),
                                       g.qmul(q0, q1, q2, q3, y0, y1, y2, 0.0))
                    else:
                        X, dX = _exp_d((d[do], d[do + 1], d[do + 2], 0.0), zero,
                                       (x0, x1, x2, 0.0), (y0, y1, y2, 0.0))
                    if e == 0:
                        L, dL = X, dX
                    else:
                        R, dR = X, dX
                o = (kk * B + j) * P
                if so3:
                    a = (bp_pt[o], bp_pt[o + 1], bp_pt[o + 2], bp_pt[o + 3])
                    b = (bm_pt[o], bm_pt[o + 1], bm_pt[o + 2], bm_pt[o + 3])
                else:
                    a = (bp_pt[o], bp_pt[o + 1], bp_pt[o + 2], 0.0)
                    b = (bm_pt[o], bm_pt[o + 1], bm_pt[o + 2], 0.0)
                M, dM = _geo_d(a, zero, b, zero, t, one, flip)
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
def bezier_s2_parallel(B, ctrl, h, k, tau, vals, vel, step):
    """:func:`bezier_s2_rows` in blocks of `step` times, in a ``prange``."""
    for b in prange(-(-k.size // step)):
        bezier_s2_rows(B, ctrl, h, k, tau, vals, vel, b * step, min(k.size, (b + 1) * step))


@njit(parallel=True, **_OPT)
def bezier_so3_parallel(B, ctrl, h, k, tau, vals, vel, step):
    """:func:`bezier_so3_rows` in blocks of `step` times, in a ``prange``."""
    for b in prange(-(-k.size // step)):
        bezier_so3_rows(B, ctrl, h, k, tau, vals, vel, b * step, min(k.size, (b + 1) * step))


@njit(parallel=True, **_OPT)
def bl1_s2_parallel(B, d, p, bp, bm, bp_pt, bm_pt, h, k, tau, vals, vel, step):
    """:func:`bl1_s2_rows` in blocks of `step` times, in a ``prange``."""
    for b in prange(-(-k.size // step)):
        bl1_s2_rows(B, d, p, bp, bm, bp_pt, bm_pt, h, k, tau, vals, vel, b * step,
                    min(k.size, (b + 1) * step))


@njit(parallel=True, **_OPT)
def bl1_so3_parallel(B, d, p, bp, bm, bp_pt, bm_pt, h, k, tau, vals, vel, step):
    """:func:`bl1_so3_rows` in blocks of `step` times, in a ``prange``."""
    for b in prange(-(-k.size // step)):
        bl1_so3_rows(B, d, p, bp, bm, bp_pt, bm_pt, h, k, tau, vals, vel, b * step,
                     min(k.size, (b + 1) * step))


#: (method family, so3) -> (rows, parallel)
KERNELS = {("bezier", False): (bezier_s2_rows, bezier_s2_parallel),
           ("bezier", True): (bezier_so3_rows, bezier_so3_parallel),
           ("bl1", False): (bl1_s2_rows, bl1_s2_parallel),
           ("bl1", True): (bl1_so3_rows, bl1_so3_parallel)}
