"""The default call on data that move: exact on data that wrap, at the minimum of
objective (1), and ``lam=None`` at the minimum of the scores it records."""

import inspect
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import make_smoothing_spline as scipy_smoothing
from scipy.spatial.transform import Rotation

import manifit
from manifit.manifolds import SO, Euclidean, Sphere


def test_the_default_is_the_minimiser_everywhere():
    assert manifit.DEFAULT_METHOD == "variational"
    from manifit.apps import dask as mdask
    for fn in (manifit.make_smoothing_spline, manifit.make_interp_spline, manifit.select_lam,
               manifit.cross_validate, mdask.fit, mdask.resample):
        assert inspect.signature(fn).parameters["method"].default == "variational", fn
    t = np.arange(6.0)
    y = Sphere(2).projection(np.stack([np.cos(t), np.sin(t), 0.1 * t], -1))
    assert type(manifit.make_interp_spline(Sphere(2), t, y)).__name__ == "VariationalSpline"
    assert type(manifit.make_interp_spline(Sphere(2), t, y, method="blend")).__name__ \
        == "BlendedCubicSpline"


def _uniform_rotation(axis, step, t):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return Rotation.from_rotvec(np.outer(t * step, axis)).as_matrix()


@pytest.mark.parametrize("step", [0.3, 0.8, 1.6, 2.5])
@pytest.mark.parametrize("uneven", [False, True])
def test_rotations_that_wrap_are_exact(step, uneven):
    """A uniform rotation (a one-parameter subgroup) up to 2.5 rad a key, ten and
    more turns' worth of angle: the default call gives the subgroup itself at
    lam = 0, 1 and inf (the blend is degrees off there)."""
    rng = np.random.default_rng(int(step * 10) + uneven)
    n = 13
    t = np.arange(n, dtype=float)
    if uneven:
        t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.8, 1.2, n - 1))])
    s = np.linspace(t[0], t[-1], 301)
    M = SO(3)
    for axis in ([1, 0, 0], [1, 2, 3], [-0.3, 0.1, 1]):
        keys, ref = _uniform_rotation(axis, step, t), _uniform_rotation(axis, step, s)
        with warnings.catch_warnings():
            warnings.simplefilter("error")          # and no warning on exact data
            fits = [manifit.make_interp_spline(M, t, keys),
                    manifit.make_smoothing_spline(M, t, keys, lam=1.0),
                    manifit.make_smoothing_spline(M, t, keys, lam=np.inf)]
        for c in fits:
            assert np.max(M.dist(c(s), ref)) <= 1e-9


def test_great_circle_three_times_is_exact():
    S2 = Sphere(2)
    for n in (25, 61):
        t = np.linspace(0.0, 1.0, n)
        a = 6 * np.pi * t
        y = np.stack([np.cos(a), np.sin(a), 0 * a], -1)
        s = np.linspace(0.0, 1.0, 999)
        ref = np.stack([np.cos(6 * np.pi * s), np.sin(6 * np.pi * s), 0 * s], -1)
        for lam in (0.0, 1.0, np.inf):
            c = manifit.make_smoothing_spline(S2, t, y, lam=lam)
            assert np.max(S2.dist(c(s), ref)) <= 1e-9


def _small_circle(t, lat=np.radians(-23), step=np.radians(40)):
    ph = t * step / np.cos(lat)
    return np.stack([np.cos(lat) * np.cos(ph), np.cos(lat) * np.sin(ph),
                     np.sin(lat) * np.ones_like(ph)], -1)


def test_lam_none_on_a_fast_small_circle_is_no_worse_than_scipy_per_coordinate():
    """Directions about 40 degrees apart along a small circle, noise 1e-4 rad: the
    automatic lam follows them (the line through them was chosen before)."""
    S2 = Sphere(2)
    rng = np.random.default_rng(3)
    t = np.arange(80.0)
    y = S2.exp(_small_circle(t), 1e-4 * S2.random_tangent(_small_circle(t), rng))
    s = np.linspace(0, 79, 1000)
    c = manifit.make_smoothing_spline(S2, t, y)
    err = np.degrees(S2.dist(c(s), _small_circle(s)))
    P = np.stack([scipy_smoothing(t, y[:, j])(s) for j in range(3)], -1)
    P /= np.linalg.norm(P, axis=-1, keepdims=True)
    ref = np.degrees(S2.dist(P, _small_circle(s)))
    assert np.median(err) <= np.median(ref) and np.max(err) <= 1.05 * np.max(ref)
    lams, scores, _ = c.lam_search
    assert c.lam == lams[np.nanargmin(scores)]


