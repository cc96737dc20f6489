r"""The chain of reference points: edges with branch continuation, and parallel
transport along them (the manifold's own transport, or the pole ladder).

Shared by the unrolled spline (:func:`manifit.fit_unrolled`, where the
construction is explained), the development of the data
(:mod:`manifit.methods._development`) and geodesic regression (transport of
its velocity)."""

from __future__ import annotations

import numpy as np

__all__ = []


#: A continued edge branch is accepted only if it ends within this fraction of
#: its length from the next reference point ("a few percent").
REACH_RTOL = 0.02


#: Vectors are rescaled to this length (at most a quarter of the injectivity
#: radius) before a rung of the pole ladder, and scaled back after it.
LADDER_RADIUS = 0.5


# --------------------------------------------------------------------- transport
def _expand(a, ndim):
    a = np.asarray(a)
    return a.reshape(a.shape + (1,) * ndim)


def pole_ladder(M, a, b, m, x):
    r"""Parallel transport of `x` from :math:`T_a\mathcal M` to :math:`T_b\mathcal M`
    by one rung of the pole ladder through the midpoint `m` of the geodesic from
    `a` to `b` (Lorenzi & Pennec 2014; Pennec 2018).

    With :math:`s_m(z) = \exp_m(-\log_m z)` the geodesic symmetry at `m`,

    .. math::

        \mathrm{PT}_{a \to b}(x) = -\frac1s \log_b\big(s_m(\exp_a(s x))\big),

    where :math:`s` rescales `x` to length ``min(LADDER_RADIUS, r/4)`` (``r``
    the injectivity radius at `a`) and is divided out again (transport is
    linear).  The formula is exact on symmetric spaces (spheres, SO(n), SPD with
    the affine-invariant metric, Grassmann, hyperbolic spaces), where the
    symmetry :math:`s_m` is an isometry whose differential maps :math:`T_a` to
    :math:`T_b` as minus the parallel transport along the geodesic through `m`;
    any preimage :math:`\log_m z` gives the same :math:`s_m(z)`, so `m` may be the
    midpoint of a non-minimizing branch, and the transport is then along that
    branch.  On other manifolds its error is :math:`O(|x|\,|ab|^2)` times the
    derivative of the curvature (third order overall).  Costs 2 exp and 2 log.

    Parameters
    ----------
    M : Manifold
    a, b, m : ndarray, shape=[*batch, *point_shape]
    x : ndarray, shape=[..., *batch, *point_shape]
        Tangent vectors at `a` (leading axes broadcast).

    Returns
    -------
    ndarray, shape of `x`
    """
    k = M.point_ndim
    nx = np.asarray(M.norm(a, x))
    radius = np.minimum(LADDER_RADIUS, 0.25 * np.asarray(M.injectivity_radius(a)))
    pos = nx > 0
    s = np.where(pos, radius / np.where(pos, nx, 1.0), 1.0)
    z = M.exp(a, _expand(s, k) * x)
    z = M.exp(m, -M.log(m, z))
    out = -M.log(b, z) / _expand(s, k)
    return np.where(_expand(pos, k), out, 0.0)


def _manifold_transport(M):
    """``M.transport`` if the manifold (or the user object it wraps) has one."""
    tr = getattr(M, "transport", None)
    if not callable(tr):
        tr = getattr(getattr(M, "obj", None), "transport", None)   # as_manifold wrapper
    return tr if callable(tr) else None


def transport(M, a, b, m, x, continued):
    """Transport along the chain edge from `a` to `b` (midpoint `m`).

    ``M.transport(a, b, x)`` (along the minimizing geodesic) is used when the
    manifold provides it and the edge is the principal one; a continued
    (non-minimizing) branch, or a manifold without ``transport``, uses the pole
    ladder through the branch's own midpoint.
    """
    tr = _manifold_transport(M)
    if tr is None:
        return pole_ladder(M, a, b, m, x)
    out = np.asarray(tr(a, b, x), dtype=float)
    if np.any(continued):
        lad = pole_ladder(M, a, b, m, x)
        out = np.where(_expand(continued, M.point_ndim), lad, out)
    return out


