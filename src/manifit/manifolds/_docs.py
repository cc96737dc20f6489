"""One documentation per operation of the manifolds.

An operation is documented once, where it is declared (:class:`Manifold`, or
:data:`OPTIONAL` for the operations that only some manifolds have); a manifold
that overrides it writes what is its own -- a one-paragraph summary, and any
section it adds (``Notes``, ``Raises``) -- and inherits every other section
(``Parameters``, ``Returns``, ``Examples``, ...).  :func:`inherit_docs`, called
for every subclass of :class:`Manifold`, writes the composed docstrings, which
:func:`inspect.getdoc`, ``help`` and the API pages show.  An override whose
docstring has a ``Parameters`` section of its own is left as it is; one with no
docstring inherits the whole one (as :func:`inspect.getdoc` does).
"""

from __future__ import annotations

import inspect
import re

__all__ = ["OPTIONAL", "inherit_docs"]

#: numpydoc's sections, in SciPy's order.
ORDER = ("Parameters", "Returns", "Yields", "Raises", "Warns", "See Also", "Notes",
         "References", "Examples")
_HEADER = re.compile(r"^([A-Z][A-Za-z ]*)\n-{3,}[ \t]*$", re.M)

#: The shared sections of the operations that only some manifolds have.
OPTIONAL = {
    "transport": """
        Parameters
        ----------
        p, q : array_like, shape=[..., *point_shape]
            Points (broadcast against each other).
        v : array_like, shape=[..., *point_shape]
            Tangent vectors at `p` (leading axes broadcast against `p`).

        Returns
        -------
        ndarray, shape=[..., *point_shape]
            The transported vectors, tangent at `q`.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import SO
        >>> M = SO(3)
        >>> p, q = M.random_point(0), M.random_point(1)
        >>> v = M.random_tangent(p, 2)
        >>> u = M.transport(p, q, v)
        >>> bool(np.isclose(M.norm(q, u), M.norm(p, v)))            # an isometry
        True
        >>> bool(np.allclose(M.transport(p, q, M.log(p, q)), -M.log(q, p)))
        True
        """,
    "compact_parts": """
        Parameters
        ----------
        p : array_like, shape=[..., *point_shape]
            Points, split into their components on the compact parts.

        Returns
        -------
        list of (Manifold, ndarray)
            The compact parts and the points' components on them.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Product, Sphere, Euclidean
        >>> M = Product(Sphere(2), Euclidean(2))
        >>> [F for F, _ in M.compact_parts(M.join([np.array([1., 0., 0.]), np.zeros(2)]))]
        [Sphere(2)]
        """,
}


def sections(doc):
    """``(summary, {section: text})`` of the docstring `doc`."""
    doc = inspect.cleandoc(doc or "")
    heads = list(_HEADER.finditer(doc))
    summary = doc[:heads[0].start()].rstrip() if heads else doc.rstrip()
    out = {}
    for k, head in enumerate(heads):
        end = heads[k + 1].start() if k + 1 < len(heads) else len(doc)
        out[head.group(1)] = doc[head.start():end].rstrip()
    return summary, out


def compose(own, inherited):
    """The docstring `own` with the sections of `inherited` it does not have."""
    summary, mine = sections(own)
    if "Parameters" in mine:
        return inspect.cleandoc(own)
    theirs = sections(inherited)[1]
    parts = [summary] + [mine.get(s) or theirs[s] for s in ORDER if s in mine or s in theirs]
    parts += [text for s, text in mine.items() if s not in ORDER]
    return "\n\n".join(parts)


def _inherited(cls, name):
    for klass in cls.__mro__[1:]:
        if name in vars(klass):
            member = vars(klass)[name]
            return inspect.getdoc(getattr(member, "fget", member))
    return OPTIONAL.get(name)


def inherit_docs(cls):
    """Compose the docstrings of the operations `cls` overrides (see the module)."""
    for name, member in vars(cls).items():
        func = getattr(member, "__func__", member)
        if name.startswith("_") or not inspect.isfunction(func) or not func.__doc__:
            continue
        parent = _inherited(cls, name)
        if parent:
            func.__doc__ = compose(func.__doc__, parent)
