"""The compiled exact velocity ``curve(s, nu=1)`` on S^2 and SO(3) (methods
"blend", "unrolled", "tangent", "bl2"; :mod:`manifit.kernels._families` at order 1)
against the NumPy chain rule of :mod:`manifit.methods._derivatives`
(``manifit.set_kernels(False)``): random curves, long segments, batches, float32
times, extrapolation; a finite difference of the values; the parallel driver
against the serial one bit for bit."""

import warnings

import numpy as np
import pytest

import manifit
from manifit import kernels
from manifit.manifolds import Quaternions, Sphere
from manifit.methods import _derivatives

from _velocity import EPS, MANIFOLDS, _curve, _drivers, _err, _numpy, _walk

pytest.importorskip("numba")

METHODS = ["blend", "unrolled", "tangent", "bl2"]


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", list(MANIFOLDS))
@pytest.mark.parametrize("step", [0.3, 2.5])
def test_kernel_agrees_with_numpy(name, method, step):
    """Ordinary and long (2.5 rad) segments, inside and outside the domain
    (extrapolate=True), a batch of two: <= 1e-13 relative to the speed."""
    for batch in ((), (2,)):
        curve, rng = _curve(name, method, step, batch=batch)
        t = curve.t
        s = np.concatenate([rng.uniform(t[0] - 0.7, t[-1] + 0.7, 300), t])
        k, tau = curve._locate(s, True)[1:]
        assert kernels.curve_velocity(curve, k, tau) is not None
        got = curve(s, nu=1, extrapolate=True)
        want = _numpy(curve, s, nu=1, extrapolate=True)
        assert got.shape == want.shape == s.shape + batch + tuple(curve._manifold.point_shape)
        assert _err(got, want, s.size) <= 1e-13


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", list(MANIFOLDS))
def test_tiny_segments(name, method):
    """Segments of geodesic length 1e-6.  The blend ``exp_L(w log_L R)`` takes
    the difference of two points L, R that nearly coincide, each rounded to
    ``eps`` (absolute) by its exponential, in either implementation: the two
    agree to ``~eps / step`` relative to the speed (measured 1e-10 .. 8e-9; the
    NumPy path against the exact geodesic speed has the same floor,
    tests/test_derivatives.py), to 1e-15 for "tangent" (one exponential)."""
    curve, rng = _curve(name, method, 1e-6)
    s = rng.uniform(curve.t[0] - 0.3, curve.t[-1] + 0.3, 400)
    got = curve(s, nu=1, extrapolate=True)
    want = _numpy(curve, s, nu=1, extrapolate=True)
    tol = 1e-13 if method == "tangent" else 1e-13 + 100 * EPS / 1e-6
    assert _err(got, want, s.size) <= tol


@pytest.mark.parametrize("method", METHODS + ["bezier", "bezier-midpoint", "bl1"])
@pytest.mark.parametrize("name", list(MANIFOLDS))
def test_float32_times_and_tangency(name, method):
    """float32 times evaluate as their float64 values; the velocity is tangent
    at the point (S^2: orthogonal to it; SO(3): ``B^T V`` antisymmetric); every
    method with a velocity kernel (the Bezier families too)."""
    curve, rng = _curve(name, method, 0.4)
    s = rng.uniform(curve.t[0], curve.t[-1], 200).astype(np.float32)
    got = curve(s, nu=1)
    assert np.array_equal(got, curve(s.astype(np.float64), nu=1))
    assert _err(got, _numpy(curve, s, nu=1), s.size) <= 1e-13
    B = curve(s)
    if name == "SO(3)":
        a = np.swapaxes(B, -1, -2) @ got
        assert np.abs(a + np.swapaxes(a, -1, -2)).max() <= 1e-13 * np.abs(got).max()
    else:
        assert np.abs(np.sum(B * got, axis=-1)).max() <= 1e-13 * np.abs(got).max()


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", list(MANIFOLDS))
def test_against_difference_of_values(name, method):
    """Sanity: a fourth-order central difference of the values (ambient)."""
    curve, rng = _curve(name, method, 0.5)
    s = rng.uniform(curve.t[0] + 0.01, curve.t[-1] - 0.01, 100)
    # away from the knots, where the curves are only C^2 (or C^1)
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
    old = _STATE_THREADS()
    try:
        manifit.set_kernels(threads=1)
        serial = curve(s, nu=1, extrapolate=True)
        manifit.set_kernels(threads=2)
        par = curve(s, nu=1, extrapolate=True)
    finally:
        kernels._STATE["threads"] = old
    assert np.array_equal(serial, par)
    _, k, tau = curve._locate(s, True)
    rows, par = _drivers(curve, k, tau)
    assert np.array_equal(rows, par)
    assert np.array_equal(rows[1].reshape(serial.shape), serial)


def _STATE_THREADS():
    return kernels._STATE["threads"]


def test_other_manifolds_and_methods_keep_numpy():
    """No kernel for other spheres, the quaternions, or with the kernels off:
    curve_velocity says None and the NumPy chain rule runs (the Bezier methods
    and "bl1": tests/test_velocity_kernel_bezier.py)."""
    rng = np.random.default_rng(5)
    for M, method in ((Sphere(3), "blend"), (Quaternions(), "blend"), (Sphere(3), "bl2"),
                      (Quaternions(), "tangent")):
        y = _walk(M, rng, 5, 0.3)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", manifit.ManifitWarning)
            curve = manifit.make_smoothing_spline(M, np.arange(6.0), y, lam=0.1, method=method)
        k, tau = np.array([0, 2]), np.array([0.3, 0.6])
        assert kernels.curve_velocity(curve, k, tau) is None
        assert _derivatives.derivative(curve, k, tau, 1) is not None
    curve, _ = _curve("SO(3)", "blend", 0.3)
    assert _numpy(kernels.curve_velocity, curve, np.array([0]), np.array([0.5])) is None


@pytest.mark.parametrize("name", list(MANIFOLDS))
def test_acceleration_from_kernel_velocities(name):
    """nu = 2 (the central difference of the velocities) from the kernel agrees
    with the NumPy path to its own accuracy (~1e-11 relative)."""
    curve, rng = _curve(name, "blend", 0.4)
    s = rng.uniform(curve.t[0], curve.t[-1], 100)
    got = curve(s, nu=2)
    want = _numpy(curve, s, nu=2)
    g, w = got.reshape(100, -1), want.reshape(100, -1)
    scale = np.abs(w).max()
    assert np.abs(g - w).max() <= 1e-10 * scale
