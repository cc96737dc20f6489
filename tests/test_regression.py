"""Tests of least-squares geodesic regression (``geodesic_regression``, issue 7).

The solution is checked by its first-order conditions, measured independently
of the solver's Jacobians: central finite differences of the objective along
random curves ``(exp_p(e xi), PT(v + e eta))`` in the tangent bundle.  The
closed-form differentials of exp (Sphere, SO(3), Euclidean) are compared with
the generic finite-difference model.  Data are drawn as in ``test_unrolled.py``.
"""

import numpy as np
import pytest

import manifit
from manifit.methods.geodesic_regression import (GeodesicCurve, _gradient, _model, _Model,
                                 geodesic_regression)
from manifit.methods._chain import pole_ladder as _pole_ladder
from manifit.manifolds import SO, SPD, Euclidean, Hyperbolic, Sphere

S1, S2, S5, SO3 = Sphere(1), Sphere(2), Sphere(5), SO(3)


def _geodesic_data(M, rng, n1, length, noise, batch=()):
    p = M.random_point(rng, batch)
    v = M.random_tangent(p, rng)
    nv = np.asarray(M.norm(p, v))
    v = v / nv.reshape(nv.shape + (1,) * M.point_ndim) * length
    s = np.linspace(0.0, 1.0, n1)
    pts = M.exp(p[None], s.reshape((-1,) + (1,) * p.ndim) * v[None])
    return M.exp(pts, M.random_tangent(pts, rng, noise))


def _objective(M, p, v, t_ref, t, y, w):
    gam = M.exp(p[None], (t - t_ref).reshape((-1,) + (1,) * p.ndim) * v[None])
    return np.tensordot(w, np.asarray(M.dist(gam, y)) ** 2, axes=(0, 0))


def _directional_derivatives(M, curve, t, y, w, rng, count=4, eps=1e-5):
    """dF/de along (exp_p(e xi), PT_{p -> p(e)}(v + e eta)) for random unit (xi, eta)."""
    p, v, t_ref = curve.base_point, curve.velocity, curve.t_ref
    out = []
    for _ in range(count):
        xi = M.random_tangent(p, rng)
        eta = M.random_tangent(p, rng)
        nrm = np.sqrt(M.norm(p, xi) ** 2 + M.norm(p, eta) ** 2)
        xi, eta = xi / nrm, eta / nrm
        vals = []
        for e in (eps, -eps):
            p1 = M.exp(p, e * xi)
            v1 = _pole_ladder(M, p, p1, M.exp(p, 0.5 * e * xi), v + e * eta)
            vals.append(_objective(M, p1, v1, t_ref, t, y, w))
        out.append((vals[0] - vals[1]) / (2 * eps))
    return np.array(out)


CASES = [
    pytest.param(S2, 12, 2.0, 0.15, id="S2"),
    pytest.param(S5, 9, 2.5, 0.2, id="S5"),
    pytest.param(S1, 8, 2.0, 0.2, id="S1"),
    pytest.param(SO3, 12, 2.0, 0.15, id="SO3"),
    pytest.param(Euclidean(3), 10, 2.0, 0.5, id="R3"),
    pytest.param(SPD(2), 8, 1.5, 0.15, id="SPD2-fd"),
    pytest.param(Hyperbolic(2), 8, 1.5, 0.15, id="H2-fd"),
]


