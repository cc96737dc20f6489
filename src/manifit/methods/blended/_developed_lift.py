r"""The developed lift of the unrolled spline: one Euclidean smoothing spline of
the data developed along the chain of references, O(n) per pass at every ``lam``.

With the developed references :math:`P` and data :math:`D` of
:mod:`manifit.methods._development` (the datum :math:`d_k` unrolled into
:math:`T_{q_i}` by the pairwise sweep of :func:`manifit.fit_unrolled`, Notes, has
the frame coordinates :math:`D_k - P_i`), and the rows of the weight matrix
summing to one, the tangent controls at :math:`q_i` are

.. math::

    T_i = F_i \big( (X)_{\mathrm{rows}(i)} - P_i \big), \qquad X = W D ,

one Euclidean smoothing spline of the developed data (the banded solve of
:class:`manifit.engine.SplineFactor`, any ``lam`` in ``[0, inf]``, the batch in
the same solve) instead of :math:`n(n+1)` transports (:func:`developed_lift`;
:func:`compiled_lift` on ``SO(3)`` and ``Sphere(n)`` with the kernels on).

Manifolds without frames (dimension above
:data:`~manifit.methods._development.FRAME_MAX_DIM`, user manifolds without
``random_tangent``) use :func:`transported_lift` instead: the same spline solved
in the Reinsch form with every unknown in its own tangent space and the banded
Cholesky substitutions carried along the chain by transport (O(n) transports,
no frames, one Python step per knot).
"""

from __future__ import annotations

import numpy as np

from ... import kernels as _kernels
from .._chain import transport
from .._development import compiled_develop, develop

__all__: list[str] = []


def developed_lift(M, t, q, diag, factor, rows, valid, chain, d):
    """Tangent controls ``T[i] = F_i (X[rows(i)] - P_i)`` with ``X = W D``;
    shape (n+1, 6, *batch, *ps).  Also returns ``D`` and ``P``.  `diag` are the
    datum logs ``log_{q_i} d_i``."""
    G, C, P, D = develop(M, q, diag, chain, d)
    n1 = len(q)
    X = factor.controls(D.reshape(n1, -1)).reshape((2 * n1,) + D.shape[1:])
    Xs = X[np.clip(rows, 0, 2 * n1 - 1)] - P[:, None]                  # (n+1, 6, *b, d)
    Xs = np.where(valid.reshape(valid.shape + (1,) * (Xs.ndim - 2)), Xs, 0.0)
    coef = np.einsum("i...jl,ir...l->ir...j", C, Xs)                   # C_i c
    ps = M.point_shape
    Gf = G.reshape(G.shape[:G.ndim - len(ps)] + (int(np.prod(ps)),))  # (d, n+1, *b, A)
    T = np.einsum("ji...a,ir...j->ir...a", Gf, coef)
    return T.reshape(T.shape[:-1] + tuple(ps)), D, P



def compiled_lift(k, M, t, q, y, factor, rows, valid):
    """Tangent controls (n+1, 6, *batch, *ps) of the developed lift by the compiled
    kernels (:func:`developed_lift`'s result), with ``cont``, ``ratio`` and
    ``dratio`` of :func:`compiled_develop`."""
    frames, P, D, cont, ratio, dratio = compiled_develop(k, M, t, q, y)
    mod = _kernels.develop_kernels()
    ps = tuple(M.point_shape)
    n1, d = len(q), D.shape[-1]
    batch = D.shape[1:-1]
    B, A = int(np.prod(batch)), int(np.prod(ps))
    X = factor.controls(D.reshape(n1, -1)).reshape(2 * n1, B, d)
    X = np.ascontiguousarray(X, dtype=float)
    Pf = P.reshape(n1, B, d)
    rows = np.ascontiguousarray(rows, dtype=np.int64)
    valid = np.ascontiguousarray(valid, dtype=np.bool_)
    T = np.empty((n1, 6, B, A))
    if k == "so3":
        qf = np.ascontiguousarray(q, dtype=float).reshape(n1, B, A)
        mod.so3_controls(qf, frames, Pf, X, rows, valid, T)
    else:
        mod.sphere_controls(frames, Pf, X, rows, valid, T)
    return T.reshape((n1, 6) + batch + ps), cont, ratio, dratio


