"""Tests of the unrolled blended cubic spline (``fit_unrolled``, issue 7).

The six properties of the paper (Euclidean equality with SciPy, interpolation at
lam = 0, C^1 at the knots, 3 exp + 1 log per evaluation, O(n) tangent vectors),
the circle example of Section 7.1, the regression limit (lam = inf), the
Section 7.3 experiment at geodesic length 4, convergence and validation.

How random geodesic data are drawn (``_geodesic_data``, used for Section 7.3 and
the regression comparison): a base point ``M.random_point`` (uniform on S^2,
Haar on SO(3)), a direction ``M.random_tangent`` (isotropic Gaussian) scaled to
the geodesic length ``L``, the geodesic ``gamma: [0, 1] -> M`` sampled at
``n + 1`` equispaced parameters, and every sample moved by ``exp`` of an
isotropic Gaussian tangent vector with coordinate standard deviation ``noise``
(``M.random_tangent(., scale=noise)``); times ``t = 0, 1, ..., n``.
"""

import warnings

import numpy as np
import pytest
from scipy.interpolate import make_smoothing_spline as scipy_smoothing_spline

import manifit
from manifit.manifolds._so3 import SO3Model as _SO3Model
from manifit.manifolds._sphere import _transported as _sphere_pt
from manifit.methods.geodesic_regression import geodesic_regression
from manifit.methods._chain import pole_ladder as _pole_ladder
from manifit.methods.blended.unrolled import (MAX_PASSES, UnrolledBlendedSpline,
                               UnrollingConvergenceWarning, fit_unrolled)
from manifit.manifolds import SO, SPD, Euclidean, Sphere

S1, S2, SO3 = Sphere(1), Sphere(2), SO(3)


def _pshape(M, a):
    return np.shape(a) + (1,) * M.point_ndim


def _geodesic_data(M, rng, n1, length, noise, batch=()):
    p = M.random_point(rng, batch)
    v = M.random_tangent(p, rng)
    v = v / np.reshape(M.norm(p, v), _pshape(M, M.norm(p, v))) * length
    s = np.linspace(0.0, 1.0, n1)
    pts = M.exp(p[None], s.reshape((-1,) + (1,) * p.ndim) * v[None])
    return M.exp(pts, M.random_tangent(pts, rng, noise))


def _circle(deg):
    a = np.deg2rad(deg)
    return np.stack([np.cos(a), np.sin(a)], axis=-1)


CIRCLE_DEG = [-120.0, 179.0, 0.0, 181.0, 120.0]


def _fit(M, t, y, lam, **kw):
    kw.setdefault("passes", None)
    return fit_unrolled(M, t, y, lam=lam, **kw)


def _assert_converged(curve, tol=1e-10):
    steps = curve.reference_steps
    assert len(steps) <= MAX_PASSES
    assert len(steps) == 0 or steps[-1] < tol


# ------------------------------------------------------------- the six properties
@pytest.mark.parametrize("lam", [1e-3, 0.1, 1.0])
def test_euclidean_equals_scipy(lam):
    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(0.0, 6.0, 11))
    y = rng.standard_normal((11, 3))
    curve = fit_unrolled(Euclidean(3), t, y, lam=lam)
    s = np.linspace(t[0], t[-1], 301)
    ref = scipy_smoothing_spline(t, y, lam=lam)(s)
    assert np.max(np.abs(curve(s) - ref)) <= 1e-12
    _assert_converged(curve)
    assert len(curve.reference_steps) <= 2       # exact after one update when flat


@pytest.mark.parametrize("lam", [30.0, 1e3])
def test_euclidean_heavy_smoothing_equals_blend(lam):
    # For heavy smoothing the engine and SciPy differ by ~1e-12 themselves
    # (the blend shows the same difference); the unrolled spline is the blend.
    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(0.0, 6.0, 11))
    y = rng.standard_normal((11, 3))
    curve = fit_unrolled(Euclidean(3), t, y, lam=lam)
    blend = manifit.make_smoothing_spline(Euclidean(3), t, y, lam=lam, method="blend")
    s = np.linspace(t[0], t[-1], 301)
    # (The developed data are the data rebuilt from their differences: 1e-14.)
    assert np.max(np.abs(curve(s) - blend(s))) <= 3e-14
    assert np.max(np.abs(curve(s) - scipy_smoothing_spline(t, y, lam=lam)(s))) <= 1e-10


