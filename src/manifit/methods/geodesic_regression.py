r"""Least-squares geodesic regression (Fletcher 2013), the ``lam = inf`` reference.

For data :math:`d_0, \dots, d_n` at times :math:`t_i` with weights :math:`w_i`,
find the geodesic :math:`\gamma(s) = \exp_p((s - \bar t)\,v)` that minimises

.. math::

    F(p, v) = \sum_{i=0}^n w_i\, d^2\big(\exp_p(\tau_i v), d_i\big), \qquad
    \tau_i = t_i - \bar t, \quad \bar t = \frac{\sum_i w_i t_i}{\sum_i w_i} .

Centring the times at their weighted mean makes the base point and velocity
nearly uncorrelated (in the Euclidean case exactly: ``p`` is the weighted mean
and ``v`` the slope).  The minimisation is a Riemannian Levenberg–Marquardt
iteration on the tangent bundle (Gauss–Newton with a damping that is adapted
after every step).
"""

from __future__ import annotations

import numbers
import warnings

import numpy as np
from numpy.typing import ArrayLike

from .._validation import check_problem
from ..manifolds._base import ManifoldLike
from ._chain import transport
from ._curve import ManifoldCurve, _readonly

__all__ = ["geodesic_regression", "GeodesicCurve"]

# Finite-difference step for the differential of exp on other manifolds.
_FD_EPS = 1e-6
# Levenberg damping mu (H + mu I): initial value and limit relative to the largest
# diagonal entry of the Gauss-Newton matrix H, factors on success and failure;
# beyond the limit no decrease is possible any more (rounding floor).
_MU0, _MU_DOWN, _MU_UP, _MU_MAX = 1e-3, 1.0 / 3.0, 4.0, 1e10
# Relative size of a decrease of F that rounding can hide.
_FLOOR = 1e-12


def _expand(a, ndim):
    a = np.asarray(a)
    return a.reshape(a.shape + (1,) * ndim)


# ---------------------------------------------------------------- geometry models
class _Model:
    """Differential of ``(p, v) -> exp_p(tau v)`` and the update on the tangent
    bundle, parametrised by ``p' = exp_p(xi)``, ``v' = PT_{p -> p'}(v + eta)``.

    ``columns`` returns, for every data time, the images of the ``2d`` basis
    directions ``(E_j, 0)`` and ``(0, E_j)`` as ambient tangent vectors at
    ``gamma(tau_i)``; at ``(xi, eta) = 0`` they are the Jacobi fields with
    ``J(0) = E_j, J'(0) = 0`` and ``J(0) = 0, J'(0) = E_j``.  Generic version,
    for manifolds without a closed form (``M.regression_model()``): central
    finite differences along the tangent space, transport by the pole ladder
    (or ``M.transport``), the bases of ``M.tangent_basis``.
    """

    def __init__(self, M):
        self.M = M
        try:
            self.d = int(M.dim)
        except (NotImplementedError, AttributeError):
            self.d = None

    def basis(self, p):
        """Orthonormal basis of :math:`T_p`, shape ``(d, B, *ps)``: ``M.tangent_basis``
        with ``d`` vectors (None: the rank, found numerically, kept for the next call)."""
        try:
            E = self.M.tangent_basis(p, self.d)
        except NotImplementedError:
            raise TypeError(
                f"`M` must provide random_tangent (or be a manifold with a closed-form "
                f"differential) for geodesic_regression; {self.M!r} does not.") from None
        self.d = len(E)
        return E

    def transport(self, p, xi, v):
        """Parallel transport of `v` along ``s -> exp_p(s xi)``, s in [0, 1]."""
        M = self.M
        p1 = M.exp(p, xi)
        m = M.exp(p, 0.5 * xi)
        return p1, transport(M, p, p1, m, v, np.zeros(np.shape(M.norm(p, xi)), dtype=bool))

    def columns(self, p, v, tau, E, gam):
        M = self.M
        tt = _expand(tau, p.ndim)
        cols = []
        eps = _FD_EPS
        for j in range(len(E)):
            plus = []
            for sgn in (1.0, -1.0):
                p1, v1 = self.transport(p, sgn * eps * E[j], v)
                plus.append(M.exp(p1[None], tt * v1[None]))
            cols.append((M.log(gam, plus[0]) - M.log(gam, plus[1])) / (2 * eps))
        for j in range(len(E)):
            g = [M.exp(p[None], tt * (v + sgn * eps * E[j])[None]) for sgn in (1.0, -1.0)]
            cols.append((M.log(gam, g[0]) - M.log(gam, g[1])) / (2 * eps))
        return np.stack(cols, axis=1)                                 # (n+1, 2d, B, *ps)

    def update(self, p, v, xi, eta):
        return self.transport(p, xi, v + eta)


