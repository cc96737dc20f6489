"""Fuzzing the public API: every accepted input gives a finite curve on the
manifold or a clear error; nothing leaks (LinAlgError, IndexError, numpy
RuntimeWarning) and nothing hangs.  The API target feeds every entry point
(fits, select_lam, cross_validate, save/load) hostile dtypes, times and weights:
a correct answer or a ValueError/TypeError in the house template.

The default run has a fixed seed and a small budget; ``make test-slow`` runs
the long form (``-m slow``).
"""

import signal
import time
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

import manifit
from manifit.manifolds import (SE3, SO, SPD, Euclidean, Grassmann, Hyperbolic, Product,
                               Quaternions, Sphere)

MANIFOLDS = [Euclidean(2), Sphere(1), Sphere(2), SO(3), SPD(2), Hyperbolic(2), Grassmann(4, 2),
             SE3(), Quaternions(), Product(SO(3), Euclidean(3))]
METHODS = ["blend", "unrolled", "bezier", "bezier-midpoint", "bl1", "bl2", "tangent", "unwrap"]
# Per-case wall-clock limit (seconds): a case running longer is a hang.
CASE_LIMIT = 20


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout


def _times(draw, n):
    kind = draw(st.sampled_from(["uniform", "random", "gap", "clustered"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    if kind == "uniform":
        t = np.arange(float(n))
    elif kind == "random":
        t = np.sort(rng.uniform(0, 10, n))
        t = t + np.arange(n) * 1e-9                      # strictly increasing
    elif kind == "gap":
        t = np.arange(float(n))
        i = draw(st.integers(0, n - 2))
        t[i + 1:] -= 1.0 - draw(st.sampled_from([1e-9, 1e-6, 1e-3]))
    else:
        t = np.cumsum(10.0 ** rng.uniform(-6, 1, n))
    return t * draw(st.sampled_from([1.0, 1e-4, 1e4]))


@st.composite
def cases(draw):
    M = draw(st.sampled_from(MANIFOLDS))
    methods = ["unwrap"] if (isinstance(M, Sphere) and M.n == 1) else METHODS[:-1]
    method = draw(st.sampled_from(methods))
    n = draw(st.integers(2, 12))
    t = _times(draw, n)
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    spread = draw(st.sampled_from([0.05, 0.5, 2.0]))
    p = M.random_point(rng)
    y = np.array([M.exp(p, M.random_tangent(p, rng, spread)) for _ in range(n)])
    y = M.projection(y)
    wk = draw(st.sampled_from(["none", "ones", "tiny", "span"]))
    w = {"none": None, "ones": np.ones(n),
         "tiny": np.where(np.arange(n) == n // 2, 1e-20, 1.0),
         "span": 10.0 ** rng.uniform(-30, 30, n)}[wk]
    lam = draw(st.sampled_from([0.0, 5e-324, 1e-12, 0.1, 10.0, 2.4e11, 1e30, np.inf]))
    ext = draw(st.sampled_from([None, "geodesic", True]))
    far = draw(st.sampled_from([0.0, 0.5, 3.0, 1e6]))
    return M, method, t, y, w, lam, ext, far


def _run_case(M, method, t, y, w, lam, ext, far):
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(CASE_LIMIT)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")                     # numpy RuntimeWarning, ...
            warnings.simplefilter("ignore", manifit.ManifitWarning)
            try:
                curve = manifit.make_smoothing_spline(M, t, y, w=w, lam=lam, method=method)
            except (ValueError, TypeError) as exc:
                assert str(exc)[:1] == "`" or "must" in str(exc), exc
                return
            span = t[-1] - t[0]
            s = np.linspace(t[0], t[-1], 41)
            if ext is not None:
                s = np.concatenate([s, [t[0] - far * span, t[-1] + far * span]])
            for nu in (0, 1, 2):
                try:
                    v = curve(s, nu=nu, extrapolate=ext)
                except ValueError as exc:
                    assert "floating-point range" in str(exc), exc
                    continue
                assert np.all(np.isfinite(v)), (nu, v)
                if nu == 0:   # far (1e6 spans) extrapolation: exp of huge vectors, finite only
                    near = slice(None) if far <= 3 else slice(0, 41)
                    assert np.all(M.check_point(v[near], atol=1e-6))
    except _Timeout:
        pytest.fail(f"case ran over {CASE_LIMIT} s: {M!r}, {method}, n = {len(t)}, lam = {lam}")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


_SETTINGS = dict(deadline=None, derandomize=True, database=None,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@settings(max_examples=60, **_SETTINGS)
@seed(20240601)
@given(cases())
def test_fuzz_fit_and_evaluate(case):
    _run_case(*case)


@pytest.mark.slow
@settings(max_examples=2000, **{**_SETTINGS, "derandomize": False})
@given(cases())
def test_fuzz_fit_and_evaluate_long(case):
    _run_case(*case)


# ------------------------------------------------------------ the API with hostile input
API_MANIFOLDS = [Euclidean(1), Euclidean(2), Sphere(2), SO(3)]
API_LIMIT = 10
HANG_LIMIT = 120


@st.composite
def api_cases(draw):
    """An operation (smoothing or interpolating fit, select_lam, cross_validate, a
    save/load round trip) with times, data, weights and lam of random kinds: ints,
    bools, float32, complex, object arrays, NaN/inf, duplicate or decreasing times,
    datetime64/timedelta64 of several units, tiny weights, huge lam, empty batches."""
    M = draw(st.sampled_from(API_MANIFOLDS))
    op = draw(st.sampled_from(["smooth", "interp", "select_lam", "cross_validate", "save_load"]))
    n = draw(st.integers(0, 9))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    tk = draw(st.sampled_from(["float", "int", "bool", "float32", "complex", "object", "nan",
                               "inf", "duplicate", "decreasing", "datetime64", "timedelta64"]))
    t = np.cumsum(rng.uniform(0.1, 2.0, n))
    unit = draw(st.sampled_from(["s", "ms", "us", "ns", "D"]))
    t = {"float": t, "int": np.arange(n), "bool": np.arange(n) % 2 == 1,
         "float32": t.astype(np.float32), "complex": t + 0j, "object": t.astype(object),
         "nan": np.where(np.arange(n) == n // 2, np.nan, t),
         "inf": np.where(np.arange(n) == n // 2, np.inf, t),
         "duplicate": np.where(np.arange(n) == n // 2, np.roll(t, 1), t), "decreasing": t[::-1],
         "datetime64": np.datetime64("2024-01-01", unit) + (t * 1000).astype(np.int64),
         "timedelta64": (t * 1000).astype(np.int64).astype(f"m8[{unit}]")}[tk]
    batch = draw(st.sampled_from([(), (2,), (0,)]))
    p = M.random_point(rng, size=batch or None)
    y = np.array([M.exp(p, M.random_tangent(p, rng, 0.3)) for _ in range(n)]).reshape(
        (n,) + batch + M.point_shape)
    yk = draw(st.sampled_from(["float", "float32", "int", "complex", "object", "bool", "nan"]))
    y = {"float": y, "float32": y.astype(np.float32), "int": np.rint(y).astype(int),
         "complex": y + 0j, "object": y.astype(object), "bool": y > 0,
         "nan": np.where(rng.random(y.shape) < 0.1, np.nan, y)}[yk]
    w = draw(st.sampled_from([None, "tiny", "zero", "negative", "nan", "int"]))
    w = None if w is None else {"tiny": np.full(n, 1e-300), "zero": np.zeros(n),
                                "negative": -np.ones(n), "nan": np.full(n, np.nan),
                                "int": np.ones(n, dtype=int)}[w]
    lam = draw(st.sampled_from([None, 0.0, 1.0, 1e300, np.inf, -1.0, np.nan, 3, "1"]))
    method = draw(st.sampled_from(["blend", "bezier", "tangent", "variational"]))
    return op, M, t, y, w, lam, method


def _api_call(op, M, t, y, w, lam, method, tmp_path):
    if op == "select_lam":
        return manifit.select_lam(M, t, y, w, method=method)
    if op == "cross_validate":
        lams = None if lam is None or isinstance(lam, str) else [lam, 1.0]
        scores = manifit.cross_validate(M, t, y, w, lams=lams, method=method, k=3)
        assert not np.isnan(np.asarray(scores, dtype=float)).any(), scores
        return None
    if op == "interp":
        curve = manifit.make_interp_spline(M, t, y, method=method)
    else:
        curve = manifit.make_smoothing_spline(M, t, y, w, lam=lam, method=method)
    if op == "save_load":
        path = tmp_path / "curve.npz"
        manifit.save(curve, path)
        curve = manifit.load(path)
    knots = np.asarray(curve.t)
    s = np.linspace(knots[0], knots[-1], 7) if knots.dtype.kind == "f" else knots
    for nu in (0, 1, 2):
        assert not np.isnan(np.asarray(curve(s, nu=nu), dtype=float)).any()
    return curve


def _run_api_case(case, tmp_path):
    """One case: over API_LIMIT seconds it runs again (the first run may compile
    kernels, seconds on a busy machine, which an alarm must not interrupt), and a
    second run over it is a hang; an alarm at HANG_LIMIT stops a real one."""
    for attempt in (0, 1):
        start = time.perf_counter()
        _limited_api_case(case, tmp_path)
        if time.perf_counter() - start <= API_LIMIT:
            return
    pytest.fail(f"case ran over {API_LIMIT} s twice: {case[:2]}, n = {len(case[2])}")


def _limited_api_case(case, tmp_path):
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_LIMIT)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            warnings.simplefilter("ignore", manifit.ManifitWarning)
            try:
                _api_call(*case, tmp_path)
            except (ValueError, TypeError) as exc:
                assert type(exc).__module__ == "builtins", repr(exc)   # not LinAlgError
                assert str(exc)[:1] == "`" or "must" in str(exc), repr(exc)
    except _Timeout:
        pytest.fail(f"case ran over {HANG_LIMIT} s: {case[:2]}, n = {len(case[2])}")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


@settings(max_examples=50, **_SETTINGS)
@seed(20261222)
@given(api_cases())
def test_fuzz_api(tmp_path_factory, case):
    _run_api_case(case, tmp_path_factory.mktemp("api"))


@pytest.mark.slow
@settings(max_examples=3000, **{**_SETTINGS, "derandomize": False})
@given(api_cases())
def test_fuzz_api_long(tmp_path_factory, case):
    _run_api_case(case, tmp_path_factory.mktemp("api"))
