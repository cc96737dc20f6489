"""Manifold specs: short names such as ``"sphere:2"`` or ``"so3"`` for manifolds.

A spec names a manifold on the command line and inside curve files::

    spec   := name [":" arg ("," arg)*]      e.g.  euclidean:2,2   spd:3,metric=log-euclidean
    arg    := integer | key=value
    product(spec; spec; ...)                 e.g.  product(sphere:2; euclidean:3)

Names are case-insensitive; :func:`spec_of` gives the canonical spelling, and
``manifold_from_spec(spec_of(M)) == M``.  Manifolds that this installation
does not provide (the manifold collection grows) are listed as unavailable.
"""

from __future__ import annotations

from .. import manifolds as _manifolds

__all__ = ["manifold_from_spec", "spec_of", "available_specs", "spec_help"]


def _cls(*names):
    """The first of the classes `names` that :mod:`manifit.manifolds` provides."""
    for name in names:
        c = getattr(_manifolds, name, None)
        if c is not None:
            return c
    return None


def _int(value):
    """`value` as an int if it is spelled as one, else None."""
    return int(value) if value.lstrip("+-").isdigit() else None


def _so_factory(args, kw):
    return _cls("SO")(*args, **kw)


def _se3_factory(args, kw):
    c = _cls("SE3")
    if c is not None:
        return c(**kw)
    return _cls("SE")(3, **kw)


# name: (syntax, description, number of integer args (None: one or more), factory,
#        class names in manifit.manifolds)
_ENTRIES = {
    "euclidean": ("euclidean:N[,N...]", "R^N (or arrays of that shape, Frobenius metric)",
                  None, lambda a, k: _cls("Euclidean")(*a, **k), ("Euclidean",)),
    "sphere": ("sphere:N", "unit sphere S^N in R^(N+1) (sphere:1 is the circle)",
               1, lambda a, k: _cls("Sphere")(*a, **k), ("Sphere",)),
    "so": ("so:N  (so2, so3, ...)", "rotations SO(N) as NxN matrices",
           1, _so_factory, ("SO",)),
    "spd": ("spd:N[,metric=affine|log-euclidean]", "symmetric positive definite NxN matrices",
            1, lambda a, k: _cls("SPD")(*a, **k), ("SPD",)),
    "grassmann": ("grassmann:N,P", "P-dimensional subspaces of R^N as NxP orthonormal bases",
                  2, lambda a, k: _cls("Grassmann")(*a, **k), ("Grassmann",)),
    "fixedrankpsd": ("fixedrankpsd:P,Q", "PSD PxP matrices of rank Q as PxQ factors (S+(P,Q))",
                     2, lambda a, k: _cls("FixedRankPSD")(*a, **k), ("FixedRankPSD",)),
    "se3": ("se3", "rigid motions SE(3) as 4x4 homogeneous matrices",
            0, _se3_factory, ("SE3", "SE")),
    "quaternions": ("quaternions", "unit quaternions (x, y, z, w) as rotations, q ~ -q",
                    0, lambda a, k: _cls("Quaternions", "UnitQuaternions")(**k),
                    ("Quaternions", "UnitQuaternions")),
    "hyperbolic": ("hyperbolic:N", "hyperbolic space H^N, hyperboloid model in R^(N+1)",
                   1, lambda a, k: _cls("Hyperbolic")(*a, **k), ("Hyperbolic",)),
    "kendall": ("kendall:K,M", "Kendall shape space of K landmarks in R^M",
                2, lambda a, k: _cls("Kendall", "KendallShape")(*a, **k),
                ("Kendall", "KendallShape")),
}

_ALIASES = {"r": "euclidean", "rn": "euclidean", "s": "sphere", "circle": "sphere:1",
            "quaternion": "quaternions", "quat": "quaternions", "h": "hyperbolic",
            "gr": "grassmann", "psd": "fixedrankpsd", "fixedrank": "fixedrankpsd"}


def _available(entry):
    if entry[4] == ("SE3", "SE"):
        return _cls("SE3") is not None or _cls("SE") is not None
    return any(_cls(n) is not None for n in entry[4])


