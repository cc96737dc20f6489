r"""The discrete objective of ``method="variational"`` and its Levenberg–Marquardt solver.

Unknowns (per knot :math:`i = 0, \dots, n`, for every curve of the batch): the
knot point :math:`p_i = B(t_i)` and one inner control point :math:`r_i`, both on
the manifold: :math:`r_i = b_i^+` for :math:`i < n` and :math:`r_n = b_n^-`.  The
other inner control point at an inner knot follows from :math:`C^1` continuity,

.. math::

    b_i^- = \exp_{p_i}\big(-\tfrac{h_{i-1}}{h_i} \log_{p_i} r_i\big),

so that segment :math:`i` has the cubic Bézier control points
:math:`(p_i, r_i, b_{i+1}^-, p_{i+1})` and the knot velocity is
:math:`v_i = 3 \log_{p_i}(r_i) / h_i`.  Every update is an exponential map of a
point: no parallel transport is needed.

The roughness of segment :math:`i` is the three-node Gauss–Legendre rule
(nodes :math:`g_1 = 1/2 - \sqrt{15}/10`, :math:`1/2`, :math:`g_3 = 1 - g_1`, weights
:math:`5/18, 8/18, 5/18`) applied to geodesic second differences of the segment's
points (De Casteljau) at spacing :math:`\delta = g_1`,

.. math::

    \int_{t_i}^{t_{i+1}} \|D^2 B\|^2 dt \approx \frac{1}{h_i^3} \sum_j \omega_j
    \Big\|\frac{\log_{B(g_j)} B(g_j - \delta) + \log_{B(g_j)} B(g_j + \delta)}
    {\delta^2}\Big\|^2 ,

exact for Euclidean cubics (a central second difference of a cubic is its second
derivative, and the squared second derivative is quadratic, which the rule
integrates exactly); on a manifold it tends to the covariant acceleration
integral of the curve as :math:`\delta \to 0`.  With :math:`\delta = g_1` the
stencils :math:`(0, g_1, 2g_1)`, :math:`(1/2 - g_1, 1/2, 1/2 + g_1)`,
:math:`(1 - 2g_1, g_3, 1)` reuse the knot points: seven De Casteljau points per
segment.  (A five-point difference at the same nodes costs thirteen; on spread data
its minimiser's objective (1) differs from this rule's by under 4e-5 relative, the
error of a discretisation entering the minimum only at second order.)

The objective :math:`E = \sum_i w_i d^2(p_i, y_i) + \mathrm{lam}\sum_i(\dots)`
is a sum of squared tangent vectors, each touching at most two neighbouring
knots, so the Gauss–Newton matrix is block tridiagonal (blocks of size
:math:`2\dim M`) and each iteration costs O(n).  Where ``M.jacobi()``
has closed-form differentials of exp and log, the Jacobians follow by the chain
rule through the De Casteljau geodesics (all directions of a segment at once)
and the gradient is exactly :math:`J^T r` (covariant derivative of the residual
where the metric is not the ambient one).  Otherwise derivatives are central finite
differences along orthonormal tangent bases, two colours of knots at a time (an
even and an odd knot never share a residual): :math:`8 \dim M` evaluations of the
residuals per iteration.  The gradient is the finite difference of the scalar
objective (the Riemannian gradient in the bases); the Gauss–Newton matrix uses
the coordinates of the perturbed residuals in the unperturbed bases.
"""

from __future__ import annotations

import copy

import numpy as np

from ..kernels import in_ranges, variational_kernels, writable
from .geodesic_regression import _model

__all__ = ["Problem", "GAUSS_DELTA", "NOISE"]