def _model(M):
    """The manifold's closed-form model (``M.regression_model()``), else the generic one."""
    model = M.regression_model()
    return _Model(M) if model is None else model


# ------------------------------------------------------------------------ solver
def _residuals(M, p, v, tau, y):
    gam = M.exp(p[None], _expand(tau, p.ndim) * v[None])
    r = M.log(gam, y)
    return gam, r


def _cost(M, w, gam, r):
    return np.tensordot(w, np.asarray(M.norm(gam, r)) ** 2, axes=(0, 0))


def _normal_equations(M, model, p, v, tau, w, y):
    gam, r = _residuals(M, p, v, tau, y)
    E = model.basis(p)
    J = model.columns(p, v, tau, E, gam)                             # (n+1, 2d, B, *ps)
    gi = gam[:, None]
    H = np.einsum("i,iab...->ab...", w, np.asarray(M.inner(gi[:, :, None], J[:, :, None], J[:, None])))
    g = np.einsum("i,ia...->a...", w, np.asarray(M.inner(gi, J, r[:, None])))
    return gam, r, E, H, g


def _gradient(M, p, v, t_ref, t, y, w):
    """Riemannian gradient of F in the orthonormal basis of T_p x T_p (shape (2d, B)):
    ``-2 sum_i w_i (d exp)_i^*(log_{gamma(t_i)} d_i)``."""
    model = _model(M)
    _, _, _, _, g = _normal_equations(M, model, p, v, t - t_ref, w, y)
    return -2.0 * g


def _lm(M, model, p, v, tau, w, y, max_iter, tol):
    """Levenberg-Marquardt on every batch element at once; p, v of shape (B, *ps)."""
    k = M.point_ndim
    B = p.shape[0]
    gam, r, E, H, g = _normal_equations(M, model, p, v, tau, w, y)
    F = _cost(M, w, gam, r)
    hmax = np.maximum(np.max(np.einsum("aa...->a...", H), axis=0), np.finfo(float).tiny)
    mu = _MU0 * hmax
    active = np.ones(B, dtype=bool)
    for _ in range(max_iter):
        if not active.any():
            break
        Hm = np.moveaxis(H, (0, 1), (-2, -1))                        # (B, 2d, 2d)
        A = Hm + mu[:, None, None] * np.eye(Hm.shape[-1])
        delta = np.linalg.solve(A, np.moveaxis(g, 0, -1)[..., None])[..., 0]   # (B, 2d)
        d = E.shape[0]
        xi = np.einsum("ba,ab...->b...", delta[:, :d], E)
        eta = np.einsum("ba,ab...->b...", delta[:, d:], E)
        xi = xi * _expand(active, k)
        eta = eta * _expand(active, k)
        p1, v1 = model.update(p, v, xi, eta)
        gam1, r1 = _residuals(M, p1, v1, tau, y)
        F1 = _cost(M, w, gam1, r1)
        # Predicted decrease g.delta (Gauss-Newton model; F = |r|^2, grad = -2g).
        pred = 2.0 * np.einsum("ba,ab->b", delta, g)
        # Below the rounding of F the comparison F1 < F is blind: accept a step
        # whose predicted decrease is that small unless it increases F visibly.
        tiny = (pred <= _FLOOR * F) & (F1 <= F * (1.0 + _FLOOR))
        ok = active & np.isfinite(F1) & ((F1 < F) | tiny)
        step = np.sqrt(np.sum(delta * delta, axis=-1))
        scale = 1.0 + np.asarray(M.norm(p, v)) * np.max(np.abs(tau))
        if ok.any():
            p = np.where(_expand(ok, k), p1, p)
            v = np.where(_expand(ok, k), v1, v)
            F = np.where(ok, F1, F)
            gam_n, r_n, E_n, H_n, g_n = _normal_equations(M, model, p, v, tau, w, y)
            sel = _expand(ok, k)
            E = np.where(sel[None], E_n, E)
            H = np.where(ok, H_n, H)
            g = np.where(ok, g_n, g)
        mu = np.where(ok, mu * _MU_DOWN, mu * _MU_UP)
        done = (ok & (step <= tol * scale)) | (~ok & (mu > _MU_MAX * hmax))
        active &= ~done
    return p, v, F