def test_euclidean_regression_limit_is_line():
    rng = np.random.default_rng(1)
    t = np.sort(rng.uniform(0.0, 4.0, 8))
    w = rng.uniform(0.5, 2.0, 8)
    y = rng.standard_normal((8, 2))
    curve = fit_unrolled(Euclidean(2), t, y, w, lam=np.inf)
    X = np.stack([np.ones_like(t), t], axis=1)
    coef = np.linalg.lstsq(X * np.sqrt(w)[:, None], y * np.sqrt(w)[:, None], rcond=None)[0]
    s = np.linspace(t[0], t[-1], 50)
    assert np.max(np.abs(curve(s) - (coef[0] + s[:, None] * coef[1]))) <= 1e-12


@pytest.mark.parametrize("M", [S2, SO3], ids=["S2", "SO3"])
def test_interpolation_at_lam_zero(M):
    rng = np.random.default_rng(2)
    t = np.cumsum(rng.uniform(0.5, 1.5, 7))
    y = _geodesic_data(M, rng, 7, 2.5, 0.3)
    curve = fit_unrolled(M, t, y, lam=0.0)
    assert np.max(M.dist(curve(t), y)) <= 1e-12
    assert np.max(M.dist(curve.reference_points, y)) <= 1e-12
    _assert_converged(curve)


def _one_sided_velocity(curve, s, h):
    """Second-order one-sided velocity at s (h > 0 right, h < 0 left) in normal
    coordinates at B(s)."""
    M = curve.manifold
    b0 = curve(s)
    u1 = M.log(b0, curve(s + h))
    u2 = M.log(b0, curve(s + 2 * h))
    return (4.0 * u1 - u2) / (2.0 * h)


@pytest.mark.parametrize("M", [S2, SO3], ids=["S2", "SO3"])
@pytest.mark.parametrize("lam", [0.0, 0.3])
def test_c1_at_knots(M, lam):
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.6, 1.4, 6))
    y = _geodesic_data(M, rng, 6, 2.0, 0.2)
    curve = fit_unrolled(M, t, y, lam=lam)
    for k in range(1, len(t) - 1):
        left = _one_sided_velocity(curve, t[k], -1e-6)
        right = _one_sided_velocity(curve, t[k], 1e-6)
        scale = 1.0 + float(M.norm(curve(t[k]), right))
        assert float(M.norm(curve(t[k]), left - right)) <= 1e-6 * scale


@pytest.mark.parametrize("M", [S2, SO3], ids=["S2", "SO3"])
def test_three_exp_one_log_per_evaluation(M):
    rng = np.random.default_rng(4)
    y = _geodesic_data(M, rng, 6, 2.0, 0.2)
    C = manifit.CountingManifold(M)
    curve = fit_unrolled(C, np.arange(6.0), y, lam=0.1)
    C.reset()
    m = 37
    curve(np.linspace(0.0, 5.0, m))
    assert C.counts["exp"] / m == 3 and C.counts["log"] / m == 1


@pytest.mark.parametrize("n1", [2, 3, 9])
def test_linear_number_of_tangent_vectors(n1):
    rng = np.random.default_rng(5)
    y = _geodesic_data(S2, rng, n1, 1.0, 0.1, (2,))
    curve = fit_unrolled(S2, np.arange(float(n1)), y, lam=0.5)
    n = n1 - 1
    expected = 6 * (n - 1) + 8 if n > 1 else 8
    assert curve.tangent_vectors.shape == (expected, 2, 3)
    assert curve.reference_index.shape == (expected,)
    assert curve.reference_points.shape == (n1, 2, 3)
    assert curve.method == "unrolled" and isinstance(curve, manifit.BlendedCubicSpline)


# --------------------------------------------------------- circle, Section 7.1 (b)
def test_circle_example_is_the_optimum():
    t = np.arange(5.0)
    y = _circle(CIRCLE_DEG)
    curve = fit_unrolled(S1, t, y, lam=1e-8)
    metric = float(manifit.acceleration_norm(curve, 100))
    integral = float(manifit.mean_squared_acceleration(curve, 20001))
    assert abs(metric - 17.74) <= 0.01
    assert abs(integral - 12.72) <= 0.01
    _assert_converged(fit_unrolled(S1, t, y, lam=1e-8, passes=None))
    opt = manifit.make_smoothing_spline(S1, t, y, lam=1e-8, method="unwrap")
    assert abs(metric - float(manifit.acceleration_norm(opt, 100))) <= 1e-6
    blend = manifit.make_smoothing_spline(S1, t, y, lam=1e-8, method="blend")
    assert float(manifit.acceleration_norm(blend, 100)) > 60.0     # the paper's 66.7


