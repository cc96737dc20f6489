"""End conditions (``bc_type``): against SciPy's CubicSpline in R^m (with the
concrete cases of SciPy's own CubicSpline and make_interp_spline tests), on
manifolds through the Euclidean weights, and their validation."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicSpline, make_smoothing_spline
from scipy.spatial.transform import Rotation

import manifit
from manifit.engine import BoundaryFactor, SplineFactor
from manifit.manifolds import SO, Euclidean, Quaternions, Sphere

SO3, S2 = SO(3), Sphere(2)
#: Methods whose curve on R^m is the cubic spline itself.
SPLINE_METHODS = ("blend", "tangent", "bezier", "bezier-midpoint", "unrolled")
#: Every method that lifts the data with the Euclidean weights.
WEIGHT_METHODS = SPLINE_METHODS + ("bl1", "bl2")


def rel_err(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def assert_equals_cubic_spline(curve, cs, t, rtol=1e-12):
    """Values, velocities and accelerations of `curve` and SciPy's `cs` at knots,
    midpoints and a fine grid, relative to the largest value of each."""
    s = np.unique(np.concatenate([t, 0.5 * (t[1:] + t[:-1]), np.linspace(t[0], t[-1], 97)]))
    for nu in (0, 1, 2):
        ours = curve(s, nu, extrapolate=True)
        ref = cs(s, nu).reshape(ours.shape)
        assert np.isfinite(ours).all()
        assert np.max(np.abs(ours - ref)) <= rtol * max(1.0, np.max(np.abs(ref))), nu


def scipy_spelling(bc):
    """Our spelling of a bc_type, as CubicSpline takes it (lists of pairs become pairs)."""
    if isinstance(bc, str):
        return bc
    return tuple(e[0] if isinstance(e, list) else e for e in bc)


# ------------------------------------------------------- R^m: SciPy's own test cases
# scipy/interpolate/tests/test_polyint.py::TestCubicSpline::test_general
X_GENERAL = np.array([-1, 0, 0.5, 2, 4, 4.5, 5.5, 9])
Y_GENERAL = np.array([0, -0.5, 2, 3, 2.5, 1, 1, 0.5])


def _all_bc(shape):
    first, second = np.full(shape, 2.0), np.full(shape, -1.0)
    return ["not-a-knot", "natural", "clamped", (1, first), (2, second)]


def _knots_needed(bc):
    ends = (bc, bc) if isinstance(bc, str) else bc
    k = sum(isinstance(e, str) and e == "not-a-knot" for e in ends)
    return {0: 2, 1: 3, 2: 4}[k]


@pytest.mark.parametrize("n", [2, 3, 8])
@pytest.mark.parametrize("batch", [False, True])
def test_scipy_general_cases(n, batch):
    """Every pair of end conditions of SciPy's test_general, scalar and batched data
    (SciPy's Y of shape (2, n, 2) along axis 1), equal to CubicSpline; not-a-knot
    with too few points is refused as make_interp_spline refuses it."""
    x = X_GENERAL[:n]
    if batch:
        Y = np.empty((2, n, 2))
        Y[0, :, 0], Y[0, :, 1] = Y_GENERAL[:n], Y_GENERAL[:n] - 1
        Y[1, :, 0], Y[1, :, 1] = Y_GENERAL[:n] + 2, Y_GENERAL[:n] + 3
        y = np.moveaxis(Y, 1, 0)[..., None]                  # (n, 2, 2, 1): points of R^1
    else:
        y = Y_GENERAL[:n, None]
    bcs = _all_bc(y.shape[1:])
    pairs = [(b, b) for b in bcs[:3]] + [(a, b) for a in bcs for b in bcs]
    for bc in pairs:
        spelled = bc[0] if bc[0] is bc[1] and isinstance(bc[0], str) else bc
        if n < _knots_needed(bc):
            with pytest.raises(ValueError, match=r"`t` must have at least \d entries for bc_type"):
                manifit.make_interp_spline(Euclidean(1), x, y, bc_type=spelled)
            continue
        curve = manifit.make_interp_spline(Euclidean(1), x, y, bc_type=spelled, method="blend")
        assert_equals_cubic_spline(curve, CubicSpline(x, y, bc_type=spelled), x)


@pytest.mark.parametrize("n", [2, 3, 5])
def test_scipy_periodic_cases(n):
    """test_periodic: cos on [0, 2 pi] and its batched form; values, velocity and
    acceleration close at the seam (SciPy's check_correctness)."""
    x = np.linspace(0, 2 * np.pi, n)
    y = np.cos(x)
    y[-1] = y[0]                        # cos(2 pi) is y[0] to rounding, as SciPy needs
    curve = manifit.make_interp_spline(Euclidean(1), x, y[:, None], bc_type="periodic")
    assert_equals_cubic_spline(curve, CubicSpline(x, y[:, None], bc_type="periodic"), x)
    for nu in (0, 1, 2):
        assert abs(curve(x[0], nu) - curve(x[-1], nu, extrapolate=True))[0] <= 1e-14
    Y = np.stack([y, y + 2, y - 1, y + 5], axis=-1).reshape(n, 2, 2)
    curve = manifit.make_interp_spline(Euclidean(2), x, Y, bc_type="periodic")
    assert_equals_cubic_spline(curve, CubicSpline(x, Y, bc_type="periodic"), x)


def test_scipy_periodic_gh_11758():
    """test_second_derivative_continuity_gh_11758 (C^2 continuity of a periodic
    spline on 21 uneven knots) and periodic extrapolation."""
    x = np.array([0.9, 1.3, 1.9, 2.1, 2.6, 3.0, 3.9, 4.4, 4.7, 5.0, 6.0,
                  7.0, 8.0, 9.2, 10.5, 11.3, 11.6, 12.0, 12.6, 13.0, 13.3])
    y = np.array([1.3, 1.5, 1.85, 2.1, 2.6, 2.7, 2.4, 2.15, 2.05, 2.1,
                  2.25, 2.3, 2.25, 1.95, 1.4, 0.9, 0.7, 0.6, 0.5, 0.4, 1.3])
    cs = CubicSpline(x, y, bc_type="periodic", extrapolate="periodic")
    curve = manifit.make_interp_spline(Euclidean(1), x, y[:, None], bc_type="periodic")
    assert_equals_cubic_spline(curve, cs, x)
    s = np.linspace(-20.0, 40.0, 301)
    for nu in (0, 1, 2):                 # the default extrapolation of a periodic fit
        assert rel_err(curve(s, nu)[:, 0], cs(s, nu)) <= 1e-12
    assert curve.bc_type == ("periodic", "periodic")


def test_scipy_periodic_three_points():
    """test_three_points: the derivative is -48 at every knot; and
    test_periodic_three_points_multidim."""
    x = np.array([1.0, 2.75, 3.0])
    y = np.array([1.0, 15.0, 1.0])
    curve = manifit.make_interp_spline(Euclidean(1), x, y[:, None], bc_type="periodic")
    np.testing.assert_allclose(curve(x, 1, extrapolate=True)[:, 0], [-48.0, -48.0, -48.0],
                               rtol=1e-13)
    x = np.array([0.0, 1.0, 3.0])
    y = np.array([[0.0, 1.0], [1.0, 0.0], [0.0, 1.0]])
    curve = manifit.make_interp_spline(Euclidean(2), x, y, bc_type="periodic")
    assert_equals_cubic_spline(curve, CubicSpline(x, y, bc_type="periodic"), x)


def test_scipy_small_dx():
    """test_small_dx: 100 sorted uniform times (h_min = 1.1e-4), data near 1e4,
    not-a-knot.  The tangent-space method (offset-free controls) equals
    CubicSpline to 1e-12 in values and derivatives; the blend's values too, its
    derivatives to the rounding of its absolute controls, eps |y| / h^nu (its
    documented limit, the same with natural ends)."""
    rs = np.random.RandomState(0)
    x = np.sort(rs.uniform(size=100))
    y = 1e4 + rs.uniform(size=100)
    cs = CubicSpline(x, y[:, None])
    tangent = manifit.make_interp_spline(Euclidean(1), x, y[:, None], bc_type="not-a-knot",
                                         method="tangent")
    assert_equals_cubic_spline(tangent, cs, x)
    blend = manifit.make_interp_spline(Euclidean(1), x, y[:, None], bc_type="not-a-knot")
    s = np.linspace(x[0], x[-1], 1001)
    assert rel_err(blend(s), cs(s)) <= 1e-14
    h = np.diff(x).min()
    for nu in (1, 2):
        assert np.max(np.abs(blend(s, nu) - cs(s, nu))) <= 100 * 2.2e-16 * 1e4 / h ** nu


def test_make_interp_spline_spellings():
    """SciPy's make_interp_spline tests: derivative lists per end (test_cubic_deriv,
    test_minimum_points_and_deriv), [(2, 0)] as natural, and periodic against
    CubicSpline (test_periodic_cubic, 3 random points included)."""
    xx = np.linspace(0.0, 2.0 * np.pi)
    yy = np.sin(xx)[:, None]
    curve = manifit.make_interp_spline(Euclidean(1), xx, yy, bc_type=([(1, [3.0])], [(1, [4.0])]))
    np.testing.assert_allclose(curve(xx), yy, atol=1e-14, rtol=1e-14)
    assert abs(curve(xx[0], 1)[0] - 3.0) <= 1e-13 and abs(curve(xx[-1], 1)[0] - 4.0) <= 1e-13
    nat = manifit.make_interp_spline(Euclidean(1), xx, yy, bc_type=([(2, [0.0])], [(2, [0.0])]))
    np.testing.assert_array_equal(nat(xx[:7]), manifit.make_interp_spline(Euclidean(1), xx, yy)(xx[:7]))
    assert nat.bc_type == ("natural", "natural")
    cube = manifit.make_interp_spline(Euclidean(1), [0.0, 1.0], [[0.0], [1.0]],
                                      bc_type=([(1, [0.0])], [(1, [3.0])]))
    s = np.linspace(0.0, 1.0, 21)
    np.testing.assert_allclose(cube(s)[:, 0], s ** 3, atol=1e-14, rtol=1e-14)
    per = manifit.make_interp_spline(Euclidean(1), xx, yy.copy(), bc_type="periodic")
    np.testing.assert_allclose(per(xx), CubicSpline(xx, np.sin(xx), bc_type="periodic")(xx)[:, None],
                               atol=1e-14)
    rs = np.random.RandomState(1234)
    x = np.sort(rs.random_sample(3) * 10)
    y = rs.random_sample(3) * 100
    y[0] = y[-1]
    per = manifit.make_interp_spline(Euclidean(1), x, y[:, None], bc_type="periodic")
    np.testing.assert_allclose(per(x)[:, 0], CubicSpline(x, y, bc_type="periodic")(x), atol=1e-12)


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1))
def test_every_kind_equals_cubic_spline(seed):
    """Random uneven times and batches, every kind and end pair, every method whose
    curve on R^m is the spline: CubicSpline(bc_type=...) to 1e-12 relative (the
    unrolled spline to 1e-10: its references are developed by prefix sums of the
    chain's edges, which round like that with natural ends too, 2e-11 at worst
    in a sweep of 60 data sets)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(4, 40))
    t = np.cumsum(rng.uniform(0.05, 2.0, n)) + rng.normal()
    batch = [(), (2,), (3, 1)][int(rng.integers(3))]
    m = int(rng.integers(1, 4))
    y = rng.normal(size=(n,) + batch + (m,)) * 10.0 ** rng.uniform(-2, 3)
    v0, v1 = rng.normal(size=(2,) + batch + (m,))
    bcs = ["natural", "not-a-knot", "clamped", "periodic", ((1, v0), (2, v1)),
           ("not-a-knot", (1, v1)), ((2, v0), "clamped")]
    bc = bcs[int(rng.integers(len(bcs)))]
    if bc == "periodic":
        y[-1] = y[0]
    cs = CubicSpline(t, y, bc_type=bc)
    for method in SPLINE_METHODS:
        curve = manifit.make_interp_spline(Euclidean(m), t, y, bc_type=bc, method=method)
        assert_equals_cubic_spline(curve, cs, t, 1e-10 if method == "unrolled" else 1e-12)


def test_kernels_off_equal():
    """The NumPy path (kernels off) gives the same curves."""
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.2, 1.0, 30))
    y = rng.normal(size=(30, 2))
    y[-1] = y[0]
    prev = manifit.set_kernels(False)
    try:
        off = [manifit.make_interp_spline(Euclidean(2), t, y, bc_type=bc)(t[:-1] + 0.3)
               for bc in ("periodic", "not-a-knot")]
    finally:
        manifit.set_kernels(prev)
    for bc, v in zip(("periodic", "not-a-knot"), off):
        np.testing.assert_allclose(v, CubicSpline(t, y, bc_type=bc)(t[:-1] + 0.3), rtol=1e-12,
                                   atol=1e-12)


# ---------------------------------------------------------------- R^m: smoothing
def _gram(t, f, g):
    a, b = f(t, 2), g(t, 2)
    h = np.diff(t)
    return np.sum(h * (2 * a[:-1] * b[:-1] + 2 * a[1:] * b[1:] + a[:-1] * b[1:] + a[1:] * b[:-1])) / 6


def penalised_reference(t, y, w, lam, bc):
    """The smoothing spline with `bc` by dense penalised least squares over the
    space of CubicSpline(t, g, bc_type=bc), g free (for "periodic" g[-1] = g[0]):
    an independent construction.  Returns a callable ``f(s, nu)``."""
    n1 = len(t)
    periodic = isinstance(bc, str) and bc == "periodic"
    homog = bc if isinstance(bc, str) else tuple(e if isinstance(e, str) else (e[0], 0.0)
                                                 for e in bc)
    basis = []
    for j in range(n1 - 1 if periodic else n1):
        e = np.zeros(n1)
        e[j] = 1.0
        if periodic and j == 0:
            e[-1] = 1.0
        basis.append(CubicSpline(t, e, bc_type=homog))
    f0 = CubicSpline(t, np.zeros(n1), bc_type=bc)
    P = np.array([[_gram(t, a, b) for b in basis] for a in basis])
    q = np.array([_gram(t, a, f0) for a in basis])
    B = np.array([b(t) for b in basis]).T
    g = np.linalg.solve(B.T @ (w[:, None] * B) + lam * P, B.T @ (w * y) - lam * q)
    return lambda s, nu=0: f0(s, nu) + sum(gj * b(s, nu) for gj, b in zip(g, basis))


@pytest.mark.parametrize("bc", ["clamped", "not-a-knot", "periodic", ((1, 0.7), (2, -0.3)),
                                ("not-a-knot", "natural")])
@pytest.mark.parametrize("lam", [1e-3, 0.1, 3.0])
def test_smoothing_with_end_conditions(bc, lam):
    """lam > 0: the minimiser of the smoothing objective over the cubic splines that
    meet the conditions, equal to the dense reference to its own accuracy (1e-10:
    checked on natural ends against make_smoothing_spline)."""
    rng = np.random.default_rng(7)
    t = np.sort(rng.uniform(0, 10, 14))
    y = rng.normal(size=14)
    w = rng.uniform(0.5, 2.0, 14)
    if bc == "periodic":
        y[-1] = y[0]
    ref = penalised_reference(t, y, w, lam, bc)
    scipy_nat = make_smoothing_spline(t, y, w=w, lam=lam)
    nat_ref = penalised_reference(t, y, w, lam, "natural")
    s = np.linspace(t[0], t[-1], 61)
    assert max(rel_err(nat_ref(s, nu), scipy_nat(s, nu)) for nu in (0, 1, 2)) <= 1e-10
    bcm = bc if isinstance(bc, str) else tuple(e if isinstance(e, str) else (e[0], [e[1]])
                                               for e in bc)
    for method in ("blend", "tangent"):
        curve = manifit.make_smoothing_spline(Euclidean(1), t, y[:, None], w=w, lam=lam,
                                              bc_type=bcm, method=method)
        for nu in (0, 1, 2):
            assert rel_err(curve(s, nu)[:, 0], ref(s, nu)) <= 1e-10, (method, nu)


def test_boundary_factor_weights_rows_sum_to_one():
    """The weights W + C A^T reproduce constants; the correction has zero row sums."""
    rng = np.random.default_rng(2)
    t = np.cumsum(rng.uniform(0.3, 1.5, 25))
    for lam in (0.0, 0.4):
        for kinds in (("periodic", "periodic"), ("not-a-knot", "first"), ("first", "second")):
            bf = BoundaryFactor(t, np.ones(25), lam, kinds)
            np.testing.assert_allclose(bf.weights().sum(axis=1), 1.0, atol=1e-14)
            assert np.max(np.abs(bf.A.sum(axis=0))) <= 1e-12 * np.max(np.abs(bf.A))


@pytest.mark.parametrize("lam", [0.0, 0.3, 30.0])
def test_boundary_factor_windows_equal_the_whole_problem(lam, monkeypatch):
    """600 uneven knots: the correction solved on a window at each end equals the
    one solved on all the data (to rounding), for every kind."""
    import manifit.engine._boundary as boundary

    rng = np.random.default_rng(8)
    t = np.cumsum(rng.uniform(0.3, 1.7, 600))
    w = rng.uniform(0.5, 2.0, 600)
    y = rng.normal(size=(600, 2))
    y[-1] = y[0]
    ends = rng.normal(size=(2, 2))
    for kinds in (("periodic", "periodic"), ("not-a-knot", "first"), ("first", "second")):
        windows = BoundaryFactor(t, w, lam, kinds)
        assert len(windows.support) < 500
        with monkeypatch.context() as mp:
            mp.setattr(boundary, "_start_width", lambda h, w, lam: 10 ** 9)
            whole = BoundaryFactor(t, w, lam, kinds)
        for name in ("Kg", "Kgam", "A"):
            a, b = getattr(windows, name), getattr(whole, name)
            assert np.max(np.abs(a - b)) <= 1e-14 * max(np.max(np.abs(b)), 1e-300)
        for a, b in zip(windows.knots(y, ends), whole.knots(y, ends)):
            assert np.max(np.abs(a - b)) <= 1e-14 * np.max(np.abs(b))


# ----------------------------------------------------------------------- manifolds
def _loop(n, rng):
    t = np.sort(np.r_[0.0, rng.uniform(0, 1, n - 2), 1.0]) * 7.0
    a = 2 * np.pi * (t - t[0]) / (t[-1] - t[0])
    r = 0.6 + 0.2 * np.sin(2 * a)
    sphere = np.stack([np.sin(r) * np.cos(a), np.sin(r) * np.sin(a), np.cos(r)], -1)
    rot = Rotation.from_rotvec(np.stack([0.8 * np.sin(a), 0.5 * np.sin(2 * a),
                                         0.3 * np.cos(a) - 0.3], -1)).as_matrix()
    sphere[-1], rot[-1] = sphere[0], rot[0]
    return t, sphere, rot


def _seam(curve, t):
    return [float(np.max(np.abs(curve(t[0], nu) - curve(t[-1], nu, extrapolate=True))))
            for nu in (0, 1, 2)]


@pytest.mark.parametrize("M", [S2, SO3], ids=["S2", "SO3"])
def test_periodic_closes_on_manifolds(M):
    """A closed loop: value, velocity and covariant acceleration close at the seam
    to 1e-9 for the C^2 methods (blend and tangent at lam = 0, tangent smoothing);
    value and velocity for the C^1 ones (Bezier, Bezier-like); the curve still
    interpolates."""
    t, sphere, rot = _loop(25, np.random.default_rng(0))
    y = sphere if M is S2 else rot
    for method, lam, orders in [("blend", 0.0, 3), ("tangent", 0.0, 3), ("tangent", 0.05, 3),
                                ("blend", 0.05, 2), ("bezier", 0.0, 2), ("bezier-midpoint", 0.0, 2),
                                ("bl1", 0.0, 2), ("bl2", 0.0, 2)]:
        curve = manifit.make_smoothing_spline(M, t, y, lam=lam, bc_type="periodic", method=method)
        assert max(_seam(curve, t)[:orders]) <= 1e-9, (method, lam)
        if lam == 0:
            assert np.max(M.dist(curve(t[:-1]), y[:-1])) <= 1e-12
    natural = manifit.make_interp_spline(M, t, y, method="blend")
    assert _seam(natural, t)[1] > 1e-3              # natural ends do not close


def test_clamped_reproduces_a_uniform_rotation():
    """The velocity of a uniform rotation at both ends (ambient R hat(omega), or the
    body angular velocity omega): the fit is that rotation to 1e-9 rad, on SO(3)
    and on unit quaternions, for every method that is the spline on R^m."""
    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(0, 5, 30))
    om = np.array([0.3, -0.5, 0.4])
    r0 = Rotation.from_rotvec([0.2, 0.1, -0.3])

    def truth(s):
        return r0 * Rotation.from_rotvec(np.outer(s - t[0], om))

    s = np.linspace(t[0], t[-1], 157)
    y = truth(t).as_matrix()
    ambient = ((1, y[0] @ _hat(om)), (1, y[-1] @ _hat(om)))
    for method in SPLINE_METHODS:
        for bc in (ambient, ((1, om), (1, om))):
            curve = manifit.make_interp_spline(SO3, t, y, bc_type=bc, method=method)
            assert np.max(SO3.dist(curve(s), truth(s).as_matrix())) <= 1e-9 / np.sqrt(2), method
            np.testing.assert_allclose(manifit.angular_velocity(curve, [t[0], t[-1]]),
                                       [om, om], atol=1e-9)
    Q = Quaternions()
    curve = manifit.make_interp_spline(Q, t, truth(t), bc_type=((1, om), (1, om)))
    err = (truth(s).inv() * manifit.manifolds.to_rotation(curve(s))).magnitude()
    assert np.max(err) <= 1e-9


def _hat(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def test_not_a_knot_and_clamped_reproduce_a_cubic_geodesic():
    """Data on one geodesic with a cubic phase phi(t): in every tangent space the
    lifted data are that cubic, which not-a-knot and clamped (with phi' at the
    ends) reproduce exactly and natural does not (on SO(3) and S^2)."""
    rng = np.random.default_rng(1)
    t = np.sort(rng.uniform(0, 5, 30))
    s = np.linspace(t[0], t[-1], 157)

    def phi(x):
        return 0.3 * x + 0.05 * x ** 2 - 0.02 * x ** 3

    def dphi(x):
        return 0.3 + 0.1 * x - 0.06 * x ** 2

    axis = np.array([1.0, 2.0, -1.0]) / np.sqrt(6.0)
    r0 = Rotation.from_rotvec([0.2, 0.1, -0.3]).as_matrix()

    def rot(x):
        return r0 @ Rotation.from_rotvec(np.outer(phi(x), axis)).as_matrix()

    p, u = np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.6, 0.8])

    def sph(x):
        return np.cos(phi(x))[:, None] * p + np.sin(phi(x))[:, None] * u

    def sph_vel(x):
        return dphi(x) * (-np.sin(phi(x)) * p + np.cos(phi(x)) * u)

    cases = [(SO3, rot, ((1, dphi(t[0]) * axis), (1, dphi(t[-1]) * axis))),
             (S2, sph, ((1, sph_vel(t[0])), (1, sph_vel(t[-1]))))]
    for M, f, clamped in cases:
        for method in SPLINE_METHODS:
            for bc in ("not-a-knot", clamped, ("not-a-knot", clamped[1])):
                curve = manifit.make_interp_spline(M, t, f(t), bc_type=bc, method=method)
                assert np.max(M.dist(curve(s), f(s))) <= 1e-9, (M, method)
            natural = manifit.make_interp_spline(M, t, f(t), method=method)
            assert np.max(M.dist(natural(s), f(s))) > 1e-5


@pytest.mark.parametrize("method", ("blend", "tangent", "bezier", "bezier-midpoint", "bl1", "bl2"))
def test_tangent_vectors_are_the_weights_applied_to_the_lifted_data(method):
    """Every method that lifts the data directly with the Euclidean weights keeps, in
    each tangent space, the rows of the weights with end conditions, W + C A^T,
    applied to the logs of the data, plus the end velocity lifted by d(log) (here
    by central differences of log), on S^2."""
    rng = np.random.default_rng(4)
    n = 12
    t = np.cumsum(rng.uniform(0.4, 1.2, n))
    y = S2.projection(np.array([1.0, 0.2, 0.1]) + 0.3 * rng.normal(size=(n, 3)))
    v0 = np.cross(y[0], [0.3, -0.2, 0.5])
    curve = manifit.make_interp_spline(S2, t, y, bc_type=((1, v0), "not-a-knot"), method=method,
                                       tol=0.0)
    bf = BoundaryFactor(t, np.ones(n), 0.0, ("first", "not-a-knot"))
    W, B = bf.weights(), bf.end_controls()
    if method == "blend":
        rows = 2 * np.arange(n)[:, None] - 2 + np.arange(6)
        rows = rows[(rows >= 0) & (rows <= 2 * n - 1)]
    elif method == "tangent":
        rows = np.arange(2 * n)
    else:
        rows = np.arange(2 * n)          # rows 2i, 2i+1 at d_i
    refs = curve.reference_index
    expect = np.empty_like(curve.tangent_vectors)
    d = 1e-5
    for k, (i, r) in enumerate(zip(refs, rows)):
        p = curve.reference_point if i < 0 else y[i]
        lifted = (S2.log(p, S2.exp(y[0], d * v0)) - S2.log(p, S2.exp(y[0], -d * v0))) / (2 * d)
        expect[k] = W[r] @ S2.log(p, y) + B[r, 0] * lifted
    np.testing.assert_allclose(curve.tangent_vectors, expect, atol=1e-9)


@pytest.mark.parametrize("M", [S2, SO3], ids=["S2", "SO3"])
def test_windowed_lift_equals_dense(M):
    """400 data: the linear-time windowed lift (tol = 1e-15, compiled kernels; SO(3)
    with body vectors) and the dense one (tol = 0) agree to rounding, for every
    kind at lam = 0 and lam = 0.5."""
    rng = np.random.default_rng(5)
    n = 400
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    a = 2 * np.pi * (t - t[0]) / (t[-1] - t[0])
    if M is S2:
        r = 0.6 + 0.2 * np.sin(2 * a)
        y = np.stack([np.sin(r) * np.cos(a), np.sin(r) * np.sin(a), np.cos(r)], -1)
        vel = (np.cross(y[0], [0.1, 0.2, 0.3]), np.cross(y[-2], [0.3, -0.1, 0.2]))
    else:
        y = Rotation.from_rotvec(np.stack([0.8 * np.sin(a), 0.5 * np.sin(3 * a),
                                           0.3 * np.cos(a) - 0.3], -1)).as_matrix()
        vel = (y[0] @ _hat([0.1, 0.2, 0.3]), y[-2] @ _hat([-0.2, 0.0, 0.1]))
    y[-1] = y[0]
    for bc, lam in [("periodic", 0.0), ("periodic", 0.5), ("not-a-knot", 0.5),
                    ("clamped", 0.0), (((1, vel[0]), (1, vel[1])), 0.0)]:
        yy = y if bc == "periodic" else y[:-1]
        tt = t if bc == "periodic" else t[:-1]
        for method in ("blend", "bezier"):
            fast = manifit.make_smoothing_spline(M, tt, yy, lam=lam, bc_type=bc, method=method)
            dense = manifit.make_smoothing_spline(M, tt, yy, lam=lam, bc_type=bc, method=method,
                                                  tol=0.0)
            assert np.max(np.abs(fast.tangent_vectors - dense.tangent_vectors)) <= 1e-13


def test_end_velocity_of_the_curve():
    """On S^2 the curve's velocity at the ends is the given tangent vector."""
    rng = np.random.default_rng(6)
    t = np.cumsum(rng.uniform(0.4, 1.2, 10))
    y = S2.projection(np.array([0.2, 1.0, 0.1]) + 0.4 * rng.normal(size=(10, 3)))
    v0, v1 = np.cross(y[0], [0.3, -0.2, 0.5]), np.cross(y[-1], [-0.1, 0.4, 0.2])
    for method in SPLINE_METHODS:
        curve = manifit.make_interp_spline(S2, t, y, bc_type=((1, v0), (1, v1)), method=method)
        assert np.max(np.abs(curve(t[0], 1) - v0)) <= 1e-9
        assert np.max(np.abs(curve(t[-1], 1) - v1)) <= 1e-9
        zero = manifit.make_smoothing_spline(S2, t, y, lam=0.3, bc_type="clamped", method=method)
        assert np.max(np.abs(zero([t[0], t[-1]], 1))) <= 1e-9


