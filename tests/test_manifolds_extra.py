"""Reference checks for the matrix, group, hyperbolic, shape and product manifolds.

Closed forms are compared against independent references (SciPy's generalized
eigenvalues, matrix functions, subspace angles, rotations and Procrustes; the
Poincare-ball distance formula), plus invariances and validation branches.
"""

import sys
import types

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import procrustes
from scipy.spatial.transform import Rotation

from _manifolds import CASES
from manifit.manifolds import (
    SE3,
    SO,
    SPD,
    Euclidean,
    FixedRankPSD,
    Grassmann,
    Hyperbolic,
    Kendall,
    Product,
    Quaternions,
    Sphere,
    covariance_from_factor,
    factor_from_covariance,
    from_geomstats,
    from_rotation,
    matrix_from_quaternion,
    quaternion_from_matrix,
    to_rotation,
)

EPS = np.finfo(float).eps


def _random_orthogonal(rng, n, size=()):
    q, r = np.linalg.qr(rng.standard_normal(size + (n, n)))
    return q * np.sign(np.diagonal(r, axis1=-2, axis2=-1))[..., None, :]


def _assert_finite(*arrays):
    for a in arrays:
        assert np.all(np.isfinite(a)), "NaN or inf in output"


# ------------------------------------------------------------------------ SPD
def _spd(rng, n, size=(), spread=2.0):
    a = rng.standard_normal(size + (n, n))
    _, u = np.linalg.eigh(a + np.swapaxes(a, -1, -2))
    lam = np.exp(spread * rng.uniform(-1, 1, size + (n,)))
    return (u * lam[..., None, :]) @ np.swapaxes(u, -1, -2)


@given(seed=st.integers(0, 2**32 - 1))
@settings(max_examples=20, deadline=None)
def test_spd_affine_dist_matches_generalized_eigenvalues(seed):
    rng = np.random.default_rng(seed)
    M = SPD(4)
    p, q = _spd(rng, 4), _spd(rng, 4)
    w = scipy.linalg.eigh(q, p, eigvals_only=True)      # eigenvalues of p^{-1} q
    np.testing.assert_allclose(M.dist(p, q), np.sqrt(np.sum(np.log(w) ** 2)), rtol=1e-10)


def test_spd_affine_maps_match_scipy_matrix_functions():
    rng = np.random.default_rng(0)
    M = SPD(3)
    p, q = _spd(rng, 3), _spd(rng, 3)
    s = np.real(scipy.linalg.sqrtm(p))
    si = np.linalg.inv(s)
    ref_log = s @ np.real(scipy.linalg.logm(si @ q @ si)) @ s
    np.testing.assert_allclose(M.log(p, q), ref_log, atol=1e-10)
    v = M.random_tangent(p, rng)
    np.testing.assert_allclose(M.exp(p, v), s @ scipy.linalg.expm(si @ v @ si) @ s, atol=1e-10)
    pi = np.linalg.inv(p)
    np.testing.assert_allclose(M.inner(p, v, ref_log), np.trace(pi @ v @ pi @ ref_log), rtol=1e-10)


