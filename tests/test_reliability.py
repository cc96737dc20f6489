"""Reliability: nearly coincident times, extreme weights and lam, exact
derivatives, extrapolation, sign continuity and per-factor cut-locus checks."""

import time
import warnings

import mpmath as mp
import numpy as np
import pytest
from scipy.interpolate import make_smoothing_spline as scipy_spline
from scipy.spatial.transform import Rotation

import manifit
from manifit import engine as E
from manifit.manifolds import SE3, SO, SPD, Euclidean, Hyperbolic, Product, Quaternions, Sphere
from manifit.selection import hat_diagonal


def _hat_reference(t, w, lam):
    """S_ii and 1 - S_ii from a 50-digit dense S = (W + lam Q R^-1 Q^T)^-1 W."""
    with mp.workdps(50):
        t = [mp.mpf(float(x)) for x in t]
        w = [mp.mpf(float(x)) for x in w]
        lam = mp.mpf(float(lam))
        n = len(t) - 1
        h = [t[i + 1] - t[i] for i in range(n)]
        Q = mp.zeros(n + 1, n - 1)
        R = mp.zeros(n - 1, n - 1)
        for j in range(1, n):
            Q[j - 1, j - 1], Q[j, j - 1], Q[j + 1, j - 1] = 1 / h[j - 1], -1 / h[j - 1] - 1 / h[j], 1 / h[j]
            R[j - 1, j - 1] = (h[j - 1] + h[j]) / 3
            if j < n - 1:
                R[j - 1, j] = R[j, j - 1] = h[j] / 6
        S = (mp.diag(w) + lam * Q * R ** -1 * Q.T) ** -1 * mp.diag(w)
        return (np.array([float(S[i, i]) for i in range(n + 1)]),
                np.array([float(1 - S[i, i]) for i in range(n + 1)]))


@pytest.mark.parametrize("t, w, lam, atol", [
    ([0, 1, 1 + 1e-9, 3, 4, 5, 6.5], None, 0.1, 1e-9),
    ([0, 1, 1 + 1e-9, 3, 4, 5, 6.5], None, 1e8, 1e-9),
    ([0, 1, 2, 3, 4, 5, 6.0], [1, 1e-20, 1, 1, 1, 1, 1], 0.1, 1e-15),
    ([0, 1, 2, 3, 4, 5, 6.0], [1, 1e30, 1e-30, 1, 1, 1, 1], 0.1, 1e-15),
    ([0, 1, 2, 3, 4, 5, 6.0], None, 1e12, 1e-15),
    ([0, 1, 2, 3, 4, 5, 6.0], None, 1e-12, 1e-15),
])
def test_hat_diagonal_against_50_digits(t, w, lam, atol):
    t = np.asarray(t, dtype=float)
    w = np.ones(len(t)) if w is None else np.asarray(w, dtype=float)
    ref_s, ref_c = _hat_reference(t, w, lam)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f = E.SplineFactor(t, w, lam)
        s, c = f.hat_diagonal(), f.complement()
    np.testing.assert_allclose(s, ref_s, rtol=0, atol=atol)
    np.testing.assert_allclose(c, ref_c, rtol=max(atol * 1e2, 1e-13), atol=0)


def test_gcv_on_many_uniformly_random_times_is_finite():
    rng = np.random.default_rng(0)
    n = 20000
    t = np.sort(rng.uniform(0, 1, n))
    y = np.sin(6 * t)[:, None] + 0.1 * rng.standard_normal((n, 1))
    lams = np.logspace(-8, 2, 6)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scores = manifit.cross_validate(Euclidean(1), t, y, lams=lams)
    assert np.all(np.isfinite(scores)) and np.all(scores > 0)
    s = hat_diagonal(t, None, 0.1)
    assert np.all((s > 0) & (s <= 1))


