"""Times as numbers: ``datetime64`` times become float seconds from an origin
(recorded on the curve, so that it is evaluated at ``datetime64`` times too)."""

from __future__ import annotations

import numpy as np

__all__: list[str] = []


def times_to_seconds(t, name="t", origin="t[0]"):
    """``datetime64`` times as float seconds from `origin` (``"t[0]"``: the first
    one; None: a curve fitted to float times, which refuses them), and that origin.

    Returns ``(seconds, origin)``; any other input is returned unchanged with
    ``origin = None`` (:func:`manifit._validation.check_times` checks it next).
    """
    if isinstance(t, (str, bytes)):
        return t, None
    try:
        a = np.asarray(t)
    except Exception:                     # ragged input: check_times reports it
        return t, None
    if a.dtype.kind != "M":
        return t, None
    if origin is None:
        raise TypeError(f"`{name}` must be real numbers for a curve fitted to float times; got "
                        f"dtype {a.dtype} (fit with datetime64 times to use them).")
    if a.ndim != 1:
        raise ValueError(f"`{name}` must be 1-D; got {name}.shape = {a.shape}.")
    if a.size == 0:
        return np.empty(0), None          # check_times reports the size
    nat = np.isnat(a)
    if nat.any():
        i = int(np.argmax(nat))
        raise ValueError(f"`{name}` must not contain NaT; {name}[{i}] = NaT.")
    origin = a[0] if isinstance(origin, str) else origin
    return (a - origin) / np.timedelta64(1, "s"), origin


def stamp_time_origin(curve, origin):
    """Record a ``datetime64`` time origin on `curve` (plain scalars, so that
    curve files keep it: the count since the epoch and the unit)."""
    if origin is not None:
        unit = np.datetime_data(origin.dtype)[0]
        curve._t_origin_count = int(origin.astype(np.int64))
        curve._t_origin_unit = str(unit)
    return curve


def time_origin(curve):
    """The ``datetime64`` origin of a curve's times, or None."""
    d = curve.__dict__
    if "_t_origin_count" not in d:
        return None
    return np.datetime64(d["_t_origin_count"], d["_t_origin_unit"])


def eval_times_to_seconds(s, origin):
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
