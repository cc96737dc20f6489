r"""Block factorisation of the saddle-point system: hat diagonal and weight rows.

The saddle-point matrix of :mod:`manifit.engine` (unknowns :math:`g_i` and
:math:`\eta_i = \mathrm{lam}\,\gamma_i`, :math:`\alpha = 1/\mathrm{lam}`)

.. math::

    K = \begin{pmatrix} W & Q \\ Q^T & -\alpha R \end{pmatrix}

is, with the unknowns grouped per knot as :math:`x_i = (g_i, \eta_i)`
(:math:`\eta_0 = \eta_n = 0` kept as decoupled dummies), block tridiagonal with
2 x 2 blocks

.. math::

    K_{ii} = \begin{pmatrix} w_i & Q_{ii} \\ Q_{ii} & -\alpha\frac{h_{i-1}+h_i}{3} \end{pmatrix},
    \qquad
    K_{i,i+1} = \begin{pmatrix} 0 & 1/h_i \\ 1/h_i & -\alpha h_i/6 \end{pmatrix} .

``K`` is *quasi-definite* (``W`` and ``alpha R`` positive definite), so every
symmetric ordering has an :math:`LDL^T` factorisation without pivoting
(Vanderbei 1995); in block form the Schur complements
:math:`D_{i} = K_{ii} - K_{i,i-1} D_{i-1}^{-1} K_{i-1,i}` are 2 x 2 with
:math:`(D_i)_{00} > 0 > (D_i)_{11}`, so :math:`\det D_i < 0` is a sum of two
negative terms and is computed without cancellation.  Nothing squares the
conditioning of ``Q`` (as the Reinsch normal equations do): nearly coincident
times, weights from 1e-30 to 1e30 and any ``lam`` in floating-point range are
factored without breakdown.

From the factors, the selected inverse :math:`\Sigma = K^{-1}` on the block
tridiagonal pattern follows by the backward recurrence (Takahashi et al. 1973)

.. math::

    \Sigma_{nn} = D_n^{-1},\quad
    \Sigma_{i,i+1} = -D_i^{-1} K_{i,i+1} \Sigma_{i+1,i+1},\quad
    \Sigma_{ii} = D_i^{-1} - \Sigma_{i,i+1} K_{i+1,i} D_i^{-1} ,

and the hat matrix is :math:`S = \Sigma_{gg} W` (so :math:`S_{ii} = w_i \Sigma_{g_i g_i}`)
while, from :math:`y - g = W^{-1} Q \eta`, :math:`I - S = W^{-1} Q \Sigma_{\eta g} W`:

.. math::

    (I - S)_{ii} = \sum_{j = i-1}^{i+1} Q_{ij}\, \Sigma_{\eta_j g_i} ,

computed directly (no cancellation against 1).  The rows of the Bézier weight
matrix are :math:`W P_g K^{-1} \ell_r` for sparse :math:`\ell_r`
(:mod:`manifit.engine._windowed`), solved by block forward and backward
substitution on a window.

Accuracy, against a 50-digit dense reference (``tests/test_reliability.py``):
rounding level for ordinary spacings, weights spanning 1e-30..1e30 and
``lam / lam_u`` from 1e-12 to 1e12; the absolute error of :math:`S_{ii}` grows
as ``eps * h_max / h_min`` (2e-10 for two times 1e-9 apart among unit spacings).

References
----------
R. J. Vanderbei, "Symmetric quasidefinite matrices", SIAM J. Optim. 5 (1995) 100-113.
K. Takahashi, J. Fagan, M.-S. Chen, "Formation of a sparse bus impedance matrix and
its application to short circuit study", PICA 1973.
"""

from __future__ import annotations

import numpy as np

from ..kernels import engine_kernels

__all__ = []


def block_bands(h, w, alpha):
    """Blocks of K: diagonal ``(k00, k01, k11)`` (n+1 each) and couplings
    ``K_{i,i+1} = [[0, b_i], [c_i, q_i]]`` (n each)."""
    n = len(h)
    inv = 1.0 / h
    k00 = np.asarray(w, dtype=float)
    k01 = np.zeros(n + 1)
    k01[1:-1] = -(inv[:-1] + inv[1:])
    k11 = np.full(n + 1, -1.0)          # eta_0, eta_n: decoupled dummies
    k11[1:-1] = -alpha * (h[:-1] + h[1:]) / 3.0
    b = inv.copy()
    c = inv.copy()
    q = -alpha * h / 6.0
    c[0] = q[0] = 0.0                   # row eta_0
    b[-1] = q[-1] = 0.0                 # column eta_n
    return (k00, k01, k11), (b, c, q)