# ---------------------------------------------------------------------- validation
def _fit(bc, M=Euclidean(2), n=6, lam=0.0, y=None, method="blend", **kw):
    t = np.arange(float(n))
    if y is None:
        y = np.random.default_rng(0).normal(size=(n, 2))
    return manifit.make_smoothing_spline(M, t, y, lam=lam, bc_type=bc, method=method, **kw)


@pytest.mark.parametrize("bc, match", [
    ("not-a-typo", r"`bc_type` must be one of 'natural', 'not-a-knot', 'clamped', 'periodic'"),
    (None, r"`bc_type` must be a string or a pair \(start, end\); got None"),
    (("periodic", "clamped"), r"`bc_type` must be 'periodic' at both ends at once"),
    (((1, 0), ), r"`bc_type` must be one of .* or a pair"),
    ((0.0, 0.0), r"`bc_type\[0\]` must be 'natural', 'clamped', 'not-a-knot', a pair"),
    ((1, 0.0), r"`bc_type\[0\]` must be"),
    (((2, [0, 0]), (3, [1, 1])), r"`bc_type\[1\]` must have derivative order 1 or 2"),
    (("clamped", [(1, [0, 0]), (2, [0, 0])]), r"`bc_type\[1\]` must give one condition per end"),
    (("clamped", "Natural"), r"`bc_type\[1\]` must be 'natural', 'clamped'"),
    (("clamped", (1, 0)), r"`bc_type\[1\]` must have the shape of one data point, "
                          r"y.shape\[1:\] = \(2,\); got shape \(\)"),
    (("clamped", (1, [0, 0, 0])), r"got shape \(3,\)"),
    (("clamped", (1, [[0, 0]])), r"got shape \(1, 2\)"),
    (("clamped", (1, [0, np.nan])), r"`bc_type\[1\]` must be finite"),
    (("clamped", (1, "ab")), r"`bc_type\[1\]` must be array_like of real numbers"),
])
def test_bad_bc_type(bc, match):
    err = TypeError if "array_like" in match else ValueError
    with pytest.raises(err, match=match):
        _fit(bc)


