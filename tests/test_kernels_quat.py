"""The quaternion layout of the compiled curve kernels against the
NumPy path: every curve family, batches, signs flipped at random, near-antipodal
neighbours (q and nearly -q, and nearly orthogonal on S^3: rotations of nearly
180 degrees), float32 input, extrapolation; the parallel drivers equal to the
serial rows bit for bit."""

import numpy as np
import pytest

import manifit
from manifit import kernels
from manifit.manifolds import Quaternions

pytestmark = [pytest.mark.skipif(not kernels.kernels_enabled(),
                                 reason="numba is not available (NumPy path only)"),
              # the jumps of the data make the tangent-space lift warn
              pytest.mark.filterwarnings("ignore:data lifted on another branch")]

METHODS = ["blend", "unrolled", "tangent", "bezier", "bezier-midpoint", "bl1", "bl2"]


def numpy_path(fn, *args, **kwargs):
    old = kernels.set_kernels(False)
    try:
        return fn(*args, **kwargs)
    finally:
        kernels.set_kernels(old)


def _unit(a):
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def _data(n=9, batch=(), seed=0):
    """Quaternion data with random signs and near-antipodal neighbours."""
    M = Quaternions()
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.3, 1.7, n))
    p = M.random_point(rng, size=batch or None)
    y = [p]
    for _ in range(n - 1):
        y.append(M.exp(y[-1], M.random_tangent(y[-1], rng, 0.3)))
    y = np.array(y)
    y *= rng.choice([-1.0, 1.0], size=y.shape[:-1] + (1,))
    # nearly -q: the same rotation, the opposite representative
    y[3] = _unit(-y[2] + 1e-9 * rng.normal(size=y[2].shape))
    # nearly orthogonal to its neighbour on S^3 (a rotation of nearly 180 degrees)
    e = rng.normal(size=y[5].shape)
    e = _unit(e - np.sum(e * y[5], axis=-1, keepdims=True) * y[5])
    y[6] = _unit(e + 1e-7 * y[5])
    return M, t, y


def _curve(method, n=9, batch=(), seed=0, dtype=np.float64):
    M, t, y = _data(n, batch, seed)
    return manifit.make_smoothing_spline(M, t.astype(dtype), y.astype(dtype), lam=0.05,
                                         method=method)


def _check_close(got, ref):
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-13)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("batch", [(), (3,)], ids=str)
def test_quaternion_loops_match_the_numpy_path(method, batch):
    c = _curve(method, batch=batch, seed=len(batch))
    rng = np.random.default_rng(2)
    s = np.concatenate([rng.uniform(c.t[0], c.t[-1], 300), c.t])
    got = c(s)
    prep = kernels._PREPARED.get(c)
    assert prep is not None
    assert prep.layout.name == "quat", prep.layout.name
    ref = numpy_path(c, s)
    assert got.shape == ref.shape == s.shape + batch + (4,)
    _check_close(got, ref)
    # a unit quaternion whatever the sign flips
    np.testing.assert_allclose(np.linalg.norm(got, axis=-1), 1.0, atol=1e-14)


@pytest.mark.parametrize("method", ["blend", "unrolled", "tangent", "bl2"])
def test_extrapolation(method):
    c = _curve(method, batch=(2,))
    s = np.linspace(c.t[0] - 1.0, c.t[-1] + 1.0, 1001)
    got = c(s, extrapolate=True)
    assert kernels._PREPARED.get(c) is not None
    _check_close(got, numpy_path(c, s, extrapolate=True))


@pytest.mark.parametrize("method", ["blend", "bezier", "bl1"])
def test_float32_input(method):
    c = _curve(method, dtype=np.float32)
    s = np.linspace(c.t[0], c.t[-1], 257).astype(np.float32)
    got = c(s)
    assert got.dtype == np.float64
    _check_close(got, numpy_path(c, s))


def test_quaternion_blend_values_equal_the_sphere_loop():
    """The quaternion blend is the S^3 formula with the flip: where no
    neighbours need it, the values of the Sphere(3) kernel on the same arrays."""
    from manifit.kernels._families import kernel
    from manifit.kernels._layouts import Layout

    M, t, y = _data(batch=(3,))
    y = np.array(y)
    for i in range(1, len(y)):                  # consistent signs: no flip anywhere
        y[i] *= np.where(np.sum(y[i] * y[i - 1], axis=-1) < 0, -1.0, 1.0)[..., None]
    c = manifit.make_smoothing_spline(M, t, y, lam=0.05, method="blend")
    s = np.linspace(c.t[0], c.t[-1], 999)
    got = c(s)
    prep = kernels._PREPARED.get(c)
    _, k, tau = c._locate(s, False)
    k = np.ascontiguousarray(k.reshape(-1), dtype=np.int64)
    tau = np.ascontiguousarray(tau.reshape(-1), dtype=np.float64)
    out = np.empty(k.size * 3 * 4)
    rows, _ = kernel("blend", Layout("sphere", 4, 3), 0)
    rows(prep.args, prep.loc[1], k, tau, out, 0, k.size)
    assert np.array_equal(out.reshape(got.shape), got)


def test_parallel_drivers_equal_the_serial_rows_bit_for_bit():
    old = kernels._STATE["threads"]
    try:
        for method in METHODS:
            c = _curve(method, n=15, batch=(2,))
            s = np.linspace(c.t[0], c.t[-1], 40001)
            kernels.set_kernels(threads=8)
            par = c(s)
            kernels.set_kernels(threads=1)
            serial = c(s)
            assert np.array_equal(par, serial), method
            _check_close(par[::97], numpy_path(c, s[::97]))
    finally:
        kernels._STATE["threads"] = old
