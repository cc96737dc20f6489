"""Warning classes raised by manifit.

All warnings derive from :class:`ManifitWarning`, so that a user can silence or
escalate every manifit warning with one filter::

    import warnings, manifit
    warnings.simplefilter("error", manifit.ManifitWarning)
"""

__all__ = ["ManifitWarning", "CutLocusWarning", "AccuracyWarning", "BranchWarning"]


class ManifitWarning(UserWarning):
    """Base class of the warnings issued by manifit.

    Every warning of manifit derives from it, so one filter silences or
    escalates them all.

    Examples
    --------
    >>> import warnings
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> y = [[1.0, 0, 0], [0, 1.0, 0], [-1.0, 0, 0]]                # y[0], y[2] antipodal
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", manifit.ManifitWarning)   # silence all
    ...     curve = manifit.make_smoothing_spline(Sphere(2), [0.0, 1.0, 2.0], y, lam=0.1,
    ...                                   method="blend")
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("error", manifit.ManifitWarning)    # escalate all
    ...     try:
    ...         manifit.make_smoothing_spline(Sphere(2), [0.0, 1.0, 2.0], y, lam=0.1,
    ...                                       method="blend")
    ...     except manifit.ManifitWarning as exc:
    ...         print(type(exc).__name__)
    CutLocusWarning
    """


class CutLocusWarning(ManifitWarning):
    """Data lie at or near a cut locus: a logarithm was taken between points whose
    distance reaches the injectivity radius, so the result depends on a documented
    but arbitrary choice of minimizing geodesic and may change abruptly under a small
    perturbation of the data.

    Examples
    --------
    >>> import warnings
    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> y = np.array([[1.0, 0, 0], [0, 1.0, 0], [-1.0, 0, 0]])   # y[0], y[2] antipodal
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always", manifit.CutLocusWarning)
    ...     curve = manifit.make_smoothing_spline(Sphere(2), [0.0, 1.0, 2.0], y, lam=0.1,
    ...                                   method="blend")
    >>> [w.category.__name__ for w in caught]
    ['CutLocusWarning']
    >>> bool(np.all(np.isfinite(curve(np.linspace(0.0, 2.0, 5)))))
    True
    """


class BranchWarning(ManifitWarning):
    """A direct-log method lifted a datum whose weight matters on another branch
    than the development along the chain of data gives (data that go round a
    closed geodesic, far data wrapped the short way round); ``method="unrolled"``
    carries the data along the chain instead.

    Examples
    --------
    Directions going twice round a great circle, fitted with the direct-log
    ``"blend"`` method, then with ``"unrolled"``, which follows the chain:

    >>> import warnings
    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.arange(30.0)
    >>> a = 2 * 2 * np.pi * t / 29
    >>> y = np.stack([np.cos(a), np.sin(a), 0 * a], axis=-1)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always", manifit.BranchWarning)
    ...     _ = manifit.make_smoothing_spline(Sphere(2), t, y, lam=1.0, method="blend")
    >>> any(w.category is manifit.BranchWarning for w in caught)
    True
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("error", manifit.BranchWarning)
    ...     curve = manifit.make_smoothing_spline(Sphere(2), t, y, lam=1.0, method="unrolled")
    """


class AccuracyWarning(ManifitWarning):
    """The result is defined but computed with reduced accuracy (for example,
    linear-time weights for times whose spacings differ by more than 1e5).

    Examples
    --------
    Turn it into an error where reduced accuracy is not acceptable:

    >>> import warnings
    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.arange(5.0)
    >>> y = np.stack([np.cos(t / 4), np.sin(t / 4)], axis=-1)
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("error", manifit.AccuracyWarning)
    ...     curve = manifit.make_smoothing_spline(Sphere(1), t, y, lam=0.5)
    >>> issubclass(manifit.AccuracyWarning, manifit.ManifitWarning)
    True
    """


def warn(message, category=ManifitWarning):
    """Issue `message` attributed to the first caller outside manifit."""
    import sys
    import warnings

    level, frame = 1, sys._getframe(1)
    while frame is not None and frame.f_globals.get("__name__", "").startswith("manifit"):
        frame = frame.f_back
        level += 1
    warnings.warn(message, category, stacklevel=level)
