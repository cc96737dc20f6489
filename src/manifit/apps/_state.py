"""The invariants of a curve's state, checked before a curve file is accepted
(see :func:`manifit.load`): shapes derived from the knots, the batch and the
manifold, dtypes, finiteness, increasing knots, points on the manifold and
tangent vectors tangent."""

from __future__ import annotations

import numpy as np

from .._validation import ON_MANIFOLD_ATOL
from ..manifolds import SO

__all__ = ["check_state", "CurveFileError", "member_rule"]

_P, _T = "point", "tangent"

class CurveFileError(ValueError):
    """A curve file that :func:`load` refuses: damaged, crafted, too large or
    inconsistent.  The message names the file and what is wrong.

    Parameters
    ----------
    message : str
        What is wrong, naming the file (raised by :func:`manifit.load`; a
        ``ValueError``, so ``except ValueError`` also catches it).

    Examples
    --------
    >>> import os, tempfile
    >>> import manifit
    >>> with tempfile.TemporaryDirectory() as d:
    ...     path = os.path.join(d, "curve.npz")
    ...     with open(path, "wb") as f:
    ...         _ = f.write(b"not a curve file")
    ...     try:
    ...         manifit.load(path)
    ...     except manifit.CurveFileError as exc:
    ...         print(type(exc).__name__, isinstance(exc, ValueError))
    CurveFileError True
    """


_DTYPES = {"f": np.dtype("<f8"), "i": np.dtype("<i8"), "b": np.dtype("|b1")}


_COMMON = {"_t": (("n+1",), "", "f", "any"), "_h": (("n",), "", "f", "any"),
           "_tv": (("c",), "BP", "f", "any"), "_tv_ref": (("c",), "", "i", "any")}


_OPTIONAL = {"_lam_grid": (("*",), "", "f", "grid"), "_lam_scores": (("*",), "", "f", "nan-ok")}


_RULES = {
    "BlendedCubicSpline": {"_d": (("n+1",), "BP", "f", _P),
                           "_left": (("n", 4), "BP", "f", "tangent@_d[k]"),
                           "_right": (("n", 4), "BP", "f", "tangent@_d[k+1]")},
    "UnrolledBlendedSpline": {"_d": (("n+1",), "BP", "f", _P),
                              "_left": (("n", 4), "BP", "f", "any"),
                              "_right": (("n", 4), "BP", "f", "any"),
                              "_steps": (("*",), "", "f", "any"),
                              "_continued": (("n",), "B", "b", "any")},
    "CompositeBezierCurve": {"_ctrl": (("n", 4), "BP", "f", _P)},
    "BezierLikeCurve": {"_d": (("n+1",), "BP", "f", _P), "_p": (("n+1",), "BP", "f", "any"),
                        "_bplus": (("n",), "BP", "f", "any"),
                        "_bminus": (("n",), "BP", "f", "any"),
                        "_bplus_pt": (("n",), "BP", "f", _P),
                        "_bminus_pt": (("n",), "BP", "f", _P),
                        "_bplus_tr": (("n",), "BP", "f", "any"),
                        "_bminus_tr": (("n",), "BP", "f", "any")},
    "TangentSpaceSpline": {"_ref": ((), "BP", "f", _P),
                           "_ctrl": (("n", 4), "BP", "f", "tangent@_ref")},
    "CircleSpline": {"_angles": (("n+1",), "B", "f", "any"), "_ctrl": (("n", 4), "B", "f", "any"),
                     "_tv": (("c",), "B", "f", "any")},
    "GeodesicCurve": {"_p": ((), "BP", "f", _P), "_v": ((), "BP", "f", "tangent@_p"),
                      "_cost": ((), "B", "f", "any")},
    "VariationalSpline": {"_ctrl": (("n", 4), "BP", "f", _P),
                          "_knots": (("n+1",), "BP", "f", _P),
                          "_velocities": (("n+1",), "BP", "f", "tangent@_knots"),
                          "_objective": ((), "B", "f", "any"),
                          "_gradient": ((), "B", "f", "any"),
                          "_iterations": ((), "B", "f", "any"),
                          "_converged": ((), "B", "f", "any")},
}


# Arrays a class may have (all of a group or none): the compact SO(3) storage of
# the blend, body rotation vectors (trailing axes: the batch and 3).
_OPTIONAL_OF = {"BlendedCubicSpline": {"_tv_body": (("n+1", 6), "B3", "f", "any"),
                                       "_tv_valid": (("n+1", 6), "", "b", "any"),
                                       "_left_body": (("n", 4), "B3", "f", "any"),
                                       "_right_body": (("n", 4), "B3", "f", "any")}}


