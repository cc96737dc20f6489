"""Choosing lam by cross-validation: the hat diagonal against the dense smoother
matrix, GCV against SciPy's make_smoothing_spline(lam=None), the leave-one-out
identity against exact refits, and held-out errors on S^2 and SO(3)."""

import numpy as np
import pytest
from scipy.interpolate import make_smoothing_spline as scipy_spline
from scipy.spatial.transform import Rotation

import manifit
from _util import uneven_times
from manifit import selection as _gcv
from manifit.engine import SplineFactor as _Smoother
from manifit.selection import _criteria
from manifit.selection import cross_validate, hat_diagonal, select_lam
from manifit.manifolds import SO, Euclidean, Sphere


def _dense_hat(t, w, lam):
    return _Smoother(t, w, lam).values(np.eye(len(t)))


def _unit(t, w):
    return np.mean(np.diff(t)) ** 3 / np.mean(1.0 / w)


class _PlainR:
    """Euclidean space as a user object: not a manifit Euclidean, so every score
    takes the general path (fits through make_smoothing_spline, exact refits)."""

    def __init__(self, m):
        self.point_shape = (m,)

    def exp(self, p, v):
        return np.asarray(p) + np.asarray(v)

    def log(self, p, q):
        return np.asarray(q) - np.asarray(p)


def _noisy_sine(rng, n, noise=0.1, m=1, lo=0.1, hi=1.9):
    t = uneven_times(rng, n, lo, hi) / 10
    y = np.sin(3 * t)[:, None] + 0.3 * np.arange(m) + noise * rng.standard_normal((n, m))
    w = rng.uniform(0.5, 2.0, n)
    return t, y, w


# ---------------------------------------------------------------------- hat diagonal
@pytest.mark.parametrize("n", [3, 4, 5, 8, 23])
@pytest.mark.parametrize("c", [1e-6, 1e-2, 1.0, 1e2, 1e6])
def test_hat_diagonal_equals_dense(n, c):
    rng = np.random.default_rng(n)
    t = uneven_times(rng, n, 0.05, 2.0)
    w = rng.uniform(0.3, 3.0, n)
    lam = c * _unit(t, w)
    S = _dense_hat(t, w, lam)
    s = hat_diagonal(t, w, lam)
    np.testing.assert_allclose(s, np.diag(S), rtol=0, atol=1e-12)
    c_ = _Smoother(t, w, lam).complement()            # the criteria use 1 - S_ii directly
    np.testing.assert_allclose(c_, 1 - np.diag(S), rtol=1e-9, atol=1e-15)


def test_hat_diagonal_limits():
    rng = np.random.default_rng(1)
    t = uneven_times(rng, 9)
    w = rng.uniform(0.5, 2.0, 9)
    np.testing.assert_array_equal(hat_diagonal(t, w, 0.0), np.ones(9))          # S = I
    line = hat_diagonal(t, w, np.inf)
    np.testing.assert_allclose(line, np.diag(_dense_hat(t, w, np.inf)), atol=1e-14)
    assert line.sum() == pytest.approx(2.0, abs=1e-13)                          # trace 2
    unit = _unit(t, w)
    np.testing.assert_allclose(hat_diagonal(t, w, 1e-9 * unit), 1.0, atol=1e-8)
    np.testing.assert_allclose(hat_diagonal(t, w, 1e9 * unit), line, atol=1e-6)
    np.testing.assert_array_equal(hat_diagonal([0.0, 1.0], None, 3.0), [1.0, 1.0])  # 2 points
    assert hat_diagonal(t, None, 1.0).shape == (9,)


