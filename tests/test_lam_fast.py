"""lam=None on the developed data, the spin and the circle by "unrolled", the branch warning and
the cut-locus threshold, progress reports, the check of the developed choice."""

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import manifit
from manifit.manifolds import SO, Sphere

S2, SO3 = Sphere(2), SO(3)


def _great_circle(s, turns, n):
    a = turns * 2 * np.pi * s / (n - 1)
    return np.stack([np.cos(a), np.sin(a), 0 * a], -1)


def test_wrap_around_is_fitted_by_the_default_call():
    """41 daily directions going round the sky 1.5 times, noise 1e-4 rad."""
    rng = np.random.default_rng(0)
    t = np.arange(41.0)
    truth = _great_circle(t, 1.5, 41)
    y = S2.exp(truth, S2.random_tangent(truth, rng, 1e-4))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        c = manifit.make_smoothing_spline(S2, t, y, method="unrolled")
    s = np.linspace(0, 40, 801)
    assert np.rad2deg(np.max(S2.dist(c(s), _great_circle(s, 1.5, 41)))) <= 0.012
    refit = manifit.make_smoothing_spline(S2, t, y, method="unrolled", lam_search="refit")
    assert refit.lam == pytest.approx(c.lam, rel=0.2)


@pytest.mark.parametrize("step", [0.3, 0.6, 1.0])
@pytest.mark.parametrize("lam", [0.0, 1.0, np.inf])
def test_uniform_spin_by_the_unrolled_method(step, lam):
    axis = np.array([0.0, 0.6, 0.8])
    R = Rotation.from_rotvec(np.outer(np.arange(20) * step, axis)).as_matrix()
    c = manifit.make_smoothing_spline(SO3, np.arange(20.0), R, lam=lam, method="unrolled")
    s = np.linspace(0, 19, 191)
    ref = Rotation.from_rotvec(np.outer(s * step, axis)).as_matrix()
    assert np.max(SO3.dist(c(s), ref)) <= 1e-10
    if lam == 0.0:
        c0 = manifit.make_interp_spline(SO3, np.arange(20.0), R, method="unrolled")
        assert np.max(SO3.dist(c0(s), ref)) <= 1e-10


@pytest.mark.parametrize("lam", [0.0, 1.0, np.inf])
def test_great_circle_traversed_twice_by_the_unrolled_method(lam):
    y = _great_circle(np.arange(30.0), 2, 30)
    c = manifit.make_smoothing_spline(S2, np.arange(30.0), y, lam=lam, method="unrolled")
    s = np.linspace(0, 29, 300)
    assert np.max(S2.dist(c(s), _great_circle(s, 2, 30))) <= 1e-10


@pytest.mark.parametrize("method", ["blend", "bezier", "bezier-midpoint", "bl1", "bl2"])
def test_direct_log_methods_warn_on_another_branch(method):
    y = _great_circle(np.arange(30.0), 2, 30)
    with pytest.warns(manifit.BranchWarning, match=r"another branch.*method=\"unrolled\""):
        manifit.make_smoothing_spline(S2, np.arange(30.0), y, lam=1.0, method=method)


def test_branch_warning_names_the_indices():
    y = _great_circle(np.arange(30.0), 2, 30)
    with pytest.warns(manifit.BranchWarning, match=r"log_y\[\d+\]\(y\[\d+\]\)"):
        manifit.make_interp_spline(S2, np.arange(30.0), y, method="blend")


def test_no_cut_locus_warning_for_negligible_weights():
    """y[0] and y[18] are antipodal, but their interpolation weight is ~1e-10."""
    y = _great_circle(np.arange(19.0), 0.5 * 18 / 18, 19)          # half a turn: 0 and 18 antipodal
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        manifit.make_interp_spline(S2, np.arange(19.0), y, method="blend")
    y5 = _great_circle(np.arange(5.0), 0.5, 5)                       # 4 apart: the weight matters
    with pytest.warns(manifit.CutLocusWarning, match="cut locus"):
        manifit.make_smoothing_spline(S2, np.arange(5.0), y5, lam=10.0, method="blend")


def test_lam_search_option():
    rng = np.random.default_rng(1)
    t = np.linspace(0, 3, 12)
    y = S2.exp(_great_circle(t, 0.3, 12), S2.random_tangent(_great_circle(t, 0.3, 12), rng, 0.05))
    with pytest.raises(ValueError, match="`lam_search` must be one of"):
        manifit.make_smoothing_spline(S2, t, y, lam_search="fast")
    with pytest.raises(ValueError, match="`lam_search` must be one of"):
        manifit.select_lam(S2, t, y, lam_search=None)
    for method in ("blend", "unrolled", "bezier"):
        a = manifit.make_smoothing_spline(S2, t, y, method=method)
        b = manifit.make_smoothing_spline(S2, t, y, method=method, lam_search="refit")
        assert np.isfinite(a.lam) and np.isfinite(b.lam)