def block_factor(h, w, alpha):
    """Inverses ``E_i = D_i^{-1}`` of the block pivots, shape (n+1, 3) as
    ``(e00, e01, e11)``, and the couplings ``(b, c, q)``.

    Raises ``FloatingPointError`` when a pivot is not finite (entries out of
    floating-point range)."""
    (k00, k01, k11), (b, c, q) = block_bands(h, w, alpha)
    n1 = len(k00)
    E = np.empty((n1, 3))
    kern = engine_kernels()
    if kern is not None:                  # the same recurrence, compiled
        with np.errstate(all="ignore"):
            kern.block_factor(k00, k01, k11, b, c, q, E)
        if not np.all(np.isfinite(E)):
            raise FloatingPointError("the saddle-point factorisation left floating-point range")
        return E, (b, c, q)
    K00, K01, K11 = k00.tolist(), k01.tolist(), k11.tolist()
    B, C, Qc = b.tolist(), c.tolist(), q.tolist()
    d00, d01, d11 = K00[0], K01[0], K11[0]
    det = d00 * d11 - d01 * d01
    e00, e01, e11 = d11 / det, -d01 / det, d00 / det
    out = [(e00, e01, e11)]
    app = out.append
    for i in range(1, n1):
        bi, ci, qi = B[i - 1], C[i - 1], Qc[i - 1]
        t0 = bi * e00 + qi * e01
        t1 = bi * e01 + qi * e11
        d00 = K00[i] - ci * ci * e11
        d01 = K01[i] - ci * (e01 * bi + e11 * qi)
        d11 = K11[i] - (t0 * bi + t1 * qi)
        det = d00 * d11 - d01 * d01
        e00, e01, e11 = d11 / det, -d01 / det, d00 / det
        app((e00, e01, e11))
    E[:] = out
    if not np.all(np.isfinite(E)):
        raise FloatingPointError("the saddle-point factorisation left floating-point range")
    return E, (b, c, q)


def _couplings(E, bcq):
    """P_i = E_i K_{i,i+1} (n, 2, 2): L_{i+1,i} = P_i^T."""
    b, c, q = bcq
    e00, e01, e11 = E[:-1, 0], E[:-1, 1], E[:-1, 2]
    P = np.empty((len(b), 2, 2))
    P[:, 0, 0] = e01 * c
    P[:, 0, 1] = e00 * b + e01 * q
    P[:, 1, 0] = e11 * c
    P[:, 1, 1] = e01 * b + e11 * q
    return P


def selected_inverse(E, bcq):
    """Diagonal blocks ``(s00, s01, s11)`` of K^{-1} (n+1 each) and the
    off-diagonal blocks ``So_i = Sigma_{i,i+1}`` (n, 2, 2)."""
    P = _couplings(E, bcq)
    n1 = len(E)
    kern = engine_kernels()
    if kern is not None:                  # the same recurrence, compiled
        S = np.empty((n1, 3))
        So = np.empty((n1 - 1, 4))
        kern.selected_inverse(np.ascontiguousarray(E), np.ascontiguousarray(P.reshape(-1, 4)),
                              S, So)
        return S, So.reshape(-1, 2, 2)
    p = P.reshape(-1, 4).tolist()
    Ee = E.tolist()
    S = [None] * n1
    So = [None] * (n1 - 1)
    s00, s01, s11 = Ee[-1]
    S[-1] = (s00, s01, s11)
    for i in range(n1 - 2, -1, -1):
        p00, p01, p10, p11 = p[i]
        a00 = -(p00 * s00 + p01 * s01)
        a01 = -(p00 * s01 + p01 * s11)
        a10 = -(p10 * s00 + p11 * s01)
        a11 = -(p10 * s01 + p11 * s11)
        So[i] = (a00, a01, a10, a11)
        e00, e01, e11 = Ee[i]
        s00 = e00 - (a00 * p00 + a01 * p01)
        s01 = e01 - (a00 * p10 + a01 * p11)
        s11 = e11 - (a10 * p10 + a11 * p11)
        S[i] = (s00, s01, s11)
    return np.array(S), np.array(So).reshape(-1, 2, 2)


def hat_parts(h, w, alpha, factor=None):
    """``(S_ii, (I - S)_ii)`` for ``0 < lam < inf`` from the block factorisation
    (`factor`, the result of :func:`block_factor`, or computed here)."""
    E, bcq = block_factor(h, w, alpha) if factor is None else factor
    S, So = selected_inverse(E, bcq)
    b, c, _ = bcq
    k01 = np.zeros(len(w))
    k01[1:-1] = -(1.0 / h[:-1] + 1.0 / h[1:])
    comp = k01 * S[:, 1]                      # Q_ii Sigma(eta_i, g_i)
    comp[1:] += c * So[:, 1, 0]              # Q_{i,i-1} Sigma(eta_{i-1}, g_i)
    comp[:-1] += b * So[:, 0, 1]             # Q_{i,i+1} Sigma(eta_{i+1}, g_i)
    return w * S[:, 0], comp