def test_periodic_data_must_close():
    y = np.random.default_rng(0).normal(size=(6, 2, 2))
    y[-1] = y[0]
    y[-1, 1, 0] += 1e-6
    with pytest.raises(ValueError, match=r"`y` must close for bc_type='periodic': y\[-1\] must "
                                         r"equal y\[0\] to within 1e-09 relative; they are "
                                         r"1e-06 apart \(batch index \(1,\)\)"):
        _fit("periodic", y=y)
    loop = S2.projection(np.random.default_rng(1).normal(size=(6, 3)))
    with pytest.raises(ValueError, match=r"`y` must close .* to within 1e-09; they are"):
        _fit("periodic", M=S2, y=loop)
    loop[-1] = S2.exp(loop[0], np.cross(loop[0], [0, 0, 1e-10]))   # within the tolerance
    curve = _fit("periodic", M=S2, y=loop)
    assert np.max(np.abs(curve(5.0, extrapolate=True) - curve(0.0))) <= 1e-15


@pytest.mark.parametrize("bc, n, need", [("not-a-knot", 3, 4), (("not-a-knot", "clamped"), 2, 3)])
def test_too_few_points_for_not_a_knot(bc, n, need):
    with pytest.raises(ValueError, match=rf"`t` must have at least {need} entries for "
                                         r"bc_type = .* \(the third derivative is made continuous"):
        _fit(bc, n=n)


