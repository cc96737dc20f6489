"""The Euclidean engine against references we did not write: SciPy's smoothing and
natural cubic splines, and an extended-precision (mpmath) solution of the same
quadratic problem."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline, make_smoothing_spline

from _util import uneven_times
from manifit import engine as E


def _eval_controls(t, x, s):
    ctl = E.segment_controls(t, x)
    k = np.clip(np.searchsorted(t, s, "right") - 1, 0, len(t) - 2)
    tau = (s - t[k]) / np.diff(t)[k]
    return np.einsum("mj,mj...->m...", E.bernstein3(tau), ctl[k])


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("lam", [1e-4, 1e-2, 0.3, 3.0])
def test_equals_scipy_smoothing_spline(seed, lam):
    rng = np.random.default_rng(seed)
    n, m = rng.integers(5, 30), rng.integers(1, 4)
    t = uneven_times(rng, n)
    y = rng.standard_normal((n, m))
    w = rng.uniform(0.5, 2.0, n)
    s = np.linspace(t[0], t[-1], 997)
    ref = make_smoothing_spline(t, y, w, lam)(s)
    got = _eval_controls(t, E.fit_controls(t, y, w, lam), s)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-10 * np.abs(ref).max())


@pytest.mark.parametrize("seed", range(4))
def test_lam_zero_is_natural_cubic_spline(seed):
    rng = np.random.default_rng(seed)
    n = rng.integers(3, 40)
    t = uneven_times(rng, n, 0.05, 2.0)
    y = rng.standard_normal((n, 2))
    s = np.linspace(t[0], t[-1], 1001)
    ref = CubicSpline(t, y, bc_type="natural")
    x = E.fit_controls(t, y, np.ones(n), 0.0)
    np.testing.assert_allclose(_eval_controls(t, x, s), ref(s), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(x[0], y[0])              # p_0 = d_0 exactly
    g, dg = E.knot_values_and_slopes(t, y, np.ones(n), 0.0)
    np.testing.assert_array_equal(g, y)                     # interpolation is exact
    np.testing.assert_allclose(dg, ref(t, 1), rtol=0, atol=1e-11)


def _mp_reference(t, y, w, lam):
    """The smoothing spline's knot values by the Reinsch equations in 40 digits."""
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 40
    n = len(t) - 1
    h = [mp.mpf(t[i + 1]) - mp.mpf(t[i]) for i in range(n)]
    Q, R = mp.zeros(n + 1, n - 1), mp.zeros(n - 1, n - 1)
    for j in range(1, n):
        Q[j - 1, j - 1], Q[j, j - 1], Q[j + 1, j - 1] = 1 / h[j - 1], -1 / h[j - 1] - 1 / h[j], 1 / h[j]
        R[j - 1, j - 1] = (h[j - 1] + h[j]) / 3
        if j < n - 1:
            R[j - 1, j] = R[j, j - 1] = h[j] / 6
    D = mp.diag([1 / mp.mpf(float(x)) for x in w])
    Y = mp.matrix([mp.mpf(float(v)) for v in y])
    gam = mp.lu_solve(R + mp.mpf(lam) * Q.T * D * Q, Q.T * Y)
    g = Y - mp.mpf(lam) * D * Q * gam
    return np.array([float(v) for v in g])


@pytest.mark.parametrize("lam, atol", [(1e-6, 1e-13), (1.0, 1e-13), (1e3, 1e-13), (1e6, 1e-13),
                                       (1e9, 1e-13), (1e12, 1e-13)])
def test_machine_precision_against_extended_precision(lam, atol):
    """Very uneven spacings (h_max/h_min ~ 600) and heavy smoothing: SciPy's own
    B-spline solve loses digits there (we measured 2e-7 at lam = 1e6 and O(1) errors
    at lam = 1e12); ours stays at rounding level."""
    rng = np.random.default_rng(0)
    n = 40
    t = np.sort(rng.uniform(0, 10, n))
    y = rng.standard_normal(n)
    w = rng.uniform(0.5, 2, n)
    ref = _mp_reference(t, y, w, lam)
    g, _ = E.knot_values_and_slopes(t, y[:, None], w, lam)
    np.testing.assert_allclose(g[:, 0], ref, rtol=0, atol=atol)


