"""Compiled kernels (numba) for the hot paths, with the NumPy code as the reference.

The kernels cover the exponential, logarithm, distance and parallel transport
of ``Sphere(n)``, ``SO(3)``, ``Quaternions()`` and ``SE3()``, the fused per-time
evaluation of the curve classes on the sphere, SO(3) and the quaternions (with the
location of the times and the checks of ``curve(s)`` in the same pass), the exact
velocities of the blend, unrolled, tangent, bl1, bl2, bezier and
bezier-midpoint curves on S^2 and SO(3), their angular velocities on SO(3) and
the quaternions (:mod:`manifit.kernels._rates`: the times located and the rates
computed in one pass), and the
developed lift of the unrolled spline on the sphere and SO(3).  They are chosen
by the kind the manifold's class declares for itself (``Manifold.kernel_kind``,
not inherited), so that subclasses, wrappers such as
:class:`manifit.CountingManifold` and any user object with ``exp``/``log`` keep
the NumPy path.

Nothing is compiled, and numba is not even imported, at ``import manifit``: the
first call of a kernel imports numba and compiles it (or loads it from numba's
on-disk cache, ``cache=True``).  Each user action compiles only the kernels of
its own manifold and method (0.3 to 2 s on a 2-core machine; ``benchmarks/cold.py``
times them); later sessions load them in milliseconds.  Without numba every
call takes the NumPy path.

How the curve kernels are built
-------------------------------
Each curve family's formula is written once (:mod:`manifit.kernels._families`:
the blend, which serves the unrolled spline and bl2 too, the single tangent
space, De Casteljau for both composite Bezier methods, bl1, the circle) in
terms of a few operations, and specialised by
:func:`manifit.kernels._jit.specialise` with those operations as compile-time
constants: the point layout of the manifold (:mod:`manifit.kernels._layouts`:
``Sphere(n)`` of any n, ``Quaternions()``, ``SO(3)`` as unit quaternions) and
the order of derivatives (values; with velocities; with covariant
accelerations), one cached function per specialisation, compiled on its first
call.  One driver (:func:`manifit.kernels._drive.parallel`) runs any rows
function in parallel blocks; one set of options (:data:`manifit.kernels._jit.OPT`)
serves every kernel.  Each curve class declares what its kernel needs
(``kernel_family``: its family; ``_kernel_arrays(layout)``: its arrays in the
layout).

The scalar primitives are for other kernels too: on tuples of floats,

* :mod:`manifit.kernels._sphere` (any S^n, the quaternions with ``flip``):
  ``exp(p, v)``, ``log(p, q, flip)``, ``geo(p, q, t, flip)``, ``dist``, and
  ``jets(order)``, their closed-form differentials of order 1 and 2
  (``exp_jet``, ``log_jet``, ``geo_jet`` on jets ``(x, x', x'')``);
* :mod:`manifit.kernels._so3` (SO(3) as unit quaternions, tangent vectors as
  body rotation vectors): ``exp(p, w)``, ``log(p, q)``, ``geo(p, q, t)``,
  ``matrix(q)``, ``tangent(p, w)`` (the sphere tangent of ``w``, through which
  the sphere's jets differentiate SO(3)) and ``rates(q, dq)`` (body angular
  velocity).

Switches
--------
* the environment variable ``MANIFIT_KERNELS=0`` (read at import) or
  :func:`set_kernels` ``(False)`` forces the NumPy path;
* ``MANIFIT_THREADS=n`` or ``set_kernels(threads=n)`` sets the number of
  threads of the parallel loops (default: numba's ``NUMBA_NUM_THREADS``, i.e.
  the number of cores; 1 disables them).  The parallel loops are the serial
  kernels over ranges of rows on a pool of Python threads (the kernels release
  the GIL): nothing is compiled twice for them, and the values are the serial
  ones bit for bit.

Examples
--------
>>> import manifit
>>> previous = manifit.set_kernels(False)     # NumPy path from here on
>>> _ = manifit.set_kernels(previous)         # and back
"""

from __future__ import annotations

import contextlib
import os
import threading
import weakref
from typing import Any

import numpy as np

from ._arrays import work_size, writable  # noqa: F401  (for the callers outside)
from ._pool import bind_state, in_ranges  # noqa: F401
from . import _ops
from ._ops import transport as manifold_transport  # noqa: F401

