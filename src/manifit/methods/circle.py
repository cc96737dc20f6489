r"""The exact smoothing spline on the circle (``method="unwrap"``, the paper's "Opt").

The circle is flat: a curve on :math:`S^1` is :math:`(\cos a(t), \sin a(t))` for a
real function :math:`a`, with the same acceleration, and the distance from the
curve to a datum at angle :math:`\theta_i` is :math:`\min_k |a(t_i) - \theta_i - 2\pi k|`.
The minimiser of (1) on the circle is therefore the Euclidean smoothing spline of
the best *lift* :math:`z_i = \theta_i + 2\pi k_i` of the data angles (Section 7.1),
and the only hard part is the integer vector :math:`k`.

For a lift ``z`` the optimal objective is the quadratic form
:math:`J(z) = \mathrm{lam}\; z^T Q (R + \mathrm{lam}\, Q^T W^{-1} Q)^{-1} Q^T z`
(the Reinsch matrices of :mod:`manifit.engine`; for ``lam = 0`` it is the
interpolation energy :math:`z^T Q R^{-1} Q^T z`, for ``lam = inf`` the residual of
the weighted straight-line fit).  ``J`` does not change when ``k`` is shifted by a
constant, nor, for uniform times, by a multiple of the index (a linear function).

Search (deterministic):

1. candidate lifts: the nearest-neighbour unwrapping, and second-order
   continuations (each angle taken as the representative nearest the linear
   extrapolation of the two before) started with every choice of ``k_1`` among
   the three nearest the first step, each improved by a local descent over the
   moves "one ``k_j`` ± 1" and "all ``k_j, k_{j+1}, ...`` ± 1";
2. for 3 to 25 points, an exact depth-first branch and bound seeded with the best
   candidate: the optimal objective of the first ``j+1`` data is a lower bound of
   the objective of all of them and a convex quadratic in ``k_j`` once the earlier
   turns are fixed, so only finitely many ``k_j`` need trying.  Two points carry no
   curvature, so ``k_1`` is not bounded by this argument: it is searched within ±5
   turns of the nearest-neighbour unwrapping (the one assumption of the search);
3. beyond 25 points (where pure-noise angles would make the exact search slow:
   seconds at 40 points), the candidates of step 1 only: exact whenever the optimal
   lift is reachable by continuation and single or suffix moves, which covers data
   sampled finely enough to be unwrapped, but not guaranteed in general (the
   problem is a closest-vector problem).

The lift with the smallest ``J`` wins; ties (within 1e-9 relative) go to the lift
with the smallest :math:`\sum_i |k_i|` relative to the principal angles in
:math:`(-\pi, \pi]`, after scanning the linear family for uniform times, so that
data are moved by as few turns as possible; a remaining tie goes to the
lexicographically largest ``k`` (the counter-clockwise lift).
"""

from __future__ import annotations

import numpy as np

from ..engine import SplineFactor, bezier_eval, segment_controls
from ._boundary import refuse
from ._curve import ManifoldCurve, _readonly

__all__ = ["CircleSpline", "fit_circle"]

_TWO_PI = 2.0 * np.pi
# Exact branch and bound up to this many points; the turns between the first two
# data are searched within +-_K1_WINDOW of the nearest-neighbour unwrapping.
_EXACT_MAX_POINTS = 25
_K1_WINDOW = 5
# The exact search visits at most this many nodes (a documented cap, with a warning).
_MAX_NODES = 200_000


def _quadratic_form(t, w, lam, scale=None):
    """Dense G with J(z) proportional to z^T G z (see the module docstring): the
    engine's :meth:`~manifit.engine.SplineFactor.energy_matrix`, divided by
    `scale` (default: its largest entry), so that the search's tolerances are
    relative and the same for ``(a t, a**3 lam)`` as for ``(t, lam)``."""
    G = SplineFactor(t, w, lam).energy_matrix()
    if scale is None:
        scale = float(np.max(np.abs(G)))
    return G / scale if scale > 0 else G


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
            k[j] = int(np.round(np.clip((pred - theta[j]) / _TWO_PI, -1e9, 1e9)))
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


