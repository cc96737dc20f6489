"""The compiled angular velocity (``curve.angular_velocity``; :mod:`manifit.kernels._rates`
and the rates output of :mod:`manifit.kernels._layouts`): one pass from the times to
the rates, against the NumPy path (``manifit.set_kernels(False)``) and against
central differences of the rotations; the errors of ``curve(s)``; the parallel
driver against the serial one; constant data (rates exactly zero) and empty
batches on SO(3), the quaternions and SE(3)."""

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import manifit
from manifit import kernels
from manifit.manifolds import SE3, SO, Quaternions

pytest.importorskip("numba")

KERNEL_METHODS = ["variational", "blend", "unrolled", "bezier", "bezier-midpoint", "tangent",
                  "bl1", "bl2"]
FIT_METHODS = [m for m in manifit.METHODS if m != "unwrap"]


def _rotations(n=12, batch=(), seed=1, step=0.3):
    rng = np.random.default_rng(seed)
    w = np.cumsum(rng.normal(0.0, step, (n,) + batch + (3,)), axis=0)
    return Rotation.from_rotvec(w.reshape(-1, 3)).as_matrix().reshape((n,) + batch + (3, 3))


def _data(M, R):
    if isinstance(M, Quaternions):
        return Rotation.from_matrix(R.reshape(-1, 3, 3)).as_quat().reshape(R.shape[:-2] + (4,))
    return R


def _relerr(got, want):
    return np.abs(got - want).max() / np.abs(want).max()


@pytest.mark.parametrize("method", KERNEL_METHODS)
@pytest.mark.parametrize("M", [SO(3), Quaternions()], ids=["SO3", "Quaternions"])
def test_compiled_rates_equal_the_numpy_path(M, method):
    """Inside and outside the domain, a batch of two, both frames: <= 1e-13 relative
    (the compiled pass is the one taken)."""
    R = _rotations(12, (2,))
    t = np.cumsum(np.random.default_rng(3).uniform(0.5, 1.5, 12))
    curve = manifit.make_interp_spline(M, t, _data(M, R), method=method)
    s = np.linspace(t[0] - 0.4, t[-1] + 0.4, 401)
    for frame in ("body", "space"):
        assert kernels.curve_locate_eval(curve, s, True, frame) is not None
        got = curve.angular_velocity(s, frame, extrapolate=True)
        old = manifit.set_kernels(False)
        try:
            want = curve.angular_velocity(s, frame, extrapolate=True)
        finally:
            manifit.set_kernels(old)
        assert got.shape == want.shape == (401, 2, 3)
        assert np.isfinite(got).all()
        assert _relerr(got, want) <= 1e-13


@pytest.mark.parametrize("method", ["variational", "blend"])
def test_compiled_rates_against_central_differences(method):
    """The body rate is the derivative of ``log(R(s)^T R(s + d))`` at ``d = 0``:
    the fourth-order central difference, step 1e-3 (error about 1e-11)."""
    R = _rotations(10, step=0.5)
    t = np.arange(10.0)
    curve = manifit.make_interp_spline(SO(3), t, R, method=method)
    s = (np.arange(9.0)[:, None] + np.linspace(0.1, 0.9, 7)).ravel()  # the stencils in a segment
    d = 1e-3
    base = Rotation.from_matrix(curve(s))
    u = [(base.inv() * Rotation.from_matrix(curve(s + j * d))).as_rotvec() for j in (-2, -1, 1, 2)]
    want = (u[0] - 8.0 * u[1] + 8.0 * u[2] - u[3]) / (12.0 * d)
    got = curve.angular_velocity(s)
    assert _relerr(got, want) <= 1e-9
    np.testing.assert_allclose(curve.angular_velocity(s, "space"),
                               np.einsum("mij,mj->mi", curve(s), got), rtol=0, atol=1e-14)


def test_compiled_rates_keep_the_errors_of_curve():
    curve = manifit.make_interp_spline(SO(3), np.arange(6.0), _rotations(6))
    with pytest.raises(ValueError, match="domain"):
        curve.angular_velocity([1.0, 7.0])
    with pytest.raises(ValueError, match="finite"):
        curve.angular_velocity([1.0, np.nan])
    with pytest.raises(TypeError, match="extrapolate"):
        curve.angular_velocity(1.0, extrapolate="yes")
    with pytest.raises(ValueError, match="frame"):
        curve.angular_velocity(1.0, frame="world")
    assert curve.angular_velocity([[0.5, 1.5]]).shape == (1, 2, 3)
    # geodesic extrapolation: the NumPy path, the same rates at the end
    end = curve.angular_velocity(5.0)
    np.testing.assert_allclose(curve.angular_velocity(5.5, extrapolate="geodesic"), end,
                               atol=1e-9)