#: Lowest 3-point Gauss–Legendre node on [0, 1], also the difference spacing.
GAUSS_DELTA = 0.5 - np.sqrt(15.0) / 10.0
_NODES = np.array([GAUSS_DELTA, 0.5, 1.0 - GAUSS_DELTA])
_WEIGHTS = np.array([5.0, 8.0, 5.0]) / 18.0
# Three-point second differences at the spacing of the lowest node: the stencils
# (0, g, 2g), (1/2 - g, 1/2, 1/2 + g), (1 - 2g, 1 - g, 1) start and end at the knots.
_DELTA, _ORDER = GAUSS_DELTA, 2
# Finite-difference step along unit tangent directions (radians on unit-scale manifolds).
_FD_EPS = 1e-5
# Relative gradient at which the iteration stops: the finite-difference noise level.
_GSTOP = 1e-12
#: Residuals below this fraction of the data's steps count as rounding (see
#: ``Problem.efloor``): the gradient's noise is then of its order.
NOISE = 1e-5


def _ex(a, nd):
    a = np.asarray(a)
    return a.reshape(a.shape + (1,) * nd)


class Problem:
    r"""The discrete objective for knots `t`, data `y` (shape ``(n+1, B, *ps)``), weights
    `w` and roughness weight `lam`; ``fixed=True`` keeps ``p = y`` (interpolation) and
    minimises the roughness alone."""

    def __init__(self, M, t, y, w, lam, fixed):
        self.M = M
        self.t = np.asarray(t, dtype=float)
        self.h = np.diff(self.t)
        self.y = y
        self.w = np.asarray(w, dtype=float)
        self.lam = float(lam)
        self.fixed = bool(fixed)
        self.nd = M.point_ndim
        self.model = _model(M)
        # the compiled linearisation (spheres, quaternions), or None
        self.kern = variational_kernels(M)
        self._Ey = None if fixed else self.basis(y)
        n = len(self.h)
        # The residuals are linear in the perturbations on a flat manifold: exact slopes.
        flat = M.is_flat
        self.eps = 1.0 if flat else _FD_EPS
        self.gstop = 1e-15 if flat else _GSTOP
        self.floor = 0.0 if flat else 1e-15
        # The size of the objective the data imply (the squared steps between
        # consecutive data, as data misfit and as roughness): below NOISE^2 times it
        # the objective is rounding, and the gradient is judged against that level,
        # not against the objective itself (exact data: an exact curve is converged).
        step = np.asarray(M.dist(y[:-1], y[1:]), dtype=float) ** 2          # (n, B)
        hh = _ex(self.h, step.ndim - 1)
        rough = np.sum(step / hh ** 3, axis=0) * self.lam
        self.escale = rough if fixed else rough + np.sum(step, axis=0) * float(np.max(self.w))
        self.efloor = (NOISE ** 2) * self.escale
        # With the ambient metric, coordinates in the unperturbed bases differentiate
        # to the covariant derivative, and J^T r is the exact gradient.
        self.ambient = M.ambient_metric
        self.set_rule(_NODES, _WEIGHTS, _DELTA, _ORDER)
        self.jac = M.jacobi()
        self._ratio = self.h[:-1] / self.h[1:] if n > 1 else np.zeros(0)

    def set_rule(self, nodes, weights, delta, order=2):
        """Quadrature nodes and weights on [0, 1], the difference spacing and the order
        of the central second difference (2: 3 points, 4: 5 points)."""
        nodes = np.asarray(nodes, dtype=float)
        offs = np.array([-1.0, 0.0, 1.0]) if order == 2 else np.array([-2.0, -1.0, 0.0, 1.0, 2.0])
        self._coef = np.array([1.0, 1.0]) if order == 2 else np.array([-1.0, 16.0, 16.0, -1.0]) / 12
        self._taus = (nodes[:, None] + delta * offs).ravel()
        self._nq, self._ns = len(nodes), len(offs)
        self._scale = (np.sqrt(self.lam * np.asarray(weights)[:, None] / self.h ** 3)
                       / delta ** 2)                                       # (nq, n)
        self._table()

    def _table(self):
        """The stencils as rows of the compiled kernels' point table: rows 0 and 1
        are the segment's ends (local times 0 and 1, to rounding), row 2 + m the
        De Casteljau point at ``_ktaus[m]`` (each interior time once)."""
        taus = self._taus.reshape(self._nq, self._ns)
        inner, rows = [], np.empty(taus.shape, dtype=np.int64)
        for q, stencil in enumerate(taus):
            for o, tau in enumerate(stencil):
                if abs(tau) <= 1e-12:
                    rows[q, o] = 0
                elif abs(tau - 1.0) <= 1e-12:
                    rows[q, o] = 1
                else:
                    hit = [m for m, x in enumerate(inner) if abs(x - tau) <= 1e-12]
                    if not hit:
                        inner.append(float(tau))
                        hit = [len(inner) - 1]
                    rows[q, o] = 2 + hit[0]
        mid = self._ns // 2
        self._ktaus = np.array(inner)
        self._cen = np.ascontiguousarray(rows[:, mid])
        self._nbr = np.ascontiguousarray(np.delete(rows, mid, axis=1))
        self._kcoef = np.asarray(self._coef, dtype=float)

    def tiled(self, k):
        """This problem for the batch repeated `k` times (``k B`` curves, copy ``j``
        of curve ``b`` at ``j B + b``): one pass linearises `k` perturbed copies."""
        if k == 1:
            return self
        out = copy.copy(self)
        out.y = np.concatenate([self.y] * k, axis=1)
        if self._Ey is not None:
            out._Ey = np.concatenate([self._Ey] * k, axis=2)
        out.escale = np.concatenate([np.atleast_1d(self.escale)] * k)
        out.efloor = np.concatenate([np.atleast_1d(self.efloor)] * k)
        return out

    # geometry --------------------------------------------------------------------
    def basis(self, x):
        """Orthonormal bases of the tangent spaces at `x` (shape ``(*lead, *ps)``):
        shape ``(d, *lead, *ps)``."""
        if self.kern is not None:
            P = x.shape[-1]
            xf = writable(x, float).reshape(-1, P)
            E = np.empty((len(xf), P - 1, P))
            in_ranges(self.kern[2], len(xf), xf, E)
            return np.moveaxis(E, 1, 0).reshape((P - 1,) + x.shape)
        lead = x.shape[:x.ndim - self.nd]
        flat = x.reshape((-1,) + x.shape[x.ndim - self.nd:])
        E = self.model.basis(flat)
        return E.reshape((len(E),) + lead + x.shape[x.ndim - self.nd:])

    def coords(self, base, E, v):
        """Coordinates ``<E_j, v>`` at `base`; shape ``(*lead, d)``."""
        return np.moveaxis(np.asarray(self.M.inner(base[None], E, v[None])), 0, -1)

    def controls(self, p, r):
        """Control points of every segment, shape ``(n, 4, B, *ps)``."""
        M, n = self.M, len(self.h)
        bm = r[1:].copy()
        if n > 1:
            bm[:-1] = M.exp(p[1:n], -_ex(self._ratio, r.ndim - 1) * M.log(p[1:n], r[1:n]))
        return np.stack([p[:-1], r[:-1], bm, p[1:]], axis=1)

    def segment_points(self, p, r, taus):
        """De Casteljau points of every segment at local times `taus`: ``(K, n, B, *ps)``."""
        M = self.M
        c = self.controls(p, r)
        x = [c[:, j] for j in range(4)]
        tt = _ex(np.asarray(taus, dtype=float), r.ndim - self.nd)        # (K, 1, 1)
        for level in range(3):
            x = [M.geodesic(x[j], x[j + 1], tt) for j in range(3 - level)]
        return x[0]

    def second_differences(self, p, r):
        """Centres ``(2, n, B, *ps)`` and scaled residual vectors there."""
        M = self.M
        m = self._ns
        b = self.segment_points(p, r, self._taus)
        b = b.reshape((self._nq, m) + b.shape[1:])
        centre = b[:, m // 2]
        others = np.concatenate([b[:, :m // 2], b[:, m // 2 + 1:]], axis=1)
        u = M.log(centre[:, None], others)                             # (nq, m-1, n, B, ps)
        s = np.tensordot(self._coef, u, axes=(0, 1)) if m > 3 else u[:, 0] + u[:, 1]
        return centre, _ex(self._scale, s.ndim - 2) * s

    def energy(self, p, r):
        """``(data, roughness)`` parts of the objective per knot / segment: ``(n+1, B)``,
        ``(n, B)``."""
        M = self.M
        c, s = self.second_differences(p, r)
        rough = np.sum(M.norm(c, s) ** 2, axis=0)
        if self.fixed:
            data = np.zeros(p.shape[:p.ndim - self.nd])
        else:
            data = _ex(self.w, p.ndim - self.nd - 1) * M.dist(self.y, p) ** 2
        return data, rough

    def total(self, p, r):
        """The objective per curve of the batch, shape ``(B,)``."""
        if self.kern is not None:
            return self._compiled(p, r, False)[0]
        data, rough = self.energy(p, r)
        return data.sum(axis=0) + rough.sum(axis=0)

    def _compiled(self, p, r, jac):
        """The compiled pass (:mod:`manifit.kernels._variational`): the objective per
        curve and, with `jac`, the Gauss-Newton blocks ``(D, U, g)`` and the bases."""
        segments, data, bases = self.kern
        N, n = len(p), len(self.h)
        P = p.shape[-1]
        lead = p.shape[1:-1]
        B = int(np.prod(lead, dtype=np.int64))
        d = P - 1
        s = d if self.fixed else 2 * d
        pf = writable(p, float).reshape(N * B, P)
        rf = writable(r, float).reshape(N * B, P)
        if jac:
            Ep = np.empty((N * B, d, P))
            Er = np.empty((N * B, d, P))
            in_ranges(bases, N * B, pf, Ep)
            in_ranges(bases, N * B, rf, Er)
            DL, U, DR = (np.empty((n * B, s, s)) for _ in range(3))
            gL, gR = np.empty((n * B, s)), np.empty((n * B, s))
        else:
            Ep = Er = np.zeros((1, 1, 1))
            DL = U = DR = np.zeros((1, 1, 1))
            gL = gR = np.zeros((1, 1))
        rough = np.empty(n * B)
        in_ranges(segments, n * B, pf, rf, Ep, Er, B, n, self._ratio, self._ktaus, self._cen,
                  self._nbr, self._kcoef, self._scale, self.fixed, jac, DL, U, DR, gL, gR,
                  rough)
        E = rough.reshape(n, B).sum(axis=0)
        if not self.fixed:
            yf = writable(self.y, float).reshape(N * B, P)
            en = np.empty(N * B)
            if jac:
                Dd, gd = np.empty((N * B, d, d)), np.empty((N * B, d))
            else:
                Dd, gd = np.zeros((1, 1, 1)), np.zeros((1, 1))
            in_ranges(data, N * B, yf, pf, Ep, writable(self.w, float), B, jac, Dd, gd, en)
            E = E + en.reshape(N, B).sum(axis=0)
        E = E.reshape(lead)
        if not jac:
            return (E,)
        D = np.zeros((N, B, s, s))
        D[:-1] += DL.reshape(n, B, s, s)
        D[1:] += DR.reshape(n, B, s, s)
        g = np.zeros((N, B, s))
        g[:-1] += gL.reshape(n, B, s)
        g[1:] += gR.reshape(n, B, s)
        if not self.fixed:
            D[..., :d, :d] += Dd.reshape(N, B, d, d)
            g[..., :d] += gd.reshape(N, B, d)
        E_p = np.moveaxis(Ep.reshape(N, B, d, P), 2, 0).reshape((d,) + p.shape)
        E_r = np.moveaxis(Er.reshape(N, B, d, P), 2, 0).reshape((d,) + p.shape)
        return (E, D.reshape((N,) + lead + (s, s)), U.reshape((n,) + lead + (s, s)),
                g.reshape((N,) + lead + (s,)), E_p, E_r)

    def move(self, p, r, E_p, E_r, step):
        """``p_i <- exp(p_i, sum_j step_j E_p[j])``, same for `r` (step ``(n+1, B, k d)``)."""
        M, d = self.M, len(E_r)
        nd = self.nd
        if self.fixed:
            return p, M.exp(r, np.einsum("jnb...,nbj->nb...", E_r, step[..., :d]))
        del nd
        return (M.exp(p, np.einsum("jnb...,nbj->nb...", E_p, step[..., :d])),
                M.exp(r, np.einsum("jnb...,nbj->nb...", E_r, step[..., d:])))

    # linearisation -----------------------------------------------------------------
    def linearise(self, p, r):
        """Gauss–Newton blocks ``(D, U)``, the gradient ``g`` of ``E/2`` (shape
        ``(n+1, B, k d)``) and the bases: closed-form differentials where
        ``M.jacobi()`` has them, finite differences otherwise."""
        if self.kern is not None:
            return self._compiled(p, r, True)[1:]
        if self.jac is not None:
            return self._linearise_exact(p, r)
        return self._linearise_fd(p, r)

    def evaluate(self, p, r):
        """``(E, D, U, g, E_p, E_r)``: the objective per curve and :meth:`linearise`,
        in one compiled pass where the kernels apply."""
        if self.kern is not None:
            return self._compiled(p, r, True)
        return (self.total(p, r),) + tuple(self.linearise(p, r))

    def _controls_jvp(self, p, r, E_p, E_r):
        """Controls ``(n, 4, B, *ps)`` and their derivatives ``(K, n, 4, B, *ps)`` along
        the directions of every segment: side (knot i, knot i+1) x kind (p, r) x basis."""
        J, n = self.jac, len(self.h)
        d = len(E_r)
        c = self.controls(p, r)
        kinds = (1,) if self.fixed else (0, 1)
        k = len(kinds)
        dc = np.zeros((2 * k * d,) + c.shape)
        dbm = np.zeros((2, d) + r[1:].shape)                  # d b^-_{i+1} / d (p, r)_{i+1}
        if n > 1:
            z = np.zeros_like(E_p[:, 1:n])
            _, dg = J.geodesic_jvp(p[1:n], r[1:n], -_ex(self._ratio, r.ndim - 1),
                                   np.concatenate([E_p[:, 1:n], z]),
                                   np.concatenate([z, E_r[:, 1:n]]))
            dbm[:, :, :-1] = dg.reshape((2, d) + dg.shape[1:])
        dbm[1, :, -1] = E_r[:, n]
        for ki, kind in enumerate(kinds):
            sl = slice(ki * d, (ki + 1) * d)
            sr = slice((k + ki) * d, (k + ki + 1) * d)
            if kind == 0:
                dc[sl, :, 0] = E_p[:, :-1]
                dc[sr, :, 3] = E_p[:, 1:]
            else:
                dc[sl, :, 1] = E_r[:, :-1]
            dc[sr, :, 2] = dbm[kind]
        return c, dc

    def _linearise_exact(self, p, r):
        M, J, nd = self.M, self.jac, self.nd
        N, n = len(p), len(self.h)
        lead = p.shape[1:p.ndim - nd]
        E_p, E_r = self.basis(p), self.basis(r)
        d = len(E_p)
        k = 1 if self.fixed else 2
        c, dc = self._controls_jvp(p, r, E_p, E_r)
        x = [c[:, j][None] for j in range(4)]
        dx = [dc[:, :, j][:, None] for j in range(4)]
        tt = _ex(self._taus, p.ndim)
        for level in range(3):
            nxt = [J.geodesic_jvp(x[j], x[j + 1], tt, dx[j], dx[j + 1]) for j in range(3 - level)]
            x, dx = [a for a, _ in nxt], [b for _, b in nxt]
        m = self._ns
        b = x[0].reshape((self._nq, m) + x[0].shape[1:])
        db = dx[0].reshape((len(dc), self._nq, m) + x[0].shape[1:])
        idx = [i for i in range(m) if i != m // 2]
        centre, dcentre = b[:, m // 2], db[:, :, m // 2]
        u, du = J.log_jvp(centre[:, None], b[:, idx], dcentre[:, :, None], db[:, :, idx])
        coef = self._coef if m > 3 else np.ones(2)
        scale = _ex(self._scale, u.ndim - 3)
        s = scale * np.tensordot(coef, u, axes=(0, 1))
        ds = scale * np.tensordot(coef, du, axes=(0, 2))
        Ds = J.covariant(centre, dcentre, s, ds)
        Ec = self.basis(centre)                                               # (d, nq, n, B, ps)
        cs = np.asarray(M.inner(centre[None], Ec, s[None]))                    # (d, nq, n, B)
        cD = np.asarray(M.inner(centre[None, None], Ec[:, None], Ds[None]))    # (d, K, nq, ...)
        rs = np.moveaxis(cs, (0, 1), (-1, -2)).reshape((n,) + lead + (self._nq * d,))
        Jr = np.moveaxis(cD, (0, 1, 2), (-2, -1, -3)).reshape(
            (n,) + lead + (self._nq * d, len(dc)))
        JL, JR = Jr[..., :k * d], Jr[..., k * d:]
        if self.fixed:
            Jd = rd = None
        else:
            sw = _ex(np.sqrt(self.w), len(lead) + 1)
            lg, dlg = J.log_jvp(self.y, p, None, E_p)
            rd = sw * self.coords(self.y, self._Ey, lg)
            cd = np.asarray(M.inner(self.y[None, None], self._Ey[:, None], dlg[None]))
            Jd = np.zeros((N,) + lead + (d, k * d))
            Jd[..., :d] = _ex(np.sqrt(self.w), len(lead) + 2) * np.moveaxis(cd, (0, 1), (-2, -1))
        D, U, g = _normal_blocks(JL, JR, rs, Jd, rd, N, lead, k * d)
        return D, U, g, E_p, E_r

    def _fd_directions(self, p, r, E, kind, mask, c0, Ec):
        """Central differences along all `d` directions ``E`` (shape ``(d, N, *lead,
        *ps)``) of the points of one kind at the knots of `mask`, in one batched pass
        (the directions and their signs on an axis after the knots): the residual
        derivatives ``(n, *lead, nr, d)``, d(roughness / 2) ``(n, d, *lead)`` and, for
        the knots (``kind == 0``), the data's ``(N, *lead, d, d)`` and ``(N, d, *lead)``."""
        M, nd, eps = self.M, self.nd, self.eps
        d, n = len(E), len(self.h)
        lead = p.shape[1:p.ndim - nd]
        dv = np.moveaxis(np.concatenate([eps * E, -eps * E]), 0, 1) * mask[:, None]
        pp, rr = p[:, None], r[:, None]
        if kind == 0:
            pp = M.exp(pp, dv)
        else:
            rr = M.exp(rr, dv)
        pp, rr = np.broadcast_arrays(pp, rr)
        c, s = self.second_differences(pp, rr)
        res = self.coords(c0[:, :, None], Ec[:, :, :, None], s)      # (nq, n, 2d, *lead, d)
        dres = (res[:, :, :d] - res[:, :, d:]) / (2 * eps)
        dres = np.moveaxis(np.moveaxis(dres, 2, -1), 0, -3)
        dres = dres.reshape((n,) + lead + (self._nq * d, d))          # lead may hold a 0
        rough = np.sum(M.norm(c, s) ** 2, axis=0)                      # (n, 2d, *lead)
        drough = (rough[:, :d] - rough[:, d:]) / (4 * eps)
        if kind != 0:
            return dres, drough, None, None
        y = self.y[:, None]
        lg = M.log(y, pp)
        cd = self.coords(y, self._Ey[:, :, None], lg)                  # (N, 2d, *lead, d)
        dd = np.moveaxis((cd[:, :d] - cd[:, d:]) / (2 * eps), 1, -1)
        en = _ex(self.w, pp.ndim - nd - 1) * M.norm(y, lg) ** 2
        return dres, drough, dd, (en[:, :d] - en[:, d:]) / (4 * eps)

    def _linearise_fd(self, p, r):
        nd = self.nd
        N, n = len(p), len(self.h)
        lead = p.shape[1:p.ndim - nd]
        E_p, E_r = self.basis(p), self.basis(r)
        d = len(E_p)
        kinds = (1,) if self.fixed else (0, 1)
        k = len(kinds)
        c0, _ = self.second_differences(p, r)
        Ec = self.basis(c0)                                                  # (d, 2, n, B, ps)
        nr = self._nq * d
        JL = np.zeros((n,) + lead + (nr, k * d))        # segment i w.r.t. knot i
        JR = np.zeros((n,) + lead + (nr, k * d))        # segment i w.r.t. knot i+1
        Jd = np.zeros((N,) + lead + (d, k * d))
        g = np.zeros((N,) + lead + (k * d,))
        parity = np.arange(N) % 2
        seg_par = np.arange(n) % 2
        for par in (0, 1):
            mask = _ex(parity == par, p.ndim - 1)
            own = seg_par == par                       # segment's left knot has this parity
            for ki, kind in enumerate(kinds):
                cols = slice(ki * d, (ki + 1) * d)
                dres, drough, dd, dn = self._fd_directions(
                    p, r, E_p if kind == 0 else E_r, kind, mask, c0, Ec)
                JL[own, ..., cols] = dres[own]
                JR[~own, ..., cols] = dres[~own]
                gi = np.zeros((N, d) + lead)
                gi[:-1][own] += drough[own]
                gi[1:][~own] += drough[~own]
                if kind == 0:
                    sel = parity == par
                    Jd[sel, ..., cols] = (_ex(np.sqrt(self.w), dd.ndim - 1) * dd)[sel]
                    gi[sel] += dn[sel]
                g[..., cols] += np.moveaxis(gi, 1, -1)
        D = np.zeros((N,) + lead + (k * d, k * d))
        D[:-1] += _tJ(JL) @ JL
        D[1:] += _tJ(JR) @ JR
        D += _tJ(Jd) @ Jd
        U = _tJ(JL) @ JR
        if self.ambient:
            _, s0 = self.second_differences(p, r)
            rs = np.moveaxis(self.coords(c0, Ec, s0), 0, -2).reshape((n,) + lead + (nr,))
            g = np.zeros_like(g)
            g[:-1] += (_tJ(JL) @ rs[..., None])[..., 0]
            g[1:] += (_tJ(JR) @ rs[..., None])[..., 0]
            if not self.fixed:
                rd = _ex(np.sqrt(self.w), len(lead) + 1) * self.coords(
                    self.y, self._Ey, self.M.log(self.y, p))
                g += (_tJ(Jd) @ rd[..., None])[..., 0]
        return D, U, g, E_p, E_r


def _tJ(a):
    return np.swapaxes(a, -1, -2)


def _normal_blocks(JL, JR, rs, Jd, rd, N, lead, s):
    """Gauss–Newton blocks and gradient ``J^T r`` from the residual Jacobians of the
    segments (w.r.t. their left and right knots) and of the data."""
    D = np.zeros((N,) + lead + (s, s))
    D[:-1] += _tJ(JL) @ JL
    D[1:] += _tJ(JR) @ JR
    U = _tJ(JL) @ JR
    g = np.zeros((N,) + lead + (s,))
    g[:-1] += (_tJ(JL) @ rs[..., None])[..., 0]
    g[1:] += (_tJ(JR) @ rs[..., None])[..., 0]
    if Jd is not None:
        D += _tJ(Jd) @ Jd
        g += (_tJ(Jd) @ rd[..., None])[..., 0]
    return D, U, g