def _branch_and_bound(theta, t, w, lam, k1_choices, incumbent):
    """Exact minimisation of J over k (k_0 = 0, k_1 among `k1_choices`) by depth-first
    branch and bound.  The optimal objective of a prefix of the data is a lower
    bound of the objective of the whole (fewer fidelity terms, roughness on a
    sub-interval), and, for fixed earlier turns, a convex quadratic in the next
    ``k_j``: the integers around its minimiser are tried outward until the bound
    exceeds the incumbent."""
    n1 = len(theta)
    scale = float(np.max(np.abs(SplineFactor(t, w, lam).energy_matrix())))
    scale = scale if scale > 0 else 1.0
    forms = [None, None] + [_quadratic_form(t[:j + 1], w[:j + 1], lam, scale)
                            for j in range(2, n1)]
    best = [incumbent[1]]
    tol = lambda: 1e-9 * max(abs(best[0]), 1e-300) + 1e-12  # noqa: E731
    leaves = [incumbent]
    nodes = [0]

    def dfs(j, k, z):
        nodes[0] += 1
        if nodes[0] > _MAX_NODES:
            return
        if j == n1:
            e = _energy(forms[-1], z) if n1 > 2 else 0.0
            if e <= best[0] + tol():
                best[0] = min(best[0], e)
                leaves.append((k.copy(), e))
            return
        if j == 1:
            for k1 in k1_choices:
                k[1], z[1] = k1, theta[1] + _TWO_PI * k1
                dfs(2, k, z)
            return
        G = forms[j]
        a = G[j, j]
        b = G[j, :j] @ z[:j]
        c = z[:j] @ G[:j, :j] @ z[:j]
        if not a > 1e-12 * max(1.0, abs(c)):
            # J does not see k_j (a datum of negligible weight): the turn nearest
            # the previous lifted angle
            k[j] = int(np.round((z[j - 1] - theta[j]) / _TWO_PI))
            z[j] = theta[j] + _TWO_PI * k[j]
            dfs(j + 1, k, z)
            return
        centre = (-b / a - theta[j]) / _TWO_PI
        base = int(np.floor(np.clip(centre, -1e6, 1e6)))
        for direction, start in ((1, base + 1), (-1, base)):
            kj = start
            while nodes[0] <= _MAX_NODES:
                zj = theta[j] + _TWO_PI * kj
                e = a * zj * zj + 2.0 * b * zj + c
                if e > best[0] + tol():
                    break
                k[j], z[j] = kj, zj
                dfs(j + 1, k, z)
                kj += direction

    k = np.zeros(n1, dtype=int)
    z = np.array(theta, dtype=float)
    dfs(1, k, z)
    if nodes[0] > _MAX_NODES:
        from .._warnings import AccuracyWarning, warn

        warn(f"the exact search for the lift of the angles stopped after {_MAX_NODES} "
             "nodes; the best lift found is returned, which may not be the optimum "
             "(nearly flat objective: very large `lam` or nearly coincident times).",
             AccuracyWarning)
    return leaves, best[0]


def best_lift(theta, t, w, lam):
    """Integer turns k (shape (n+1,)) of the optimal lift of the angles `theta`."""
    G = _quadratic_form(t, w, lam)
    n1 = len(theta)
    base, cands = _continuations(theta, t)
    found = [_descend(G, theta, np.asarray(k)) for k in cands]
    best = min(e for _, e in found)
    if 2 < n1 <= _EXACT_MAX_POINTS:
        incumbent = min(found, key=lambda ke: ke[1])
        k1 = range(base[1] - _K1_WINDOW, base[1] + _K1_WINDOW + 1)
        leaves, best = _branch_and_bound(theta, t, w, lam, k1, incumbent)
        found.extend(leaves)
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
    """Fit ``method="unwrap"`` on ``Sphere(1)``; y has shape (n, *batch, 2)."""
    from ..manifolds import Sphere

    if M != Sphere(1):
        raise ValueError(f"`method` 'unwrap' is the exact minimiser on the circle and "
                         f"requires M = Sphere(1); got M = {M!r}.")
    theta = np.arctan2(y[..., 1], y[..., 0])           # (n+1, *batch)
    flat = theta.reshape(len(t), -1)
    z = np.empty_like(flat)
    for b in range(flat.shape[1]):  # combinatorial search per curve
        z[:, b] = flat[:, b] + _TWO_PI * best_lift(flat[:, b], t, w, lam)
    x = SplineFactor(t, w, lam).controls(z)
    angles = z.reshape(theta.shape)
    return CircleSpline(M, t, lam, angles, x.reshape((len(x),) + theta.shape[1:]))


