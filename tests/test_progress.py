"""Progress reports of fixed-lam fits and lam searches: the callback form, the
estimate that decides the automatic bar (no timing), the report hook."""

import threading

import numpy as np
import pytest

import manifit
from manifit import _progress
from manifit.manifolds import Euclidean, Sphere

S2 = Sphere(2)


def _data(n=12, seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 3, n)
    a = 0.3 * t
    p = np.stack([np.cos(a), np.sin(a), 0 * a], -1)
    return t, S2.exp(p, S2.random_tangent(p, rng, 0.05))


def test_fixed_lam_fit_reports_to_a_callback():
    t, y = _data()
    calls = []
    manifit.make_smoothing_spline(S2, t, y, lam=0.1, progress=lambda *a: calls.append(a), method="blend")
    assert calls == [(0, None, "blend, 12 data, lam = 0.1")]


def test_variational_reports_each_iteration():
    t, y = _data()
    calls = []
    c = manifit.make_smoothing_spline(S2, t, y, lam=0.1, method="variational",
                                      progress=lambda *a: calls.append(a))
    its = [a for a in calls if a[2].startswith("iteration")]
    assert len(its) == int(c.iterations) >= 1
    assert [a[0] for a in its] == list(range(1, len(its) + 1))
    assert all(a[1] == 100 for a in its)           # max_iter


def test_no_report_without_progress():
    t, y = _data()
    seen = []
    with _progress.reporting(lambda *a: seen.append(a)):
        with _progress.reporting(None):             # an inner fit without progress
            manifit.make_smoothing_spline(S2, t, y, lam=0.1, method="variational",
                                          progress=False)
    assert seen == []
    _progress.report(1, 2, "outside any block")     # no block: nothing, no error


def test_automatic_bar_follows_the_estimate(monkeypatch):
    """progress=None shows a bar exactly when the estimate exceeds the threshold."""
    t, y = _data()
    made = []

    class FakeTqdm:
        def __init__(self, label):
            self.total, self.n, self.label, self.closed = None, 0, label, False
            self.posts = []
            made.append(self)

        def set_postfix_str(self, s, refresh=True):
            self.posts.append(s)

        def close(self):
            self.closed = True

    monkeypatch.setattr(_progress, "_tqdm", FakeTqdm)
    monkeypatch.setattr(_progress, "_AUTO_ABOVE", 1e9)
    manifit.make_smoothing_spline(S2, t, y, lam=0.1, method="variational")
    assert made == []
    need = _progress.expected_seconds(S2, y, len(t), _progress.fit_rounds("variational", 0.0))
    monkeypatch.setattr(_progress, "_AUTO_ABOVE", need * 1.01)
    manifit.make_smoothing_spline(S2, t, y, lam=0.1, method="variational")
    assert made == []                               # just below: no bar
    monkeypatch.setattr(_progress, "_AUTO_ABOVE", need * 0.99)
    manifit.make_smoothing_spline(S2, t, y, lam=0.1, method="variational")
    manifit.make_smoothing_spline(S2, t, y, lam=0.1, method="blend")   # cheaper: no bar
    assert len(made) == 1 and made[0].closed
    assert any(s.startswith("iteration") for s in made[0].posts)
    assert made[0].label == "manifit fit (variational)"
    need = _progress.expected_seconds(S2, y, len(t), _progress.search_rounds("blend"))
    monkeypatch.setattr(_progress, "_AUTO_ABOVE", need * 0.99)
    manifit.make_smoothing_spline(S2, t, y, lam=0.1, method="blend")
    assert len(made) == 1                           # a blend fit costs less than its search
    manifit.make_smoothing_spline(S2, t, y, method="blend")
    assert len(made) == 2 and made[1].label == "manifit lam search"


def test_estimate_scales_with_the_work():
    y = np.zeros((100, 4, 3))
    e = _progress.expected_seconds
    assert e(S2, y, 100) == pytest.approx(4 * e(S2, y[:, 0], 100))
    assert e(S2, y, 200) == pytest.approx(2 * e(S2, y, 100))
    assert e(Euclidean(6), np.zeros((100, 6)), 100) == pytest.approx(3 * e(S2, y[:, 0], 100))
    f = _progress.fit_rounds
    assert f("variational") > f("unrolled") > 1 == f("blend", 0.0)
    assert f("blend", 0.0) < f("blend", 1.0) < f("blend", 100.0) == f("bl2", 100.0)
    assert f("unrolled", 0.0) == f("unrolled", 100.0)
    assert _progress.search_rounds("blend") > f("blend")
    t = 2.0 * np.arange(10.0)
    assert _progress.lam_relative(t, np.ones(10), 80.0) == pytest.approx(10.0)
    assert _progress.lam_relative(t, np.ones(10), np.inf) == _progress._LAM_REL_MAX


def test_reports_stay_in_their_thread():
    seen = {"main": [], "other": []}

    def work(name):
        with _progress.reporting(lambda *a: seen[name].append(a)):
            for i in range(3):
                _progress.report(i, 3, name)

    th = threading.Thread(target=work, args=("other",))
    with _progress.reporting(lambda *a: seen["main"].append(a)):
        th.start()
        th.join()
        _progress.report(0, 1, "main")
    assert [a[2] for a in seen["other"]] == ["other"] * 3
    assert seen["main"] == [(0, 1, "main")]


def test_search_reports_its_checking_fits():
    t, y = _data()
    calls = []
    manifit.make_smoothing_spline(S2, t, y, progress=lambda *a: calls.append(a), method="blend")
    assert sum(a[2].startswith("check lam") for a in calls) == 1


def test_bad_progress_is_rejected():
    t, y = _data()
    with pytest.raises(TypeError, match="`progress` must be None, a bool or a callable"):
        manifit.make_smoothing_spline(S2, t, y, lam=1.0, progress=3)


def test_unrolled_reports_each_lift():
    """The unrolled pass loop reports each lift along the chain."""
    t, y = _data()
    calls = []
    manifit.make_smoothing_spline(S2, t, y, lam=0.1, method="unrolled",
                                  progress=lambda *a: calls.append(a))
    lifts = [a for a in calls if a[0] >= 1]
    assert 1 <= len(lifts) <= 4 and [a[0] for a in lifts] == list(range(1, len(lifts) + 1))