class GeodesicCurve(ManifoldCurve):
    r"""A geodesic :math:`\gamma(s) = \exp_p((s - t_{ref})\,v)` on the knots' domain.

    Returned by :func:`geodesic_regression`; evaluated with 1 exp per time
    (``curve(s, nu=0, extrapolate=None)`` as every manifit curve; the acceleration
    ``nu=2`` is exactly zero).

    Parameters
    ----------
    manifold, t
        As for :class:`~manifit.ManifoldCurve`; ``lam`` is ``inf``.
    p : ndarray, shape (*batch_shape, *point_shape)
        The base point ``gamma(t_ref)``.
    v : ndarray, shape (*batch_shape, *point_shape)
        The velocity, a tangent vector at `p`.
    t_ref : float
        The reference time.
    cost : ndarray, shape batch_shape
        The least-squares objective at the solution.

    Attributes
    ----------
    base_point : ndarray, shape ``(*batch_shape, *point_shape)``
        ``p = gamma(t_ref)``.
    velocity : ndarray, shape ``(*batch_shape, *point_shape)``
        ``v``, a tangent vector at `p`.
    t_ref : float
        The reference time (the weighted mean of the data times).
    cost : ndarray, shape ``batch_shape``
        The least-squares objective at the solution.

    Examples
    --------
    Data on a great circle are fitted exactly:

    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.linspace(0.0, 1.0, 6)
    >>> y = Sphere(2).geodesic(np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.6, 0.8]), t)
    >>> curve = manifit.geodesic_regression(Sphere(2), t, y)
    >>> type(curve).__name__, curve.lam, curve.t_ref
    ('GeodesicCurve', inf, 0.5)
    >>> bool(np.allclose(curve(0.2, nu=2), 0.0))         # a geodesic: no acceleration
    True
    """

    method = "geodesic"

    def __init__(self, manifold, t, p, v, t_ref, cost):
        k = manifold.point_ndim
        super().__init__(manifold, t, np.inf, p.shape[:p.ndim - k])
        self._p = _readonly(p)
        self._v = _readonly(v)
        self._t_ref = float(t_ref)
        self._cost = _readonly(cost)
        self._tv = _readonly(v[None])
        self._tv_ref = np.array([-1])
        self._tv_ref.setflags(write=False)

    base_point = property(lambda self: self._p, doc="The point ``gamma(t_ref)``.")
    velocity = property(lambda self: self._v, doc="The velocity ``v`` at the base point.")
    t_ref = property(lambda self: self._t_ref, doc="The reference time.")
    cost = property(lambda self: self._cost, doc="The least-squares objective at the solution.")

    def _at(self, s):
        M = self._manifold
        p = self._p
        return M.exp(p[None], _expand(np.asarray(s) - self._t_ref, p.ndim) * self._v[None])

    def _eval(self, k, tau):
        return self._at(self._t[k] + tau * self._h[k])

    def _eval_derivative(self, k, tau, nu):
        if nu == 2:
            return np.zeros((len(k),) + self._p.shape)
        return super()._eval_derivative(k, tau, nu)

    def _control_points(self, i):
        return self._at(self._t[i] + self._h[i] * np.arange(4) / 3.0)


