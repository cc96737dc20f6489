"""The private helpers of the core that the applications use, imported in this one place.

Everything else the applications need comes through public names
(``from .. import make_smoothing_spline``, :mod:`manifit.manifolds`,
``manifit._validation``, ``manifit._warnings``), so that this file is the only
one to follow when the core's private modules move.
"""

from .._curves import _bezier_tangent
from .._gcv import _ZERO_FACTOR, _Criterion, _default_grid, _search

__all__ = ["_bezier_tangent", "_Criterion", "_default_grid", "_search", "_ZERO_FACTOR"]
