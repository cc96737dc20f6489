"""Batched SO(3) blend fits: the compact storage of the tangent controls as body
rotation vectors (kernels on), the quaternion lift behind it and the compiled
``SO(3).check_point``, each against the NumPy path (the reference)."""

import os
import tempfile
import warnings

import numpy as np
import pytest

import manifit
from manifit import kernels
from manifit.manifolds import SO, Sphere

pytestmark = pytest.mark.skipif(not kernels.kernels_enabled(),
                                reason="numba is not available (NumPy path only)")

TOL = 1e-13
M = SO(3)


def numpy_path(fn, *args, **kwargs):
    old = kernels.set_kernels(False)
    try:
        return fn(*args, **kwargs)
    finally:
        kernels.set_kernels(old)


def assert_agree(a, b, tol=TOL):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    assert np.all(np.isfinite(a))
    scale = max(1.0, float(np.max(np.abs(b)))) if b.size else 1.0
    assert float(np.max(np.abs(a - b), initial=0.0)) <= tol * scale


def walks(n, batch, rng, step=0.1):
    """(n, *batch, 3, 3): random walks of rotations."""
    from scipy.spatial.transform import Rotation

    size = int(np.prod(batch))
    cur = Rotation.random(size, random_state=int(rng.integers(1 << 30)))
    y = np.empty((n, size, 3, 3))
    for i in range(n):
        cur = cur * Rotation.from_rotvec(rng.normal(0.0, step, (size, 3)))
        y[i] = cur.as_matrix()
    return y.reshape((n,) + batch + (3, 3))


def fit(t, y, lam=0.1, **kw):
    return manifit.make_smoothing_spline(M, t, y, lam=lam, **{"method": "blend", **kw})


@pytest.mark.parametrize("n, batch, lam, tol", [(12, (7,), 0.1, 1e-15), (20, (3, 2), 0.0, 1e-15),
                                                (9, (), 0.3, 1e-15), (600, (), 0.1, 0.0),
                                                (1600, (2,), 2.0, 1e-15)])
def test_body_storage_agrees_with_the_numpy_path(n, batch, lam, tol):
    """Dense lifts (antisymmetric; beyond 512 data by quaternion pairs) and
    windowed ones (n > 1500): stored body vectors, the ambient arrays derived
    from them, values, velocities and control points."""
    rng = np.random.default_rng(1)
    y = walks(n, batch, rng)
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    c, ref = fit(t, y, lam, tol=tol), numpy_path(fit, t, y, lam, tol=tol)
    assert ref._left_body is None and ref._tv_body is None
    assert c._tv_body.shape == (n, 6) + batch + (3,)
    assert c._left_body.shape == c._right_body.shape == (n - 1, 4) + batch + (3,)
    assert "_left" not in c.__dict__ and "_tv" not in c.__dict__
    for key in ("_tv", "_left", "_right"):
        assert_agree(getattr(c, key), getattr(ref, key))
    assert np.array_equal(c.reference_index, ref.reference_index)
    s = np.linspace(t[0] - 0.3, t[-1] + 0.3, 41)
    assert_agree(c(s, extrapolate=True), ref(s, extrapolate=True))
    assert_agree(c(s, nu=1, extrapolate=True), numpy_path(ref, s, nu=1, extrapolate=True))
    for i in (0, n // 2, -1):
        assert_agree(c.control_points(i), numpy_path(ref.control_points, i))


def test_body_curve_on_the_numpy_path():
    """A curve fitted with the kernels, evaluated with them switched off (the
    NumPy formula on the body vectors), without materialising the 3 x 3 arrays."""
    rng = np.random.default_rng(2)
    y = walks(9, (5,), rng)
    t = np.arange(9.0)
    c = fit(t, y)
    s = np.linspace(0.0, 8.0, 33)
    plain, cp = numpy_path(c, s), numpy_path(c.control_points, 3)
    assert "_left" not in c.__dict__
    assert_agree(plain, c(s))
    assert_agree(cp, c.control_points(3))


def test_ambient_arrays_are_derived_once_read_only_and_exact():
    rng = np.random.default_rng(3)
    y = walks(8, (4,), rng)
    c = fit(np.arange(8.0), y)
    left = c._left
    assert c._left is left and not left.flags.writeable
    assert not c.tangent_vectors.flags.writeable and not c._tv_body.flags.writeable
    # d hat(w), row by row d_i x w: what SO(3).log returns for the same vector
    d = c._d[:-1, None]
    assert np.array_equal(left, np.cross(d, c._left_body[..., None, :]))
    # other manifolds and the NumPy path keep the ambient arrays
    S2 = Sphere(2)
    a = np.linspace(0.0, 1.0, 6)
    ys = np.stack([np.cos(a), np.sin(a), 0.3 * a], axis=-1)
    ys /= np.linalg.norm(ys, axis=-1, keepdims=True)
    cs = manifit.make_smoothing_spline(S2, np.arange(6.0), ys, lam=0.1, method="blend")
    assert cs._left_body is None and "_left" in cs.__dict__


def test_body_curve_files_keep_the_ambient_arrays():
    rng = np.random.default_rng(5)
    y = walks(7, (3,), rng)
    c = fit(np.arange(7.0), y)
    state = c._state()
    assert {"_tv_body", "_tv_valid", "_left_body", "_right_body"} <= set(state)
    assert "_left" not in c.__dict__                 # saving does not cache them
    for key in ("_tv", "_left", "_right"):
        assert np.array_equal(state[key], getattr(c, key))
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "c.npz")
        manifit.save(c, path)
        back = manifit.load(path)
    assert back._left_body is not None
    s = np.linspace(0.0, 6.0, 25)
    assert np.array_equal(back(s), c(s))
    assert np.array_equal(back.tangent_vectors, c.tangent_vectors)


