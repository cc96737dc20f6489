"""The developed lift of the unrolled spline against the pairwise sweep.

``fit_unrolled`` lifts the data by one Euclidean smoothing spline of the data
developed along the chain of references (transported frames), or, for large
dimensions, by the banded solve carried by transport; the pairwise sweep that
carries every datum to every reference (``_lift="pairwise"``, O(n^2)) is the
reference.  On symmetric spaces, where the pole ladder is parallel transport,
the three agree to rounding.
"""

import warnings
import zlib

import numpy as np
import pytest

from manifit.manifolds import (SE3, SO, SPD, Euclidean, FixedRankPSD, Grassmann, Hyperbolic,
                               Kendall, Product, Quaternions, Sphere)
from manifit.methods.blended._chain import _chain, _transport
from manifit.methods.blended._development import (FRAME_MAX_DIM, _prefix_products, develop,
                                                  frame_dim, tangent_frames)
from manifit.methods.blended._pairwise import chain_loop
from manifit.methods.blended.unrolled import fit_unrolled

SYMMETRIC = [Euclidean(3), Sphere(1), Sphere(2), Sphere(5), SO(2), SO(3), SPD(2), SPD(3),
             SPD(3, metric="log-euclidean"), Grassmann(4, 2), Hyperbolic(2), Kendall(5, 2),
             SE3(), Quaternions(), Product(Sphere(2), Euclidean(2))]
LAMS = [0.0, 1e-3, 1.0, 1e3, np.inf]


def _walk(M, rng, n1, step, batch=()):
    p = M.random_point(rng, batch)
    out = [p]
    for _ in range(n1 - 1):
        p = M.exp(p, M.random_tangent(p, rng, step))
        out.append(p)
    return np.array(out)


def _rel(a, b):
    """Largest difference relative to the largest entry (at least 1: the data's
    scale, for control vectors that vanish at convergence)."""
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1.0)


@pytest.mark.parametrize("M", SYMMETRIC, ids=repr)
@pytest.mark.parametrize("lam", LAMS)
def test_developed_lift_equals_pairwise_sweep(M, lam):
    rng = np.random.default_rng(zlib.crc32(f"{M!r}{lam}".encode()))
    y = _walk(M, rng, 11, 0.4, batch=(2,))
    t = np.cumsum(rng.uniform(0.5, 1.5, 11))
    w = rng.uniform(0.5, 2.0, 11)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = fit_unrolled(M, t, y, w, lam=lam, _lift="pairwise")
        paths = ["frames", "transported"] if frame_dim(M) is not None else ["transported"]
        for path in paths:
            c = fit_unrolled(M, t, y, w, lam=lam, _lift=path)
            # The transported solve uses the Reinsch form, whose conditioning grows
            # with lam (a few 1e-12 at lam = 1e3 here); the frames use the engine's
            # saddle-point solve.
            tol = 1e-12 if path == "frames" or lam < 1e3 else 1e-11
            if isinstance(M, SPD) and M.metric == "affine":
                # Both sides round at cond(p) eps in the affine metric (eigh of p).
                tol *= max(1.0, float(np.max(np.linalg.cond(y))) / 10.0)
            assert _rel(c._tv, ref._tv) <= tol, path
            assert _rel(c.reference_points, ref.reference_points) <= tol, path
            assert not np.isnan(c._tv).any()


@pytest.mark.parametrize("lam", LAMS)
def test_continued_branches_on_the_circle(lam):
    """Phase unwrapping: the data go round the circle twice, several continued edges."""
    rng = np.random.default_rng(3)
    a = np.cumsum(rng.uniform(2.6, 3.6, (14, 3)), axis=0)    # steps on both sides of pi
    y = np.stack([np.cos(a), np.sin(a)], axis=-1)
    t = np.arange(14.0)
    for passes in (0, 3):          # references at the data (many continued edges), moved
        ref = fit_unrolled(Sphere(1), t, y, lam=lam, passes=passes, _lift="pairwise")
        assert ref.continued_edges.any() or passes > 0
        for path in ("frames", "transported"):
            c = fit_unrolled(Sphere(1), t, y, lam=lam, passes=passes, _lift=path)
            assert np.array_equal(c.continued_edges, ref.continued_edges)
            # Moved references: the accelerated updates amplify rounding (Anderson).
            assert _rel(c._tv, ref._tv) <= (1e-12 if passes == 0 else 1e-10)


