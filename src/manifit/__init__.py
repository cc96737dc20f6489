"""manifit: smooth curves through time-labelled data on Riemannian manifolds.

Fitting functions feel like :mod:`scipy.interpolate`: :func:`make_smoothing_spline`
and :func:`make_interp_spline` return a callable curve; ``lam`` is SciPy's
smoothing parameter (the paper's λ with unit-spaced times is ``lam = 1/λ``).
"""

from __future__ import annotations

import os as _os
import typing as _typing

from . import manifolds
from ._api import DEFAULT_METHOD, METHODS, make_interp_spline, make_smoothing_spline
from ._types import Criterion, LamSearch, Method
from ._diagnostics import (CountingManifold, acceleration_norm,
                           finite_difference_acceleration, mean_squared_acceleration,
                           objective)
from ._warnings import AccuracyWarning, BranchWarning, CutLocusWarning, ManifitWarning
from .kernels import set_kernels
from .methods._curve import ManifoldCurve
from .methods._rigid import angular_acceleration, angular_velocity, rotation, translation
from .methods.bezier_like import BezierLikeCurve
from .methods.blended import (BlendedCubicSpline, UnrolledBlendedSpline,
                              UnrollingConvergenceWarning, fit_unrolled)
from .methods.circle import CircleSpline
from .methods.composite_bezier import CompositeBezierCurve
from .methods._factorwise import FactorCurve
from .methods.geodesic_regression import GeodesicCurve, geodesic_regression
from .methods.tangent_space import TangentSpaceSpline
from .methods.variational import (VariationalConvergenceWarning, VariationalSpline,
                                  fit_variational, objective_value)
from .selection import cross_validate, hat_diagonal, select_lam

from ._version import __version__  # noqa: E402


def _save_method(self: ManifoldCurve, path: str | _os.PathLike[str] | _typing.BinaryIO) -> None:
    """Write the curve to a versioned ``.npz`` file (see :func:`manifit.save`).

    Parameters
    ----------
    path : str, os.PathLike or binary file object
        Destination, written as given (``.npz`` is customary); see
        :func:`manifit.save` for the atomic replacement of an existing file.

    Returns
    -------
    None
        The curve is written to `path`; ``manifit.load(path)`` reads it back exactly.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> y = np.stack([np.cos(t), np.sin(t)], axis=-1)
    >>> curve = manifit.make_smoothing_spline(Sphere(1), t, y, lam=1e-3)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     path = os.path.join(d, "curve.npz")
    ...     curve.save(path)
    ...     back = manifit.load(path)
    >>> np.array_equal(back(t), curve(t))
    True
    """
    from .apps.io import save

    return save(self, path)


# Attached here (not in the class body) so that the core never imports the
# applications; ManifoldCurve declares `save` for type checkers (under TYPE_CHECKING).
setattr(ManifoldCurve, "save", _save_method)


_TRAJECTORY = ("Trajectory", "read_tum", "write_tum", "read_kitti", "write_kitti", "read_euroc")


def __getattr__(name):
    # The applications load on first use: ``import manifit`` imports neither
    # matplotlib nor the file and command-line code.
    if name in ("load", "save", "CurveFileError"):
        from .apps import io

        return getattr(io, name)
    if name in _TRAJECTORY:
        from .apps import trajectory

        return getattr(trajectory, name)
    if name == "plot":
        import importlib

        return importlib.import_module(".plot", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | {"load", "save", "plot", "CurveFileError", *_TRAJECTORY})


__all__ = [
    "manifolds", "plot", "load", "save", "CurveFileError",
    "make_smoothing_spline", "make_interp_spline", "METHODS", "DEFAULT_METHOD", "Method",
    "Criterion", "LamSearch", "cross_validate", "select_lam", "hat_diagonal",
    "ManifoldCurve", "BlendedCubicSpline", "CompositeBezierCurve", "BezierLikeCurve",
    "TangentSpaceSpline", "CircleSpline", "UnrolledBlendedSpline", "GeodesicCurve", "FactorCurve",
    "fit_unrolled", "geodesic_regression", "UnrollingConvergenceWarning",
    "finite_difference_acceleration", "mean_squared_acceleration", "acceleration_norm",
    "objective", "CountingManifold", "set_kernels",
    "CutLocusWarning", "ManifitWarning", "AccuracyWarning", "BranchWarning",
    "angular_velocity", "angular_acceleration", "rotation", "translation",
    "VariationalSpline", "fit_variational", "objective_value", "VariationalConvergenceWarning",
    "Trajectory", "read_tum", "write_tum", "read_kitti", "write_kitti", "read_euroc",
    "__version__",
]
