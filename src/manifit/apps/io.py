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
runs code from the file.  Floats are stored in binary (arrays) or with
``repr`` (JSON scalars), so the round trip is exact: the loaded curve
evaluates to bit-identical arrays.
"""

from __future__ import annotations

import json
import os
import zipfile

import numpy as np

from .. import ManifoldCurve
from .specs import manifold_from_spec, spec_of

__all__ = ["save", "load", "FORMAT_VERSION"]

#: Version of the curve file format written by :func:`save`.  :func:`load` reads
#: every version up to this one.
FORMAT_VERSION = 1
_FORMAT = "manifit-curve"


def _curve_classes():
    """Every subclass of ManifoldCurve defined so far, by name (the load whitelist)."""
    out, todo = {}, [ManifoldCurve]
    while todo:
        c = todo.pop()
        for sub in c.__subclasses__():
            out.setdefault(sub.__name__, sub)
            todo.append(sub)
    return out


def save(curve, path):
    """Write `curve` to a curve file (``.npz``).

    Parameters
    ----------
    curve : ManifoldCurve
        A curve returned by :func:`manifit.make_smoothing_spline` or
        :func:`manifit.make_interp_spline`, on a manifold that a spec can name
        (every manifold of :mod:`manifit.manifolds`).
    path : str or os.PathLike
        Destination, written as given (no suffix is appended; ``.npz`` is
        customary).  An existing file is replaced atomically.

    Raises
    ------
    TypeError
        If `curve` is not a manifit curve.
    ValueError
        If the curve's manifold has no spec (a user-defined manifold).

    See Also
    --------
    load : read the file back.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np, manifit
    >>> from manifit.apps.io import save, load
    >>> from manifit.manifolds import Sphere
    >>> t = np.arange(4.0)
    >>> y = Sphere(2).projection(np.array([[1, 0, 0], [1, 1, 0], [0, 1, 0.5], [0, 1, 1.]]))
    >>> curve = manifit.make_smoothing_spline(Sphere(2), t, y, lam=0.1)
    >>> path = os.path.join(tempfile.mkdtemp(), "curve.npz")
    >>> save(curve, path)
    >>> s = np.linspace(0, 3, 7)
    >>> bool(np.array_equal(load(path)(s), curve(s)))
    True
    """
    if not isinstance(curve, ManifoldCurve):
        raise TypeError(f"`curve` must be a manifit curve; got {type(curve).__name__}.")
    try:
        spec = spec_of(curve.manifold)
    except ValueError:
        raise ValueError(f"`curve` must lie on a manifold of manifit.manifolds to be saved; "
                         f"got a curve on {curve.manifold!r}.") from None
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
    from .. import __version__

    manifest = {
        "format": _FORMAT, "version": FORMAT_VERSION, "manifold": spec,
        "class": type(curve).__name__, "method": curve.method, "lam": curve.lam,
        "manifit_version": __version__,
        "arrays": sorted(k[len("state/"):] for k in arrays), "scalars": scalars,
    }
    path = os.fspath(path)
    tmp = path + ".part"
    with open(tmp, "wb") as f:
        np.savez_compressed(f, manifest=np.array(json.dumps(manifest)),
                            t=np.asarray(curve.t), **arrays)
    os.replace(tmp, path)


def _damaged(path, why):
    return ValueError(f"`path` must be a manifit curve file; {os.fspath(path)!r} {why}.")


def load(path, manifold=None):
    """Read a curve written by :func:`save`.

    Parameters
    ----------
    path : str or os.PathLike
        The curve file.
    manifold : Manifold, optional
        Use this manifold instead of the one named in the file (for example a
        :class:`manifit.CountingManifold` around it); it must have the same
        point shape.

    Returns
    -------
    ManifoldCurve
        A curve that evaluates exactly as the saved one.

    Raises
    ------
    OSError
        If the file cannot be read.
    ValueError
        If the file is not a curve file, is damaged, comes from a newer
        version of the format, or names a manifold this installation lacks.

    Notes
    -----
    The archive is opened with ``allow_pickle=False`` and the curve class is
    looked up among manifit's own curve classes, so a file can never run code.
    """
    name = os.fspath(path)
    with open(name, "rb") as f:
        magic = f.read(4)
    if magic != b"PK\x03\x04":
        raise _damaged(path, "is not an .npz archive")
    try:
        z = np.load(name, allow_pickle=False)
        if not hasattr(z, "files"):
            raise _damaged(path, "holds a single array, not a curve archive")
        with z:
            files = set(z.files)
            if "manifest" not in files:
                raise _damaged(path, "has no manifest (not written by manifit.save)")
            raw = z["manifest"]
            if raw.dtype.kind != "U" or raw.ndim != 0:
                raise _damaged(path, "has a manifest that is not a string")
            try:
                manifest = json.loads(str(raw))
            except json.JSONDecodeError as exc:
                raise _damaged(path, f"has an unreadable manifest ({exc})") from None
            if not isinstance(manifest, dict) or manifest.get("format") != _FORMAT:
                raise _damaged(path, "is not a manifit curve file (wrong format tag)")
            version = manifest.get("version")
            if isinstance(version, bool) or not isinstance(version, int) or version < 1:
                raise _damaged(path, f"has an invalid format version {version!r}")
            if version > FORMAT_VERSION:
                raise ValueError(
                    f"`path` must be a curve file of format version <= {FORMAT_VERSION}; "
                    f"{name!r} has version {version} (written by manifit "
                    f"{manifest.get('manifit_version', '?')}): upgrade manifit to read it.")
            arrays = {}
            for key in manifest.get("arrays", []):
                entry = "state/" + key
                if entry not in files:
                    raise _damaged(path, f"lacks the array {entry!r}")
                a = z[entry]
                if a.dtype.kind not in "biuf":
                    raise _damaged(path, f"has a non-numeric array {entry!r}")
                arrays[key] = a
    except zipfile.BadZipFile:
        raise _damaged(path, "is not a valid .npz archive (damaged or not a curve file)") from None
    except (EOFError, KeyError) as exc:
        raise _damaged(path, f"is truncated or damaged ({exc})") from None
    except ValueError as exc:
        if str(exc).startswith("`path`"):
            raise
        raise _damaged(path, f"cannot be read ({exc})") from None
    classes = _curve_classes()
    cls = classes.get(manifest.get("class"))
    if cls is None:
        raise _damaged(path, f"names an unknown curve class {manifest.get('class')!r}")
    spec = manifest.get("manifold")
    if manifold is None:
        try:
            manifold = manifold_from_spec(spec)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"`path` must name a manifold this installation provides; "
                             f"{name!r} has manifold {spec!r}: {exc}") from None
    state = dict(arrays)
    conv = {"tuple": lambda v: tuple(int(x) if isinstance(x, int) else x for x in v),
            "bool": bool, "int": int, "float": float, "str": str}
    try:
        for key, (typ, val) in manifest.get("scalars", {}).items():
            state[key] = conv[typ](val)
    except (KeyError, TypeError, ValueError):
        raise _damaged(path, "has malformed scalar entries") from None
    try:
        curve = cls._from_state(manifold, state)
        probe = curve(curve.t[:1])
    except Exception as exc:  # a damaged state shows up as any error at evaluation
        raise _damaged(path, f"holds an inconsistent curve ({type(exc).__name__}: {exc})") \
            from None
    if probe.shape[1:] != tuple(curve.batch_shape) + tuple(manifold.point_shape):
        raise _damaged(path, f"does not match the manifold {manifold!r}")
    return curve
