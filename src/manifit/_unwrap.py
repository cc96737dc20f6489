r"""The exact smoothing spline on the circle (``method="unwrap"``, the paper's "Opt").

The circle is flat: a curve on :math:`S^1` is :math:`(\cos a(t), \sin a(t))` for a
real function :math:`a`, with the same acceleration, and the distance from the
curve to a datum at angle :math:`\theta_i` is :math:`\min_k |a(t_i) - \theta_i - 2\pi k|`.
The minimiser of (1) on the circle is therefore the Euclidean smoothing spline of
the best *lift* :math:`z_i = \theta_i + 2\pi k_i` of the data angles (Section 7.1),
and the only hard part is the integer vector :math:`k`.

For a lift ``z`` the optimal objective is the quadratic form
:math:`J(z) = \mathrm{lam}\; z^T Q (R + \mathrm{lam}\, Q^T W^{-1} Q)^{-1} Q^T z`
(the Reinsch matrices of :mod:`manifit._smoothing`; for ``lam = 0`` it is the
interpolation energy :math:`z^T Q R^{-1} Q^T z`, for ``lam = inf`` the residual of
the weighted straight-line fit).  ``J`` does not change when ``k`` is shifted by a
constant, nor, for uniform times, by a multiple of the index (a linear function).

Search (deterministic):

1. candidate lifts: the nearest-neighbour unwrapping, and second-order
   continuations (each angle taken as the representative nearest the linear
   extrapolation of the two before) started with every choice of ``k_1`` among
   the three nearest the first step;
2. for ``n + 1 <= 8`` points, the exhaustive search of every ``k`` within ±2 of the
   nearest-neighbour unwrapping (``5^n`` lifts);
3. a local descent from every candidate over the moves "one ``k_j`` ± 1" and
   "all ``k_j, k_{j+1}, ...`` ± 1" until none improves ``J``.

The lift with the smallest ``J`` wins; ties (within 1e-9 relative) go to the lift
with the smallest :math:`\sum_i |k_i|` relative to the principal angles in
:math:`(-\pi, \pi]`, after scanning the linear family for uniform times, so that
data are moved by as few turns as possible; a remaining tie goes to the
lexicographically largest ``k`` (the counter-clockwise lift).  Beyond 8 points the search is not
guaranteed to find the global optimum (the problem is a closest-vector problem),
but it is exact whenever the optimal lift is reachable by continuation and
single or suffix moves, which covers data sampled finely enough to be unwrapped.
"""

from __future__ import annotations

import itertools

import numpy as np

from ._curves import CircleSpline
from ._smoothing import _apply_q, _apply_qt, _system_bands, fit_controls

__all__ = []

_TWO_PI = 2.0 * np.pi
_EXHAUSTIVE_MAX_POINTS = 8


def _quadratic_form(t, w, lam):
    """Dense G with J(z) proportional to z^T G z (see the module docstring)."""
    h = np.diff(t)
    n = len(h)
    n1 = n + 1
    if n == 1:
        return np.zeros((2, 2))
    d = 1.0 / w
    ab = (_system_bands(h, d, 0.0, 1.0) if np.isinf(lam)
          else _system_bands(h, d, 1.0, lam))
    # Dense solve is fine: this method is combinatorial and meant for small n.
    m = n - 1
    A = np.zeros((m, m))
    for off in range(3):
        idx = np.arange(off, m)
        A[idx - off, idx] = ab[2 - off, off:]
        A[idx, idx - off] = ab[2 - off, off:]
    qt = _apply_qt(h, np.eye(n1))
    return _apply_q(h, np.linalg.solve(A, qt), n)


def _energy(G, z):
    return np.einsum("...i,ij,...j->...", z, G, z)


