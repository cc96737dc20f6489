"""Reading the command line's data files: CSV/TSV tables, ``.npy`` and ``.npz``
arrays, checked and shaped for a manifold.  Bad input raises :class:`InputError`
with one line naming the file, row and column."""

from __future__ import annotations

import csv
import io
import math
import os
import stat

__all__ = ["InputError", "read_data"]


class InputError(ValueError):
    """Bad input from the user: printed as one line, exit status 2."""


def _regular_input(path, what="file"):
    """Refuse a missing path or one that is not a regular file (a FIFO would block)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    if not stat.S_ISREG(st.st_mode):
        from ._files import _kind

        raise InputError(f"{path}: the {what} is {_kind(st.st_mode)}, not a regular file")


# ---------------------------------------------------------------- data files
def _coord_names(prefix, shape):
    import numpy as np

    if len(shape) == 0:
        return [prefix]
    return [prefix + "_".join(map(str, idx)) for idx in np.ndindex(*shape)]


def _parse_number(text, where):
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"{where}: {text.strip()!r} is not a number") from None
    if not math.isfinite(v):
        raise InputError(f"{where}: {text.strip()!r} is not a finite number")
    return v


def _read_csv_table(path):
    """Rows of floats of a CSV file, with their line numbers; a header line is skipped."""
    _regular_input(path, "data file")
    try:
        # utf-8-sig drops a byte-order mark; newline=None reads LF, CRLF and CR alike.
        with open(path, encoding="utf-8-sig", newline=None) as f:
            text = f.read()
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text CSV file (use .npy or .npz for binary data)") \
            from None
    delim = "\t" if path.lower().endswith(".tsv") else ","
    rows, lines = [], []
    header_seen = False
    try:
        for lineno, row in enumerate(csv.reader(io.StringIO(text), delimiter=delim), start=1):
            if not row or all(not c.strip() for c in row) or row[0].lstrip().startswith("#"):
                continue
            if not header_seen and not rows:
                header_seen = True
                try:
                    [float(c) for c in row]
                except ValueError:
                    continue                                 # the header line
            rows.append([_parse_number(c, f"{path}, row {lineno}, column {j + 1}")
                         for j, c in enumerate(row)])
            lines.append(lineno)
    except csv.Error as exc:
        raise InputError(f"{path}: not a readable CSV file ({exc})") from None
    return rows, lines


_NUMPY_ERRORS = (ValueError, OSError, EOFError, KeyError, IndexError, OverflowError,
                 MemoryError)


def _read_numpy(path):
    """``(t, y)`` of an .npz with arrays t and y, or ``(None, table)``."""
    import zipfile
    import zlib

    import numpy as np

    try:
        arr = np.load(path, allow_pickle=False)
        if not hasattr(arr, "files"):
            return None, np.asarray(arr)
        with arr:
            names = set(arr.files)
            if {"t", "y"} <= names:
                return np.asarray(arr["t"]), np.asarray(arr["y"])
            if len(names) == 1:
                return None, np.asarray(arr[next(iter(names))])
    except (*_NUMPY_ERRORS, zipfile.BadZipFile, zlib.error) as exc:
        raise InputError(f"{path}: not a readable NumPy file ({type(exc).__name__}: "
                         f"{exc})") from None
    raise InputError(f"{path}: expected arrays 't' and 'y' (or a single table); found "
                     f"{', '.join(sorted(names)) or 'none'}")


def read_data(path, M, spec, project=False):
    """Times and points of a data file for manifold `M`.

    CSV (``.csv``, ``.txt``, ``.tsv``): a header line, then one row per time: the
    time, then the point's coordinates row-major (``prod(point_shape)`` values).
    ``.npy``: the same table as a 2-D array.  ``.npz``: arrays ``t`` (n,) and
    ``y`` (n, *point_shape), or one array laid out as the table.

    Returns ``(t, y, where)`` with ``where(i)`` naming the row of point ``i``.
    """
    import numpy as np

    from .._validation import ON_MANIFOLD_ATOL

    ps = tuple(M.point_shape)
    k = int(np.prod(ps)) if ps else 1
    low = path.lower()
    _regular_input(path, "data file")
    if low.endswith((".npy", ".npz")):
        t, y = _read_numpy(path)
        if y.dtype.kind not in "biuf" or (t is not None and t.dtype.kind not in "biuf"):
            raise InputError(f"{path}: arrays must hold real numbers")
        if t is None:
            if y.ndim != 2 or y.shape[1] != 1 + k:
                raise InputError(f"{path}: expected a table of shape (n, {1 + k}) (time, then "
                                 f"{k} coordinates of {spec}); got shape {y.shape}")
            t, y = y[:, 0], y[:, 1:]
        if (t.ndim != 1 or y.ndim < 1 or y.shape[0] != t.shape[0]
                or int(np.prod(y.shape[1:])) != k):
            raise InputError(f"{path}: expected t of shape (n,) and y of shape (n, "
                             f"{', '.join(map(str, ps))}) for {spec}; got t {t.shape}, "
                             f"y {y.shape}")
        t = t.astype(float)
        y = y.astype(float).reshape((len(t),) + ps)
        where = lambda i: f"{path}, row {i + 1} (index {i})"  # noqa: E731
        bad = ~np.isfinite(t)
        if bad.any():
            raise InputError(f"{where(int(np.argmax(bad)))}: the time is not finite")
        badp = ~np.all(np.isfinite(y.reshape(len(t), -1)), axis=1)
        if badp.any():
            raise InputError(f"{where(int(np.argmax(badp)))}: the point has NaN or inf")
    else:
        rows, lines = _read_csv_table(path)
        if not rows:
            raise InputError(f"{path}: no data rows")
        for r, ln in zip(rows, lines):
            if len(r) != 1 + k:
                raise InputError(f"{path}, row {ln}: expected {1 + k} columns (time, then "
                                 f"{k} coordinates of {spec}), got {len(r)}")
        table = np.array(rows)
        t, y = table[:, 0], table[:, 1:].reshape((len(rows),) + ps)
        where = lambda i: f"{path}, row {lines[i]}"  # noqa: E731
    if len(t) < 2:
        raise InputError(f"{path}: at least two data points are needed, got {len(t)}")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0)) + 1
        col = ", column 1" if not low.endswith((".npy", ".npz")) else ""
        raise InputError(f"{where(i)}{col}: time {float(t[i])!r} is not after the previous "
                         f"time {float(t[i - 1])!r}; times must be strictly increasing")
    if project:
        try:
            y = np.asarray(M.projection(y), dtype=float)
        except NotImplementedError:
            raise InputError(f"--project: {spec} has no projection onto the manifold") \
                from None
    on = np.asarray(M.check_point(y, atol=ON_MANIFOLD_ATOL))
    if not on.all():
        i = int(np.argmax(~on))
        cols = "" if low.endswith((".npy", ".npz")) else f", columns 2-{1 + k}"
        raise InputError(f"{where(i)}{cols}: the point is not on {spec} (to within "
                         f"{ON_MANIFOLD_ATOL:g}); fix it or pass --project to project every "
                         "point onto the manifold")
    return t, y, where