@pytest.mark.parametrize("w", [None, [1, 1e-20, 1, 1, 1], [1e-30, 1e30, 1, 1e-30, 1]])
def test_sphere_fits_with_gaps_and_extreme_weights_are_finite(w):
    rng = np.random.default_rng(1)
    M = Sphere(2)
    y = M.projection(rng.standard_normal((5, 3)))
    t = [0, 1, 1 + 1e-9, 3, 4] if w is None else [0, 1, 2, 3, 4]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", manifit.AccuracyWarning)
        c = manifit.make_smoothing_spline(M, t, y, w=w, lam=0.1)
    s = np.linspace(0, 4, 41)
    for nu in (0, 1, 2):
        assert np.all(np.isfinite(c(s, nu=nu)))


def test_tiny_and_huge_lam_are_the_limits():
    rng = np.random.default_rng(2)
    t = np.sort(rng.uniform(0, 5, 9))
    y = rng.standard_normal((9, 1))
    for lam, limit in ((5e-324, 0.0), (1e-300, 0.0), (1e300, np.inf)):
        a = manifit.make_smoothing_spline(Euclidean(1), t, y, lam=lam)
        b = manifit.make_smoothing_spline(Euclidean(1), t, y, lam=limit)
        s = np.linspace(t[0], t[-1], 31)
        for nu in (0, 1, 2):
            np.testing.assert_allclose(a(s, nu=nu), b(s, nu=nu), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("offset", [0.0, 1e4, 1e8])
def test_derivatives_are_exact_and_offset_free(offset):
    rng = np.random.default_rng(3)
    x = np.sort(rng.uniform(0, 10, 40))
    noise = rng.standard_normal(40)
    s = np.linspace(x[0], x[-1], 301)
    ref = scipy_spline(x, noise, lam=0.5)
    c = manifit.make_smoothing_spline(Euclidean(1), x, (offset + noise)[:, None], lam=0.5,
                                      method="tangent")
    for nu, tol in ((1, 1e-9), (2, 1e-8)):   # the fit itself rounds at about eps * offset
        np.testing.assert_allclose(c(s, nu=nu)[:, 0], ref(s, nu=nu), rtol=0,
                                   atol=tol + 1e-15 * offset)
    b = manifit.make_smoothing_spline(Euclidean(1), x, noise[:, None], lam=0.5, method="blend")
    for nu, tol in ((1, 1e-10), (2, 1e-9)):      # blend: exact cubic derivative
        np.testing.assert_allclose(b(s, nu=nu)[:, 0], ref(s, nu=nu), rtol=0, atol=tol)
    # the default: the same spline as Bezier controls (second differences of the
    # knot values, which round at 5e-13, over gaps down to 0.02)
    v = manifit.make_smoothing_spline(Euclidean(1), x, noise[:, None], lam=0.5)
    for nu, tol in ((0, 1e-12), (1, 1e-10), (2, 2e-8)):
        np.testing.assert_allclose(v(s, nu=nu)[:, 0], ref(s, nu=nu), rtol=0, atol=tol)


@pytest.mark.parametrize("M", [SPD(2), Hyperbolic(2), Sphere(2)], ids=str)
def test_geodesic_extrapolation_is_finite_and_has_no_acceleration(M):
    rng = np.random.default_rng(4)
    p = M.random_point(rng)
    y = np.array([M.exp(p, M.random_tangent(p, rng, 0.3)) for _ in range(6)])
    c = manifit.make_smoothing_spline(M, np.arange(6.0), y, lam=0.1)
    s = np.array([-3.0, 5.5, 8.0])
    v = c(s, extrapolate="geodesic")
    assert np.all(np.isfinite(v)) and np.all(M.check_point(v, atol=1e-8))
    np.testing.assert_allclose(c(s, nu=2, extrapolate="geodesic"), 0.0)
    # continuous at the end, with the end velocity
    np.testing.assert_allclose(c(5.0 + 1e-9, extrapolate="geodesic"), c(5.0), atol=1e-7)
    np.testing.assert_allclose(c(5.0 + 1e-9, nu=1, extrapolate="geodesic"), c(5.0, nu=1),
                               atol=1e-6)


def test_far_extrapolation_on_hadamard_manifold_is_a_clear_error():
    M = Hyperbolic(2)
    rng = np.random.default_rng(5)
    p = M.random_point(rng)
    y = np.array([M.exp(p, M.random_tangent(p, rng, 0.5)) for _ in range(6)])
    c = manifit.make_smoothing_spline(M, np.arange(6.0), y, lam=0.1)
    with pytest.raises(ValueError, match="floating-point range.*s = 1e"):
        c([1.0, 1e6], extrapolate=True)


def test_unwrap_is_bounded_and_scale_equivariant():
    rng = np.random.default_rng(6)
    M = Sphere(1)
    a = rng.uniform(-np.pi, np.pi, 8)
    y = np.stack([np.cos(a), np.sin(a)], -1)
    t = np.sort(rng.uniform(0, 5, 8))
    for lam in (1e30, 2.4e11, 5e-324):
        start = time.perf_counter()
        c = manifit.make_smoothing_spline(M, t, y, lam=lam, method="unwrap")
        assert time.perf_counter() - start < 5 and np.all(np.isfinite(c(t, nu=2)))
    base = manifit.make_smoothing_spline(M, t, y, lam=0.3, method="unwrap")
    for scale in (1e-3, 1e4, 1e6):
        c = manifit.make_smoothing_spline(M, scale * t, y, lam=0.3 * scale ** 3, method="unwrap")
        np.testing.assert_array_equal(c.angles, base.angles)
    c = manifit.make_smoothing_spline(M, np.arange(5.0), y[:5], w=[1, 1e-30, 1, 1, 1], lam=0.1,
                                      method="unwrap")
    assert np.all(np.abs(c.angles) < 20)


@pytest.mark.parametrize("M", [SE3(), Product(SO(3), Euclidean(3))], ids=str)
def test_cut_locus_check_per_factor(M):
    t = np.arange(6.0)
    trans = np.outer(t, [1000.0, 0, 0])
    rot = Rotation.from_rotvec(np.outer(t, [0, 0, 0.3]))

    def data(r):
        if isinstance(M, SE3):
            return SE3.from_rotation_translation(r, trans)
        return np.concatenate([r.as_matrix().reshape(6, 9), trans], axis=1)

    with warnings.catch_warnings():
        warnings.simplefilter("error", manifit.CutLocusWarning)
        manifit.make_smoothing_spline(M, t, data(rot), lam=0.1, method="blend")
    far = Rotation.from_rotvec(np.outer(t, [0, 0, 0.999 * np.pi]))   # a half turn per step
    with pytest.warns(manifit.CutLocusWarning):
        manifit.make_smoothing_spline(M, t, data(far), lam=0.1, method="blend")


def test_quaternion_curves_are_continuous_in_sign():
    rng = np.random.default_rng(7)
    r = Rotation.from_rotvec(np.cumsum(0.2 * rng.standard_normal((60, 3)), axis=0))
    q = r.as_quat() * np.where(rng.uniform(size=60) < 0.5, -1.0, 1.0)[:, None]
    for method in ("blend", "bezier", "tangent"):
        c = manifit.make_smoothing_spline(Quaternions(), np.arange(60.0), q, lam=0.1,
                                          method=method)
        v = c(np.linspace(0, 59, 5901))
        assert np.linalg.norm(np.diff(v, axis=0), axis=1).max() < 0.01
        # the same rotations as the data
        np.testing.assert_allclose(np.abs(np.sum(c(np.arange(60.0)) * q, axis=1)), 1.0,
                                   atol=0.05)


def test_spacings_beyond_floating_point_are_one_clear_error():
    """A spacing so small that the smoothing system cannot divide by it (here
    subnormal) is refused naming the two times; 1e-9 gaps are still solved."""
    from manifit.manifolds import Sphere

    y = Sphere(2).projection(np.array([[0, 0, 1.0], [0, 0.1, 1], [0.1, 0, 1]]))
    with pytest.raises(ValueError, match=r"`t` must have spacings within.*t\[0\] = 0.0"):
        manifit.make_smoothing_spline(Sphere(2), [0.0, 2.2e-309, 1.0], y, lam=0.1)
    c = manifit.make_smoothing_spline(Sphere(2), [0.0, 1e-9, 1.0], y, lam=0.1)
    assert np.all(np.isfinite(c(np.linspace(0, 1, 5))))
