"""The threads that run the compiled kernels' serial loops side by side.

The kernels release the GIL (``nogil``), so plain Python threads run them in
parallel: a loop over a range of rows, compiled once, serves the serial and the
parallel call alike (numba's ``parallel=True`` would compile a second copy of
the loop's body, seconds each).  One pool for the package, grown on demand.
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Any

__all__ = ["bind_state", "in_ranges", "run_parts", "threads", "use_threads"]

_POOL: dict[str, Any] = {}
_LOCK = threading.Lock()
_LOCAL = threading.local()
#: Rows (segments, data, points) below which :func:`in_ranges` runs one range.
RANGES_MIN = 4096
_STATE: dict[str, Any] = {"threads": None}


def bind_state(state):
    """Share ``manifit.kernels``' switches (``state["threads"]``: the threads that
    ``set_kernels(threads=...)`` set, None for one per core)."""
    global _STATE
    _STATE = state


def in_ranges(fn, total, *args):
    """``fn(*args, lo, hi)`` over the rows ``0 <= j < total``: one call, or for at
    least :data:`RANGES_MIN` rows one range a thread (the compiled kernels release
    the GIL).  The ranges write disjoint rows: the result does not depend on the
    threads."""
    n = _STATE["threads"] or os.cpu_count() or 1
    n = min(n, total // RANGES_MIN)
    if n <= 1:
        fn(*args, 0, total)
        return
    step = -(-total // n)
    run_parts(lambda j: fn(*args, j * step, min(total, (j + 1) * step)), -(-total // step), n)


def use_threads(n):
    """Set the threads of this thread's next parallel launches (see :func:`threads`)."""
    _LOCAL.n = int(n)


def threads():
    """The threads of this thread's parallel launches: set by :func:`use_threads`
    (``manifit.kernels`` does, within ``set_kernels(threads=...)`` and numba's
    ``NUMBA_NUM_THREADS``), else one per core."""
    return getattr(_LOCAL, "n", None) or os.cpu_count() or 1


def run_parts(fn, parts, threads):
    """``fn(j)`` for ``0 <= j < parts``, the parts shared out over `threads` threads
    in contiguous runs (the calling thread takes the first); exceptions propagate."""
    threads = max(1, min(int(threads), parts))
    if threads == 1:
        for j in range(parts):
            fn(j)
        return
    with _LOCK:
        pool = _POOL.get("pool")
        if pool is None or _POOL["size"] < threads - 1:
            if pool is not None:
                pool.shutdown(wait=False)         # its running parts finish
            pool = _POOL["pool"] = ThreadPoolExecutor(max_workers=threads - 1,
                                                      thread_name_prefix="manifit")
            _POOL["size"] = threads - 1
    bounds = [parts * i // threads for i in range(threads + 1)]

    def run(i):
        for j in range(bounds[i], bounds[i + 1]):
            fn(j)

    jobs = [pool.submit(run, i) for i in range(1, threads)]
    try:
        run(0)
    finally:
        for job in jobs:
            job.result()
