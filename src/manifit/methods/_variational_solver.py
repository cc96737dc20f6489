r"""The solver of ``method="variational"``: Levenberg–Marquardt with a Newton phase.

Every iteration linearises the residuals of :class:`._variational_lm.Problem`
(closed-form differentials where available) into a block-tridiagonal
Gauss–Newton matrix :math:`J^T J` and the exact gradient :math:`J^T r`, solves
the damped system by block cyclic reduction (O(n)) and moves every knot and
control point along the exponential map.  The damping follows the gain ratio
:math:`\rho` = actual / predicted decrease (Nielsen's rule:
:math:`\mu \leftarrow \mu \max(1/10, 1 - (2\rho - 1)^3)` on success (floor 1/10
 rather than 1/3: on nearly linear problems the damping must fall fast),
:math:`\mu \leftarrow \nu\mu,\ \nu \leftarrow 2\nu` on failure).

Gauss–Newton converges only linearly when the residuals are large on a curved
space (spread data: the neglected term :math:`\sum_k r_k \nabla^2 r_k` is then
comparable to :math:`J^T J`).  Where the gradient of a curve shrinks by less
than a factor 4 per accepted step, the curve switches to Newton steps: the
Hessian is the forward difference of the exact gradient (step 1e-7 along the
orthonormal bases, transported back by the coordinates in the unperturbed bases,
which converges to the Riemannian Hessian at a critical point), three colours of
knots at a time so that its block-tridiagonal structure is kept: :math:`3 k d`
gradient evaluations per Newton iteration.  The damped Newton steps are
accepted only where the objective decreases, so the iteration stays a descent
method.
"""

from __future__ import annotations

import numpy as np

from .._report import report
from ..engine._blocktri import block_tridiagonal_matvec, block_tridiagonal_solve

__all__ = ["levenberg_marquardt"]

_MU0, _MU_MAX = 1e-8, 1e12
# Relative gradient drop per step below which Gauss-Newton counts as slow.
_SLOW = 0.25
# Forward-difference step of the Newton Hessian (the gradient is exact to rounding).
_H_EPS = 1e-7
# A Newton Hessian costs 3 s linearisations (s unknowns a knot, three colours).  On
# the NumPy path, above this many, Gauss-Newton steps come cheaper than one Hessian
# (SO(5): 60 linearisations, 17 of the 18 s of a 10-point fit); compiled, always.
_NEWTON_NUMPY_MAX = 24
# Steps accepted on the model's word once the objective no longer resolves them.
_ROUND = 3
# An objective below (_EXACT eps)^2 times the data's own scale (``prob.escale``) is
# rounding: residuals of 1e-13 of the data's steps, an exact fit (data on a
# geodesic, constant data).  Its gradient is rounding too and measures nothing.
_EXACT = 1e3


def _ex(a, nd):
    a = np.asarray(a)
    return a.reshape(a.shape + (1,) * nd)


def _relative_gradient(D, g, E, floor=0.0):
    """``|g| / (|J|_F sqrt(max(E, floor)))`` (and ``|g|``): at most 1 by Cauchy-Schwarz;
    `floor`, the objective's rounding level, keeps an exact fit from measuring its
    rounding against a zero objective."""
    trace = np.einsum("n...ii->...", D)
    gabs = np.sqrt(np.sum(g ** 2, axis=(0, -1)))
    den = np.sqrt(np.maximum(trace, 0) * np.maximum(np.maximum(E, floor), 0))
    return gabs / np.maximum(den, 1e-300), gabs


def _transported(prob, p, r, E_p, E_r, g1, E_p1, E_r1):
    """Gradient coordinates at a perturbed point, read in the unperturbed bases."""
    M, d = prob.M, len(E_r)
    parts = [(p, E_p, E_p1)] if not prob.fixed else []
    parts.append((r, E_r, E_r1))
    out = []
    for b, (x, E, E1) in enumerate(parts):
        G = np.einsum("jnb...,nbj->nb...", E1, g1[..., b * d:(b + 1) * d])
        out.append(np.moveaxis(np.asarray(M.inner(x[None], E, G[None])), 0, -1))
    return np.concatenate(out, axis=-1)


#: Most points (knots x curves x perturbations) linearised in one pass of the
#: Newton Hessian: the perturbations of a small problem go through one pass
#: (no Python overhead per direction), those of a large one a few at a time.
_NEWTON_POINTS = 1 << 15


