r"""The pairwise sweep of the unrolled lift: every datum carried to every
reference point by ``n (n + 1)`` transports, O(n^2) per pass.

Kept as the reference implementation of :func:`manifit.fit_unrolled`'s lift
(``_lift="pairwise"``, used by the tests); the fitting path is the developed lift
of :mod:`._developed_lift`, equal to it in exact arithmetic where the transports are
linear isometries inverse to each other (symmetric spaces).  Also here, for the
tests, the edge-by-edge chain with branch continuation that
:func:`manifit.methods._chain.chain` vectorises.
"""

from __future__ import annotations

import numpy as np

from .._chain import REACH_RTOL, _expand, transport

__all__ = []


def pairwise_lift(M, t, q, y, wsel, chain):
    """Tangent control vectors ``T[i] = wsel[i] @ V[i]`` of the data developed
    into T_{q_i} along the chain; shape (n+1, 6, *batch, *ps)."""
    n = len(q) - 1
    e, m, ebar, cont, _ = chain
    diag = M.log(q, y)                                         # V[k, k]
    T = np.einsum("ir,i...->ir...", wsel[np.arange(n + 1), :, np.arange(n + 1)], diag)
    # Backward sweep: V[i, k] = e_i + PT_{i+1 -> i}(V[i+1, k]) for k > i.
    V = None
    for i in range(n - 1, -1, -1):
        src = diag[i + 1][None] if V is None else np.concatenate([diag[i + 1][None], V])
        V = e[i] + transport(M, q[i + 1], q[i], m[i], src, cont[i])
        T[i] += np.tensordot(wsel[i][:, i + 1:], V, axes=(1, 0))
    # Forward sweep: V[i, k] = ebar_{i-1} + PT_{i-1 -> i}(V[i-1, k]) for k < i.
    V = None
    for i in range(1, n + 1):
        src = diag[i - 1][None] if V is None else np.concatenate([V, diag[i - 1][None]])
        V = ebar[i - 1] + transport(M, q[i - 1], q[i], m[i - 1], src, cont[i - 1])
        T[i] += np.tensordot(wsel[i][:, :i], V, axes=(1, 0))
    return T


def chain_loop(M, q, t):
    """The chain of :func:`manifit.methods._chain.chain`, edge by edge (reference)."""
    k = M.point_ndim
    n = len(q) - 1
    h = np.diff(t)
    e = np.array(M.log(q[:-1], q[1:]), dtype=float)
    inj = np.asarray(M.injectivity_radius(q[:-1]), dtype=float)
    ne = np.asarray(M.norm(q[:-1], e))
    ratio = np.asarray(M.cut_locus_ratio(q[:-1], e), dtype=float)
    m = M.exp(q[:-1], 0.5 * e)
    cont = np.zeros(e.shape[: e.ndim - k], dtype=bool)
    no = np.zeros(cont.shape[1:], dtype=bool)
    ebar = np.empty_like(e)
    ebar[0] = -transport(M, q[0], q[1], m[0], e[0], no)
    finite = np.isfinite(inj)
    for i in range(1, n):
        if np.any(finite[i]):
            ok = finite[i] & (ne[i] > 0)
            per = np.where(ok, 2.0 * inj[i], 0.0)
            scale = 1.0 - per / np.where(ok, ne[i], 1.0)
            alt = _expand(scale, k) * e[i]
            na = np.abs(per - ne[i])
            reach = np.asarray(M.dist(M.exp(q[i], alt), q[i + 1]))
            prev = -ebar[i - 1] / h[i - 1]
            acc_p = np.asarray(M.norm(q[i], e[i] / h[i] - prev))
            acc_a = np.asarray(M.norm(q[i], alt / h[i] - prev))
            use = ok & (reach <= REACH_RTOL * na) & (acc_a < acc_p)
            if np.any(use):
                cont[i] = use
                ue = _expand(use, k)
                e[i] = np.where(ue, alt, e[i])
                m[i] = np.where(ue, M.exp(q[i], 0.5 * e[i]), m[i])
        ebar[i] = -transport(M, q[i], q[i + 1], m[i], e[i], cont[i])
    return e, m, ebar, cont, ratio
