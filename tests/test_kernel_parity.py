"""The compiled kernels equal the NumPy path (``manifit.set_kernels(False)``):
values, velocities and accelerations, inside the domain and (extrapolate=True)
outside it, float32 data included, to 1e-12 of the natural scale of each
order; near and at the cut locus the cases of the reliability report, judged
against the truth in 50-digit arithmetic (tests/_mpref.py).

The scales: points are unit vectors (or rotation matrices), so values are
compared absolutely; a velocity against ``max |B'| + 1 / h`` and an acceleration
against ``max |B''| + max |B'|^2 + 1 / h^2`` (``h`` the shortest knot spacing:
both paths round the points of a segment to ``eps``, which moves its velocity
by ``eps / h``).
"""

import warnings
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import manifit
from manifit import kernels
from manifit.manifolds import SE3, SO, Hyperbolic, Quaternions, Sphere

import _mpref

pytestmark = pytest.mark.skipif(not kernels.kernels_enabled(),
                                reason="numba is not available (NumPy path only)")

EPS = np.finfo(float).eps
MANIFOLDS = [Sphere(2), Sphere(3), SO(3), Quaternions()]
METHODS = ["blend", "unrolled", "tangent", "bezier", "bezier-midpoint", "bl1", "bl2"]


def _numpy(fn, *args, **kw):
    old = manifit.set_kernels(False)
    try:
        return fn(*args, **kw)
    finally:
        manifit.set_kernels(old)


def _fit(M, t, y, lam, method):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", manifit.ManifitWarning)
        return manifit.make_smoothing_spline(M, t, y, lam=lam, method=method)


def _scales(curve, vel, acc):
    """The scales of the three orders (see the module)."""
    m = len(vel)
    v = np.abs(vel.reshape(m, -1)).max()
    inv = 1.0 / curve._h.min()
    return 1.0, v + inv, np.abs(acc.reshape(m, -1)).max() + v * v + inv * inv


def _parity(curve, s, tol=1e-12):
    """The kernels against the NumPy path at times `s` (extrapolate=True): the
    largest error of each order relative to its scale."""
    got = [curve(s, nu, extrapolate=True) for nu in (0, 1, 2)]
    want = [_numpy(curve, s, nu, extrapolate=True) for nu in (0, 1, 2)]
    for g, w in zip(got, want):
        assert g.shape == w.shape and np.isfinite(g).all()
    scale = _scales(curve, want[1], want[2])
    return [float(np.abs(g - w).max() / sc) for g, w, sc in zip(got, want, scale)]


def _truth_errors(curve, s):
    """The errors of both paths against the 50-digit truth at the times `s`
    (extrapolate=True), each order relative to its scale: ``[(kernels,
    numpy)] * 3``."""
    truth = [_mpref.reference(curve, s, nu) for nu in (0, 1, 2)]
    scale = _scales(curve, truth[1], truth[2])
    out = []
    for nu, (tr, sc) in enumerate(zip(truth, scale)):
        got = curve(s, nu, extrapolate=True)
        want = _numpy(curve, s, nu, extrapolate=True)
        out.append((float(np.abs(got - tr).max() / sc), float(np.abs(want - tr).max() / sc)))
    return out


def _random_curve(seed):
    """A fit of random data: a manifold with kernels, a method, 2..8 segments, a
    batch, geodesic steps from 0.01 to 1 rad, knot spacings over six decades and
    offsets up to Unix times, lam from 0 to 1e6 (relative), float32 or float64;
    and times inside the domain and up to 0.3 of a segment beyond its ends."""
    rng = np.random.default_rng(seed)
    M = MANIFOLDS[rng.integers(len(MANIFOLDS))]
    method = METHODS[rng.integers(len(METHODS))]
    n = int(rng.integers(2, 9))
    batch = ((), (2,), (2, 1))[rng.integers(3)]
    step = 10.0 ** rng.uniform(-2, 0)
    y = [M.random_point(rng, size=batch or None)]
    for _ in range(n):
        v = M.random_tangent(y[-1], rng)
        nv = np.sqrt(np.maximum(np.asarray(M.inner(y[-1], v, v)), 1e-300))
        y.append(M.exp(y[-1], v * (step * rng.uniform(0.5, 1.0) /
                                   nv.reshape(nv.shape + (1,) * M.point_ndim))))
    scale = 10.0 ** rng.uniform(-3, 3)
    t = rng.choice([0.0, 1e3, 1.7e9]) + np.cumsum(rng.uniform(0.1, 2.0, n + 1)) * scale
    lam = (0.0, 1e-3, 1.0, 1e6)[rng.integers(4)] * (t[-1] - t[0]) ** 3
    dtype = np.float32 if rng.random() < 0.2 else np.float64
    curve = _fit(M, t, np.array(y).astype(dtype), lam, method)
    h0, h1 = t[1] - t[0], t[-1] - t[-2]
    s = np.concatenate([rng.uniform(t[0] - 0.3 * h0, t[-1] + 0.3 * h1, 40), t])
    return curve, s


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_kernels_equal_the_numpy_path(seed):
    curve, s = _random_curve(seed)
    errs = _parity(curve, s)
    assert max(errs) <= 1e-12, (curve, errs)


