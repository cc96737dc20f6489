"""``select_lam(lams="scipy")`` gives SciPy's ``lam`` bit for bit: the GCV score is
evaluated with SciPy's operations (manifit.engine._scipy_gcv), checked score by
score at every ``lam`` SciPy's Brent search visits, on SciPy's GCVSPL reference
data (scipy/interpolate/tests/data/gcvspl.npz, the data of SciPy's
``test_compare_with_GCVSPL``) and on random data sets."""

import pathlib

import numpy as np
import pytest
import scipy.interpolate._bsplines as bs
from scipy.interpolate import make_smoothing_spline

import manifit
from manifit import select_lam
from manifit.engine._scipy_gcv import ScipyGCV
from manifit.manifolds import Euclidean


def _gcvspl():
    try:
        import scipy.interpolate.tests as T
    except ImportError:  # pragma: no cover - SciPy installed without its tests
        pytest.skip("SciPy's test data are not installed")
    path = pathlib.Path(T.__file__).parent / "data" / "gcvspl.npz"
    if not path.exists():  # pragma: no cover
        pytest.skip("SciPy's gcvspl.npz is not installed")
    with np.load(path) as d:
        return d["x"], d["y"], d["y_GCVSPL"]


def _scipy_search(monkeypatch, x, y, w):
    """SciPy's chosen lam and every (lam, score) its Brent search evaluated."""
    if not hasattr(bs, "minimize_scalar"):  # pragma: no cover
        pytest.skip("SciPy's GCV search has moved")
    orig = bs.minimize_scalar
    calls = []

    def spy(fun, *args, **kwargs):
        inner = kwargs.pop("args", ())

        def f(lam):
            v = fun(lam, *inner)
            calls.append((float(lam), float(v)))
            return v
        res = orig(f, *args, **kwargs)
        calls.append(("x", float(res.x)))
        return res

    monkeypatch.setattr(bs, "minimize_scalar", spy)
    make_smoothing_spline(x, y, w)
    assert calls and calls[-1][0] == "x"
    return calls[-1][1], calls[:-1]


def _random(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 120))
    x = np.sort(rng.uniform(-2, 2, n)) * 10.0 ** rng.uniform(-1, 1)
    x = x + np.arange(n) * 1e-12
    y = np.sin(3 * x / (x[-1] - x[0])) + rng.uniform(0.05, 1) * rng.standard_normal(n)
    w = None if seed % 2 else rng.uniform(0.2, 5, n)
    return x, y, w


def test_gcvspl_lam_is_scipys(monkeypatch):
    x, y, y_ref = _gcvspl()
    lam_ref, calls = _scipy_search(monkeypatch, x, y, None)
    lam, lams, scores = select_lam(Euclidean(1), x, y[:, None], lams="scipy")
    assert abs(lam - lam_ref) <= 1e-10 * lam_ref          # in fact equal
    assert lam == lam_ref
    # the searched values and scores are SciPy's, bit for bit
    ref = dict(calls)
    assert sorted(ref) == list(lams)
    np.testing.assert_array_equal(scores, [ref[v] for v in lams])
    # and the curve reproduces GCVSPL as SciPy's does (its test's tolerance)
    curve = manifit.make_smoothing_spline(Euclidean(1), x, y[:, None], lam=lam)
    np.testing.assert_allclose(curve(x)[:, 0], y_ref, atol=1e-4, rtol=1e-4)


@pytest.mark.parametrize("seed", range(8))
def test_random_lam_is_scipys(monkeypatch, seed):
    x, y, w = _random(seed)
    lam_ref, calls = _scipy_search(monkeypatch, x, y, w)
    g = ScipyGCV(x, y[:, None], np.ones_like(x) if w is None else w)
    for v, s in calls:                                      # score by score
        assert g(v) == s or (np.isnan(s) and np.isnan(g(v))), v
    for method in ("blend", "tangent"):
        lam, _, _ = select_lam(Euclidean(1), x, y[:, None], w, method=method, lams="scipy")
        assert abs(lam - lam_ref) <= 1e-10 * lam_ref, (method, lam, lam_ref)


def test_batch_sums_the_scores():
    """Several columns: one lam for the sum of the columns' scores."""
    x, y, _ = _random(3)
    w = np.linspace(0.5, 2, len(x))
    y2 = np.stack([y, np.cos(x)], axis=1)
    g = ScipyGCV(x, y2, w)
    g0, g1 = ScipyGCV(x, y2[:, :1], w), ScipyGCV(x, y2[:, 1:], w)
    for lam in (1e-3, 0.1, 3.0):
        assert g(lam) == pytest.approx(g0(lam) + g1(lam), rel=1e-14)
    lam, lams, scores = select_lam(Euclidean(2), x, y2, w, lams="scipy")
    assert 0 < lam < len(x) and np.all(np.isfinite(scores))


def test_other_criteria_keep_their_score():
    x, y, w = _random(4)
    lam, lams, scores = select_lam(Euclidean(1), x, y[:, None], w, criterion="loo", lams="scipy")
    assert 0 < lam < len(x) and lams.shape == scores.shape
