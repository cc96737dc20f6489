"""SciPy's banded solvers, imported on their first call: ``import manifit`` does not
load ``scipy.linalg`` (a quarter of a second), which only a fit needs."""

from __future__ import annotations

__all__ = ["cho_solve_banded", "cholesky_banded", "dgbtrf", "dgbtrs", "dtbtrs"]


def cholesky_banded(*args, **kwargs):
    """:func:`scipy.linalg.cholesky_banded`."""
    from scipy.linalg import cholesky_banded as f

    return f(*args, **kwargs)


def cho_solve_banded(*args, **kwargs):
    """:func:`scipy.linalg.cho_solve_banded`."""
    from scipy.linalg import cho_solve_banded as f

    return f(*args, **kwargs)


def dgbtrf(*args, **kwargs):
    """LAPACK ``dgbtrf`` (banded LU) of :mod:`scipy.linalg.lapack`."""
    from scipy.linalg.lapack import dgbtrf as f

    return f(*args, **kwargs)


def dgbtrs(*args, **kwargs):
    """LAPACK ``dgbtrs`` (banded LU solve) of :mod:`scipy.linalg.lapack`."""
    from scipy.linalg.lapack import dgbtrs as f

    return f(*args, **kwargs)


def dtbtrs(*args, **kwargs):
    """LAPACK ``dtbtrs`` (banded triangular solve) of :mod:`scipy.linalg.lapack`."""
    from scipy.linalg.lapack import dtbtrs as f

    return f(*args, **kwargs)
