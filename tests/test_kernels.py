"""The compiled kernels against the NumPy path (the reference): manifold maps and
curve evaluation, hard samples (angles of 1e-9, near pi, antipodal points),
batches, float32 input, the switch, exact-type dispatch and thread safety."""

import os
import subprocess
import sys
import threading

import numpy as np
import pytest

import manifit
from manifit import kernels
from manifit.manifolds import SE3, SO, Quaternions, Sphere

pytestmark = pytest.mark.skipif(not kernels.kernels_enabled(),
                                reason="numba is not available (NumPy path only)")

# Agreement with the NumPy path: 1e-13 relative to the size of the values (unit
# points); an absolute floor of 1e-13 where a value is near zero (the log of
# nearby points is computed from differences of O(1) entries in both paths).
TOL = 1e-13


def numpy_path(fn, *args, **kwargs):
    old = kernels.set_kernels(False)
    try:
        return fn(*args, **kwargs)
    finally:
        kernels.set_kernels(old)


def assert_agree(a, b, tol=TOL):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape and a.dtype == b.dtype
    assert np.all(np.isfinite(a))
    scale = max(1.0, float(np.max(np.abs(b)))) if b.size else 1.0
    err = float(np.max(np.abs(a - b))) if b.size else 0.0
    assert err <= tol * scale, err


def _rotation(axis, angle):
    from scipy.spatial.transform import Rotation

    axis = np.asarray(axis, dtype=float)
    return Rotation.from_rotvec(axis / np.linalg.norm(axis) * angle).as_matrix()


def samples(M, rng, size=40, hard=True):
    """(p, v, q): random points and tangent vectors, with hard cases mixed in."""
    p = M.random_point(rng, size=size)
    v = M.random_tangent(p, rng)
    v = v / np.maximum(M.norm(p, v), 1e-300).reshape((size,) + (1,) * M.point_ndim)
    radius = float(np.max(M.injectivity_radius(p[:1])))
    scales = np.ones(size) if not hard else np.concatenate([[0.0, 1e-9, 1e-7, 1e-3, 1.0], rng.uniform(0, radius, size - 10),
                             radius * (1 - np.array([1e-9, 1e-12, 1e-6])), [radius, radius]])
    v = v * scales.reshape((size,) + (1,) * M.point_ndim)
    if not hard:
        v = v * rng.uniform(0, 0.9 * radius, (size,) + (1,) * M.point_ndim)
    q = numpy_path(M.exp, p, v)
    if not hard:
        return p, v, q
    if isinstance(M, Sphere):
        q[-1] = -p[-1]                       # antipodal (the cut locus)
        q[-2] = -p[-2] + 1e-17
    if isinstance(M, Quaternions):
        q[-1] = -q[-1]                       # the other representative
    if isinstance(M, SO):
        q[-1] = p[-1] @ _rotation([1.0, 2.0, 3.0], np.pi)   # angle exactly pi
    return p, v, q


MANIFOLDS = [Sphere(2), Sphere(4), SO(3), Quaternions(), SE3()]


@pytest.mark.parametrize("M", MANIFOLDS, ids=repr)
@pytest.mark.parametrize("op", ["exp", "log", "dist"])
def test_manifold_maps_agree_with_numpy(M, op):
    rng = np.random.default_rng(0)
    p, v, q = samples(M, rng)
    arg = v if op == "exp" else q
    assert kernels.kind(M) is not None
    got, want = getattr(M, op)(p, arg), numpy_path(getattr(M, op), p, arg)
    if op != "log":
        assert_agree(got, want)
        return
    # Near the cut locus the direction of the log is ill-conditioned (condition
    # number r / (r - theta)): both paths are held to that bound there.
    r = M.injectivity_radius(p)
    theta = numpy_path(M.dist, p, q)
    cond = r / np.maximum(r - theta, 1e-300)
    err = np.max(np.abs(got - want).reshape(len(p), -1), axis=1)
    assert np.all(np.isfinite(got))
    assert np.all(err <= TOL * np.maximum(1.0, r) + 8 * np.finfo(float).eps * cond), err