def test_end_vectors_on_manifolds():
    y = S2.projection(np.random.default_rng(2).normal(size=(6, 3)))
    with pytest.raises(ValueError, match=r"`bc_type\[0\]` must be a tangent vector of Sphere\(2\) "
                                         r"at the data point at t\[0\]"):
        _fit(((1, y[0] + np.cross(y[0], [1, 0, 0])), "natural"), M=S2, y=y)
    with pytest.raises(ValueError, match=r"`bc_type\[1\]` must be zero on Sphere\(2\): a second "
                                         r"derivative in a tangent space"):
        _fit(("natural", (2, np.cross(y[-1], [1, 0, 0]))), M=S2, y=y)
    with pytest.raises(ValueError, match=r"`bc_type\[0\]` must be zero \(or `lam` = 0\) on "
                                         r"Sphere\(2\).*got lam = 0.1"):
        _fit(((1, np.cross(y[0], [1, 0, 0])), "natural"), M=S2, y=y, lam=0.1)
    with pytest.raises(ValueError, match=r"y.shape\[1:\] = \(3, 3\) \(or \(3,\) for the body "
                                         r"angular velocity\); got shape \(4,\)"):
        _fit(((1, [0, 0, 0, 1.0]), "natural"), M=SO3, y=Rotation.random(6, random_state=0).as_matrix())
    rot = Rotation.random(6, random_state=0).as_matrix()
    with pytest.raises(ValueError, match=r"`bc_type\[1\]` must be a tangent vector of SO\(3\) at "
                                         r"the data point at t\[-1\].*R hat\(omega\)"):
        _fit(("natural", (1, _hat([0.1, 0.2, 0.3]))), M=SO3, y=rot)   # hat(w), not R hat(w)
    # zero second derivatives are natural ends, and zero velocities clamped, at any lam
    assert _fit(("natural", (2, np.zeros(3))), M=S2, y=y, lam=0.1).bc_type == ("natural", "natural")
    assert _fit(((1, np.zeros(3)), "natural"), M=S2, y=y, lam=0.1).bc_type == ("clamped", "natural")