def _continuations(theta, t):
    """Candidate k vectors by nearest-neighbour and second-order continuation."""
    n1 = len(theta)
    z = np.unwrap(theta)
    base = np.round((z - theta) / _TWO_PI).astype(int)
    cands = [base]
    h = np.diff(t)
    for k1 in (base[1] - 1, base[1], base[1] + 1) if n1 > 1 else ():
        k = base.copy()
        k[1] = k1
        for j in range(2, n1):
            zj1 = theta[j - 1] + _TWO_PI * k[j - 1]
            zj2 = theta[j - 2] + _TWO_PI * k[j - 2]
            pred = zj1 + (zj1 - zj2) * h[j - 1] / h[j - 2]
            k[j] = int(np.round((pred - theta[j]) / _TWO_PI))
        cands.append(k)
    return base, cands


def _descend(G, theta, k, max_iter=1000):
    """Best-improvement local search over single and suffix moves (k_0 fixed)."""
    n1 = len(theta)
    moves = []
    for j in range(1, n1):
        e = np.zeros(n1, dtype=int)
        e[j] = 1
        moves.append(e)
        s = np.zeros(n1, dtype=int)
        s[j:] = 1
        if j < n1 - 1:
            moves.append(s)
    if not moves:
        return k, _energy(G, theta + _TWO_PI * k)
    moves = np.array(moves)
    moves = np.concatenate([moves, -moves])
    cur = _energy(G, theta + _TWO_PI * k)
    for _ in range(max_iter):
        trial = k + moves
        e = _energy(G, theta + _TWO_PI * trial)
        b = int(np.argmin(e))
        if e[b] < cur - 1e-12 * max(abs(cur), 1.0):
            k, cur = trial[b], e[b]
        else:
            break
    return k, cur


def best_lift(theta, t, w, lam):
    """Integer turns k (shape (n+1,)) of the optimal lift of the angles `theta`."""
    G = _quadratic_form(t, w, lam)
    n1 = len(theta)
    base, cands = _continuations(theta, t)
    found = []
    if n1 <= _EXHAUSTIVE_MAX_POINTS and n1 > 1:
        offs = np.array(list(itertools.product(range(-2, 3), repeat=n1 - 1)), dtype=int)
        ks = base + np.concatenate([np.zeros((len(offs), 1), dtype=int), offs], axis=1)
        e = _energy(G, theta + _TWO_PI * ks)
        order = np.argsort(e, kind="stable")[:16]
        found.extend((ks[i], e[i]) for i in order)
    for k in cands:
        found.append(_descend(G, theta, np.asarray(k)))
    best = min(e for _, e in found)
    tol = 1e-9 * max(abs(best), 1e-300) + 1e-12
    ties = [np.asarray(k) for k, e in found if e <= best + tol]
    h = np.diff(t)
    if len(h) > 0 and np.allclose(h, h[0], rtol=1e-12, atol=0):
        idx = np.arange(n1)
        ties = [k + m * idx for k in ties for m in range(-n1 - 2, n1 + 3)]
    ties = [k - k[0] for k in ties
            if _energy(G, theta + _TWO_PI * k) <= best + tol]
    return min(ties, key=lambda k: (int(np.abs(k).sum()), tuple(-k)))


def fit_circle(M, t, y, w, lam):
    """Fit ``method="unwrap"`` on ``Sphere(1)``; y has shape (n+1, *batch, 2)."""
    from .manifolds import Sphere

    if not (isinstance(M, Sphere) and M.n == 1):
        raise ValueError(f"`method` 'unwrap' is the exact minimiser on the circle and "
                         f"requires M = Sphere(1); got M = {M!r}.")
    theta = np.arctan2(y[..., 1], y[..., 0])           # (n+1, *batch)
    flat = theta.reshape(len(t), -1)
    z = np.empty_like(flat)
    for b in range(flat.shape[1]):  # combinatorial search per curve
        z[:, b] = flat[:, b] + _TWO_PI * best_lift(flat[:, b], t, w, lam)
    x = fit_controls(t, z, w, lam)
    angles = z.reshape(theta.shape)
    return CircleSpline(M, t, lam, angles, x.reshape((len(x),) + theta.shape[1:]))
