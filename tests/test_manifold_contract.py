"""Contract suite: every manifold must pass these tests.

Round trips exp∘log and log∘exp, outputs on the manifold, symmetric distance,
batch result equal to a loop, no NaN, over batch shapes (), (1,), (3, 1, 2) and
tangent vectors of ordinary, near-zero (1e-7) and near-injectivity-radius length.
"""

import itertools
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from _manifolds import CASES

BATCH_SHAPES = [(), (1,), (3, 1, 2)]
LENGTHS = {"ordinary": 0.7, "tiny": 1e-7, "near_radius": None}
# Relative tolerance of log(exp(v)) = v per length kind.
RTOL = {"ordinary": 1e-9, "tiny": 1e-7, "near_radius": 1e-6}


def _tangent_of_length(M, p, rng, kind):
    v = M.random_tangent(p, rng, 1.0)
    n = M.norm(p, v)
    if kind == "near_radius":
        r = M.injectivity_radius(p)
        # Infinite radius (Hadamard manifolds): length 10.  Longer geodesics on SPD(n)
        # reach eigenvalue spreads exp(sqrt(2) L) that a float64 matrix cannot hold
        # to the contract's 1e-6 (measured 1e-5 at L = 20, 1e-10 at L = 10).
        target = np.where(np.isfinite(r), 0.999 * np.where(np.isfinite(r), r, 1.0), 10.0)
    else:
        target = np.full(n.shape, LENGTHS[kind])
    scale = target / n
    return v * scale.reshape(scale.shape + (1,) * M.point_ndim)


def _assert_no_nan(*arrays):
    for a in arrays:
        assert np.all(np.isfinite(a)), "NaN or inf in output"


@pytest.mark.parametrize("M", CASES)
@pytest.mark.parametrize("batch", BATCH_SHAPES, ids=str)
@pytest.mark.parametrize("kind", list(LENGTHS))
def test_log_after_exp(M, batch, kind):
    rng = np.random.default_rng(1234)
    p = M.random_point(rng, batch)
    assert p.shape == batch + M.point_shape
    v = _tangent_of_length(M, p, rng, kind)
    q = M.exp(p, v)
    assert q.shape == p.shape
    assert np.all(M.check_point(q, atol=1e-10))
    u = M.log(p, q)
    _assert_no_nan(q, u)
    err = M.norm(p, u - v)
    assert np.all(err <= RTOL[kind] * M.norm(p, v) + 1e-15), err.max()


@pytest.mark.parametrize("M", CASES)
@pytest.mark.parametrize("batch", BATCH_SHAPES, ids=str)
def test_exp_after_log(M, batch):
    rng = np.random.default_rng(99)
    p = M.random_point(rng, batch)
    q = M.exp(p, _tangent_of_length(M, p, rng, "ordinary") * 2.0)
    r = M.exp(p, M.log(p, q))
    _assert_no_nan(r)
    assert np.all(M.dist(q, r) <= 1e-10)


@pytest.mark.parametrize("M", CASES)
def test_log_of_self_is_exactly_zero(M):
    p = M.random_point(np.random.default_rng(5), (4,))
    assert np.array_equal(M.log(p, p), np.zeros_like(p))
    assert np.array_equal(M.dist(p, p), np.zeros(4))


@pytest.mark.parametrize("M", CASES)
def test_dist_symmetric_and_consistent(M):
    rng = np.random.default_rng(7)
    p = M.random_point(rng, (6,))
    q = M.exp(p, _tangent_of_length(M, p, rng, "ordinary") * 2.0)
    d_pq, d_qp = M.dist(p, q), M.dist(q, p)
    np.testing.assert_allclose(d_pq, d_qp, rtol=1e-10)
    np.testing.assert_allclose(d_pq, M.norm(p, M.log(p, q)), rtol=1e-10)
    assert np.all(d_pq > 0)