def test_lam_none_and_inf():
    with pytest.raises(ValueError, match=r"`bc_type` must be 'natural' when `lam` is None"):
        _fit("not-a-knot", lam=None, n=12)
    assert _fit(("natural", [(2, [0, 0])]), lam=None, n=12).bc_type == ("natural", "natural")
    with pytest.raises(ValueError, match=r"`lam` must be finite with bc_type = 'periodic'"):
        y = np.random.default_rng(0).normal(size=(6, 2))
        y[-1] = y[0]
        _fit("periodic", lam=np.inf, y=y)


def test_every_fitter_takes_bc():
    """The one path of bc_type: every registered fitter takes ``bc=``."""
    import inspect

    from manifit.methods import REGISTRY, get_fitter

    for name in REGISTRY:
        assert "bc" in inspect.signature(get_fitter(name)).parameters, name


def test_methods_that_refuse():
    """Methods that cannot honour a bc_type name it and themselves."""
    a = np.linspace(0.0, 2.0, 6)
    circle = np.stack([np.cos(a), np.sin(a)], -1)
    with pytest.raises(ValueError, match=r"`bc_type` must be 'natural' for method='unwrap'"):
        _fit("clamped", M=Sphere(1), y=circle, method="unwrap")
    # the minimiser of (1) has natural ends: other conditions are the blend's
    v, b = _fit("not-a-knot", method="variational"), _fit("not-a-knot", method="blend")
    assert type(v) is type(b) and np.array_equal(v(np.linspace(0, 5, 11)), b(np.linspace(0, 5, 11)))
    t, sphere, _ = _loop(12, np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"`bc_type` must be 'natural', 'clamped', 'not-a-knot' "
                                         r"or given end derivatives for method='unrolled' \(its "
                                         r"data are developed along the open chain"):
        manifit.make_interp_spline(S2, t, sphere, bc_type="periodic", method="unrolled")
    with pytest.raises(ValueError, match=r"`bc_type` must be 'natural' for method='unrolled' \(on "
                                         r".* the banded solve carried by transport"):
        manifit.fit_unrolled(S2, t, sphere, lam=0.0, bc_type="not-a-knot", _lift="transported")
    y = np.random.default_rng(0).normal(size=(6, 2))
    y[-1] = y[0]
    curve = _fit("periodic", y=y, method="unrolled")      # flat: the development closes
    assert _seam(curve, np.arange(6.0))[1] <= 1e-12