def available_specs():
    """The spec syntaxes, with a description and whether this installation has them.

    Returns
    -------
    list of (str, str, bool)
        ``(syntax, description, available)`` per manifold family, plus the
        product syntax.
    """
    rows = [(e[0], e[1], _available(e)) for e in _ENTRIES.values()]
    rows.append(("product(SPEC; SPEC; ...)", "product manifold (quote it in a shell)",
                 _cls("Product", "ProductManifold") is not None))
    return rows


def spec_help():
    """A few lines listing the specs, for ``--help``."""
    lines = []
    for syntax, desc, ok in available_specs():
        lines.append(f"  {syntax:<40} {desc}" + ("" if ok else " [not available]"))
    return "\n".join(lines)


#: Longest spec and deepest nesting of products accepted (specs also come from files).
_MAX_LENGTH = 10_000
_MAX_DEPTH = 16


def _split_top(s, sep):
    """Split `s` on `sep` outside parentheses."""
    parts, depth, cur = [], 0, []
    for ch in s:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        if ch == sep and depth == 0:
            parts.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
    parts.append("".join(cur))
    return parts


def _bad(spec, why, known=True):
    msg = f"`spec` must name a manifold ({why}); got spec = {spec!r}."
    if known:
        msg += (f" Known: {', '.join(e[0].split()[0] for e in _ENTRIES.values())}, "
                "product(SPEC; SPEC).")
    return ValueError(msg)


def manifold_from_spec(spec):
    """The manifold named by `spec`.

    Parameters
    ----------
    spec : str
        ``"euclidean:3"``, ``"euclidean:2,2"``, ``"sphere:2"``, ``"so3"`` or
        ``"so:4"``, ``"spd:3"``, ``"spd:3,metric=log-euclidean"``,
        ``"grassmann:5,2"``, ``"fixedrankpsd:10,2"``, ``"se3"``,
        ``"quaternions"``, ``"hyperbolic:2"``, ``"kendall:5,2"``,
        ``"product(sphere:2; euclidean:3)"`` (case-insensitive; spaces ignored).

    Returns
    -------
    Manifold

    Raises
    ------
    ValueError
        If the spec is malformed, names an unknown manifold, names one this
        installation does not provide, or has arguments the manifold rejects.
    TypeError
        If `spec` is not a string.

    Examples
    --------
    >>> from manifit.apps.specs import manifold_from_spec, spec_of
    >>> manifold_from_spec("sphere:2")
    Sphere(2)
    >>> spec_of(manifold_from_spec("so:3"))
    'so3'
    """
    if isinstance(spec, _manifolds.Manifold):
        return spec
    if not isinstance(spec, str):
        raise TypeError(f"`spec` must be a string such as 'sphere:2'; got {type(spec).__name__}.")
    s = "".join(spec.split()).lower()
    if not s:
        raise _bad(spec, "it is empty")
    if len(s) > _MAX_LENGTH:
        raise _bad(spec[:80] + "...", f"it is longer than {_MAX_LENGTH} characters", known=False)
    depth = deepest = 0
    for ch in s:                          # checked before any recursion
        depth += (ch == "(") - (ch == ")")
        deepest = max(deepest, depth)
        if depth < 0:
            break
    if depth != 0:
        raise _bad(spec if len(spec) <= 80 else spec[:80] + "...", "unbalanced parentheses")
    if deepest > _MAX_DEPTH:
        raise _bad(spec if len(spec) <= 80 else spec[:80] + "...",
                   f"products nest at most {_MAX_DEPTH} deep; got {deepest}", known=False)
    if s.startswith("product(") or s.startswith("product:("):
        if not s.endswith(")"):
            raise _bad(spec, "a product must end with ')'")
        inner = s[s.index("(") + 1:-1]
        parts = [p for p in _split_top(inner, ";")]
        if not parts or any(not p for p in parts):
            raise _bad(spec, "a product needs factors separated by ';'")
        cls = _cls("Product", "ProductManifold")
        if cls is None:
            raise _bad(spec, "this installation has no Product manifold")
        factors = [manifold_from_spec(p) for p in parts]
        try:
            return cls(*factors)
        except TypeError:
            return cls(factors)
    name, _, argstr = s.partition(":")
    if name in _ALIASES:
        alias = _ALIASES[name]
        if ":" in alias:
            if argstr:
                raise _bad(spec, f"{name!r} takes no arguments")
            return manifold_from_spec(alias)
        name = alias
    if name not in _ENTRIES and name.startswith("so") and name[2:].isdigit():
        name, argstr = "so", name[2:] + ("," + argstr if argstr else "")
    if name not in _ENTRIES and name.startswith("sphere") and name[6:].isdigit():
        name, argstr = "sphere", name[6:]
    if name not in _ENTRIES:
        raise _bad(spec, f"unknown name {name!r}")
    entry = _ENTRIES[name]
    args, kw = [], {}
    for a in filter(None, argstr.split(",")) if argstr else []:
        if "=" in a:
            k, _, v = a.partition("=")
            kw[k] = v
        else:
            v = _int(a)
            if v is None:
                raise _bad(spec, f"argument {a!r} is not an integer")
            if kw:
                raise _bad(spec, "integer arguments must come before key=value ones")
            args.append(v)
    nargs = entry[2]
    if nargs is None and not args:
        raise _bad(spec, f"{name} needs at least one size, as in {entry[0]}")
    if nargs is not None and len(args) != nargs:
        raise _bad(spec, f"{name} takes {nargs} integer argument(s), as in {entry[0]}")
    if not _available(entry):
        raise _bad(spec, f"manifit.manifolds has no {'/'.join(entry[4])} in this installation",
                   known=False)
    try:
        return entry[3](args, kw)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"`spec` must give valid arguments for {name}; got spec = {spec!r}: "
                         f"{exc}") from None