def test_hat_diagonal_large_n_against_probed_columns():
    """n = 20000: no dense matrix; a few columns S e_j by the (refined) engine."""
    rng = np.random.default_rng(2)
    n = 20000
    t = uneven_times(rng, n, 0.2, 1.8)
    w = rng.uniform(0.5, 2.0, n)
    idx = np.r_[0, 1, 2, rng.integers(3, n - 3, 10), n - 3, n - 2, n - 1]
    E = np.zeros((n, len(idx)))
    E[idx, np.arange(len(idx))] = 1.0
    for c in (1e-2, 1e2, 1e6):
        lam = c * _unit(t, w)
        ref = _Smoother(t, w, lam).values(E)[idx, np.arange(len(idx))]
        got = hat_diagonal(t, w, lam)
        # the error grows with lam / lam_u (module notes)
        np.testing.assert_allclose(got[idx], ref, rtol=0, atol=1e-12 * max(1.0, c ** 0.5))
        assert 2 < got.sum() < n


# --------------------------------------------------------------- GCV against SciPy
def _scipy_lam(monkeypatch, t, y, w):
    """SciPy's lam=None spline and the lam it chose (SciPy does not return it)."""
    import scipy.interpolate._bsplines as bs

    orig = getattr(bs, "_compute_optimal_gcv_parameter", None)
    if orig is None:  # pragma: no cover
        pytest.skip("SciPy's GCV helper has moved")
    seen = []

    def spy(*args):
        seen.append(orig(*args))
        return seen[-1]

    monkeypatch.setattr(bs, "_compute_optimal_gcv_parameter", spy)
    spl = scipy_spline(t, y, w)
    return float(np.squeeze(seen[0])), spl


@pytest.mark.parametrize("seed", range(4))
def test_gcv_scipy_search_reproduces_scipy(monkeypatch, seed):
    """Our criterion through SciPy's search gives SciPy's lam and curve: the two
    criteria agree (same definition, unweighted residuals, same trace)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(8, 70))
    t, y, w = _noisy_sine(rng, n)
    lam_ref, spl = _scipy_lam(monkeypatch, t, y[:, 0], w)
    lam, lams, scores = select_lam(Euclidean(1), t, y, w, lams="scipy")
    assert lam == pytest.approx(lam_ref, rel=1e-6)
    s = np.linspace(t[0], t[-1], 2001)
    curve = manifit.make_smoothing_spline(Euclidean(1), t, y, w, lam=lam)
    np.testing.assert_allclose(curve(s)[:, 0], spl(s), rtol=0, atol=1e-8)
    assert lams.shape == scores.shape and np.all(np.diff(lams) > 0)


@pytest.mark.parametrize("seed", range(5))
def test_gcv_default_search_refines_scipy(monkeypatch, seed):
    """The default search finds the same minimum, more precisely than SciPy
    (its Brent tolerance is 1e-5 absolute in lam): a GCV no larger than at SciPy's lam."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(8, 80))
    t, y, w = _noisy_sine(rng, n)
    lam_ref, spl = _scipy_lam(monkeypatch, t, y[:, 0], w)
    lam, lams, scores = select_lam(Euclidean(1), t, y, w)
    score = _criteria._Criterion(Euclidean(1), t, y, w, "blend", "gcv", 5)
    assert score(lam) <= score(lam_ref) * (1 + 1e-12)
    assert lam == lams[np.argmin(scores)]              # the lowest score recorded
    if scores[0] < np.min(scores[1:]):
        return       # GCV lowest in the interpolating limit: SciPy's local search differs
    assert abs(lam - lam_ref) <= 2e-5                  # SciPy's xatol, with margin
    s = np.linspace(t[0], t[-1], 501)
    curve = manifit.make_smoothing_spline(Euclidean(1), t, y, w, lam=lam)
    np.testing.assert_allclose(curve(s)[:, 0], spl(s), rtol=0, atol=1e-3)


