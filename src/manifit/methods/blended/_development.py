r"""The developed lift of the unrolled spline: one Euclidean smoothing spline of
the data developed along the chain of references, O(n) per pass at every ``lam``.

Carry an orthonormal frame :math:`F_i` of :math:`T_{q_i}\mathcal M` along the
chain with the transport of the pairwise sweep, :math:`F_{i+1} =
\mathrm{PT}_{i \to i+1} F_i`.  In frame coordinates every transport of the
sweep is the identity, so the datum :math:`d_k` unrolled into
:math:`T_{q_i}` (:func:`manifit.fit_unrolled`, Notes) has coordinates

.. math::

    V_{ik} = D_k - P_i, \qquad P_i = \sum_{m < i} F_m^T e_m, \qquad
    D_k = P_k + F_k^T \log_{q_k} d_k ,

both for :math:`k > i` (the sweep adds the edges :math:`e_i, \dots, e_{k-1}`)
and :math:`k < i` (it adds the reverse edges :math:`\bar e_m =
-\mathrm{PT}_{m \to m+1} e_m`, whose coordinates are :math:`-F_m^T e_m`).
:math:`P` are the *developed references* and :math:`D` the *developed data*.
The rows of the weight matrix sum to one, so the tangent controls at
:math:`q_i` are

.. math::

    T_i = F_i \big( (X)_{\mathrm{rows}(i)} - P_i \big), \qquad X = W D ,

one Euclidean smoothing spline of the developed data (the banded solve of
:class:`manifit.engine.SplineFactor`, any ``lam`` in ``[0, inf]``, the batch in
the same solve) instead of :math:`n(n+1)` transports.  This equality holds
whenever the transports are linear isometries and the transport back along an
edge inverts the one forward: exactly on symmetric spaces (spheres, SO(n),
SPD with the affine or log-Euclidean metric, Grassmann, hyperbolic spaces and
their products), where the pole ladder is parallel transport.

The frames are built per reference point by ``M.tangent_basis`` (closed forms
on Euclidean spaces, spheres and SO(n); otherwise ``M.random_tangent`` vectors
orthonormalised with ``M.inner``), and the transported frame is recovered from
them by the prefix product of the ``dim x dim`` matrices
:math:`A_i = G_{i+1}^T \mathrm{PT}_{i \to i+1} G_i` (:func:`_prefix_products`,
blocked, O(n dim^3)), so that no step loops over the chain.  Cost per pass: the
chain (n log, 2n exp, n transports), n+1 datum logs, ``n dim`` transports of the
frame vectors and the banded solve; memory O(n dim^2 + n dim * ambient).

On ``SO(3)`` and ``Sphere(n)`` (exact types, kernels on) the chain, the
transported frames and the developed data come from one compiled sweep along the
chain (:func:`compiled_develop`, :mod:`manifit.kernels._develop`; on SO(3) the
frames are 3 x 3 rotations of body vectors, transported by :math:`R(-x/2)`), and
the tangent controls from one compiled loop (:func:`compiled_lift`).

Manifolds of dimension above :data:`FRAME_MAX_DIM`, and user manifolds without
``random_tangent``, use :func:`transported_lift` instead: the same spline solved
in the Reinsch form with every unknown in its own tangent space and the banded
Cholesky substitutions carried along the chain by transport (O(n) transports,
no frames, one Python step per knot).
"""

from __future__ import annotations

import numpy as np

from ... import kernels as _kernels
from ._chain import _chain, _transport

__all__ = []

#: Manifolds up to this dimension use transported frames (the developed lift);
#: above it the banded solve carried by transport (:func:`transported_lift`).
FRAME_MAX_DIM = 32


# ------------------------------------------------------------------------ frames
def frame_dim(M):
    """The frame size used for `M` (``M.basis_dim`` up to :data:`FRAME_MAX_DIM`), or
    None where :func:`transported_lift` is used."""
    d = M.basis_dim
    return d if d is not None and 1 <= d <= FRAME_MAX_DIM else None


def _coords(M, p, F, v):
    """Coordinates ``<F_j, v>_p``; F (d, *b, *ps), v (*b, *ps) -> (*b, d)."""
    return np.moveaxis(np.asarray(M.inner(p, F, v)), 0, -1)


