r"""The data developed along a chain of references into one Euclidean space.

Carry an orthonormal frame :math:`F_i` of :math:`T_{q_i}\mathcal M` along the
chain (:mod:`manifit.methods._chain`) with its transport, :math:`F_{i+1} =
\mathrm{PT}_{i \to i+1} F_i`.  In frame coordinates every transport along the
chain is the identity, so the datum :math:`d_k` carried into :math:`T_{q_i}`
has coordinates

.. math::

    V_{ik} = D_k - P_i, \qquad P_i = \sum_{m < i} F_m^T e_m, \qquad
    D_k = P_k + F_k^T \log_{q_k} d_k ,

both for :math:`k > i` (adding the edges :math:`e_i, \dots, e_{k-1}`) and
:math:`k < i` (adding the reverse edges :math:`\bar e_m = -\mathrm{PT}_{m \to
m+1} e_m`, whose coordinates are :math:`-F_m^T e_m`).  :math:`P` are the
*developed references* and :math:`D` the *developed data*: the unrolled spline
fits one Euclidean spline to them (:mod:`manifit.methods.blended._developed_lift`),
and ``lam=None`` scores its criteria on them (:mod:`manifit.selection._developed`);
the cut-locus check of the direct lifts compares branches with them
(:class:`manifit.methods._lift.CutLocusCheck`).  The equality with the
transports edge by edge holds whenever they are linear isometries and the
transport back along an edge inverts the one forward: exactly on symmetric
spaces (spheres, SO(n), SPD with the affine or log-Euclidean metric,
Grassmann, hyperbolic spaces and their products), where the pole ladder is
parallel transport.

The frames are built per reference point by ``M.tangent_basis`` (closed forms
on Euclidean spaces, spheres and SO(n); otherwise ``M.random_tangent`` vectors
orthonormalised with ``M.inner``), and the transported frame is recovered from
them by the prefix product of the ``dim x dim`` matrices
:math:`A_i = G_{i+1}^T \mathrm{PT}_{i \to i+1} G_i` (:func:`_prefix_products`,
blocked, O(n dim^3)), so that no step loops over the chain.  Cost: the chain
(n log, 2n exp, n transports), n+1 datum logs and ``n dim`` transports of the
frame vectors; memory O(n dim^2 + n dim * ambient).  Manifolds of dimension
above :data:`FRAME_MAX_DIM`, and user manifolds without ``random_tangent``, have
no frames (:func:`frame_dim` is None).

On ``SO(3)`` and ``Sphere(n)`` (exact types, kernels on) the chain, the
transported frames and the developed data come from one compiled sweep along the
chain (:func:`compiled_develop`, :mod:`manifit.kernels._develop`; on SO(3) the
frames are 3 x 3 rotations of body vectors, transported by :math:`R(-x/2)`).
"""

from __future__ import annotations

import numpy as np

from .. import kernels as _kernels
from ._chain import chain, transport

__all__: list[str] = []

#: Manifolds up to this dimension use transported frames (the developed lift);
#: above it the banded solve carried by transport
#: (:func:`manifit.methods.blended._developed_lift.transported_lift`).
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


# ------------------------------------------------------------------- development
def develop(M, q, diag, chain, d):
    """Frames and developed data of one pass.

    Returns ``(G, C, P, D)``: per-point frames G (d, n+1, *b, *ps), the
    transported frame ``F_i = G_i C_i`` (C of shape (n+1, *b, d, d)), the
    developed references P and data D, shape (n+1, *b, d).
    """
    e, m, _, cont, _ = chain
    G = M.tangent_basis(q, d)
    n = len(q) - 1
    Gt = transport(M, q[:-1], q[1:], m, G[:, :-1], cont)              # PT_i G_i, (d, n, ...)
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


def develop_along(M, t, y, q=None):
    """The data `y` developed along the chain of `q` (default: the data's own
    chain), shape (n+1, *batch, d), or None where the manifold has no frames
    (:func:`frame_dim`)."""
    d = frame_dim(M)
    if d is None:
        return None
    k = compiled_kind(M)
    if k is not None:
        return compiled_develop(k, M, t, y if q is None else q, y)[2]
    if q is None:
        return develop(M, y, np.zeros_like(y), chain(M, y, t), d)[3]
    return develop(M, q, M.log(q, y), chain(M, q, t), d)[3]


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
    :func:`develop` with :func:`~manifit.methods._chain.chain` (the frames at ``q_0`` are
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