def test_gcv_keeps_its_global_minimum_and_scipy_replays_its_local_one(monkeypatch):
    """A data set whose GCV is lowest in the interpolating limit: the default
    search returns that minimum (the lowest score it records), ``lams="scipy"``
    SciPy's local minimum in the interior."""
    rng = np.random.default_rng(2)
    n = int(rng.integers(8, 80))
    t, y, w = _noisy_sine(rng, n)
    lam_ref, _ = _scipy_lam(monkeypatch, t, y[:, 0], w)
    lam, lams, scores = select_lam(Euclidean(1), t, y, w)
    assert scores[0] < np.min(scores[1:])             # the global minimum is the lower end
    assert lam == lams[0]
    lam_s, _, _ = select_lam(Euclidean(1), t, y, w, lams="scipy")
    assert lam_s == pytest.approx(lam_ref, rel=1e-9)


def test_gcv_equals_dense_definition():
    rng = np.random.default_rng(3)
    t, y, w = _noisy_sine(rng, 17, m=2)
    n = len(t)
    unit = _unit(t, w)
    lams = np.array([1e-3, 0.1, 1.0, 30.0, 1e4]) * unit
    lams = np.append(lams, np.inf)
    got = cross_validate(Euclidean(2), t, y, w, lams=lams)
    for lam, g in zip(lams, got):
        S = _dense_hat(t, w, lam)
        r = y - S @ y
        assert g == pytest.approx(n * np.sum(r * r) / (n - np.trace(S)) ** 2, rel=1e-10)
    # lam = 0: the limit lam -> 0 (the ratio is 0/0 at lam = 0)
    g0, g_small = cross_validate(Euclidean(2), t, y, w, lams=[0.0, 1e-9 * unit])
    assert g0 == pytest.approx(g_small, rel=1e-6)


def test_batch_is_one_lam_for_the_sum():
    rng = np.random.default_rng(4)
    t, y, w = _noisy_sine(rng, 20, m=3)
    lams = np.logspace(-6, 0, 7)
    both = cross_validate(Euclidean(3), t, y, w, lams=lams)
    cols = sum(cross_validate(Euclidean(1), t, y[:, [j]], w, lams=lams) for j in range(3))
    np.testing.assert_allclose(both, cols, rtol=1e-12)          # same trace, summed residuals
    y4 = y.reshape(20, 1, 3)                                     # batch axis
    np.testing.assert_allclose(cross_validate(Euclidean(3), t, y4, w, lams=lams), both,
                               rtol=1e-12)


def test_scale_equivariance():
    """Times in other units: lam scales with the cube of the time unit (SciPy's
    fixed interval (0, n) does not)."""
    rng = np.random.default_rng(5)
    t, y, w = _noisy_sine(rng, 40)
    lam, _, _ = select_lam(Euclidean(1), t, y, w)
    lam_ms, _, _ = select_lam(Euclidean(1), 1000 * t, y, w)
    assert lam_ms == pytest.approx(1e9 * lam, rel=1e-6)


# ------------------------------------------------------- leave-one-out and k-fold
def _linear_continuation(c, s):
    """c(s) inside its domain, its end tangent line outside."""
    t0, t1 = c.domain
    out = c(np.clip(s, t0, t1))
    for end, mask in ((t0, s < t0), (t1, s > t1)):
        out[mask] = c(end) + (s[mask] - end)[:, None] * c(end, nu=1)
    return out


def test_loo_identity_equals_exact_refits():
    """r_i / (1 - S_ii) equals refitting without point i, ends included (the
    refitted curve continues along its end tangent)."""
    rng = np.random.default_rng(6)
    t, y, w = _noisy_sine(rng, 14, m=2)
    lams = np.array([0.0, 1e-4, 1e-2, 1.0, np.inf])
    fast = cross_validate(Euclidean(2), t, y, w, lams=lams, criterion="loo", method="blend")
    hermite = cross_validate(Euclidean(2), t, y, w, lams=lams, criterion="kfold", k=14, method="blend")
    refits = cross_validate(_PlainR(2), t, y, w, lams=lams, criterion="loo", method="blend")
    np.testing.assert_allclose(hermite, fast, rtol=1e-9)
    np.testing.assert_allclose(refits, fast, rtol=1e-7)
    # and by hand, for one lam and the two end points
    lam = 1e-2
    i_scores = []
    for i in range(14):
        keep = np.arange(14) != i
        c = manifit.make_smoothing_spline(Euclidean(2), t[keep], y[keep], w[keep], lam=lam, method="blend")
        i_scores.append(np.sum((_linear_continuation(c, t[[i]]) - y[i]) ** 2))
    assert np.mean(i_scores) == pytest.approx(fast[2], rel=1e-7)


