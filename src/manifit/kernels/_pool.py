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

__all__ = ["run_parts", "threads", "use_threads"]

_POOL: dict[str, Any] = {}
_LOCK = threading.Lock()
_LOCAL = threading.local()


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
