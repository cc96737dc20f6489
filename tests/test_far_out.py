"""Far from the data: exp of huge tangent vectors stays on the manifold or is
non-finite (which the curves report), SPD interpolation at nearly coincident
times, and GCV on many uniformly random times checked against Hutchinson
trace estimates."""

import warnings

import numpy as np
import pytest

import manifit
from manifit.engine import SplineFactor
from manifit.manifolds import SPD, Euclidean, Grassmann, Hyperbolic

FAR = [SPD(2), SPD(3), SPD(2, metric="log-euclidean"), SPD(4, metric="log-euclidean"),
       Grassmann(4, 2), Grassmann(5, 3), Hyperbolic(2), Hyperbolic(4)]


@pytest.mark.parametrize("M", FAR, ids=repr)
@pytest.mark.parametrize("scale", [1.0, 40.0, 300.0, 1e6, 1e12, 1e300])
def test_exp_of_huge_vectors_is_on_the_manifold_or_not_finite(M, scale):
    rng = np.random.default_rng(int(scale) % 1000)
    p = M.random_point(rng, size=100)
    v = M.random_tangent(p, rng, scale)
    with np.errstate(over="ignore", invalid="ignore"):
        x = M.exp(p, v)
    finite = np.all(np.isfinite(x.reshape(len(x), -1)), axis=1)
    assert np.all(M.check_point(x[finite], atol=1e-8))
    if scale <= 40 or isinstance(M, Grassmann):
        assert finite.all()


def test_spd_exp_floors_only_what_rounding_loses():
    """Eigenvalues relative to P spanning e^60: the result is SPD, equal to the
    exact one to the rounding of its largest eigenvalue; ordinary ones unchanged."""
    M = SPD(2)
    p = np.diag([2.0, 0.5])
    v = np.diag([2.0 * 60.0, 0.5 * -60.0])           # P^{1/2} diag(60, -60) P^{1/2}
    x = M.exp(p, v)
    assert M.check_point(x) and np.linalg.eigvalsh(x)[0] > 0
    exact = np.diag([2.0 * np.exp(60.0), 0.5 * np.exp(-60.0)])
    assert np.abs(x - exact).max() <= 1e-13 * exact.max()
    q = M.random_point(1)
    u = M.random_tangent(q, 2, 0.5)
    np.testing.assert_allclose(M.log(q, M.exp(q, u)), u, atol=1e-13)


def test_spd_exp_underflow_is_not_a_point():
    M = SPD(2, metric="log-euclidean")
    x = M.exp(np.eye(2), -800.0 * np.eye(2))
    assert not np.any(np.isfinite(x))


def test_spd_interpolation_at_nearly_coincident_random_times():
    """57 random SPD(2) tensors at sorted uniform random times (smallest gap
    1.35e-3): every method gives a finite SPD curve, without numpy warnings."""
    M = SPD(2)
    rng = np.random.default_rng(52)
    t = np.sort(rng.uniform(0, 1, 57))
    assert 1.2e-3 < np.diff(t).min() < 1.6e-3
    y = M.random_point(rng, size=57)
    s = np.linspace(t[0], t[-1], 2001)
    for method in ("blend", "unrolled", "bezier", "bezier-midpoint", "bl1", "bl2", "tangent"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            warnings.simplefilter("ignore", manifit.ManifitWarning)
            try:
                curve = manifit.make_smoothing_spline(M, t, y, lam=0.0, method=method)
                v = curve(s)
            except ValueError as exc:              # allowed: the clear error
                assert "floating-point range" in str(exc), (method, exc)
                continue
        assert np.all(np.isfinite(v)) and np.all(M.check_point(v)), method
        # "bezier-midpoint" finds d_i as a point of the geodesic between its inner
        # control points, here up to 20.5 apart on SPD(2) (eigenvalues e^{+-10}):
        # about 4e-7 relative (depending on LAPACK's rounding), the others ~1e-15.
        rtol = 1e-5 if method == "bezier-midpoint" else 1e-6
        np.testing.assert_allclose(curve(t), y, rtol=rtol, atol=1e-9, err_msg=method)


def _gcv_check(n, K=40, seed=0):
    """select_lam on n uniformly random times, and the GCV score with tr S from
    K Rademacher probes (same probes at every lam) at 7 lams around the choice."""
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 1, n))
    y = np.sin(6 * t)[:, None] + 0.1 * rng.standard_normal((n, 1))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lam, lams, scores = manifit.select_lam(Euclidean(1), t, y)
        big = manifit.cross_validate(Euclidean(1), t, y, lams=[1.0, 1e2, 1e4])
    assert np.all(np.isfinite(scores)) and np.all(np.isfinite(big))
    z = rng.choice([-1.0, 1.0], size=(n, K))
    grid = lam * np.logspace(-0.75, 0.75, 7)
    vh = []
    for x in grid:
        f = SplineFactor(t, np.ones(n), x)
        rss = float(np.sum((y - f.values(y)) ** 2))
        tr_h = float(np.mean(np.sum(z * f.values(z), axis=0)))
        tr = n - float(np.sum(f.complement()))
        assert abs(tr_h - tr) <= 5 * np.sqrt(2 * tr / K), (x, tr_h, tr)
        vh.append(n * rss / (n - tr_h) ** 2)
    return np.diff(t).min(), lam, grid, np.array(vh)


def test_gcv_on_random_times_agrees_with_hutchinson():
    gap, lam, grid, vh = _gcv_check(20000)
    assert gap < 1e-9
    assert int(np.argmin(vh)) in (2, 3, 4)       # within 10**0.25 of the choice


@pytest.mark.slow
def test_gcv_on_1e5_random_times_agrees_with_hutchinson():
    gap, lam, grid, vh = _gcv_check(100000)
    assert gap < 1e-8
    assert int(np.argmin(vh)) in (2, 3, 4)