@pytest.mark.parametrize("M", MANIFOLDS, ids=repr)
def test_manifold_maps_broadcast_and_float32(M):
    rng = np.random.default_rng(1)
    p, v, q = samples(M, rng, 24, hard=False)
    nd = M.point_ndim
    pb = p.reshape((2, 3, 4) + p.shape[1:])
    qb = q.reshape((2, 3, 4) + q.shape[1:])
    for a, b in [(pb, qb), (pb[:, :1], qb), (pb[0, 0, 0], qb), (pb, qb[1, 2, 3])]:
        assert_agree(M.log(a, b), numpy_path(M.log, a, b))
        assert_agree(M.dist(a, b), numpy_path(M.dist, a, b))
    vb = v.reshape(pb.shape)
    assert_agree(M.exp(pb, vb), numpy_path(M.exp, pb, vb))
    p32, q32 = p.astype(np.float32), q.astype(np.float32)
    out = M.log(p32, q32)
    assert out.dtype == np.float64
    assert_agree(out, numpy_path(M.log, p32, q32))
    # one point: shapes as the NumPy path gives them
    assert_agree(M.dist(p[0], q[0]), numpy_path(M.dist, p[0], q[0]))
    assert M.exp(p[0], v[0]).shape == p.shape[1:] and nd >= 1


def test_exact_type_dispatch():
    class MySphere(Sphere):
        pass

    assert kernels.kind(Sphere(2)) == "sphere"
    assert kernels.kind(MySphere(2)) is None
    assert kernels.kind(SO(4)) is None and kernels.kind(SO(3)) == "so3"
    counted = manifit.CountingManifold(SO(3))
    assert kernels.kind(counted) is None
    rng = np.random.default_rng(2)
    y = SO(3).random_point(rng, size=6)
    c = manifit.make_interp_spline(counted, np.arange(6.0), y, method="blend")
    counted.reset()
    c(np.linspace(0, 5, 11))
    assert counted.counts == {"exp": 33, "log": 11}     # 3 exp + 1 log per time


def test_switch():
    assert kernels.kind(Sphere(2)) == "sphere"
    old = manifit.set_kernels(False)
    try:
        assert kernels.kind(Sphere(2)) is None and not kernels.kernels_enabled()
    finally:
        manifit.set_kernels(old)
    with pytest.raises(TypeError, match="`enabled` must be a bool"):
        manifit.set_kernels("no")
    with pytest.raises(ValueError, match="`threads` must be a positive integer"):
        manifit.set_kernels(threads=0)


def test_environment_switch_and_lazy_import():
    code = ("import sys, manifit; from manifit import kernels; "
            "print('numba' in sys.modules, kernels.kernels_enabled())")
    env = dict(os.environ, MANIFIT_KERNELS="0")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         check=True).stdout.split()
    assert out == ["False", "False"]
    env["MANIFIT_KERNELS"] = "1"
    out = subprocess.run([sys.executable, "-c", code.replace(
        ", kernels.kernels_enabled()", ", 'scipy.optimize' in sys.modules")],
                         capture_output=True, text=True, env=env, check=True).stdout.split()
    assert out == ["False", "False"]  # nothing imported (nor compiled) at `import manifit`


def test_first_fit_imports_no_scipy_spatial():
    # scipy.spatial (about 0.5 s to import) is needed only for scipy Rotation data,
    # which exist only once the user has imported it
    code = ("import sys, numpy as np, manifit; from manifit.manifolds import SO; "
            "R = SO(3).random_point(0, size=4); "
            "c = manifit.make_interp_spline(SO(3), np.arange(4.0), R); "
            "print('scipy.spatial' in sys.modules, float(np.abs(c(np.arange(4.0)) - R).max()))")
    env = dict(os.environ, MANIFIT_KERNELS="0")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         check=True).stdout.split()
    assert out[0] == "False" and float(out[1]) < 1e-12
    from scipy.spatial.transform import Rotation

    r = Rotation.from_rotvec(0.3 * np.arange(12.0).reshape(4, 3) / 11)
    c = manifit.make_interp_spline(SO(3), np.arange(4.0), r)
    np.testing.assert_allclose(c(np.arange(4.0)), r.as_matrix(), atol=1e-12)


def _path(M, n, rng, step):
    y = [M.random_point(rng)]
    for _ in range(n - 1):
        y.append(numpy_path(M.exp, y[-1], M.random_tangent(y[-1], rng, step)))
    return np.array(y)


METHODS = ["blend", "unrolled", "tangent", "bezier", "bezier-midpoint", "bl1", "bl2"]


@pytest.mark.parametrize("M", [Sphere(2), Sphere(3), SO(3), Quaternions()], ids=repr)
@pytest.mark.parametrize("method", METHODS)
def test_curve_evaluation_agrees_with_numpy(M, method):
    rng = np.random.default_rng(3)
    n = 12
    y = np.stack([_path(M, n, rng, 0.25), _path(M, n, rng, 0.25)], axis=1)   # batch of 2
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    c = manifit.make_smoothing_spline(M, t, y, lam=0.05, method=method)
    s = np.concatenate([np.linspace(t[0] - 1.0, t[-1] + 1.0, 301), t])
    a = c(s, extrapolate=True)
    assert kernels._PREPARED.get(c) is not None          # the kernel ran
    assert_agree(a, numpy_path(c, s, extrapolate=True))
    assert_agree(c(s[:40], nu=1, extrapolate=True),
                 numpy_path(c, s[:40], nu=1, extrapolate=True), 1e-9)