@pytest.mark.parametrize("M, n1, length, noise", CASES)
def test_first_order_conditions(M, n1, length, noise):
    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.5, 1.5, n1))
    w = rng.uniform(0.5, 2.0, n1)
    y = _geodesic_data(M, rng, n1, length, noise)
    curve = geodesic_regression(M, t, y, w)
    assert isinstance(curve, GeodesicCurve) and curve.method == "geodesic"
    F = float(_objective(M, curve.base_point, curve.velocity, curve.t_ref, t, y, w))
    assert abs(F - float(curve.cost)) <= 1e-12 * (1 + F)
    dF = _directional_derivatives(M, curve, t, y, w, rng)
    assert np.max(np.abs(dF)) <= 1e-7 * (1.0 + F), dF
    # ... while at a perturbed (p, v) they are not small: the test has power.
    g = _gradient(M, curve.base_point[None], curve.velocity[None], curve.t_ref, t,
                  y[:, None], w)
    assert np.max(np.abs(g)) <= 1e-8 * (1.0 + F)
    p2 = M.exp(curve.base_point, 0.05 * M.random_tangent(curve.base_point, rng))
    g2 = _gradient(M, p2[None], _pole_ladder(M, curve.base_point, p2, M.exp(
        curve.base_point, 0.5 * M.log(curve.base_point, p2)), curve.velocity)[None],
        curve.t_ref, t, y[:, None], w)
    assert np.max(np.abs(g2)) > 1e-3


def test_minimum_not_only_stationary():
    rng = np.random.default_rng(1)
    t = np.arange(10.0)
    y = _geodesic_data(S2, rng, 10, 2.0, 0.2)
    curve = geodesic_regression(S2, t, y)
    w = np.ones(10)
    F = _objective(S2, curve.base_point, curve.velocity, curve.t_ref, t, y, w)
    for _ in range(20):
        p = S2.exp(curve.base_point, 0.01 * S2.random_tangent(curve.base_point, rng))
        v = curve.velocity + 0.01 * S2.random_tangent(curve.base_point, rng)
        v = v - np.sum(v * p) * p
        assert _objective(S2, p, v, curve.t_ref, t, y, w) > F


@pytest.mark.parametrize("M", [S2, S5, SO3, Euclidean(2, 2)], ids=["S2", "S5", "SO3", "R2x2"])
def test_closed_form_differential_matches_finite_differences(M):
    rng = np.random.default_rng(2)
    p = M.random_point(rng, (4,))
    v = M.random_tangent(p, rng, 1.0)
    tau = np.linspace(-2.0, 2.0, 5)
    gam = M.exp(p[None], tau.reshape((-1,) + (1,) * p.ndim) * v[None])
    closed, generic = _model(M), _Model(M)
    assert type(closed) is not _Model
    E = closed.basis(p)
    gram = np.asarray(M.inner(p, E[:, None], E[None]))
    assert np.max(np.abs(gram - np.eye(len(E))[..., None])) <= 1e-12
    a = closed.columns(p, v, tau, E, gam)
    b = generic.columns(p, v, tau, E, gam)
    assert np.max(np.abs(a - b)) <= 1e-8


def test_generic_basis_is_orthonormal_and_finds_the_dimension():
    M = SPD(3)
    rng = np.random.default_rng(3)
    p = M.random_point(rng, (2,))
    model = _Model(M)
    model.d = None                          # pretend the dimension is unknown
    E = model.basis(p)
    assert model.d == 6 and E.shape == (6, 2, 3, 3)
    gram = np.asarray(M.inner(p, E[:, None], E[None]))
    assert np.max(np.abs(gram - np.eye(6)[..., None])) <= 1e-10


def test_euclidean_is_weighted_least_squares_line():
    rng = np.random.default_rng(4)
    t = np.sort(rng.uniform(0, 5, 9))
    w = rng.uniform(0.5, 2.0, 9)
    y = rng.standard_normal((9, 3))
    curve = geodesic_regression(Euclidean(3), t, y, w)
    X = np.stack([np.ones_like(t), t], axis=1)
    coef = np.linalg.lstsq(X * np.sqrt(w)[:, None], y * np.sqrt(w)[:, None], rcond=None)[0]
    s = np.linspace(-1, 6, 30)
    assert np.max(np.abs(curve(s, extrapolate=True) - (coef[0] + s[:, None] * coef[1]))) <= 1e-12
    assert curve.t_ref == pytest.approx(np.sum(w * t) / np.sum(w))


@pytest.mark.parametrize("M", [S2, SO3], ids=["S2", "SO3"])
def test_exact_geodesic_data_are_recovered(M):
    rng = np.random.default_rng(5)
    y = _geodesic_data(M, rng, 7, 2.5, 0.0)
    t = np.arange(7.0)
    curve = geodesic_regression(M, t, y)
    assert np.max(M.dist(curve(t), y)) <= 1e-10
    assert float(curve.cost) <= 1e-20