from ._kinds import KIND_CODES

__all__ = ["set_kernels", "kernels_enabled"]


def _env_flag(name, default):
    val = os.environ.get(name, "").strip().lower()
    if val in ("0", "false", "no", "off"):
        return False
    if val in ("1", "true", "yes", "on"):
        return True
    return default


def _env_threads():
    val = os.environ.get("MANIFIT_THREADS", "").strip()
    try:
        return max(1, int(val)) if val else None
    except ValueError:
        return None


_STATE = {"enabled": _env_flag("MANIFIT_KERNELS", True), "threads": _env_threads(),
          "impl": None, "failed": False, "lazy": 0}
_LOCK = threading.Lock()
bind_state(_STATE)
# Parallel launches (serial kernels over ranges on kernels._pool's threads) are made
# by one thread at a time, so that the caller's threads do not multiply them; a thread
# that finds the lock taken runs the serial kernel (the same values bit for bit).
_PARALLEL = threading.Lock()
# Below this many scalar results a parallel launch costs more than it saves.
_PARALLEL_MIN = 1 << 16
# Arrays a curve kernel needs, prepared once per curve object.
_PREPARED: weakref.WeakKeyDictionary[Any, Any] = weakref.WeakKeyDictionary()


def set_kernels(enabled: bool | None = None, *, threads: int | None = None) -> bool:
    """Switch the compiled kernels on or off, or set their thread count.

    Parameters
    ----------
    enabled : bool, optional
        False forces the NumPy path everywhere; True (the default state, unless
        ``MANIFIT_KERNELS=0``) uses the kernels where numba is installed.  None
        leaves the switch as it is.
    threads : int, optional
        Number of threads of the parallel loops (1: serial).  None leaves it.

    Returns
    -------
    bool
        The previous value of the switch.

    Examples
    --------
    >>> import manifit
    >>> old = manifit.set_kernels(False)       # the NumPy path from here on
    >>> manifit.set_kernels(old)               # back; returns the switch it replaced
    False
    """
    old = _STATE["enabled"]
    if enabled is not None:
        if not isinstance(enabled, (bool, np.bool_)):
            raise TypeError(f"`enabled` must be a bool or None; got {type(enabled).__name__}.")
        _STATE["enabled"] = bool(enabled)
    if threads is not None:
        if isinstance(threads, (bool, np.bool_)) or not isinstance(threads, (int, np.integer)) \
                or threads < 1:
            raise ValueError(f"`threads` must be a positive integer; got threads = {threads!r}.")
        _STATE["threads"] = int(threads)
    return old


_LOCAL = threading.local()


def _on():
    """The switch, unless this thread is inside :func:`numpy_path`."""
    return _STATE["enabled"] and not getattr(_LOCAL, "off", False)


@contextlib.contextmanager
def numpy_path():
    """Within this block this thread takes the NumPy path (the switch of the other
    threads is left as it is)."""
    old = getattr(_LOCAL, "off", False)
    _LOCAL.off = True
    try:
        yield
    finally:
        _LOCAL.off = old


#: Values up to which a call made before the kernels are loaded takes the NumPy
#: path (:func:`small_on_numpy`): loading numba and the kernels costs a second.
LAZY_MAX = 4096
#: The same for a search of ``lam`` (``lam=None``: tens of fits), in data values.
LAZY_SEARCH_MAX = 192
#: The same for an evaluation (times x batch x point size): 2.3e5 times on SO(3),
#: 7e5 on S^2, about 0.6 s on the NumPy path, less than loading the kernels.
LAZY_EVAL_MAX = 1 << 21
#: The values of work, over the whole process, that take the NumPy path before the
#: kernels are loaded: past it, the kernels load (a loop of small calls ends on the
#: compiled path, as a rental ends in a purchase).
LAZY_BUDGET = 1 << 23


def _lazy(size, limit):
    """Whether work of `size` values (at most `limit`) takes the NumPy path because
    the kernels are not loaded yet; counted against :data:`LAZY_BUDGET`."""
    if _STATE["impl"] is not None or size > limit or _STATE["lazy"] + size > LAZY_BUDGET:
        return False
    _STATE["lazy"] += size
    return True


