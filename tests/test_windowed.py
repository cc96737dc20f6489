"""Linear-time fitting: the windowed weights against the full O(n^2) construction."""

import warnings

import numpy as np
import pytest

import manifit
from manifit import engine as E
from manifit import engine as Wd
from manifit.manifolds import SO, Sphere


def _random_walk(M, rng, n, step):
    p = M.random_point(rng)
    pts = [p]
    for _ in range(n - 1):
        pts.append(M.exp(pts[-1], M.random_tangent(pts[-1], rng, step)))
    return np.array(pts)


@pytest.mark.parametrize("lam", [0.0, 0.05, 3.0, 100.0])
def test_rows_equal_the_dense_weight_matrix(lam):
    rng = np.random.default_rng(0)
    n1 = 1500
    t = np.cumsum(rng.uniform(0.5, 1.5, n1))
    w = rng.uniform(0.5, 2.0, n1)
    ww = E.SplineFactor(t, w, lam).windowed(1e-15)
    assert ww.worthwhile
    W = E.weight_matrix(t, w, lam)
    rows = np.arange(0, 2 * n1, 7)
    lo, band = ww.rows(rows)
    dense = np.zeros((len(rows), n1 + band.shape[1]))
    for k, (a, b) in enumerate(zip(lo, band)):
        dense[k, max(a, 0):a + band.shape[1]] = b[max(-a, 0):]
    np.testing.assert_allclose(dense[:, :n1], W[rows], rtol=0, atol=3e-14)
    # The truncated tail is below the tolerance.
    mask = np.zeros_like(W[rows], dtype=bool)
    for k, a in enumerate(lo):
        mask[k, max(a, 0):a + band.shape[1]] = True
    assert np.abs(W[rows][~mask]).max(initial=0) <= 1e-14 * np.abs(W[rows]).max()


@pytest.mark.parametrize("M", [Sphere(2), SO(3)], ids=["S2", "SO3"])
@pytest.mark.parametrize("lam", [0.0, 1.0])
def test_windowed_equals_full_at_n_2000(M, lam):
    rng = np.random.default_rng(1)
    n = 2000
    y = _random_walk(M, rng, n, 0.05)
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    fast = manifit.make_smoothing_spline(M, t, y, lam=lam)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", manifit.CutLocusWarning)  # far pairs, zero weight
        full = manifit.make_smoothing_spline(M, t, y, lam=lam, tol=0)
    a, b = fast.tangent_vectors, full.tangent_vectors
    assert np.linalg.norm(a - b) <= 1e-12 * np.linalg.norm(b)
    s = np.linspace(t[0], t[-1], 3001)
    assert np.max(M.dist(fast(s), full(s))) <= 1e-13
    # The windows used: about 50 data per tangent space at lam = 0, more with smoothing.
    ww = E.SplineFactor(t, np.ones(n), lam).windowed(1e-15)
    rows = 2 * np.arange(100, 110)[:, None] - 2 + np.arange(6)
    _, blocks = Wd.reference_blocks(ww, rows)
    width = blocks.shape[2]
    assert (40 <= width <= 70) if lam == 0 else (70 <= width <= 160), width