class CircleSpline(ManifoldCurve):
    """The exact minimiser of the smoothing problem on the circle ``Sphere(1)``
    (Section 7.1, "Opt"): the Euclidean smoothing spline of the optimal lift of
    the data angles to the real line, mapped back by ``(cos, sin)``.

    Parameters
    ----------
    manifold, t, lam
        As for :class:`~manifit.ManifoldCurve`.
    angles : ndarray, shape (n, *batch_shape)
        The optimal lift of the data angles (radians).
    x : ndarray, shape (2n+2, *batch_shape)
        The knot values and slopes of the Euclidean smoothing spline of `angles`.

    Attributes
    ----------
    angles : ndarray, shape (n, *batch_shape)
        The chosen lift (radians): the data angles plus multiples of 2 pi.

    Examples
    --------
    Angles going once round and a bit are lifted, not wrapped:

    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.linspace(0.0, 1.0, 6)
    >>> theta = np.array([0.0, 1.0, 2.5, 4.0, 5.5, 7.0])    # one turn and a bit
    >>> y = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    >>> curve = manifit.make_smoothing_spline(Sphere(1), t, y, lam=1e-3, method="unwrap")
    >>> type(curve).__name__, bool(np.allclose(curve.angles, theta))
    ('CircleSpline', True)
    >>> curve(0.5).shape
    (2,)
    """

    method = "unwrap"
    fit_cost = 0.2
    kernel_family = "circle"

    def __init__(self, manifold, t, lam, angles, x):
        super().__init__(manifold, t, lam, angles.shape[1:])
        self._angles = _readonly(angles)
        self._tv = _readonly(x)
        self._tv_ref = np.full(len(x), -1)
        self._tv_ref.setflags(write=False)
        self._ctrl = segment_controls(self._t, x)

    angles = property(lambda self: self._angles)

    def _kernel_arrays(self, layout):
        """The compiled evaluation's arrays (:mod:`manifit.kernels`; its formula:
        ``kernel_family``):
        the angles' Bezier controls on the circle."""
        if layout.name != "sphere" or layout.P != 2:
            return None
        return (self._ctrl,)

    def _eval(self, k, tau):
        a = bezier_eval(self._ctrl, k, tau)
        return np.stack([np.cos(a), np.sin(a)], axis=-1)

    def _eval_derivative(self, k, tau, nu):
        if nu == 0:
            return self._eval(k, tau)
        # Exact: the curve is (cos a(s), sin a(s)) with a a cubic on each segment.
        c = self._ctrl[k]
        h = self._h[k].reshape((len(k),) + (1,) * (c.ndim - 2))
        s = 1.0 - tau
        db = np.stack([-3 * s * s, 3 * s * s - 6 * s * tau, 6 * s * tau - 3 * tau * tau,
                       3 * tau * tau], axis=-1)
        a = bezier_eval(self._ctrl, k, tau)
        da = np.einsum("mj,mj...->m...", db, c) / h
        tangent = np.stack([-np.sin(a), np.cos(a)], axis=-1)
        if nu == 1:
            return da[..., None] * tangent
        d2b = np.stack([6 * s, -12 * s + 6 * tau, 6 * s - 12 * tau, 6 * tau], axis=-1)
        dda = np.einsum("mj,mj...->m...", d2b, c) / h ** 2
        return dda[..., None] * tangent

    def _control_points(self, i):
        a = self._ctrl[i]
        return np.stack([np.cos(a), np.sin(a)], axis=-1)


METHODS = {"unwrap": "exact minimiser on the circle Sphere(1) by optimal angle lifting "
                     "(Opt, Section 7.1)"}


def _fit_unwrap(M, t, y, w, lam, truncation, bc=None):
    refuse(bc, "unwrap", "its exact minimiser of Section 7.1 has natural ends")
    return fit_circle(M, t, y, w, lam)


FITTERS = {"unwrap": _fit_unwrap}
#: Method names of this family and their curve classes.
CURVES = {"unwrap": CircleSpline}
