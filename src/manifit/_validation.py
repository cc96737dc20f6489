"""Input checking shared by every entry point of manifit.

:func:`check_problem` checks a fitting problem once, at the API boundary (the
manifold, the times, the data, the weights, ``lam`` and the options every fit
shares), and returns it as a :class:`Problem`; below the boundary the functions
take checked arguments and check nothing again.  One helper per argument does
the work (:func:`check_times`, :func:`check_data`, ...).

Two tolerances have two names: the *truncation* of the Euclidean weights
(the ``tol`` of :func:`manifit.make_smoothing_spline`: weights below ``tol``
times the largest of their row are dropped, in ``[0, 1)``,
:func:`check_truncation`) and a *convergence* tolerance of an iteration (the
``tol`` of :func:`manifit.fit_unrolled`, on the reference steps, ``>= 0``,
:func:`check_convergence`).

Messages follow one template: the argument in backticks, "must", and the
offending value or index.  Bad values raise ``ValueError``, wrong types
``TypeError``; no ``assert`` on user input.
"""

from __future__ import annotations

import numbers
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from .manifolds import Manifold

__all__ = []

#: Tolerance of the on-manifold check applied to data at the API boundary.
ON_MANIFOLD_ATOL = 1e-6


class Problem(NamedTuple):
    """A checked fitting problem (:func:`check_problem`)."""

    #: The manifold (a :class:`~manifit.manifolds.Manifold`).
    M: Any
    #: Strictly increasing finite times, in seconds for ``datetime64`` times.
    t: NDArray[np.float64]
    #: Finite data on `M`, shape ``(n+1, *batch, *M.point_shape)``.
    y: NDArray[np.float64]
    #: Positive finite weights, shape ``(n+1,)``.
    w: NDArray[np.float64]
    #: The smoothing parameter ``>= 0`` (None: not given).
    lam: float | None
    #: The ``datetime64`` of time 0 for ``datetime64`` times, else None.
    origin: Any = None
    #: The truncation of the Euclidean weights (None: not asked).
    truncation: float | None = None

    def stamp(self, curve):
        """`curve` with the time origin of the problem recorded on it."""
        from ._times import stamp_time_origin

        return stamp_time_origin(curve, self.origin)


def check_problem(M: Any, t: ArrayLike, y: ArrayLike, w: ArrayLike | None = None,
                  lam: Any = None, *, need_lam: bool = False, truncation: Any = None,
                  origin: Any = "t[0]") -> Problem:
    """The checked problem of an entry point, in the order of its arguments.

    `M` becomes a manifold (:func:`~manifit.manifolds.as_manifold`); `t` may be
    ``datetime64``: seconds from `origin` (by default ``t[0]``; a fitted curve's
    ``time_origin``, where None refuses them); `y` may be
    ``scipy`` rotations (:func:`coerce_data`); ``w = None`` gives ones; `lam`
    may be None unless `need_lam`; `truncation` (when given) is the weights'
    ``tol`` (:func:`check_truncation`).
    """
    from ._times import times_to_seconds
    from .manifolds import as_manifold

    M = as_manifold(M)
    t, origin = times_to_seconds(t, origin=origin)
    t = check_times(t)
    y = check_data(M, coerce_data(M, y), len(t))
    w = check_weights(w, len(t))
    if truncation is not None:
        truncation = check_truncation(truncation)
    if lam is not None or need_lam:
        lam = check_lam(lam)
    return Problem(M, t, y, w, lam, origin, truncation)


def _as_float_array(x, name):
    if isinstance(x, (str, bytes)):
        raise TypeError(f"`{name}` must be array_like of real numbers; got {type(x).__name__}.")
    try:
        a = np.asarray(x)
    except Exception as exc:  # ragged nested lists, ...
        raise ValueError(f"`{name}` must be array_like of real numbers: {exc}") from None
    if a.dtype == object or not (np.issubdtype(a.dtype, np.number) or a.dtype == bool):
        raise TypeError(f"`{name}` must be array_like of real numbers; got dtype {a.dtype}.")
    if np.iscomplexobj(a):
        raise TypeError(f"`{name}` must be real; got dtype {a.dtype}.")
    return a.astype(float, copy=False)