def _ints(*vals):
    return ",".join(str(int(v)) for v in vals)


def _candidate(M):
    """A spec for `M` from its class and attributes (checked by the caller)."""
    name = type(M).__name__
    ps = tuple(getattr(M, "point_shape", ()))
    metric = getattr(M, "metric", None)
    if name == "Euclidean":
        return "euclidean:" + _ints(*ps)
    if name == "Sphere":
        return f"sphere:{getattr(M, 'n', ps[0] - 1)}"
    if name == "SO":
        n = getattr(M, "n", ps[0])
        return "so3" if n == 3 else f"so:{n}"
    if name == "SPD":
        base = f"spd:{getattr(M, 'n', ps[0])}"
        return base if metric in (None, "affine") else f"{base},metric={metric}"
    if name == "Grassmann":
        return "grassmann:" + _ints(*ps)
    if name == "FixedRankPSD":
        return "fixedrankpsd:" + _ints(*ps)
    if name in ("SE3", "SE"):
        return "se3"
    if name in ("Quaternions", "UnitQuaternions"):
        return "quaternions"
    if name == "Hyperbolic":
        return f"hyperbolic:{getattr(M, 'n', ps[-1] - 1)}"
    if name in ("Kendall", "KendallShape"):
        k = getattr(M, "k", ps[0] if ps else None)
        m = getattr(M, "m", ps[1] if len(ps) > 1 else None)
        return "kendall:" + _ints(k, m)
    if name in ("Product", "ProductManifold"):
        factors = None
        for attr in ("manifolds", "factors", "components"):
            factors = getattr(M, attr, None)
            if factors is not None:
                break
        if factors is None:
            return None
        return "product(" + "; ".join(spec_of(f) for f in factors) + ")"
    return None


def spec_of(M):
    """The canonical spec of the manifold `M` (inverse of :func:`manifold_from_spec`).

    Parameters
    ----------
    M : Manifold
        A manifold of :mod:`manifit.manifolds` (a :class:`manifit.CountingManifold`
        is named by the manifold it wraps).

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If `M` has no spec (a user-defined manifold, or options the spec
        grammar cannot express).

    Examples
    --------
    >>> from manifit.manifolds import Euclidean, SPD
    >>> from manifit.apps.specs import spec_of
    >>> spec_of(Euclidean(2, 2)), spec_of(SPD(3, metric="log-euclidean"))
    ('euclidean:2,2', 'spd:3,metric=log-euclidean')
    """
    base = getattr(M, "base", None)
    if type(M).__name__ == "CountingManifold" and base is not None:
        M = base
    spec = _candidate(M)
    if spec is not None:
        try:
            ok = manifold_from_spec(spec) == M
        except (TypeError, ValueError):
            ok = False
        if ok is True or (hasattr(ok, "all") and bool(ok.all())):
            return spec
    raise ValueError(f"`M` must be a manifold of manifit.manifolds that a spec can name; "
                     f"got {M!r}.")
