r"""Symmetric positive definite block-tridiagonal systems by block cyclic reduction.

The Gauss–Newton matrix of :mod:`manifit.methods.variational` couples each knot
with its two neighbours only: it is block tridiagonal with small dense blocks.
Odd–even (cyclic) reduction eliminates every second block unknown at once, so
each of the :math:`\lceil\log_2 N\rceil` levels is one vectorised batch of small
dense solves and the total work is linear in :math:`N`.  For a symmetric
positive definite matrix every reduced matrix is a Schur complement, hence again
symmetric positive definite: no pivoting is needed and the reduction is stable.

This is a dense small-block solver, independent of the banded factorisations of
the Euclidean engine (:mod:`manifit.engine`).
"""

from __future__ import annotations

import numpy as np

from ..kernels import blocktri_kernels

__all__ = ["block_tridiagonal_solve", "block_tridiagonal_matvec",
           "block_tridiagonal_inverse_diagonal"]


def _t(a):
    return np.swapaxes(a, -1, -2)


def block_tridiagonal_solve(D, U, b):
    r"""Solve :math:`A x = b` for a symmetric positive definite block-tridiagonal `A`.

    Parameters
    ----------
    D : ndarray, shape (N, *batch, s, s)
        The diagonal blocks :math:`A_{ii}`.
    U : ndarray, shape (N-1, *batch, s, s)
        The upper blocks :math:`A_{i,i+1}` (the lower ones are their transposes).
    b : ndarray, shape (N, *batch, s)
        Right-hand sides.

    Returns
    -------
    x : ndarray, shape (N, *batch, s)

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.engine._blocktri import block_tridiagonal_solve, block_tridiagonal_matvec
    >>> rng = np.random.default_rng(0)
    >>> D = np.eye(2) * 4 + np.zeros((5, 2, 2)); U = 0.5 * rng.standard_normal((4, 2, 2))
    >>> b = rng.standard_normal((5, 2))
    >>> x = block_tridiagonal_solve(D, U, b)
    >>> bool(np.allclose(block_tridiagonal_matvec(D, U, x), b))
    True
    """
    kern = blocktri_kernels()
    if kern is not None and D.ndim >= 3:
        x = _compiled_solve(kern, D, U, b)
        if x is not None:
            return x
    return _cyclic_reduction(D, U, b)


def _compiled_solve(kern, D, U, b):
    """The block Cholesky solve of :mod:`manifit.kernels._blocktri` (batch flattened),
    or None where a curve's matrix is not positive definite to rounding."""
    N, s = D.shape[0], D.shape[-1]
    batch = D.shape[1:-2]
    B = int(np.prod(batch, dtype=np.int64))
    Df = np.ascontiguousarray(D, dtype=np.float64).reshape(N, B, s, s)
    Uf = np.ascontiguousarray(U, dtype=np.float64).reshape(max(N - 1, 0), B, s, s)
    if N == 1:
        Uf = np.zeros((1, B, s, s))
    bf = np.ascontiguousarray(b, dtype=np.float64).reshape(N, B, s)
    x = np.empty((N, B, s))
    ok = np.empty(B, dtype=np.int64)
    kern.solve(Df, Uf, bf, x, ok)
    if not ok.all():
        return None
    return x.reshape(b.shape)


