"""Curves and comparisons shared by the tests of the compiled velocities
(tests/test_velocity_kernel.py, tests/test_velocity_kernel_bezier.py)."""

import warnings
import zlib

import numpy as np

import manifit
from manifit.manifolds import SO, Sphere

MANIFOLDS = {"Sphere(2)": Sphere(2), "SO(3)": SO(3)}
EPS = np.finfo(float).eps


def _walk(M, rng, n, step, batch=()):
    size = int(np.prod(batch))
    paths = []
    for _ in range(size):
        pts = [M.random_point(rng)]
        for _ in range(n):
            v = M.random_tangent(pts[-1], rng)
            pts.append(M.exp(pts[-1], v * (step / M.norm(pts[-1], v))))
        paths.append(np.array(pts))
    y = np.stack(paths, axis=1)
    return y.reshape((n + 1,) + batch + tuple(M.point_shape))


def _curve(name, method, step, n=8, batch=(), lam=0.1):
    rng = np.random.default_rng(zlib.crc32(f"{name}{method}{step}{batch}".encode()))
    M = MANIFOLDS[name]
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.5, 1.5, n))])
    y = _walk(M, rng, n, step, batch)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", manifit.ManifitWarning)
        curve = manifit.make_smoothing_spline(M, t, y, lam=lam, method=method)
    return curve, rng


def _numpy(fn, *args, **kw):
    old = manifit.set_kernels(False)
    try:
        return fn(*args, **kw)
    finally:
        manifit.set_kernels(old)


def _drivers(curve, k, tau, order=1):
    """The values and derivatives of `curve` at `k`, `tau` from the serial rows
    function of its compiled kernel and from its parallel driver (blocks of 512
    times), called directly on the same arrays."""
    from manifit import kernels

    prep = kernels._prepared(curve)
    rows, par = prep.kernels(order)
    k = np.ascontiguousarray(k, dtype=np.int64)
    tau = np.ascontiguousarray(tau, dtype=np.float64)
    size = (order + 1) * k.size * prep.W
    serial, parallel = np.empty(size), np.empty(size)
    rows(prep.args, prep.loc[1], k, tau, serial, 0, k.size)
    err = np.empty((-(-k.size // 512), 3), dtype=np.int64)
    par(prep.args, prep.loc + (0,), np.empty(0), k, tau, parallel, err, 512, prep.W)
    return serial.reshape(order + 1, -1), parallel.reshape(order + 1, -1)


def _err(got, want, m):
    """Largest error per time relative to the speed (the norm of the velocity)."""
    g, w = got.reshape(m, -1), want.reshape(m, -1)
    speed = np.sqrt((w * w).sum(axis=1))
    return float((np.abs(g - w).max(axis=1) / speed).max())
