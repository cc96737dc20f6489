"""Times as numbers: ``datetime64`` times become float seconds from an origin
(recorded on the curve, so that it is evaluated at ``datetime64`` times too),
``timedelta64`` times are durations in seconds.

Every numpy unit is taken, from years to attoseconds, without the silent wrap
of numpy's own unit conversions (``int64`` counts of the finer unit): where the
difference from the origin fits in ``int64`` counts of the finer of the two
units, it is formed there exactly and divided by the length of a second, as
numpy's ``(t - origin) / np.timedelta64(1, "s")`` does; beyond (a fit on days
from 1600 evaluated at nanosecond dates), whole seconds and their fractions are
subtracted apart, so that the same instant gives the same seconds in any unit.
Months and years count from their first day (numpy's own reading of a
``datetime64[M]``); as durations they have no fixed length and are refused.
"""

from __future__ import annotations

import math

import numpy as np

__all__: list[str] = []

# Lengths of the units in attoseconds (exact integers).
_AS = {"W": 604800 * 10 ** 18, "D": 86400 * 10 ** 18, "h": 3600 * 10 ** 18,
       "m": 60 * 10 ** 18, "s": 10 ** 18, "ms": 10 ** 15, "us": 10 ** 12, "ns": 10 ** 9,
       "ps": 10 ** 6, "fs": 10 ** 3, "as": 1}
_SECOND = 10 ** 18
# Below this the int64 arithmetic of counts cannot wrap.
_SAFE = 2.0 ** 62


def _counts(x, name):
    """``(counts, length)``: the int64 counts of the datetime64 or timedelta64 array
    `x` and the length of its unit in attoseconds (months and years of a datetime64
    to their first day)."""
    unit, mult = np.datetime_data(x.dtype)
    if unit in ("Y", "M"):
        if x.dtype.kind == "m":
            raise ValueError(f"`{name}` must be timedelta64 of a unit of fixed length (W, D, h, "
                             f"m, s, ms, us, ns, ps, fs or as); got dtype {x.dtype}: months and "
                             "years have none.")
        x = x.astype("datetime64[D]")
        unit, mult = "D", 1
    if unit not in _AS:
        raise ValueError(f"`{name}` must have a time unit; got dtype {x.dtype}.")
    return x.astype(np.int64), mult * _AS[unit]


