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
import sys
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
    #: The end conditions, a :class:`manifit.engine.BoundaryCondition` (None:
    #: natural ends).
    bc: Any = None

    def stamp(self, curve):
        """`curve` with the time origin and the end conditions of the problem
        recorded on it."""
        from ._times import stamp_time_origin

        return stamp_time_origin(stamp_bc(curve, self.bc), self.origin)


def check_problem(M: Any, t: ArrayLike, y: ArrayLike, w: ArrayLike | None = None,
                  lam: Any = None, *, need_lam: bool = False, truncation: Any = None,
                  origin: Any = "t[0]", bc_type: Any = "natural") -> Problem:
    """The checked problem of an entry point, in the order of its arguments.

    `M` becomes a manifold (:func:`~manifit.manifolds.as_manifold`); `t` may be
    ``datetime64``: seconds from `origin` (by default ``t[0]``; a fitted curve's
    ``time_origin``, where None refuses them); `y` may be
    ``scipy`` rotations (:func:`coerce_data`); ``w = None`` gives ones; `lam`
    may be None unless `need_lam`; `truncation` (when given) is the weights'
    ``tol`` (:func:`check_truncation`); `bc_type` the end conditions
    (:func:`check_bc_type`: ``"periodic"`` sets ``y[-1]`` to ``y[0]``).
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
    bc, y = check_bc_type(bc_type, M, t, y, lam)
    return Problem(M, t, y, w, lam, origin, truncation, bc)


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


def _rotation_class():
    """scipy's ``Rotation`` class where scipy.spatial is imported already, else None:
    a Rotation object exists only once it is, and importing it costs about 0.5 s on
    the first fit of a session."""
    module = sys.modules.get("scipy.spatial.transform")
    return getattr(module, "Rotation", None)


def coerce_data(M, y):
    """Accept scipy Rotation objects as data on SO(3) (or manifolds that convert them)."""
    Rotation = _rotation_class()
    if Rotation is not None and isinstance(y, Rotation):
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
    from .manifolds import SE3

    if not (isinstance(y, tuple) and len(y) == 2 and M.rotation_kind == "se3"):
        return y
    Rotation = _rotation_class()
    if Rotation is not None and isinstance(y[0], Rotation) or np.ndim(y[0]) >= 2 and np.shape(y[0])[-2:] == (3, 3):
        return SE3.from_rotation_translation(*y)
    return y


def fit_checked(fitter, M, t, y, w, lam, truncation, bc=None):
    """Run `fitter` on checked arguments (with the end conditions `bc`, None for
    natural ends: every fitter of :data:`manifit.methods.REGISTRY` takes them as
    ``bc=``, and refuses those it cannot honour; natural ends are not passed) and
    make sure the curve it returns is finite: where the exponential or a lift
    overflows (interpolating distinct data at nearly coincident times on a
    manifold of negative curvature, ...), a clear ``ValueError`` instead of numpy
    warnings and a curve of NaN."""
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        curve = (fitter(M, t, y, w, lam, truncation) if bc is None else
                 fitter(M, t, y, w, lam, truncation, bc=bc))
    # sums that may honestly overflow to +inf (the objective of data near 1e300)
    sums = getattr(curve, "_overflowing_sums", ())
    for key, val in curve.__dict__.items():
        if key in sums and not np.any(np.isnan(val)):
            continue
        if isinstance(val, np.ndarray) and val.dtype.kind == "f" and not np.all(np.isfinite(val)):
            h = np.diff(t)
            i = int(np.argmin(h)) if len(h) else 0
            raise ValueError(
                f"`y` and `t` must give a fit in floating-point range; the fitted curve on {M!r} "
                f"overflows (lam = {lam:g}; the closest times are t[{i}] = {float(t[i])!r} and "
                f"t[{i + 1}] = {float(t[min(i + 1, len(t) - 1)])!r}): distinct data at nearly "
                "coincident times need smoothing (a larger `lam`) or merging.")
    return curve


# ------------------------------------------------------------- boundary conditions
#: The whole-curve spellings of ``bc_type`` (SciPy's).
BC_STRINGS = ("natural", "not-a-knot", "clamped", "periodic")
#: ``bc_type="periodic"``: ``dist(y[0], y[-1])`` must not exceed this, relative
#: to ``max(1, max |y[0]|)`` on Euclidean spaces, in the manifold's distance elsewhere.
PERIODIC_TOL = 1e-9
#: End velocities must be tangent: ``|log_p(exp_p(s v))/s - v| <= TANGENT_RTOL |v|``.
TANGENT_RTOL = 1e-6

_END_HELP = ("'natural', 'clamped', 'not-a-knot', a pair (order, value) with order 1 or 2, "
             "or a list of one such pair")


def _is_order(x):
    return isinstance(x, numbers.Integral) and not isinstance(x, (bool, np.bool_))


def _parse_end(e, i):
    """``(kind, value, order)`` of one end of `bc_type` (`value` unchecked)."""
    name = f"bc_type[{i}]"
    if isinstance(e, str):
        kind = {"natural": "natural", "clamped": "first", "not-a-knot": "not-a-knot"}.get(e)
        if kind is None:
            extra = (" ('periodic' holds at both ends: pass bc_type='periodic')"
                     if e == "periodic" else "")
            raise ValueError(f"`{name}` must be {_END_HELP}; got {name} = {e!r}{extra}.")
        return kind, None, None
    if isinstance(e, (list, tuple)) and not (len(e) == 2 and _is_order(e[0])):
        # make_interp_spline's spelling: a list of (order, value) pairs per end.
        if len(e) == 0:
            return "not-a-knot", None, None
        if len(e) > 1:
            raise ValueError(f"`{name}` must give one condition per end for a cubic spline; "
                             f"got {len(e)} pairs ({name} = {e!r}).")
        e = e[0]
        name = f"bc_type[{i}][0]"
    if isinstance(e, (list, tuple)) and len(e) == 2 and _is_order(e[0]):
        order = int(e[0])
        if order not in (1, 2):
            raise ValueError(f"`{name}` must have derivative order 1 or 2 (order, value); "
                             f"got order {order}.")
        return ("first" if order == 1 else "second"), e[1], order
    raise ValueError(f"`{name}` must be {_END_HELP}; got {name} = {e!r}.")


def _bc_value(M, y, end, value, order, lam, name):
    """The end vector of a ``(order, value)`` end as an ambient array of shape
    ``y.shape[1:]`` (None if zero), checked."""
    from .methods._rigid import _from_body

    v = _as_float_array(value, name)
    want = y.shape[1:]
    p = y[0] if end == 0 else y[-1]
    kind = M.rotation_kind if order == 1 else None
    batch = want[:len(want) - M.point_ndim]
    if v.shape != want:
        if kind in ("so3", "quat") and v.shape == batch + (3,):
            v = _from_body(kind, p, v)            # body angular velocity -> tangent vector
        else:
            extra = (f" (or {batch + (3,)} for the body angular velocity)"
                     if kind in ("so3", "quat") else "")
            raise ValueError(f"`{name}` must have the shape of one data point, "
                             f"y.shape[1:] = {want}{extra}; got shape {v.shape}.")
    if not np.isfinite(v).all():
        raise ValueError(f"`{name}` must be finite; it contains NaN or inf.")
    if not np.any(v):
        return None
    flat = M.is_flat
    where = "t[0]" if end == 0 else "t[-1]"
    if not flat and order == 2:
        raise ValueError(
            f"`{name}` must be zero on {M!r}: a second derivative in a tangent space is not "
            "a property of the curve on the manifold (only zero, 'natural', is accepted; "
            "given second derivatives need a Euclidean space).")
    if not flat and lam != 0.0:
        raise ValueError(
            f"`{name}` must be zero (or `lam` = 0) on {M!r}: a given end velocity is a "
            f"tangent vector at y[{0 if end == 0 else -1}], where only the interpolating "
            f"curve (lam = 0) starts; got lam = {lam:g}.  Use 'clamped' for zero end "
            "velocities at any lam.")
    if not flat:
        _check_tangent(M, p, v, name, where)
    return v


def _check_tangent(M, p, v, name, where):
    """Refuse `v` that is not tangent at `p`: ``log_p(exp_p(s v)) / s`` must give `v`
    back (a short step, ``|s v| = 1e-2``), to :data:`TANGENT_RTOL`."""
    k = M.point_ndim
    axes = tuple(range(v.ndim - k, v.ndim))
    size = np.sqrt(np.sum(v * v, axis=axes))              # (*batch)
    s = np.where(size > 0, 1e-2 / np.where(size > 0, size, 1.0), 0.0)
    s = s.reshape(s.shape + (1,) * k)
    with np.errstate(all="ignore"):
        back = np.asarray(M.log(p, M.exp(p, s * v))) / np.where(s > 0, s, 1.0)
        err = np.sqrt(np.sum((back - v) ** 2, axis=axes)) / np.where(size > 0, size, 1.0)
    bad = ~(err <= TANGENT_RTOL) & (size > 0)
    if bad.any():
        idx = _first_bad(np.atleast_1d(bad)) if bad.ndim else ()
        at = f" (batch index {idx})" if idx else ""
        worst = float(np.max(np.where(bad, np.nan_to_num(err, nan=np.inf), 0.0)))
        raise ValueError(
            f"`{name}` must be a tangent vector of {M!r} at the data point at {where}{at}; "
            f"it is not (relative distance to the tangent space about {worst:.2g}).  On "
            "SO(3) the tangent vectors at R are R hat(omega), as curve(s, nu=1) returns.")


def check_bc_type(bc_type: Any, M: Manifold, t: NDArray[np.float64], y: NDArray[np.float64],
                  lam: float | None) -> tuple[Any, NDArray[np.float64]]:
    """The checked boundary conditions of a fit: ``(bc, y)``.

    `bc` is a :class:`manifit.engine.BoundaryCondition`, or ``None`` for natural
    ends (the plain path); `y` is the data, with ``y[-1]`` set to ``y[0]``
    exactly for ``"periodic"`` (they must agree to :data:`PERIODIC_TOL`).  `t`,
    `y` are checked; `lam` is checked, or None (cross-validation).
    """
    from .engine import BoundaryCondition

    if isinstance(bc_type, str):
        if bc_type not in BC_STRINGS:
            raise ValueError(f"`bc_type` must be one of {', '.join(map(repr, BC_STRINGS))} or a "
                             f"pair (start, end) of end conditions; got bc_type = {bc_type!r}.")
        ends: Any = "periodic" if bc_type == "periodic" else (bc_type, bc_type)
    elif bc_type is None:
        raise ValueError("`bc_type` must be a string or a pair (start, end); got None (SciPy's "
                         "make_interp_spline reads None as its default, 'not-a-knot'; manifit's "
                         "default is 'natural': pass the one you mean).")
    elif isinstance(bc_type, (list, tuple)) and len(bc_type) == 2:
        ends = tuple(bc_type)
        if any(isinstance(e, str) and e == "periodic" for e in ends):
            raise ValueError("`bc_type` must be 'periodic' at both ends at once "
                             f"(bc_type='periodic'); got bc_type = {bc_type!r}.")
    else:
        raise ValueError(f"`bc_type` must be one of {', '.join(map(repr, BC_STRINGS))} or a pair "
                         f"(start, end) of end conditions; got bc_type = {bc_type!r}.")
    parsed = None if ends == "periodic" else [_parse_end(e, i) for i, e in enumerate(ends)]
    if lam is None:
        if parsed is not None and all(
                k == "natural" or (k == "second" and not np.any(_as_float_array(v, "bc_type")))
                for k, v, _ in parsed):
            return None, y
        raise ValueError(
            f"`bc_type` must be 'natural' when `lam` is None (the cross-validation scores "
            f"natural ends); got bc_type = {bc_type!r}.  Choose lam with natural ends, then "
            "refit with make_smoothing_spline(..., lam=curve.lam, bc_type=...).")
    n1 = len(t)
    kinds: tuple[str, ...]
    values: list[Any] = []
    if parsed is None:
        kinds, values = ("periodic", "periodic"), [None, None]
        y = _close_periodic(M, y)
    else:
        names = []
        for i, (kind, value, order) in enumerate(parsed):
            if value is not None:
                value = _bc_value(M, y, i, value, order, lam, f"bc_type[{i}]")
                if value is None and kind == "second":
                    kind = "natural"
            names.append(kind)
            values.append(value)
        kinds = tuple(names)
        knots = kinds.count("not-a-knot")
        need = 4 if knots == 2 else 3
        if knots and n1 < need:
            raise ValueError(
                f"`t` must have at least {need} entries for bc_type = {bc_type!r} (the third "
                f"derivative is made continuous at t[1]{' and t[-2]' if knots == 2 else ''}); "
                f"got {n1}.  Use 'natural' or 'clamped' for so few points.")
        if kinds == ("natural", "natural"):
            return None, y
    if np.isinf(lam):
        raise ValueError(f"`lam` must be finite with bc_type = {bc_type!r} (the straight line of "
                         "lam = inf cannot meet the end conditions); got lam = inf.")
    return BoundaryCondition(kinds, tuple(values), bc_type), y


def stamp_bc(curve, bc):
    """Record the end conditions on `curve` (``curve.bc_type``; plain strings, so
    that curve files keep them)."""
    if bc is not None:
        curve._bc_kinds = tuple("clamped" if k == "first" and v is None else k
                                for k, v in zip(bc.kinds, bc.values))
    return curve


def _close_periodic(M, y):
    """`y` with ``y[-1]`` replaced by ``y[0]`` (in ``y[-1]``'s representation), after
    checking that they agree to :data:`PERIODIC_TOL`."""
    k = M.point_ndim
    axes = tuple(range(y.ndim - 1 - k, y.ndim - 1))
    flat = M.is_flat
    with np.errstate(all="ignore"):
        if flat:
            d = np.sqrt(np.sum((y[-1] - y[0]) ** 2, axis=axes)) if k else np.abs(y[-1] - y[0])
            scale = np.maximum(1.0, np.max(np.abs(y[0]), axis=axes) if k else np.abs(y[0]))
        else:
            d = np.asarray(M.dist(y[0], y[-1]), dtype=float)
            scale = np.ones_like(d)
    bad = ~(d <= PERIODIC_TOL * scale)
    if np.any(bad):
        idx = _first_bad(np.atleast_1d(bad)) if np.ndim(bad) else ()
        at = f" (batch index {idx})" if idx else ""
        raise ValueError(
            f"`y` must close for bc_type='periodic': y[-1] must equal y[0] to within "
            f"{PERIODIC_TOL:g}{' relative' if flat else ''}; they are "
            f"{float(np.max(np.where(bad, d, 0))):.3g} apart{at}.")
    y = np.array(y, dtype=float, copy=True)
    if flat:
        y[-1] = y[0]
    else:
        y[-1] = M.exp(y[-1], M.log(y[-1], y[0]))
    return y