def test_blend_extrapolation_continues_the_tangent_cubic():
    """Beyond the last knot the blend weight stays 1 (w = smoothstep(clip(tau))):
    the curve is exp at d_n of the right-hand tangent cubic, in both paths."""
    from manifit.engine import bezier_eval

    rng = np.random.default_rng(4)
    M = SO(3)
    y = _path(M, 8, rng, 0.3)
    c = manifit.make_smoothing_spline(M, np.arange(8.0), y, lam=0.1, method="blend")
    s = np.array([7.2, 7.9, 8.5])
    k = np.full(3, 6)
    want = numpy_path(M.exp, y[7], bezier_eval(c._right, k, s - 6.0))
    np.testing.assert_allclose(c(s, extrapolate=True), want, atol=1e-12)
    np.testing.assert_allclose(numpy_path(c, s, extrapolate=True), want, atol=1e-12)


@pytest.mark.parametrize("M", [Sphere(2), SO(3)], ids=repr)
def test_threads_give_the_serial_result(M):
    rng = np.random.default_rng(5)
    y = _path(M, 20, rng, 0.3)
    curves = [manifit.make_smoothing_spline(M, np.arange(20.0), y, lam=0.1, method=m)
              for m in ("blend", "bezier", "tangent")]
    s = np.linspace(0, 19, 70001)           # large enough for the parallel kernel
    want = [c(s) for c in curves]
    got, errors = {}, []

    def work(i):
        try:
            got[i] = [c(s) for c in curves]
        except Exception as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(8)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert not errors
    for i in range(8):
        for a, b in zip(got[i], want):
            assert np.array_equal(a, b)


def test_parallel_and_serial_agree_bit_for_bit():
    rng = np.random.default_rng(6)
    y = _path(SO(3), 30, rng, 0.3)
    c = manifit.make_smoothing_spline(SO(3), np.arange(30.0), y, lam=0.1)
    s = np.linspace(0, 29, 100001)
    kernels.set_kernels(threads=1)
    try:
        serial = c(s)
    finally:
        kernels._STATE["threads"] = None
    assert np.array_equal(c(s), serial)


@pytest.mark.parametrize("gap", [None, 1e-9])
def test_engine_recurrences_equal_the_python_loops_bit_for_bit(gap):
    """The compiled block factorisation and selected inverse of the saddle-point
    matrix are the Python recurrences, compiled: equal bit for bit."""
    from manifit.engine._blocks import block_factor, selected_inverse

    rng = np.random.default_rng(11)
    t = np.sort(rng.uniform(0, 50, 400))
    if gap is not None:
        t[200] = t[199] + gap
    h, w = np.diff(t), rng.uniform(0.5, 2, len(t))
    got = [selected_inverse(*block_factor(h, w, a)) for a in (1e-6, 0.3, 1e6)]
    old = manifit.set_kernels(False)
    try:
        ref = [selected_inverse(*block_factor(h, w, a)) for a in (1e-6, 0.3, 1e6)]
    finally:
        manifit.set_kernels(old)
    for (s, so), (rs, rso) in zip(got, ref):
        assert np.array_equal(s, rs) and np.array_equal(so, rso)


# ------------------------------------------------------------- the fused lift
LIFT_MANIFOLDS = [Sphere(2), Sphere(4), SO(3), Quaternions()]


def _batch_path(M, n, batch, rng, step):
    """(n, *batch, *point_shape): independent random paths."""
    size = int(np.prod(batch))
    y = np.stack([_path(M, n, rng, step) for _ in range(size)], axis=1)
    return y.reshape((n,) + batch + tuple(M.point_shape))


@pytest.mark.parametrize("M", LIFT_MANIFOLDS, ids=repr)
@pytest.mark.parametrize("n, lam, batch", [(1600, 0.0, ()), (1600, 2.0, (2,)),
                                           (40, 0.1, ()), (25, 0.5, (3, 2))])
def test_fused_lift_agrees_with_numpy(M, n, lam, batch):
    """Windowed (n > 1500) and dense (few data) lifts: the fused kernel against
    the NumPy blocks of logarithms times weights."""
    from manifit.methods._lift import pair_controls

    rng = np.random.default_rng(21)
    y = _batch_path(M, n, batch, rng, 0.05)
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    w = np.ones(n)
    got = pair_controls(M, t, y, w, lam, 1e-15)
    want = numpy_path(pair_controls, M, t, y, w, lam, 1e-15)
    assert got.shape == want.shape == (n, 2) + batch + tuple(M.point_shape)
    assert_agree(got, want)