@contextlib.contextmanager
def small_on_numpy(size, limit=LAZY_MAX):
    """Within this block, the NumPy path if the kernels are not loaded in this
    process yet and the work is small (`size` values, at most `limit`; in all at
    most :data:`LAZY_BUDGET`): a short script or command-line call never waits for
    numba.  Once loaded (by larger work, the budget spent, or
    ``manifit.kernels.load()``), the kernels serve every call."""
    if _on() and _lazy(size, limit):
        with numpy_path():
            yield
    else:
        yield


def loaded():
    """Whether the kernels are loaded in this process (by a call that needed them, or
    :func:`load`); before that, small work takes the NumPy path."""
    return _STATE["impl"] is not None


def load():
    """Import numba and the compiled kernels now (True if they are available): every
    later call takes them, however small."""
    return _impl() is not None


def kernels_enabled():
    """True when the compiled kernels are switched on and numba can be imported."""
    return _on() and _impl() is not None


def _impl():
    """The compiled-kernel modules (imported on first use), or None."""
    impl = _STATE["impl"]
    if impl is not None or _STATE["failed"]:
        return impl
    with _LOCK:
        if _STATE["impl"] is None and not _STATE["failed"]:
            try:
                from . import _curves, _geometry
            except ImportError:  # pragma: no cover - numba missing or broken
                _STATE["failed"] = True
                return None
            _STATE["impl"] = (_geometry, _curves)
    return _STATE["impl"]


def engine_kernels():
    """The compiled engine recurrences (:mod:`manifit.kernels._engine`), or None
    when the kernels are switched off or numba is missing."""
    if not _on() or _impl() is None:
        return None
    from . import _engine

    return _engine


def develop_kernels():
    """The compiled developed lift of the unrolled spline
    (:mod:`manifit.kernels._develop`), or None when the kernels are switched off
    or numba is missing."""
    if not _on() or _impl() is None:
        return None
    from . import _develop

    return _develop


def kind(M):
    """The kernel kind that manifold `M` declares (``M.kernel_kind``: "sphere",
    "quat", "so3", "se3", "euclidean"; a class declares it for itself, not its
    subclasses), or None (also when the kernels are switched off)."""
    if not _on():
        return None
    k = getattr(M, "kernel_kind", None)
    if k is None or _impl() is None:
        return None
    return k


def blocktri_kernels():
    """The compiled block-tridiagonal solver and selected inversion
    (:mod:`manifit.kernels._blocktri`), or None."""
    if not _on() or _impl() is None:
        return None
    from . import _blocktri

    return _blocktri


def variational_kernels(M):
    """``(segments, data, bases)`` of the compiled variational linearisation
    (:mod:`manifit.kernels._variational`) for `M` (the sphere and the unit
    quaternions, exact types), or None."""
    k = kind(M)
    if k not in ("sphere", "quat"):
        return None
    from . import _variational

    P = int(M.point_shape[-1])
    return _variational.kernels_for(P, k == "quat")


def variational_ready(M):
    """Whether the compiled variational linearisation of `M` (a sphere or the unit
    quaternions) is compiled in this process or in numba's disk cache; False when
    it does not exist.  Compiling it costs tens of seconds, more than the NumPy
    path of any small fit."""
    if kind(M) not in ("sphere", "quat"):
        return False
    from . import _variational

    seg = _variational.kernels_for(int(M.point_shape[-1]), kind(M) == "quat")[0]
    if seg.signatures:
        return True
    try:                      # numba's cache index of this specialisation
        return os.path.exists(seg._cache._cache_file._index_path)
    except AttributeError:    # pragma: no cover - another numba layout: assume cached
        return True


def _parallel(size):
    """Whether to launch the parallel kernel for `size` scalar results (and with
    how many threads); acquires the launch lock when it says yes."""
    threads = _STATE["threads"]
    if threads == 1 or size < _PARALLEL_MIN:
        return 0
    if not _PARALLEL.acquire(blocking=False):
        return 0
    import numba

    n = numba.config.NUMBA_NUM_THREADS if threads is None else min(
        threads, numba.config.NUMBA_NUM_THREADS)
    if n <= 1:
        _PARALLEL.release()
        return 0
    from ._pool import use_threads

    use_threads(n)
    return n


