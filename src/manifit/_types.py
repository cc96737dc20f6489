"""The names a type checker sees for manifit's string options and search results.

``Method`` and ``Criterion`` are the :class:`typing.Literal` types of the
``method=`` and ``criterion=`` arguments, so that a checker rejects
``method="blendd"`` before anything runs; ``LamSearch`` is what
``curve.lam_search`` holds after ``lam=None``.
"""

from __future__ import annotations

from typing import Any, Literal, NamedTuple, Union

import numpy as np
from numpy.typing import NDArray

__all__ = ["Method", "Criterion", "LamSearch", "DEFAULT_METHOD"]

#: The fitting methods, the keys of :data:`manifit.METHODS` (a test keeps the two
#: equal).
Method = Literal["blend", "bezier", "bezier-midpoint", "bl1", "bl2", "tangent", "unwrap",
                 "unrolled", "variational"]

#: The criteria of ``lam=None``, :func:`manifit.select_lam` and
#: :func:`manifit.cross_validate`.
Criterion = Literal["gcv", "loo", "kfold"]

# What the API pages and help() show of the two aliases (typing caches a Literal:
# the same one written elsewhere shares this text).
Method.__doc__ = ("The names of the fitting methods, the type of ``method=``: the keys of "
                  ":data:`manifit.METHODS`.")
Criterion.__doc__ = ("The criteria of ``lam=None``, the type of ``criterion=``: generalized "
                     "cross-validation, leave-one-out, k-fold.")

#: How ``lam=None`` scores a candidate (``lam_search=``).
LamSearchMode = Literal["developed", "refit"]

#: The end conditions, ``bc_type=`` (SciPy's spellings): one name for both ends,
#: or a pair ``(start, end)`` of names and ``(order, value)`` pairs.
BCType = Union[Literal["natural", "not-a-knot", "clamped", "periodic"], tuple[Any, Any],
               list[Any]]

#: The method of every fitting function when none is named.  It is the minimiser
#: of objective (1) itself among C^1 composite cubic Bezier curves, which follows
#: data that wrap (rotations and directions turning by up to pi between samples)
#: and whose ``lam=None`` scores the curve it returns
#: (``benchmarks/default_method.py``); the paper's blended spline is
#: ``method="blend"``.
DEFAULT_METHOD: Method = "variational"


class LamSearch(NamedTuple):
    """The search of the smoothing parameter: values, scores and criterion.

    What ``curve.lam_search`` holds after ``lam=None`` chose ``curve.lam``; a
    named tuple, so that ``lams, scores, criterion = curve.lam_search`` unpacks
    it as well.

    Parameters
    ----------
    lams : ndarray
        The values of ``lam`` searched (sorted).
    scores : ndarray
        The criterion at each of them (``nan`` where undefined).
    criterion : {"gcv", "loo", "kfold"}
        The criterion minimised.

    Examples
    --------
    The search of a fit with ``lam=None``:

    >>> import numpy as np
    >>> import manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.arange(8.0)
    >>> y = np.stack([np.cos(t / 3), np.sin(t / 3), 0.1 * np.cos(t)], axis=-1)
    >>> y /= np.linalg.norm(y, axis=-1, keepdims=True)
    >>> search = manifit.make_smoothing_spline(Sphere(2), t, y).lam_search
    >>> search.criterion, len(search.lams) == len(search.scores)
    ('gcv', True)
    >>> lams, scores, criterion = search
    """

    lams: NDArray[np.float64]
    scores: NDArray[np.float64]
    criterion: Criterion


LamSearch.lams.__doc__ = "The values of ``lam`` searched (sorted)."
LamSearch.scores.__doc__ = "The criterion at each value searched (``nan`` where undefined)."
LamSearch.criterion.__doc__ = 'The criterion minimised: "gcv", "loo" or "kfold".'