@pytest.mark.parametrize("method", ["blend", "bl1"])
def test_general_path_equals_euclidean_fast_path(method):
    """Scores through manifold fits equal the O(n) engine path on Euclidean data
    (for bl1 GCV only: it passes through the spline's knot values but is not the
    spline in between)."""
    rng = np.random.default_rng(7)
    t, y, w = _noisy_sine(rng, 12)
    lams = np.array([1e-4, 1e-2, 1.0])
    for crit in (("gcv",) if method == "bl1" else ("gcv", "kfold")):
        fast = cross_validate(Euclidean(1), t, y, w, lams=lams, method=method, criterion=crit, k=3)
        slow = cross_validate(_PlainR(1), t, y, w, lams=lams, method=method, criterion=crit, k=3)
        np.testing.assert_allclose(slow, fast, rtol=1e-8)


def test_kfold_folds_are_interleaved():
    rng = np.random.default_rng(8)
    t, y, w = _noisy_sine(rng, 10)
    lam = 1e-3
    got = cross_validate(Euclidean(1), t, y, w, lams=[lam], criterion="kfold", k=3)[0]
    total = 0.0
    for j in range(3):
        out = np.arange(j, 10, 3)
        keep = np.setdiff1d(np.arange(10), out)
        c = manifit.make_smoothing_spline(Euclidean(1), t[keep], y[keep], w[keep], lam=lam)
        total += np.sum((_linear_continuation(c, t[out]) - y[out]) ** 2)
    assert got == pytest.approx(total / 10, rel=1e-9)


# -------------------------------------------------------------- manifolds: S2, SO(3)
def _small_circle(s):
    ph = s + 0.3 * np.sin(s)
    return np.stack([np.sin(1.0) * np.cos(ph), np.sin(1.0) * np.sin(ph), np.cos(1.0) + 0 * s], -1)


def _rotation_path(s):
    rv = np.stack([0.8 * np.sin(s), 0.5 * np.cos(0.7 * s), 0.3 * s], -1)
    return Rotation.from_rotvec(rv).as_matrix()


@pytest.mark.parametrize("seed", [0, 3])
@pytest.mark.parametrize("name", ["S2", "SO3"])
def test_manifold_gcv_beats_interpolation_and_oversmoothing(name, seed):
    """30 noisy samples (noise 0.07) of a known curve; fit on the even indices,
    error at the odd times: GCV's lam beats lam = 0 and lam = 1e4 x lam_gcv."""
    M, curve = (Sphere(2), _small_circle) if name == "S2" else (SO(3), _rotation_path)
    rng = np.random.default_rng(seed)
    n = 30
    t = np.linspace(0, 4, n) + rng.uniform(-0.03, 0.03, n)
    truth = curve(t)
    y = M.exp(truth, M.random_tangent(truth, rng, 0.07))
    fit, test = np.arange(0, n, 2), np.arange(1, n - 1, 2)
    lam, lams, scores = select_lam(M, t[fit], y[fit])
    assert lams[0] < lam < lams[-1] and np.all(np.isfinite(scores))

    def err(lam_):
        c = manifit.make_smoothing_spline(M, t[fit], y[fit], lam=lam_)
        return np.mean(M.dist(c(t[test]), truth[test]) ** 2)

    e = err(lam)
    assert e < err(0.0) and e < err(1e4 * lam)


