"""The blended cubic spline family: the paper's blend (``"blend"``) and the unrolled
blend with moving references (``"unrolled"``)."""

from .blend import BlendedCubicSpline, fit_blend
from .unrolled import UnrolledBlendedSpline, UnrollingConvergenceWarning, fit_unrolled, unrolled_spline

__all__ = ["BlendedCubicSpline", "fit_blend", "UnrolledBlendedSpline",
           "UnrollingConvergenceWarning", "fit_unrolled"]

#: Method names of this family and what they are.
METHODS = {
    "blend": "blended cubic spline (Definition 5.5, Algorithms 3-4)",
    "unrolled": "blended cubic spline with data unrolled along the chain of reference "
                "points, which move onto the curve (beyond the paper, Section 8)",
}


def _fit_unrolled(M, t, y, w, lam, truncation, bc=None):
    return unrolled_spline(M, t, y, w, lam, bc=bc)


FITTERS = {"blend": fit_blend, "unrolled": _fit_unrolled}
#: Method names of this family and their curve classes.
CURVES = {"blend": BlendedCubicSpline, "unrolled": UnrolledBlendedSpline}