def _whole(c, length, name):
    """Whole seconds (int64) and their fractions (float) of the counts `c` of a unit
    of `length` attoseconds."""
    if length % _SECOND == 0:
        k = length // _SECOND
        if c.size and np.max(np.abs(c.astype(float))) * k >= _SAFE:
            i = int(np.argmax(np.abs(c.astype(float)).ravel()))
            where = f"{name}[{i}]" if name == "t" else f"{name}.flat[{i}]"
            raise ValueError(f"`{name}` must lie within about 1e11 years of 1970 to be counted "
                             f"in seconds; {where} does not.")
        return c * np.int64(k), np.zeros(c.shape)
    if _SECOND % length == 0:
        per = np.int64(_SECOND // length)
        return c // per, (c % per) / float(per)
    exact = [divmod(int(x) * length, _SECOND) for x in c.ravel()]      # rare units (7ms)
    whole = np.array([q for q, _ in exact], dtype=np.int64).reshape(c.shape)
    return whole, np.array([r / _SECOND for _, r in exact]).reshape(c.shape)


def _difference(a, b, name):
    """``a - b`` in float seconds for datetime64 (or timedelta64) `a` and `b`
    (broadcast), in any units."""
    ca, la = _counts(a, name)
    cb, lb = _counts(b, name)
    unit = math.gcd(la, lb, _SECOND)                  # the finer unit, a divisor of 1 s
    ra, rb = la // unit, lb // unit
    fa, fb = ca.astype(float) * ra, cb.astype(float) * rb
    if max(ra, rb) < _SAFE and (not ca.size or np.max(np.abs(fa)) < _SAFE) \
            and (not cb.size or np.max(np.abs(fb)) < _SAFE) \
            and (not np.size(fa - fb) or np.max(np.abs(fa - fb)) < _SAFE):
        diff = ca * np.int64(ra) - cb * np.int64(rb)          # exact counts of the finer unit
        return diff / float(_SECOND // unit)
    sa, fra = _whole(ca, la, name)
    sb, frb = _whole(cb, lb, name)
    if np.max(np.abs(sa.astype(float) - sb.astype(float))) >= _SAFE:
        raise ValueError(f"`{name}` must lie within about 1e11 years of the time origin.")
    return (sa - sb).astype(float) + (fra - frb)


def _no_nat(a, name, where):
    """No NaT in `a`; `where` writes the index of the first (``"t[{}]"``)."""
    nat = np.isnat(a)
    if nat.any():
        i = int(np.argmax(nat.ravel()))
        raise ValueError(f"`{name}` must not contain NaT; {where.format(i)} = NaT.")


def times_to_seconds(t, name="t", origin="t[0]"):
    """``datetime64`` times as float seconds from `origin` (``"t[0]"``: the first
    one; None: a curve fitted to float times, which refuses them), and that origin;
    ``timedelta64`` times as seconds (durations, no origin).

    Returns ``(seconds, origin)``; any other input is returned unchanged with
    ``origin = None`` (:func:`manifit._validation.check_times` checks it next).
    """
    if isinstance(t, (str, bytes)):
        return t, None
    try:
        a = np.asarray(t)
    except Exception:                     # ragged input: check_times reports it
        return t, None
    if a.dtype.kind not in "mM":
        return t, None
    if a.dtype.kind == "M" and origin is None:
        raise TypeError(f"`{name}` must be real numbers for a curve fitted to float times; got "
                        f"dtype {a.dtype} (fit with datetime64 times to use them).")
    if a.ndim != 1:
        raise ValueError(f"`{name}` must be 1-D; got {name}.shape = {a.shape}.")
    if a.size == 0:
        return np.empty(0), None          # check_times reports the size
    _no_nat(a, name, name + "[{}]")
    if a.dtype.kind == "m":
        return _difference(a, np.zeros((), dtype=a.dtype), name), None
    origin = a[0] if isinstance(origin, str) else origin
    return _difference(a, np.asarray(origin), name), origin


def stamp_time_origin(curve, origin):
    """Record a ``datetime64`` time origin on `curve` (plain scalars, so that
    curve files keep it: the count since the epoch and the unit)."""
    if origin is not None:
        unit, mult = np.datetime_data(origin.dtype)
        curve._t_origin_count = int(origin.astype(np.int64))
        curve._t_origin_unit = str(unit) if mult == 1 else f"{mult}{unit}"
    return curve


def time_origin(curve):
    """The ``datetime64`` origin of a curve's times, or None."""
    d = curve.__dict__
    if "_t_origin_count" not in d:
        return None
    return np.datetime64(d["_t_origin_count"], d["_t_origin_unit"])


def eval_times_to_seconds(s, origin):
    """Evaluation times: ``datetime64`` ones become seconds from `origin` (which
    must exist), ``timedelta64`` ones durations in seconds; others are returned
    unchanged."""
    if isinstance(s, (str, bytes)):
        return s
    a = np.asarray(s)
    if a.dtype.kind not in "mM":
        return s
    if a.dtype.kind == "M" and origin is None:
        raise TypeError("`s` must be real numbers for a curve fitted to float times; got "
                        f"dtype {a.dtype} (fit with datetime64 times to evaluate at them).")
    _no_nat(a, "s", "s.flat[{}]")
    if a.dtype.kind == "m":
        return _difference(a, np.zeros((), dtype=a.dtype), "s")
    return _difference(a, np.asarray(origin), "s")