#: Most data for which the blend at ``lam = inf`` is one of the starts: its
#: weights are then dense (every datum in every tangent space), a cost
#: quadratic in n (4 s of 5 at n = 4000 on S^2), where the unrolled start is linear.
BLEND_START_MAX = 1000


def _starts(M, t, y, w, t_ref):
    """Initial (p, v) for each start, shape (S, B, *ps)."""
    from .blended import fit_blend, unrolled_spline

    ps, vs = [], []
    makers = [lambda: unrolled_spline(M, t, y, w, np.inf, passes=None)]
    if len(t) <= BLEND_START_MAX:
        makers.append(lambda: fit_blend(M, t, y, w, np.inf, 1e-15))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for make in makers:
            try:
                c = make()
                ps.append(c(t_ref))
                vs.append(c(t_ref, nu=1))
            except (ValueError, FloatingPointError, np.linalg.LinAlgError):  # pragma: no cover
                pass
    span = t[-1] - t[0]
    p = M.geodesic(y[0], y[-1], (t_ref - t[0]) / span)
    ps.append(p)
    vs.append((M.log(p, y[-1]) - M.log(p, y[0])) / span)
    return np.stack(ps), np.stack(vs)


def geodesic_regression(M: ManifoldLike, t: ArrayLike, y: ArrayLike, w: ArrayLike | None = None, *,
                        max_iter: int = 100, tol: float = 1e-12) -> GeodesicCurve:
    r"""Least-squares geodesic regression: the geodesic closest to the data.

    Parameters
    ----------
    M : Manifold
        The manifold (or any object with ``exp``, ``log`` and ``point_shape``;
        a manifold without a closed-form differential must provide
        ``random_tangent``).
    t : array_like, shape (n,)
        Strictly increasing times, at least two: real numbers or ``datetime64``
        (then seconds from ``t[0]``; ``t_ref`` is in those seconds and the
        curve is evaluated at ``datetime64`` times).
    y : array_like, shape (n, *batch, *M.point_shape)
        Data points; the batch axes are fitted independently, at once.
    w : array_like, shape (n,), optional
        Positive weights (default all ones).
    max_iter : int, optional
        Most Levenberg–Marquardt iterations per start (default 100).
    tol : float, optional
        Stop when an accepted step is shorter than ``tol * (1 + |v| max|tau|)``
        in the orthonormal coordinates of :math:`T_p \times T_p` (default 1e-12).

    Returns
    -------
    GeodesicCurve
        The fitted geodesic, a callable ``curve(s, nu=0, extrapolate=None)`` with
        attributes ``base_point``, ``velocity``, ``t_ref`` and ``cost``.

    Raises
    ------
    ValueError, TypeError
        For invalid input (as :func:`manifit.make_smoothing_spline`).

    See Also
    --------
    manifit.fit_unrolled : with ``lam=np.inf``, a geodesic close to this one.

    Notes
    -----
    The objective is

    .. math::

        F(p, v) = \sum_{i=0}^n w_i\, d^2\big(\exp_p((t_i - \bar t)\, v), d_i\big),
        \qquad \bar t = \sum_i w_i t_i / \sum_i w_i ,

    with gradient :math:`-2 \sum_i w_i (d\exp)_i^*\big(\log_{\gamma(t_i)} d_i\big)`
    (the adjoint of the differential of :math:`(p, v) \mapsto \exp_p((t_i - \bar t)v)`).
    It is minimised by Levenberg–Marquardt on the tangent bundle with the update
    :math:`p' = \exp_p(\xi)`, :math:`v' = \mathrm{PT}_{p \to p'}(v + \eta)`: the
    residuals are the logarithms, their Jacobian the Jacobi fields along the
    geodesic, in closed form on ``Euclidean``, ``Sphere(n)`` (constant curvature)
    and ``SO(3)`` (right Jacobian of the exponential), by central finite
    differences (step 1e-6) on other manifolds, whose tangent basis is built by
    orthonormalising ``M.random_tangent`` vectors with ``M.inner``.  The Gauss–Newton
    matrix omits the curvature term of the Hessian of :math:`d^2`, which only
    changes the convergence rate, not the stationary point.

    Three starts are run and the lowest objective kept: the unrolled spline at
    ``lam = inf`` (converged, an exact geodesic and usually within a few 1e-3 of
    the solution), the blended spline at ``lam = inf`` (each evaluated with its
    velocity at :math:`\bar t`), and the geodesic through the end points.  The
    problem may have several local minima on spread-out data; the result is the
    best one these starts find.

    References
    ----------
    P. T. Fletcher, "Geodesic regression and the theory of least squares on
    Riemannian manifolds", Int. J. Comput. Vis. 105 (2013), 171–185.
    Q. Rentmeesters, "A gradient method for geodesic data fitting on some
    symmetric Riemannian manifolds", IEEE CDC-ECC (2011).
    P.-Y. Gousenbourger, E. Massart, P.-A. Absil (2018), Section 8: no method with
    the paper's six properties tends to it as the smoothing grows.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import Sphere
    >>> a = np.linspace(0.0, 1.0, 5)
    >>> y = np.stack([np.cos(a), np.sin(a), np.zeros(5)], axis=-1)  # on a great circle
    >>> curve = geodesic_regression(Sphere(2), np.arange(5.0), y)
    >>> curve.t_ref, round(float(np.linalg.norm(curve.velocity)), 12)   # 1/4 rad per unit
    (2.0, 0.25)
    >>> bool(np.allclose(curve(np.arange(5.0)), y))
    True
    """
    p = check_problem(M, t, y, w)
    if isinstance(max_iter, (bool, np.bool_)) or not isinstance(max_iter, numbers.Integral):
        raise TypeError(f"`max_iter` must be an integer; got {type(max_iter).__name__}.")
    if max_iter < 0:
        raise ValueError(f"`max_iter` must be >= 0; got max_iter = {max_iter}.")
    if isinstance(tol, (bool, np.bool_)) or not isinstance(tol, numbers.Real) or not tol >= 0:
        raise ValueError(f"`tol` must be a real number >= 0; got tol = {tol!r}.")
    return p.stamp(least_squares_geodesic(p.M, p.t, p.y, p.w, int(max_iter), float(tol)))


