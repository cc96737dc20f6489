"""The manifold maps of the kernels on NumPy arrays: exp, log and dist
(:data:`manifit.kernels._geometry.OPS`) and parallel transport
(:mod:`manifit.kernels._transport`), with NumPy's broadcasting and float64 output.
numba is imported by the kernel modules, never by this one."""

from __future__ import annotations

import numpy as np

from ._arrays import writable

__all__ = ["apply", "transport"]

_POINT_NDIM = {"sphere": 1, "quat": 1, "so3": 2, "se3": 2}


def _flat(shape, ndim, *arrays):
    """`arrays` broadcast to `shape`, as C-contiguous float64 rows of one point each."""
    size = int(np.prod(shape[len(shape) - ndim:]))
    return [writable(x if x.shape == shape else np.broadcast_to(x, shape),
                     np.float64).reshape(-1, size) for x in arrays]


def apply(geo, k, op, p, q):
    """``op`` in ("exp", "log", "dist") of kernel kind `k` (the kernels of module `geo`)
    on `p` and `q`."""
    ndim = _POINT_NDIM[k]
    p = np.asarray(p, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    shape = np.broadcast_shapes(p.shape, q.shape)
    a, b = _flat(shape, ndim, p, q)
    fn = geo.OPS[(k, op)]
    if op == "dist":
        out = np.empty(a.shape[0])
        fn(a, b, out)
        return out.reshape(shape[:len(shape) - ndim])[()]
    out = np.empty(a.shape)
    fn(a, b, out)
    return out.reshape(shape)


def transport(k, p, q, v):
    """Parallel transport of `v` from `p` to `q` by the kernel of kind `k` (`p`, `q`,
    `v` broadcast; float64 output of the broadcast shape)."""
    from . import _transport

    p, q, v = (np.asarray(x, dtype=np.float64) for x in (p, q, v))
    shape = np.broadcast_shapes(p.shape, q.shape, v.shape)
    a, b, c = _flat(shape, _POINT_NDIM[k], p, q, v)
    out = np.empty(c.shape)
    _transport.TRANSPORT[k](a, b, c, out)
    return out.reshape(shape)
