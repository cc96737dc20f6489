r"""Compiled symmetric positive definite block-tridiagonal systems (block Cholesky).

The Gauss–Newton matrices of ``method="variational"`` are block tridiagonal with
small dense blocks (``s = 2 dim M``).  :func:`solve` factors
:math:`A = L L^T` with :math:`L` block lower bidiagonal,

.. math::

    L_0 L_0^T = D_0, \qquad W_i = L_{i-1}^{-1} U_{i-1}, \qquad
    L_i L_i^T = D_i - W_i^T W_i ,

and substitutes forward and back: :math:`O(N s^3)` for every curve of a batch, ranges
of curves on threads.  :func:`inverse_diagonal` returns the diagonal blocks of
:math:`A^{-1}` by the recurrence of the selected inversion,
:math:`\Sigma_{N-1} = S_{N-1}^{-1}`,
:math:`\Sigma_i = S_i^{-1} + S_i^{-1} U_i \Sigma_{i+1} U_i^T S_i^{-1}` with the
pivots :math:`S_i = L_i L_i^T` (the influence of each datum on the fit: the hat
matrix of the exact fit).  A pivot that is not positive (the matrix is not
positive definite to rounding) stops the factorisation of that curve and is
reported in `ok` (0), so that the caller can damp and retry.  The NumPy cyclic
reduction of :mod:`manifit.engine._blocktri` is the reference.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._jit import HELPER, OPT, chunks_on_threads

__all__ = ["solve", "inverse_diagonal"]


@njit(**HELPER)
def _cholesky(A, L, s):
    """L (lower) with L L^T = A (s x s); False if a pivot is not positive."""
    for j in range(s):
        acc = A[j, j]
        for k in range(j):
            acc -= L[j, k] * L[j, k]
        if not acc > 0.0:
            return False
        ljj = math.sqrt(acc)
        L[j, j] = ljj
        for i in range(j + 1, s):
            acc = A[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            L[i, j] = acc / ljj
        for i in range(j):
            L[i, j] = 0.0
    return True


@njit(**HELPER)
def _lower_solve(L, X, s, m):
    """X <- L^{-1} X (X: s x m)."""
    for c in range(m):
        for i in range(s):
            acc = X[i, c]
            for k in range(i):
                acc -= L[i, k] * X[k, c]
            X[i, c] = acc / L[i, i]


@njit(**HELPER)
def _upper_solve(L, x, s):
    """x <- L^{-T} x (x: s)."""
    for i in range(s - 1, -1, -1):
        acc = x[i]
        for k in range(i + 1, s):
            acc -= L[k, i] * x[k]
        x[i] = acc / L[i, i]


@njit(**HELPER)
def _factor(D, U, b, L, W, s, N):
    """Block Cholesky of curve `b`: L (N, s, s), W (N, s, s) (W[i] for i >= 1);
    False if not positive definite."""
    S = np.empty((s, s))
    for i in range(N):
        for r in range(s):
            for c in range(s):
                S[r, c] = D[i, b, r, c]
        if i > 0:
            for r in range(s):
                for c in range(s):
                    W[i, r, c] = U[i - 1, b, r, c]
            _lower_solve(L[i - 1], W[i], s, s)
            for r in range(s):
                for c in range(r, s):
                    acc = 0.0
                    for k in range(s):
                        acc += W[i, k, r] * W[i, k, c]
                    S[r, c] -= acc
                    if c != r:
                        S[c, r] -= acc
        if not _cholesky(S, L[i], s):
            return False
    return True


def _by_curve(kernel, B, *args):
    """`kernel` over the curves ``0 <= b < B``: one call, or ranges of curves on threads."""
    from ._pool import threads

    chunks = min(B, threads())
    if chunks <= 1:
        kernel(*args, 0, B)
    else:
        chunks_on_threads(lambda b0, b1: kernel(*args, b0, b1), B, chunks)


def solve(D, U, rhs, x, ok):
    """``x[:, b] = A_b^{-1} rhs[:, b]`` for every curve b (D (N, B, s, s), U (N-1, B, s, s),
    rhs and x (N, B, s)); ``ok[b] = 0`` where the factorisation failed (x left zero)."""
    _by_curve(_solve, D.shape[1], D, U, rhs, x, ok)


def inverse_diagonal(D, U, out, ok):
    """The diagonal blocks ``out[i, b]`` (N, B, s, s) of ``A_b^{-1}``; ``ok[b] = 0`` where
    the factorisation failed."""
    _by_curve(_inverse_diagonal, D.shape[1], D, U, out, ok)


@njit(**OPT)
def _solve(D, U, rhs, x, ok, b0, b1):
    """:func:`solve` for the curves ``b0 <= b < b1``."""
    N, s = D.shape[0], D.shape[2]
    for b in range(b0, b1):
        L = np.zeros((N, s, s))
        W = np.zeros((N, s, s))
        if not _factor(D, U, b, L, W, s, N):
            ok[b] = 0
            for i in range(N):
                for r in range(s):
                    x[i, b, r] = 0.0
            continue
        ok[b] = 1
        z = np.empty((N, s))
        for i in range(N):
            for r in range(s):
                acc = rhs[i, b, r]
                if i > 0:
                    for k in range(s):
                        acc -= W[i, k, r] * z[i - 1, k]
                z[i, r] = acc
            for r in range(s):
                acc = z[i, r]
                for k in range(r):
                    acc -= L[i, r, k] * z[i, k]
                z[i, r] = acc / L[i, r, r]
        for i in range(N - 1, -1, -1):
            if i < N - 1:
                for r in range(s):
                    acc = 0.0
                    for k in range(s):
                        acc += W[i + 1, r, k] * z[i + 1, k]
                    z[i, r] -= acc
            _upper_solve(L[i], z[i], s)
            for r in range(s):
                x[i, b, r] = z[i, r]


@njit(**OPT)
def _inverse_diagonal(D, U, out, ok, b0, b1):
    """:func:`inverse_diagonal` for the curves ``b0 <= b < b1``."""
    N, s = D.shape[0], D.shape[2]
    for b in range(b0, b1):
        L = np.zeros((N, s, s))
        W = np.zeros((N, s, s))
        if not _factor(D, U, b, L, W, s, N):
            ok[b] = 0
            continue
        ok[b] = 1
        # S_i^{-1} = L_i^{-T} L_i^{-1}; Sigma_i = S_i^{-1} + S_i^{-1} U_i Sigma_{i+1} U_i^T S_i^{-1}
        # with the pivots S_i of the block LDL^T (the forward Schur complements):
        # A = L L^T, S_i = L_i L_i^T, and S_i^{-1} U_i = L_i^{-T} W_{i+1}.
        Li = np.empty((s, s))
        Sinv = np.empty((s, s))
        G = np.empty((s, s))
        T = np.empty((s, s))
        for i in range(N - 1, -1, -1):
            # Li = L_i^{-1}
            for r in range(s):
                for c in range(s):
                    Li[r, c] = 1.0 if r == c else 0.0
            _lower_solve(L[i], Li, s, s)
            for r in range(s):
                for c in range(s):
                    acc = 0.0
                    for k in range(s):
                        acc += Li[k, r] * Li[k, c]
                    Sinv[r, c] = acc
            if i == N - 1:
                for r in range(s):
                    for c in range(s):
                        out[i, b, r, c] = Sinv[r, c]
                continue
            # G = S_i^{-1} U_i = L_i^{-T} W_{i+1}
            for r in range(s):
                for c in range(s):
                    acc = 0.0
                    for k in range(s):
                        acc += Li[k, r] * W[i + 1, k, c]
                    G[r, c] = acc
            # T = G Sigma_{i+1}
            for r in range(s):
                for c in range(s):
                    acc = 0.0
                    for k in range(s):
                        acc += G[r, k] * out[i + 1, b, k, c]
                    T[r, c] = acc
            for r in range(s):
                for c in range(s):
                    acc = 0.0
                    for k in range(s):
                        acc += T[r, k] * G[c, k]
                    out[i, b, r, c] = Sinv[r, c] + acc
