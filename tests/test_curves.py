"""Evaluation of the curve objects: shapes, domain, derivatives, attributes."""

import numpy as np
import pytest

import manifit
from _util import ALL_METHODS, noisy_geodesic, uneven_times
from manifit.manifolds import SO, Sphere


@pytest.fixture(scope="module")
def so3_curve():
    rng = np.random.default_rng(0)
    y = noisy_geodesic(SO(3), rng, 6, batch=(2,))
    return manifit.make_smoothing_spline(SO(3), uneven_times(rng, 6, start=0.0), y, lam=0.1,
                                         method="blend")


@pytest.mark.parametrize("s_shape", [(), (1,), (5,), (2, 3)])
def test_output_shape_rule(so3_curve, s_shape):
    s = np.full(s_shape, so3_curve.t[1])
    assert so3_curve(s).shape == s_shape + (2, 3, 3)
    assert so3_curve(s, nu=1).shape == s_shape + (2, 3, 3)


def test_scalar_and_list_inputs(so3_curve):
    t1 = float(so3_curve.t[2])
    np.testing.assert_array_equal(so3_curve(t1), so3_curve([t1])[0])


def test_extrapolation_continues_the_end_segments(so3_curve):
    c = so3_curve
    t0, tn = c.domain
    out = c([t0 - 0.3, tn + 0.3], extrapolate=True)
    assert np.all(SO(3).check_point(out, 1e-10))
    # Continuity at the ends from outside.
    eps = 1e-9
    np.testing.assert_allclose(c(t0 - eps, extrapolate=True), c(t0), atol=1e-7)
    np.testing.assert_allclose(c(tn + eps, extrapolate=True), c(tn), atol=1e-7)


@pytest.mark.parametrize("method", ALL_METHODS)
def test_velocity_against_central_differences(method):
    M = Sphere(2)
    rng = np.random.default_rng(1)
    t = uneven_times(rng, 6)
    c = manifit.make_smoothing_spline(M, t, noisy_geodesic(M, rng, 6, 2.0, 0.2), lam=0.05,
                                      method=method)
    # points strictly inside segments
    s = t[:-1] + 0.37 * np.diff(t)
    eps = 1e-5
    p = c(s)
    fd = (M.log(p, c(s + eps)) - M.log(p, c(s - eps))) / (2 * eps)
    v = c(s, nu=1)
    np.testing.assert_allclose(v, fd, atol=1e-8 * np.abs(v).max())
    np.testing.assert_allclose(np.sum(v * p, -1), 0, atol=1e-12)          # tangent at B(s)
    fd2 = (M.log(p, c(s + 1e-3)) + M.log(p, c(s - 1e-3))) / 1e-6
    a = c(s, nu=2)
    np.testing.assert_allclose(a, fd2, atol=1e-5 * np.abs(a).max())


def test_acceleration_of_a_geodesic_is_zero():
    M = SO(3)
    R0 = np.eye(3)
    H = np.array([[0, -0.3, 0.2], [0.3, 0, -0.5], [-0.2, 0.5, 0]])
    t = np.arange(5.0)
    y = M.exp(np.broadcast_to(R0, (5, 3, 3)), t[:, None, None] * H)
    c = manifit.make_smoothing_spline(M, t, y, lam=1.0)
    s = np.linspace(0, 4, 23)
    assert np.abs(c(s, nu=2)).max() < 1e-7
    _, acc = manifit.finite_difference_acceleration(c, 200)
    assert np.abs(acc).max() < 1e-7


def test_attributes_are_read_only(so3_curve):
    c = so3_curve
    assert c.method == "blend" and c.lam == 0.1 and c.batch_shape == (2,)
    assert c.manifold == SO(3)
    with pytest.raises(AttributeError):
        c.lam = 1.0
    with pytest.raises(ValueError):
        c.t[0] = 5.0
    with pytest.raises(ValueError):
        c.tangent_vectors[0] = 0.0
    assert "BlendedCubicSpline" in repr(c) and "6 knots" in repr(c)


@pytest.mark.parametrize("method", list(manifit.METHODS))
def test_state_round_trip_is_exact(method):
    M = Sphere(1) if method == "unwrap" else Sphere(2)
    rng = np.random.default_rng(2)
    y = noisy_geodesic(M, rng, 6, 2.0, 0.3)
    c = manifit.make_smoothing_spline(M, uneven_times(rng, 6), y, lam=0.05, method=method)
    c2 = type(c)._from_state(M, c._state())
    s = np.linspace(*c.domain, 37)
    np.testing.assert_array_equal(c(s), c2(s))
    np.testing.assert_array_equal(c(s, nu=1), c2(s, nu=1))


def test_large_evaluation_is_blocked_but_identical():
    M = Sphere(2)
    y = noisy_geodesic(M, np.random.default_rng(3), 5)
    c = manifit.make_smoothing_spline(M, np.arange(5.0), y, lam=0.1)
    s = np.linspace(0, 4, 300_001)
    out = c(s)
    np.testing.assert_array_equal(out[::1000], c(s[::1000]))


def test_mean_squared_acceleration_matches_exact_integral():
    """On R^2, ∫|f''|^2 of the fitted spline is known exactly from SciPy's BSpline."""
    from scipy.interpolate import make_smoothing_spline

    from manifit.manifolds import Euclidean

    rng = np.random.default_rng(4)
    t = np.arange(8.0)
    y = rng.standard_normal((8, 2))
    ref = make_smoothing_spline(t, y, lam=0.1)
    d2 = ref.derivative(2)
    xs = np.linspace(0, 7, 200001)
    exact = np.trapezoid(np.sum(d2(xs) ** 2, -1), xs)
    c = manifit.make_smoothing_spline(Euclidean(2), t, y, lam=0.1)
    got = float(manifit.mean_squared_acceleration(c, 20001))
    assert abs(got - exact) < 2e-3 * exact
    obj = float(manifit.objective(c, t, y, num=20001))
    exact_obj = np.sum((ref(t) - y) ** 2) + 0.1 * exact
    assert abs(obj - exact_obj) < 1e-3 * exact_obj


def test_objective_is_minimised_by_the_euclidean_fit():
    from manifit.manifolds import Euclidean

    rng = np.random.default_rng(5)
    t = np.arange(7.0)
    y = rng.standard_normal((7, 1))
    M = Euclidean(1)
    best = manifit.objective(manifit.make_smoothing_spline(M, t, y, lam=0.5), t, y, num=4001)
    for lam in (0.3, 0.8):
        other = manifit.make_smoothing_spline(M, t, y, lam=lam)
        assert manifit.objective(other, t, y, lam=0.5, num=4001) > best


def test_diagnostics_validate_input(so3_curve):
    with pytest.raises(TypeError, match="`curve` must be a manifit curve"):
        manifit.acceleration_norm("curve")
    with pytest.raises(ValueError, match="`num` must be >= 3"):
        manifit.mean_squared_acceleration(so3_curve, 2)
    with pytest.raises(TypeError, match="`num` must be an integer"):
        manifit.acceleration_norm(so3_curve, 10.5)