def _f64(x):
    """C-contiguous, writeable float64 (:func:`writable`)."""
    return writable(x, np.float64)


# ------------------------------------------------------------------ manifolds
def kind_for(M, *arrays):
    """:func:`kind` for an operation of `M` on `arrays`, except that small work (at
    most :data:`LAZY_MAX` values in each array) takes the NumPy path (None) while
    the kernels are not loaded in this process (see :func:`small_on_numpy`)."""
    if not _on():
        return None
    if _STATE["impl"] is None and _lazy(max((np.size(a) for a in arrays), default=0), LAZY_MAX):
        return None
    return kind(M)


def manifold_op(k, op, p, q):
    """``op`` in ("exp", "log", "dist") of kernel kind `k` on arrays (NumPy semantics:
    broadcasting, float64 output)."""
    return _ops.apply(_impl()[0], k, op, p, q)


# --------------------------------------------------------------------- curves
def _prepared(curve):
    """The :class:`~manifit.kernels._curves.Prepared` kernel of `curve`, or None
    when there is none for its class and manifold."""
    kk = kind(curve._manifold)
    if kk not in ("sphere", "quat", "so3"):
        return None
    prep = _PREPARED.get(curve)
    if prep is None:
        prep = _impl()[1].prepare(curve, kk)
        if prep is None:
            return None
        _PREPARED[curve] = prep
    return prep


def _run(curve, prep, k, tau, s=None, mode=0):
    out = np.empty((len(k),) + curve._batch_shape + tuple(curve._manifold.point_shape))
    nthreads = _parallel(out.size)
    try:
        err = prep.run(k, tau, out, nthreads, s, mode)
    finally:
        if nthreads:
            _PARALLEL.release()
    return out, err


def curve_eval(curve, k, tau):
    """Values of `curve` at segments `k`, local times `tau` from a compiled kernel,
    or None when there is none for its class and manifold (then the caller runs
    its NumPy formula)."""
    prep = _prepared(curve)
    if prep is None:
        return None
    k = np.ascontiguousarray(k, dtype=np.int64)
    return _run(curve, prep, k, _f64(tau))[0]


def _first(col):
    hit = np.flatnonzero(col >= 0)
    return int(col[hit[0]]) if hit.size else -1


def curve_locate_eval(curve, s, extrapolate, rates=None):
    """Locate the flat float64 times `s` and evaluate `curve` there in one
    compiled pass, or None when there is no kernel for it.

    Returns ``(out, k, tau, nonfinite, outside, bad)``: the values (``(m,
    *batch_shape, *point_shape)``), the segments and local times of
    :meth:`ManifoldCurve._locate`, the first index of a non-finite time and of a
    time outside the domain (checked without `extrapolate` only; -1: none) and
    the number of times with a non-finite value.  `rates` ("body" or "space",
    curves on SO(3) and the quaternions): the values are the angular velocities
    ``(m, *batch_shape, 3)`` instead, from the exact velocity jets of the
    family (None where there are none).
    """
    if rates is not None and kind(curve._manifold) not in ("so3", "quat"):
        return None
    prep = _prepared(curve)
    if prep is None or rates is not None and prep.family == "circle":
        return None
    s = _f64(s)
    k = np.empty(s.size, dtype=np.int64)
    tau = np.empty(s.size)
    mode = 2 if extrapolate else 1
    if rates is None:
        out, err = _run(curve, prep, k, tau, s, mode)
    else:
        out = np.empty((s.size,) + curve._batch_shape + (3,))
        nthreads = _parallel(out.size)
        try:
            err = prep.run(k, tau, out, nthreads, s, mode, rates=rates)
        finally:
            if nthreads:
                _PARALLEL.release()
    return out, k, tau, _first(err[:, 0]), _first(err[:, 1]), int(err[:, 2].sum())


# ---------------------------------------------------------------------- lift
def weight_kernels():
    """The compiled windowed weight rows (:mod:`manifit.kernels._weights`), or
    None when the kernels are switched off or numba is missing."""
    if not _on() or _impl() is None:
        return None
    from . import _weights

    return _weights


