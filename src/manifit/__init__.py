"""manifit: smooth curves through time-labelled data on Riemannian manifolds."""

from . import manifolds
from ._warnings import CutLocusWarning, ManifitWarning

__version__ = "0.1.0"

__all__ = ["manifolds", "CutLocusWarning", "ManifitWarning", "__version__"]
