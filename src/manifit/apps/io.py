"""Curve files: :func:`save` a fitted curve to a versioned ``.npz`` and :func:`load` it back.

Layout of a curve file (a NumPy ``.npz`` archive, readable with
``np.load(path, allow_pickle=False)`` by any tool):

``manifest``
    A JSON document in a 0-d unicode array: ``format`` (``"manifit-curve"``),
    ``version`` (the integer :data:`FORMAT_VERSION`), ``manifold`` (the spec of
    :mod:`manifit.apps.specs`, e.g. ``"so3"``), ``class`` (the curve class name),
    ``method``, ``lam``, ``manifit_version``, ``arrays`` (names of the state
    arrays) and ``scalars`` (the non-array state, as ``[type, value]``).
``t``
    The knots (a copy, for other tools).
``state/<name>``
    One entry per array of the curve's state (``curve._state()``).

No Python object is pickled: loading reads only numbers and strings and never
runs code from the file.  :func:`load` checks the file before it allocates
(only a regular file is opened; the members' sizes in the zip directory and in
the ``.npy`` headers must match the shapes that the knots, the batch shape and
the manifold imply, and their sum must stay under ``max_bytes``), then checks
the state: dtypes, finiteness, increasing knots, the spacings equal to
``diff(t)``, points on the manifold and tangent vectors tangent.  Every
problem is a :class:`CurveFileError` (a ``ValueError``) naming the file.  Floats are stored in binary (arrays) or with
``repr`` (JSON scalars), so the round trip is exact: the loaded curve
evaluates to bit-identical arrays.
"""

from __future__ import annotations

import io as _io
import json
import os
import stat
import struct
import zipfile
import zlib
from typing import BinaryIO

import numpy as np

from ..methods import curve_classes
from ..methods._curve import ManifoldCurve
from ..manifolds import Manifold
from ._files import atomic_write
from ._state import (_DTYPES, CurveFileError, _expected_shape, _rules, _shape_ok,  # noqa: F401
                     check_state, member_rule)
from .specs import manifold_from_spec, spec_of

__all__ = ["save", "load", "CurveFileError", "FORMAT_VERSION", "MAX_BYTES"]

#: Version of the curve file format written by :func:`save`.  :func:`load` reads
#: every version up to this one.
FORMAT_VERSION = 1
#: Default cap of :func:`load` on the uncompressed size of a curve file (bytes).
MAX_BYTES = 1 << 30
_FORMAT = "manifit-curve"
_MANIFEST_MAX = 1 << 20          # bytes of the JSON manifest
_FREE_MAX = 1 << 20              # elements of a 1-D array whose length is free
_MEMBERS_MAX = 64


# ------------------------------------------------------------------ state rules
# Shapes of the state arrays per curve class: the leading axes (n = number of
# intervals, c = number of stored tangent vectors, "*" = free length), the
# trailing axes ("BP": batch and point shape, "B": batch only, "": none), the
# dtype kind, and what the values are ("point", "tangent@<array>[<lead>]",
# "any", "nan-ok").


# ------------------------------------------------------------------------ save
def _state_entries(curve):
    state = curve._state()
    arrays, scalars = {}, {}
    for key, val in state.items():
        if isinstance(val, np.ndarray):
            arrays["state/" + key] = val
        elif isinstance(val, tuple):
            scalars[key] = ["tuple", [v.item() if isinstance(v, np.generic) else v for v in val]]
        elif isinstance(val, bool):
            scalars[key] = ["bool", val]
        elif isinstance(val, int):
            scalars[key] = ["int", val]
        elif isinstance(val, float):
            scalars[key] = ["float", val]
        else:
            scalars[key] = ["str", str(val)]
    return state, arrays, scalars


def curve_bytes(curve):
    """The curve file of `curve`, as bytes (after the checks of :func:`save`)."""
    if not isinstance(curve, ManifoldCurve):
        raise TypeError(f"`curve` must be a manifit curve; got {type(curve).__name__}.")
    try:
        spec = spec_of(curve.manifold)
    except ValueError:
        raise ValueError(f"`curve` must lie on a manifold of manifit.manifolds to be saved; "
                         f"got a curve on {curve.manifold!r}.") from None
    state, arrays, scalars = _state_entries(curve)
    try:
        check_state(type(curve).__name__, curve.manifold, state, "`curve` must be a valid "
                    "curve (no NaN, consistent state) to be saved; it")
    except CurveFileError as exc:
        raise ValueError(str(exc)) from None
    from .._version import __version__

    manifest = {
        "format": _FORMAT, "version": FORMAT_VERSION, "manifold": spec,
        "class": type(curve).__name__, "method": curve.method, "lam": curve.lam,
        "manifit_version": __version__,
        "arrays": sorted(k[len("state/"):] for k in arrays), "scalars": scalars,
    }
    buf = _io.BytesIO()
    np.savez_compressed(buf, manifest=np.array(json.dumps(manifest)),
                        t=np.asarray(curve.t), **arrays)
    return buf.getvalue()