@pytest.mark.slow
@settings(max_examples=1000, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_kernels_equal_the_numpy_path_long(seed):
    curve, s = _random_curve(seed)
    errs = _parity(curve, s)
    assert max(errs) <= 1e-12, (curve, errs)


def test_the_comparison_can_fail():
    """A kernel whose tangent controls are 1e-11 off is caught."""
    rng = np.random.default_rng(1)
    curve = _fit(Sphere(2), np.arange(5.0), _walk(Sphere(2), rng, 4, 0.5), 0.1, "blend")
    s = np.linspace(0.0, 4.0, 41)
    assert max(_parity(curve, s)) <= 1e-12
    prep = kernels._prepared(curve)
    left = prep.args[2].copy()
    left[0] += 1e-11
    prep.args = prep.args[:2] + (left,) + prep.args[3:]
    assert max(_parity(curve, s)) > 1e-12


# ----------------------------------------------------------- the cut locus
def _great_circle(gap, n=4, dt=1.0):
    """`n` points on the equator of S^2, consecutive ones ``pi - gap`` apart."""
    a = np.arange(n) * (np.pi - gap)
    return np.arange(n) * dt, np.stack([np.cos(a), np.sin(a), 0.0 * a], axis=-1)


def _antipodality(curve, s):
    """``pi - d(L, R)`` of the blend's two ends at the times `s`."""
    M = curve.manifold
    _, k, tau = curve._locate(s, True)
    left, right = curve._tangents(k, tau)
    return np.pi - M.dist(M.exp(curve._d[k], left), M.exp(curve._d[k + 1], right))


@pytest.mark.parametrize("gap", [1e-3, 1e-9])
@pytest.mark.parametrize("method", ["blend", "unrolled"])
def test_blend_near_antipodal_data(gap, method):
    """Consecutive data pi - 1e-3 and pi - 1e-9 apart, lam = 1e6 (the report's
    case: velocities 0.0124 and 2.0e3 off with the earlier kernels).  The
    kernels equal the NumPy path to 1e-12 wherever the blend's two ends are
    not antipodal; on the middle segment of the blend they are (to 1e-6 rad
    and closer): there the geodesic between them is ill-conditioned (a change
    of eps in an end moves it by ``eps / (pi - d)``), and both paths are as
    close to the 50-digit truth as that allows."""
    t, y = _great_circle(gap)
    curve = _fit(Sphere(2), t, y, 1e6, method)
    s = np.linspace(-0.3, 3.3, 73)
    anti = _antipodality(curve, s)
    good = anti > 1e-2
    assert good.sum() >= 40
    assert max(_parity(curve, s[good])) <= 1e-12
    if method == "unrolled":
        assert good.all()
        return
    bad = s[~good][::6]
    cond = 1.0 / _antipodality(curve, bad)
    for nu, power in ((0, 1), (1, 2)):
        truth = _mpref.reference(curve, bad, nu)
        for out in (curve(bad, nu, extrapolate=True),
                    _numpy(curve, bad, nu, extrapolate=True)):
            err = np.abs(out - truth).max(axis=-1) / np.abs(truth).max()
            assert (err <= 1e-12 + 64 * EPS * cond ** power).all(), (nu, err, cond)


def test_blend_at_small_spacing():
    """The report's blend at lam = 1 with 0.01 s spacing (1.24 off before):
    the kernels equal the NumPy path, and the 50-digit truth at the knots' midpoints."""
    t, y = _great_circle(1e-3, n=5, dt=0.01)
    for method in ("blend", "unrolled"):
        curve = _fit(Sphere(2), t, y, 1.0, method)
        s = np.linspace(-0.003, 0.043, 47)
        good = _antipodality(curve, s) > 1e-2
        assert max(_parity(curve, s[good])) <= 1e-12
        mid = 0.5 * (t[1:] + t[:-1])
        mid = mid[_antipodality(curve, mid) > 1e-2]
        assert max(max(e) for e in _truth_errors(curve, mid)) <= 1e-12, method


def _central_velocity(curve, s, d):
    """The fourth-order central difference of the positions at the times `s`
    (step `d`)."""
    f = [curve(s + j * d) for j in (-2, -1, 1, 2)]
    return (f[0] - 8.0 * f[1] + 8.0 * f[2] - f[3]) / (12.0 * d)


@pytest.mark.parametrize("lam, dt", [(1e6, 1.0), (1.0, 0.01)], ids=["lam1e6", "lam1-dt0.01"])
@pytest.mark.parametrize("gap", [1e-3, 1e-9])
@pytest.mark.parametrize("method", METHODS)
def test_great_circle_near_antipodal(method, gap, lam, dt):
    """The report's great-circle data, consecutive points pi - 1e-3 and pi - 1e-9
    apart, at lam = 1e6 and at lam = 1 with 0.01 s spacing, every method with a
    kernel (velocities 0.0124 and 2.0e3 off with the earlier kernels, 2e-6
    on bl2, 4e-9 on the Bezier methods): values, velocities and accelerations of
    the kernels equal the NumPy path to 1e-12 inside and beyond the domain
    (the blend where its two ends are antipodal aside: see
    test_blend_near_antipodal_data), and the velocities of both paths equal the
    central difference of the positions (to 1e-9 of the speed: the difference's
    own accuracy is about 1e-12; the positions themselves carry the log's
    conditioning, about eps / gap, so 1e-8 at the 1e-9 gap) away from the knots."""
    t, y = _great_circle(gap, n=4 if dt == 1.0 else 5, dt=dt)
    curve = _fit(Sphere(2), t, y, lam, method)
    s = np.linspace(t[0] - 0.3 * dt, t[-1] + 0.3 * dt, 73)
    good = _antipodality(curve, s) > 1e-2 if method == "blend" else np.ones(s.shape, bool)
    assert good.sum() >= 40
    assert max(_parity(curve, s[good])) <= 1e-12
    inner = s[good & (s > t[0]) & (s < t[-1])]
    inner = inner[np.abs(inner[:, None] - t[None, :]).min(axis=1) > 0.01 * dt]
    fd = _central_velocity(curve, inner, 1e-3 * dt)
    speed = np.abs(fd).max()
    tol = max(1e-9, 1e-17 / gap)
    for v in (curve(inner, 1), _numpy(curve, inner, 1)):
        assert np.abs(v - fd).max() <= tol * speed


def test_bl1_extrapolation_one_ulp_from_the_cut_locus():
    """bl1 with consecutive data pi - 1 ulp apart (extrapolated positions 1.43
    apart before): inside and beyond the ends, the kernels equal the NumPy path
    and both the 50-digit truth."""
    step = np.nextafter(np.pi, 0.0)
    for n in (3, 4, 5):
        a = np.arange(n) * step
        y = np.stack([np.cos(a), np.sin(a), 0.0 * a], axis=-1)
        curve = _fit(Sphere(2), np.arange(float(n)), y, 1.0, "bl1")
        s = np.linspace(-0.3, n - 0.7, 4 * n + 1)
        assert max(_parity(curve, s)) <= 1e-12
        assert max(_truth_errors(curve, s[::3])[0]) <= 1e-12


def test_antipodal_data_exactly():
    """Data exactly antipodal (the deterministic choice of ``Sphere.log``): the
    kernels take the same choice."""
    y = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [0, -1.0, 0]])
    t = np.arange(4.0)
    for method in METHODS:
        curve = _fit(Sphere(2), t, y, 0.1, method)
        s = np.linspace(-0.3, 3.3, 37)
        assert max(_parity(curve, s)) <= 1e-12, method


