"""SO(n), n >= 4: the batched exp and log (symmetric eigenproblems) equal SciPy's
``expm`` and ``logm``; fits equal the fits through SciPy's matrix functions and
stay on the group; the default method converges with the closed-form
differentials (``SO(n).jacobi()``; tests/test_jacobi.py and
tests/test_variational.py compare them with finite differences)."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

import manifit
from manifit.manifolds import SO
from manifit.manifolds._linalg import _expm_skew, _logm_rotation


def _reference_class():
    """The benchmark's SO(n) through ``scipy.linalg.expm`` / ``logm`` one matrix at a
    time (the reference), finite-difference differentials."""
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "so_n.py"
    spec = importlib.util.spec_from_file_location("manifit_bench_so_n", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.ScipySO


_ScipySO = _reference_class()


def _skew(rng, n, angle):
    a = rng.standard_normal((n, n))
    a = a - a.T
    return a * (angle / np.linalg.norm(a, 2))


@pytest.mark.parametrize("n", [4, 5, 6])
@pytest.mark.parametrize("angle", [1e-9, 1e-3, 0.7, 2.5, 3.1])
def test_exp_log_equal_scipy(n, angle):
    """Largest angle `angle`: exp to 32 eps; log to 32 eps times its conditioning
    ``1 / sin`` of the largest angle (the log is exact for matrices from exp)."""
    rng = np.random.default_rng(n)
    om = np.array([_skew(rng, n, angle) for _ in range(8)])
    e = _expm_skew(om)
    ref = np.array([scipy.linalg.expm(x) for x in om])
    eps = np.finfo(float).eps
    assert np.abs(e - ref).max() <= 32 * eps * max(1.0, angle)
    assert np.abs(np.swapaxes(e, -1, -2) @ e - np.eye(n)).max() <= 32 * eps
    lg = _logm_rotation(ref)
    assert np.abs(lg + np.swapaxes(lg, -1, -2)).max() == 0.0
    assert np.abs(lg - om).max() <= 32 * eps * max(1.0, angle) / np.sin(min(angle, 3.1))


@pytest.mark.parametrize("n", [4, 5])
def test_log_at_the_cut_locus(n):
    """Angles exactly pi: a log whose exp is the rotation (deterministic choice)."""
    rng = np.random.default_rng(0)
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    for d in ([-1.0] * 2 + [1.0] * (n - 2), [-1.0] * (n - n % 2) + [1.0] * (n % 2)):
        r = q @ np.diag(d) @ q.T
        lg = _logm_rotation(r)
        assert np.abs(_expm_skew(lg) - r).max() <= 1e-14
        assert np.isclose(np.linalg.norm(lg), np.pi * np.sqrt(np.sum(np.array(d) < 0)))


def _data(M, rng, k=10, spread=0.5):
    p = M.random_point(rng)
    return np.arange(float(k)), np.array([M.exp(p, M.random_tangent(p, rng, spread))
                                          for _ in range(k)])


@pytest.mark.parametrize("n", [4, 5])
@pytest.mark.parametrize("method", ["blend", "tangent"])
def test_fits_equal_the_scipy_reference(n, method):
    rng = np.random.default_rng(n)
    M, R = SO(n), _ScipySO(n)
    t, y = _data(M, rng, k=5)
    s = np.linspace(-0.5, 4.5, 21)
    got = manifit.make_smoothing_spline(M, t, y, lam=0.1, method=method)
    ref = manifit.make_smoothing_spline(R, t, y, lam=0.1, method=method)
    v = got(s, extrapolate=True)
    assert np.abs(v - ref(s, extrapolate=True)).max() <= 1e-10
    assert M.check_point(v, atol=1e-12).all()


@pytest.mark.parametrize("n", [4, 5])
def test_default_method_converges_on_the_group(n):
    """The default (variational) with the closed-form differentials converges and
    stays on the group."""
    rng = np.random.default_rng(n)
    M = SO(n)
    t, y = _data(M, rng)
    got = manifit.make_smoothing_spline(M, t, y, lam=0.1)
    assert got.method == manifit.DEFAULT_METHOD and bool(np.all(got.converged))
    assert M.check_point(got(np.linspace(0.0, 9.0, 37)), atol=1e-12).all()


def test_isoclinic_cover_of_so4():
    """SO(4) as pairs of unit quaternions: the matrices are rotations, the pairs come
    back up to the joint sign, tangents and back, the metric is 4 times the pair's
    and geodesics of the pair are geodesics of SO(4)."""
    from manifit.manifolds import Sphere

    C = SO(4).isoclinic()
    assert SO(3).isoclinic() is None and SO(5).isoclinic() is None
    rng = np.random.default_rng(3)
    q = rng.normal(size=(6, 2, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    X = C.matrices(q)
    np.testing.assert_allclose(X @ np.swapaxes(X, -1, -2), np.broadcast_to(np.eye(4), X.shape),
                               atol=1e-15)
    np.testing.assert_allclose(np.linalg.det(X), 1.0, atol=1e-14)
    np.testing.assert_allclose(C.near(C.pairs(X), q), q, atol=1e-15)
    np.testing.assert_allclose(C.near(C.pairs(X), -q), -q, atol=1e-15)
    u = rng.normal(size=q.shape)
    u -= np.sum(u * q, axis=-1, keepdims=True) * q
    V = C.matrix_tangents(q, u)
    np.testing.assert_allclose(C.tangents(V, q), u, atol=1e-15)
    np.testing.assert_allclose(SO(4).norm(X, V) ** 2, 4 * np.sum(u * u, axis=(-2, -1)),
                               rtol=1e-14)
    S = Sphere(3)
    ends = np.stack([S.exp(q[:, 0], u[:, 0]), S.exp(q[:, 1], u[:, 1])], axis=1)
    np.testing.assert_allclose(C.matrices(ends), SO(4).exp(X, V), atol=1e-14)
    flips = C.continuous(q * np.array([1, -1, 1, -1, 1, -1.0])[:, None, None])
    assert np.all(np.sum(flips[1:] * flips[:-1], axis=(-2, -1)) >= 0)


@pytest.mark.parametrize("lam", [0.1, 0.0])
def test_so4_default_fit_on_the_cover_equals_the_direct_one(lam, monkeypatch):
    """The default method on SO(4) solves the two sphere problems of the double cover:
    the minimiser of the direct iteration on SO(4) (its objective to 1e-12, the
    curve to 1e-9), on the group."""
    import manifit.methods._variational_fit as VF

    rng = np.random.default_rng(0)
    M = SO(4)
    p = M.random_point(rng)
    y = np.array([M.exp(p, M.random_tangent(p, rng, 0.5)) for _ in range(10)])
    t = np.arange(10.0)
    s = np.linspace(-0.5, 9.5, 41)
    c = manifit.make_smoothing_spline(M, t, y, lam=lam)
    monkeypatch.setattr(VF, "pair_view", lambda M: None)
    g = manifit.make_smoothing_spline(M, t, y, lam=lam)
    assert c.converged and g.converged
    np.testing.assert_allclose(c.objective, g.objective, rtol=1e-12)
    for nu in (0, 1):
        np.testing.assert_allclose(c(s, nu, extrapolate=True), g(s, nu, extrapolate=True),
                                   atol=1e-9)
    R = c(s, extrapolate=True)
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(4), R.shape),
                               atol=1e-14)