def test_manifold_loo_is_kfold_with_n_folds():
    rng = np.random.default_rng(9)
    M = Sphere(2)
    t = np.linspace(0, 3, 9)
    truth = _small_circle(t)
    y = M.exp(truth, M.random_tangent(truth, rng, 0.05))
    lams = [1e-3, 0.1]
    loo = cross_validate(M, t, y, lams=lams, criterion="loo", lam_search="refit", method="blend")
    kf = cross_validate(M, t, y, lams=lams, criterion="kfold", k=9, lam_search="refit", method="blend")
    np.testing.assert_allclose(loo, kf, rtol=1e-12)
    assert np.isnan(cross_validate(M, t, y, lams=[0.0], lam_search="refit", method="blend")[0])  # undefined
    assert np.isfinite(cross_validate(M, t, y, lams=[0.0], criterion="loo",
                                      lam_search="refit", method="blend")[0])
    # The developed scores are Euclidean: GCV has its limit at lam = 0.
    assert np.isfinite(cross_validate(M, t, y, lams=[0.0], method="blend")[0])


def test_manifold_large_n_loo_uses_the_identity(monkeypatch):
    monkeypatch.setattr(_criteria, "_LOO_EXACT_MAX", 5)
    rng = np.random.default_rng(10)
    M = Sphere(2)
    t = np.linspace(0, 3, 12)
    truth = _small_circle(t)
    y = M.exp(truth, M.random_tangent(truth, rng, 0.05))
    approx = cross_validate(M, t, y, lams=[0.01, 0.1], criterion="loo", lam_search="refit")
    monkeypatch.setattr(_criteria, "_LOO_EXACT_MAX", 40)
    exact = cross_validate(M, t, y, lams=[0.01, 0.1], criterion="loo", lam_search="refit")
    np.testing.assert_allclose(approx, exact, rtol=0.2)             # first order


# -------------------------------------------------------------------- degenerate data
@pytest.mark.parametrize("M", [Euclidean(2), Sphere(2)], ids=["R2", "S2"])
def test_constant_data_choose_the_largest_lam(M):
    t = uneven_times(np.random.default_rng(11), 8)
    p = np.array([0.6, 0.8]) if M.point_shape == (2,) else np.array([0.0, 0.6, 0.8])
    y = np.tile(p, (8, 1))
    lam, lams, scores = select_lam(M, t, y, method="blend")
    np.testing.assert_array_equal(scores, 0.0)
    assert lam == lams[-1]


def test_data_on_a_line_choose_the_largest_lam():
    t = uneven_times(np.random.default_rng(12), 10)
    y = np.stack([1e3 + 2.0 * t, -t], axis=-1)
    lam, lams, scores = select_lam(Euclidean(2), t, y, criterion="loo")
    assert lam == lams[-1]


def test_rotation_objects_are_accepted():
    rng = np.random.default_rng(13)
    t = np.linspace(0, 2, 8)
    rots = Rotation.from_rotvec(0.3 * rng.standard_normal((8, 3)))
    a = cross_validate(SO(3), t, rots, lams=[0.1])
    b = cross_validate(SO(3), t, rots.as_matrix(), lams=[0.1])
    np.testing.assert_allclose(a, b)


