"""The compiled exact velocity ``curve(s, nu=1)`` on S^2 and SO(3) of the
methods "bezier", "bezier-midpoint" and "bl1"
(:mod:`manifit.kernels._families` at order 1) against the NumPy chain rule
of :mod:`manifit.methods._derivatives` (``manifit.set_kernels(False)``):
random curves, long segments, batches, the knots, extrapolation; a finite
difference of the values; the parallel driver against the serial one bit for
bit (float32 times and tangency: tests/test_velocity_kernel.py)."""

import warnings

import numpy as np
import pytest

import manifit
from manifit import kernels
from manifit.manifolds import Quaternions, Sphere
from manifit.methods import _derivatives

from _velocity import EPS, MANIFOLDS, _curve, _drivers, _err, _numpy, _walk

pytest.importorskip("numba")

METHODS = ["bezier", "bezier-midpoint", "bl1"]


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", list(MANIFOLDS))
@pytest.mark.parametrize("step", [0.3, 2.5])
def test_kernel_agrees_with_numpy(name, method, step):
    """Ordinary and long (2.5 rad) segments, inside and outside the domain
    (extrapolate=True), the knots exactly, a batch of two: <= 1e-13 relative
    to the speed; the values those of ``curve(s)`` to 1e-12."""
    for batch in ((), (2,)):
        curve, rng = _curve(name, method, step, batch=batch)
        t = curve.t
        s = np.concatenate([rng.uniform(t[0] - 0.7, t[-1] + 0.7, 300), t])
        k, tau = curve._locate(s, True)[1:]
        out = kernels.curve_velocity(curve, k, tau)
        assert out is not None
        got = curve(s, nu=1, extrapolate=True)
        want = _numpy(curve, s, nu=1, extrapolate=True)
        assert got.shape == want.shape == s.shape + batch + tuple(curve._manifold.point_shape)
        assert _err(got, want, s.size) <= 1e-13
        vals = curve(s, extrapolate=True)
        assert np.abs(out[0] - vals).max() <= 1e-12


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", list(MANIFOLDS))
def test_tiny_segments(name, method):
    """Segments of geodesic length 1e-6: the geodesics between nearly
    coincident points agree to ``~eps / step`` relative to the speed, the floor
    of either implementation (tests/test_velocity_kernel.py)."""
    curve, rng = _curve(name, method, 1e-6)
    s = rng.uniform(curve.t[0] - 0.3, curve.t[-1] + 0.3, 400)
    got = curve(s, nu=1, extrapolate=True)
    want = _numpy(curve, s, nu=1, extrapolate=True)
    assert _err(got, want, s.size) <= 1e-13 + 100 * EPS / 1e-6


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", list(MANIFOLDS))
def test_against_difference_of_values(name, method):
    """Sanity: a fourth-order central difference of the values (ambient), away
    from the knots."""
    curve, rng = _curve(name, method, 0.5)
    s = rng.uniform(curve.t[0] + 0.01, curve.t[-1] - 0.01, 100)
    d = 1e-3
    ref = (curve(s - 2 * d) - 8 * curve(s - d) + 8 * curve(s + d) - curve(s + 2 * d)) / (12 * d)
    _, k, tau = curve._locate(s, False)
    near = (tau < 2.5 * d / curve._h[k]) | (tau > 1 - 2.5 * d / curve._h[k])
    got = curve(s, nu=1)
    assert _err(got[~near], ref[~near], int((~near).sum())) <= 1e-7


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", list(MANIFOLDS))
def test_parallel_equals_serial(name, method):
    """Enough times for the parallel driver: set_kernels(threads=...) changes
    nothing, bit for bit; and the two drivers directly, on the same arrays."""
    curve, rng = _curve(name, method, 0.4)
    s = rng.uniform(curve.t[0] - 0.2, curve.t[-1] + 0.2, 40_000)
    old = kernels._STATE["threads"]
    try:
        manifit.set_kernels(threads=1)
        serial = curve(s, nu=1, extrapolate=True)
        manifit.set_kernels(threads=8)
        par = curve(s, nu=1, extrapolate=True)
    finally:
        kernels._STATE["threads"] = old
    assert np.array_equal(serial, par)
    _, k, tau = curve._locate(s, True)
    rows, par = _drivers(curve, k, tau)
    assert np.array_equal(rows, par)
    assert np.array_equal(rows[1].reshape(serial.shape), serial)


def test_other_manifolds_keep_numpy():
    """No kernel for these methods on other spheres or the quaternions, or with
    the kernels off: curve_velocity says None and the NumPy chain rule runs."""
    rng = np.random.default_rng(7)
    for M, method in ((Sphere(3), "bezier"), (Quaternions(), "bl1"),
                      (Quaternions(), "bezier-midpoint")):
        y = _walk(M, rng, 5, 0.3)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", manifit.ManifitWarning)
            curve = manifit.make_smoothing_spline(M, np.arange(6.0), y, lam=0.1, method=method)
        k, tau = np.array([0, 2]), np.array([0.3, 0.6])
        assert kernels.curve_velocity(curve, k, tau) is None
        assert _derivatives.derivative(curve, k, tau, 1) is not None
    curve, _ = _curve("SO(3)", "bl1", 0.3)
    assert _numpy(kernels.curve_velocity, curve, np.array([0]), np.array([0.5])) is None


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", list(MANIFOLDS))
def test_acceleration_from_kernel_velocities(name, method):
    """nu = 2 (the central difference of the velocities) from the kernel agrees
    with the NumPy path to its own accuracy (~1e-11 relative)."""
    curve, rng = _curve(name, method, 0.4)
    s = rng.uniform(curve.t[0], curve.t[-1], 100)
    got = curve(s, nu=2)
    want = _numpy(curve, s, nu=2)
    g, w = got.reshape(100, -1), want.reshape(100, -1)
    assert np.abs(g - w).max() <= 1e-10 * np.abs(w).max()