def _first_bad(mask):
    """Multi-index (as a tuple) of the first True entry of `mask`."""
    return tuple(int(i) for i in np.unravel_index(int(np.argmax(mask)), mask.shape))


def _fmt_index(idx):
    return "[" + ", ".join(map(str, idx)) + "]"


def check_times(t: ArrayLike, name: str = "t", min_size: int = 2) -> NDArray[np.float64]:
    """1-D, finite, strictly increasing times with at least `min_size` entries."""
    t = _as_float_array(t, name)
    if t.ndim != 1:
        raise ValueError(f"`{name}` must be 1-D; got {name}.shape = {t.shape}.")
    if t.size < min_size:
        raise ValueError(f"`{name}` must have at least {min_size} entries; got {t.size}.")
    bad = ~np.isfinite(t)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"`{name}` must be finite; {name}[{i}] = {t[i]}.")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0))
        raise ValueError(f"`{name}` must be strictly increasing; "
                         f"{name}[{i}] = {t[i]} >= {name}[{i + 1}] = {t[i + 1]}.")
    return t


def check_data(M: Manifold, y: ArrayLike, n: int, name: str = "y") -> NDArray[np.float64]:
    """Data of shape ``(n, *batch, *M.point_shape)``, finite and on the manifold.

    Data of a float type narrower than float64 (float32, float16) are taken in
    float64 and projected onto the manifold (``M.projection``): their rounding
    leaves them up to about 1e-7 off it, which every evaluation path would
    otherwise treat in its own way."""
    narrow = _narrow_float(y)
    y = _as_float_array(y, name)
    ps = tuple(M.point_shape)
    k = len(ps)
    if y.ndim < 1 + k or y.shape[0] != n or tuple(y.shape[y.ndim - k:]) != ps:
        raise ValueError(
            f"`{name}` must have shape (n, *batch, *point_shape) = ({n}, ..., "
            f"{', '.join(map(str, ps))}) to match `t` and the manifold; got {name}.shape = {y.shape}.")
    if not np.isfinite(y).all():
        finite = np.all(np.isfinite(y), axis=tuple(range(y.ndim - k, y.ndim))) if k else \
            np.isfinite(y)
        idx = _first_bad(~finite)
        raise ValueError(f"`{name}` must be finite; {name}{_fmt_index(idx)} contains NaN or inf.")
    if not _finite_only(M):      # (else its check_point checks finiteness only: done above)
        on = np.asarray(M.check_point(y, atol=ON_MANIFOLD_ATOL))
        if not on.all():
            idx = _first_bad(~on)
            raise ValueError(f"`{name}` must lie on {M!r} (to within {ON_MANIFOLD_ATOL:g}); "
                             f"{name}{_fmt_index(idx)} does not.")
        if narrow:
            try:
                y = np.asarray(M.projection(y), dtype=float)
            except NotImplementedError:
                pass
    align = getattr(M, "sign_continuous", None)    # q ~ -q: representatives along t
    if align is not None:
        y = align(y)
    return y


def _narrow_float(y):
    """Whether `y` is an array of a float type narrower than float64."""
    dtype = getattr(y, "dtype", None)
    return dtype is not None and dtype.kind == "f" and dtype.itemsize < 8


def _finite_only(M):
    """Whether the ``check_point`` of `M` is the interface's own, which checks
    finiteness only (a manifold or wrapper with its own is asked)."""
    from .manifolds import Manifold

    return getattr(M.check_point, "__func__", None) is Manifold.check_point


def check_weights(w: ArrayLike | None, n: int, name: str = "w") -> NDArray[np.float64]:
    """Positive finite weights of shape (n,); ``None`` means all ones."""
    if w is None:
        return np.ones(n)
    w = _as_float_array(w, name)
    if w.shape != (n,):
        raise ValueError(f"`{name}` must have shape ({n},) to match `t`; got {name}.shape = {w.shape}.")
    bad = ~np.isfinite(w) | (w <= 0)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"`{name}` must be finite and > 0; {name}[{i}] = {w[i]}.")
    return w


