"""The compilation options of every kernel and the factory that specialises a
formula written once.

``OPT`` is the one set of numba options of the package (cached on disk, no GIL,
NumPy's floating-point semantics: a division by zero gives inf or NaN, as in the
NumPy path); ``HELPER`` adds that a function is called from compiled code only,
so that numba builds no Python or C entry point for it (about 0.06 s of
compilation each).

:func:`specialise` makes a kernel from a *template*: a plain Python function
whose free names (``EXP``, ``GEO``, ``ORDER``, ``ROWS``, ...) are not defined
in its module but given per specialisation, as constants.  numba reads a
function's globals as compile-time constants: the branches they decide are
pruned before typing, and the functions they name are called directly (and
inlined by LLVM).  Each specialisation is its own cached function, named
``template__name``, so that the on-disk cache keeps one index per
specialisation; it is built once per process (:func:`specialise` remembers it)
and compiled on its first call only.
"""

from __future__ import annotations

import types
from typing import Any

from numba import njit

__all__: list[str] = []

OPT: dict[str, Any] = dict(cache=True, nogil=True, error_model="numpy")
# Called from compiled code only: no Python (or C) entry point to compile.
HELPER: dict[str, Any] = dict(OPT, no_cpython_wrapper=True, no_cfunc_wrapper=True)

_BUILT: dict[tuple, Any] = {}


def specialise(template, name, options=None, **consts):
    """The compiled copy of `template` in which the free names `consts` are
    constants; `name` (an identifier) tells the specialisations apart (in the
    cache file names too).  `options`: numba's (default :data:`OPT`)."""
    key = (template, name)
    fn = _BUILT.get(key)
    if fn is not None:
        return fn
    glb = dict(template.__globals__)
    glb.update(consts)
    py = types.FunctionType(template.__code__, glb, f"{template.__name__}__{name}",
                            template.__defaults__, template.__closure__)
    py.__qualname__ = f"{template.__qualname__}__{name}"
    py.__module__ = template.__module__
    py.__doc__ = template.__doc__
    fn = _BUILT[key] = njit(**(OPT if options is None else options))(py)
    return fn


def chunks_on_threads(fn, total, chunks):
    """``fn(lo, hi)`` over `chunks` contiguous ranges of ``0 <= j < total`` (empty
    ones skipped), on the threads of this thread's launches (:func:`manifit.kernels._pool.threads`): the
    parallel form of a serial kernel over a range, with nothing more to compile
    (numba's ``parallel=True`` would compile the loop's body a second time)."""
    from ._pool import run_parts, threads

    step = -(-total // max(int(chunks), 1))

    def part(c):
        lo = c * step
        hi = min(total, lo + step)
        if lo < hi:
            fn(lo, hi)

    run_parts(part, int(chunks), threads())