def test_periodic_rates_from_the_compiled_pass():
    R = _rotations(7)
    R[-1] = R[0]
    t = np.arange(7.0)
    curve = manifit.make_interp_spline(SO(3), t, R, bc_type="periodic")
    s = np.array([0.25, 3.5, 6.25])
    np.testing.assert_allclose(curve.angular_velocity(s + 6.0), curve.angular_velocity(s),
                               rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("frame", ["body", "space"])
@pytest.mark.parametrize("method", ["variational", "blend"])
def test_parallel_rates_equal_serial(method, frame):
    """The rows function and its parallel driver (blocks of 512 times), called
    directly on the same arrays: the same bits."""
    curve = manifit.make_interp_spline(SO(3), np.arange(20.0), _rotations(20), method=method)
    s = np.linspace(-0.5, 19.5, 5001)
    k, tau = curve._locate(s, True)[1:]
    prep = kernels._prepared(curve)
    rows, par = prep.kernels(1, frame)
    serial, parallel = np.empty(3 * s.size), np.empty(3 * s.size)
    rows(prep.args, prep.loc[1], k, tau, serial, 0, k.size)
    err = np.empty((-(-k.size // 512), 3), dtype=np.int64)
    par(prep.args, prep.loc + (0,), np.empty(0), k, tau, parallel, err, 512, 3)
    np.testing.assert_array_equal(parallel, serial)
    np.testing.assert_array_equal(serial.reshape(-1, 3),
                                  curve.angular_velocity(s, frame, extrapolate=True))


def _constant(M, n=7):
    R = Rotation.from_rotvec([0.3, -1.2, 0.7]).as_matrix()
    y = np.broadcast_to(R, (n, 3, 3)).copy()
    if isinstance(M, SE3):
        return SE3.from_rotation_translation(y, np.broadcast_to([1.0, -2.0, 0.5], (n, 3)))
    return _data(M, y)


@pytest.mark.parametrize("kernels_on", [True, False], ids=["kernels", "numpy"])
@pytest.mark.parametrize("M", [SO(3), Quaternions(), SE3()], ids=["SO3", "Quaternions", "SE3"])
def test_constant_data_have_rates_of_exactly_zero(M, kernels_on):
    """Identical rotations (poses): angular and linear velocity 0.0, not rounding,
    for every method, interpolating and smoothing, inside and outside the domain."""
    t = np.linspace(0.0, 3.0, 7)
    s = np.linspace(-0.2, 3.2, 35)
    old = manifit.set_kernels(kernels_on)
    try:
        for method in FIT_METHODS:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                fits = [manifit.make_interp_spline(M, t, _constant(M), method=method),
                        manifit.make_smoothing_spline(M, t, _constant(M), lam=0.5, method=method)]
            for curve in fits:
                for frame in ("body", "space"):
                    w = curve.angular_velocity(s, frame, extrapolate=True)
                    assert np.all(w == 0.0), (method, frame, np.abs(w).max())
                if isinstance(M, SE3):
                    v = curve.translation(s, nu=1, extrapolate=True)
                    assert np.all(v == 0.0), (method, np.abs(v).max())
    finally:
        manifit.set_kernels(old)


@pytest.mark.parametrize("kernels_on", [True, False], ids=["kernels", "numpy"])
@pytest.mark.parametrize("M", [SO(3), Quaternions(), SE3()], ids=["SO3", "Quaternions", "SE3"])
def test_empty_batch_rates(M, kernels_on):
    """``y`` of shape ``(n, 0, *point_shape)``: rates of shape ``s.shape + (0, 3)``
    (SciPy accepts empty batches); the times are still checked."""
    y = np.zeros((5, 0) + tuple(M.point_shape))
    old = manifit.set_kernels(kernels_on)
    try:
        for method in ("variational", "blend"):
            curve = manifit.make_interp_spline(M, np.arange(5.0), y, method=method)
            s = np.array([[0.5, 1.5, 3.9]])
            for frame in ("body", "space"):
                assert curve.angular_velocity(s, frame).shape == (1, 3, 0, 3)
                assert curve.angular_acceleration(s, frame).shape == (1, 3, 0, 3)
            if isinstance(M, SE3):
                assert curve.translation(s, nu=1).shape == (1, 3, 0, 3)
            with pytest.raises(ValueError, match="domain"):
                curve.angular_velocity([9.0])
    finally:
        manifit.set_kernels(old)