def least_squares_geodesic(M, t, y, w, max_iter=100, convergence=1e-12):
    """:func:`geodesic_regression` for checked arguments (`convergence`: its `tol`)."""
    k = M.point_ndim
    n1 = len(t)
    batch = y.shape[1:y.ndim - k]
    B = int(np.prod(batch))
    yb = y.reshape((n1, B) + tuple(M.point_shape))
    t_ref = float(np.sum(w * t) / np.sum(w))
    tau = t - t_ref
    p0, v0 = _starts(M, t, yb, w, t_ref)                              # (S, B, *ps)
    S = len(p0)
    ps = tuple(M.point_shape)
    P = p0.reshape((S * B,) + ps)
    V = v0.reshape((S * B,) + ps)
    Y = np.broadcast_to(yb[:, None], (n1, S, B) + ps).reshape((n1, S * B) + ps)
    model = _model(M)
    P, V, F = _lm(M, model, P, V, tau, w, Y, max_iter, convergence)
    F = np.where(np.isfinite(F), F, np.inf).reshape(S, B)
    best = np.argmin(F, axis=0)
    sel = best * B + np.arange(B)
    p = P[sel].reshape(batch + ps)
    v = V[sel].reshape(batch + ps)
    cost = F[best, np.arange(B)].reshape(batch)
    return GeodesicCurve(M, t, p, v, t_ref, cost)