def test_lam_inf_is_weighted_line_and_limit_of_large_lam():
    rng = np.random.default_rng(3)
    n = 20
    t = uneven_times(rng, n)
    y = rng.standard_normal((n, 2))
    w = rng.uniform(0.5, 2, n)
    g, dg = E.knot_values_and_slopes(t, y, w, np.inf)
    A = np.c_[np.ones(n), t] * np.sqrt(w)[:, None]
    coef = np.linalg.lstsq(A, y * np.sqrt(w)[:, None], rcond=None)[0]
    np.testing.assert_allclose(g, np.c_[np.ones(n), t] @ coef, atol=1e-13)
    np.testing.assert_allclose(dg, np.broadcast_to(coef[1], dg.shape), atol=1e-13)
    g_big, _ = E.knot_values_and_slopes(t, y, w, 1e13)
    np.testing.assert_allclose(g_big, g, atol=1e-10)


@pytest.mark.parametrize("lam", [0.0, 0.1, 10.0, np.inf])
def test_weight_matrix_rows_sum_to_one_and_reproduce_fit(lam):
    rng = np.random.default_rng(5)
    n = 11
    t = uneven_times(rng, n)
    w = rng.uniform(0.5, 2, n)
    W = E.weight_matrix(t, w, lam)
    assert W.shape == (2 * n, n)
    np.testing.assert_allclose(W.sum(axis=1), 1.0, rtol=0, atol=1e-15)
    y = rng.standard_normal((n, 3))
    np.testing.assert_allclose(W @ y, E.fit_controls(t, y, w, lam), atol=1e-12)
    # The paper's (17)/(38): with p_i the C^1 junction, the spline interpolates p_i at t_i.
    g, _ = E.knot_values_and_slopes(t, y, w, lam)
    inner = np.arange(1, n - 1)
    x = W @ y
    np.testing.assert_allclose(E.junction(t, x[2 * inner], x[2 * inner + 1], inner), g[inner],
                               atol=1e-12)


def test_time_scaling_convention():
    """lam scales like h^3: the paper's lambda on unit times is lam = h^3 / lambda."""
    rng = np.random.default_rng(8)
    n, a = 9, 2.5
    t = np.arange(n, dtype=float)
    y = rng.standard_normal((n, 1))
    w = np.ones(n)
    g1, _ = E.knot_values_and_slopes(t, y, w, 0.2)
    g2, _ = E.knot_values_and_slopes(a * t, y, w, 0.2 * a ** 3)
    np.testing.assert_allclose(g1, g2, atol=1e-13)


def test_two_points_is_the_segment():
    t = np.array([1.0, 3.0])
    y = np.array([[0.0, 1.0], [2.0, -1.0]])
    for lam in (0.0, 1.0, np.inf):
        g, dg = E.knot_values_and_slopes(t, y, np.ones(2), lam)
        np.testing.assert_array_equal(g, y)
        np.testing.assert_allclose(dg, [[1.0, -1.0]] * 2)


@pytest.mark.parametrize("lam", [1e-4, 1e-2, 1.0, 100.0, 1e4])
def test_nearly_coincident_times(lam):
    """Two pairs of times 1e-7 apart (h_min/h_max ~ 3e-8): the Reinsch normal equations
    lose every digit here (0.25 at lam = 100); the saddle-point solve does not."""
    rng = np.random.default_rng(0)
    n = 60
    t = np.sort(rng.uniform(0, n, n))
    t[20] = t[19] + 1e-6 * (t[21] - t[19])
    t[40] = t[39] + 1e-7
    y = rng.standard_normal(n)
    w = rng.uniform(0.5, 2, n)
    ref = _mp_reference(t, y, w, lam)
    g, _ = E.knot_values_and_slopes(t, y[:, None], w, lam)
    np.testing.assert_allclose(g[:, 0], ref, rtol=0, atol=1e-8)