# Arrays a class may lack (the BezierLike variants store either *_pt or *_tr).
_EITHER = {"BezierLikeCurve": ({"_bplus_pt", "_bminus_pt"}, {"_bplus_tr", "_bminus_tr"})}


def _rules(cls_name):
    r = dict(_COMMON)
    r.update(_OPTIONAL)
    r.update(_RULES.get(cls_name, {}))
    r.update(_OPTIONAL_OF.get(cls_name, {}))
    return r


def _expected_shape(rule, n, c, batch, point):
    lead, trail, _, _ = rule
    dims = []
    for d in lead:
        dims.append({"n": n, "n+1": n + 1, "c": c, "*": None}.get(d, d))
    dims += list(batch) + (list(point) if trail == "BP" else [3] if trail == "B3" else [])
    if trail == "":
        dims = dims[:len(lead)]
    return tuple(dims)


def _shape_ok(shape, expected):
    return len(shape) == len(expected) and all(e is None or s == e
                                                for s, e in zip(shape, expected))


#: Tangent vectors longer than this many injectivity radii (on the compact
#: factors) are refused: their squared norms, which the exponential takes,
#: leave floating-point range (a fit, however ill-conditioned, stays below).
_MAX_TURNS = 1e150


def _norms(v, axes):
    """Euclidean norms over `axes`, without overflow for entries near 1e308."""
    scale = np.max(np.abs(v), axis=axes, keepdims=True, initial=0.0)
    safe = np.where(scale > 0, scale, 1.0)
    with np.errstate(all="ignore"):
        return scale * np.sqrt(np.sum((v / safe) ** 2, axis=axes, keepdims=True))


def _tangent_defect(M, p, v):
    """Size of the part of `v` that is not tangent at `p`, measured by a small
    step, ``|log_p(exp_p(s v)) - s v| / s`` with ``|s v| = 1e-4``, relative to
    ``max(1, max |v|)``, beyond the rounding of points of the size of `p`; 0 for
    tangent vectors up to rounding."""
    pt = tuple(M.point_shape)
    axes = tuple(range(v.ndim - len(pt), v.ndim))
    nv = _norms(v, axes)
    s = np.where(nv > 0, 1e-4 / np.where(nv > 0, nv, 1.0), 0.0)
    p = np.broadcast_to(p, v.shape)
    with np.errstate(all="ignore"):
        back = np.asarray(M.log(p, M.exp(p, s * v)))
        err = _norms(back - s * v, axes)
        rounding = 1e3 * np.finfo(float).eps * float(np.max(np.abs(p), initial=0.0))
        size = max(1.0, float(np.max(nv, initial=0.0)))
        defect = np.where(nv > 0, err / (s * size + 1e6 * rounding), 0.0)
    worst = float(np.max(defect, initial=0.0))
    return worst if np.isfinite(worst) else np.inf


def _turns(M, p, v):
    """The largest ratio of a tangent vector to the injectivity radius at its
    point (per compact factor where the manifold measures it so: SE3, products)."""
    own = getattr(M, "cut_locus_ratio", None)
    with np.errstate(all="ignore"):
        if own is not None:
            r = np.asarray(own(np.broadcast_to(p, v.shape), v), dtype=float)
        else:
            pt = tuple(M.point_shape)
            axes = tuple(range(v.ndim - len(pt), v.ndim))
            nv = _norms(v, axes).reshape(v.shape[:v.ndim - len(pt)])
            rad = np.asarray(M.injectivity_radius(np.broadcast_to(p, v.shape)), dtype=float)
            r = nv / rad
    r = np.where(np.isnan(r), np.inf, r)
    return float(np.max(r, initial=0.0))


def _check_knots(state, bad):
    """The knots `_t` and spacings `_h` (1-D floats, strictly increasing)."""
    t = state.get("_t")
    if not isinstance(t, np.ndarray) or t.ndim != 1 or t.dtype.kind != "f" or len(t) < 2:
        raise bad("has no valid knot array `_t` (1-D floats, at least 2)")
    if not np.all(np.isfinite(t)):
        i = int(np.argmax(~np.isfinite(t)))
        raise bad(f"has a non-finite knot t[{i}] = {t[i]}")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0))
        raise bad(f"has knots that are not strictly increasing; t[{i}] = {float(t[i])!r} >= "
                  f"t[{i + 1}] = {float(t[i + 1])!r}")
    h = state.get("_h")
    if not isinstance(h, np.ndarray) or h.shape != dt.shape or not np.array_equal(h, dt):
        raise bad("has a spacing array `_h` that is not diff(t)")
    return t


