"""The fitting methods, one family per module, named after the paper.

============================  ===============================  ======================
family (module)               methods                          paper
============================  ===============================  ======================
``blended``                   ``"blend"``, ``"unrolled"``      Section 5 (and 8)
``composite_bezier``          ``"bezier"``,                    Sections 3, 4
                              ``"bezier-midpoint"``
``bezier_like``               ``"bl1"``, ``"bl2"``             Section 6
``tangent_space``             ``"tangent"``                    Section 7 (TS)
``circle``                    ``"unwrap"``                     Section 7.1 (Opt)
``geodesic_regression``       :func:`manifit.geodesic_regression`  (lam = inf reference)
``variational``               ``"variational"``                objective (1) minimised
============================  ===============================  ======================

Each family module owns its fit functions, its curve class and its options, and
declares ``METHODS`` (name -> description) and ``FITTERS`` (name -> function
``fit(M, t, y, w, lam, tol)`` for validated arguments).  :data:`REGISTRY` maps
every method name to its family; a new method plugs in by adding a module with
these two dictionaries to :data:`FAMILIES`.
"""

from __future__ import annotations

from . import bezier_like, blended, circle, composite_bezier, tangent_space, variational

__all__ = ["FAMILIES", "METHODS", "REGISTRY", "get_fitter", "check_method"]

#: The family modules, in the order their methods are listed.
FAMILIES = (blended, composite_bezier, bezier_like, tangent_space, circle, variational)


def _build():
    methods, registry = {}, {}
    order = ("blend", "bezier", "bezier-midpoint", "bl1", "bl2", "tangent", "unwrap", "unrolled",
             "variational")
    for fam in FAMILIES:
        for name in fam.FITTERS:
            registry[name] = fam
    for name in order + tuple(n for n in registry if n not in order):
        methods[name] = registry[name].METHODS[name]
    return methods, registry


#: Method name -> description with the paper's definitions.
#: Method name -> family module.
METHODS, REGISTRY = _build()


def get_fitter(method):
    """The fit function ``fit(M, t, y, w, lam, tol)`` of `method` (validated name)."""
    return REGISTRY[method].FITTERS[method]


def check_method(method):
    if not isinstance(method, str):
        raise TypeError(f"`method` must be a string; got {type(method).__name__}.")
    if method not in REGISTRY:
        raise ValueError(f"`method` must be one of {', '.join(map(repr, METHODS))}; "
                         f"got method = {method!r}.")
    return method
