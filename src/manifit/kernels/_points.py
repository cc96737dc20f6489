"""Compiled membership tests of the manifolds' points (``check_point``), with the
NumPy code of the manifold as the reference.

For ``SO(3)``: a matrix is a point when it is finite, ``max |p^T p - I| <= atol``
and ``det p > 0`` (the determinant by cofactors; NumPy's LU gives the same sign
except for rounding of a determinant at zero, which only a matrix far from
orthogonal can have).  One pass over the data, no temporaries.
"""

from __future__ import annotations

import math

from numba import njit

from ._jit import OPT as _OPT

__all__ = []


@njit(**_OPT)
def so3_check(p, atol, out):
    """out[i] = whether the row-major 3 x 3 matrix p[i] (p: (N, 9)) is a rotation."""
    for i in range(p.shape[0]):
        finite = True
        for c in range(9):
            if not math.isfinite(p[i, c]):
                finite = False
        if not finite:
            out[i] = False
            continue
        err = 0.0
        for a in range(3):
            for b in range(3):
                s = p[i, a] * p[i, b] + p[i, 3 + a] * p[i, 3 + b] + p[i, 6 + a] * p[i, 6 + b]
                if a == b:
                    s -= 1.0
                e = abs(s)
                if e > err:                  # max(err, e)
                    err = e
        det = (p[i, 0] * (p[i, 4] * p[i, 8] - p[i, 5] * p[i, 7])
               - p[i, 1] * (p[i, 3] * p[i, 8] - p[i, 5] * p[i, 6])
               + p[i, 2] * (p[i, 3] * p[i, 7] - p[i, 4] * p[i, 6]))
        out[i] = err <= atol and det > 0.0