# ------------------------------------------------------------------------- chain
def _compose_choices(f0, f1):
    """``c[0] = False``, ``c[i] = f1[i] if c[i-1] else f0[i]``, by log-depth doubling.

    The choice of branch at edge ``i`` depends on the choice at edge ``i - 1``
    (through the previous edge's velocity); both outcomes are tabulated in
    ``f0``, ``f1`` (shape ``(n, *batch)``) and the maps ``{0, 1} -> {0, 1}`` are
    composed as a prefix scan (O(n log n) elementwise work, no loop over n).
    """
    a0 = f0.copy()
    a1 = f1.copy()
    a0[0] = a1[0] = False
    s = 1
    while s < len(a0):
        p0, p1 = a0[:-s], a1[:-s]          # maps over (j-2s, j-s]
        c0, c1 = a0[s:], a1[s:]            # maps over (j-s, j]
        n0 = np.where(p0, c1, c0)
        n1 = np.where(p1, c1, c0)
        a0[s:], a1[s:] = n0, n1
        s *= 2
    return a0


def chain(M, q, t):
    """Edges of the chain of references, with branch continuation.

    Returns ``e`` (edges in T_{q_i}), ``m`` (midpoints), ``ebar`` (reverse edges in
    T_{q_{i+1}}), ``cont`` (where a continued branch was chosen) and the
    principal edge norms relative to the injectivity radius (for warnings).
    Vectorised over the chain: O(n) exp/log/transports, no loop over the edges
    (the sequential dependence of the branch choice on the previous edge is a
    prefix scan, :func:`_compose_choices`).
    """
    k = M.point_ndim
    n = len(q) - 1
    h = np.diff(t)
    a, b = q[:-1], q[1:]
    e = np.array(M.log(a, b), dtype=float)                   # principal logs
    inj = np.asarray(M.injectivity_radius(a), dtype=float)
    ne = np.asarray(M.norm(a, e))
    ratio = np.asarray(M.cut_locus_ratio(a, e), dtype=float)     # the compact part only
    m = M.exp(a, 0.5 * e)
    cont = np.zeros(e.shape[: e.ndim - k], dtype=bool)
    ebar = -transport(M, a, b, m, e, cont)
    if n < 2 or not np.any(np.isfinite(inj[1:])):
        return e, m, ebar, cont, ratio
    # The other way round the closed geodesic through the principal direction
    # (period 2 r on spheres and SO(n): exact there); never for the first edge.
    ok = np.isfinite(inj) & (ne > 0)
    ok[0] = False
    per = np.where(ok, 2.0 * inj, 0.0)
    scale = 1.0 - per / np.where(ok, ne, 1.0)
    alt = _expand(scale, k) * e
    na = np.abs(per - ne)
    reach = np.asarray(M.dist(M.exp(a, alt), b))
    cand = ok & (reach <= REACH_RTOL * na)
    if not np.any(cand):
        return e, m, ebar, cont, ratio
    ma = M.exp(a, 0.5 * alt)
    ebar_a = -transport(M, a, b, ma, alt, cand)
    hh = _expand(h, e.ndim - 1)
    ei, ai, qi = e[1:] / hh[1:], alt[1:] / hh[1:], q[1:-1]
    f = []
    for eb in (ebar, ebar_a):                                 # previous edge principal / continued
        prev = -eb[:-1] / hh[:-1]
        acc_p = np.asarray(M.norm(qi, ei - prev))
        acc_a = np.asarray(M.norm(qi, ai - prev))
        f.append(np.concatenate([np.zeros_like(cand[:1]), cand[1:] & (acc_a < acc_p)]))
    cont = _compose_choices(f[0], f[1])
    if np.any(cont):
        uc = _expand(cont, k)
        e = np.where(uc, alt, e)
        m = np.where(uc, ma, m)
        ebar = np.where(uc, ebar_a, ebar)
    return e, m, ebar, cont, ratio
