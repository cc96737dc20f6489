"""manifit: smooth curves through time-labelled data on Riemannian manifolds.

Fitting functions feel like :mod:`scipy.interpolate`: :func:`make_smoothing_spline`
and :func:`make_interp_spline` return a callable curve; ``lam`` is SciPy's
smoothing parameter (the paper's λ with unit-spaced times is ``lam = 1/λ``).
"""

from . import manifolds
from ._api import METHODS, make_interp_spline, make_smoothing_spline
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
from .methods.geodesic_regression import GeodesicCurve, geodesic_regression
from .methods.tangent_space import TangentSpaceSpline
from .methods.variational import (VariationalConvergenceWarning, VariationalSpline,
                                  fit_variational, objective_value)
from .selection import cross_validate, hat_diagonal, select_lam

from ._version import __version__  # noqa: E402


def _save_method(self, path):
    """Write the curve to a versioned ``.npz`` file (see :func:`manifit.save`);
    ``manifit.load(path)`` reads it back exactly."""
    from .apps.io import save

    return save(self, path)


ManifoldCurve.save = _save_method


_TRAJECTORY = ("Trajectory", "read_tum", "write_tum", "read_kitti", "write_kitti")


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
    "make_smoothing_spline", "make_interp_spline", "METHODS",
    "cross_validate", "select_lam", "hat_diagonal",
    "ManifoldCurve", "BlendedCubicSpline", "CompositeBezierCurve", "BezierLikeCurve",
    "TangentSpaceSpline", "CircleSpline", "UnrolledBlendedSpline", "GeodesicCurve",
    "fit_unrolled", "geodesic_regression", "UnrollingConvergenceWarning",
    "finite_difference_acceleration", "mean_squared_acceleration", "acceleration_norm",
    "objective", "CountingManifold", "set_kernels",
    "CutLocusWarning", "ManifitWarning", "AccuracyWarning", "BranchWarning",
    "angular_velocity", "angular_acceleration", "rotation", "translation",
    "VariationalSpline", "fit_variational", "objective_value", "VariationalConvergenceWarning",
    "Trajectory", "read_tum", "write_tum", "read_kitti", "write_kitti",
    "__version__",
]
