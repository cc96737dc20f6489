"""Times and tables of ``manifit eval``: the ``--at`` times (ranges, lists, files,
standard input; ISO-8601 for curves fitted to ISO times) and the CSV / TUM / KITTI
output, written in chunks with Python's shortest round-trip numbers."""

from __future__ import annotations

import math
import os
import re
import sys

from .datafiles import _NUMPY_ERRORS, InputError, _parse_number, _regular_input

__all__ = ["parse_at", "write_table"]

#: Times evaluated and written per chunk by ``manifit eval``.
_CHUNK = 65536
_ISO_START = re.compile(r"^\s*\d{4}-\d\d-\d\d")


def _to_seconds(cells, origin, where):
    """Times given as numbers (seconds) or ISO-8601 strings (seconds from `origin`)."""
    import numpy as np

    from .datafiles import parse_times

    a = parse_times(cells, where)
    if a.dtype.kind == "M":
        if origin is None:
            raise InputError(f"{where(0)}: {cells[0].strip()!r} is an ISO time, but the curve "
                             "was fitted to times in seconds")
        return (a - origin) / np.timedelta64(1, "s")
    return a


def _parse_times(arg, origin=None):
    """`--at`: 'start:stop:step', a comma list, or a file of times (first column);
    ``-`` reads the file from standard input.  ISO-8601 times are accepted in lists
    and files when the curve was fitted to ISO times (`origin`)."""
    import numpy as np

    if arg == "-":
        from .datafiles import _read_text, _split

        _, cells, lines = _split(_read_text("-"), "-")
        if not cells:
            raise InputError("--at -: no times on standard input")
        return _Times(_to_seconds([c[0] for c in cells], origin,
                                  lambda i: f"standard input, row {lines[i]}"))
    if os.path.exists(arg) or arg.lower().endswith((".csv", ".txt", ".npy", ".tsv")):
        if not os.path.exists(arg):
            raise InputError(f"--at {arg}: no such file")
        _regular_input(arg, "times file")
        if arg.lower().endswith(".npy"):
            try:
                a = np.load(arg, allow_pickle=False)
            except _NUMPY_ERRORS as exc:
                raise InputError(f"{arg}: not a readable .npy file ({exc})") from None
            if not isinstance(a, np.ndarray) or a.dtype.kind not in "biuf":
                raise InputError(f"{arg}: the times must be real numbers")
            a = np.asarray(a, dtype=float).ravel()
            if not np.all(np.isfinite(a)):
                j = int(np.argmax(~np.isfinite(a)))
                raise InputError(f"{arg}: time number {j + 1} is not finite ({float(a[j])!r})")
            return _Times(a)
        from .datafiles import _read_text, _split

        _, cells, lines = _split(_read_text(arg), arg)
        if not cells:
            raise InputError(f"{arg}: no times")
        return _Times(_to_seconds([c[0] for c in cells], origin,
                                  lambda i: f"{arg}, row {lines[i]}, column 1"))
    if ":" in arg and not _ISO_START.match(arg):
        return _range(arg)
    cells = [p for p in arg.split(",") if p.strip()]
    if cells and _ISO_START.match(cells[0]):
        return _Times(_to_seconds(cells, origin, lambda i: f"--at {arg!r}"))
    return _Times(np.array([_parse_number(p, f"--at {arg!r}") for p in cells]))


def _range(arg):
    """`--at start:stop:step`: the stop is kept when it lies on the grid, decided
    exactly on the decimals as written (``1305031098.6659:1305031098.7159:0.01``
    has 6 times, although the floats of the ends differ by 0.04999995 s)."""
    from decimal import Decimal, InvalidOperation

    parts = arg.split(":")
    if len(parts) != 3:
        raise InputError(f"--at {arg!r}: expected start:stop:step, e.g. 0:10:0.01")
    a, b, h = (_parse_number(p, f"--at {arg!r}") for p in parts)
    if h <= 0:
        raise InputError(f"--at {arg!r}: the step must be > 0, got {h!r}")
    if b < a:
        raise InputError(f"--at {arg!r}: stop {b!r} is before start {a!r}")
    try:
        steps = (Decimal(parts[1].strip()) - Decimal(parts[0].strip())) / Decimal(parts[2].strip())
    except (InvalidOperation, ArithmeticError):
        steps = None
    if steps is None or not steps < 2 ** 53:
        raise InputError(f"--at {arg!r}: too many times ({(b - a) / h:.3g} steps); use a "
                         "larger step")
    count = int(steps) + 1                       # floor: the stop only when on the grid
    on_grid = steps == int(steps)
    decimals = None
    if not any(c in arg.lower() for c in "en"):
        decimals = max(len(p.strip().partition(".")[2]) for p in parts)
    return _Times(None, a, h, count, decimals, stop=b if on_grid else None)


