"""Reading the command line's data files: CSV/TSV tables, ``.npy`` and ``.npz``
arrays, checked and shaped for a manifold.  Bad input raises :class:`InputError`
with one line naming the file, row and column."""

from __future__ import annotations

import math
import os
import re
import stat
from typing import NamedTuple

__all__ = ["InputError", "DataSet", "read_data", "parse_times"]


from ._errors import InputError  # noqa: E402
from .columns import _NEAR, _coord_names, default_layout, layout_from_header  # noqa: E402,F401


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
def _parse_number(text, where):
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"{where}: {text.strip()!r} is not a number") from None
    if not math.isfinite(v):
        raise InputError(f"{where}: {text.strip()!r} is not a finite number")
    return v


_ISO = re.compile(r"^\s*[+-]?\d{4,}-\d\d-\d\d")


def _is_value(cell):
    """A number or an ISO-8601 date (a data cell rather than a column name)."""
    try:
        float(cell)
        return True
    except ValueError:
        return bool(_ISO.match(cell))


def _read_text(path):
    """The text of `path` (``-``: standard input), without a byte-order mark."""
    if path == "-":
        import sys

        data = sys.stdin.buffer.read() if hasattr(sys.stdin, "buffer") else \
            sys.stdin.read().encode("utf-8")
        try:
            text = data.decode("utf-8-sig")
        except UnicodeDecodeError:
            raise InputError("standard input: not UTF-8 text") from None
        return text.replace("\r\n", "\n").replace("\r", "\n")
    _regular_input(path, "data file")
    try:
        # utf-8-sig drops a byte-order mark; newline=None reads LF, CRLF and CR alike.
        with open(path, encoding="utf-8-sig", newline=None) as f:
            return f.read()
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text CSV file (use .npy or .npz for binary data)") \
            from None


