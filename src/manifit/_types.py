"""The names a type checker sees for manifit's string options and search results.

``Method`` and ``Criterion`` are the :class:`typing.Literal` types of the
``method=`` and ``criterion=`` arguments, so that a checker rejects
``method="blendd"`` before anything runs; ``LamSearch`` is what
``curve.lam_search`` holds after ``lam=None``.
"""

from __future__ import annotations

from typing import Literal, NamedTuple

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

#: The method of every fitting function when none is named.  ``"unrolled"`` does
#: not yet meet the bar for the default (``benchmarks/default_method.py``: its
#: objective is <= the blend's on 91 % of 540 random datasets, not 95 %, and 331
#: fits have not settled after the default 3 reference updates).
DEFAULT_METHOD: Method = "blend"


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