def test_circle_example_on_the_equator_of_s2():
    a = np.deg2rad(CIRCLE_DEG)
    y = np.stack([np.cos(a), np.sin(a), np.zeros(5)], axis=-1)
    curve = fit_unrolled(S2, np.arange(5.0), y, lam=1e-8, passes=None)
    assert abs(float(manifit.acceleration_norm(curve, 100)) - 17.74) <= 0.01
    _assert_converged(curve)
    assert np.max(np.abs(curve(np.linspace(0, 4, 50))[:, 2])) <= 1e-12   # stays on it


def test_branch_continuation_unwraps_the_phase():
    # Steps of 170 and 190 degrees: the principal logarithm zig-zags (+170, -170),
    # the continued branch keeps turning (+170, +190) and reaches the optimum.
    deg = [0.0, 170.0, 360.0, 530.0, 720.0, 890.0]
    y = _circle(deg)
    t = np.arange(6.0)
    curve = fit_unrolled(S1, t, y, lam=0.01, passes=None)
    assert curve.continued_edges.tolist() == [False, True, False, True, False]
    opt = manifit.make_smoothing_spline(S1, t, y, lam=0.01, method="unwrap")
    s = np.linspace(0, 5, 101)
    assert np.max(S1.dist(curve(s), opt(s))) <= 1e-9
    blend = manifit.make_smoothing_spline(S1, t, y, lam=0.01, method="blend")
    obj = manifit.objective(curve, t, y)
    assert obj < 0.5 * manifit.objective(blend, t, y)


# ------------------------------------------------------ regression limit (a)
@pytest.mark.parametrize("M", [S2, SO3, SPD(2)], ids=["S2", "SO3", "SPD2"])
def test_regression_limit_is_an_exact_geodesic(M):
    rng = np.random.default_rng(6)
    y = _geodesic_data(M, rng, 9, 2.5, 0.2, (3,))
    curve = fit_unrolled(M, np.arange(9.0), y, lam=np.inf, passes=None)
    _assert_converged(curve)
    s, acc = manifit.finite_difference_acceleration(curve, 1000)
    assert np.max(M.norm(curve(s), acc)) <= 1e-9


def _compare_with_regression(M, n1, length, noise, seed, batch=4):
    rng = np.random.default_rng(seed)
    y = _geodesic_data(M, rng, n1, length, noise, (batch,))
    t = np.arange(float(n1))
    unrolled = fit_unrolled(M, t, y, lam=np.inf, passes=None)
    _assert_converged(unrolled)
    reg = geodesic_regression(M, t, y)
    blend = manifit.make_smoothing_spline(M, t, y, lam=np.inf, method="blend")
    s = np.linspace(t[0], t[-1], 201)
    du = np.max(M.dist(unrolled(s), reg(s)), axis=0)
    db = np.max(M.dist(blend(s), reg(s)), axis=0)
    assert np.all(du < db), (du, db)
    return du, db


CONFIGS = [(8, 3.0, 0.2), (16, 2.0, 0.1), (32, 1.0, 0.05)]


@pytest.mark.parametrize("M", [S2, SO3], ids=["S2", "SO3"])
@pytest.mark.parametrize("n1, length, noise", CONFIGS)
def test_regression_limit_closer_to_geodesic_regression_than_blend(M, n1, length, noise):
    _compare_with_regression(M, n1, length, noise, seed=7)


@pytest.mark.slow
@pytest.mark.parametrize("M", [S2, SO3], ids=["S2", "SO3"])
@pytest.mark.parametrize("n1", [8, 16, 32])
@pytest.mark.parametrize("length", [1.0, 2.0, 3.0])
@pytest.mark.parametrize("noise", [0.05, 0.1, 0.2])
def test_regression_limit_sweep(M, n1, length, noise):
    _compare_with_regression(M, n1, length, noise, seed=8, batch=8)


# ------------------------------------------------------------- Section 7.3 on S^2
def _section_73(num, seed):
    rng = np.random.default_rng(seed)
    t = np.arange(6.0)
    y = _geodesic_data(S2, rng, 6, 4.0, 0.1, (num,))
    lam = 0.01                                         # the paper's lambda = 100
    unrolled = fit_unrolled(S2, t, y, lam=lam, passes=None)
    _assert_converged(unrolled)
    blend = manifit.make_smoothing_spline(S2, t, y, lam=lam, method="blend")
    ou = manifit.objective(unrolled, t, y, lam=lam)
    ob = manifit.objective(blend, t, y, lam=lam)
    assert ou.mean() <= 0.975 * ob.mean(), ou.mean() / ob.mean()
    assert np.mean(ou < ob) >= 0.99
    return ou, ob


