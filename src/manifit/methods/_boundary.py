r"""End conditions (``bc_type``) on manifolds: what every method shares.

The Euclidean engine gives the spline with SciPy's end conditions as the natural
spline plus a rank-:math:`m` correction of its weights,
:math:`X = (W + C A^T) y + B\,(v_0, v_1)` (:class:`manifit.engine.BoundaryFactor`).
A method that lifts the data into a tangent space :math:`T_p\mathcal M` applies
those weights to :math:`\log_p(y_j)` — the correction's rows sum to zero, like
the natural weights' rows sum to one — and the end velocities
:math:`v_0 \in T_{y_0}\mathcal M`, :math:`v_n \in T_{y_n}\mathcal M` enter as the
velocities of the lifted data curve, :math:`d(\log_p)_{y_0}[v_0]` (the
differential of the logarithm: the manifold's closed forms, ``M.jacobi()``, a fourth-order
difference elsewhere).  In every tangent space the spline then meets the
condition: zero or given end velocities ("clamped"), a continuous third
derivative at ``t[1]`` and ``t[-2]`` ("not-a-knot"), or equal values, velocities
and second derivatives at both ends ("periodic").

This module holds the pieces that do not depend on the method: the refusal
message of methods that cannot honour a condition, the lifted end velocities
and their transport along a chain of references (``"unrolled"``).
"""

from __future__ import annotations

import numpy as np

from ..engine import BoundaryFactor

__all__: list[str] = []


def refuse(bc, method, why, allowed="'natural'"):
    """``ValueError`` naming `method` if `bc` is not None (natural ends)."""
    if bc is not None:
        raise ValueError(f"`bc_type` must be {allowed} for method={method!r} ({why}); got "
                         f"bc_type = {bc.spelling!r}.")


def boundary_factor(t, w, lam, bc, factor=None):
    """The engine's :class:`~manifit.engine.BoundaryFactor` of `bc` (with the
    natural `factor` where the caller has one)."""
    return BoundaryFactor(t, w, lam, bc.kinds, factor)


def flat_ends(bc, F):
    """The end values of `bc` as a (2, F) array of flattened columns (zeros where
    none), or None where no end carries a value."""
    if not bc.has_values:
        return None
    out = np.zeros((2, F))
    for e, v in enumerate(bc.values):
        if v is not None:
            out[e] = np.asarray(v, dtype=float).reshape(-1)
    return out


def dlog(M, p, q, v):
    r"""``d(log_p)_q[v]``: the velocity in :math:`T_p\mathcal M` of the lifted curve
    :math:`\log_p(c(s))` where :math:`c(0) = q`, :math:`c'(0) = v`.

    `p` broadcasts against `q` and `v` (one leading axis more is fine).  Closed
    form where the manifold declares one (``M.jacobi()``);
    otherwise the fourth-order central difference of ``log_p(exp_q(s v))`` with
    ``|s v| = 1e-3`` (about 1e-12 relative).
    """
    J = M.jacobi()
    p, q, v = (np.asarray(a, dtype=float) for a in (p, q, v))
    if J is not None:
        shape = np.broadcast_shapes(p.shape, q.shape)
        dq = np.broadcast_to(v, shape)[None]
        return np.asarray(J.log_jvp(np.broadcast_to(p, shape), np.broadcast_to(q, shape),
                                    None, dq)[1])[0]
    size = float(np.max(np.abs(v)))
    if size == 0.0:
        return np.zeros(np.broadcast_shapes(p.shape, q.shape))
    d = 1e-3 / size

    def f(s):
        return np.asarray(M.log(p, M.exp(q, s * v)))

    return (f(-2 * d) - 8.0 * f(-d) + 8.0 * f(d) - f(2 * d)) / (12.0 * d)


def lifted_ends(M, ref, y, bc):
    """The end velocities of `bc` lifted into the tangent space at `ref`
    (:func:`dlog`): a list of two arrays of ``ref``'s shape, or None per end."""
    out = []
    for e, v in enumerate(bc.values):
        out.append(None if v is None else dlog(M, ref, y[0 if e == 0 else -1], v))
    return out


def transported_ends(M, t, q, rows, valid, bfac, bc, chain):
    """The end-velocity terms of the unrolled lift: ``B[rows(i), e]`` times the
    end velocity ``v_e`` carried along the chain of references to ``q_i`` (the
    transports of the development, in which the frames' coordinates of a vector
    do not change); shape (n+1, r, *batch, *ps)."""
    from ._chain import transport

    B = bfac.end_controls()
    Br = B[np.clip(rows, 0, None)] * valid[..., None]                # (n+1, r, 2)
    n = len(q) - 1
    _, mid, _, cont, _ = chain
    out = np.zeros((n + 1, rows.shape[1]) + q.shape[1:])
    ex = (1,) * (q.ndim - 1)
    for e, v in enumerate(bc.values):
        if v is None:
            continue
        big = np.abs(Br[:, :, e]).max(axis=1)
        need = np.flatnonzero(big > 1e-17 * max(float(big.max()), 1e-300))
        x = np.asarray(v, dtype=float)
        if e == 0:
            order = range(0, int(need.max()) + 1)
        else:
            order = range(n, int(need.min()) - 1, -1)
        prev = None
        for i in order:
            if prev is not None:
                j = min(i, prev)
                a, b = (q[j], q[j + 1]) if e == 0 else (q[j + 1], q[j])
                x = transport(M, a, b, mid[j], x, cont[j])
            out[i] += Br[i, :, e].reshape((-1,) + ex) * x
            prev = i
    return out
