r"""The chain of reference points of the unrolled spline: edges with branch
continuation, and parallel transport along them (the manifold's own transport, or
the pole ladder).  See :func:`manifit.fit_unrolled` for the construction."""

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


def _pole_ladder(M, a, b, m, x):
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


def _transport(M, a, b, m, x, continued):
    """Transport along the chain edge from `a` to `b` (midpoint `m`).

    ``M.transport(a, b, x)`` (along the minimizing geodesic) is used when the
    manifold provides it and the edge is the principal one; a continued
    (non-minimizing) branch, or a manifold without ``transport``, uses the pole
    ladder through the branch's own midpoint.
    """
    tr = _manifold_transport(M)
    if tr is None:
        return _pole_ladder(M, a, b, m, x)
    out = np.asarray(tr(a, b, x), dtype=float)
    if np.any(continued):
        lad = _pole_ladder(M, a, b, m, x)
        out = np.where(_expand(continued, M.point_ndim), lad, out)
    return out


# ------------------------------------------------------------------------- chain
def _chain(M, q, t):
    """Edges of the chain of references, with branch continuation.

    Returns ``e`` (edges in T_{q_i}), ``m`` (midpoints), ``ebar`` (reverse edges in
    T_{q_{i+1}}), ``cont`` (where a continued branch was chosen) and the
    principal edge norms relative to the injectivity radius (for warnings).
    """
    k = M.point_ndim
    n = len(q) - 1
    h = np.diff(t)
    e = np.array(M.log(q[:-1], q[1:]), dtype=float)          # principal logs
    inj = np.asarray(M.injectivity_radius(q[:-1]), dtype=float)
    ne = np.asarray(M.norm(q[:-1], e))
    ratio = ne / inj
    m = M.exp(q[:-1], 0.5 * e)
    cont = np.zeros(e.shape[: e.ndim - k], dtype=bool)
    no = np.zeros(cont.shape[1:], dtype=bool)
    ebar = np.empty_like(e)
    ebar[0] = -_transport(M, q[0], q[1], m[0], e[0], no)
    finite = np.isfinite(inj)
    for i in range(1, n):
        if np.any(finite[i]):
            # The other way round the closed geodesic through the principal
            # direction (period 2 r on spheres and SO(n): exact there).
            ok = finite[i] & (ne[i] > 0)
            per = np.where(ok, 2.0 * inj[i], 0.0)
            scale = 1.0 - per / np.where(ok, ne[i], 1.0)
            alt = _expand(scale, k) * e[i]
            na = np.abs(per - ne[i])
            reach = np.asarray(M.dist(M.exp(q[i], alt), q[i + 1]))
            prev = -ebar[i - 1] / h[i - 1]                     # velocity of the last edge
            acc_p = np.asarray(M.norm(q[i], e[i] / h[i] - prev))
            acc_a = np.asarray(M.norm(q[i], alt / h[i] - prev))
            use = ok & (reach <= REACH_RTOL * na) & (acc_a < acc_p)
            if np.any(use):
                cont[i] = use
                ue = _expand(use, k)
                e[i] = np.where(ue, alt, e[i])
                m[i] = np.where(ue, M.exp(q[i], 0.5 * e[i]), m[i])
        ebar[i] = -_transport(M, q[i], q[i + 1], m[i], e[i], cont[i])
    return e, m, ebar, cont, ratio


