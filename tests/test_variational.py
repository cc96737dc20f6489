"""method="variational": the minimiser of objective (1) over C^1 composite cubic Bezier curves."""

import warnings

import numpy as np
import pytest
import scipy.interpolate as si

import manifit
from manifit.apps.data import geodesic_datasets
from manifit.manifolds import SO, SPD, Euclidean, Hyperbolic, Sphere
from manifit.engine._blocktri import block_tridiagonal_matvec, block_tridiagonal_solve
from manifit.methods._variational_lm import Problem
from manifit.methods.variational import (_hermite_points, fit_variational, objective_value,
                                         variational_gap_table)


def _euclid_data(seed, n=15, m=2):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 5, n))
    return t, rng.standard_normal((n, m)), rng.uniform(0.5, 2.0, n)


@pytest.mark.parametrize("lam", [1e-3, 0.1, 10.0])
@pytest.mark.parametrize("seed", [0, 1])
def test_euclidean_is_scipy_smoothing_spline(lam, seed):
    t, y, w = _euclid_data(seed)
    ref = si.make_smoothing_spline(t, y, w, lam=lam)
    s = np.linspace(t[0], t[-1], 301)
    for start in (None, (y, np.zeros_like(y))):          # from the unrolled spline and from afar
        c = fit_variational(Euclidean(2), t, y, w, lam, start=start)
        assert np.abs(c(s) - ref(s)).max() <= 1e-10
        assert c.converged and c.gradient <= 1e-8


def test_euclidean_interpolant_is_natural_spline():
    t, y, _ = _euclid_data(3)
    c = manifit.make_smoothing_spline(Euclidean(2), t, y, lam=0.0, method="variational")
    s = np.linspace(t[0], t[-1], 301)
    ref = si.CubicSpline(t, y, bc_type="natural")
    assert np.abs(c(s) - ref(s)).max() <= 1e-10


def test_lam_inf_is_geodesic_regression():
    S2 = Sphere(2)
    y = geodesic_datasets(S2, 1, 1.0, rng=4)[:, 0]
    t = np.arange(6.0)
    c = fit_variational(S2, t, y, None, np.inf)
    g = manifit.geodesic_regression(S2, t, y)
    s = np.linspace(0, 5, 41)
    assert np.abs(c(s) - g(s)).max() <= 1e-9


def test_interpolates_at_lam_zero_on_sphere():
    S2 = Sphere(2)
    y = geodesic_datasets(S2, 3, 2.0, rng=1)
    t = np.arange(6.0)
    c = fit_variational(S2, t, y, None, 0.0)
    assert np.abs(c(t) - y).max() <= 1e-14
    u = manifit.make_smoothing_spline(S2, t, y, lam=0.0, method="unrolled")
    assert np.all(objective_value(c, t, y) <= objective_value(u, t, y) * (1 + 1e-7))