def test_half_turns_in_the_antisymmetric_body_lift():
    """Relative rotations of exactly and nearly pi: both orders from the matrix
    path, as the NumPy code takes them."""
    from manifit.methods._lift import tangent_controls
    from manifit.methods.blended.blend import blend_rows

    rng = np.random.default_rng(6)
    y = walks(8, (3,), rng)
    y[3, 0] = y[2, 0] @ np.diag([1.0, -1.0, -1.0])        # exactly pi
    y[6, 1] = y[5, 1] @ np.diag([-1.0, -1.0, 1.0])
    from scipy.spatial.transform import Rotation
    y[4, 2] = y[1, 2] @ Rotation.from_rotvec([0.0, np.pi - 1e-9, 0.0]).as_matrix()
    t, w = np.arange(8.0), np.ones(8)
    rows, _ = blend_rows(7)
    refs = np.arange(8)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", manifit.ManifitWarning)
        body = tangent_controls(M, t, y, w, 0.1, y, rows, refs, 1e-15, body=True)
        want = numpy_path(tangent_controls, M, t, y, w, 0.1, y, rows, refs, 1e-15)
    assert body.shape == (8, 6, 3, 3)
    assert_agree(np.cross(y[:, None], body[..., None, :]), want)


def test_parallel_body_lift_equals_the_serial_one():
    from manifit.methods import _lift

    rng = np.random.default_rng(7)
    y = walks(20, (900,), rng)
    w = rng.normal(size=(20, 6, 20))
    lo = np.zeros(20, dtype=int)
    saved = kernels._STATE["threads"]
    try:
        manifit.set_kernels(threads=1)
        serial = _lift.lift_body(y, y, lo, w, 5e-9)
        manifit.set_kernels(threads=2)
        parallel = _lift.lift_body(y, y, lo, w, 5e-9)
    finally:
        kernels._STATE["threads"] = saved
    for a, b in zip(serial, parallel):
        assert np.array_equal(a, b)


def _points(rng):
    p = M.random_point(rng, size=40)
    p[1] += 0.9e-8 * np.eye(3)[0]                          # inside the tolerance
    p[2] += 1e-6                                           # outside
    p[3] = -p[3]                                           # det -1
    p[4, 1, 2] = np.nan
    p[5, 0, 0] = np.inf
    p[6] = 0.0
    p[7] = p[7] @ np.diag([1.0, 1.0, -1.0])
    return p


@pytest.mark.parametrize("atol", [1e-8, 1e-12, 0.5])
def test_compiled_check_point_agrees_with_numpy(atol):
    rng = np.random.default_rng(8)
    p = _points(rng)
    got = M.check_point(p, atol=atol)
    want = numpy_path(M.check_point, p, atol=atol)
    assert got.dtype == want.dtype and np.array_equal(got, want)
    assert np.array_equal(M.check_point(p.reshape(5, 8, 3, 3), atol=atol), want.reshape(5, 8))
    for i in range(8):
        one = M.check_point(p[i], atol=atol)
        assert type(one) is type(numpy_path(M.check_point, p[i], atol=atol))
        assert one == want[i]


def test_data_off_the_manifold_give_the_same_message():
    rng = np.random.default_rng(9)
    y = walks(6, (4,), rng)
    y[3, 2] *= 1.001
    t = np.arange(6.0)
    msgs = []
    for fn in (lambda: fit(t, y), lambda: numpy_path(fit, t, y)):
        with pytest.raises(ValueError, match=r"y\[3, 2\] does not") as exc:
            fn()
        msgs.append(str(exc.value))
    assert msgs[0] == msgs[1]


def test_kernel_evaluation_reads_the_body_vectors():
    """The evaluation kernel takes the body rotation vectors as they are stored:
    no 3 x 3 controls are materialised, and the values equal the NumPy path's."""
    rng = np.random.default_rng(11)
    t = np.arange(15.0)
    y = walks(15, (4,), rng)
    curve = fit(t, y)
    s = np.linspace(0.0, 14.0, 301)
    got = curve(s)
    assert "_left" not in curve.__dict__ and "_right" not in curve.__dict__
    assert_agree(got, numpy_path(curve, s))
    assert_agree(got, numpy_path(fit, t, y)(s))


def test_curve_files_round_trip_the_body_vectors_bit_for_bit():
    from manifit.apps.io import CurveFileError

    rng = np.random.default_rng(12)
    t = np.arange(9.0)
    curve = fit(t, walks(9, (3,), rng))
    s = np.linspace(0.0, 8.0, 97)
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "c.npz")
        manifit.save(curve, path)
        back = manifit.load(path)
        assert back._left_body is not None and not back._left_body.flags.writeable
        assert np.array_equal(back(s), curve(s))
        assert np.array_equal(numpy_path(back, s), numpy_path(curve, s))
        assert np.array_equal(back.tangent_vectors, curve.tangent_vectors)
        # a partial compact storage is refused, naming what is missing
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files if k != "state/_right_body"}
        np.savez(path, **arrays)
        with pytest.raises(CurveFileError, match="state/_right_body"):
            manifit.load(path)