# ------------------------------------------------------- transported banded solve
def transported_lift(M, t, q, diag, factor, chain):
    r"""The tangent controls of the developed lift without frames: the spline of
    the developed data solved in the Reinsch form with every unknown in its own
    tangent space, the banded substitutions carried along the chain by transport.

    In frame coordinates (see the module notes) the knot values ``g`` and second
    derivatives ``gamma`` of the spline of ``D`` are
    :math:`z = A^{-1} Q^T D`, :math:`\gamma = k_\gamma z`,
    :math:`g - P = \delta - k_g W^{-1} Q z` (:meth:`SplineFactor.reinsch_factor`;
    ``A`` pentadiagonal, factored as :math:`U^T U`).  :math:`Q^T D` is a second
    difference, translation invariant, so its entry at :math:`t_j` is formed in
    :math:`T_{q_j}` from the unrolled neighbours
    :math:`V_{j,j\pm1}`; the two triangular substitutions combine each unknown
    with its two predecessors, transported one edge at a time; :math:`Qz` and the
    knots ``j = i-2 .. i+2`` needed by the six control rows at :math:`q_i` come
    from neighbours by one or two transports.  O(n) transports and one Python
    step per knot in each substitution (the path for large dimensions, where the
    step's own cost dominates).  Returns (n+1, 6, *batch, *ps).
    """
    e, m, ebar, cont, _ = chain
    along = _Along(M, q, m, cont)
    n = len(q) - 1
    U_, Gam = diag.copy(), np.zeros_like(diag)      # g_j - P_j and gamma_j at q_j
    if n >= 2:
        U_, Gam = _reinsch(along, t, diag, factor, e, ebar)
    Gk, Gm = _neighbours(along, e, ebar, U_, Gam)
    return _control_rows(np.diff(t), Gk, Gm)


class _Along:
    """Transport along the edges of the chain: `back` from q_{j+1} to q_j, `fwd` from
    q_j to q_{j+1} (j an int or an index array)."""

    def __init__(self, M, q, m, cont):
        self.M, self.q, self.m, self.cont = M, q, m, cont

    def back(self, j, x):
        return transport(self.M, self.q[j + 1], self.q[j], self.m[j], x, self.cont[j])

    def fwd(self, j, x):
        return transport(self.M, self.q[j], self.q[j + 1], self.m[j], x, self.cont[j])


def _reinsch(along, t, diag, factor, e, ebar):
    """Knot values less the developed references, ``g_j - P_j``, and second
    derivatives ``gamma_j``, each at its own q_j (n >= 2)."""
    n = len(t) - 1
    h = np.diff(t)
    ex = (1,) * (diag.ndim - 1)
    j = np.arange(n)
    vr = e + along.back(j, diag[1:])                        # V[j, j+1], j = 0..n-1
    vl = ebar + along.fwd(j, diag[:-1])                     # V[j+1, j], j = 0..n-1
    hl, hr = h[:-1].reshape((-1,) + ex), h[1:].reshape((-1,) + ex)
    b = (vl[:-1] - diag[1:-1]) / hl + (vr[1:] - diag[1:-1]) / hr   # (Q^T D)_j, j = 1..n-1
    Ub, kg, kgam = factor.reinsch_factor()
    Z = np.zeros_like(diag)
    Z[1:-1] = _substitute(along, b, Ub)
    zr = along.back(j, Z[1:])                               # Z_{j+1} at q_j
    zl = along.fwd(j, Z[:-1])                               # Z_j at q_{j+1}
    inv = (1.0 / h).reshape((-1,) + ex)
    QZ = np.zeros_like(diag)
    QZ[:-1] += zr * inv
    QZ[1:] += zl * inv
    QZ[1:-1] -= (inv[:-1] + inv[1:]) * Z[1:-1]
    return diag - kg * factor.d.reshape((-1,) + ex) * QZ, kgam * Z


