"""Property-based tests (hypothesis) of the invariants of the fitting methods."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import manifit
from _util import ALL_METHODS, noisy_geodesic, uneven_times
from manifit.manifolds import SO, Sphere

SETTINGS = settings(max_examples=12, deadline=None)
methods = st.sampled_from(ALL_METHODS)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), method=methods, lam=st.floats(1e-4, 10.0))
def test_isometry_equivariance_so3(seed, method, lam):
    """Left multiplication by a rotation is an isometry of SO(3): it commutes with the fit."""
    rng = np.random.default_rng(seed)
    M = SO(3)
    t = uneven_times(rng, 6)
    y = noisy_geodesic(M, rng, 6, length=1.5, noise=0.3)
    Q = M.random_point(rng)
    s = np.linspace(t[0], t[-1], 13)
    c = manifit.make_smoothing_spline(M, t, y, lam=lam, method=method)
    cq = manifit.make_smoothing_spline(M, t, Q @ y, lam=lam, method=method)
    out = cq(s)
    assert np.all(np.isfinite(out))
    np.testing.assert_allclose(out, Q @ c(s), atol=1e-11)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), method=methods, shift=st.floats(-1e3, 1e3),
       scale=st.floats(0.1, 10.0))
def test_time_shift_and_scale_invariance(seed, method, shift, scale):
    rng = np.random.default_rng(seed)
    M = Sphere(2)
    t = uneven_times(rng, 5, start=0.0)
    y = noisy_geodesic(M, rng, 5, length=1.5, noise=0.3)
    s = np.linspace(t[0], t[-1], 11)
    lam = 0.2
    c = manifit.make_smoothing_spline(M, t, y, lam=lam, method=method)
    c2 = manifit.make_smoothing_spline(M, scale * t + shift, y, lam=lam * scale ** 3,
                                       method=method)
    np.testing.assert_allclose(c2(scale * s + shift), c(s), atol=1e-9)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), method=st.sampled_from(
    [m for m in ALL_METHODS if m != "bezier-midpoint"]))
def test_interpolation_limit(seed, method):
    rng = np.random.default_rng(seed)
    M = Sphere(2)
    t = uneven_times(rng, 7)
    y = noisy_geodesic(M, rng, 7, length=2.0, noise=0.3)
    c0 = manifit.make_interp_spline(M, t, y, method=method)
    assert np.max(M.dist(c0(t), y)) <= 1e-12
    c = manifit.make_smoothing_spline(M, t, y, lam=1e-9, method=method)
    assert np.max(M.dist(c(t), y)) <= 1e-6


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1))
def test_exp_log_round_trip_of_fitted_tangent_vectors(seed):
    """The stored control vectors map to control points and back (log∘exp)."""
    rng = np.random.default_rng(seed)
    M = Sphere(2)
    y = noisy_geodesic(M, rng, 6, length=1.0, noise=0.2)
    c = manifit.make_smoothing_spline(M, np.arange(6.0), y, lam=0.1, method="blend")
    base = y[c.reference_index]
    v = c.tangent_vectors
    np.testing.assert_allclose(M.log(base, M.exp(base, v)), v, atol=1e-13)