def test_far_data_with_negligible_weights_do_not_warn():
    """A long path wraps around the sphere: far pairs are antipodal, but their
    weights are ~1e-100, so neither construction warns."""
    M = Sphere(2)
    a = np.linspace(0, 6 * np.pi, 600)
    y = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], -1)
    t = np.arange(600.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", manifit.CutLocusWarning)
        manifit.make_smoothing_spline(M, t, y, lam=0.1)
        manifit.make_smoothing_spline(M, t, y, lam=0.1, tol=0)


def test_heavy_smoothing_falls_back_to_full_weights():
    t = np.arange(100.0)
    assert not E.SplineFactor(t, np.ones(100), 1e6).windowed(1e-15).worthwhile
    M = Sphere(2)
    y = _random_walk(M, np.random.default_rng(2), 100, 0.05)
    c1 = manifit.make_smoothing_spline(M, t, y, lam=1e6)
    c2 = manifit.make_smoothing_spline(M, t, y, lam=1e6, tol=0)
    np.testing.assert_array_equal(c1.tangent_vectors, c2.tangent_vectors)


def test_tol_validation():
    y = Sphere(2).random_point(0, 4)
    with pytest.raises(ValueError, match=r"`tol` must be in \[0, 1\)"):
        manifit.make_smoothing_spline(Sphere(2), np.arange(4.0), y, lam=0.1, tol=-1e-3)
    with pytest.raises(TypeError, match=r"`tol` must be a real number"):
        manifit.make_smoothing_spline(Sphere(2), np.arange(4.0), y, lam=0.1, tol="small")


def test_euclidean_path_is_direct_and_exact():
    from scipy.interpolate import make_smoothing_spline

    from manifit.manifolds import Euclidean

    rng = np.random.default_rng(3)
    n = 20000
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    y = rng.standard_normal((n, 3))
    c = manifit.make_smoothing_spline(Euclidean(3), t, y, lam=0.5)
    s = np.linspace(t[0], t[-1], 1001)
    np.testing.assert_allclose(c(s), make_smoothing_spline(t, y, lam=0.5)(s), atol=1e-9)


@pytest.mark.parametrize("lam, tol, rtol", [(np.inf, 1e-15, 1e-13), (1e7, 1e-15, 1e-8),
                                            (0.3, 0.0, 1e-13)])
def test_windowed_rows_spanning_all_data_equal_dense(monkeypatch, lam, tol, rtol):
    """Beyond the dense limit, weights that do not decay (lam = inf, heavy smoothing,
    tol = 0) still go through the windowed rows: same result, bounded memory.  For
    heavy smoothing the windowed rows carry no iterative refinement (the dense path
    does), so they agree to about 1e-9 only."""
    from manifit.methods import _lift as _fit

    M = Sphere(2)
    rng = np.random.default_rng(4)
    n = 300
    y = _random_walk(M, rng, n, 0.03)
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    dense = manifit.make_smoothing_spline(M, t, y, lam=lam, tol=tol, method="blend")
    monkeypatch.setattr(_fit, "_DENSE_MAX", 50)
    windowed = manifit.make_smoothing_spline(M, t, y, lam=lam, tol=tol, method="blend")
    scale = np.abs(dense.tangent_vectors).max()
    np.testing.assert_allclose(windowed.tangent_vectors, dense.tangent_vectors, rtol=0,
                               atol=rtol * scale)


@pytest.mark.parametrize("gap", [1e-7, 1e-9])
@pytest.mark.parametrize("lam", [0.05, 1.0, 30.0])
def test_very_uneven_times_rows_equal_the_dense_weight_matrix(gap, lam):
    """Nearly coincident times: the windowed rows (block factorisation of the
    saddle-point matrix) equal the dense rows (banded LU) without a warning."""
    rng = np.random.default_rng(5)
    n1 = 400
    t = np.cumsum(rng.uniform(0.5, 1.5, n1))
    t[200:] += gap - (t[200] - t[199])
    w = rng.uniform(0.5, 2.0, n1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ww = E.SplineFactor(t, w, lam).windowed(1e-15)
        rows = np.arange(0, 2 * n1, 3)
        lo, band = ww.rows(rows)
    W = E.weight_matrix(t, w, lam)
    dense = np.zeros((len(rows), n1 + 2 * band.shape[1]))
    for k, (a, b) in enumerate(zip(lo, band)):
        dense[k, max(a, 0) + 0:a + band.shape[1]] = b[max(-a, 0):]
    # Both are accurate to about eps * h_max / h_min (checked against a 60-digit
    # reference at n = 14: 1e-10 at gap 1e-7, 2e-8 at gap 1e-9).
    tol = np.finfo(float).eps * np.diff(t).max() / gap
    np.testing.assert_allclose(dense[:, :n1], W[rows], rtol=0, atol=tol * np.abs(W).max())
