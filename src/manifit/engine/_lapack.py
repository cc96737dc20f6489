"""The banded solvers of the engine: SciPy's (LAPACK), imported on their first call,
and for small systems (at most ``SMALL`` unknowns) dense NumPy equivalents.

``import manifit`` does not load ``scipy.linalg`` (a quarter to half a second).
Small work before the compiled kernels are loaded takes the NumPy path
(:func:`manifit.kernels.small_on_numpy`), and so do its small systems: dense in
NumPy, microseconds for ``SMALL`` unknowns, so a short script or command-line call
does not wait for the import either.  Once the kernels are loaded every system takes
LAPACK, as before (the two agree to rounding, a test checks it).  The dense forms
take and return the same arguments (banded storage in, banded factors out), with
one difference that no caller sees: the "LU factor" of :func:`dgbtrf` on the dense
path is the dense matrix itself, and :func:`dgbtrs` solves it.
"""

from __future__ import annotations

import numpy as np

from .. import kernels as _kernels

__all__ = ["SMALL", "cho_solve_banded", "cholesky_banded", "dgbtrf", "dgbtrs", "dtbtrs"]

#: Systems of at most this many unknowns are solved densely in NumPy.
SMALL = 64


def _dense(n):
    """Whether a system of `n` unknowns takes the dense NumPy path."""
    return n <= SMALL and not _kernels.loaded()


def _from_band(ab, kl, ku, top):
    """The dense matrix of LAPACK band storage ``ab[top - k, j] = a[j - k, j]``
    (diagonals ``-kl <= k <= ku`` above the main one)."""
    n = ab.shape[1]
    a = np.zeros((n, n), dtype=np.result_type(ab, np.float64))
    for k in range(-kl, ku + 1):
        i = np.arange(max(0, -k), min(n, n - k))
        a[i, i + k] = ab[top - k, i + k]
    return a


def _band_of_upper(U, u):
    """Upper banded storage (u + 1 rows) of the upper triangular ``U``."""
    n = U.shape[0]
    ab = np.zeros((u + 1, n), dtype=U.dtype)
    for k in range(u + 1):
        i = np.arange(n - k)
        ab[u - k, k:] = U[i, i + k]
    return ab


def cholesky_banded(ab, overwrite_ab=False, lower=False, check_finite=True):
    """:func:`scipy.linalg.cholesky_banded`; the upper form only on the dense path."""
    ab = np.asarray(ab)
    if lower or ab.ndim != 2 or not _dense(ab.shape[1]):
        from scipy.linalg import cholesky_banded as f

        return f(ab, overwrite_ab=overwrite_ab, lower=lower, check_finite=check_finite)
    if check_finite and not np.all(np.isfinite(ab)):
        raise ValueError("array must not contain infs or NaNs")
    u = ab.shape[0] - 1
    upper = _from_band(ab, 0, u, u)
    full = upper + np.triu(upper, 1).T
    L = np.linalg.cholesky(full)                # LinAlgError where not positive definite
    return _band_of_upper(L.T, u)


def cho_solve_banded(cb_and_lower, b, overwrite_b=False, check_finite=True):
    """:func:`scipy.linalg.cho_solve_banded`; the upper form only on the dense path."""
    cb, lower = cb_and_lower
    cb = np.asarray(cb)
    if lower or not _dense(cb.shape[1]):
        from scipy.linalg import cho_solve_banded as f

        return f((cb, lower), b, overwrite_b=overwrite_b, check_finite=check_finite)
    U = _from_band(cb, 0, cb.shape[0] - 1, cb.shape[0] - 1)
    return np.linalg.solve(U, np.linalg.solve(U.T, b))


def dgbtrf(ab, kl, ku, *args, **kwargs):
    """LAPACK ``dgbtrf`` (banded LU) of :mod:`scipy.linalg.lapack`: ``(lu, piv, info)``.

    On the dense path ``lu`` is the dense matrix and ``piv`` is None; ``info`` is 1
    where the matrix is singular or its factorisation overflows, as LAPACK's is.
    """
    ab = np.asarray(ab)
    n = ab.shape[1]
    if not _dense(n) or args or kwargs:
        from scipy.linalg.lapack import dgbtrf as f

        return f(ab, kl, ku, *args, **kwargs)
    a = _from_band(ab, kl, ku, kl + ku)         # (the kl rows above are fill-in space)
    with np.errstate(all="ignore"):
        sign, logdet = np.linalg.slogdet(a)
    info = 0 if sign != 0 and np.isfinite(logdet) else 1
    return a, None, info


def dgbtrs(lu, kl, ku, b, ipiv, *args, **kwargs):
    """LAPACK ``dgbtrs`` (banded LU solve) of :mod:`scipy.linalg.lapack`: ``(x, info)``."""
    if ipiv is None:                            # the dense path of dgbtrf
        return np.linalg.solve(lu, b), 0
    from scipy.linalg.lapack import dgbtrs as f

    return f(lu, kl, ku, b, ipiv, *args, **kwargs)


def dtbtrs(ab, b, uplo="U", trans="N", diag="N", *args, **kwargs):
    """LAPACK ``dtbtrs`` (banded triangular solve) of :mod:`scipy.linalg.lapack`:
    ``(x, info)``; upper, unit-diagonal, untransposed only on the dense path."""
    ab = np.asarray(ab)
    n = ab.shape[1]
    if not _dense(n) or (uplo, trans, diag) != ("U", "N", "U") or args or kwargs:
        from scipy.linalg.lapack import dtbtrs as f

        return f(ab, b, uplo=uplo, trans=trans, diag=diag, *args, **kwargs)
    kd = ab.shape[0] - 1
    T = _from_band(ab, 0, kd, kd)
    np.fill_diagonal(T, 1.0)                    # unit diagonal: its entries are not read
    return np.linalg.solve(T, b), 0