def save(curve: ManifoldCurve, path: str | os.PathLike[str] | BinaryIO) -> None:
    """Write `curve` to a curve file (``.npz``).

    Parameters
    ----------
    curve : ManifoldCurve
        A curve returned by :func:`manifit.make_smoothing_spline` or
        :func:`manifit.make_interp_spline`, on a manifold that a spec can name
        (every manifold of :mod:`manifit.manifolds`).
    path : str, os.PathLike or binary file object
        Destination, written as given (no suffix is appended; ``.npz`` is
        customary).  The file is written to a unique temporary file in the same
        folder and moved into place (``os.replace``), so that readers never see
        a partial file and concurrent saves do not collide; on any failure the
        temporary file is removed.  An existing regular file is replaced; a
        directory, device, FIFO or socket is refused.  A file object (such as
        ``sys.stdout.buffer``) receives the bytes.

    Returns
    -------
    None
        The curve is written to `path`.

    Raises
    ------
    TypeError
        If `curve` is not a manifit curve.
    ValueError
        If the curve's manifold has no spec (a user-defined manifold), the curve
        holds NaN or an inconsistent state, or `path` is not a regular file.
    OSError
        If writing fails (the target is then unchanged).

    See Also
    --------
    load : read the file back.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np, manifit
    >>> from manifit.manifolds import Sphere
    >>> t = np.arange(4.0)
    >>> y = Sphere(2).projection(np.array([[1, 0, 0], [1, 1, 0], [0, 1, 0.5], [0, 1, 1.]]))
    >>> curve = manifit.make_smoothing_spline(Sphere(2), t, y, lam=0.1)
    >>> path = os.path.join(tempfile.mkdtemp(), "curve.npz")
    >>> manifit.save(curve, path)
    >>> s = np.linspace(0, 3, 7)
    >>> bool(np.array_equal(manifit.load(path)(s), curve(s)))
    True
    """
    data = curve_bytes(curve)
    if hasattr(path, "write"):
        path.write(data)
        return
    atomic_write(path, lambda f: f.write(data))


# ------------------------------------------------------------------------ load
def _damaged(path, why):
    return CurveFileError(f"`path` must be a manifit curve file; {os.fspath(path)!r} {why}.")


