"""Reading the command line's data files: CSV/TSV tables, ``.npy`` and ``.npz``
arrays, checked and shaped for a manifold.  Bad input raises :class:`InputError`
with one line naming the file, row and column."""

from __future__ import annotations

import os
import re
import stat
from typing import NamedTuple

__all__ = ["InputError", "DataSet", "read_data", "parse_times", "check_increasing"]


from ._errors import InputError  # noqa: E402
from ._text import _ISO, _is_value, _split  # noqa: E402,F401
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
    """The finite float in `text` (strictly: see :func:`manifit.apps._text.number`)."""
    from ._text import number

    return number(text, where)


def _read_text(path):
    """The text of `path` (``-``: standard input, or a file object): UTF-8 without
    a byte-order mark (or UTF-16/32 with one), line ends made LF."""
    from ._text import read_source

    return read_source(path, "data file")[1]


def _read_csv_table(path):
    """Rows of floats of a CSV file, with their line numbers; a header line is skipped."""
    _, cells, lines = _split(_read_text(path), path)
    rows = [[_parse_number(c, f"{path}, row {ln}, column {j + 1}") for j, c in enumerate(r)]
            for r, ln in zip(cells, lines)]
    return rows, lines


def parse_times(cells, where, per_second=1):
    """Times of a column: numbers (seconds, or counts of ``1 / per_second`` s:
    integers divided exactly), or ISO-8601 dates and times
    (``2024-05-01T12:00:00.25``, ``Z`` or ``+02:00`` allowed) as ``datetime64[ns]``
    in UTC."""
    import numpy as np

    if not cells or not _ISO.match(cells[0]):
        from ._text import seconds

        return seconds(cells, per_second, where)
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
    (seconds, or the unit of its header: ``timestamp [ns]``) or an ISO-8601
    date and time.  ``.npy``: a table, time first.  ``.npz``: arrays ``t`` (n,)
    (numbers or ``datetime64``) and ``y`` (n, *point_shape), or one array laid
    out as the table.  `columns` (a list of names) replaces the header.
    Points within 1e-5 of the manifold (values rounded to 6 decimals) and
    quaternions within 1e-3 of unit norm are projected onto it with a note;
    `project` projects every point.

    Returns a :class:`DataSet`.
    """
    binary = path != "-" and path.lower().endswith((".npy", ".npz"))
    name = "standard input" if path == "-" else path
    notes = []
    if binary:
        t, y, where, layout = _read_binary(path, M, spec)
        cols_txt, col = "", ""
    else:
        t, y, where, layout, cols, jt = _read_table(path, name, M, spec, columns, project, notes)
        cols_txt, col = _columns_text(cols), f", column {jt + 1}"
    if len(t) < 2:
        raise InputError(f"{name}: at least two data points are needed, got {len(t)}")
    check_increasing(t, where, col)
    if spec == "quaternions":                   # the one rule for rounded quaternions
        from ._poses import unit_quaternions

        y, more = unit_quaternions(y.reshape(len(y), 4), where, project, "--project")
        notes.extend(more)
    y = _onto_manifold(y, M, spec, project, where, cols_txt, notes)
    return DataSet(t, y, where, layout, notes)


def _columns_text(cols):
    if not cols:
        return ""
    if cols == list(range(cols[0], cols[0] + len(cols))):
        return f", columns {cols[0] + 1}-{cols[-1] + 1}"
    return f", columns {', '.join(str(j + 1) for j in cols)}"


def _read_binary(path, M, spec):
    """``(t, y, where, layout)`` of an ``.npy`` table or ``.npz`` of t and y."""
    import numpy as np

    ps = tuple(M.point_shape)
    k = int(np.prod(ps)) if ps else 1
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
    return t, y, where, default_layout(M, spec, k)


def _check_shape(cells, lines, header, name, columns):
    ncol = len(header) if header is not None else len(cells[0])
    for r, ln in zip(cells, lines):
        if len(r) != ncol:
            what = (f"{ncol} columns ({'--columns ' if columns else ''}"
                    f"{', '.join(h.strip() for h in header)})"
                    if header is not None else f"{ncol} columns, as row {lines[0]}")
            raise InputError(f"{name}, row {ln}: expected {what}, got {len(r)}")
    return ncol


def _positional(M, spec, ncol, name, line):
    """The layout of a headerless table of `ncol` columns (time first)."""
    import numpy as np

    layout = default_layout(M, spec, ncol - 1)
    if layout is None:
        k = int(np.prod(M.point_shape)) if M.point_shape else 1
        hint = ""
        if spec == "se3" and ncol == 8:
            hint = "; for t tx ty tz qx qy qz qw add that header or pass --format tum"
        raise InputError(f"{name}, row {line}: expected {1 + k} columns (time, then "
                         f"{k} coordinates of {spec}), got {ncol}{hint}")
    return 0, list(range(1, ncol)), layout


def _read_table(path, name, M, spec, columns, project, notes):
    """``(t, y, where, layout, cols, jt)`` of a CSV table."""
    import numpy as np

    header, cells, lines = _split(_read_text(path), name)
    if columns is not None:
        header = columns
    if not cells:
        raise InputError(f"{name}: no data rows")
    ncol = _check_shape(cells, lines, header, name, columns)
    per_second = 1
    if header is not None:
        src = "--columns" if columns is not None else f"{name}, header"
        jt, cols, layout, per_second, more = layout_from_header(header, M, spec, src)
        notes.extend(more)
    else:
        jt, cols, layout = _positional(M, spec, ncol, name, lines[0])
    where = lambda i: f"{name}, row {lines[i]}"  # noqa: E731
    t = parse_times([r[jt] for r in cells],
                    lambda i: f"{name}, row {lines[i]}, column {jt + 1}", per_second)
    table = np.array([[_parse_number(r[j], f"{name}, row {ln}, column {j + 1}")
                       for j in cols] for r, ln in zip(cells, lines)]).reshape(len(cells), -1)
    y = layout.points(table, M, where, notes, project)
    return t, y, where, layout, cols, jt


def check_increasing(t, where, col=""):
    """Refuse times that do not increase, naming the file line of the later one."""
    import numpy as np

    secs = (t - t[0]) / np.timedelta64(1, "s") if t.dtype.kind == "M" else t
    dt = np.diff(secs)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0)) + 1
        show = (lambda v: str(v)) if t.dtype.kind == "M" else (lambda v: repr(float(v)))
        what = "repeats" if dt[i - 1] == 0 else "is before"
        raise InputError(f"{where(i)}{col}: time {show(t[i])} is not after the previous "
                         f"time {show(t[i - 1])} ({what} it); times must be strictly "
                         "increasing: remove or merge the repeated stamps, or sort the rows")


def _onto_manifold(y, M, spec, project, where, cols_txt, notes):
    """`y` projected onto `M` (every point with `project`, else those within
    1e-5 with a note); a point further off is an error naming its row."""
    import numpy as np

    from .._validation import ON_MANIFOLD_ATOL

    ps = tuple(M.point_shape)
    if project:
        try:
            y = np.asarray(M.projection(y), dtype=float)
        except NotImplementedError:
            raise InputError(f"--project: {spec} has no projection onto the manifold") \
                from None
    on = np.asarray(M.check_point(y, atol=ON_MANIFOLD_ATOL))
    if on.all():
        return y
    near = np.asarray(M.check_point(y, atol=_NEAR))
    proj = None
    if near.all():
        try:
            proj = np.asarray(M.projection(y), dtype=float)
        except NotImplementedError:
            proj = None
    if proj is None or not np.all(M.check_point(proj, atol=ON_MANIFOLD_ATOL)):
        i = int(np.argmax(~near)) if not near.all() else int(np.argmax(~on))
        raise InputError(f"{where(i)}{cols_txt}: the point is not on {spec} (to within "
                         f"{_NEAR:g}); fix it or pass --project to project every "
                         "point onto the manifold")
    moved = np.sqrt(np.sum((proj - y).reshape(len(y), -1) ** 2, axis=1))
    notes.append(f"{int(np.sum(~on))} of {len(y)} points were off {spec} by at most "
                 f"{float(np.max(moved)):.2g} (rounded values); projected onto it")
    return np.where(on.reshape((-1,) + (1,) * len(ps)), y, proj)
