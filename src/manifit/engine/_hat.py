r"""Selected inverse of the banded Reinsch matrix and the hat diagonal.

With the notation of :mod:`manifit.engine` (:math:`N = n + 1` points,
:math:`D = W^{-1}`, the banded :math:`Q` and :math:`R`),

.. math::

    S = (W + \mathrm{lam}\, Q R^{-1} Q^T)^{-1} W
      = I - \mathrm{lam}\, D Q A^{-1} Q^T, \qquad
    A = R + \mathrm{lam}\, Q^T D Q ,

(Woodbury), :math:`A` symmetric positive definite and pentadiagonal.  Hence

.. math::

    (I - S)_{ii} = \mathrm{lam}\, d_i \sum_{|j - k| \le 2} Q_{ij}\, (A^{-1})_{jk}\, Q_{ik} ,

since row :math:`i` of :math:`Q` has its nonzeros in columns :math:`i-2, i-1, i`:
only the entries of :math:`A^{-1}` within bandwidth 2 are needed (a *selected
inverse*).  From the banded Cholesky factor :math:`A = U^T U`, the identity
:math:`U A^{-1} = U^{-T}` (lower triangular with diagonal :math:`1/U_{ii}`) gives,
for :math:`j \ge i` and :math:`a_i = U_{i,i+1}/U_{ii}`, :math:`b_i = U_{i,i+2}/U_{ii}`,

.. math::

    \Sigma_{ij} + a_i \Sigma_{i+1,j} + b_i \Sigma_{i+2,j} = \delta_{ij} / U_{ii}^2,
    \qquad \Sigma = A^{-1},

the recurrence of Hutchinson and de Hoog (1985), run backwards from
:math:`i = n-2` for :math:`j = i, i+1, i+2`.  It is a unit upper triangular
banded system (bandwidth 4) in the :math:`3(n-1)` unknowns
:math:`(\Sigma_{ii}, \Sigma_{i,i+1}, \Sigma_{i,i+2})`, solved by one call of
LAPACK ``dtbtrs``: O(n) work, no n x n matrix, and the same rounding as the
sequential recurrence.  (Orderings that vectorise the recurrence, such as cyclic
reduction, lose several more digits at large ``lam`` and were rejected.)  Large
``lam`` uses :math:`A' = R/\mathrm{lam} + Q^T D Q`, with
:math:`I - S = D Q A'^{-1} Q^T`.

Accuracy.  The criteria need :math:`1 - S_{ii}` and :math:`\operatorname{tr}(I - S)`,
which this computes directly (no cancellation against 1).  The relative error
grows with :math:`c = \mathrm{lam}/\mathrm{lam}_u`, :math:`\mathrm{lam}_u =
\bar h^3 / \overline{w^{-1}}`, as the banded system's conditioning does; measured
against columns of :math:`S` from the engine's refined solves (n = 1e4): 5e-13,
4e-10, 1e-8 at :math:`c` = 1e4, 1e8, 1e10 for uniform times, about 100 times
more for spacings varying 40-fold.

References
----------
M. F. Hutchinson, F. R. de Hoog, "Smoothing noisy data with spline functions",
Numer. Math. 47 (1985) 99-106.
"""

from __future__ import annotations

import numpy as np
from ._lapack import dtbtrs

from ._bands import _q_bands

__all__ = []


# --------------------------------------------------------------------------- hat matrix
def _selected_inverse(U):
    """Bands 0, 1, 2 of A^-1 from the upper banded Cholesky factor U (3, m) of A.

    Hutchinson-de Hoog: for j >= i, Sigma_ij + a_i Sigma_{i+1,j} + b_i Sigma_{i+2,j}
    = delta_ij / U_ii^2.  The unknowns (Sigma_ii, Sigma_{i,i+1}, Sigma_{i,i+2}) at
    positions 3i, 3i+1, 3i+2 form a unit upper triangular system of bandwidth 4.
    """
    m = U.shape[1]
    u = U[2]
    a = np.zeros(m)
    b = np.zeros(m)
    a[:-1] = U[1, 1:] / u[:-1]
    b[:-2] = U[0, 2:] / u[:-2]
    kd = 4
    ab = np.zeros((kd + 1, 3 * m), order="F")   # ab[kd + r - c, c] = T[r, c]; no copy
    ab[kd] = 1.0
    ab[kd - 1, 1::3] = a                 # row 3i:   + a_i Sigma_{i,i+1}     (column 3i+1)
    ab[kd - 2, 2::3] = b                 #           + b_i Sigma_{i,i+2}     (column 3i+2)
    ab[kd - 2, 3::3] = a[:-1]            # row 3i+1: + a_i Sigma_{i+1,i+1}   (column 3i+3)
    ab[kd - 3, 4::3] = b[:-1]            #           + b_i Sigma_{i+1,i+2}   (column 3i+4)
    ab[kd - 2, 4::3] = a[:-1]            # row 3i+2: + a_i Sigma_{i+1,i+2}   (column 3i+4)
    ab[kd - 4, 6::3] = b[:-2]            #           + b_i Sigma_{i+2,i+2}   (column 3i+6)
    rhs = np.zeros((3 * m, 1))
    rhs[0::3, 0] = 1.0 / (u * u)
    x, info = dtbtrs(ab, rhs, uplo="U", trans="N", diag="U")
    if info != 0:  # pragma: no cover - unit diagonal: cannot be singular
        raise np.linalg.LinAlgError(f"dtbtrs failed with info = {info}")
    x = x[:, 0]
    return x[0::3], x[1::3][:m - 1], x[2::3][:max(m - 2, 0)]


def _sandwich(h, d, s0, s1, s2):
    """diag(D Q Sigma Q^T) from the bands of Sigma (lengths m, m-1, m-2)."""
    qa, qb, qc = _q_bands(h)
    m = len(qa)
    n1 = m + 2
    q2 = np.zeros(n1)
    q1 = np.zeros(n1)
    q0 = np.zeros(n1)
    q2[:m] = qa          # Q[i, i]     (column i)
    q1[1:m + 1] = qb     # Q[i, i - 1]
    q0[2:] = qc          # Q[i, i - 2]
    z = np.zeros
    p0 = np.concatenate([z(2), s0, z(2)])        # p0[j + 2] = Sigma_jj
    p1 = np.concatenate([z(2), s1, z(3)])        # p1[j + 2] = Sigma_{j,j+1}
    p2 = np.concatenate([z(2), s2, z(4)])        # p2[j + 2] = Sigma_{j,j+2}
    a0, a1, a2 = p0[:n1], p0[1:n1 + 1], p0[2:n1 + 2]
    val = (q0 * q0 * a0 + q1 * q1 * a1 + q2 * q2 * a2
           + 2.0 * (q0 * q1 * p1[:n1] + q1 * q2 * p1[1:n1 + 1] + q0 * q2 * p2[:n1]))
    return d * val


def selected_inverse_sandwich(h, d, U):
    """``diag(D Q A^-1 Q^T)`` from the upper banded Cholesky factor `U` of ``A``."""
    return _sandwich(h, d, *_selected_inverse(U))