def _read_header(f, info, path):
    """Shape, Fortran order, dtype and header length of the ``.npy`` member `info`."""
    try:
        version = np.lib.format.read_magic(f)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(f, max_header_size=10000)
        elif version == (2, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(f, max_header_size=10000)
        else:
            raise ValueError(f"unsupported .npy version {version}")
    except (ValueError, SyntaxError, struct.error) as exc:
        raise _damaged(path, f"has a malformed member {info.filename!r} ({exc})") from None
    return shape, fortran, dtype, f.tell()


def _read_member(zf, info, path, allowed, max_elems=None, expected=None):
    """The array of member `info` after its header and its size are checked."""
    with zf.open(info) as f:
        shape, fortran, dtype, head = _read_header(f, info, path)
        name = info.filename[:-4]
        if dtype.hasobject or dtype.fields is not None or dtype.kind not in allowed:
            raise _damaged(path, f"has the member {name!r} of dtype {dtype} (not allowed)")
        if dtype.kind == "U" and dtype.itemsize > _MANIFEST_MAX:
            raise _damaged(path, f"has an oversized member {name!r}")
        if dtype.kind in "fib" and dtype != _DTYPES[dtype.kind] and \
                dtype.newbyteorder("<") != _DTYPES[dtype.kind]:
            raise _damaged(path, f"has the member {name!r} of dtype {dtype} (not allowed)")
        if expected is not None and not _shape_ok(shape, expected):
            shown = tuple("*" if e is None else e for e in expected)
            raise _damaged(path, f"has the array {name!r} of shape {shape}, expected {shown}")
        count = int(np.prod(shape, dtype=object)) if shape else 1
        if max_elems is not None and count > max_elems:
            raise _damaged(path, f"declares {count} elements for {name!r}, more than "
                                 f"{max_elems}")
        nbytes = count * dtype.itemsize
        if info.file_size != head + nbytes:
            raise _damaged(path, f"has the member {name!r} of {info.file_size} bytes where its "
                                 f"header declares {head + nbytes}")
        data = f.read(nbytes)
        if len(data) != nbytes or f.read(1):
            raise _damaged(path, f"has a truncated member {name!r}")
    a = np.frombuffer(data, dtype=dtype).reshape(shape, order="F" if fortran else "C")
    return a.astype(dtype.newbyteorder("="), copy=True)


def _open_regular(name, path):
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    fd = os.open(name, flags)
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            from ._files import _kind

            raise _damaged(path, f"is {_kind(st.st_mode)}, not a regular file")
        return os.fdopen(fd, "rb"), st.st_size
    except BaseException:
        os.close(fd)
        raise


def _manifest_of(zf, members, path):
    if "manifest" not in members:
        raise _damaged(path, "has no manifest (not written by manifit.save)")
    raw = _read_member(zf, members["manifest"], path, "U", max_elems=1, expected=())
    try:
        manifest = json.loads(str(raw))
    except (json.JSONDecodeError, RecursionError, ValueError) as exc:
        why = "nested too deeply" if isinstance(exc, RecursionError) else exc
        raise _damaged(path, f"has an unreadable manifest ({why})") from None
    if not isinstance(manifest, dict) or manifest.get("format") != _FORMAT:
        raise _damaged(path, "is not a manifit curve file (wrong format tag)")
    version = manifest.get("version")
    if isinstance(version, bool) or not isinstance(version, int) or version < 1:
        raise _damaged(path, f"has an invalid format version {version!r}")
    if version > FORMAT_VERSION:
        raise CurveFileError(
            f"`path` must be a curve file of format version <= {FORMAT_VERSION}; "
            f"{os.fspath(path)!r} has version {version} (written by manifit "
            f"{str(manifest.get('manifit_version', '?'))[:40]}): upgrade manifit to read it.")
    arrays, scalars = manifest.get("arrays", []), manifest.get("scalars", {})
    if (not isinstance(arrays, list) or not all(isinstance(a, str) and len(a) < 100
                                                 for a in arrays)
            or len(set(arrays)) != len(arrays) or not isinstance(scalars, dict)):
        raise _damaged(path, "has a malformed manifest (arrays / scalars)")
    for key in ("class", "manifold"):
        if not isinstance(manifest.get(key), str) or len(manifest[key]) > 10000:
            raise _damaged(path, f"has a malformed manifest entry {key!r}")
    return manifest


def _scalars(manifest, path):
    state = {}
    for key, entry in manifest["scalars"].items():
        if not (isinstance(entry, list) and len(entry) == 2 and isinstance(entry[0], str)):
            raise _damaged(path, "has malformed scalar entries")
        typ, val = entry
        ok = {"tuple": lambda v: isinstance(v, list) and len(v) <= 32 and all(
                  isinstance(x, (int, float, str)) and not isinstance(x, bool) for x in v),
              "bool": lambda v: isinstance(v, bool),
              "int": lambda v: isinstance(v, int) and not isinstance(v, bool),
              "float": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
              "str": lambda v: isinstance(v, str) and len(v) <= 1000}.get(typ)
        if ok is None or not ok(val):
            raise _damaged(path, f"has a malformed scalar entry {key!r}")
        state[key] = {"tuple": tuple, "bool": bool, "int": int, "float": float,
                      "str": str}[typ](val)
    return state


def _check_max_bytes(max_bytes):
    if max_bytes is None:
        return MAX_BYTES
    if isinstance(max_bytes, (bool, np.bool_)) or not isinstance(max_bytes, (int, np.integer)):
        raise TypeError(f"`max_bytes` must be an int (a number of bytes) or None; got "
                        f"{type(max_bytes).__name__}.")
    if max_bytes < 0:
        raise ValueError(f"`max_bytes` must be >= 0; got max_bytes = {int(max_bytes)}.")
    return int(max_bytes)


def _open_source(path):
    """``(binary file, size, name)`` of a path (a regular file, opened without
    blocking) or of a file object (read whole)."""
    if hasattr(path, "read"):
        data = path.read()
        if not isinstance(data, (bytes, bytearray, memoryview)):
            raise TypeError(f"`path` must be a file name or a binary file object; its read() "
                            f"gave {type(data).__name__} (open the file in binary mode, 'rb').")
        name = getattr(path, "name", None)
        name = name if isinstance(name, str) and name else "the file object given as `path`"
        return _io.BytesIO(bytes(data)), len(data), name
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"`path` must be a file name (str or os.PathLike) or a binary file "
                        f"object; got {type(path).__name__}.")
    name = os.fsdecode(os.fspath(path))
    f, size = _open_regular(name, name)
    return f, size, name