def test_progress_callback_and_validation():
    rng = np.random.default_rng(2)
    t = np.linspace(0, 3, 12)
    y = S2.exp(_great_circle(t, 0.3, 12), S2.random_tangent(_great_circle(t, 0.3, 12), rng, 0.05))
    calls = []
    manifit.make_smoothing_spline(S2, t, y, progress=lambda *a: calls.append(a))
    assert calls and all(len(c) == 3 for c in calls)
    calls.clear()
    manifit.make_smoothing_spline(S2, t, y, lam_search="refit", progress=lambda *a: calls.append(a))
    assert len(calls) > 10
    with pytest.raises(TypeError, match="`progress` must be None, a bool or a callable"):
        manifit.make_smoothing_spline(S2, t, y, lam=1.0, progress="yes")


def _turning_curve(seed, n, noise):
    """A curve turning by more than its sampling resolves (benchmarks/lam_fast_vs_refit.py)."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    p = S2.random_point(rng)
    v = S2.random_tangent(p, rng, 0.15)
    pts = [p]
    for _ in range(n - 1):
        q = S2.exp(p, v + S2.random_tangent(p, rng, 0.03))
        v, p = -S2.log(q, p), q
        pts.append(p)
    truth = np.array(pts)
    return t, S2.exp(truth, S2.random_tangent(truth, rng, noise))


def test_developed_choice_is_checked_by_the_methods_own_score(monkeypatch):
    """The developed minimum lies too high for the blend; the check a decade below
    (one fit) keeps the better by the blend's own GCV, and here halves the held-out error."""
    from manifit.selection import _search
    from manifit.selection._criteria import _Criterion

    t, y = _turning_curve(11, 121, 0.01)
    tr, te = np.arange(0, 121, 2), np.arange(1, 120, 2)
    checked = manifit.make_smoothing_spline(S2, t[tr], y[tr], method="blend")
    monkeypatch.setattr(_search, "REFINE_STEPS", ())
    plain = manifit.make_smoothing_spline(S2, t[tr], y[tr], method="blend")
    assert checked.lam == pytest.approx(plain.lam / 10, rel=1e-12)
    own = _Criterion(S2, t[tr], y[tr], np.ones(len(tr)), "blend", "gcv", 5)
    assert own(checked.lam) < own(plain.lam)
    np.testing.assert_array_equal(checked.lam_search[1], plain.lam_search[1])  # developed scores

    def err(c):
        return float(np.mean(S2.dist(c(t[te]), y[te]) ** 2))

    assert err(checked) < 0.6 * err(plain)


@pytest.mark.parametrize("case", ["euclidean", "kfold", "lams"])
def test_no_check_where_the_developed_score_is_exact_or_costly(monkeypatch, case):
    from manifit.manifolds import Euclidean
    from manifit.selection import _search

    calls = []
    real = _search._refine

    def spy(score, out, fit, progress=None):
        calls.append(score.euclid)
        return real(score, out, fit, progress)

    monkeypatch.setattr(_search, "_refine", spy)
    t, y = _turning_curve(4, 41, 0.01)
    if case == "euclidean":
        E = Euclidean(3)
        a = manifit.make_smoothing_spline(E, t, y)
        monkeypatch.setattr(_search, "REFINE_STEPS", ())
        assert manifit.make_smoothing_spline(E, t, y).lam == a.lam
        assert calls == [True, True]                  # called, returns at once
    elif case == "kfold":
        manifit.make_smoothing_spline(S2, t, y, criterion="kfold")
        assert calls == []
    else:
        manifit.select_lam(S2, t, y, lams=np.logspace(-3, 3, 13))
        assert calls == []


def test_warnings_of_a_discarded_checking_fit_are_not_issued(monkeypatch):
    from manifit.selection import _search

    t, y = _turning_curve(4, 41, 0.01)
    real_fit = manifit.methods.get_fitter("blend")
    lams = []

    def noisy(M, t, y, w, lam, tol):
        lams.append(lam)
        if len(lams) == 2:                           # the checking fit
            import warnings as w_
            w_.warn("from the checking fit", manifit.CutLocusWarning)
        return real_fit(M, t, y, w, lam, tol)

    monkeypatch.setattr(manifit.methods, "get_fitter", lambda m: noisy)
    monkeypatch.setattr(_search, "REFINE_STEPS", (1.0,))   # a tie: the developed fit is kept
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        manifit.make_smoothing_spline(S2, t, y, method="blend")
    assert len(lams) == 2 and lams[1] == lams[0]