# ------------------------------------------------------ ordinary data, exact
def _walk(M, rng, n, step):
    pts = [M.random_point(rng)]
    for _ in range(n):
        v = M.random_tangent(pts[-1], rng)
        pts.append(M.exp(pts[-1], v * (step / M.norm(pts[-1], v))))
    return np.array(pts)


@pytest.mark.parametrize("M", [Sphere(2), SO(3), Quaternions(), Sphere(3), SE3(), Hyperbolic(2)],
                         ids=repr)
@pytest.mark.parametrize("method", ["tangent", "blend", "bezier", "bl1", "bl2"])
def test_derivatives_equal_the_truth(M, method):
    """Values, velocities and exact accelerations (the acceleration of the
    report's Sphere(2) "tangent" case was 3.4e-7 off when extrapolated), inside
    and outside the domain, both paths against the 50-digit truth (SE(3) and
    the hyperboloid have no kernels: the NumPy path)."""
    rng = np.random.default_rng(zlib.crc32(f"{M!r} {method}".encode()))  # not hash(): salted
    y = _walk(M, rng, 4, 0.6)
    t = np.cumsum(rng.uniform(0.5, 1.5, 5))
    curve = _fit(M, t, y, 0.05, method)
    s = np.array([t[0] - 0.3, t[0] + 0.2, 0.5 * (t[1] + t[2]), t[-1] - 0.1, t[-1] + 0.25])
    errs = _truth_errors(curve, s)
    assert max(max(e) for e in errs) <= 1e-12, errs


@pytest.mark.parametrize("M", [SO(3), Sphere(2)], ids=repr)
@pytest.mark.parametrize("method", ["blend", "bezier", "bl1"])
def test_float32_data(M, method):
    """float32 data (1.3e-6 apart before, inside the domain): both paths fit the
    data projected onto the manifold in float64, and agree to 1e-12."""
    rng = np.random.default_rng(3)
    y = _walk(M, rng, 6, 0.4).astype(np.float32)
    t = np.arange(7.0, dtype=np.float32)
    curve = _fit(M, t, y, 0.1, method)
    s = np.linspace(-0.3, 6.3, 67)
    assert max(_parity(curve, s)) <= 1e-12
    ref = _fit(M, t.astype(float), M.projection(y.astype(float)), 0.1, method)
    assert np.abs(curve(s, extrapolate=True) - ref(s, extrapolate=True)).max() <= 1e-15