def check_lam(lam: Any, name: str = "lam") -> float:
    """Smoothing parameter: a real scalar >= 0 (``np.inf`` allowed)."""
    if lam is None:
        raise ValueError(f"`{name}` must be given (a float >= 0; 0 interpolates).")
    if isinstance(lam, (list, tuple, np.ndarray)) and np.ndim(lam) != 0:
        raise TypeError(
            f"`{name}` must be one number: one lam serves every curve of a batch (and "
            f"lam=None chooses one for the whole batch); got an array of shape "
            f"{np.shape(lam)}.  Fit the curves that need their own lam one by one "
            f"(y[:, b] for curve b).")
    real = isinstance(lam, (numbers.Real, np.ndarray))   # (a flag: keeps `lam` un-narrowed)
    if isinstance(lam, (bool, np.bool_)) or not real:
        raise TypeError(f"`{name}` must be a real number; got {type(lam).__name__}.")
    lam = float(lam)
    if np.isnan(lam) or lam < 0:
        raise ValueError(f"`{name}` must be >= 0; got {name} = {lam}.")
    return lam
def check_truncation(tol: Any, name: str = "tol") -> float:
    """The truncation of the Euclidean weights, relative to the largest of a row: in [0, 1)."""
    if isinstance(tol, (bool, np.bool_)) or not isinstance(tol, (int, float, np.floating, np.integer)):
        raise TypeError(f"`{name}` must be a real number; got {type(tol).__name__}.")
    if not (0.0 <= tol < 1.0):
        raise ValueError(f"`{name}` must be in [0, 1); got {name} = {tol}.")
    return float(tol)


def check_convergence(tol: Any, name: str = "tol") -> float:
    """A convergence tolerance of an iteration: a real number >= 0."""
    if isinstance(tol, (bool, np.bool_)) or not isinstance(tol, numbers.Real):
        raise TypeError(f"`{name}` must be a real number; got {type(tol).__name__}.")
    tol = float(tol)
    if not tol >= 0:
        raise ValueError(f"`{name}` must be >= 0; got {name} = {tol}.")
    return tol


def coerce_data(M, y):
    """Accept scipy Rotation objects as data on SO(3) (or manifolds that convert them)."""
    try:
        from scipy.spatial.transform import Rotation
    except ImportError:  # pragma: no cover
        return y
    if isinstance(y, Rotation):
        from .manifolds import from_rotation

        if M.rotation_kind == "quat":
            return from_rotation(y)
        if tuple(M.point_shape) == (3, 3):
            return y.as_matrix()
        raise TypeError(f"`y` is a scipy Rotation, which {M!r} cannot take; use SO(3) or "
                        "Quaternions().")
    if isinstance(y, tuple):                      # (rotations, translations) on SE3()
        return _coerce_pose_data(M, y)
    return y




def _coerce_pose_data(M, y):
    """``(rotations, translations)`` data for SE3() as (n, ..., 4, 4) matrices
    (:meth:`SE3.from_rotation_translation`); anything else is returned unchanged."""
    from scipy.spatial.transform import Rotation

    from .manifolds import SE3

    if not (isinstance(y, tuple) and len(y) == 2 and M.rotation_kind == "se3"):
        return y
    if isinstance(y[0], Rotation) or np.ndim(y[0]) >= 2 and np.shape(y[0])[-2:] == (3, 3):
        return SE3.from_rotation_translation(*y)
    return y


def fit_checked(fitter, M, t, y, w, lam, truncation):
    """Run `fitter` on checked arguments and make sure the curve it returns is
    finite: where the exponential or a lift overflows (interpolating distinct data
    at nearly coincident times on a manifold of negative curvature, ...), a clear
    ``ValueError`` instead of numpy warnings and a curve of NaN."""
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        curve = fitter(M, t, y, w, lam, truncation)
    for key, val in curve.__dict__.items():
        if isinstance(val, np.ndarray) and val.dtype.kind == "f" and not np.all(np.isfinite(val)):
            h = np.diff(t)
            i = int(np.argmin(h)) if len(h) else 0
            raise ValueError(
                f"`y` and `t` must give a fit in floating-point range; the fitted curve on {M!r} "
                f"overflows (lam = {lam:g}; the closest times are t[{i}] = {float(t[i])!r} and "
                f"t[{i + 1}] = {float(t[min(i + 1, len(t) - 1)])!r}): distinct data at nearly "
                "coincident times need smoothing (a larger `lam`) or merging.")
    return curve