@pytest.mark.parametrize("seed", range(4))
def test_vectorised_chain_equals_edge_by_edge(seed):
    rng = np.random.default_rng(seed)
    for M in (Sphere(1), Sphere(2), SO(3)):
        q = _walk(M, rng, 30, 1.5, batch=(3,))
        t = np.cumsum(rng.uniform(0.2, 2.0, 30))
        a, b = _chain(M, q, t), chain_loop(M, q, t)
        assert np.array_equal(a[3], b[3])
        for x, y in zip(a[:3], b[:3]):
            assert np.max(np.abs(x - y)) <= 1e-14


@pytest.mark.parametrize("M", SYMMETRIC + [FixedRankPSD(5, 2), Kendall(10, 3)], ids=repr)
def test_frames_are_orthonormal_tangent_frames(M):
    rng = np.random.default_rng(5)
    p = M.random_point(rng, (4,))
    F = tangent_frames(M, p)
    d = M.dim
    assert F.shape == (d,) + p.shape
    G = np.asarray(M.inner(p, F[:, None], F[None]))                  # (d, d, 4)
    assert np.max(np.abs(G - np.eye(d)[..., None])) <= 1e-12
    # Tangent: exp and log round trip along every frame vector.
    for j in range(d):
        back = M.log(p, M.exp(p, 1e-3 * F[j]))
        assert np.max(np.abs(back - 1e-3 * F[j])) <= 1e-9


@pytest.mark.parametrize("M", [Sphere(2), SO(3), SPD(3), Grassmann(4, 2)], ids=repr)
def test_frames_are_transported_along_the_chain(M):
    """F_i = G_i C_i equals F_0 transported edge by edge, and stays orthonormal."""
    rng = np.random.default_rng(6)
    q = _walk(M, rng, 25, 0.25)
    t = np.arange(25.0)
    chain = _chain(M, q, t)
    e, m, _, cont, _ = chain
    G, C, P, D = develop(M, q, M.log(q, q), chain, M.dim)
    F = np.einsum("j...a,...jl->l...a", G.reshape(G.shape[:2] + (-1,)), C).reshape(G.shape)
    Fi = F[:, 0]
    for i in range(24):
        Fi = _transport(M, q[i], q[i + 1], m[i], Fi, cont[i])
        assert np.max(np.abs(Fi - F[:, i + 1])) <= 1e-12 * np.max(np.abs(F[:, i + 1]))
    Gram = np.asarray(M.inner(q, F[:, None], F[None]))
    tol = 1e-12
    if isinstance(M, SPD):
        # The affine metric rounds at cond(p) eps (eigh of p).
        tol *= max(1.0, float(np.max(np.linalg.cond(q))) / 10.0)
    assert np.max(np.abs(Gram - np.eye(M.dim)[..., None])) <= tol
    # The developed references are the edges in frame coordinates, accumulated.
    eps = np.moveaxis(np.asarray(M.inner(q[:-1], F[:, :-1], e)), 0, -1)
    assert np.max(np.abs(np.diff(P, axis=0) - eps)) <= 1e-13


def test_prefix_products():
    rng = np.random.default_rng(7)
    for n in (0, 1, 2, 5, 17, 100):
        A = rng.standard_normal((n, 2, 3, 3)) / 2
        C = _prefix_products(A)
        ref = np.broadcast_to(np.eye(3), (2, 3, 3)).copy()
        assert np.allclose(C[0], ref)
        for i in range(n):
            ref = A[i] @ ref
            assert np.allclose(C[i + 1], ref, rtol=1e-12, atol=1e-14)


def test_large_dimension_uses_the_transported_solve():
    """Above FRAME_MAX_DIM (and for FixedRankPSD(3024, 20), dim ~ 6e4) no frames are built."""
    assert frame_dim(Sphere(FRAME_MAX_DIM + 1)) is None
    assert frame_dim(FixedRankPSD(3024, 20)) is None
    assert frame_dim(Sphere(2)) == 2
    M = Sphere(FRAME_MAX_DIM + 8)
    rng = np.random.default_rng(8)
    y = _walk(M, rng, 9, 0.3)
    for lam in (0.0, 1.0, np.inf):
        ref = fit_unrolled(M, np.arange(9.0), y, lam=lam, _lift="pairwise")
        c = fit_unrolled(M, np.arange(9.0), y, lam=lam)
        assert _rel(c._tv, ref._tv) <= 1e-12


def test_non_symmetric_manifold_interpolates():
    """FixedRankPSD is not a symmetric space: the pole ladder is only approximately
    linear there, so the developed lift differs from the pairwise sweep at the
    size of that error; the fit still interpolates at lam = 0."""
    M = FixedRankPSD(5, 2)
    rng = np.random.default_rng(9)
    y = _walk(M, rng, 8, 0.2)
    c = fit_unrolled(M, np.arange(8.0), y, lam=0.0)
    assert np.max(M.dist(c(np.arange(8.0)), y)) <= 1e-10