def _walk(M, rng, n, spread):
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    if isinstance(M, Euclidean):
        return t, np.cumsum(spread * rng.standard_normal((n, 2)), axis=0)
    p = M.random_point(rng)
    ys = [p]
    for _ in range(n - 1):
        v = M.random_tangent(ys[-1], rng)
        ys.append(M.exp(ys[-1], spread * v / np.linalg.norm(v)))
    return t, np.stack(ys)


def _lowest(lams, scores, zero=0.0):
    s = np.where(np.isfinite(scores), scores, np.inf)
    return lams[np.flatnonzero(s == s.min())[-1]]


_LOWEST = dict(seed=st.integers(0, 2**32 - 1), n=st.integers(6, 24),
               spread=st.sampled_from([0.05, 0.4, 1.2, 2.6]),
               which=st.sampled_from(["S2", "SO3", "R2"]),
               criterion=st.sampled_from(["gcv", "loo"]))


@settings(max_examples=4, deadline=None)
@given(**_LOWEST)
def test_lam_none_returns_the_lowest_score_it_records(seed, n, spread, which, criterion):
    """The lam returned is the argmin of the scores in ``curve.lam_search`` (random
    and wrapping data, both criteria); a few examples, more under ``slow``."""
    _check_lowest(seed, n, spread, which, criterion)


@pytest.mark.slow
@settings(max_examples=12, deadline=None)
@given(**_LOWEST)
def test_lam_none_returns_the_lowest_score_it_records_long(seed, n, spread, which, criterion):
    _check_lowest(seed, n, spread, which, criterion)


def _check_lowest(seed, n, spread, which, criterion):
    rng = np.random.default_rng(seed)
    M = {"S2": Sphere(2), "SO3": SO(3), "R2": Euclidean(2)}[which]
    t, y = _walk(M, rng, n, spread)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", manifit.ManifitWarning)
        c = manifit.make_smoothing_spline(M, t, y, criterion=criterion)
    lams, scores, crit = c.lam_search
    assert crit == criterion and c.lam in lams
    finite = scores[np.isfinite(scores)]
    at = scores[lams == c.lam][0]
    floor = 1e-24 * max(1.0, float(np.max(np.abs(finite))))
    assert at <= np.min(finite) + floor


@pytest.mark.parametrize("method", ["blend", "unrolled"])
def test_refit_search_returns_the_lowest_score_it_records(method):
    """The same property where a method's own score is searched (``"refit"``):
    the refinement's value joins the record."""
    rng = np.random.default_rng(7)
    S2 = Sphere(2)
    t, y = _walk(S2, rng, 14, 0.4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", manifit.ManifitWarning)
        c = manifit.make_smoothing_spline(S2, t, y, method=method, lam_search="refit")
    lams, scores, _ = c.lam_search
    assert c.lam == _lowest(lams, scores)


def test_variational_lam_none_scores_its_own_curve():
    """The score recorded at the lam returned is the exact GCV of the curve
    returned: recomputed from a fresh fit at that lam."""
    from manifit.methods._variational_cv import combine_scores
    from manifit.methods.variational import variational_spline

    rng = np.random.default_rng(5)
    S2 = Sphere(2)
    t, y = _walk(S2, rng, 20, 0.5)
    c = manifit.make_smoothing_spline(S2, t, y)
    lams, scores, _ = c.lam_search
    fresh = variational_spline(S2, t, y, np.ones(len(t)), c.lam, scores=True)
    gcv = combine_scores(fresh.__dict__.pop("_score_parts"), len(t))["gcv"]
    assert gcv == pytest.approx(scores[lams == c.lam][0], rel=1e-6)
    np.testing.assert_allclose(fresh(t), c(t), atol=1e-7)
