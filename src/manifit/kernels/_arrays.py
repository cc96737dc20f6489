"""Arrays as the compiled kernels take them (no numba needed to import)."""

from __future__ import annotations

import numpy as np

__all__ = ["work_size", "writable"]

#: The size that :func:`work_size` gives an object it cannot measure.
UNKNOWN = 1 << 62


def writable(a, dtype=None):
    """`a` as a C-contiguous, writable array (a copy only where it is neither).

    numba compiles a kernel once per array type, and a read-only array (a memory
    map, a broadcast, an array loaded from a file) is another type: passing one
    would compile the kernel a second time."""
    a = np.ascontiguousarray(a, dtype=dtype)
    return a if a.flags.writeable else a.copy()


def work_size(y):
    """The number of values in the data `y` (an array, a nested list, a scipy
    ``Rotation``, a tuple of such) without copying them; a bound for a list."""
    if isinstance(y, tuple):
        return sum(work_size(a) for a in y)
    size = getattr(y, "size", None)
    if isinstance(size, (int, np.integer)):
        return int(size)
    try:
        return 16 * len(y)
    except TypeError:
        return UNKNOWN
