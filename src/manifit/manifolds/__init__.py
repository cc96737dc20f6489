"""Manifolds for manifit: a small interface (:class:`Manifold`) and its implementations.

Points and tangent vectors are plain ndarrays of shape ``(*batch, *point_shape)``;
every operation broadcasts along the leading axes, base point first.
"""

from ._base import Manifold, as_manifold
from ._euclidean import Euclidean
from ._so import SO
from ._spd import SPD
from ._sphere import Sphere

__all__ = ["Manifold", "as_manifold", "Euclidean", "Sphere", "SO", "SPD"]
