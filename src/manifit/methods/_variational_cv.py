r"""Cross-validation of the exact fit (``method="variational"``): the influence of
each datum on the minimiser, from the Gauss–Newton system at the optimum.

At a minimiser :math:`x^*(y)` of :math:`E(x; y) = \sum_i w_i d^2(p_i, y_i) + R(x)`
the optimality condition :math:`\nabla_x E = 0` holds for every :math:`y`;
differentiating it, :math:`dx^*/dy_i = -H^{-1}\,\partial^2 E/\partial x\,\partial y_i`.
With the Gauss–Newton Hessian :math:`H \approx J^T J` and the data residual
:math:`r_i = \sqrt{w_i}\log_{y_i} p_i` (whose derivative in :math:`y_i` is
:math:`-\sqrt{w_i}` times its derivative in :math:`p_i`, transported, to first order
in the residual), the influence of datum :math:`i` on its own fitted value, in an
orthonormal basis of :math:`T_{y_i}`, is the :math:`d \times d` block

.. math::

    S_i = w_i\, J_i\, [(J^T J)^{-1}]_{p_i p_i}\, J_i^T ,
    \qquad J_i = \partial \log_{y_i} p_i / \partial p_i ,

the diagonal block of the hat matrix.  :math:`J^T J` is block tridiagonal, so the
diagonal blocks of its inverse cost O(n) (selected inversion,
:func:`manifit.kernels._blocktri.inverse_diagonal`).  In :math:`\mathbb R^m` the
objective is quadratic, :math:`J_i = I`, and :math:`S_i` is the smoothing spline's
hat diagonal :math:`S_{ii} I` exactly; on a manifold the neglected terms are of
order curvature x residual.

The criteria, as SciPy's (unweighted residuals, the trace per coordinate):

.. math::

    \mathrm{GCV} = \frac{N \sum_i \|\log_{y_i} p_i\|^2}{(N - \operatorname{tr} S / d)^2},
    \qquad
    \mathrm{LOO} = \frac1N \sum_i \|(I - S_i)^{-1} \log_{y_i} p_i\|^2 ,

the latter the leave-one-out residual of a linear smoother, exact in
:math:`\mathbb R^m` (a brute-force refit without datum :math:`i` gives the same
value) and a Gauss–Newton approximation elsewhere.  Several curves of a batch add
their numerators and traces (one ``lam`` for the batch).
"""

from __future__ import annotations

import numpy as np

from ..engine._blocktri import block_tridiagonal_inverse_diagonal

__all__ = ["influence", "exact_scores", "score_parts", "combine_scores"]


def influence(prob, p, r, lin=None):
    r"""``(S, res)``: the influence blocks ``S`` (N, B, d, d) of every datum on its fitted
    value and the data residuals ``res`` (N, B, d), both in orthonormal bases of the
    tangent spaces at the data; ``lin`` the problem's linearisation at ``(p, r)``
    (computed if None).  Interpolation (``prob.fixed``) has ``S = I``."""
    N = len(p)
    lead = p.shape[1:p.ndim - prob.nd]
    Ey = prob.basis(prob.y)
    d = len(Ey)
    lg = prob.M.log(prob.y, p)
    res = prob.coords(prob.y, Ey, lg).reshape((N, -1, d))
    if prob.fixed:
        S = np.broadcast_to(np.eye(d), res.shape + (d,)).copy()
        return S, res
    if prob.floor == 0:
        # flat: the smoothing spline's own hat diagonal (Hutchinson-de Hoog, O(n))
        from ..engine import SplineFactor

        h = SplineFactor(prob.t, prob.w, prob.lam).hat_diagonal()
        S = h.reshape((N, 1, 1, 1)) * np.eye(d)
        return np.broadcast_to(S, res.shape + (d,)).copy(), res
    if lin is None:
        lin = prob.linearise(p, r)
    D, U, _, E_p, _ = lin
    s = D.shape[-1]
    Sig = block_tridiagonal_inverse_diagonal(D, U)[..., :d, :d]          # (N, *lead, d, d)
    # J_i: the derivative of log_{y_i}(p_i) along the basis E_p, in the basis at y_i
    jac = prob.jac
    if jac is not None:
        _, dlg = jac.log_jvp(prob.y, p, None, E_p)                         # (d, N, *lead, ps)
        Ji = np.moveaxis(np.asarray(prob.M.inner(prob.y[None, None], Ey[:, None],
                                                 dlg[None])), (0, 1), (-2, -1))
    else:
        # without closed-form differentials: the coordinates of the bases
        # themselves (the differential of the log is the identity to first order)
        Ji = np.moveaxis(np.asarray(prob.M.inner(prob.y[None, None], Ey[:, None],
                                                 E_p[None])), (0, 1), (-2, -1))
    del s
    w = prob.w.reshape((N,) + (1,) * (len(lead) + 2))
    S = w * (Ji @ Sig @ np.swapaxes(Ji, -1, -2))
    return S.reshape((N, -1, d, d)), res


def score_parts(prob, p, r, lin=None):
    """The additive parts of the criteria of the fit ``(p, r)`` of `prob`:
    ``[num, trace, dof, loo_num]`` (squared residuals, trace of the hat matrix,
    number of coordinates ``B d``, squared leave-one-out residuals), all nan
    where undefined (interpolation: no residual to score).  Factors of a
    product and metric scalings combine by adding (see :func:`combine_scores`)."""
    if prob.fixed:
        return np.full(4, np.nan)
    S, res = influence(prob, p, r, lin)
    B, d = res.shape[1], res.shape[2]
    trace = float(np.trace(S, axis1=-2, axis2=-1).sum())
    num = float(np.sum(res * res))
    try:
        with np.errstate(divide="ignore", invalid="ignore"):
            loo_res = np.linalg.solve(np.eye(d) - S, res[..., None])[..., 0]
        loo = float(np.sum(loo_res * loo_res))
    except np.linalg.LinAlgError:
        loo = np.nan
    return np.array([num, trace, float(B * d), loo])


def combine_scores(parts, N):
    """``{"gcv", "loo", "trace"}`` from :func:`score_parts` (summed over factors):
    as SciPy's criteria, the trace per coordinate."""
    num, trace, dof, loo = (float(x) for x in parts)
    tr = trace / dof if dof > 0 else 0.0            # an empty batch: no residual
    den = N - tr
    gcv = N * num / den ** 2 if den > 0 else np.nan
    return {"gcv": gcv, "loo": loo / N if np.isfinite(loo) else np.nan, "trace": tr}


def exact_scores(prob, p, r, lin=None):
    """``{"gcv": ..., "loo": ..., "trace": ...}`` of the fit ``(p, r)`` of `prob` (see
    the module notes); nan where undefined (interpolation: no residual to score)."""
    N = len(p)
    if prob.fixed:
        return {"gcv": np.nan, "loo": np.nan, "trace": float(N)}
    return combine_scores(score_parts(prob, p, r, lin), N)