def test_windowed_rows_agree_with_numpy():
    """Compiled weight rows and reference blocks against the NumPy windows."""
    from manifit.engine import SplineFactor, reference_blocks

    rng = np.random.default_rng(22)
    t = np.cumsum(rng.uniform(0.2, 2.0, 3000))
    for lam in (0.0, 0.3, 50.0):
        ww = SplineFactor(t, rng.uniform(0.5, 2.0, 3000), lam).windowed(1e-15)
        rows = 2 * np.arange(0, 3000, 7)[:, None] - 2 + np.arange(6)
        rows = np.where((rows >= 0) & (rows < 6000), rows, -1)
        got = [ww.rows(np.arange(6000)), reference_blocks(ww, rows)]
        want = numpy_path(lambda: [ww.rows(np.arange(6000)), reference_blocks(ww, rows)])
        for (lo, band), (lo_r, band_r) in zip(got, want):
            assert np.array_equal(lo, lo_r)
            assert_agree(band, band_r)


@pytest.mark.parametrize("M", [Sphere(2), SO(3), Quaternions()], ids=repr)
@pytest.mark.parametrize("n", [12, 1600])
def test_fused_lift_keeps_the_cut_locus_and_branch_warnings(M, n):
    """Data turning by nearly the injectivity radius per step: the same warnings,
    with the same messages, as the NumPy path (dense and windowed lifts)."""
    import warnings

    rng = np.random.default_rng(23)
    p = M.random_point(rng)
    v = M.random_tangent(p, rng)
    v = v / M.norm(p, v)
    radius = float(M.injectivity_radius(p))
    k = np.arange(n, dtype=float).reshape((n,) + (1,) * M.point_ndim)
    y = numpy_path(M.exp, p, (0.9995 * radius * (k % 3 == 1) + 1e-5 * k) * v)
    t = np.arange(float(n))

    def fit():
        with warnings.catch_warnings(record=True) as rec:
            warnings.simplefilter("always")
            c = manifit.make_smoothing_spline(M, t, y, lam=0.0, method="blend")
        return c(t[:5] + 0.5), sorted((type(r.message).__name__, str(r.message)) for r in rec)

    got, want = fit(), numpy_path(fit)
    assert got[1] == want[1]
    assert any(name == "CutLocusWarning" for name, _ in got[1])
    assert_agree(got[0], want[0], 1e-10)


def test_fused_so3_lift_at_an_angle_of_exactly_pi():
    """The antisymmetric dense SO(3) lift computes both logarithms where the
    relative rotation is a half turn (the canonical sign does not flip there)."""
    import warnings

    from manifit.methods._lift import pair_controls

    rng = np.random.default_rng(24)
    y = _path(SO(3), 8, rng, 0.1)
    y[3] = y[2] @ np.diag([1.0, -1.0, -1.0])       # exactly pi from y[2]
    y[6] = y[5] @ np.diag([-1.0, -1.0, 1.0])
    t, w = np.arange(8.0), np.ones(8)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", manifit.ManifitWarning)
        got = pair_controls(SO(3), t, y, w, 0.1, 1e-15)
        want = numpy_path(pair_controls, SO(3), t, y, w, 0.1, 1e-15)
    assert_agree(got, want)


def test_bezier_controls_from_rows_equal_the_numpy_junctions_bit_for_bit():
    from manifit.engine._bezier import controls_from_rows

    rng = np.random.default_rng(25)
    t = np.cumsum(rng.uniform(0.1, 2.0, 50))
    tv = rng.standard_normal((50, 6, 2, 3))
    k = np.arange(49)
    for r4 in (tv[:49, 2:6], tv[1:, 0:4], tv[1:, 0:4, 1]):
        got = controls_from_rows(t, r4, k)
        assert np.array_equal(got, numpy_path(controls_from_rows, t, r4, k))


def test_parallel_windowed_rows_equal_the_serial_rows_bit_for_bit():
    from manifit.engine import SplineFactor

    t = np.cumsum(np.random.default_rng(26).uniform(0.5, 1.5, 20000))
    ww = SplineFactor(t, np.ones(len(t)), 0.5).windowed(1e-15)
    rows = np.arange(2 * len(t))
    lo, band = ww.rows(rows)                     # parallel (large enough)
    kernels.set_kernels(threads=1)
    try:
        lo1, band1 = ww.rows(rows)
    finally:
        kernels._STATE["threads"] = None
    assert np.array_equal(lo, lo1) and np.array_equal(band, band1)
    lo2, band2 = numpy_path(ww.rows, rows)       # windows doubled for some rows
    assert np.array_equal(lo, lo2)
    assert_agree(band, band2)
