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
declares ``METHODS`` (name -> description), ``FITTERS`` (name -> function
``fit(M, t, y, w, lam, truncation)`` for checked arguments) and ``CURVES``
(name -> curve class); the curve class declares what the shared machinery needs
(its cost, exact velocity, cubic segments on flat data, moving references, its
compiled kernels: the class attributes of :class:`~._curve.ManifoldCurve`).
:data:`REGISTRY` maps every method name to its family, in the order of
:data:`FAMILIES`; a new method plugs in by adding a module with these three
dictionaries to :data:`FAMILIES`.
"""

from __future__ import annotations

from .._types import DEFAULT_METHOD
from . import bezier_like, blended, circle, composite_bezier, tangent_space, variational
from ._curve import ManifoldCurve

__all__ = ["FAMILIES", "METHODS", "REGISTRY", "DEFAULT_METHOD", "get_fitter", "curve_class",
           "curve_classes", "check_method"]

#: The family modules, in the order their methods are listed.
FAMILIES = (blended, composite_bezier, bezier_like, tangent_space, circle, variational)



def _build():
    methods, registry = {}, {}
    for fam in FAMILIES:
        for name in fam.FITTERS:
            registry[name] = fam
            methods[name] = fam.METHODS[name]
    return methods, registry


#: Method name -> description with the paper's definitions.
#: Method name -> family module.
METHODS, REGISTRY = _build()


def get_fitter(method):
    """The fit function ``fit(M, t, y, w, lam, truncation)`` of `method` (checked name)."""
    return REGISTRY[method].FITTERS[method]


def curve_class(method):
    """The curve class of `method` (checked name), which declares its parts."""
    return REGISTRY[method].CURVES[method]


def curve_classes():
    """Every subclass of :class:`ManifoldCurve` defined so far, by name (what a
    curve file may name)."""
    out, todo = {}, [ManifoldCurve]
    while todo:
        for sub in todo.pop().__subclasses__():
            out.setdefault(sub.__name__, sub)
            todo.append(sub)
    return out


def check_method(method):
    if not isinstance(method, str):
        raise TypeError(f"`method` must be a string; got {type(method).__name__}.")
    if method not in REGISTRY:
        raise ValueError(f"`method` must be one of {', '.join(map(repr, METHODS))}; "
                         f"got method = {method!r}.")
    return method