@pytest.mark.parametrize("M", [Sphere(2), SO(3)], ids=["S2", "SO3"])
@pytest.mark.parametrize("length", [1.0, 2.0, 4.0])
def test_no_worse_than_unrolled_and_blend(M, length):
    t = np.arange(6.0)
    y = geodesic_datasets(M, 8, length, rng=int(length))
    c = fit_variational(M, t, y, None, 0.01)
    assert np.all(c.converged)
    e = objective_value(c, t, y)
    for method in ("unrolled", "blend"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", manifit.ManifitWarning)
            other = manifit.make_smoothing_spline(M, t, y, lam=0.01, method=method)
        assert np.all(e <= objective_value(other, t, y) * (1 + 1e-7)), method


def test_first_order_optimality_by_independent_differences():
    """Directional derivatives of the discrete objective vanish at the solution (and
    do not at the unrolled start, so the check can fail)."""
    S2 = Sphere(2)
    t = np.array([0.0, 0.7, 1.5, 2.0, 3.1, 4.0, 5.0])
    rng = np.random.default_rng(2)
    y = S2.projection(S2.exp(np.array([0, 0, 1.0]), np.stack([0.4 * t, np.sin(t), 0 * t], -1))
                      + 0.1 * rng.standard_normal((7, 3)))
    w = rng.uniform(0.5, 2, 7)
    c = fit_variational(S2, t, y, w, 0.05)
    assert c.converged and c.gradient <= 1e-8
    prob = Problem(S2, t, y[:, None], w, 0.05, False)
    p = c.knots[:, None]
    r = _hermite_points(S2, t, p, c.velocities[:, None])
    assert np.isclose(prob.total(p, r)[0], c.objective, rtol=1e-12)
    u = manifit.make_smoothing_spline(S2, t, y, w, lam=0.05, method="unrolled")
    p0 = u(t)[:, None]
    r0 = _hermite_points(S2, t, p0, u(t, nu=1)[:, None])
    eps = 1e-5

    def slope(p, r, dp, dr):
        f = [prob.total(S2.exp(p, s * dp), S2.exp(r, s * dr))[0] for s in (eps, -eps)]
        return (f[0] - f[1]) / (2 * eps)

    for _ in range(3):
        dp = S2.random_tangent(p, rng)
        dr = S2.random_tangent(r, rng)
        at_opt = abs(slope(p, r, dp, dr))
        at_start = abs(slope(p0, r0, S2.random_tangent(p0, rng), S2.random_tangent(r0, rng)))
        assert at_opt <= 1e-5 * c.objective
        assert at_start > 1e2 * at_opt


def test_batch_equals_loop():
    S2 = Sphere(2)
    t = np.arange(6.0)
    y = geodesic_datasets(S2, 3, 2.0, rng=7)
    c = fit_variational(S2, t, y, None, 0.01)
    s = np.linspace(0, 5, 23)
    for b in range(3):
        cb = fit_variational(S2, t, y[:, b], None, 0.01)
        assert np.abs(c(s)[:, b] - cb(s)).max() <= 1e-8


def test_c1_at_knots():
    S2 = Sphere(2)
    t = np.array([0.0, 0.5, 2.0, 2.5, 4.0])
    y = geodesic_datasets(S2, 1, 2.0, rng=3)[:5, 0]
    c = fit_variational(S2, t, y, None, 0.1)
    for k in (1, 2, 3):
        left = c(t[k] - 1e-7)
        right = c(t[k] + 1e-7)
        v_left = S2.log(c(t[k]), right) - S2.log(c(t[k]), left)
        assert np.allclose(v_left / 2e-7, c.velocities[k], atol=1e-5)


@pytest.mark.parametrize("M", [SPD(2), Hyperbolic(2)], ids=["SPD", "H2"])
def test_finite_difference_manifolds(M):
    t = np.arange(6.0)
    y = geodesic_datasets(M, 2, 1.0, rng=0)
    c = fit_variational(M, t, y, None, 0.01)
    assert np.all(c.converged)
    u = manifit.make_smoothing_spline(M, t, y, lam=0.01, method="unrolled")
    assert np.all(objective_value(c, t, y) <= objective_value(u, t, y) * (1 + 1e-6))


def test_gap_table_rows():
    S2 = Sphere(2)
    y = geodesic_datasets(S2, 4, 2.0, rng=0)
    rows = variational_gap_table([("L=2", S2, np.arange(6.0), y, None, 0.01)],
                                 methods=("unrolled", "blend"))
    assert [r["method"] for r in rows] == ["variational", "unrolled", "blend"]
    assert rows[0]["gradient"] <= 1e-8
    for r in rows[1:]:
        assert r["worst"] >= r["median"] >= -1e-7 and r["seconds"] >= 0
    with pytest.raises(ValueError, match="`methods` must name"):
        variational_gap_table([("x", S2, np.arange(6.0), y, None, 0.01)], methods=("nope",))


def test_bad_input():
    S2 = Sphere(2)
    y = geodesic_datasets(S2, 1, 1.0, rng=0)[:, 0]
    with pytest.raises(ValueError, match="`start` must be"):
        fit_variational(S2, np.arange(6.0), y, None, 0.1, start="nope")
    with pytest.raises(ValueError, match="`lam` must be >= 0"):
        manifit.make_smoothing_spline(S2, np.arange(6.0), y, lam=-1.0, method="variational")
    with pytest.raises(ValueError, match="strictly increasing"):
        fit_variational(S2, np.array([0, 1, 1, 2, 3, 4.0]), y, None, 0.1)


@pytest.mark.parametrize("N", [1, 2, 3, 4, 7, 16, 33])
def test_block_tridiagonal_solve(N):
    rng = np.random.default_rng(N)
    s = 3
    A = np.zeros((N * s, N * s))
    for i in range(N):
        for j in (i - 1, i, i + 1):
            if 0 <= j < N:
                A[i * s:(i + 1) * s, j * s:(j + 1) * s] = rng.standard_normal((s, s))
    A = A @ A.T + 0.1 * np.eye(N * s)           # SPD, block pentadiagonal: keep tridiagonal part
    mask = np.abs(np.subtract.outer(np.arange(N * s) // s, np.arange(N * s) // s)) <= 1
    A = A * mask + N * s * np.eye(N * s)
    D = np.stack([A[i * s:(i + 1) * s, i * s:(i + 1) * s] for i in range(N)])
    U = np.stack([A[i * s:(i + 1) * s, (i + 1) * s:(i + 2) * s] for i in range(N - 1)]) \
        if N > 1 else np.zeros((0, s, s))
    b = rng.standard_normal((N, s))
    x = block_tridiagonal_solve(D, U, b)
    assert np.allclose(x.ravel(), np.linalg.solve(A, b.ravel()), rtol=1e-12, atol=1e-12)
    assert np.allclose(block_tridiagonal_matvec(D, U, x), b, atol=1e-12)


@pytest.mark.parametrize("seed", [0, 1, 3])
def test_spread_sphere_data_converge(seed):
    """Uniform random points on S^2 (large residuals): Gauss-Newton alone is linear and
    slow here; the Newton phase reaches the 1e-8 optimality check without a warning."""
    S2 = Sphere(2)
    rng = np.random.default_rng(seed)
    y = S2.random_point(rng, size=12)
    t = np.arange(12.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", manifit.ManifitWarning)
        c = fit_variational(S2, t, y, None, 1.0)
    assert c.converged and c.gradient <= 1e-8 and c.iterations <= 40
    u = manifit.make_smoothing_spline(S2, t, y, lam=1.0, method="unrolled")
    assert objective_value(c, t, y) <= objective_value(u, t, y) * (1 + 1e-7)


@pytest.mark.parametrize("M", [Sphere(2), SO(3), SO(4), Hyperbolic(2), SPD(2)],
                         ids=["S2", "SO3", "SO4", "H2", "SPD"])
def test_closed_form_linearisation_matches_differences(M):
    """The closed-form gradient equals the finite-difference one; on the ambient-metric
    manifolds the Gauss-Newton blocks agree too."""
    t = np.arange(6.0)
    y = geodesic_datasets(M, 2, 1.0, rng=0)
    rng = np.random.default_rng(1)
    prob = Problem(M, t, y, np.ones(6), 0.1, False)
    p = M.exp(y, 0.1 * M.random_tangent(y, rng))
    r = _hermite_points(M, t, p, 0.5 * M.random_tangent(p, rng))
    De, Ue, ge, _, _ = prob._linearise_exact(p, r)
    Df, Uf, gf, _, _ = prob._linearise_fd(p, r)
    assert np.abs(ge - gf).max() <= 1e-7 * np.abs(ge).max()
    if not isinstance(M, SPD):
        assert np.abs(De - Df).max() <= 1e-7 * np.abs(De).max()
        assert np.abs(Ue - Uf).max() <= 1e-7 * np.abs(Ue).max()


@pytest.mark.parametrize("which", ["S2", "S3", "quaternions"])
@pytest.mark.parametrize("fixed", [False, True])
def test_compiled_linearisation_equals_the_numpy_path(which, fixed):
    """The compiled residuals, Jacobi fields and normal equations (one formula per
    layout) equal the NumPy path with closed-form differentials: objective,
    Gauss-Newton blocks and gradient, on data 0.6 rad apart and a batch."""
    from manifit.manifolds import Quaternions
    from manifit.methods._variational_fit import hermite_points, start_data
    from manifit.methods._variational_lm import Problem

    M = {"S2": Sphere(2), "S3": Sphere(3), "quaternions": Quaternions()}[which]
    rng = np.random.default_rng(3)
    n = 9
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    p0 = M.random_point(rng, (1, 2))
    y = [p0[0]]
    for _ in range(n - 1):
        y.append(M.exp(y[-1], M.random_tangent(y[-1], rng, 0.6)))
    y = np.stack(y)                                        # (n, 2, P)
    p, v = start_data(M, t, y)
    p = M.exp(p, M.random_tangent(p, rng, 0.05))           # off the data
    r = hermite_points(M, t, p, v)
    prob = Problem(M, t, y, np.ones(n), 1.0 if fixed else 0.7, fixed)
    if fixed:
        p = y.copy()
    assert prob.kern is not None
    E, D, U, g, Ep, Er = prob.evaluate(p, r)
    prob.kern = None
    E0, D0, U0, g0, Ep0, Er0 = prob.evaluate(p, r)
    # the two paths may take other orthonormal bases: compare in one of them,
    # Q = <E_compiled, E_numpy> per knot (block diagonal over the kinds p, r)
    Qs = [np.einsum("a...e,b...e->...ab", A, B0)
          for A, B0 in ((() if fixed else ((Ep, Ep0),)) + ((Er, Er0),))]
    k, d = len(Qs), Qs[0].shape[-1]
    Q = np.zeros(Qs[0].shape[:-2] + (k * d, k * d))
    for j, Qj in enumerate(Qs):
        Q[..., j * d:(j + 1) * d, j * d:(j + 1) * d] = Qj
    QT = np.swapaxes(Q, -1, -2)
    pairs = [(E, E0), (D, Q @ D0 @ QT), (U, Q[:-1] @ U0 @ QT[1:]),
             (g, np.einsum("...ab,...b->...a", Q, g0))]
    for a, b in pairs:
        assert a.shape == b.shape
        assert np.max(np.abs(a - b)) <= 1e-12 * max(1.0, float(np.max(np.abs(b))))


@pytest.mark.parametrize("lam", [0.0, 0.3, 1e4])
def test_flat_objective_in_closed_form_equals_the_discrete_one(lam):
    """In R^m the default method reports the smoothing spline with its objective in
    closed form (no linearisation): equal to the discrete objective of the
    variational problem, which is exact on cubics."""
    from manifit.methods._variational_fit import hermite_points

    rng = np.random.default_rng(7)
    t = np.cumsum(rng.uniform(0.3, 2.0, 12))
    y = rng.normal(size=(12, 2, 3))
    w = rng.uniform(0.5, 2.0, 12)
    M = Euclidean(3)
    c = manifit.make_smoothing_spline(M, t, y, w, lam=lam)
    p = c(t)
    r = hermite_points(M, t, p, c(t, nu=1))
    ref = Problem(M, t, y, w, lam if lam > 0 else 1.0, lam == 0).total(p, r)
    np.testing.assert_allclose(c.objective, ref, rtol=1e-10)
    assert np.all(c.converged) and np.all(c.gradient == 0)
