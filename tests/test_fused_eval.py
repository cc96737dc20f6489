"""The fused evaluation (locating the times, evaluating and checking the values in
one compiled pass) against ManifoldCurve._locate and the NumPy path: the same
segments and local times bit for bit, the same values to 1e-13, the same errors
word for word, any shape and dtype of times, every curve family (the circle's
lifted spline included), parallel equal to serial bit for bit."""

import numpy as np
import pytest

import manifit
from manifit import kernels
from manifit.manifolds import SO, Sphere

pytestmark = pytest.mark.skipif(not kernels.kernels_enabled(),
                                reason="numba is not available (NumPy path only)")

METHODS = ["blend", "unrolled", "tangent", "bezier", "bezier-midpoint", "bl1", "bl2"]


def numpy_path(fn, *args, **kwargs):
    old = kernels.set_kernels(False)
    try:
        return fn(*args, **kwargs)
    finally:
        kernels.set_kernels(old)


def _curve(M, method, n=9, batch=(), seed=0):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.3, 1.7, n))
    if tuple(M.point_shape) == (2,):
        th = np.cumsum(rng.normal(0, 0.8, (n,) + batch), axis=0)
        y = np.stack([np.cos(th), np.sin(th)], axis=-1)
    else:
        p = M.random_point(rng, size=batch or None)
        y = [p]
        for _ in range(n - 1):
            y.append(M.exp(y[-1], M.random_tangent(y[-1], rng, 0.3)))
        y = np.array(y)
    return manifit.make_smoothing_spline(M, t, y, lam=0.05, method=method)


def _times(t, rng):
    fuzz = 1e-12 * (t[-1] - t[0])
    return np.concatenate([rng.uniform(t[0], t[-1], 200), t, t[[0, -1]] + [-fuzz, fuzz],
                           np.nextafter(t, -np.inf), np.nextafter(t, np.inf)])


@pytest.mark.parametrize("M", [Sphere(2), Sphere(3), SO(3)], ids=repr)
@pytest.mark.parametrize("method", METHODS)
def test_fused_matches_locate_and_the_numpy_path(M, method):
    rng = np.random.default_rng(1)
    c = _curve(M, method, batch=(2,))
    s = _times(c.t, rng)
    for extrapolate in (False, True):
        ss = np.concatenate([s, c.t[[0, -1]] + [-0.7, 0.9]]) if extrapolate else s
        out, k, tau, nonfinite, outside, bad = kernels.curve_locate_eval(c, ss, extrapolate)
        _, k0, tau0 = c._locate(ss, extrapolate)
        assert (nonfinite, outside, bad) == (-1, -1, 0)
        np.testing.assert_array_equal(k, k0)
        np.testing.assert_array_equal(tau, tau0)
        want = numpy_path(c, ss, extrapolate=extrapolate)
        np.testing.assert_allclose(c(ss, extrapolate=extrapolate), want, rtol=0, atol=1e-13)
        np.testing.assert_array_equal(out, c(ss, extrapolate=extrapolate))


@pytest.mark.parametrize("M, method", [(Sphere(2), "bezier"), (SO(3), "blend"),
                                       (Sphere(1), "unwrap")], ids=str)
def test_errors_are_the_numpy_path_errors(M, method):
    c = _curve(M, method)
    t = c.t
    cases = [(np.array([t[0], np.inf, t[-1] + 5.0, np.nan]), False),    # first non-finite
             (np.array([t[0], t[-1] + 5.0, t[0] - 1.0]), False),          # first outside
             (np.array([[t[0], np.nan]]), True),
             (np.full(70001, t[1]).tolist() + [t[-1] + 1.0], False)]       # parallel blocks
    for s, extrapolate in cases:
        with pytest.raises(ValueError) as fused:
            c(s, extrapolate=extrapolate)
        with pytest.raises(ValueError) as ref:
            numpy_path(c, s, extrapolate=extrapolate)
        assert str(fused.value) == str(ref.value)


def test_values_out_of_range_raise_the_numpy_path_error():
    c = _curve(SO(3), "blend", n=8)
    c.__dict__["_left"] = np.array(c._left)
    c._left[3, 1] = np.nan                    # segment 3 is not finite
    kernels._PREPARED.pop(c, None)
    s = np.linspace(c.t[0], c.t[-1], 101)
    with pytest.raises(ValueError, match="leaves floating-point range") as fused:
        c(s)
    with pytest.raises(ValueError) as ref:
        numpy_path(c, s)
    assert str(fused.value) == str(ref.value)


@pytest.mark.parametrize("M, method", [(Sphere(2), "bl2"), (SO(3), "tangent"),
                                       (Sphere(1), "unwrap")], ids=str)
def test_shapes_dtypes_and_batches(M, method):
    c = _curve(M, method, batch=(2, 3))
    s = np.linspace(c.t[0] + 0.01, c.t[-1] - 0.01, 24).reshape(2, 3, 4)
    ps = tuple(M.point_shape)
    for x in (s, s.astype(np.float32), s[..., ::2], s.tolist(), np.float64(s[0, 0, 1]),
              s[0, 0, 1], s[:0]):
        got = c(x)
        want = numpy_path(c, x)
        assert got.shape == want.shape == np.shape(x) + (2, 3) + ps
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-13)


def test_datetime_times():
    t0 = np.datetime64("2024-01-01T00:00:00")
    c0 = _curve(SO(3), "blend", n=6)
    times = t0 + (c0.t * 1e3).astype("timedelta64[ms]")
    y = c0(c0.t)
    c = manifit.make_smoothing_spline(SO(3), times, y, lam=0.05)
    s = times[0] + np.timedelta64(1500, "ms")
    np.testing.assert_allclose(c(s), numpy_path(c, s), rtol=0, atol=1e-13)
    with pytest.raises(ValueError, match="NaT"):
        c(np.array([times[0], np.datetime64("NaT")]))


def test_circle_kernel_agrees_with_numpy():
    c = _curve(Sphere(1), "unwrap", n=12, batch=(2,))
    s = np.linspace(c.t[0] - 1.0, c.t[-1] + 1.0, 1001)
    got = c(s, extrapolate=True)
    assert kernels._PREPARED.get(c) is not None           # the kernel ran
    np.testing.assert_allclose(got, numpy_path(c, s, extrapolate=True), rtol=0, atol=1e-13)


@pytest.mark.parametrize("M", [Sphere(2), Sphere(3), SO(3), Sphere(1)], ids=repr)
def test_parallel_drivers_equal_the_serial_ones_bit_for_bit(M):
    methods = ["unwrap"] if tuple(M.point_shape) == (2,) else METHODS
    for method in methods:
        c = _curve(M, method, n=15)
        s = np.linspace(c.t[0], c.t[-1], 80001)
        got = c(s)
        kernels.set_kernels(threads=1)
        try:
            serial = c(s)
        finally:
            kernels._STATE["threads"] = None
        assert np.array_equal(got, serial), method