def parallel_launch(size):
    """Threads for a parallel kernel with `size` scalar results (0: run the serial
    one); when nonzero, :func:`parallel_release` must follow the launch."""
    return _parallel(size)


def parallel_release():
    """Release the launch lock taken by :func:`parallel_launch`."""
    _PARALLEL.release()


_LIFT_PARALLEL_MIN = 1 << 17


# The antisymmetric SO(3) lift keeps an (n1, n1, 3) table per thread.
_SYM_MAX = 512


def lift(M, refs, y, lo, wts, cut, body=False):
    """``T[a, k] = sum_p wts[a, k, p] log_{refs[a]}(y[lo[a] + p])`` without the
    (c, U, ...) block of logarithms, or None when `M` has no kernel for it.

    refs (R, *batch, *ps), y (n1, *batch, *ps), lo (R,), wts (R, r, U).
    Returns ``(T, rmax)``: T (R, r, batch size * point size) and rmax (R, batch
    size), the largest ``|log| / injectivity radius`` over the pairs with
    ``max_k |wts[a, k, p]| > cut``.  `body` (SO(3) only): T holds the body
    rotation vectors ``w`` of ``log_p = p hat(w)``, (R, r, batch size * 3).
    """
    kk = kind(M)
    code = KIND_CODES.get(kk)
    if code is None:
        return None
    ps = tuple(M.point_shape)
    P = int(np.prod(ps))
    R, n1 = len(refs), len(y)
    B = int(np.prod(y.shape[1:len(y.shape) - len(ps)]))
    if code == 0 and (P < 2 or len(ps) != 1) or code == 2 and ps != (3, 3):
        return None
    lift_mod = _lift_module()
    a = _f64(refs).reshape(R, B * P)
    b = _f64(y).reshape(n1, B * P)
    lo = np.ascontiguousarray(lo, dtype=np.int64)
    wts = _f64(wts)
    body = bool(body) and code == 2
    out = np.empty((R, wts.shape[1], B * (3 if body else P)))
    rmax = np.empty(R * B)
    # About 50 ns a logarithm: threads for at least _LIFT_PARALLEL_MIN of them
    # (a parallel launch costs more than a few thousand).  SO(3) data lifted at
    # themselves (the dense path): half the logarithms, by antisymmetry.
    sym = code == 2 and lift_mod.so3_sym(refs is y, lo, wts, _SYM_MAX)
    pairs = R * B * wts.shape[2] // (2 if sym else 1)
    nthreads = _parallel(_PARALLEL_MIN * pairs // _LIFT_PARALLEL_MIN)
    try:
        lift_mod.run(code, sym, refs is y, B, P, a, b, lo, wts, cut, out, rmax, not body,
                     nthreads)
    finally:
        if nthreads:
            _PARALLEL.release()
    return out, rmax.reshape(R, B)


def _lift_module():
    """:mod:`manifit.kernels._lift` (numba imported and its kernels loaded on
    first use)."""
    from . import _lift

    return _lift


# ------------------------------------------------------------------ velocity
def curve_derivatives(curve, k, tau, order):
    """Values and exact derivatives (ambient, per unit of `s`) of `curve` at
    segments `k`, local times `tau` from the compiled kernel of its family at
    `order` (1: velocities; 2: and covariant accelerations), or None when
    there is none for its class and manifold (its velocities: S^2 and SO(3)).
    Returns ``order + 1`` arrays ``(m, *batch_shape, *point_shape)``: the values,
    the velocities (and the accelerations)."""
    M = curve._manifold
    kk = kind(M)
    if not (kk == "so3" or kk == "sphere" and tuple(M.point_shape) == (3,)):
        return None
    prep = _prepared(curve)
    if prep is None or prep.family == "circle":
        return None
    k = np.ascontiguousarray(k, dtype=np.int64)
    shape = (len(k),) + curve._batch_shape + tuple(M.point_shape)
    out = np.empty((order + 1,) + shape)
    nthreads = _parallel(out.size)
    try:
        prep.run(k, _f64(tau), out, nthreads, order=order)
    finally:
        if nthreads:
            _PARALLEL.release()
    return tuple(out)


def curve_velocity(curve, k, tau):
    """``(values, velocities)`` of :func:`curve_derivatives` at order 1, or None."""
    return curve_derivatives(curve, k, tau, 1)