def _split(text, path):
    """``(header, rows, lines)``: the header's cells (or None), the data rows' cells
    and their line numbers.  Commas, tabs or runs of spaces separate the cells
    (the first data line decides); ``#`` lines are comments, except that the last
    one before the data serves as the header when it has as many names as the
    data have columns (``# timestamp tx ty tz qx qy qz qw``)."""
    lines = text.splitlines()
    first = next((ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")), "")
    if path.lower().endswith(".tsv") or ("\t" in first and "," not in first):
        delim = "\t"
    elif "," in first:
        delim = ","
    else:
        delim = None                                       # runs of whitespace
    if delim is None:
        split = lambda line: line.split()                 # noqa: E731
    else:
        import csv

        def split(line):
            try:
                return next(csv.reader([line], delimiter=delim), [])
            except csv.Error as exc:
                raise InputError(f"{path}: not a readable CSV file ({exc})") from None
    header, comment, rows, linenos = None, None, [], []
    for lineno, line in enumerate(lines, start=1):
        if line.lstrip().startswith("#"):
            if not rows and header is None:
                comment = split(line.lstrip()[1:])
            continue
        row = split(line)
        if not row or all(not c.strip() for c in row):
            continue
        if header is None and not rows and not all(_is_value(c) for c in row):
            header = row
            continue
        rows.append(row)
        linenos.append(lineno)
    if header is None and comment and rows and len(comment) == len(rows[0]) and \
            not any(_is_value(c) for c in comment):
        header = comment
    return header, rows, linenos


def _read_csv_table(path):
    """Rows of floats of a CSV file, with their line numbers; a header line is skipped."""
    _, cells, lines = _split(_read_text(path), path)
    rows = [[_parse_number(c, f"{path}, row {ln}, column {j + 1}") for j, c in enumerate(r)]
            for r, ln in zip(cells, lines)]
    return rows, lines


def parse_times(cells, where):
    """Times of a column: numbers (seconds), or ISO-8601 dates and times
    (``2024-05-01T12:00:00.25``, ``Z`` or ``+02:00`` allowed) as ``datetime64[ns]``
    in UTC."""
    import numpy as np

    if not cells or not _ISO.match(cells[0]):
        return np.array([_parse_number(c, where(i)) for i, c in enumerate(cells)])
    out = np.empty(len(cells), dtype="datetime64[ns]")
    zone = re.compile(r"(Z|[+-]\d\d:?\d\d)$")
    for i, c in enumerate(cells):
        s = c.strip().replace(" ", "T")
        m = zone.search(s) if "T" in s else None
        shift = 0
        if m:
            s = s[:m.start()]
            z = m.group(1).replace(":", "")
            if z != "Z":
                shift = (1 if z[0] == "+" else -1) * (int(z[1:3]) * 60 + int(z[3:5]))
        try:
            out[i] = np.datetime64(s, "ns") - np.timedelta64(shift, "m")
        except ValueError:
            raise InputError(f"{where(i)}: {c.strip()!r} is not a number or an ISO-8601 time "
                             "(e.g. 2024-05-01T12:00:00.5)") from None
    return out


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


class DataSet(NamedTuple):
    """What :func:`read_data` read: times (float seconds, or ``datetime64``),
    points, ``where(i)`` naming the row of point ``i``, the column layout, and
    notes for the user (one line each)."""

    t: object
    y: object
    where: object
    layout: object
    notes: list


def read_data(path, M, spec, project=False, columns=None):
    """Times and points of a data file for manifold `M`.

    CSV (``.csv``, ``.txt``, ``.tsv``, or ``-`` for standard input): an optional
    header naming the columns (see :mod:`manifit.apps.columns`), then one row
    per time; commas, tabs or spaces separate the cells.  The time is a number
    (seconds) or an ISO-8601 date and time.  ``.npy``: a table, time first.
    ``.npz``: arrays ``t`` (n,) (numbers or ``datetime64``) and ``y`` (n,
    *point_shape), or one array laid out as the table.  `columns` (a list of
    names) replaces the header.  Points within 1e-5 of the manifold (values
    rounded to 6 decimals) are projected onto it with a note; `project`
    projects every point.

    Returns a :class:`DataSet`.
    """
    import numpy as np

    from .._validation import ON_MANIFOLD_ATOL

    ps = tuple(M.point_shape)
    k = int(np.prod(ps)) if ps else 1
    low = path.lower()
    notes = []
    binary = low.endswith((".npy", ".npz")) and path != "-"
    name = "standard input" if path == "-" else path
    header, cols, jt = None, [], 0
    if binary:
        _regular_input(path, "data file")
        t, y = _read_numpy(path)
        if y.dtype.kind not in "biuf" or (t is not None and t.dtype.kind not in "biufM"):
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
        t = t if t.dtype.kind == "M" else t.astype(float)
        y = y.astype(float).reshape((len(t),) + ps)
        where = lambda i: f"{path}, row {i + 1} (index {i})"  # noqa: E731
        bad = np.isnat(t) if t.dtype.kind == "M" else ~np.isfinite(t)
        if bad.any():
            raise InputError(f"{where(int(np.argmax(bad)))}: the time is not finite")
        badp = ~np.all(np.isfinite(y.reshape(len(t), -1)), axis=1)
        if badp.any():
            raise InputError(f"{where(int(np.argmax(badp)))}: the point has NaN or inf")
        layout = default_layout(M, spec, k)
    else:
        header, cells, lines = _split(_read_text(path), path)
        if columns is not None:
            header = columns
        if not cells:
            raise InputError(f"{name}: no data rows")
        ncol = len(header) if header is not None else len(cells[0])
        for r, ln in zip(cells, lines):
            if len(r) != ncol:
                what = (f"{ncol} columns ({'--columns ' if columns else ''}"
                        f"{', '.join(h.strip() for h in header)})"
                        if header is not None else f"{ncol} columns, as row {lines[0]}")
                raise InputError(f"{name}, row {ln}: expected {what}, got {len(r)}")
        if header is not None:
            src = "--columns" if columns is not None else f"{name}, header"
            jt, cols, layout = layout_from_header(header, M, spec, src)
        else:
            jt, cols = 0, list(range(1, ncol))
            layout = default_layout(M, spec, ncol - 1)
            if layout is None:
                hint = ""
                if spec == "se3" and ncol == 8:
                    hint = "; for t tx ty tz qx qy qz qw add that header or pass --format tum"
                raise InputError(f"{name}, row {lines[0]}: expected {1 + k} columns (time, then "
                                 f"{k} coordinates of {spec}), got {ncol}{hint}")
        where = lambda i: f"{name}, row {lines[i]}"  # noqa: E731
        t = parse_times([r[jt] for r in cells],
                        lambda i: f"{name}, row {lines[i]}, column {jt + 1}")
        table = np.array([[_parse_number(r[j], f"{name}, row {ln}, column {j + 1}")
                           for j in cols] for r, ln in zip(cells, lines)]).reshape(len(cells), -1)
        y = layout.points(table, M, where, notes)
    if len(t) < 2:
        raise InputError(f"{name}: at least two data points are needed, got {len(t)}")
    secs = (t - t[0]) / np.timedelta64(1, "s") if t.dtype.kind == "M" else t
    dt = np.diff(secs)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0)) + 1
        col = f", column {jt + 1}" if not binary else ""
        show = (lambda v: str(v)) if t.dtype.kind == "M" else (lambda v: repr(float(v)))
        raise InputError(f"{where(i)}{col}: time {show(t[i])} is not after the previous "
                         f"time {show(t[i - 1])}; times must be strictly increasing")
    if project:
        try:
            y = np.asarray(M.projection(y), dtype=float)
        except NotImplementedError:
            raise InputError(f"--project: {spec} has no projection onto the manifold") \
                from None
    on = np.asarray(M.check_point(y, atol=ON_MANIFOLD_ATOL))
    if not on.all():
        near = np.asarray(M.check_point(y, atol=_NEAR))
        proj = None
        if near.all():
            try:
                proj = np.asarray(M.projection(y), dtype=float)
            except NotImplementedError:
                proj = None
        if proj is None or not np.all(M.check_point(proj, atol=ON_MANIFOLD_ATOL)):
            i = int(np.argmax(~near)) if not near.all() else int(np.argmax(~on))
            contiguous = cols == list(range(cols[0], cols[0] + len(cols))) if cols else True
            cols_txt = "" if binary else f", columns {cols[0] + 1}-{cols[-1] + 1}" \
                if contiguous else f", columns {', '.join(str(j + 1) for j in cols)}"
            raise InputError(f"{where(i)}{cols_txt}: the point is not on {spec} (to within "
                             f"{_NEAR:g}); fix it or pass --project to project every "
                             "point onto the manifold")
        moved = np.sqrt(np.sum((proj - y).reshape(len(y), -1) ** 2, axis=1))
        notes.append(f"{int(np.sum(~on))} of {len(y)} points were off {spec} by at most "
                     f"{float(np.max(moved)):.2g} (rounded values); projected onto it")
        y = np.where(on.reshape((-1,) + (1,) * len(ps)), y, proj)
    return DataSet(t, y, where, layout, notes)
