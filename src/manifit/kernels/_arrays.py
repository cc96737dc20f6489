"""Arrays as the compiled kernels take them (no numba needed to import)."""

from __future__ import annotations

import numpy as np

__all__ = ["writable"]


def writable(a, dtype=None):
    """`a` as a C-contiguous, writable array (a copy only where it is neither).

    numba compiles a kernel once per array type, and a read-only array (a memory
    map, a broadcast, an array loaded from a file) is another type: passing one
    would compile the kernel a second time."""
    a = np.ascontiguousarray(a, dtype=dtype)
    return a if a.flags.writeable else a.copy()
