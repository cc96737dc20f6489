"""The compiled pieces of the GCV and leave-one-out scores (engine.score_parts):
against SplineFactor.residual_parts and complement (the exact path), the
fallbacks (kernels off, few points, lam 0 or inf, spread spacings or weights),
and the lam that GCV chooses with and without it."""

import numpy as np
import pytest

import manifit
from manifit.engine import SplineFactor, score_parts
from manifit.engine._direct import SCORE_FAST_MIN
from manifit.manifolds import Euclidean, Sphere
from manifit.selection import _criteria


def _unit(t, w):
    return np.mean(np.diff(t)) ** 3 / np.mean(1.0 / w)


def _data(rng, n, F=3, spread_h=1.5, spread_w=2.0):
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(1.0, spread_h, n - 1))])
    w = rng.uniform(1.0, spread_w, n)
    y = np.cumsum(0.1 * rng.standard_normal((n, F)), axis=0)
    return t, w, y


@pytest.mark.parametrize("n", [SCORE_FAST_MIN, 500, 20000])
@pytest.mark.parametrize("c", [1e-4, 1e-1, 1.0, 1e2, 1e5, 1e8, 1e12])
def test_equals_the_exact_path(n, c):
    rng = np.random.default_rng(n)
    t, w, y = _data(rng, n, spread_h=20.0, spread_w=50.0)
    lam = c * _unit(t, w)
    rr, comp = score_parts(t, w, lam, y)
    r, c_exact = SplineFactor(t, w, lam).residual_parts(y)
    np.testing.assert_array_equal(comp, c_exact)        # the same block recurrence
    ref = np.sum(r * r, axis=1)
    # The sums (the scores) to 1e-11; single residuals to the conditioning of the
    # problem (both paths are refined solves, measured within 1e-8 at c = 1e12).
    assert abs(rr.sum() / ref.sum() - 1) < 1e-11
    loo, loo_exact = np.mean(rr / comp ** 2), np.mean(ref / c_exact ** 2)
    assert abs(loo / loo_exact - 1) < 1e-11
    assert np.max(np.abs(rr - ref)) <= (1e-10 if c <= 1e8 else 1e-7) * np.max(ref)
    none, comp2 = score_parts(t, w, lam)                # complement only
    assert none is None and np.array_equal(comp2, comp)


def test_falls_back_where_the_exact_path_is_needed():
    rng = np.random.default_rng(3)
    t, w, y = _data(rng, 200)
    assert score_parts(t, w, 1.0, y) is not None
    assert score_parts(t[:SCORE_FAST_MIN - 1], w[:SCORE_FAST_MIN - 1], 1.0,
                       y[:SCORE_FAST_MIN - 1]) is None
    for lam in (0.0, np.inf, 5e-324, 1e300):             # lam, or its limit, 0 or inf
        assert score_parts(t, w, lam, y) is None
    t2 = t.copy()
    t2[50] = t2[49] + 1e-4 * (t2[51] - t2[49])           # spacings 1e4 apart
    assert score_parts(t2, w, 1.0, y) is None
    w2 = w.copy()
    w2[7] = 1e-7
    assert score_parts(t, w2, 1.0, y) is None
    old = manifit.set_kernels(False)
    try:
        assert score_parts(t, w, 1.0, y) is None
    finally:
        manifit.set_kernels(old)


@pytest.mark.parametrize("criterion", ["gcv", "loo"])
def test_scores_and_choice_equal_the_exact_path(monkeypatch, criterion):
    rng = np.random.default_rng(5)
    t, w, y = _data(rng, 3000, F=2)
    crit = _criteria._Criterion(Euclidean(2), t, y, w, "blend", criterion, 5)
    lams = _unit(t, w) * np.logspace(-3, 9, 13)
    fast = np.array([crit(lam) for lam in lams])
    lam_fast = manifit.select_lam(Euclidean(2), t, y, w, criterion=criterion)[0]
    monkeypatch.setattr(_criteria, "score_parts", lambda *a, **k: None)
    exact = np.array([crit(lam) for lam in lams])
    lam_exact = manifit.select_lam(Euclidean(2), t, y, w, criterion=criterion)[0]
    np.testing.assert_allclose(fast, exact, rtol=1e-11, atol=0)
    assert lam_fast == pytest.approx(lam_exact, rel=1e-6)


def test_developed_choice_on_the_sphere_equals_the_exact_path(monkeypatch):
    rng = np.random.default_rng(6)
    n = 2000
    a = np.cumsum(rng.normal(0, 0.05, (n, 2)), axis=0)
    y = np.stack([np.cos(a[:, 0]) * np.cos(a[:, 1]), np.cos(a[:, 0]) * np.sin(a[:, 1]),
                  np.sin(a[:, 0])], -1)
    t = np.arange(float(n))
    fast = manifit.select_lam(Sphere(2), t, y)
    monkeypatch.setattr(_criteria, "score_parts", lambda *a, **k: None)
    exact = manifit.select_lam(Sphere(2), t, y)
    assert fast[0] == pytest.approx(exact[0], rel=1e-6)
    np.testing.assert_allclose(fast[2], exact[2], rtol=1e-10)