# ------------------------------------------------------------------------ input errors
def test_input_errors():
    t = np.arange(6.0)
    y = np.zeros((6, 1))
    R1 = Euclidean(1)
    with pytest.raises(ValueError, match="`t` must have at least 5 entries"):
        select_lam(R1, t[:3], y[:3])
    with pytest.raises(ValueError, match="`t` must have at least 5 entries"):
        cross_validate(R1, t[:2], y[:2], lams=[1.0])
    with pytest.raises(ValueError, match="`criterion` must be one of 'gcv', 'loo', 'kfold'; "
                                         "got criterion = 'aic'"):
        cross_validate(R1, t, y, lams=[1.0], criterion="aic")
    with pytest.raises(TypeError, match="`criterion` must be a string"):
        select_lam(R1, t, y, criterion=None)
    with pytest.raises(ValueError, match=r"`k` must satisfy 2 <= k <= n = 6.*got k = 1"):
        cross_validate(R1, t, y, lams=[1.0], criterion="kfold", k=1)
    with pytest.raises(ValueError, match="got k = 7"):
        select_lam(R1, t, y, criterion="kfold", k=7)
    with pytest.raises(TypeError, match="`k` must be an integer"):
        select_lam(R1, t, y, criterion="kfold", k=2.5)
    with pytest.raises(ValueError, match=r"`lams\[1\]` must be >= 0; got lams\[1\] = -1.0"):
        cross_validate(R1, t, y, lams=[1.0, -1.0])
    with pytest.raises(ValueError, match=r"`lams\[0\]` must be >= 0; got lams\[0\] = nan"):
        select_lam(R1, t, y, lams=[np.nan])
    with pytest.raises(ValueError, match="`lams` must be a non-empty 1-D array"):
        cross_validate(R1, t, y, lams=[[1.0]])
    with pytest.raises(ValueError, match="`lams` must be an array of values >= 0 or None"):
        cross_validate(R1, t, y, lams="scipy")
    with pytest.raises(ValueError, match=r"`w` must be finite and > 0; w\[2\] = 0.0"):
        select_lam(R1, t, y, w=[1, 1, 0, 1, 1, 1])              # zero weights: drop the point
    with pytest.raises(ValueError, match="`method` must be one of"):
        select_lam(R1, t, y, method="spline")
    with pytest.raises(ValueError, match="requires M = Sphere"):
        select_lam(Euclidean(2), t, np.zeros((6, 2)), method="unwrap")
    with pytest.raises(ValueError, match="`lams` must contain a value with a finite score"):
        select_lam(Sphere(2), t, np.tile([0.0, 0.0, 1.0], (6, 1)), lams=[0.0], lam_search="refit")
    with pytest.raises(ValueError, match=r"`lam` must be >= 0"):
        hat_diagonal(t, None, -1.0)
    with pytest.raises(ValueError, match="`t` must be strictly increasing"):
        hat_diagonal([0.0, 2.0, 1.0], None, 1.0)


def test_default_grid_is_shared():
    rng = np.random.default_rng(14)
    t, y, w = _noisy_sine(rng, 25)
    lam, lams, scores = select_lam(Euclidean(1), t, y, w)
    from manifit.selection._search import _default_grid

    on_grid = np.isin(lams, _default_grid(t, w))     # and the refined value, recorded too
    assert on_grid.sum() == len(_default_grid(t, w)) and lam == lams[np.argmin(scores)]
    np.testing.assert_allclose(cross_validate(Euclidean(1), t, y, w), scores[on_grid], rtol=1e-13)
    unit = _unit(t, w)
    assert lams[0] == pytest.approx(1e-4 * unit) and lams[-1] == pytest.approx(24.0 ** 4 * unit)


def test_lam_none_in_make_smoothing_spline_records_the_search():
    import manifit
    from manifit.manifolds import Sphere

    rng = np.random.default_rng(11)
    M = Sphere(2)
    t = np.arange(12.0)
    a = 0.3 * t
    y = M.projection(np.stack([np.cos(a), np.sin(a), 0.05 * rng.standard_normal(12)], -1))
    c = manifit.make_smoothing_spline(M, t, y)
    lams, scores, criterion = c.lam_search
    assert criterion == "gcv" and lams.shape == scores.shape
    assert lams[0] <= c.lam <= lams[-1]
    fixed = manifit.make_smoothing_spline(M, t, y, lam=c.lam)
    np.testing.assert_array_equal(c(t), fixed(t))
    assert fixed.lam_search is None
    c5 = manifit.make_smoothing_spline(M, t, y, criterion="kfold", k=3)
    assert c5.lam_search[2] == "kfold"
    with pytest.raises(ValueError, match="`criterion`"):
        manifit.make_smoothing_spline(M, t, y, criterion="aic")