def _cyclic_reduction(D, U, b):
    """Odd-even reduction (the NumPy reference of :func:`block_tridiagonal_solve`)."""
    N = len(D)
    if N == 1:
        return np.linalg.solve(D[0], b[0][..., None])[None, ..., 0]
    s = D.shape[-1]
    no, ne = N // 2, (N + 1) // 2
    De, Do = D[0::2], D[1::2]
    # Odd unknown j = 2m+1: left even neighbour 2m (block A_{j,j-1} = U[2m]^T), right
    # even neighbour 2m+2 when it exists (block A_{j,j+1} = U[2m+1]).
    left = _t(U[0::2][:no])
    right = np.zeros_like(left)
    nr = (N - 1) // 2
    right[:nr] = U[1::2][:nr]
    rhs = np.concatenate([left, right, b[1::2][..., None]], axis=-1)
    sol = np.linalg.solve(Do, rhs)                       # D_j^{-1} [A_{j,j-1}, A_{j,j+1}, b_j]
    iL, iR, ib = sol[..., :s], sol[..., s:2 * s], sol[..., 2 * s]
    # Reduced system on the even unknowns k = 2m.
    D2 = De.copy()
    b2 = b[0::2].copy()
    # right odd neighbour j = k+1 (odd index m, exists for m < no): A_{k,j} = U[k] = iL's transpose source
    Uk = U[0::2][:no]                                    # A_{k,k+1}, k = 2m
    D2[:no] -= Uk @ iL
    b2[:no] -= (Uk @ ib[..., None])[..., 0]
    # left odd neighbour j = k-1 (odd index m-1, for m >= 1): A_{k,j} = U[k-1]^T
    Ul = _t(U[1::2][:ne - 1])                            # A_{k,k-1}, k = 2m, m >= 1
    D2[1:] -= Ul @ iR[:ne - 1]
    b2[1:] -= (Ul @ ib[:ne - 1][..., None])[..., 0]
    U2 = -(Uk[:ne - 1] @ iR[:ne - 1])                    # A'_{k,k+2} = -A_{k,k+1} D^{-1} A_{k+1,k+2}
    D2 = 0.5 * (D2 + _t(D2))
    xe = _cyclic_reduction(D2, U2, b2)
    x = np.empty_like(b)
    x[0::2] = xe
    xo = ib - (iL @ xe[:no][..., None])[..., 0]
    xo[:ne - 1] -= (iR[:ne - 1] @ xe[1:][..., None])[..., 0]
    x[1::2] = xo
    return x


def block_tridiagonal_matvec(D, U, x):
    """``A @ x`` for the block-tridiagonal matrix of :func:`block_tridiagonal_solve`."""
    y = (D @ x[..., None])[..., 0]
    y[:-1] += (U @ x[1:][..., None])[..., 0]
    y[1:] += (_t(U) @ x[:-1][..., None])[..., 0]
    return y


def block_tridiagonal_inverse_diagonal(D, U):
    r"""The diagonal blocks of :math:`A^{-1}` for a symmetric positive definite
    block-tridiagonal `A` (the blocks of :func:`block_tridiagonal_solve`), in O(N).

    The recurrence of the selected inversion: with the pivots of the block
    elimination :math:`S_0 = D_0`, :math:`S_i = D_i - U_{i-1}^T S_{i-1}^{-1} U_{i-1}`,
    :math:`\Sigma_{N-1} = S_{N-1}^{-1}` and
    :math:`\Sigma_i = S_i^{-1} + S_i^{-1} U_i \Sigma_{i+1} U_i^T S_i^{-1}`.

    Parameters
    ----------
    D : ndarray, shape (N, *batch, s, s)
    U : ndarray, shape (N-1, *batch, s, s)

    Returns
    -------
    ndarray, shape (N, *batch, s, s)

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.engine._blocktri import block_tridiagonal_inverse_diagonal
    >>> D = np.eye(2) * 4 + np.zeros((3, 2, 2)); U = np.full((2, 2, 2), 0.5)
    >>> A = np.zeros((6, 6))
    >>> for i in range(3): A[2*i:2*i+2, 2*i:2*i+2] = D[i]
    >>> for i in range(2): A[2*i:2*i+2, 2*i+2:2*i+4] = U[i]; A[2*i+2:2*i+4, 2*i:2*i+2] = U[i].T
    >>> bool(np.allclose(block_tridiagonal_inverse_diagonal(D, U)[1], np.linalg.inv(A)[2:4, 2:4]))
    True
    """
    kern = blocktri_kernels()
    N, s = D.shape[0], D.shape[-1]
    batch = D.shape[1:-2]
    if kern is not None:
        B = int(np.prod(batch, dtype=np.int64))
        Df = np.ascontiguousarray(D, dtype=np.float64).reshape(N, B, s, s)
        Uf = (np.ascontiguousarray(U, dtype=np.float64).reshape(N - 1, B, s, s) if N > 1
              else np.zeros((1, B, s, s)))
        out = np.empty((N, B, s, s))
        ok = np.empty(B, dtype=np.int64)
        kern.inverse_diagonal(Df, Uf, out, ok)
        if ok.all():
            return out.reshape(D.shape)
    S = np.empty_like(D)
    S[0] = D[0]
    for i in range(1, N):
        S[i] = D[i] - _t(U[i - 1]) @ np.linalg.solve(S[i - 1], U[i - 1])
    out = np.empty_like(D)
    out[N - 1] = np.linalg.inv(S[N - 1])
    for i in range(N - 2, -1, -1):
        G = np.linalg.solve(S[i], U[i])                       # S_i^{-1} U_i
        out[i] = np.linalg.inv(S[i]) + G @ out[i + 1] @ _t(G)
    return out
