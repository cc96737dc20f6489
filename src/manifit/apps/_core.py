"""The private helpers of the core that the applications use, imported in this one place.

Everything else the applications need comes from the core's modules by their
public names (:mod:`manifit._api`, :mod:`manifit.methods`, :mod:`manifit.selection`,
:mod:`manifit.manifolds`, ``manifit._validation``, ``manifit._warnings``), never
through the package facade, so that no import circle forms.
"""

from ..engine import bezier_eval as _bezier_tangent
from ..selection._criteria import _ZERO_FACTOR, _Criterion
from ..selection._developed import _SETTLE, OUTER_MAX, developed_data
from ..selection._search import _default_grid, _search

__all__ = ["_bezier_tangent", "_Criterion", "_default_grid", "_search", "_ZERO_FACTOR",
           "developed_data", "OUTER_MAX", "_SETTLE"]