def _substitute(along, b, Ub):
    """``z = A^{-1} b`` for ``A = U^T U`` (banded ``Ub``): the two triangular
    substitutions, each unknown combined with its two predecessors transported one
    edge at a time (one Python step per knot)."""
    N = len(b)
    y = np.empty_like(b)
    p1 = p2 = None                                          # y_{a-1}, y_{a-2} at node a
    for a in range(N):                                      # node a + 1
        acc = b[a].copy()
        if a >= 1:
            moved = along.fwd(a, np.stack([p1, p2]) if p2 is not None else p1[None])
            acc -= Ub[1, a] * moved[0]
            if a >= 2:
                acc -= Ub[0, a] * moved[1]
            p2 = moved[0]
        y[a] = acc / Ub[2, a]
        p1 = y[a]
    z = np.empty_like(b)
    p1 = p2 = None                                          # z_{a+1}, z_{a+2} at node a + 2
    for a in range(N - 1, -1, -1):
        acc = y[a].copy()
        if a <= N - 2:
            moved = along.back(a + 1, np.stack([p1, p2]) if p2 is not None else p1[None])
            acc -= Ub[1, a + 1] * moved[0]
            if a <= N - 3:
                acc -= Ub[0, a + 2] * moved[1]
            p2 = moved[0]
        z[a] = acc / Ub[2, a]
        p1 = z[a]
    return z


def _neighbours(along, e, ebar, U_, Gam):
    """The knots i-2 .. i+2 seen from q_i (offsets -2..2 in slots 0..4): values
    ``Gk`` and second derivatives ``Gm``, shape (5, n+1, ...)."""
    n = len(U_) - 1
    Gk = np.zeros((5,) + U_.shape)
    Gm = np.zeros((5,) + U_.shape)
    Gk[2], Gm[2] = U_, Gam
    j = np.arange(n)
    r1 = along.back(j, np.stack([U_[1:], Gam[1:]]))
    Gk[3, :-1], Gm[3, :-1] = e + r1[0], r1[1]
    l1 = along.fwd(j, np.stack([U_[:-1], Gam[:-1]]))
    Gk[1, 1:], Gm[1, 1:] = ebar + l1[0], l1[1]
    if n >= 2:
        j2 = np.arange(n - 1)
        r2 = along.back(j2, np.stack([Gk[3, 1:-1], Gm[3, 1:-1]]))
        Gk[4, :-2], Gm[4, :-2] = e[:-1] + r2[0], r2[1]
        l2 = along.fwd(j2 + 1, np.stack([Gk[1, 1:-1], Gm[1, 1:-1]]))
        Gk[0, 2:], Gm[0, 2:] = ebar[1:] + l2[0], l2[1]
    return Gk, Gm


def _control_rows(h, Gk, Gm):
    """The six control rows 2i-2 .. 2i+3 at each q_i from the knots around it:
    shape (n+1, 6, ...)."""
    n = len(h)
    tail = Gk.shape[2:]
    ex = (1,) * len(tail)
    i = np.arange(n + 1)
    T = np.zeros((n + 1, 6) + tail)
    for r in range(6):
        R = 2 * i - 2 + r
        ok = (R >= 0) & (R <= 2 * n + 1)
        Rc = np.clip(R, 0, 2 * n + 1)
        even = Rc % 2 == 0
        jj = np.where(even, Rc // 2, (Rc - 1) // 2)
        jo = np.where(even, jj - 1, jj + 1)
        hh = h[np.clip(np.where(even, jj - 1, jj), 0, n - 1)].reshape((-1,) + ex)
        a = np.clip(jj - i + 2, 0, 4)
        bo = np.clip(jo - i + 2, 0, 4)
        gj, go, cj, co = Gk[a, i], Gk[bo, i], Gm[a, i], Gm[bo, i]
        val = (2.0 * gj + go) / 3.0 - hh ** 2 * (2.0 * cj + co) / 18.0
        end = ((Rc == 0) | (Rc == 2 * n + 1)).reshape((-1,) + ex)
        val = np.where(end, gj, val)
        T[:, r] = np.where(ok.reshape((-1,) + ex), val, 0.0)
    return T
