"""The fitting methods on the manifolds of the extra set: interpolation at
``lam = 0`` and C^1 continuity of the blended spline at the inner knots."""

import warnings

import numpy as np
import pytest

import manifit
from manifit.manifolds import (
    SE3,
    SO,
    SPD,
    FixedRankPSD,
    Grassmann,
    Hyperbolic,
    Kendall,
    Product,
    Quaternions,
    Sphere,
)

if not hasattr(manifit, "make_interp_spline"):  # pragma: no cover - until the fitting API lands
    pytest.skip("manifit.make_interp_spline is not available yet", allow_module_level=True)

MANIFOLDS = [
    pytest.param(SPD(3), id="SPD(3)"),
    pytest.param(SPD(3, metric="log-euclidean"), id="SPD(3,log-euclidean)"),
    pytest.param(Grassmann(5, 2), id="Grassmann(5,2)"),
    pytest.param(FixedRankPSD(6, 2), id="FixedRankPSD(6,2)"),
    pytest.param(SE3(), id="SE3"),
    pytest.param(Quaternions(), id="Quaternions"),
    pytest.param(Hyperbolic(3), id="Hyperbolic(3)"),
    pytest.param(Kendall(6, 2), id="Kendall(6,2)"),
    pytest.param(Kendall(10, 3), id="Kendall(10,3)"),
    pytest.param(Product(Sphere(2), SO(3), Hyperbolic(2)), id="Product(Sphere(2),SO(3),Hyperbolic(2))"),
]
T = np.array([0.0, 0.7, 1.5, 2.0, 3.1, 4.0])
INTERPOLATING = ["blend", "bezier", "bl1", "bl2", "tangent"]


def _data(M, seed):
    """A geodesic plus small noise, well inside the injectivity radius."""
    rng = np.random.default_rng(seed)
    p = M.random_point(rng)
    r = float(np.min(M.injectivity_radius(p)))
    length = min(1.5, 0.25 * r)
    v = M.random_tangent(p, rng)
    v = v * (length / M.norm(p, v))
    s = np.linspace(0.0, 1.0, len(T)).reshape((-1,) + (1,) * M.point_ndim)
    pts = M.exp(np.broadcast_to(p, (len(T),) + p.shape), s * v)
    noise = M.random_tangent(pts, rng, 0.3 * length)
    return M.exp(pts, noise)


@pytest.mark.parametrize("M", MANIFOLDS)
@pytest.mark.parametrize("method", INTERPOLATING)
def test_interpolation_at_lam_zero(M, method):
    y = _data(M, 0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", manifit.CutLocusWarning)
        curve = manifit.make_interp_spline(M, T, y, method=method)
    out = curve(T)
    assert out.shape == y.shape
    assert np.all(np.isfinite(out))
    assert np.all(M.check_point(out, atol=1e-9))
    assert np.all(M.dist(out, y) <= 1e-10), M.dist(out, y).max()


@pytest.mark.parametrize("M", MANIFOLDS)
def test_blend_is_c1_at_inner_knots(M):
    y = _data(M, 1)
    curve = manifit.make_interp_spline(M, T, y, method="blend")
    tk = T[1:-1]
    c = curve(tk)

    def right(e):
        return M.log(c, curve(tk + e)) / e

    def left(e):
        return -M.log(c, curve(tk - e)) / e

    # One-sided differences at 1e-6: O(eps) truncation, so agreement to 1e-4.
    r, l = right(1e-6), left(1e-6)
    scale = M.norm(c, r)
    assert np.all(scale > 0)
    assert np.all(M.norm(c, r - l) <= 1e-4 * scale), (M.norm(c, r - l) / scale).max()
    # Richardson-extrapolated (O(eps^2)) one-sided velocities agree far better.
    r2, l2 = 2 * right(1e-5) - right(2e-5), 2 * left(1e-5) - left(2e-5)
    assert np.all(M.norm(c, r2 - l2) <= 1e-7 * scale), (M.norm(c, r2 - l2) / scale).max()


@pytest.mark.parametrize("M", MANIFOLDS[:3])
def test_smoothing_spline_runs(M):
    """lam > 0 smooths: residuals grow with lam, the output stays on M."""
    y = _data(M, 2)
    d = []
    for lam in (1e-3, 1.0):
        curve = manifit.make_smoothing_spline(M, T, y, lam=lam)
        out = curve(T)
        assert np.all(M.check_point(out, atol=1e-9))
        d.append(np.sum(M.dist(out, y) ** 2))
    assert 0 < d[0] < d[1]
