"""``manifit warmup``: compile the kernels of the common fits into numba's cache.

A compiled kernel is built on its first use and kept in numba's disk cache
(``NUMBA_CACHE_DIR``, by default next to the installed sources); a fresh
installation pays the compilation once, on the first fit of each kind: tens of
seconds for the default method on a sphere or on rotations.  ``manifit warmup``
pays it up front, one space per process, ``--jobs`` of them at a time, so that
every later process (a script, the command line, a test run) loads the kernels
from the cache instead.  ``make demo`` and ``make test`` run it.

Each space runs the actions a session meets: the default fit with a given
``lam`` and with ``lam=None``, the blended and unrolled fits, evaluation and
derivatives, angular velocity for rotations.  The data are large enough (more
than :data:`manifit.methods._variational_fit.NUMPY_MAX`) for the compiled path.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

__all__ = ["SPACES", "DEFAULT_SPACES", "warm_space", "run_warmup"]

#: The spaces that can be warmed, heaviest first (the compiled variational
#: linearisation of each sphere dimension and of the quaternions is its own
#: specialisation: about 20 s of compilation each).
SPACES = ("S^2", "SO(3)", "S^1", "S^3", "SE(3)", "R^3")
#: The spaces warmed by default: directions, rotations, poses, Euclidean data.
DEFAULT_SPACES = ("S^2", "SO(3)", "SE(3)", "R^3")

_N = 300          # data per fit: above the NumPy path's limit for small fits


def _manifold(name):
    from ..manifolds import SE3, SO, Euclidean, Sphere

    return {"S^1": lambda: Sphere(1), "S^2": lambda: Sphere(2), "S^3": lambda: Sphere(3),
            "SO(3)": lambda: SO(3), "SE(3)": lambda: SE3(), "R^3": lambda: Euclidean(3)}[name]()


def warm_space(name):
    """Run the common actions once on the space `name` (one of :data:`SPACES`)."""
    import warnings

    import numpy as np

    import manifit

    manifit.kernels.load()      # small work would take the NumPy path, compiling nothing
    M = _manifold(name)
    rng = np.random.default_rng(0)
    t = np.arange(float(_N))
    base = M.random_point(rng)
    v = M.random_tangent(base, rng, 0.02)
    a = np.linspace(0.0, 1.0, _N).reshape((_N,) + (1,) * M.point_ndim)
    y = M.exp(base, a * (30.0 * v))
    y = M.exp(y, M.random_tangent(y, rng, 1e-3))
    s = np.linspace(0.0, _N - 1.0, 500)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fits = [manifit.make_smoothing_spline(M, t, y, lam=1.0, progress=False),
                manifit.make_smoothing_spline(M, t, y, progress=False),
                manifit.make_smoothing_spline(M, t, y, lam=1.0, method="blend"),
                manifit.make_smoothing_spline(M, t, y, lam=1.0, method="unrolled"),
                manifit.make_interp_spline(M, t, y, method="blend")]
        for c in fits:
            c(s), c(s, 1)
        fits[0](s, 2)
        if name in ("SO(3)", "SE(3)"):
            for c in fits[:3]:
                manifit.angular_velocity(c, s)


def _one(name, quiet):
    """Warm `name` in a fresh process; ``(name, seconds, error or None)``."""
    t0 = time.perf_counter()
    code = ("import sys; from manifit.apps.warmup import warm_space; "
            f"warm_space({name!r})")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    err = None if proc.returncode == 0 else (proc.stderr.strip().splitlines() or ["?"])[-1]
    dt = time.perf_counter() - t0
    if not quiet:
        state = "ok" if err is None else f"failed: {err}"
        print(f"manifit warmup: {name:<6} {dt:6.1f} s  {state}", flush=True)
    return name, dt, err


def run_warmup(jobs=None, spaces=DEFAULT_SPACES, quiet=False):
    """Warm every space of `spaces` (names of :data:`SPACES`; default
    :data:`DEFAULT_SPACES`), `jobs` processes at a time (default: the number of CPUs); returns 0, or 1 if a space failed.  With
    the kernels switched off (``MANIFIT_KERNELS=0``) or numba missing there is
    nothing to compile."""
    from ..kernels import kernels_enabled

    unknown = [s for s in spaces if s not in SPACES]
    if unknown:
        raise ValueError(f"unknown space {unknown[0]!r} for warmup; known: {', '.join(SPACES)}")
    if not kernels_enabled():
        if not quiet:
            print("manifit warmup: the compiled kernels are off; nothing to compile")
        return 0
    if jobs is None or jobs < 1:
        jobs = os.cpu_count() or 1
    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        results = list(pool.map(lambda s: _one(s, quiet), spaces))
    failed = [r for r in results if r[2] is not None]
    if not quiet:
        print(f"manifit warmup: {len(results) - len(failed)} of {len(results)} spaces in "
              f"{time.perf_counter() - t0:.1f} s ({jobs} at a time)")
    for name, _, err in failed:
        print(f"manifit: warning: warmup of {name} failed: {err}", file=sys.stderr)
    return 1 if failed else 0
