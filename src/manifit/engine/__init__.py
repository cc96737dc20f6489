r"""The Euclidean engine: cubic smoothing splines as composite cubic Bézier curves.

Every method of manifit reduces, in each tangent space it works in, to one
Euclidean problem: for strictly increasing times :math:`t_0 < \dots < t_n`
(spacings :math:`h_i = t_{i+1} - t_i`), weights :math:`w_i > 0` and
:math:`\mathrm{lam} \ge 0`, find the curve :math:`f \in H^2(t_0, t_n)` that minimises

.. math::

    \sum_{i=0}^n w_i \|y_i - f(t_i)\|^2 + \mathrm{lam} \int_{t_0}^{t_n} \|f''(t)\|^2\,dt ,

exactly the problem of :func:`scipy.interpolate.make_smoothing_spline`.  The
paper's problem (1) with unit-spaced times puts its λ on the data term instead:
``lam = 1/λ`` (``lam = h**3/λ`` for a uniform spacing ``h``).

Derivation (Reinsch form, Green & Silverman 1994, §2.3)
--------------------------------------------------------
The minimiser is a natural cubic spline with knots :math:`t_i`.  Write
:math:`g_i = f(t_i)` and :math:`\gamma_i = f''(t_i)`, :math:`\gamma_0 = \gamma_n = 0`.
A piecewise cubic with these values is :math:`C^2` iff :math:`Q^T g = R \gamma`,
where :math:`Q \in \mathbb{R}^{(n+1)\times(n-1)}` has, in column :math:`j`
(:math:`1 \le j \le n-1`), the entries :math:`1/h_{j-1}`,
:math:`-1/h_{j-1} - 1/h_j`, :math:`1/h_j` in rows :math:`j-1, j, j+1`, and
:math:`R` is tridiagonal with :math:`R_{jj} = (h_{j-1} + h_j)/3`,
:math:`R_{j,j+1} = h_j/6`.  Then :math:`\int f''^2 = \gamma^T R \gamma` and the
objective becomes :math:`(y - g)^T W (y - g) + \mathrm{lam}\, \gamma^T R \gamma`
with :math:`W = \mathrm{diag}(w)`.  Its stationarity conditions give

.. math::

    (R + \mathrm{lam}\, Q^T W^{-1} Q)\,\gamma = Q^T y, \qquad
    g = y - \mathrm{lam}\, W^{-1} Q \gamma ,

the Reinsch normal equations.  They square the conditioning of ``Q`` (entries
``1/h``) and lose every digit when two times nearly coincide, so manifit solves
the equivalent saddle-point system in :math:`(g, \eta = \mathrm{lam}\,\gamma)`,

.. math::

    W g + Q \eta = W y, \qquad Q^T g - R\eta/\mathrm{lam} = 0 ,

with the unknowns interleaved so that it is banded (3 sub- and super-diagonals),
by banded LU with partial pivoting and one step of iterative refinement: O(n) per
right-hand side, at rounding level against a 40-digit reference for ordinary
spacings and for ``lam`` up to 1e12, where SciPy's B-spline solve loses digits.
``lam = inf`` (:math:`R\eta/\mathrm{lam} = 0`) is the weighted least-squares
straight line, solved in closed form; ``lam = 0`` is the interpolating natural
spline :math:`R\gamma = Q^T y`, :math:`g = y`, solved exactly.

Bézier form.  On :math:`[t_i, t_{i+1}]` the spline is the cubic Bézier curve with
control points :math:`(g_i, b_i^+, b_{i+1}^-, g_{i+1})`, where, with the knot
slopes :math:`f'(t_i)`,

.. math::

    b_i^+ = g_i + \tfrac{h_i}{3} f'(t_i)
          = \tfrac{2 g_i + g_{i+1}}{3} - \tfrac{h_i^2}{18}(2\gamma_i + \gamma_{i+1}),
    \qquad
    b_{i+1}^- = g_{i+1} - \tfrac{h_i}{3} f'(t_{i+1})
              = \tfrac{g_i + 2 g_{i+1}}{3} - \tfrac{h_i^2}{18}(\gamma_i + 2\gamma_{i+1})

(the second forms, used in the code, need no division by :math:`h_i`).

At an inner knot the junction point is the :math:`C^1` combination
:math:`g_i = (h_i b_i^- + h_{i-1} b_i^+)/(h_{i-1} + h_i)` (the paper's (17) and
(38) for :math:`h_{i-1} = h_i`).  The unknowns are stored in the paper's order
:math:`X = (p_0, b_0^+, b_1^-, b_1^+, \dots, b_{n-1}^-, b_{n-1}^+, b_n^-, p_n)`
(:math:`2n+2` rows; row :math:`2i` is :math:`b_i^-` and row :math:`2i+1` is
:math:`b_i^+` for :math:`1 \le i \le n-1`).  Since every row is a linear function
of the data that reproduces constants, ``X = weights @ y`` with rows of
``weights`` summing to one: the paper's (28) and the basis of the manifold methods.
(The paper's Appendix A.2 prints these matrices with typos, see the errata page
of the documentation; this derivation replaces it and is checked against SciPy in
the test suite.)

Modules
-------
``_bands``
    the banded matrices ``Q``, ``R`` and the saddle-point system;
``_factor``
    :class:`SplineFactor`, the one factorisation per ``(t, w, lam)``: solves,
    controls, dense weights, hat diagonal and cross-validation residuals;
``_windowed``
    :class:`WindowedWeights`, rows of the weight matrix on the windows of data
    they weigh (linear-time lifting);
``_blocks``
    the block factorisation of the saddle-point system and its selected
    inverse (the hat diagonal, and the windowed rows for spread data);
``_boundary``
    :class:`BoundaryFactor`: SciPy's end conditions (``bc_type``: clamped,
    given derivatives, not-a-knot, periodic) as a rank-2 or rank-3 correction of
    the natural spline, for interpolation and smoothing;
``_hat``
    the Hutchinson–de Hoog selected inverse of the Reinsch form (at ``lam = 0``);
``_scipy_gcv``
    SciPy's own GCV score, operation for operation (``select_lam(lams="scipy")``);
``_blocktri``
    block-tridiagonal solves (the Gauss-Newton steps of ``"variational"``);
``_bezier``
    the Bézier form: controls from knots, C¹ junctions, evaluation;
``_direct``
    the spline of Euclidean data in one compiled pass (Reinsch form), the
    pieces of the GCV and leave-one-out scores in one compiled pass (block form),
    and the arrays and evaluation of a blended spline on a Euclidean space.

No other part of manifit factors a banded matrix.
"""

from ._bands import line_leverages
from ._boundary import BoundaryCondition, BoundaryFactor
from ._bezier import (bernstein3, bezier_controls, bezier_eval, controls_from_knots,
                      controls_from_rows, junction, segment_controls)
from ._factor import (SplineFactor, fit_controls, knot_values_and_second, knot_values_and_slopes,
                      weight_matrix)
from ._direct import (blend_arrays, blend_call_flat, blend_eval_flat, score_parts,
                      smoothing_knots, spline_controls)
from ._windowed import DEFAULT_TOL, WindowedWeights, reference_blocks

__all__ = ["SplineFactor", "BoundaryFactor", "BoundaryCondition", "WindowedWeights",
           "reference_blocks", "DEFAULT_TOL",
           "fit_controls", "knot_values_and_second", "knot_values_and_slopes", "weight_matrix",
           "controls_from_knots", "bezier_controls", "controls_from_rows", "segment_controls",
           "junction", "bernstein3", "bezier_eval", "line_leverages", "smoothing_knots",
           "spline_controls", "blend_arrays", "blend_eval_flat", "blend_call_flat", "score_parts"]