def load(path: str | os.PathLike[str] | BinaryIO, manifold: Manifold | None = None, *,
         max_bytes: int | None = None) -> ManifoldCurve:
    """Read a curve written by :func:`save`.

    Parameters
    ----------
    path : str, os.PathLike or binary file object
        The curve file (a regular file), or an open binary file (such as
        ``io.BytesIO(data)`` or ``sys.stdin.buffer``) read from its position.
    manifold : Manifold, optional
        Use this manifold instead of the one named in the file (for example a
        :class:`manifit.CountingManifold` around it); it must have the same
        point shape.
    max_bytes : int, optional
        Largest uncompressed size accepted (default :data:`MAX_BYTES`, 1 GiB).

    Returns
    -------
    ManifoldCurve
        A curve that evaluates exactly as the saved one.

    Raises
    ------
    OSError
        If the file cannot be opened.
    TypeError
        If `path` is neither a file name nor a binary file object, or
        `max_bytes` is not an int.
    CurveFileError
        (a ``ValueError``) If the file is not a regular file, is not a curve
        file, is damaged, larger than `max_bytes`, inconsistent (NaN, unsorted
        knots, points off the manifold, ...), comes from a newer version of the
        format, or names a manifold this installation lacks.

    Notes
    -----
    The archive is read member by member from the zip directory: each member's
    declared size must equal its ``.npy`` header plus the bytes of the shape
    the file's knots, batch shape and manifold imply, so a small file cannot
    inflate to a large allocation.  Nothing is unpickled and the curve class is
    looked up among manifit's own curve classes, so a file can never run code.

    See Also
    --------
    save : write a curve file.

    Examples
    --------
    A curve on SO(3) written and read back in a temporary folder:

    >>> import os, tempfile
    >>> import numpy as np, manifit
    >>> from manifit.manifolds import SO
    >>> t = np.arange(4.0)
    >>> curve = manifit.make_smoothing_spline(SO(3), t, SO(3).random_point(0, size=4), lam=0.1)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     path = os.path.join(d, "curve.npz")
    ...     manifit.save(curve, path)
    ...     back = manifit.load(path)
    >>> back.manifold, bool(np.array_equal(back(t), curve(t)))
    (SO(3), True)
    """
    cap = _check_max_bytes(max_bytes)
    f, size, path = _open_source(path)
    with f:
        if f.read(4) != b"PK\x03\x04":
            raise _damaged(path, "is not an .npz archive")
        f.seek(0)
        if size > cap:
            raise _damaged(path, f"is {size} bytes, more than max_bytes = {cap}")
        try:
            return _load_archive(f, path, manifold, cap)
        except CurveFileError:
            raise
        except (zipfile.BadZipFile, zipfile.LargeZipFile, zlib.error, EOFError, struct.error,
                NotImplementedError, RuntimeError, KeyError, IndexError, OverflowError,
                ValueError, OSError) as exc:
            raise _damaged(path, f"is damaged or truncated ({type(exc).__name__}: {exc})") \
                from None
        except MemoryError:
            raise _damaged(path, "needs more memory than is available") from None


def _members_of(zf, path, cap):
    """The archive's members by name, after the count, names, encryption and the
    total declared size are checked."""
    infos = zf.infolist()
    if len(infos) > _MEMBERS_MAX:
        raise _damaged(path, f"has {len(infos)} members (a curve file has a few)")
    members = {}
    for info in infos:
        if not info.filename.endswith(".npy") or info.filename[:-4] in members:
            raise _damaged(path, f"has an unexpected or repeated member {info.filename!r}")
        if info.flag_bits & 0x1:
            raise _damaged(path, f"has an encrypted member {info.filename!r}")
        members[info.filename[:-4]] = info
    total = sum(i.file_size for i in infos)
    if total > cap:
        raise _damaged(path, f"declares {total} bytes uncompressed, more than max_bytes = "
                             f"{cap}")
    return members