def test_spd_log_euclidean_against_scipy_logm():
    rng = np.random.default_rng(1)
    M = SPD(3, metric="log-euclidean")
    p, q = _spd(rng, 3), _spd(rng, 3)
    lp, lq = np.real(scipy.linalg.logm(p)), np.real(scipy.linalg.logm(q))
    np.testing.assert_allclose(M.dist(p, q), np.linalg.norm(lq - lp), rtol=1e-10)
    # The inner product is the Frobenius product of the differentials of logm
    # (central differences of scipy's logm) ...
    u, v = M.random_tangent(p, rng), M.random_tangent(p, rng)
    h = 1e-5
    dlog = lambda x: np.real(scipy.linalg.logm(p + h * x) - scipy.linalg.logm(p - h * x)) / (2 * h)
    np.testing.assert_allclose(M.inner(p, u, v), np.sum(dlog(u) * dlog(v)), rtol=1e-6)
    # ... exp is expm(logm p + Dlog_p[v]) and log its inverse.
    np.testing.assert_allclose(M.exp(p, v), scipy.linalg.expm(lp + dlog(v)), rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(M.exp(p, M.log(p, q)), q, atol=1e-11)


@pytest.mark.parametrize("metric", ["affine", "log-euclidean"])
def test_spd_ill_conditioned(metric):
    """Condition numbers up to 1e8: symmetric SPD outputs, accurate round trips.

    Reference with known answer: ``p = G G^T`` and ``q = G diag(mu) G^T`` with
    ``G = U diag(sqrt(l)) V^T``, ``l`` spanning 1e8, so the eigenvalues of
    ``p^{-1} q`` are ``mu`` and the affine distance is ``|log mu|``.
    """
    rng = np.random.default_rng(2)
    M = SPD(4, metric=metric)
    u, w = _random_orthogonal(rng, 4, (5,)), _random_orthogonal(rng, 4, (5,))
    g = (u * np.sqrt(np.logspace(0, -8, 4))[None, None, :]) @ w
    mu = np.exp(rng.uniform(-2, 2, (5, 4)))
    sym = lambda a: 0.5 * (a + np.swapaxes(a, -1, -2))
    p = sym(g @ np.swapaxes(g, -1, -2))
    q = sym((g * mu[:, None, :]) @ np.swapaxes(g, -1, -2))
    assert np.all(np.linalg.cond(p) > 1e7)
    assert np.all(M.check_point(p)) and np.all(M.check_point(q))
    v = M.log(p, q)
    r = M.exp(p, v)
    _assert_finite(v, r)
    assert np.array_equal(v, np.swapaxes(v, -1, -2)) and np.array_equal(r, np.swapaxes(r, -1, -2))
    assert np.all(M.check_point(r))
    d = M.dist(p, q)
    assert np.all(M.dist(q, r) <= 1e-6 * d)
    np.testing.assert_allclose(M.dist(q, p), d, rtol=1e-6)
    np.testing.assert_allclose(M.norm(p, v), d, rtol=1e-6)
    if metric == "affine":
        np.testing.assert_allclose(d, np.sqrt(np.sum(np.log(mu) ** 2, -1)), rtol=1e-6)


def test_spd_validation():
    with pytest.raises(ValueError, match="`metric`"):
        SPD(3, metric="bures")
    with pytest.raises(ValueError, match="`n`"):
        SPD(0)
    M = SPD(2)
    good = np.array([[2.0, 0.5], [0.5, 1.0]])
    pts = np.stack([good, [[2.0, 0.6], [0.5, 1.0]], [[1.0, 2.0], [2.0, 1.0]], -good, np.zeros((2, 2))])
    np.testing.assert_array_equal(M.check_point(pts), [True, False, False, False, False])
    with pytest.raises(ValueError, match=r"point_shape = \(2, 2\)"):
        M.check_point(np.eye(3))
    x = M.projection([[1.0, 3.0], [1.0, 1.0]])     # symmetric part has eigenvalues 3, -1
    assert np.all(M.check_point(x))
    np.testing.assert_allclose(x, [[1.5, 1.5], [1.5, 1.5]], atol=1e-14)
    np.testing.assert_array_equal(M.projection(good), good)


# ------------------------------------------------------------------ Grassmann
@given(seed=st.integers(0, 2**32 - 1))
@settings(max_examples=20, deadline=None)
def test_grassmann_dist_matches_subspace_angles(seed):
    rng = np.random.default_rng(seed)
    M = Grassmann(6, 3)
    y, z = M.random_point(rng), M.random_point(rng)
    theta = scipy.linalg.subspace_angles(y, z)
    np.testing.assert_allclose(M.dist(y, z), np.sqrt(np.sum(theta**2)), rtol=1e-10)


def test_grassmann_log_is_basis_independent_and_classical():
    rng = np.random.default_rng(3)
    M = Grassmann(5, 2)
    y = M.random_point(rng, (4,))
    z = M.exp(y, M.random_tangent(y, rng, 0.5))
    w = _random_orthogonal(rng, 2, (4,))
    v = M.log(y, z)
    np.testing.assert_allclose(M.log(y, z @ w), v, atol=1e-13)
    np.testing.assert_allclose(M.dist(y, z @ w), M.dist(y, z), rtol=1e-12)
    # A change of basis of Y moves the tangent representative with it.
    np.testing.assert_allclose(M.log(y @ w, z), v @ w, atol=1e-13)
    np.testing.assert_allclose(np.swapaxes(y, -1, -2) @ v, 0, atol=1e-14)   # horizontal
    # Classical formula U arctan(S) V^T of (I - Y Y^T) Z (Y^T Z)^{-1}.
    a = (z - y @ (np.swapaxes(y, -1, -2) @ z)) @ np.linalg.inv(np.swapaxes(y, -1, -2) @ z)
    uu, s, vt = np.linalg.svd(a, full_matrices=False)
    np.testing.assert_allclose(v, (uu * np.arctan(s)[..., None, :]) @ vt, atol=1e-12)


def test_grassmann_exp_and_cut_locus():
    rng = np.random.default_rng(4)
    M = Grassmann(4, 2)
    y = M.random_point(rng)
    assert np.array_equal(M.exp(y, np.zeros_like(y)), y)
    # Closest distance to the cut locus: principal angle pi/2 reached, log finite.
    e = np.eye(4)
    y, z = e[:, :2], e[:, 1:3]          # one common direction, one orthogonal
    v = M.log(y, z)
    _assert_finite(v)
    np.testing.assert_allclose(M.dist(y, z), np.pi / 2, rtol=1e-12)
    np.testing.assert_allclose(M.norm(y, v), np.pi / 2, rtol=1e-12)
    assert M.dist(z, M.exp(y, v)) < 1e-12
    np.testing.assert_allclose(M.injectivity_radius(np.stack([y, z])), [np.pi / 2] * 2)


def test_grassmann_validation():
    M = Grassmann(3, 2)
    y = np.eye(3)[:, :2]
    bad = np.stack([y, 2 * y, np.ones((3, 2)) / np.sqrt(3)])
    np.testing.assert_array_equal(M.check_point(bad), [True, False, False])
    with pytest.raises(ValueError, match=r"point_shape = \(3, 2\)"):
        M.check_point(np.eye(3))
    with pytest.raises(ValueError, match="`p`"):
        Grassmann(3, 3)
    np.testing.assert_allclose(M.dist(M.projection(3 * y + 0.01), y), 0, atol=0.02)


# --------------------------------------------------------------- FixedRankPSD
def test_factor_covariance_helpers():
    rng = np.random.default_rng(5)
    y = rng.standard_normal((3, 2, 5, 2))
    c = covariance_from_factor(y)
    assert c.shape == (3, 2, 5, 5)
    f = factor_from_covariance(c, 2)
    assert f.shape == y.shape
    np.testing.assert_allclose(covariance_from_factor(f), c, atol=1e-12)
    assert FixedRankPSD(5, 2).dist(f[1, 1], y[1, 1]) < 1e-12      # same point
    # Best rank-1 approximation keeps the top eigenpair, with a fixed sign.
    f1 = factor_from_covariance(np.diag([1.0, 4.0, 2.0]), 1)
    np.testing.assert_allclose(f1, [[0.0], [2.0], [0.0]])
    with pytest.raises(ValueError, match="`rank`"):
        factor_from_covariance(c, 6)
    with pytest.raises(ValueError, match="`C`"):
        factor_from_covariance(np.ones((3, 2)), 1)


def _psd_sqrt(c):
    lam, u = np.linalg.eigh(c)
    return (u * np.sqrt(np.maximum(lam, 0.0))[..., None, :]) @ np.swapaxes(u, -1, -2)


@given(seed=st.integers(0, 2**32 - 1))
@settings(max_examples=20, deadline=None)
def test_fixed_rank_dist_is_bures_wasserstein(seed):
    rng = np.random.default_rng(seed)
    M = FixedRankPSD(5, 2)
    y, z = M.random_point(rng), M.random_point(rng)
    c1, c2 = covariance_from_factor(y), covariance_from_factor(z)
    s1 = _psd_sqrt(c1)
    bw2 = np.trace(c1) + np.trace(c2) - 2 * np.trace(_psd_sqrt(s1 @ c2 @ s1))
    # The eigenvalue square roots of the rank-deficient matrices lose about
    # sqrt(eps); tr sqrt(C1^1/2 C2 C1^1/2) is exactly the nuclear norm of Y^T Z.
    exact = np.trace(c1) + np.trace(c2) - 2 * np.linalg.svd(y.T @ z, compute_uv=False).sum()
    np.testing.assert_allclose(M.dist(y, z) ** 2, exact, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(exact, bw2, rtol=1e-6, atol=1e-7)


def test_fixed_rank_quotient_structure():
    rng = np.random.default_rng(6)
    M = FixedRankPSD(6, 3)
    y = M.random_point(rng, (4,))
    z = M.random_point(rng, (4,))
    w1, w2 = _random_orthogonal(rng, 3, (4,)), _random_orthogonal(rng, 3, (4,))
    v = M.log(y, z)
    np.testing.assert_allclose(M.log(y, z @ w2), v, atol=1e-12)
    np.testing.assert_allclose(M.dist(y @ w1, z @ w2), M.dist(y, z), rtol=1e-12)
    yt_v = np.swapaxes(y, -1, -2) @ v
    np.testing.assert_allclose(yt_v, np.swapaxes(yt_v, -1, -2), atol=1e-12)     # horizontal
    # exp(log) lands on the same PSD matrix.
    np.testing.assert_allclose(covariance_from_factor(M.exp(y, v)), covariance_from_factor(z),
                               atol=1e-12)


def test_fixed_rank_injectivity_radius():
    rng = np.random.default_rng(7)
    M = FixedRankPSD(5, 2)
    y = M.random_point(rng, (6,))
    r = M.injectivity_radius(y)
    lam = np.linalg.eigvalsh(covariance_from_factor(y))[..., -2]    # smallest nonzero
    np.testing.assert_allclose(r, np.sqrt(lam), rtol=1e-10)
    xi = M.random_tangent(y, rng)
    xi *= (0.99 * r / M.norm(y, xi))[:, None, None]
    np.testing.assert_allclose(M.log(y, M.exp(y, xi)), xi, atol=1e-12)


def test_fixed_rank_validation():
    M = FixedRankPSD(3, 2)
    y = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    bad = np.stack([y, np.array([[1.0, 2.0], [1.0, 2.0], [0.0, 0.0]]), np.zeros((3, 2))])
    np.testing.assert_array_equal(M.check_point(bad), [True, False, False])
    with pytest.raises(ValueError, match=r"point_shape = \(3, 2\)"):
        M.check_point(np.eye(3))
    with pytest.raises(ValueError, match="`q`"):
        FixedRankPSD(2, 3)


# ----------------------------------------------------------------------- SE(3)
def _se3(r, t):
    x = np.zeros(np.shape(t)[:-1] + (4, 4))
    x[..., :3, :3], x[..., :3, 3], x[..., 3, 3] = r, t, 1.0
    return x


def test_se3_against_scipy_rotation():
    rng = np.random.default_rng(8)
    M = SE3()
    r1, r2 = Rotation.random(5, rng=rng), Rotation.random(5, rng=rng)
    t1, t2 = rng.standard_normal((5, 3)), rng.standard_normal((5, 3))
    p, q = _se3(r1.as_matrix(), t1), _se3(r2.as_matrix(), t2)
    # Product metric: rotation part is SO(3)'s sqrt(2) * angle.
    angle = (r1.inv() * r2).magnitude()
    np.testing.assert_allclose(M.dist(p, q), np.sqrt(2 * angle**2 + np.sum((t2 - t1) ** 2, -1)),
                               rtol=1e-10)
    v = M.log(p, q)
    np.testing.assert_allclose(v[:, 3], 0.0)
    np.testing.assert_allclose(v[:, :3, 3], t2 - t1, atol=1e-15)
    omega = np.swapaxes(r1.as_matrix(), -1, -2) @ v[:, :3, :3]
    rotvec = np.stack([omega[:, 2, 1], omega[:, 0, 2], omega[:, 1, 0]], -1)
    np.testing.assert_allclose(rotvec, (r1.inv() * r2).as_rotvec(), atol=1e-12)
    np.testing.assert_allclose(M.exp(p, v), q, atol=1e-12)
    np.testing.assert_allclose(M.log(p, q)[:, :3, :3], SO(3).log(p[:, :3, :3], q[:, :3, :3]))


def test_se3_validation():
    M = SE3()
    p = _se3(np.eye(3), np.ones(3))
    bad_row = p.copy()
    bad_row[3, 0] = 0.1
    bad_rot = p.copy()
    bad_rot[:3, :3] = np.diag([1.0, 1.0, -1.0])
    np.testing.assert_array_equal(M.check_point(np.stack([p, bad_row, bad_rot])), [True, False, False])
    with pytest.raises(ValueError, match=r"point_shape = \(4, 4\)"):
        M.check_point(np.eye(3))
    np.testing.assert_allclose(M.injectivity_radius(p), np.sqrt(2) * np.pi)


# ---------------------------------------------------------------- Quaternions
@given(seed=st.integers(0, 2**32 - 1))
@settings(max_examples=20, deadline=None)
def test_quaternion_dist_is_half_the_relative_angle(seed):
    rng = np.random.default_rng(seed)
    M = Quaternions()
    r1, r2 = Rotation.random(4, rng=rng), Rotation.random(4, rng=rng)
    p, q = from_rotation(r1), from_rotation(r2)
    np.testing.assert_allclose(M.dist(p, q), 0.5 * (r1.inv() * r2).magnitude(), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(M.dist(p, -q), M.dist(p, q), rtol=1e-12)
    np.testing.assert_allclose(M.log(p, -q), M.log(p, q), atol=1e-15)
    # exp(log) is the same rotation as q.
    back = to_rotation(M.exp(p, M.log(p, -q)))
    np.testing.assert_allclose((back.inv() * r2).magnitude(), 0, atol=1e-7)


def test_quaternion_conversions():
    rng = np.random.default_rng(9)
    rot = Rotation.from_quat(rng.standard_normal((3, 2, 4)))
    r = from_rotation(rot, representation="matrix")
    q = from_rotation(rot)
    assert r.shape == (3, 2, 3, 3) and q.shape == (3, 2, 4)
    np.testing.assert_allclose(matrix_from_quaternion(q), r, atol=1e-14)
    np.testing.assert_allclose(matrix_from_quaternion(-q), r, atol=1e-14)
    qm = quaternion_from_matrix(r)
    assert np.all(qm[..., 3] >= 0)
    np.testing.assert_allclose(np.abs(np.sum(qm * q, -1)), 1.0, rtol=1e-12)   # +-q
    np.testing.assert_allclose(to_rotation(r).as_matrix(), r, atol=1e-14)
    np.testing.assert_allclose(to_rotation(q).as_quat(), rot.as_quat(), atol=1e-14)
    with pytest.raises(ValueError, match="`representation`"):
        from_rotation(rot, representation="euler")
    with pytest.raises(ValueError, match="`x`"):
        to_rotation(np.ones(3))
    with pytest.raises(ValueError, match="`r`"):
        quaternion_from_matrix(np.eye(4))


def test_quaternion_cut_locus_and_validation():
    M = Quaternions()
    p = np.array([0.0, 0.0, 0.0, 1.0])
    q = np.array([1.0, 0.0, 0.0, 0.0])        # rotation by pi about x: <p, q> = 0
    v = M.log(p, q)
    np.testing.assert_allclose(v, [np.pi / 2, 0, 0, 0], atol=1e-15)   # towards q as given
    assert np.array_equal(M.log(p, -p), np.zeros(4))
    np.testing.assert_array_equal(M.check_point(np.stack([p, 2 * p])), [True, False])
    with pytest.raises(ValueError, match=r"point_shape = \(4,\)"):
        M.check_point(np.ones(3))


# ------------------------------------------------------------------ Hyperbolic
def _to_ball(x):
    return x[..., 1:] / (1.0 + x[..., :1])


@given(seed=st.integers(0, 2**32 - 1))
@settings(max_examples=20, deadline=None)
def test_hyperbolic_dist_references(seed):
    rng = np.random.default_rng(seed)
    M = Hyperbolic(3)
    p, q = M.random_point(rng, (5,)), M.random_point(rng, (5,))
    mink = -p[..., 0] * q[..., 0] + np.sum(p[..., 1:] * q[..., 1:], -1)
    np.testing.assert_allclose(M.dist(p, q), np.arccosh(-mink), rtol=1e-7)
    # Poincare ball: d = arccosh(1 + 2 |a - b|^2 / ((1 - |a|^2)(1 - |b|^2))).
    a, b = _to_ball(p), _to_ball(q)
    arg = 1 + 2 * np.sum((a - b) ** 2, -1) / ((1 - np.sum(a * a, -1)) * (1 - np.sum(b * b, -1)))
    np.testing.assert_allclose(M.dist(p, q), np.arccosh(arg), rtol=1e-7)


def test_hyperbolic_small_and_large_distances():
    rng = np.random.default_rng(10)
    M = Hyperbolic(4)
    p = M.random_point(rng, (6,))
    v = M.random_tangent(p, rng)
    np.testing.assert_allclose(
        np.sum(p[..., 1:] * v[..., 1:], -1) - p[..., 0] * v[..., 0], 0, atol=1e-13)   # tangent
    for length in (1e-9, 1e-4, 1.0, 20.0, 40.0):
        w = v * (length / M.norm(p, v))[:, None]
        q = M.exp(p, w)
        assert np.all(M.check_point(q, atol=1e-12))
        np.testing.assert_allclose(M.dist(p, q), length, rtol=1e-9, atol=1e-15)
        np.testing.assert_allclose(M.log(p, q), w, rtol=0, atol=1e-9 * length + 1e-15)
    o = np.array([1.0, 0, 0, 0, 0])
    x = M.exp(o, np.array([0.0, 20.0, 0, 0, 0]))
    np.testing.assert_allclose(x[:2], [np.cosh(20.0), np.sinh(20.0)], rtol=1e-14)


def test_hyperbolic_validation():
    M = Hyperbolic(2)
    o = np.array([1.0, 0.0, 0.0])
    np.testing.assert_array_equal(M.check_point(np.stack([o, -o, [1.0, 1.0, 0.0]])),
                                  [True, False, False])
    with pytest.raises(ValueError, match=r"point_shape = \(3,\)"):
        M.check_point(np.ones(4))
    assert np.all(M.check_point(M.projection([5.0, 3.0, -2.0])))


# ---------------------------------------------------------------------- Kendall
def test_kendall_matches_scipy_procrustes_m2():
    rng = np.random.default_rng(11)
    M = Kendall(6, 2)
    for _ in range(10):
        x = M.random_point(rng)
        # Nearby shapes: the optimal orthogonal map is a rotation, so scipy's
        # O(m) Procrustes and ours agree.  scipy's disparity is 1 - corr^2.
        y = M.exp(x, M.random_tangent(x, rng, 0.2))
        conf = 3.0 * y @ Rotation.from_rotvec([0, 0, 1.0]).as_matrix()[:2, :2] + 1.5
        _, _, disparity = procrustes(x, conf)
        np.testing.assert_allclose(M.dist(x, M.projection(conf)), np.arccos(np.sqrt(1 - disparity)),
                                   rtol=1e-8)
    # A mirror image: scipy may reflect, Kendall's shape space may not.
    x = M.random_point(rng)
    xr = x * np.array([1.0, -1.0])
    _, _, disparity = procrustes(x, xr)
    assert disparity < 1e-20 and M.dist(x, xr) > 0.1


def test_kendall_invariances_and_horizontality():
    rng = np.random.default_rng(12)
    for M in (Kendall(5, 2), Kendall(7, 3)):
        m = M.m
        x, y = M.random_point(rng, (4,)), M.random_point(rng, (4,))
        r = SO(m).random_point(rng, (4,))
        d = M.dist(x, y)
        np.testing.assert_allclose(M.dist(x, y @ r), d, rtol=1e-12)
        np.testing.assert_allclose(M.dist(x @ r, y), d, rtol=1e-12)
        np.testing.assert_allclose(M.dist(x, M.projection(7.0 * y + 3.0)), d, rtol=1e-12)
        assert np.all(d <= np.pi / 2)
        for v in (M.log(x, y), M.random_tangent(x, rng)):
            np.testing.assert_allclose(np.sum(v, axis=-2), 0, atol=1e-14)          # centred
            np.testing.assert_allclose(np.sum(x * v, axis=(-2, -1)), 0, atol=1e-14)  # tangent
            a = np.swapaxes(x, -1, -2) @ v
            np.testing.assert_allclose(a, np.swapaxes(a, -1, -2), atol=1e-14)      # horizontal
        np.testing.assert_allclose(M.log(x, y @ r), M.log(x, y), atol=1e-12)


def test_kendall_injectivity_bound_m3():
    rng = np.random.default_rng(13)
    M = Kendall(5, 3)
    x = M.random_point(rng, (50,))
    r = M.injectivity_radius(x)
    assert np.all((r > 0) & (r < np.pi / 2))
    v = M.random_tangent(x, rng)
    v *= (0.99 * r / M.norm(x, v))[:, None, None]
    np.testing.assert_allclose(M.log(x, M.exp(x, v)), v, atol=1e-12)
    np.testing.assert_allclose(Kendall(5, 2).injectivity_radius(x[..., :2]), np.pi / 2)


def test_kendall_validation():
    M = Kendall(3, 2)
    x = M.projection([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    np.testing.assert_array_equal(M.check_point(np.stack([x, x + 0.1, 2 * x])), [True, False, False])
    with pytest.raises(ValueError, match=r"point_shape = \(3, 2\)"):
        M.check_point(np.ones((2, 3)))
    with pytest.raises(ValueError, match="`k` must be >= 3; got k = 2"):
        Kendall(2, 2)
    with pytest.raises(ValueError, match="`m` must be >= 2; got m = 1"):
        Kendall(4, 1)
    with pytest.raises(TypeError, match="`k` must be an integer"):
        Kendall(4.5, 2)


# ---------------------------------------------------------------------- Product
def test_product_layout_and_factorwise_operations():
    rng = np.random.default_rng(14)
    factors = (SO(3), Sphere(2), Euclidean(2, 2))
    M = Product(*factors)
    assert M.point_shape == (9 + 3 + 4,) and M.dim == 3 + 2 + 4
    x = M.random_point(rng, (2, 3))
    parts = M.split(x)
    assert [a.shape for a in parts] == [(2, 3) + f.point_shape for f in factors]
    np.testing.assert_array_equal(M.join(parts), x)
    np.testing.assert_array_equal(parts[0].reshape(2, 3, 9), x[..., :9])       # C-order ravel
    v = M.random_tangent(x, rng)
    y = M.exp(x, v)
    for f, a, b, c in zip(factors, parts, M.split(v), M.split(y)):
        np.testing.assert_array_equal(f.exp(a, b), c)
    d = [f.dist(a, c) for f, a, c in zip(factors, parts, M.split(y))]
    np.testing.assert_allclose(M.dist(x, y), np.sqrt(sum(di**2 for di in d)), rtol=1e-12)
    np.testing.assert_allclose(M.injectivity_radius(x), np.pi)
    np.testing.assert_allclose(M.join([parts[0][0, 0], parts[1], parts[2][0, 0]]).shape, (2, 3, 16))
    assert M == Product(SO(3), Sphere(2), Euclidean(2, 2)) and hash(M) == hash(Product(*factors))


def test_product_validation():
    M = Product(Sphere(2), Euclidean(1))
    with pytest.raises(TypeError, match="`factors`"):
        Product(Sphere(2), "R3")
    with pytest.raises(ValueError, match="`factors`"):
        Product()
    with pytest.raises(ValueError, match=r"point_shape = \(4,\)"):
        M.split(np.ones(3))
    with pytest.raises(ValueError, match=r"`parts\[1\]`"):
        M.join([np.array([1.0, 0, 0]), np.ones(2)])
    x = np.array([[1.0, 0.0, 0.0, 5.0], [2.0, 0.0, 0.0, 5.0]])
    np.testing.assert_array_equal(M.check_point(x), [True, False])


# ----------------------------------------------------------------- geomstats
class _FakeMetric:
    """geomstats-like metric whose maps are not symmetric in their arguments, so
    that a swapped argument order would show: exp(v, p) = p + 2 v,
    log(q, p) = (q - p) / 2 (the Euclidean metric scaled by 4)."""

    calls = []

    def exp(self, tangent_vec, base_point):
        self.calls.append("exp")
        return np.asarray(base_point) + 2.0 * np.asarray(tangent_vec)

    def log(self, point, base_point):
        self.calls.append("log")
        return 0.5 * (np.asarray(point) - np.asarray(base_point))

    def inner_product(self, tangent_vec_a, tangent_vec_b, base_point):
        return 4.0 * np.sum(np.asarray(tangent_vec_a) * tangent_vec_b, axis=-1)


class _FakeSpace:
    shape = (3,)
    metric = _FakeMetric()


@pytest.fixture
def fake_geomstats(monkeypatch):
    monkeypatch.setitem(sys.modules, "geomstats", types.ModuleType("geomstats"))


def test_from_geomstats_argument_order(fake_geomstats):
    M = from_geomstats(_FakeSpace())
    rng = np.random.default_rng(15)
    p, v = rng.standard_normal((2, 4, 3)), rng.standard_normal((4, 3))
    np.testing.assert_allclose(M.exp(p, v), p + 2 * v)
    q = rng.standard_normal((3,))
    np.testing.assert_allclose(M.log(p, q), 0.5 * (q - p))        # broadcast base points
    np.testing.assert_allclose(M.dist(p, q), np.linalg.norm(q - p, axis=-1))
    assert np.array_equal(M.log(p, p), np.zeros_like(p))
    assert M.point_shape == (3,) and M.injectivity_radius(p).shape == (2, 4)


def test_from_geomstats_errors(monkeypatch):
    monkeypatch.setitem(sys.modules, "geomstats", None)
    with pytest.raises(ImportError, match="pip install geomstats"):
        from_geomstats(_FakeSpace())
    monkeypatch.setitem(sys.modules, "geomstats", types.ModuleType("geomstats"))
    with pytest.raises(TypeError, match="metric.exp"):
        from_geomstats(types.SimpleNamespace(shape=(3,)))


def test_from_geomstats_real():
    pytest.importorskip("geomstats.geometry.hypersphere")
    from geomstats.geometry.hyperboloid import Hyperboloid
    from geomstats.geometry.hypersphere import Hypersphere
    from geomstats.geometry.spd_matrices import SPDMatrices

    rng = np.random.default_rng(16)
    for space, M in ((Hypersphere(2), Sphere(2)), (SPDMatrices(3), SPD(3)),
                     (Hyperboloid(2), Hyperbolic(2))):
        G = from_geomstats(space)
        p = M.random_point(rng, (3, 2))
        v = M.random_tangent(p, rng, 0.3)
        q = M.exp(p, v)
        np.testing.assert_allclose(G.exp(p, v), q, atol=1e-12)
        np.testing.assert_allclose(G.log(p, q), M.log(p, q), atol=1e-12)
        np.testing.assert_allclose(G.dist(p, q), M.dist(p, q), atol=1e-12)
        assert np.all(G.check_point(p))


# ---------------------------------------------------------------- all manifolds
NEW = [c for c in CASES if c.id.split("(")[0] in {
    "SPD", "Grassmann", "FixedRankPSD", "SE3", "Quaternions", "Hyperbolic", "Kendall", "Product"}]


@pytest.mark.parametrize("M", NEW)
def test_check_point_shapes_and_nan(M):
    rng = np.random.default_rng(17)
    p = M.random_point(rng, (2, 3))
    ok = M.check_point(p)
    assert ok.shape == (2, 3) and ok.dtype == bool and np.all(ok)
    p[1, 2].flat[0] = np.nan
    assert not M.check_point(p)[1, 2]
    with pytest.raises(ValueError, match="point_shape"):
        M.check_point(np.ones(M.point_shape[:-1] + (M.point_shape[-1] + 1,)))


@pytest.mark.parametrize("M", NEW)
def test_docstring_and_repr(M):
    assert type(M).__doc__ and "Examples" in type(M).__doc__
    assert eval(repr(M), vars(sys.modules["manifit.manifolds"])) == M


@pytest.mark.parametrize("n", [2, 3, 4])
def test_so_transport_equals_the_pole_ladder(n):
    """SO(n)'s closed-form transport m p^T v p^T m equals one rung of the pole
    ladder (exact on symmetric spaces), is an isometry, and maps the edge to
    minus the reverse edge."""
    from manifit.methods._chain import pole_ladder as _pole_ladder

    M = SO(n)
    rng = np.random.default_rng(n)
    p = M.random_point(rng, (20,))
    q = M.exp(p, M.random_tangent(p, rng, 1.2))
    v = M.random_tangent(p, rng)
    u = M.transport(p, q, v)
    m = M.exp(p, 0.5 * M.log(p, q))
    np.testing.assert_allclose(u, _pole_ladder(M, p, q, m, v), atol=1e-12)
    np.testing.assert_allclose(M.norm(q, u), M.norm(p, v), rtol=1e-12)
    np.testing.assert_allclose(np.swapaxes(q, -1, -2) @ u + np.swapaxes(u, -1, -2) @ q, 0,
                               atol=1e-12)
    np.testing.assert_allclose(M.transport(p, q, M.log(p, q)), -M.log(q, p), atol=1e-12)