def test_held_out_on_a_pose_trajectory():
    """The hand-held camera fixture (150 poses, TUM's four decimals): fitted on the
    even knots, scored on the odd ones.  Translations: manifit's natural and
    not-a-knot predictions are CubicSpline's; rotations: the blend with either
    end is within 3 % of RotationSpline's held-out error, and the ends differ."""
    from _trajectory import handheld_tum, parse_tum
    from scipy.spatial.transform import RotationSpline

    t, q, p = parse_tum(handheld_tum())
    fit, held = np.arange(0, 150, 2), np.arange(1, 149, 2)
    for bc in ("natural", "not-a-knot"):
        ours = manifit.make_interp_spline(Euclidean(3), t[fit], p[fit], bc_type=bc)(t[held])
        assert rel_err(ours, CubicSpline(t[fit], p[fit], bc_type=bc)(t[held])) <= 1e-12
    rot = Rotation.from_quat(q)
    truth = rot[held]
    ref = np.sqrt(np.mean((RotationSpline(t[fit], rot[fit])(t[held]).inv() * truth).magnitude() ** 2))
    errs = []
    for bc in ("natural", "not-a-knot"):
        curve = manifit.make_interp_spline(SO3, t[fit], rot[fit].as_matrix(), bc_type=bc)
        e = (Rotation.from_matrix(curve(t[held])).inv() * truth).magnitude()
        errs.append(e)
        assert abs(np.sqrt(np.mean(e ** 2)) / ref - 1.0) <= 0.03
    assert np.max(np.abs(errs[0] - errs[1])) > 1e-6