def _manifold_of(manifest, manifold, path):
    """The manifold named in the file, or `manifold` (of the same point shape)."""
    spec = manifest["manifold"]
    try:
        named = manifold_from_spec(spec)
    except (TypeError, ValueError) as exc:
        if manifold is None:
            raise CurveFileError(f"`path` must name a manifold this installation provides; "
                                 f"{os.fspath(path)!r} has manifold {spec[:200]!r}: "
                                 f"{exc}") from None
        named = None
    if manifold is None:
        return named
    if named is not None and tuple(manifold.point_shape) != tuple(named.point_shape):
        raise _damaged(path, f"holds a curve on {named!r} (point shape "
                             f"{tuple(named.point_shape)}); `manifold` {manifold!r} has "
                             f"point shape {tuple(manifold.point_shape)}")
    return manifold


def _read_arrays(zf, members, manifest, cls, manifold, state, path):
    """The state arrays, each read only after its declared shape is bounded by the
    shape its rule implies (knots, batch shape, manifold)."""
    batch, t = state["_batch_shape"], state["_t"]
    n = max(len(t) - 1, 0)
    for key in manifest["arrays"]:
        entry = "state/" + key
        if entry not in members:
            raise _damaged(path, f"lacks the array {entry!r}")
        if key == "_t":
            continue
        rule, point = member_rule(cls.__name__, key, manifold, state)
        if key == "_tv" or rule is None or "c" in rule[0]:
            # `c` comes from the header of _tv: bound it first.
            lim = _FREE_MAX
            if rule is not None:
                c_max = 8 * (n + 1) + 8
                exp = _expected_shape(rule, n, None, batch, point)
                exp = tuple(c_max if (i == 0 and e is None) else e for i, e in enumerate(exp))
                lim = int(np.prod([e for e in exp if e is not None], dtype=object))
            state[key] = _read_member(zf, members[entry], path, "fib", max_elems=lim)
            continue
        exp = _expected_shape(rule, n, None, batch, point)
        lim = _FREE_MAX if None in exp else None
        state[key] = _read_member(zf, members[entry], path, "fib", max_elems=lim, expected=exp)


def _load_archive(f, path, manifold, cap):
    with zipfile.ZipFile(f) as zf:
        members = _members_of(zf, path, cap)
        manifest = _manifest_of(zf, members, path)
        extra = set(members) - {"manifest", "t"} - {"state/" + a for a in manifest["arrays"]}
        if extra:
            raise _damaged(path, f"has an unexpected member {sorted(extra)[0][:100]!r} (not in "
                                 "its manifest)")
        cls = curve_classes().get(manifest["class"])
        if cls is None:
            raise _damaged(path, f"names an unknown curve class {manifest['class'][:100]!r}")
        manifold = _manifold_of(manifest, manifold, path)
        state = _scalars(manifest, path)
        batch = state.get("_batch_shape")
        if (not isinstance(batch, tuple) or len(batch) > 32 or not all(
                isinstance(b, int) and 0 <= b <= cap for b in batch)):
            raise _damaged(path, f"has an invalid batch shape {batch!r}")
        if "t" not in members or "state/_t" not in members:
            raise _damaged(path, "lacks the knots 't'")
        t = _read_member(zf, members["state/_t"], path, "f", max_elems=cap // 8,
                         expected=(None,))
        state["_t"] = t
        _read_arrays(zf, members, manifest, cls, manifold, state, path)
        knots = _read_member(zf, members["t"], path, "f", expected=(len(t),))
        if not np.array_equal(knots, t, equal_nan=True):
            raise _damaged(path, "has knots 't' that differ from the curve's 'state/_t'")
    check_state(cls.__name__, manifold, state, f"`path` must be a consistent manifit curve "
                                                f"file; {os.fspath(path)!r}")
    try:
        curve = cls._from_state(manifold, state)
        with np.errstate(all="ignore"):
            probe = np.asarray(curve(curve.t))
    except Exception as exc:  # a damaged state shows up as any error at evaluation
        raise _damaged(path, f"holds an inconsistent curve ({type(exc).__name__}: {exc})") \
            from None
    if probe.shape[1:] != tuple(curve.batch_shape) + tuple(manifold.point_shape) or \
            not np.all(np.isfinite(probe)):
        raise _damaged(path, f"holds a curve that does not evaluate on {manifold!r}")
    return curve
