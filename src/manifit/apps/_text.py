"""Text input of the readers and the command line: a file name, a file object or
standard input read as text (byte-order marks honoured, other encodings and
binary files refused by name, FIFOs never opened for reading), and numbers read
strictly (``1_0``, ``١``, ``nan`` and ``inf`` are not data).

Every error is an :class:`~manifit.apps._errors.InputError` (a ``ValueError``)
whose message names the file, the line and the fix.
"""

from __future__ import annotations

import codecs
import math
import os
import re
import stat

from ._errors import InputError

__all__ = ["read_source", "number", "parse_number_cells", "TIME_UNITS", "time_unit", "split_unit",
           "seconds"]

#: Largest text file read (bytes): beyond it the file is refused, not read.
MAX_TEXT_BYTES = 1 << 31

_BOMS = ((codecs.BOM_UTF32_LE, "utf-32"), (codecs.BOM_UTF32_BE, "utf-32"),
         (codecs.BOM_UTF8, "utf-8-sig"), (codecs.BOM_UTF16_LE, "utf-16"),
         (codecs.BOM_UTF16_BE, "utf-16"))


def _kind(mode):
    from ._files import _kind as kind

    return kind(mode)


def _read_path(name):
    """The bytes of the regular file `name`; a FIFO, device or folder is refused
    without blocking (opened non-blocking and checked before any read)."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(name, flags)
    except FileNotFoundError:
        raise InputError(f"{name}: no such file") from None
    except IsADirectoryError:
        raise InputError(f"{name}: the path is a directory, not a regular file") from None
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(f.fileno())
        if not stat.S_ISREG(st.st_mode):
            raise InputError(f"{name}: the path is {_kind(st.st_mode)}, not a regular file")
        if st.st_size > MAX_TEXT_BYTES:
            raise InputError(f"{name}: {st.st_size} bytes is more than a text table this "
                             f"reader takes ({MAX_TEXT_BYTES} bytes)")
        return f.read()


def decode(data, name):
    """`data` (bytes) as text: UTF-8 (a byte-order mark dropped), or UTF-16/32
    with their byte-order mark; anything else is refused naming the file."""
    for bom, codec in _BOMS:
        if data.startswith(bom):
            try:
                text = data.decode(codec)
            except UnicodeDecodeError as exc:
                raise InputError(f"{name}: starts with a {codec.upper()} byte-order mark but "
                                 f"byte {exc.start} is not {codec.upper()}; save the file "
                                 "as UTF-8 text") from None
            return text.lstrip("\ufeff")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        hint = ("a binary file" if b"\0" in data[:4096] else
                "text in another encoding (latin-1, cp1252, ...)")
        raise InputError(f"{name}: not UTF-8 text (byte 0x{data[exc.start]:02x} on line "
                         f"{line}; {hint}); save it as UTF-8, e.g. iconv -f latin1 -t utf-8"
                         ) from None
    if "\0" in text:
        raise InputError(f"{name}: holds NUL bytes (a binary file, not a text table)")
    return text


def read_source(src, what="path"):
    """``(name, text)`` of `src`: a file name (str or os.PathLike), a file object
    (text or binary: its ``read()``), or ``"-"`` for standard input.  Line ends
    (LF, CRLF, CR) become LF."""
    if hasattr(src, "read"):
        name = getattr(src, "name", None)
        name = name if isinstance(name, str) and name else f"the file object given as `{what}`"
        try:
            data = src.read()
        except UnicodeDecodeError:
            raise InputError(f"{name}: not UTF-8 text; open the file with encoding='utf-8' or "
                             "in binary mode") from None
        if isinstance(data, str):
            text = data.lstrip("\ufeff")
        elif isinstance(data, (bytes, bytearray, memoryview)):
            text = decode(bytes(data), name)
        else:
            raise TypeError(f"`{what}` must be a file name or a file object whose read() gives "
                            f"str or bytes; read() gave {type(data).__name__}.")
    elif isinstance(src, (str, os.PathLike)):
        name = os.fspath(src)
        if isinstance(name, bytes):
            name = os.fsdecode(name)
        if not name:
            raise ValueError(f"`{what}` must be a file name; got an empty string.")
        if name == "-":
            import sys

            buf = getattr(sys.stdin, "buffer", None)
            data = buf.read() if buf is not None else sys.stdin.read().encode("utf-8")
            name, text = "standard input", decode(data, "standard input")
        else:
            text = decode(_read_path(name), name)
    else:
        raise TypeError(f"`{what}` must be a file name (str or os.PathLike) or a file object; "
                        f"got {type(src).__name__}.")
    return name, text.replace("\r\n", "\n").replace("\r", "\n")


# ------------------------------------------------------------------- tables
_ISO = re.compile(r"^\s*[+-]?\d{4,}-\d\d-\d\d")


def _is_value(cell):
    """A number or an ISO-8601 date (a data cell rather than a column name)."""
    try:
        float(cell)
        return True
    except ValueError:
        return bool(_ISO.match(cell))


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
    elif '"' not in text:
        split = lambda line: line.split(delim)            # noqa: E731  (no quoting: as csv)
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


def split_unit(name):
    """``(base, unit)`` of a column name: the base in lower case without spaces
    or a leading ``#``, and the unit written in brackets after it (``"timestamp
    [ns]"`` -> ``("timestamp", "ns")``; ``"q_RS_w []"`` -> ``("q_rs_w", "")``), or
    None when there is none."""
    s = name.strip().strip("\"'").lstrip("#").strip()
    m = re.search(r"\s*[\[(]([^\])]*)[\])]\s*$", s)
    unit = None
    if m:
        unit, s = m.group(1).strip(), s[:m.start()]
    return "".join(s.lower().split()), unit



# ------------------------------------------------------------------- numbers
_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)
_INTEGER = re.compile(r"[+-]?[0-9]+", re.ASCII)


def number(cell, where):
    """The finite float written in `cell` (ASCII decimal or exponent form only:
    ``1_0``, non-ASCII digits, ``nan`` and ``inf`` are refused naming `where`)."""
    text = cell.strip()
    if not _NUMBER.fullmatch(text):
        shown = text if len(text) <= 40 else text[:40] + "..."
        if text.lower().lstrip("+-") in ("nan", "inf", "infinity"):
            raise InputError(f"{where}: {shown!r} is not a finite number")
        raise InputError(f"{where}: {shown!r} is not a number")
    v = float(text)
    if not math.isfinite(v):
        raise InputError(f"{where}: {text!r} overflows a float (largest about 1.8e308)")
    return v


#: The characters of the numbers :func:`number` accepts (no ``_``, letters or
#: non-ASCII digits: ``1_0``, ``nan``, ``inf`` and ``١`` are not data).
_NUMBER_CHARS = frozenset("0123456789+-.eE\n")


def numbers(cells, where):
    """The finite floats of `cells` (a list of str) as an array, read as
    :func:`number` reads one (their characters checked at once, then NumPy's
    conversion); the first bad cell is named by ``where(i)``."""
    import numpy as np

    stripped = [c.strip() for c in cells]
    if set("\n".join(stripped)) <= _NUMBER_CHARS:
        try:
            with np.errstate(over="ignore"):
                a = np.array(stripped, dtype=float) if stripped else np.zeros(0)
        except ValueError:                             # a malformed cell: named below
            a = None
        if a is not None:
            bad = ~np.isfinite(a)
            if not bad.any():
                return a
            i = int(np.argmax(bad))
            number(stripped[i], where(i))              # raises: overflows a float
    for i, c in enumerate(stripped):
        number(c, where(i))
    raise AssertionError("unreachable")  # pragma: no cover


def parse_number_cells(rows, cols, where):
    """A float array ``(len(rows), len(cols))`` of the cells ``rows[i][j]`` for
    ``j`` in `cols`; ``where(i, j)`` names a cell in errors."""
    import numpy as np

    out = np.empty((len(rows), len(cols)))
    for i, r in enumerate(rows):
        for k, j in enumerate(cols):
            out[i, k] = number(r[j], where(i, j))
    return out


# --------------------------------------------------------------------- times
#: Time units in column headers (``timestamp [ns]``) and their seconds.
TIME_UNITS = {"s": 1, "sec": 1, "secs": 1, "seconds": 1, "ms": 10 ** 3, "us": 10 ** 6,
              "µs": 10 ** 6, "μs": 10 ** 6, "ns": 10 ** 9}


def time_unit(unit, column):
    """The number of `unit` in a second (``"ns"`` -> 10**9); an unknown unit is
    an error naming the column."""
    u = unit.strip().lower()
    if u not in TIME_UNITS:
        raise InputError(f"{column}: the time unit [{unit}] is unknown; use [s], [ms], [us] or "
                         "[ns]")
    return TIME_UNITS[u]


def seconds(cells, per_second, where):
    """Times in seconds from cells counting ``1 / per_second`` each: integers
    exactly (``1403636580838555648`` ns is 1403636580.8385556 s correctly
    rounded), decimals as floats."""
    import numpy as np

    if per_second == 1:
        return numbers(cells, where)
    out = np.empty(len(cells))
    for i, c in enumerate(cells):
        text = c.strip()
        if _INTEGER.fullmatch(text):
            out[i] = int(text) / per_second
        else:
            out[i] = number(text, where(i)) / per_second
    return out