def _check_scalars(state, bad):
    batch = state.get("_batch_shape")
    if (not isinstance(batch, tuple) or
            not all(isinstance(b, int) and not isinstance(b, bool) and b >= 0 for b in batch)):
        raise bad(f"has an invalid batch shape {batch!r}")
    lam = state.get("_lam")
    if lam is not None and (not isinstance(lam, float) or np.isnan(lam) or lam < 0):
        raise bad(f"has an invalid `lam` = {lam!r} (a float >= 0)")
    return batch


def _check_members(cls_name, M, state, n, bad):
    """The required arrays are there (the either-or groups of BezierLike, the
    compact SO(3) storage all or none); returns the count of `_tv`."""
    tv = state.get("_tv")
    c = tv.shape[0] if isinstance(tv, np.ndarray) and tv.ndim >= 1 else -1
    if not 0 <= c <= 8 * (n + 1) + 8:
        raise bad(f"has a tangent-vector array `_tv` of invalid length {c}")
    required = set(_COMMON) | set(_RULES.get(cls_name, {}))
    groups = _EITHER.get(cls_name, ())
    if groups:
        required -= set().union(*groups)
        present = [g for g in groups if g <= set(state)]
        if not present:
            raise bad(f"lacks the arrays of a {cls_name} ({' or '.join(map(str, groups))})")
        required |= present[0]
    for key in sorted(required):
        if not isinstance(state.get(key), np.ndarray):
            raise bad(f"lacks the array {'state/' + key!r}")
    group = set(_OPTIONAL_OF.get(cls_name, {}))
    have = group & set(state)
    if have and (have != group or not (isinstance(M, SO) and M.n == 3)):
        missing = sorted(group - have)
        raise bad(f"has a partial compact SO(3) storage (lacks {missing})" if missing else
                  f"has the compact SO(3) storage (body rotation vectors) for {M!r}")
    return c


def _check_array(key, a, rule, exp, n, batch, M, bad):
    """One state array's dtype, shape and finiteness against its rule."""
    lead, trail, kind, what = rule
    if a.dtype.kind != kind:
        raise bad(f"has the array {'state/' + key!r} of dtype {a.dtype}, expected "
                  f"{_DTYPES[kind]}")
    if not _shape_ok(a.shape, exp):
        shown = tuple("*" if e is None else e for e in exp)
        raise bad(f"has the array {'state/' + key!r} of shape {a.shape}, expected {shown} "
                  f"for {n + 1} knots, batch shape {batch} and {M!r}")
    if kind == "f":
        finite = np.isfinite(a)
        if what == "nan-ok":
            finite = ~np.isinf(a)
        elif what == "grid":
            finite = ~np.isnan(a) & (a >= 0)
        if not np.all(finite):
            idx = tuple(int(i) for i in np.unravel_index(int(np.argmax(~finite)), a.shape))
            raise bad(f"has a non-finite value {a[idx]} in {'state/' + key!r} at index "
                      f"{list(idx)}")


def _check_arrays(cls_name, M, state, n, c, batch, bad):
    rules, known, point = _rules(cls_name), cls_name in _RULES, tuple(M.point_shape)
    for key, a in state.items():
        if not isinstance(a, np.ndarray):
            continue
        rule = rules.get(key)
        if rule is None:
            if known:
                raise bad(f"has an unexpected array {'state/' + key!r} for a {cls_name}")
            if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
                raise bad(f"has NaN or inf in the array {'state/' + key!r}")
            continue
        _check_array(key, a, rule, _expected_shape(rule, n, c, batch, point), n, batch, M, bad)
    ref = state["_tv_ref"]
    if np.any((ref < -1) | (ref > n)):
        i = int(np.argmax((ref < -1) | (ref > n)))
        raise bad(f"has a reference index `_tv_ref[{i}]` = {ref[i]} outside [-1, {n}]")
    grid, scores = state.get("_lam_grid"), state.get("_lam_scores")
    if (grid is None) != (scores is None) or (grid is not None and grid.shape != scores.shape):
        raise bad("has `_lam_grid` and `_lam_scores` of different shapes")