def _prefix_products(A):
    """``C_0 = I``, ``C_{i+1} = A_i C_i`` for A of shape (n, *b, d, d): blocked
    (about 2 sqrt(n) vectorised steps, O(n d^3) work); shape (n+1, *b, d, d)."""
    n = len(A)
    d = A.shape[-1]
    eye = np.broadcast_to(np.eye(d), A.shape[1:])
    if n == 0:
        return eye[None].copy()
    b = max(1, int(np.sqrt(n)))
    nb = -(-n // b)
    pad = np.concatenate([A, np.broadcast_to(eye, (nb * b - n,) + A.shape[1:])])
    Ab = pad.reshape((nb, b) + A.shape[1:])
    Pb = np.empty_like(Ab)
    Pb[:, 0] = Ab[:, 0]
    for j in range(1, b):
        Pb[:, j] = Ab[:, j] @ Pb[:, j - 1]
    Cb = np.empty((nb,) + A.shape[1:])
    Cb[0] = eye
    for k in range(1, nb):
        Cb[k] = Pb[k - 1, -1] @ Cb[k - 1]
    out = (Pb @ Cb[:, None]).reshape((nb * b,) + A.shape[1:])[:n]
    return np.concatenate([eye[None], out])


# ---------------------------------------------------------------- developed lift
def develop(M, q, diag, chain, d):
    """Frames and developed data of one pass.

    Returns ``(G, C, P, D)``: per-point frames G (d, n+1, *b, *ps), the
    transported frame ``F_i = G_i C_i`` (C of shape (n+1, *b, d, d)), the
    developed references P and data D, shape (n+1, *b, d).
    """
    e, m, _, cont, _ = chain
    G = M.tangent_basis(q, d)
    n = len(q) - 1
    Gt = _transport(M, q[:-1], q[1:], m, G[:, :-1], cont)              # PT_i G_i, (d, n, ...)
    A = np.stack([np.asarray(M.inner(q[1:], G[j, 1:], Gt)) for j in range(d)])  # (j, l, n, *b)
    A = np.moveaxis(A, (0, 1), (-2, -1))                                # (n, *b, d, d)
    C = _prefix_products(A)
    ge = _coords(M, q[:-1], G[:, :-1], e)                              # (n, *b, d)
    gd = _coords(M, q, G, diag)
    eps = np.einsum("...jl,...j->...l", C[:-1], ge)                    # F_i^T e_i
    P = np.zeros((n + 1,) + eps.shape[1:])
    np.cumsum(eps, axis=0, out=P[1:])
    D = P + np.einsum("...jl,...j->...l", C, gd)
    return G, C, P, D


def develop_along(M, t, y):
    """The data developed along their own chain, shape (n+1, *batch, d), or None
    where the manifold has no frames (:func:`frame_dim`)."""
    d = frame_dim(M)
    if d is None:
        return None
    k = compiled_kind(M)
    if k is not None:
        return compiled_develop(k, M, t, y, y)[2]
    return develop(M, y, np.zeros_like(y), _chain(M, y, t), d)[3]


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
    Gf = G.reshape(G.shape[:G.ndim - len(ps)] + (-1,))                 # (d, n+1, *b, A)
    T = np.einsum("ji...a,ir...j->ir...a", Gf, coef)
    return T.reshape(T.shape[:-1] + tuple(ps)), D, P


# ------------------------------------------------------------- compiled kernels
def compiled_kind(M):
    """"so3" or "sphere" where the compiled developed lift
    (:mod:`manifit.kernels._develop`) applies to `M` (exact type), else None."""
    k = _kernels.kind(M)
    return k if k in ("so3", "sphere") and _kernels.develop_kernels() is not None else None


def compiled_develop(k, M, t, q, y):
    """The chain, frames and developed data by the compiled kernel of kind `k`.

    Returns ``(frames, P, D, cont, ratio, dratio)``: the frames in the kernel's
    own form (body rotations on SO(3), ambient vectors on spheres), the developed
    references and data (n+1, *batch, d), the continued edges and principal edge
    ratios (n, *batch) and the datum-log ratios (n+1, *batch), as
    :func:`develop` with :func:`~._chain._chain` (the frames at ``q_0`` are
    ``M.tangent_basis``, so P and D agree with it to rounding).
    """
    mod = _kernels.develop_kernels()
    ps = tuple(M.point_shape)
    n1 = len(q)
    batch = q.shape[1:q.ndim - len(ps)]
    B, A = int(np.prod(batch)), int(np.prod(ps))
    qf = np.ascontiguousarray(q, dtype=float).reshape(n1, B, A)
    yf = np.ascontiguousarray(y, dtype=float).reshape(n1, B, A)
    h = np.ascontiguousarray(np.diff(t), dtype=float)
    d = 3 if k == "so3" else A - 1
    P = np.empty((n1, B, d))
    D = np.empty((n1, B, d))
    cont = np.zeros((n1 - 1, B), dtype=bool)
    ratio = np.empty((n1 - 1, B))
    dratio = np.empty((n1, B))
    if k == "so3":
        frames = np.empty((n1, B, 9))
        mod.so3_develop(qf, yf, h, P, D, frames, cont, ratio, dratio)
    else:
        F0 = np.ascontiguousarray(np.moveaxis(M.tangent_basis(qf[0]), 0, 1))   # (B, d, A)
        frames = np.empty((n1, B, d, A))
        mod.sphere_develop(qf, yf, h, F0, P, D, frames, cont, ratio, dratio)
    return (frames, P.reshape((n1,) + batch + (d,)), D.reshape((n1,) + batch + (d,)),
            cont.reshape((n1 - 1,) + batch), ratio.reshape((n1 - 1,) + batch),
            dratio.reshape((n1,) + batch))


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
    k = M.point_ndim
    n = len(q) - 1
    h = np.diff(t)
    tail = diag.shape[1:]
    ex = (1,) * len(tail)

    def back(j, x):          # from q_{j+1} to q_j (j an int or an index array)
        return _transport(M, q[j + 1], q[j], m[j], x, cont[j])

    def fwd(j, x):           # from q_j to q_{j+1}
        return _transport(M, q[j], q[j + 1], m[j], x, cont[j])

    U_ = diag.copy()                                            # g_j - P_j at q_j
    Gam = np.zeros_like(diag)                                   # gamma_j at q_j
    if n >= 2:
        j = np.arange(n)
        vr = e + back(j, diag[1:])                              # V[j, j+1], j = 0..n-1
        vl = ebar + fwd(j, diag[:-1])                           # V[j+1, j], j = 0..n-1
        hl, hr = h[:-1].reshape((-1,) + ex), h[1:].reshape((-1,) + ex)
        b = (vl[:-1] - diag[1:-1]) / hl + (vr[1:] - diag[1:-1]) / hr   # (Q^T D)_j, j = 1..n-1
        Ub, kg, kgam = factor.reinsch_factor()
        N = n - 1
        y = np.empty_like(b)
        p1 = p2 = None                                          # y_{a-1}, y_{a-2} at node a
        for a in range(N):                                      # node a + 1
            acc = b[a].copy()
            if a >= 1:
                moved = fwd(a, np.stack([p1, p2]) if p2 is not None else p1[None])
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
                moved = back(a + 1, np.stack([p1, p2]) if p2 is not None else p1[None])
                acc -= Ub[1, a + 1] * moved[0]
                if a <= N - 3:
                    acc -= Ub[0, a + 2] * moved[1]
                p2 = moved[0]
            z[a] = acc / Ub[2, a]
            p1 = z[a]
        Z = np.zeros_like(diag)
        Z[1:-1] = z
        zr = back(j, Z[1:])                                     # Z_{j+1} at q_j
        zl = fwd(j, Z[:-1])                                     # Z_j at q_{j+1}
        inv = (1.0 / h).reshape((-1,) + ex)
        QZ = np.zeros_like(diag)
        QZ[:-1] += zr * inv
        QZ[1:] += zl * inv
        QZ[1:-1] -= (inv[:-1] + inv[1:]) * Z[1:-1]
        U_ = diag - kg * factor.d.reshape((-1,) + ex) * QZ
        Gam = kgam * Z
    # Knots i-2 .. i+2 seen from q_i: offsets -2..2 in slots 0..4.
    Gk = np.zeros((5,) + diag.shape)
    Gm = np.zeros((5,) + diag.shape)
    Gk[2], Gm[2] = U_, Gam
    j = np.arange(n)
    r1 = back(j, np.stack([U_[1:], Gam[1:]]))
    Gk[3, :-1], Gm[3, :-1] = e + r1[0], r1[1]
    l1 = fwd(j, np.stack([U_[:-1], Gam[:-1]]))
    Gk[1, 1:], Gm[1, 1:] = ebar + l1[0], l1[1]
    if n >= 2:
        j2 = np.arange(n - 1)
        r2 = back(j2, np.stack([Gk[3, 1:-1], Gm[3, 1:-1]]))
        Gk[4, :-2], Gm[4, :-2] = e[:-1] + r2[0], r2[1]
        l2 = fwd(j2 + 1, np.stack([Gk[1, 1:-1], Gm[1, 1:-1]]))
        Gk[0, 2:], Gm[0, 2:] = ebar[1:] + l2[0], l2[1]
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
    del k
    return T
