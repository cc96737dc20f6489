"""Zero-size batches: data ``y`` of shape ``(n, 0, *point_shape)`` are taken wherever
SciPy takes the analogue (``make_smoothing_spline(x, y)`` with ``y.shape == (n, 0)``):
every method and entry point returns a curve whose values have shape
``s.shape + (0, ...)``, the times are still checked, and no numpy error leaks."""

import warnings

import numpy as np
import pytest
from scipy.interpolate import make_interp_spline, make_smoothing_spline

import manifit
from manifit.manifolds import SE3, SO, SPD, Euclidean, Grassmann, Product, Quaternions, Sphere

T = np.arange(6.0)
S = np.array([0.25, 2.5, 4.75])
MANIFOLDS = [Euclidean(3), Sphere(1), Sphere(2), SO(3), SO(4), Quaternions(), SE3(), SPD(2),
             Grassmann(4, 2), Product(Sphere(2), Euclidean(1))]


def _methods(M):
    return [m for m in manifit.METHODS if m != "unwrap" or M == Sphere(1)]


@pytest.mark.parametrize("M", MANIFOLDS, ids=repr)
def test_every_method_fits_and_evaluates_an_empty_batch(M):
    y = np.zeros((6, 0) + M.point_shape)
    for method in _methods(M):
        for lam in (0.0, 0.1, np.inf):
            curve = manifit.make_smoothing_spline(M, T, y, lam=lam, method=method)
            assert curve.batch_shape == (0,), (method, lam)
            for nu in (0, 1, 2):
                assert curve(S, nu=nu).shape == (3, 0) + M.point_shape
                for ex in (True, "geodesic"):
                    far = np.array([-1.0, 7.5])
                    assert curve(far, nu=nu, extrapolate=ex).shape == (2, 0) + M.point_shape
            assert curve.control_points(0).shape == (4, 0) + M.point_shape


@pytest.mark.parametrize("M", [Euclidean(2), Sphere(2), SO(3)], ids=repr)
def test_entry_points_and_lam_none(M):
    y = np.zeros((6, 2, 0) + M.point_shape)
    with warnings.catch_warnings():
        warnings.simplefilter("error")                # no warning either
        for method in ("blend", "unrolled"):
            curve = manifit.make_smoothing_spline(M, T, y, method=method)
            assert curve.batch_shape == (2, 0) and 0 < curve.lam < np.inf
            assert curve(S).shape == (3, 2, 0) + M.point_shape
        lam, lams, scores = manifit.select_lam(M, T, y, lam_search="refit")
        assert lams[0] <= lam <= lams[-1] and np.all(np.isfinite(scores))
        assert manifit.cross_validate(M, T, y, lams=[0.1, 1.0]).shape == (2,)
        assert manifit.fit_unrolled(M, T, y, lam=0.1, passes=None)(S).shape == (3, 2, 0) + \
            M.point_shape
        g = manifit.geodesic_regression(M, T, y)
        assert g(S).shape == (3, 2, 0) + M.point_shape and g.cost.shape == (2, 0)
        curve = manifit.make_interp_spline(M, T, y)
        assert manifit.objective(curve, T, y).shape == (2, 0)


def test_shapes_mirror_scipy():
    y = np.zeros((6, 0))
    s = np.linspace(0.0, 5.0, 4)
    for fit in (make_interp_spline, lambda x, v: make_smoothing_spline(x, v, lam=0.1),
                make_smoothing_spline):
        assert fit(T, y)(s).shape == (4, 0)
    for lam in (0.0, 0.1, None):
        curve = manifit.make_smoothing_spline(Euclidean(1), T, y[..., None], lam=lam)
        assert curve(s).shape == (4, 0, 1) and curve(s, nu=2).shape == (4, 0, 1)


def test_the_times_are_still_checked():
    curve = manifit.make_interp_spline(Sphere(2), T, np.zeros((6, 0, 3)))
    with pytest.raises(ValueError, match=r"`s` must lie in the domain \[0.0, 5.0\]"):
        curve([1.0, 9.0])
    with pytest.raises(ValueError, match=r"`s` must be finite; s.flat\[0\] = nan"):
        curve([np.nan], nu=1)
    with pytest.raises(ValueError, match="`t` must be strictly increasing"):
        manifit.make_interp_spline(Sphere(2), T[::-1], np.zeros((6, 0, 3)))


@pytest.mark.parametrize("M", MANIFOLDS, ids=repr)
def test_random_points_and_tangents_of_an_empty_batch(M):
    rng = np.random.default_rng(0)
    p = M.random_point(rng, (3, 0))
    assert p.shape == (3, 0) + M.point_shape
    assert M.random_tangent(p, rng).shape == p.shape
    assert M.exp(p, M.log(p, p)).shape == p.shape and M.dist(p, p).shape == (3, 0)