@pytest.mark.parametrize("M", CASES)
def test_batch_equals_loop(M):
    rng = np.random.default_rng(11)
    batch = (3, 1, 2)
    p = M.random_point(rng, batch)
    v = _tangent_of_length(M, p, rng, "ordinary")
    q = M.exp(p, v)
    u = M.log(p, q)
    d = M.dist(p, q)
    for idx in itertools.product(*map(range, batch)):
        np.testing.assert_allclose(M.exp(p[idx], v[idx]), q[idx], rtol=0, atol=1e-14)
        np.testing.assert_allclose(M.log(p[idx], q[idx]), u[idx], rtol=0, atol=1e-13)
        np.testing.assert_allclose(M.dist(p[idx], q[idx]), d[idx], rtol=1e-13)


@pytest.mark.parametrize("M", CASES)
def test_broadcasting_base_point(M):
    """One base point against a batch of targets broadcasts like NumPy."""
    rng = np.random.default_rng(3)
    p = M.random_point(rng)
    q = M.exp(np.broadcast_to(p, (5,) + p.shape), _tangent_of_length(
        M, np.broadcast_to(p, (5,) + p.shape), rng, "ordinary"))
    u = M.log(p, q)
    assert u.shape == q.shape
    np.testing.assert_allclose(M.exp(p, u), q, atol=1e-12)


@pytest.mark.parametrize("M", CASES)
def test_geodesic_endpoints_and_midpoint(M):
    rng = np.random.default_rng(13)
    p = M.random_point(rng, (4,))
    q = M.exp(p, _tangent_of_length(M, p, rng, "ordinary"))
    np.testing.assert_allclose(M.geodesic(p, q, 0.0), p, atol=1e-14)
    np.testing.assert_allclose(M.dist(M.geodesic(p, q, 1.0), q), 0, atol=1e-12)
    m = M.geodesic(p, q, 0.5)
    np.testing.assert_allclose(M.dist(p, m), 0.5 * M.dist(p, q), rtol=1e-10)
    np.testing.assert_allclose(M.dist(m, q), 0.5 * M.dist(p, q), rtol=1e-10)


@pytest.mark.parametrize("M", CASES)
def test_projection_and_check_point(M):
    rng = np.random.default_rng(17)
    p = M.random_point(rng, (5,))
    assert np.all(M.check_point(p))
    np.testing.assert_allclose(M.projection(p), p, atol=1e-12)
    bad = np.array(p, copy=True)
    bad[0] = np.nan
    ok = M.check_point(bad)
    assert ok.shape == (5,) and not ok[0] and np.all(ok[1:])


@pytest.mark.parametrize("M", CASES)
def test_inner_product_properties(M):
    rng = np.random.default_rng(19)
    p = M.random_point(rng, (4,))
    u, v = M.random_tangent(p, rng), M.random_tangent(p, rng)
    np.testing.assert_allclose(M.inner(p, u, v), M.inner(p, v, u), rtol=1e-12)
    assert np.all(M.norm(p, u) > 0)
    np.testing.assert_allclose(M.norm(p, 2.0 * u), 2.0 * M.norm(p, u), rtol=1e-12)
    assert M.injectivity_radius(p).shape == (4,)


@pytest.mark.parametrize("M", CASES)
@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), length=st.floats(1e-9, 0.95))
def test_property_round_trip(M, seed, length):
    """exp∘log round trip for random points and lengths up to 0.95 of the radius."""
    rng = np.random.default_rng(seed)
    p = M.random_point(rng, (3,))
    v = _tangent_of_length(M, p, rng, "near_radius")
    v = v * (length / 0.999)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        q = M.exp(p, v)
        u = M.log(p, q)
    _assert_no_nan(q, u)
    # Floor: the rounding of the stored points (matrix manifolds: eps times a condition number).
    assert np.all(M.norm(p, u - v) <= 1e-7 * np.maximum(M.norm(p, v), 1e-300) + 1e-13)