def rate_times(hz, lo, hi):
    """`--rate HZ`: the times ``lo + k / HZ`` in the curve's domain (``hi`` kept
    when it lies on the grid to within rounding)."""
    steps = (hi - lo) * hz
    count = math.floor(steps + 1e-9 * max(1.0, steps)) + 1
    if not count < 2 ** 53:
        raise InputError(f"--rate {hz!r}: too many times ({steps:.3g}); use a lower rate")
    return _Times(None, lo, 1.0 / hz, count, None, per=hz,
                  stop=hi if abs(steps - round(steps)) <= 1e-9 * max(1.0, steps) else None)


class _Times:
    """Evaluation times, given as an array or as ``start + step * arange(count)``,
    produced in chunks so that a long range is never held in memory."""

    def __init__(self, values=None, start=0.0, step=1.0, count=0, decimals=None, per=None,
                 stop=None):
        self.values, self.start, self.step = values, start, step
        self.decimals = decimals         # a decimal grid 0:1:0.1 gives 0.3, not 0.30000000000000004
        self.per, self.stop = per, stop  # start + k / per (a rate); the exact last time
        self.size = len(values) if values is not None else count

    def _grid(self, i, j):
        import numpy as np

        k = np.arange(i, j, dtype=float)
        s = self.start + (k / self.per if self.per else self.step * k)
        if self.decimals is not None:
            s = np.round(s, self.decimals)
        if self.stop is not None and j == self.size and j > i:
            s[-1] = self.stop
        return s

    def chunks(self, size=None):
        size = _CHUNK if size is None else size      # read at call time (tests shrink it)
        for i in range(0, self.size, size):
            j = min(i + size, self.size)
            yield self.values[i:j] if self.values is not None else self._grid(i, j)

    def bounds(self):
        """(index, value) of the smallest and of the largest time."""
        import numpy as np

        if self.values is not None:
            i, j = int(np.argmin(self.values)), int(np.argmax(self.values))
            return (i, float(self.values[i])), (j, float(self.values[j]))
        last = self.size - 1
        return (0, self.start), (last, float(self._grid(last, last + 1)[0]))


def _time_strings(s, origin):
    """Times as text: Python's shortest round-trip form (``9.6``), or ISO-8601
    (UTC, to the nanosecond, trailing zeros dropped) from a ``datetime64`` origin."""
    import numpy as np

    if origin is None:
        return [repr(v) for v in np.asarray(s, dtype=float).tolist()]
    stamps = origin.astype("datetime64[ns]") + np.round(np.asarray(s) * 1e9).astype(
        "timedelta64[ns]")
    out = np.datetime_as_string(stamps, unit="ns")
    return [x.rstrip("0").rstrip(".") if "." in x else x for x in out.tolist()]


def _write_table(path, header, times, evaluate, inputs=(), origin=None, fmt="csv"):
    """Write the CSV (or TUM / KITTI) of ``evaluate(chunk)`` for every chunk of
    `times`, to stdout (`path` None or ``-``) or atomically to `path`; NaN results
    are refused.  Numbers are written in Python's shortest round-trip form."""
    import numpy as np

    from ._files import atomic_write

    sep = "," if fmt == "csv" else " "

    def write(f):
        if header:
            f.write(sep.join(header) + "\n")
        done = 0
        for s in times.chunks():
            values = np.asarray(evaluate(s)).reshape(len(s), -1)
            bad = ~np.all(np.isfinite(values), axis=1)
            if bad.any():
                j = int(np.argmax(bad))
                raise InputError(f"the curve is not finite at time {float(s[j])!r} (number "
                                 f"{done + j + 1}); nothing was written")
            cols = [_time_strings(s, origin)] if fmt != "kitti" else []
            cols += [list(map(repr, c)) for c in values.T.tolist()]
            f.write("".join(sep.join(r) + "\n" for r in zip(*cols)))
            done += len(s)

    if path is None or path == "-":
        write(sys.stdout)
    else:
        atomic_write(path, write, binary=False, name="-o", inputs=inputs)


parse_at, write_table = _parse_times, _write_table
