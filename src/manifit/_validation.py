"""Input checking shared by every factory of manifit (one helper per argument).

Messages follow one template: the argument in backticks, "must", and the
offending value or index.  Bad values raise ``ValueError``, wrong types
``TypeError``; no ``assert`` on user input.
"""

from __future__ import annotations

import numbers
import weakref
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from .manifolds import Manifold

__all__ = []

#: Tolerance of the on-manifold check applied to data at the API boundary.
ON_MANIFOLD_ATOL = 1e-6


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
    if _finite_only(M):      # its check_point checks finiteness only: done above
        return y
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
    """Whether `M` is exactly :class:`manifit.manifolds.Euclidean`, whose points are
    the finite arrays (subclasses and wrappers keep their own ``check_point``)."""
    from .manifolds import Euclidean

    return type(M) is Euclidean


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
    real = isinstance(lam, (numbers.Real, np.ndarray))   # (a flag: keeps `lam` un-narrowed)
    if isinstance(lam, (bool, np.bool_)) or not real:
        raise TypeError(f"`{name}` must be a real number; got {type(lam).__name__}.")
    if np.ndim(lam) != 0:
        raise TypeError(f"`{name}` must be a scalar; got an array of shape {np.shape(lam)}.")
    lam = float(lam)
    if np.isnan(lam) or lam < 0:
        raise ValueError(f"`{name}` must be >= 0; got {name} = {lam}.")
    return lam
def coerce_data(M, y):
    """Accept scipy Rotation objects as data on SO(3) (or manifolds that convert them)."""
    try:
        from scipy.spatial.transform import Rotation
    except ImportError:  # pragma: no cover
        return y
    if isinstance(y, Rotation):
        from .manifolds import Quaternions, from_rotation

        if isinstance(M, Quaternions):
            return from_rotation(y)
        if tuple(M.point_shape) == (3, 3):
            return y.as_matrix()
        raise TypeError(f"`y` is a scipy Rotation, which {M!r} cannot take; use SO(3) or "
                        "Quaternions().")
    if isinstance(y, tuple):                      # (rotations, translations) on SE3()
        return _coerce_pose_data(M, y)
    return y




def _times_to_seconds(t, name="t"):
    """``datetime64`` times as float seconds from the first one, and that origin.

    Returns ``(seconds, origin)`` with `origin` the first time as a
    ``datetime64``; any other input is returned unchanged with ``origin = None``
    (:func:`check_times` checks it next).
    """
    if isinstance(t, (str, bytes)):
        return t, None
    try:
        a = np.asarray(t)
    except Exception:                     # ragged input: check_times reports it
        return t, None
    if a.dtype.kind != "M":
        return t, None
    if a.ndim != 1:
        raise ValueError(f"`{name}` must be 1-D; got {name}.shape = {a.shape}.")
    if a.size == 0:
        return np.empty(0), None          # check_times reports the size
    nat = np.isnat(a)
    if nat.any():
        i = int(np.argmax(nat))
        raise ValueError(f"`{name}` must not contain NaT; {name}[{i}] = NaT.")
    origin = a[0]
    return (a - origin) / np.timedelta64(1, "s"), origin


def _stamp_time_origin(curve, origin):
    """Record a ``datetime64`` time origin on `curve` (plain scalars, so that
    curve files keep it: the count since the epoch and the unit)."""
    if origin is not None:
        unit = np.datetime_data(origin.dtype)[0]
        curve._t_origin_count = int(origin.astype(np.int64))
        curve._t_origin_unit = str(unit)
    return curve


def _time_origin(curve):
    """The ``datetime64`` origin of a curve's times, or None."""
    d = curve.__dict__
    if "_t_origin_count" not in d:
        return None
    return np.datetime64(d["_t_origin_count"], d["_t_origin_unit"])


def _eval_times_to_seconds(s, origin):
    """Evaluation times: ``datetime64`` ones become seconds from `origin` (which
    must exist); others are returned unchanged."""
    if isinstance(s, (str, bytes)):
        return s
    a = np.asarray(s)
    if a.dtype.kind != "M":
        return s
    if origin is None:
        raise TypeError("`s` must be real numbers for a curve fitted to float times; got "
                        f"dtype {a.dtype} (fit with datetime64 times to evaluate at them).")
    nat = np.isnat(a)
    if nat.any():
        i = int(np.argmax(nat.ravel()))
        raise ValueError(f"`s` must not contain NaT; s.flat[{i}] = NaT.")
    return (a - origin) / np.timedelta64(1, "s")


def _coerce_pose_data(M, y):
    """``(rotations, translations)`` data for SE3() as (n, ..., 4, 4) matrices
    (:meth:`SE3.from_rotation_translation`); anything else is returned unchanged."""
    from scipy.spatial.transform import Rotation

    from .manifolds import SE3

    if not (isinstance(y, tuple) and len(y) == 2 and isinstance(getattr(M, 'base', M), SE3)):
        return y
    if isinstance(y[0], Rotation) or np.ndim(y[0]) >= 2 and np.shape(y[0])[-2:] == (3, 3):
        return SE3.from_rotation_translation(*y)
    return y


# Curves whose fitting function has checked every array finite (see checked_finite).
_FINITE: weakref.WeakSet[Any] = weakref.WeakSet()


def checked_finite(curve):
    """Record that every float array of `curve` is finite (its fitting function
    checked them as it filled them), so that :func:`_fit_checked` does not scan
    them again."""
    _FINITE.add(curve)


def _fit_checked(fitter, M, t, y, w, lam, tol):
    """Run `fitter` and make sure the curve it returns is finite: where the
    exponential or a lift overflows (interpolating distinct data at nearly
    coincident times on a manifold of negative curvature, ...), a clear
    ``ValueError`` instead of numpy warnings and a curve of NaN."""
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        curve = fitter(M, t, y, w, lam, tol)
    if curve in _FINITE:
        _FINITE.discard(curve)
        return curve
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
