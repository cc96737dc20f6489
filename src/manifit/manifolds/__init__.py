"""Manifolds for manifit: a small interface (:class:`Manifold`) and its implementations.

Points and tangent vectors are plain ndarrays of shape ``(*batch, *point_shape)``;
every operation broadcasts along the leading axes, base point first.
"""

from ._base import Manifold
from ._euclidean import Euclidean
from ._fixed_rank import FixedRankPSD, covariance_from_factor, factor_from_covariance
from ._geomstats import from_geomstats
from ._grassmann import Grassmann
from ._hyperbolic import Hyperbolic
from ._kendall import Kendall
from ._product import Product
from ._quaternion import (
    Quaternions,
    from_rotation,
    matrix_from_quaternion,
    quaternion_from_matrix,
    to_rotation,
)
from ._se3 import SE3
from ._so import SO
from ._spd import SPD
from ._sphere import Sphere
from ._user import as_manifold

__all__ = [
    "Manifold",
    "as_manifold",
    "Euclidean",
    "Sphere",
    "SO",
    "SPD",
    "Grassmann",
    "FixedRankPSD",
    "factor_from_covariance",
    "covariance_from_factor",
    "SE3",
    "Quaternions",
    "quaternion_from_matrix",
    "matrix_from_quaternion",
    "from_rotation",
    "to_rotation",
    "Hyperbolic",
    "Kendall",
    "Product",
    "from_geomstats",
]