# The blend's own logarithms reach the cut locus on a few of these long (length 4)
# geodesics; that warning belongs to the baseline, not to the method under test.
@pytest.mark.filterwarnings("ignore::manifit.CutLocusWarning")
def test_section_73_geodesic_length_4():
    _section_73(200, seed=73)


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::manifit.CutLocusWarning")
def test_section_73_geodesic_length_4_1000_datasets():
    _section_73(1000, seed=730)


def test_default_passes_close_to_converged():
    rng = np.random.default_rng(9)
    y = _geodesic_data(S2, rng, 6, 4.0, 0.1, (20,))
    t = np.arange(6.0)
    a = fit_unrolled(S2, t, y, lam=0.01)
    b = fit_unrolled(S2, t, y, lam=0.01, passes=None)
    assert len(a.reference_steps) == 3
    assert np.max(S2.dist(a.reference_points, b.reference_points)) <= 1e-4


# ------------------------------------------------------------------- convergence
def test_plain_iteration_has_the_same_fixed_point():
    rng = np.random.default_rng(10)
    y = _geodesic_data(S2, rng, 8, 2.0, 0.1)
    t = np.arange(8.0)
    a = fit_unrolled(S2, t, y, lam=0.05, passes=None)
    b = fit_unrolled(S2, t, y, lam=0.05, passes=60, accelerate=False)
    assert b.reference_steps[-1] < 1e-10
    assert len(a.reference_steps) <= len(b.reference_steps)
    s = np.linspace(0, 7, 60)
    assert np.max(S2.dist(a(s), b(s))) <= 1e-9


def test_warns_when_not_converged():
    rng = np.random.default_rng(11)
    y = _geodesic_data(S2, rng, 6, 2.0, 0.1)
    with pytest.warns(UnrollingConvergenceWarning, match="did not settle within 20"):
        curve = fit_unrolled(S2, np.arange(6.0), y, lam=0.1, passes=None, tol=0.0)
    assert len(curve.reference_steps) == MAX_PASSES
    assert issubclass(UnrollingConvergenceWarning, manifit.ManifitWarning)