def _base_point(state, base, a):
    if base == "_d[k]":
        return state["_d"][:-1, None]
    if base == "_d[k+1]":
        return state["_d"][1:, None]
    p = state[base]
    return p.reshape((1,) * (a.ndim - p.ndim) + p.shape)


def _check_geometry(cls_name, M, state, bad):
    """Points on the manifold; tangent vectors tangent and of a size whose squared
    norm stays in floating-point range."""
    for key, (lead, trail, kind, what) in _rules(cls_name).items():
        a = state.get(key)
        if not isinstance(a, np.ndarray) or trail != "BP" or a.size == 0:
            continue
        if what == _P:
            with np.errstate(all="ignore"):
                on = np.asarray(M.check_point(a, atol=ON_MANIFOLD_ATOL))
            if not np.all(on):
                idx = tuple(int(i) for i in np.unravel_index(int(np.argmax(~on)), on.shape))
                raise bad(f"has a point off {M!r} in {'state/' + key!r} at index {list(idx)}")
        elif what.startswith("tangent@"):
            p = _base_point(state, what[len("tangent@"):], a)
            defect = _tangent_defect(M, p, a)
            if not defect <= 1e-6:
                raise bad(f"has vectors in {'state/' + key!r} that are not tangent to {M!r} "
                          f"(defect {defect:.2g})")
            turns = _turns(M, p, a)
            if not turns <= _MAX_TURNS:
                raise bad(f"has vectors in {'state/' + key!r} of {turns:.3g} injectivity radii "
                          f"of {M!r} (at most {_MAX_TURNS:g}: beyond, the exponential squares "
                          "numbers out of floating-point range)")


def member_rule(cls_name, key, M, scalars):
    """The rule of the state array `key` of a `cls_name` on `M` and the point
    shape it refers to; ``(None, None)`` for an array without a rule.  The arrays
    ``f{i}/...`` of a ``FactorCurve`` follow the rules of factor ``i``'s class."""
    if cls_name == "FactorCurve" and "/" in key:
        head, _, sub = key.partition("/")
        factors = getattr(M, "factors", ())
        i = int(head[1:]) if head[1:].isdigit() else -1
        part = scalars.get(f"{head}/class")
        if not (0 <= i < len(factors)) or not isinstance(part, str):
            return None, None
        return _rules(part).get(sub), tuple(factors[i].point_shape)
    return _rules(cls_name).get(key), tuple(M.point_shape)


def _check_factor_state(M, state, where, bad):
    """A ``FactorCurve``: shared knots, then each factor's state as its class's."""
    t = _check_knots(state, bad)
    batch = _check_scalars(state, bad)
    factors = getattr(M, "factors", None)
    if factors is None:
        raise bad(f"holds a curve per factor, but {M!r} has no factors")
    own = {"_t", "_h", "_batch_shape", "method", "_lam", "_columns", "_t_origin_count",
           "_t_origin_unit", "_lam_criterion"}
    prefixes = {f"f{i}/" for i in range(len(factors))}
    for key in state:
        if key not in own and key[:key.find("/") + 1] not in prefixes:
            raise bad(f"has an unexpected entry {key[:100]!r} for a FactorCurve on {M!r}")
    for i, F in enumerate(factors):
        pre = f"f{i}/"
        sub = {k[len(pre):]: v for k, v in state.items() if k.startswith(pre)}
        part = sub.pop("class", None)
        if part not in _RULES:
            raise bad(f"has no known curve class for factor {i} (got {str(part)[:100]!r})")
        for key in ("_t", "_h"):
            if not isinstance(sub.get(key), np.ndarray) or not np.array_equal(sub[key],
                                                                               state[key]):
                raise bad(f"has factor {i} knots that differ from the curve's")
        if sub.get("_batch_shape") != batch:
            raise bad(f"has factor {i} of batch shape {sub.get('_batch_shape')!r}, not {batch}")
        check_state(part, F, sub, f"{where} factor {i} ({F!r})")
    return t


def check_state(cls_name, M, state, where):
    """Check a curve's state against its class's invariants; raises ``ValueError``
    with the message ``f"{where} {what is wrong}."``."""
    def bad(why):
        return CurveFileError(f"{where} {why}.")

    if cls_name == "FactorCurve":
        _check_factor_state(M, state, where, bad)
        return
    t = _check_knots(state, bad)
    batch = _check_scalars(state, bad)
    n = len(t) - 1
    c = _check_members(cls_name, M, state, n, bad)
    _check_arrays(cls_name, M, state, n, c, batch, bad)
    _check_geometry(cls_name, M, state, bad)