def test_curve_files_keep_the_end_conditions(tmp_path):
    """A saved periodic curve loads with its end conditions and extrapolates
    periodically."""
    t, sphere, _ = _loop(12, np.random.default_rng(0))
    curve = manifit.make_interp_spline(S2, t, sphere, bc_type="periodic")
    path = tmp_path / "loop.npz"
    curve.save(path)
    back = manifit.load(path)
    assert back.bc_type == ("periodic", "periodic")
    s = np.array([-3.0, 1.0, 9.5, 20.0])
    np.testing.assert_array_equal(back(s), curve(s))
    np.testing.assert_allclose(back(s), curve(s - t[-1] + t[0]), atol=1e-15)


@pytest.mark.parametrize("method", ["blend", "unrolled", "bezier", "tangent"])
def test_kernels_off_on_so3(method):
    """SO(3): the compiled lifts (body vectors, the developed lift) and the NumPy
    path give the same curve with end conditions."""
    rng = np.random.default_rng(9)
    t = np.cumsum(rng.uniform(0.5, 1.5, 60))
    a = 2 * np.pi * (t - t[0]) / (t[-1] - t[0])
    R = Rotation.from_rotvec(np.stack([0.8 * np.sin(a), 0.5 * np.sin(3 * a),
                                       0.3 * np.cos(a) - 0.3], -1)).as_matrix()
    bc = ((1, R[0] @ _hat([0.1, 0.2, 0.3])), "not-a-knot")
    s = np.linspace(t[0], t[-1], 301)
    on = manifit.make_interp_spline(SO3, t, R, bc_type=bc, method=method)
    prev = manifit.set_kernels(False)
    try:
        off = manifit.make_interp_spline(SO3, t, R, bc_type=bc, method=method)
    finally:
        manifit.set_kernels(prev)
    for nu in (0, 1):
        assert np.max(np.abs(on(s, nu) - off(s, nu))) <= 1e-13