def newton_blocks(prob, p, r, E_p, E_r, g, eps=_H_EPS):
    """Blocks ``(D, U)`` of the Hessian of ``E/2`` by forward differences of the exact
    gradient; knots ``i = c mod 3`` are perturbed together (colour ``c``), and as
    many perturbations as :data:`_NEWTON_POINTS` allows are linearised in one pass
    (the batch repeated, :meth:`~._variational_lm.Problem.tiled`)."""
    M = prob.M
    N, s, d = len(p), g.shape[-1], len(E_r)
    B = p.shape[1]
    HD = np.zeros(g.shape + (s,))
    HU = np.zeros((N - 1,) + g.shape[1:] + (s,))
    HL = np.zeros_like(HU)                          # HL[m] = A_{m+1, m}
    colour = np.arange(N) % 3
    jobs = [(c, col) for c in range(3) for col in range(s)]
    per = max(1, min(len(jobs), _NEWTON_POINTS // max(1, N * B)))
    for lo in range(0, len(jobs), per):
        chunk = jobs[lo:lo + per]
        pps, rrs = [], []
        for c, col in chunk:
            mask = _ex(colour == c, p.ndim - 1)
            kind = 1 if prob.fixed else col // d
            E = E_p if kind == 0 else E_r
            dv = np.where(mask, eps * E[col % d], 0.0)
            pp, rr = (M.exp(p, dv), r) if kind == 0 else (p, M.exp(r, dv))
            pps.append(pp)
            rrs.append(rr)
        k = len(chunk)
        _, _, g1, E_p1, E_r1 = prob.tiled(k).linearise(np.concatenate(pps, axis=1),
                                                      np.concatenate(rrs, axis=1))
        for j, (c, col) in enumerate(chunk):
            sl = slice(j * B, (j + 1) * B)
            dg = (_transported(prob, p, r, E_p, E_r, g1[:, sl], E_p1[:, :, sl],
                               E_r1[:, :, sl]) - g) / eps
            own = colour == c
            HD[own, ..., col] = dg[own]
            right = colour[1:] == c                 # row i, perturbed knot i + 1
            HU[right, ..., col] = dg[:-1][right]
            left = colour[:-1] == c                 # row m + 1, perturbed knot m
            HL[left, ..., col] = dg[1:][left]
    D = 0.5 * (HD + np.swapaxes(HD, -1, -2))
    U = 0.5 * (HU + np.swapaxes(HL, -1, -2))
    return D, U


def _limits(prob, s):
    """``(exact, can_newton)`` for `prob` with `s` unknowns a knot: the objective per
    curve below which it is rounding (``_EXACT``), and whether Newton steps may be
    taken (exact differentials, a curved space, a Hessian worth its cost)."""
    exact = (_EXACT * np.finfo(float).eps) ** 2 * np.asarray(prob.escale)
    return exact, (prob.jac is not None and prob.floor > 0
                   and (prob.kern is not None or 3 * s <= _NEWTON_NUMPY_MAX))


def levenberg_marquardt(prob, p, r, max_iter=100, xtol=1e-12):
    r"""Minimise the objective of `prob` from ``(p, r)``; every curve of the batch has its
    own damping, its own switch to Newton steps, and stops on its own.

    A curve stops when its relative gradient reaches the rounding floor
    (``prob.gstop``), when its objective is rounding (at most ``(1e3 eps)^2``
    times the data's scale ``prob.escale``: an exact fit), when an accepted step
    is at most ``xtol`` (times the largest ambient coordinate of the knots, at
    least 1) in the orthonormal coordinates, when no step decreases the objective
    and the predicted decrease is below the rounding floor, or after `max_iter`
    iterations.

    Returns ``(p, r, info)`` with ``info`` a dict of per-curve arrays: ``objective``,
    ``gradient`` (the relative gradient :math:`\|g\| / (\|J\|_F \|r\|)` at the
    returned point, at most 1 by Cauchy–Schwarz), ``gradient_norm`` (:math:`\|g\|`),
    ``iterations`` (accepted steps), ``newton`` (accepted Newton steps) and
    ``converged`` (``gradient <= 1e-8``).
    """
    lead = p.shape[1:p.ndim - prob.nd]
    axes = (0,) + tuple(range(p.ndim - prob.nd, p.ndim))
    # a flat problem is quadratic: Gauss-Newton is Newton, undamped
    mu = np.full(lead, 0.0 if prob.floor == 0 else _MU0)
    nu = np.full(lead, 2.0)
    # the objective and the linearisation at the current point (each trial point is
    # linearised at once: an accepted step needs no second pass)
    E, D, U, g, E_p, E_r = prob.evaluate(p, r)
    active = np.ones(lead, dtype=bool)
    iters = np.zeros(lead, dtype=int)
    nsteps = np.zeros(lead, dtype=int)
    newton = np.zeros(lead, dtype=bool)
    prev = np.full(lead, np.inf)
    nround = np.zeros(lead, dtype=int)
    exact, can_newton = _limits(prob, D.shape[-1])
    for it in range(max_iter + 1):
        grel, gabs = _relative_gradient(D, g, E, prob.efloor)
        active &= ~((grel <= prob.gstop) | (E <= exact))
        if not active.any() or it == max_iter:
            break
        report(it + 1, max_iter, f"iteration {it + 1}, {int(active.sum())} curves active, "
               f"objective {float(np.max(E)):.6g}")
        if can_newton:
            newton |= active & (it >= 2) & (gabs > _SLOW * prev)
        prev = gabs
        Dm, Um = D, U
        if (newton & active).any():
            HD, HU = newton_blocks(prob, p, r, E_p, E_r, g)
            Dm = np.where(_ex(newton, 2)[None], HD, D)
            Um = np.where(_ex(newton, 2)[None], HU, U)
        size = np.maximum(1.0, np.max(np.abs(p), axis=axes))
        diag = np.einsum("n...ii->n...i", D)
        floor = 1e-15 * np.max(diag, axis=(0, -1))
        while True:
            damp = _ex(mu, 1)[None] * np.maximum(diag, _ex(floor, 1)[None])
            step = block_tridiagonal_solve(Dm + damp[..., None] * np.eye(D.shape[-1]), Um, -g)
            step = np.where(np.isfinite(step), step, 0.0)
            pred = -np.sum(step * g, axis=(0, -1)) - 0.5 * np.sum(
                step * block_tridiagonal_matvec(Dm, Um, step), axis=(0, -1))
            p1, r1 = prob.move(p, r, E_p, E_r, step)
            trial = prob.evaluate(p1, r1)
            E1 = trial[0]
            ok = active & (E1 < E)
            # Below the rounding of E the objective cannot rank the steps: trust the
            # model's decrease (exact on flat spaces; at most _ROUND times elsewhere).
            flat = prob.floor == 0
            rounding = (active & ~ok & (2 * np.abs(pred) <= 1e-13 * E)
                        & (E1 <= E * (1 + 1e-13)) & (flat | (nround < _ROUND)))
            nround += rounding
            ok |= rounding
            stuck = active & ~ok & (mu >= _MU_MAX)
            tiny = active & ~ok & (2 * np.abs(pred) <= prob.floor * np.maximum(E, 1e-300))
            if ok.any():
                rho = np.where(pred > 0, (E - E1) / np.maximum(2 * pred, 1e-300), 0.5)
                fac = np.maximum(0.1, 1.0 - (2.0 * np.minimum(rho, 1.0) - 1.0) ** 3)
                mu = np.where(ok, np.where(mu > 0, np.maximum(mu * fac, 1e-15), 0.0), mu)
                nu = np.where(ok, 2.0, nu)
                sel = _ex(ok, prob.nd)[None]
                p, r = np.where(sel, p1, p), np.where(sel, r1, r)
                E = np.where(ok, E1, E)
                D = np.where(_ex(ok, 2)[None], trial[1], D)
                U = np.where(_ex(ok, 2)[None], trial[2], U)
                g = np.where(_ex(ok, 1)[None], trial[3], g)
                E_p = np.where(sel[None], trial[4], E_p)
                E_r = np.where(sel[None], trial[5], E_r)
                iters += ok
                nsteps += ok & newton
                small = ok & (np.max(np.abs(step), axis=(0, -1)) <= xtol * size)
                active &= ~small
            fail = active & ~ok & ~stuck & ~tiny
            mu = np.where(fail, np.where(mu > 0, mu * nu, _MU0), mu)
            nu = np.where(fail, 2.0 * nu, nu)
            active &= ~(stuck | tiny)
            if ok.any() or not fail.any():
                break
    info = {"objective": E, "gradient": grel, "gradient_norm": gabs, "iterations": iters,
            "newton": nsteps, "converged": grel <= 1e-8}
    return p, r, info