def test_no_warning_when_converged():
    rng = np.random.default_rng(12)
    y = _geodesic_data(SO3, rng, 6, 2.0, 0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fit_unrolled(SO3, np.arange(6.0), y, lam=0.1, passes=None)


def test_passes_zero_keeps_data_as_references():
    rng = np.random.default_rng(13)
    y = _geodesic_data(S2, rng, 5, 1.0, 0.1)
    curve = fit_unrolled(S2, np.arange(5.0), y, lam=0.1, passes=0)
    assert curve.reference_steps.shape == (0,)
    assert np.array_equal(curve.reference_points, y)


# ---------------------------------------------------------------------- transport
def test_pole_ladder_is_exact_on_sphere_and_so3():
    rng = np.random.default_rng(14)
    p = S2.random_point(rng, (5,))
    e = S2.random_tangent(p, rng, 1.0)
    x = S2.random_tangent(p, rng, 2.0)
    q = S2.exp(p, e)
    m = S2.exp(p, 0.5 * e)
    assert np.max(np.abs(_pole_ladder(S2, p, q, m, x) - _sphere_pt(p, e, 1.0, x))) <= 1e-13
    # SO(3): transport along p exp(t Omega) is p' Ad_{exp(-Omega/2)}.
    P = SO3.random_point(rng, (5,))
    E = SO3.random_tangent(P, rng, 1.0)
    X = SO3.random_tangent(P, rng, 2.0)
    Q = SO3.exp(P, E)
    mid = SO3.exp(P, 0.5 * E)
    _, ref = _SO3Model(SO3).update(P, X, E, np.zeros_like(X))
    assert np.max(np.abs(_pole_ladder(SO3, P, Q, mid, X) - ref)) <= 1e-12


class _SphereWithTransport:
    """A user manifold (exp, log, point_shape) that provides transport."""

    point_shape = (3,)

    def __init__(self):
        self.calls = 0

    def exp(self, p, v):
        return S2.exp(p, v)

    def log(self, p, q):
        return S2.log(p, q)

    def transport(self, p, q, v):
        self.calls += 1
        return _sphere_pt(np.asarray(p), S2.log(p, q), 1.0, np.asarray(v))


def test_manifold_transport_is_used():
    rng = np.random.default_rng(15)
    y = _geodesic_data(S2, rng, 6, 2.0, 0.2)
    user = _SphereWithTransport()
    a = fit_unrolled(user, np.arange(6.0), y, lam=0.1)
    b = fit_unrolled(S2, np.arange(6.0), y, lam=0.1)
    assert user.calls > 0
    s = np.linspace(0, 5, 40)
    assert np.max(S2.dist(a(s), b(s))) <= 1e-12


# ------------------------------------------------------------- batch and state
def test_batch_equals_loop():
    rng = np.random.default_rng(16)
    y = _geodesic_data(S2, rng, 7, 2.0, 0.2, (2, 3))
    t = np.cumsum(rng.uniform(0.5, 1.5, 7))
    w = rng.uniform(0.5, 2.0, 7)
    curve = fit_unrolled(S2, t, y, w, lam=0.2, passes=None)
    s = np.linspace(t[0], t[-1], 23)
    out = curve(s)
    assert out.shape == (23, 2, 3, 3) and not np.isnan(out).any()
    for i in range(2):
        for j in range(3):
            single = fit_unrolled(S2, t, y[:, i, j], w, lam=0.2, passes=None)
            # The batch stops at the slowest member: compare at the fixed point.
            assert np.max(S2.dist(single(s), out[:, i, j])) <= 1e-9


def test_state_round_trip():
    rng = np.random.default_rng(17)
    y = _geodesic_data(SO3, rng, 5, 1.5, 0.1)
    curve = fit_unrolled(SO3, np.arange(5.0), y, lam=0.1)
    copy = UnrolledBlendedSpline._from_state(SO3, curve._state())
    s = np.linspace(0, 4, 17)
    assert np.array_equal(copy(s), curve(s))
    assert np.array_equal(copy.reference_points, curve.reference_points)
    assert "unrolled" in repr(curve)


# -------------------------------------------------------------------- validation
def test_validation():
    y = _circle(CIRCLE_DEG)
    t = np.arange(5.0)
    with pytest.raises(ValueError, match="`t` must be strictly increasing"):
        fit_unrolled(S1, t[::-1], y, lam=1.0)
    with pytest.raises(ValueError, match="`y` must have shape"):
        fit_unrolled(S1, t, y[:4], lam=1.0)
    with pytest.raises(ValueError, match="`y` must lie on"):
        fit_unrolled(S1, t, 2 * y, lam=1.0)
    with pytest.raises(ValueError, match="`w` must be finite and > 0"):
        fit_unrolled(S1, t, y, -np.ones(5), lam=1.0)
    with pytest.raises(ValueError, match="`lam` must be >= 0"):
        fit_unrolled(S1, t, y, lam=-1.0)
    with pytest.raises(ValueError, match="`lam` must be given"):
        fit_unrolled(S1, t, y)
    with pytest.raises(ValueError, match="`passes` must be >= 0"):
        fit_unrolled(S1, t, y, lam=1.0, passes=-1)
    with pytest.raises(TypeError, match="`passes` must be an integer"):
        fit_unrolled(S1, t, y, lam=1.0, passes=2.5)
    with pytest.raises(ValueError, match="`tol` must be >= 0"):
        fit_unrolled(S1, t, y, lam=1.0, tol=-1.0)
    with pytest.raises(TypeError, match="`tol` must be a real number"):
        fit_unrolled(S1, t, y, lam=1.0, tol="small")
    with pytest.raises(TypeError, match="`accelerate` must be a bool"):
        fit_unrolled(S1, t, y, lam=1.0, accelerate=1)


def test_cut_locus_warning():
    y = np.array([[1.0, 0.0], [-1.0, 0.0], [1.0, 0.0]])
    with pytest.warns(manifit.CutLocusWarning, match="cut locus"):
        fit_unrolled(S1, np.arange(3.0), y, lam=0.1)


def test_lam_none_coarse_first_scan_finds_the_full_scan_choice():
    """From COARSE_MIN points on, lam=None scans every 8th grid value first and
    settles with 3 scores; the choice is the one of the full default grid."""
    from manifit.selection import _developed
    from manifit.selection._search import _default_grid

    rng = np.random.default_rng(21)
    n1 = _developed.COARSE_MIN + 500
    t = np.arange(float(n1))
    a = np.cumsum(rng.normal(0.0, 0.02, (n1, 2)), axis=0)
    y = np.stack([np.cos(a[:, 0]) * np.cos(a[:, 1]), np.cos(a[:, 0]) * np.sin(a[:, 1]),
                  np.sin(a[:, 0])], -1)
    y = S2.projection(y + 0.01 * rng.standard_normal(y.shape))
    lam, lams, scores = manifit.select_lam(S2, t, y, method="unrolled")
    full, _, _ = manifit.select_lam(S2, t, y, method="unrolled",
                                    lams=_default_grid(t, np.ones(n1)))
    assert lams.shape == scores.shape and lams[0] <= lam <= lams[-1]
    assert abs(lam / full - 1.0) <= 2e-2
