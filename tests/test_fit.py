"""The fitting methods against the paper's stated properties and closed forms."""

import warnings

import numpy as np
import pytest
from scipy.interpolate import make_smoothing_spline as scipy_spline

import manifit
from _util import (ALL_METHODS, C1_METHODS, MANIFOLDS_CURVED, SCIPY_EQUAL, noisy_geodesic,
                   one_sided_velocities, rotation_about, uneven_times)
from manifit.manifolds import SO, Euclidean, Sphere


# ------------------------------------------------------------------ Euclidean reduction
@pytest.mark.parametrize("method", SCIPY_EQUAL)
@pytest.mark.parametrize("seed", range(3))
def test_euclidean_reduction_equals_scipy(method, seed):
    rng = np.random.default_rng(seed)
    n, m = rng.integers(5, 25), rng.integers(1, 4)
    t = uneven_times(rng, n)
    y = rng.standard_normal((n, m))
    w = rng.uniform(0.5, 2.0, n)
    s = np.linspace(t[0], t[-1], 501)
    for lam in (1e-3, 0.1, 2.0):
        c = manifit.make_smoothing_spline(Euclidean(m), t, y, w, lam=lam, method=method)
        ref = scipy_spline(t, y, w, lam)
        scale = np.abs(ref(s)).max()
        np.testing.assert_allclose(c(s), ref(s), rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(c(s, nu=1), ref(s, 1), rtol=0,
                                   atol=1e-8 * np.abs(ref(s, 1)).max())


@pytest.mark.parametrize("method", ["bl1", "bl2"])
def test_bezier_like_curves_are_not_the_euclidean_spline(method):
    """Remark 6.17 and Section 7.2: BL-I and BL-II differ from the natural spline,
    but agree with it at the knots and half-knots (w(0.5) = 0.5)."""
    rng = np.random.default_rng(0)
    t = np.arange(6.0)
    y = rng.standard_normal((6, 2))
    c = manifit.make_smoothing_spline(Euclidean(2), t, y, lam=0.01, method=method)
    ref = scipy_spline(t, y, lam=0.01)
    s = np.linspace(0, 5, 401)
    assert np.abs(c(s) - ref(s)).max() > 1e-2
    half = np.arange(0, 5.01, 0.5)
    np.testing.assert_allclose(c(half), ref(half), atol=1e-12)


def test_euclidean_matrix_points_and_batch():
    rng = np.random.default_rng(1)
    t = uneven_times(rng, 8)
    y = rng.standard_normal((8, 4, 2, 2))          # batch (4,), points 2x2
    c = manifit.make_smoothing_spline(Euclidean(2, 2), t, y, lam=0.3)
    s = np.linspace(t[0], t[-1], 33)
    ref = scipy_spline(t, y.reshape(8, -1), lam=0.3)(s).reshape((33, 4, 2, 2))
    np.testing.assert_allclose(c(s), ref, atol=1e-12)
    assert c.batch_shape == (4,)


# ------------------------------------------------------------------ interpolation
@pytest.mark.parametrize("name", list(MANIFOLDS_CURVED))
@pytest.mark.parametrize("method", [m for m in ALL_METHODS if m != "bezier-midpoint"])
def test_interpolation_at_lam_zero(name, method):
    M = MANIFOLDS_CURVED[name]
    rng = np.random.default_rng(2)
    t = uneven_times(rng, 9)
    y = noisy_geodesic(M, rng, 9, length=2.0, noise=0.3)
    c = manifit.make_interp_spline(M, t, y, method=method)
    assert np.max(M.dist(c(t), y)) <= 1e-12


@pytest.mark.parametrize("method", ["blend", "bezier", "bl1", "bl2", "tangent"])
def test_interpolation_as_lam_goes_to_zero(method):
    """Property (i): the error at the knots vanishes linearly in lam."""
    M = Sphere(2)
    rng = np.random.default_rng(3)
    t = np.arange(7.0)
    y = noisy_geodesic(M, rng, 7, length=2.0, noise=0.2)
    errs = [np.max(M.dist(manifit.make_smoothing_spline(M, t, y, lam=lam, method=method)(t), y))
            for lam in (1e-2, 1e-4, 1e-6)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-5 and errs[1] / errs[2] > 50


def _circle_data():
    a = np.deg2rad([-120.0, 179.0, 0.0, 181.0, 120.0])
    return np.arange(5.0), np.stack([np.cos(a), np.sin(a)], axis=-1)


def test_circle_counterexample_of_section_4_3():
    """Example 4.5: Def. 4.1 misses d_2 (xi(2) = -pi instead of 0); the others interpolate."""
    t, y = _circle_data()
    M = Sphere(1)
    mid = manifit.make_smoothing_spline(M, t, y, lam=1e-8, method="bezier-midpoint")
    b2 = mid(2.0)
    assert abs(abs(np.arctan2(b2[1], b2[0])) - np.pi) < 1e-6
    assert abs(M.dist(b2, y[2]) - np.pi) < 1e-6
    for method in [m for m in ALL_METHODS if m != "bezier-midpoint"] + ["unwrap"]:
        c = manifit.make_smoothing_spline(M, t, y, lam=1e-8, method=method)
        assert np.max(M.dist(c(t), y)) < 1e-6, method


# Section 7.1 numbers (the paper's acceleration metric, docs/errata.md): paper value and ours.
PAPER_71 = {"bezier": 52.2, "blend": 66.7, "bl1": 56.3, "bl2": 34.2, "tangent": 71.9,
            "unwrap": 17.8}


@pytest.mark.parametrize("method", list(PAPER_71))
def test_section_7_1_acceleration_table(method):
    t, y = _circle_data()
    c = manifit.make_smoothing_spline(Sphere(1), t, y, lam=1e-8, method=method)
    got = float(manifit.acceleration_norm(c, 100))
    assert abs(got - PAPER_71[method]) <= 0.01 * PAPER_71[method], got


def test_unwrap_optimal_lift_and_energy():
    """The optimal representatives (docs/errata.md) and the exact minimal energy."""
    t, y = _circle_data()
    c = manifit.make_smoothing_spline(Sphere(1), t, y, lam=1e-8, method="unwrap")
    np.testing.assert_allclose(np.rad2deg(c.angles), [-120, 179, 360, 541, 840], atol=1e-9)
    assert abs(float(manifit.acceleration_norm(c, 100)) - 17.74) < 0.01
    assert abs(float(manifit.mean_squared_acceleration(c, 20001)) - 12.72) < 0.01
    # The exact optimum beats every other method on the paper's metric.
    for m in ALL_METHODS:
        other = manifit.make_smoothing_spline(Sphere(1), t, y, lam=1e-8, method=m)
        assert manifit.acceleration_norm(other, 100) > manifit.acceleration_norm(c, 100)


def test_unwrap_is_global_optimum_by_brute_force():
    from manifit.methods.circle import _quadratic_form, best_lift

    rng = np.random.default_rng(4)
    for _ in range(5):
        n = 6
        t = uneven_times(rng, n)
        theta = rng.uniform(-np.pi, np.pi, n)
        w = rng.uniform(0.5, 2, n)
        lam = 10 ** rng.uniform(-3, 0)
        G = _quadratic_form(t, w, lam)
        k = best_lift(theta, t, w, lam)
        import itertools
        box = np.array([(0,) + c for c in itertools.product(range(-4, 5), repeat=n - 1)])
        z = theta + 2 * np.pi * box
        brute = np.min(np.einsum("ni,ij,nj->n", z, G, z))
        zk = theta + 2 * np.pi * k
        assert zk @ G @ zk <= brute * (1 + 1e-9) + 1e-12


def test_unwrap_requires_the_circle():
    with pytest.raises(ValueError, match="`method` 'unwrap'.*Sphere\\(1\\)"):
        manifit.make_smoothing_spline(Sphere(2), [0, 1, 2], Sphere(2).random_point(0, 3),
                                      lam=0.1, method="unwrap")


def test_unwrap_batch_and_velocity():
    rng = np.random.default_rng(6)
    t = np.arange(6.0)
    a = np.cumsum(rng.uniform(0.5, 2.5, (6, 3)), axis=0)
    y = np.stack([np.cos(a), np.sin(a)], -1)
    c = manifit.make_smoothing_spline(Sphere(1), t, y, lam=0.01, method="unwrap")
    s = np.linspace(0, 5, 21)
    assert c(s).shape == (21, 3, 2)
    for b in range(3):
        cb = manifit.make_smoothing_spline(Sphere(1), t, y[:, b], lam=0.01, method="unwrap")
        np.testing.assert_allclose(c(s)[:, b], cb(s), atol=1e-14)
    # exact velocity against finite differences
    eps = 1e-6
    fd = (c(s[1:-1] + eps) - c(s[1:-1] - eps)) / (2 * eps)
    np.testing.assert_allclose(c(s[1:-1], nu=1), fd, atol=1e-7)


# ------------------------------------------------------------------ C^1 at the knots
@pytest.mark.parametrize("name", list(MANIFOLDS_CURVED))
@pytest.mark.parametrize("method", ALL_METHODS)
def test_velocity_continuity_at_knots(name, method):
    """Velocity jump at the inner knots: zero for the C^1 methods, not for Def. 4.7
    (Proposition 4.11) on curved, spread data."""
    M = MANIFOLDS_CURVED[name]
    rng = np.random.default_rng(7)
    t = uneven_times(rng, 7)
    y = noisy_geodesic(M, rng, 7, length=2.5, noise=0.4)
    c = manifit.make_smoothing_spline(M, t, y, lam=0.05, method=method)
    jumps = []
    for i in range(1, 6):
        vl, vr = one_sided_velocities(c, i)
        jumps.append(float(M.norm(c(t[i]), vl - vr) / M.norm(c(t[i]), vl)))
    if method in C1_METHODS:
        assert max(jumps) < 1e-8, jumps
    else:
        assert max(jumps) > 1e-3, jumps


def test_continuity_through_public_api():
    """Difference quotients through curve(s) across a knot: the jump shrinks with eps."""
    M = Sphere(2)
    rng = np.random.default_rng(8)
    t = np.arange(5.0)
    y = noisy_geodesic(M, rng, 5, length=2.0, noise=0.3)
    c = manifit.make_smoothing_spline(M, t, y, lam=0.1)
    p = c(2.0)
    for eps in (1e-4, 1e-6):
        right = M.log(p, c(2.0 + eps)) / eps
        left = -M.log(p, c(2.0 - eps)) / eps
        assert np.linalg.norm(right - left) < 50 * eps * np.linalg.norm(right) + 1e-8


# ------------------------------------------------------------------ exp/log counts
TABLE2 = {"bezier": (10, 6), "bezier-midpoint": (10, 6), "blend": (3, 1), "bl1": (8, 4),
          "bl2": (5, 3), "tangent": (1, 0)}


@pytest.mark.parametrize("name", list(MANIFOLDS_CURVED))
@pytest.mark.parametrize("method", ALL_METHODS)
def test_exp_log_counts_per_evaluation(name, method):
    M = manifit.CountingManifold(MANIFOLDS_CURVED[name])
    rng = np.random.default_rng(9)
    y = noisy_geodesic(M.base, rng, 6, length=1.0)
    c = manifit.make_smoothing_spline(M, np.arange(6.0), y, lam=0.1, method=method)
    M.reset()
    c(np.linspace(0, 5, 250))
    e, l = M.counts["exp"] / 250, M.counts["log"] / 250
    assert e <= TABLE2[method][0] and l <= TABLE2[method][1]
    if method == "blend":
        assert (e, l) == (3, 1)


def test_construction_uses_n_times_n_plus_one_logs():
    M = manifit.CountingManifold(Sphere(2))
    y = noisy_geodesic(Sphere(2), np.random.default_rng(0), 9)
    manifit.make_smoothing_spline(M, np.arange(9.0), y, lam=0.1, method="tangent")
    assert M.counts["log"] == 9              # one tangent space (n = 8 even: d_mid = d_4)
    M.reset()
    manifit.make_smoothing_spline(M, np.arange(8.0), y[:8], lam=0.1, method="tangent")
    assert M.counts["log"] == 8 + 1          # n = 7 odd: one more for the midpoint
    M.reset()
    manifit.make_smoothing_spline(M, np.arange(9.0), y, lam=0.1, method="blend")
    assert M.counts["log"] == 9 * 9          # n(n+1) plus the n+1 zero logs log_d(d)


# ------------------------------------------------------------------ representation
@pytest.mark.parametrize("n", [2, 3, 6, 11])
def test_tangent_vector_counts_of_table_3(n):
    M = Sphere(2)
    y = noisy_geodesic(M, np.random.default_rng(n), n + 1)
    t = np.arange(n + 1.0)
    expected = {"blend": 6 * (n - 1) + 8, "bezier": 2 * (n + 1), "bl1": 2 * (n + 1),
                "bl2": 2 * (n + 1), "tangent": 2 * (n + 1)}
    for method, count in expected.items():
        c = manifit.make_smoothing_spline(M, t, y, lam=0.1, method=method)
        assert c.tangent_vectors.shape == (count, 3), method
        assert c.reference_index.shape == (count,)
    c = manifit.make_smoothing_spline(M, t, y, lam=0.1, method="blend")
    assert np.bincount(c.reference_index).tolist() == [4] + [6] * (n - 1) + [4]
    # Each stored vector is tangent at its data point.
    np.testing.assert_allclose(np.sum(c.tangent_vectors * y[c.reference_index], -1), 0,
                               atol=1e-14)


def test_control_points_on_manifold_and_end_interpolation():
    M = SO(3)
    rng = np.random.default_rng(10)
    y = noisy_geodesic(M, rng, 5, length=1.0)
    for method in ALL_METHODS:
        c = manifit.make_smoothing_spline(M, np.arange(5.0), y, lam=0.0, method=method)
        cp = c.control_points(1)
        assert cp.shape == (4, 3, 3)
        assert np.all(M.check_point(cp, 1e-10))
        if method != "bezier-midpoint":
            assert M.dist(cp[0], y[1]) < 1e-12 and M.dist(cp[3], y[2]) < 1e-12
    with pytest.raises(ValueError, match="`i` must be a segment index"):
        c.control_points(4)
    with pytest.raises(TypeError, match="`i` must be an integer"):
        c.control_points(1.0)


# ------------------------------------------------------------------ closed forms
@pytest.mark.parametrize("method", SCIPY_EQUAL)
def test_geodesic_data_give_the_geodesic(method):
    """Data on a great circle at times linear in arc length: the curve is that great
    circle, traversed at constant speed (exact in every tangent space)."""
    M = Sphere(2)
    rng = np.random.default_rng(11)
    p = M.random_point(rng)
    v = M.random_tangent(p, rng)
    v *= 0.6 / np.linalg.norm(v)
    t = uneven_times(rng, 7, 0.2, 1.0, start=0.0)
    y = M.exp(p, t[:, None] * v)
    s = np.linspace(t[0], t[-1], 101)
    for lam in (0.0, 0.5, np.inf):
        c = manifit.make_smoothing_spline(M, t, y, lam=lam, method=method)
        np.testing.assert_allclose(c(s), M.exp(p, s[:, None] * v), atol=1e-12)


@pytest.mark.parametrize("method", ["bl1", "bl2"])
def test_geodesic_data_stay_on_the_great_circle(method):
    M = Sphere(2)
    y = M.exp(np.array([1.0, 0, 0]), np.linspace(0, 2, 6)[:, None] * np.array([0, 0.6, 0.8]))
    c = manifit.make_interp_spline(M, np.arange(6.0), y, method=method)
    normal = np.cross(y[0], y[-1])
    np.testing.assert_allclose(c(np.linspace(0, 5, 77)) @ normal, 0, atol=1e-13)


def test_so3_geodesic_data():
    M = SO(3)
    R0 = rotation_about([1, 2, 3], 0.7)
    H = R0 @ np.array([[0, -0.3, 0.2], [0.3, 0, -0.5], [-0.2, 0.5, 0]])
    t = np.arange(6.0)
    y = M.exp(np.broadcast_to(R0, (6, 3, 3)), t[:, None, None] * H)
    c = manifit.make_smoothing_spline(M, t, y, lam=0.2)
    s = np.linspace(0, 5, 41)
    np.testing.assert_allclose(c(s), M.exp(np.broadcast_to(R0, (41, 3, 3)), s[:, None, None] * H),
                               atol=1e-12)
    np.testing.assert_allclose(c(s, nu=1), c(s) @ (R0.T @ H), atol=1e-9)


# ------------------------------------------------------------------ equivariance
@pytest.mark.parametrize("method", ALL_METHODS)
def test_rotation_equivariance_on_the_sphere(method):
    M = Sphere(2)
    rng = np.random.default_rng(12)
    t = uneven_times(rng, 7)
    y = noisy_geodesic(M, rng, 7, length=2.0, noise=0.3)
    Q = rotation_about(rng.standard_normal(3), 1.1)
    s = np.linspace(t[0], t[-1], 50)
    c = manifit.make_smoothing_spline(M, t, y, lam=0.1, method=method)
    cq = manifit.make_smoothing_spline(M, t, y @ Q.T, lam=0.1, method=method)
    np.testing.assert_allclose(cq(s), c(s) @ Q.T, atol=1e-12)


@pytest.mark.parametrize("method", ALL_METHODS)
def test_time_shift_and_scaling(method):
    """Shifting times changes nothing; scaling times by a with lam scaled by a^3
    reparametrises the same curve."""
    M = SO(3)
    rng = np.random.default_rng(13)
    t = uneven_times(rng, 6, start=0.0)
    y = noisy_geodesic(M, rng, 6, length=1.5, noise=0.2)
    s = np.linspace(t[0], t[-1], 40)
    c = manifit.make_smoothing_spline(M, t, y, lam=0.1, method=method)
    shifted = manifit.make_smoothing_spline(M, t + 100.0, y, lam=0.1, method=method)
    np.testing.assert_allclose(shifted(s + 100.0), c(s), atol=1e-11)
    a = 3.0
    scaled = manifit.make_smoothing_spline(M, a * t, y, lam=0.1 * a ** 3, method=method)
    np.testing.assert_allclose(scaled(a * s), c(s), atol=1e-12)


# ------------------------------------------------------------------ batches
@pytest.mark.parametrize("method", ALL_METHODS)
def test_batch_equals_loop(method):
    M = Sphere(2)
    rng = np.random.default_rng(14)
    t = uneven_times(rng, 6)
    y = noisy_geodesic(M, rng, 6, length=1.5, noise=0.3, batch=(2, 3))
    s = np.linspace(t[0], t[-1], 17)
    c = manifit.make_smoothing_spline(M, t, y, lam=0.1, method=method)
    out = c(s)
    assert out.shape == (17, 2, 3, 3)
    for i in range(2):
        for j in range(3):
            ci = manifit.make_smoothing_spline(M, t, y[:, i, j], lam=0.1, method=method)
            np.testing.assert_allclose(out[:, i, j], ci(s), atol=1e-14)


# ------------------------------------------------------------------ user manifolds
class _PlainSphere:
    """A user object with only exp, log and point_shape (not a manifit Manifold)."""

    point_shape = (3,)

    def exp(self, p, v):
        return Sphere(2).exp(p, v)

    def log(self, p, q):
        return Sphere(2).log(p, q)


@pytest.mark.parametrize("method", ALL_METHODS)
def test_user_object_with_exp_and_log_works(method):
    rng = np.random.default_rng(15)
    y = noisy_geodesic(Sphere(2), rng, 6)
    t = np.arange(6.0)
    s = np.linspace(0, 5, 11)
    ref = manifit.make_smoothing_spline(Sphere(2), t, y, lam=0.1, method=method)
    got = manifit.make_smoothing_spline(_PlainSphere(), t, y, lam=0.1, method=method)
    np.testing.assert_allclose(got(s), ref(s), atol=1e-14)


# ------------------------------------------------------------------ cut locus
def test_antipodal_data_warn_with_indices():
    y = np.array([[1.0, 0, 0], [0, 1.0, 0], [-1.0, 0, 0]])
    with pytest.warns(manifit.CutLocusWarning, match=r"log_y\[0\]\(y\[2\]\)"):
        c = manifit.make_smoothing_spline(Sphere(2), [0.0, 1.0, 2.0], y, lam=0.1, method="blend")
    assert np.all(np.isfinite(c(np.linspace(0, 2, 11))))


def test_rotation_by_pi_warns():
    y = np.stack([np.eye(3), rotation_about([0, 0, 1], 1.0), rotation_about([0, 0, 1], np.pi)])
    with pytest.warns(manifit.CutLocusWarning):
        manifit.make_smoothing_spline(SO(3), [0.0, 1.0, 2.0], y, lam=0.0, method="blend")


def test_no_warning_on_ordinary_data():
    y = noisy_geodesic(Sphere(2), np.random.default_rng(0), 6, length=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        manifit.make_smoothing_spline(Sphere(2), np.arange(6.0), y, lam=0.1)


def test_scipy_rotation_input():
    from scipy.spatial.transform import Rotation

    r = Rotation.from_rotvec(np.random.default_rng(1).normal(size=(5, 3)) * 0.4)
    c = manifit.make_interp_spline(SO(3), np.arange(5.0), r)
    np.testing.assert_allclose(c(np.arange(5.0)), r.as_matrix(), atol=1e-12)


def test_rotation_input_on_quaternions_and_back():
    """Sign-flipped quaternion data and rotation matrices give the same rotations."""
    from scipy.spatial.transform import Rotation

    from manifit.manifolds import Quaternions, to_rotation

    r = Rotation.from_rotvec(np.random.default_rng(2).normal(size=(6, 3)) * 0.5)
    t = np.arange(6.0)
    s = np.linspace(0, 5, 31)
    cq = manifit.make_smoothing_spline(Quaternions(), t, r, lam=0.1)
    cm = manifit.make_smoothing_spline(SO(3), t, r, lam=0.1)
    np.testing.assert_allclose(to_rotation(cq(s)).as_matrix(), cm(s), atol=1e-14)
    flipped = r.as_quat() * np.array([1, -1, 1, -1, -1, 1])[:, None]
    cf = manifit.make_smoothing_spline(Quaternions(), t, flipped, lam=0.1)
    np.testing.assert_allclose(to_rotation(cf(s)).as_matrix(), cm(s), atol=1e-14)
