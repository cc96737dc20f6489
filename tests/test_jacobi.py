"""Closed-form differentials of exp and log (``M.jacobi()``, manifolds/_jacobi.py and the
manifolds' modules) against finite differences."""

import zlib

import numpy as np
import pytest

from manifit.manifolds import SE3, SO, SPD, Hyperbolic, Quaternions, Sphere


def jacobi(M):
    return M.jacobi()

MANIFOLDS = [Sphere(2), Sphere(3), Quaternions(), Hyperbolic(2), SO(3), SO(4), SO(5), SE3(), SPD(3)]
IDS = [repr(M) for M in MANIFOLDS]
EPS = 1e-6

def _norm(M, p, u):
    n = np.asarray(M.norm(p, u))
    return n.reshape(n.shape + (1,) * len(M.point_shape))

def _samples(M, rng, scale):
    """Base points, and tangent vectors of length `scale` (times the injectivity radius
    when `scale` is given as a fraction of it, for near-cut-locus samples)."""
    p = M.random_point(rng, size=6)
    u = M.random_tangent(p, rng)
    return p, scale * u / _norm(M, p, u)

def _cut(M):
    """A length just below the cut locus (where it is known), else a moderate one."""
    r = float(np.ravel(M.injectivity_radius(M.random_point(0)))[0]) if not isinstance(
        M, (SPD, Hyperbolic, SE3)) else 3.0
    return 0.97 * r

def _fd(f):
    a, b = f(EPS), f(-EPS)
    return (a - b) / (2 * EPS)

@pytest.mark.parametrize("M", MANIFOLDS, ids=IDS)
@pytest.mark.parametrize("size", ["tiny", "small", "ordinary", "near-cut"])
def test_exp_log_geodesic_differentials(M, size):
    rng = np.random.default_rng(zlib.crc32(f"{M!r} {size}".encode()))   # not hash(): salted
    length = {"tiny": 1e-9, "small": 1e-4, "ordinary": 0.7, "near-cut": _cut(M)}[size]
    J = jacobi(M)
    p, v = _samples(M, rng, length)
    q = M.exp(p, v)
    dp, dq = M.random_tangent(p, rng), M.random_tangent(q, rng)
    dv = M.random_tangent(p, rng)
    scale = np.max(np.abs(q)) * (1 + length)
    # exp in v
    _, an = J.exp_jvp(p, v, None, dv[None])
    fd = _fd(lambda e: M.exp(p, v + e * dv))
    assert np.all(np.isfinite(an)) and np.abs(an[0] - fd).max() <= 1e-7 * scale
    # log in q, log in p (ambient derivative of the tangent vector)
    _, an = J.log_jvp(p, q, None, dq[None])
    fd = _fd(lambda e: M.log(p, M.exp(q, e * dq)))
    tol = 1e-7 * scale * (1 if size != "near-cut" else 100)
    assert np.all(np.isfinite(an)) and np.abs(an[0] - fd).max() <= tol
    _, an = J.log_jvp(p, q, dp[None], None)
    fd = _fd(lambda e: M.log(M.exp(p, e * dp), q))
    assert np.abs(an[0] - fd).max() <= tol
    # geodesic points in both ends, several directions at once
    taus = np.array([0.3, -0.4, 1.2])
    tau = taus.reshape((3,) + (1,) * p.ndim)           # jacobi: trailing axes of the points
    _, an = J.geodesic_jvp(p[None], q[None], tau, np.stack([dp, 0 * dp])[:, None],
                           np.stack([0 * dq, dq])[:, None])
    fa = _fd(lambda e: M.geodesic(M.exp(p, e * dp)[None], q[None], taus[:, None]))
    fb = _fd(lambda e: M.geodesic(p[None], M.exp(q, e * dq)[None], taus[:, None]))
    assert np.abs(an[0] - fa).max() <= 10 * tol and np.abs(an[1] - fb).max() <= 10 * tol

def test_fallback_is_none():
    assert jacobi(SO(2)) is None and jacobi(SPD(2, metric="log-euclidean")) is None

def test_spd_covariant_derivative_is_metric():
    """d/de <s, s>_c = 2 <Ds, s>_c with the affine-invariant metric."""
    M = SPD(3)
    rng = np.random.default_rng(0)
    c = M.random_point(rng)
    dc, s, ds = (M.random_tangent(c, rng) for _ in range(3))
    J = jacobi(M)
    Ds = J.covariant(c, dc[None], s, ds[None])[0]
    fd = _fd(lambda e: M.inner(M.exp(c, e * dc), s + e * ds, s + e * ds))
    assert np.isclose(fd, 2 * M.inner(c, Ds, s), rtol=1e-7)
    assert not np.isclose(fd, 2 * M.inner(c, ds, s), rtol=1e-3)     # the correction matters
