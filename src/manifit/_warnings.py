"""Warning classes raised by manifit.

All warnings derive from :class:`ManifitWarning`, so that a user can silence or
escalate every manifit warning with one filter::

    import warnings, manifit
    warnings.simplefilter("error", manifit.ManifitWarning)
"""

__all__ = ["ManifitWarning", "CutLocusWarning", "AccuracyWarning", "BranchWarning"]


class ManifitWarning(UserWarning):
    """Base class of the warnings issued by manifit."""


class CutLocusWarning(ManifitWarning):
    """Data lie at or near a cut locus: a logarithm was taken between points whose
    distance reaches the injectivity radius, so the result depends on a documented
    but arbitrary choice of minimizing geodesic and may change abruptly under a small
    perturbation of the data."""


class BranchWarning(ManifitWarning):
    """A direct-log method lifted a datum whose weight matters on another branch
    than the development along the chain of data gives (data that go round a
    closed geodesic, far data wrapped the short way round); ``method="unrolled"``
    carries the data along the chain instead."""


class AccuracyWarning(ManifitWarning):
    """The result is defined but computed with reduced accuracy (for example,
    linear-time weights for times whose spacings differ by more than 1e5)."""


def warn(message, category=ManifitWarning):
    """Issue `message` attributed to the first caller outside manifit."""
    import sys
    import warnings

    level, frame = 1, sys._getframe(1)
    while frame is not None and frame.f_globals.get("__name__", "").startswith("manifit"):
        frame = frame.f_back
        level += 1
    warnings.warn(message, category, stacklevel=level)
