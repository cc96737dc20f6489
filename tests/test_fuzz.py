"""Fuzzing the public API: every accepted input gives a finite curve on the
manifold or a clear error; nothing leaks (LinAlgError, IndexError, numpy
RuntimeWarning) and nothing hangs.

The default run has a fixed seed and a small budget; ``make test-slow`` runs
the long form (``-m slow``).
"""

import signal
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