def test_two_points_give_the_connecting_geodesic():
    y = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    curve = geodesic_regression(S2, [0.0, 2.0], y)
    assert np.max(S2.dist(curve([0.0, 2.0]), y)) <= 1e-12
    assert np.allclose(curve.velocity, np.pi / 4 * np.array([-1.0, 1.0, 0.0]) / np.sqrt(2))


def test_curve_interface():
    rng = np.random.default_rng(6)
    y = _geodesic_data(SO3, rng, 6, 1.5, 0.1, (2,))
    t = np.arange(6.0)
    curve = geodesic_regression(SO3, t, y)
    s = np.linspace(0, 5, 11)
    assert curve(s).shape == (11, 2, 3, 3)
    assert np.array_equal(curve(s, nu=2), np.zeros((11, 2, 3, 3)))
    vel = curve(np.array([curve.t_ref]), nu=1)[0]
    assert np.max(np.abs(vel - curve.velocity)) <= 1e-9
    assert curve.base_point.shape == (2, 3, 3) and curve.cost.shape == (2,)
    assert curve.control_points(1).shape == (4, 2, 3, 3)
    assert np.allclose(curve.control_points(1)[0], curve(t[1]))
    with pytest.raises(ValueError, match="must lie in the domain"):
        curve(6.5)
    copy = GeodesicCurve._from_state(SO3, curve._state())
    assert np.array_equal(copy(s), curve(s))
    _, acc = manifit.finite_difference_acceleration(curve, 200)
    assert np.max(np.abs(acc)) <= 1e-7


def test_batch_equals_loop():
    rng = np.random.default_rng(7)
    y = _geodesic_data(S2, rng, 8, 2.0, 0.2, (2, 2))
    t = np.arange(8.0)
    curve = geodesic_regression(S2, t, y)
    s = np.linspace(0, 7, 9)
    out = curve(s)
    for i in range(2):
        for j in range(2):
            single = geodesic_regression(S2, t, y[:, i, j])
            assert np.max(S2.dist(single(s), out[:, i, j])) <= 1e-10


def test_scipy_rotation_input():
    from scipy.spatial.transform import Rotation

    rot = Rotation.from_rotvec([[0, 0, 0.1 * k] for k in range(5)])
    curve = geodesic_regression(SO3, np.arange(5.0), rot)
    assert np.max(SO3.dist(curve(np.arange(5.0)), rot.as_matrix())) <= 1e-10


def test_validation():
    y = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    t = np.arange(3.0)
    with pytest.raises(ValueError, match="`t` must be strictly increasing"):
        geodesic_regression(S2, [0.0, 0.0, 1.0], y)
    with pytest.raises(ValueError, match="`y` must lie on"):
        geodesic_regression(S2, t, 2 * y)
    with pytest.raises(ValueError, match="`y` must have shape"):
        geodesic_regression(S2, t, y[:2])
    with pytest.raises(ValueError, match="`w` must have shape"):
        geodesic_regression(S2, t, y, np.ones(2))
    with pytest.raises(ValueError, match="`max_iter` must be >= 0"):
        geodesic_regression(S2, t, y, max_iter=-1)
    with pytest.raises(TypeError, match="`max_iter` must be an integer"):
        geodesic_regression(S2, t, y, max_iter=1.5)
    with pytest.raises(ValueError, match="`tol` must be a real number >= 0"):
        geodesic_regression(S2, t, y, tol=-1.0)


class _Bare:
    """A user manifold with exp and log only (no random_tangent)."""

    point_shape = (3,)

    def exp(self, p, v):
        return S2.exp(p, v)

    def log(self, p, q):
        return S2.log(p, q)


def test_manifold_without_random_tangent():
    y = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.6, 0.8]])
    with pytest.raises(TypeError, match="`M` must provide random_tangent"):
        geodesic_regression(_Bare(), np.arange(3.0), y)
