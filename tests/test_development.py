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
from manifit.methods._chain import chain as _chain
from manifit.methods._chain import transport as _transport
from manifit.methods._development import FRAME_MAX_DIM, _prefix_products, develop, frame_dim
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
    F = M.tangent_basis(p)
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


# ------------------------------------------------------------ compiled kernels
from manifit import kernels  # noqa: E402
from manifit.methods._chain import pole_ladder as _pole_ladder  # noqa: E402
from manifit.methods._development import compiled_develop, compiled_kind  # noqa: E402

needs_kernels = pytest.mark.skipif(not kernels.kernels_enabled(),
                                   reason="numba is not available (NumPy path only)")
COMPILED = [Sphere(1), Sphere(2), Sphere(5), SO(3)]


def _numpy_path(fn, *args, **kwargs):
    old = kernels.set_kernels(False)
    try:
        return fn(*args, **kwargs)
    finally:
        kernels.set_kernels(old)


def _pairs(M, rng, size=40):
    """Points p, q = exp_p(v) at distances 0, 1e-9 ... up to the injectivity
    radius (the cut locus included), tangent vectors x at p."""
    p = M.random_point(rng, size)
    v = M.random_tangent(p, rng)
    v = v / M.norm(p, v).reshape((size,) + (1,) * M.point_ndim)
    r = float(np.max(M.injectivity_radius(p[:1])))
    s = np.concatenate([[0.0, 1e-9, 1e-7, 1e-3], rng.uniform(0, r, size - 6),
                        r * (1 - np.array([1e-6, 0.0]))])
    q = M.exp(p, v * s.reshape((size,) + (1,) * M.point_ndim))
    return p, q, M.random_tangent(p, rng)


@pytest.mark.parametrize("M", [Sphere(1), Sphere(2), Sphere(5), SO(3), Quaternions(), SE3()],
                         ids=repr)
def test_transport_closed_forms(M):
    """Kernel = NumPy closed form (1e-13), = the pole ladder away from the cut
    locus, an isometry, and the edge goes to minus the reverse edge."""
    rng = np.random.default_rng(zlib.crc32(repr(M).encode()))
    p, q, x = _pairs(M, rng)
    if isinstance(M, Quaternions):
        q[::3] *= -1.0                       # the other representative
    a = M.transport(p, q, x)
    b = _numpy_path(M.transport, p, q, x)
    assert a.shape == b.shape == x.shape and np.all(np.isfinite(a))
    assert np.max(np.abs(M.norm(q, a) - M.norm(p, x))) <= 1e-12
    # Near the cut locus the direction of the geodesic is ill-conditioned (both
    # paths round it at eps / (r - dist)): agreement to 1e-13 short of it.
    ok = np.asarray(M.dist(p, q)) < 0.999 * np.asarray(M.injectivity_radius(p))
    assert np.max(np.abs(a[ok] - b[ok])) <= 1e-13 * max(1.0, np.max(np.abs(b)))
    far = np.asarray(M.dist(p, q)) < 0.9 * np.asarray(M.injectivity_radius(p))
    m = M.exp(p[far], 0.5 * M.log(p[far], q[far]))
    lad = _numpy_path(_pole_ladder, M, p[far], q[far], m, x[far])
    assert np.max(np.abs(a[far] - lad)) <= 1e-11
    e = M.log(p[far], q[far])
    assert np.max(np.abs(M.transport(p[far], q[far], e) + M.log(q[far], p[far]))) <= 1e-11
    # leading axes of v broadcast against p (several vectors at once)
    both = M.transport(p, q, np.stack([x, 2.0 * x]))
    assert np.max(np.abs(both[1] - 2.0 * a)) <= 1e-13 * max(1.0, np.max(np.abs(a)))


@needs_kernels
@pytest.mark.parametrize("M", COMPILED, ids=repr)
@pytest.mark.parametrize("step", [0.4, 2.5])
def test_compiled_development_agrees_with_numpy(M, step):
    """The compiled chain, developed references and data equal the NumPy
    develop() with the vectorised chain (1e-13), continued edges included."""
    rng = np.random.default_rng(zlib.crc32(f"{M!r}{step}".encode()))
    q = _walk(M, rng, 40, step, batch=(3,))
    y = M.exp(q, M.random_tangent(q, rng, 0.3))
    t = np.cumsum(rng.uniform(0.5, 1.5, 40))
    k = compiled_kind(M)
    assert k is not None
    _, P, D, cont, ratio, dratio = compiled_develop(k, M, t, q, y)

    def ref():
        chain = _chain(M, q, t)
        out = develop(M, q, M.log(q, y), chain, M.dim)
        inj = np.asarray(M.injectivity_radius(q))
        return out[2], out[3], chain[3], chain[4], np.asarray(M.norm(q, M.log(q, y))) / inj

    P0, D0, cont0, ratio0, dratio0 = _numpy_path(ref)
    assert np.array_equal(cont, cont0)
    assert step < 1 or cont.any() or isinstance(M, SO)
    scale = max(1.0, np.max(np.abs(D0)))
    assert np.max(np.abs(P - P0)) <= 1e-13 * scale
    assert np.max(np.abs(D - D0)) <= 1e-13 * scale
    assert np.max(np.abs(ratio - ratio0)) <= 1e-13
    assert np.max(np.abs(dratio - dratio0)) <= 1e-13


@needs_kernels
@pytest.mark.parametrize("M", COMPILED, ids=repr)
@pytest.mark.parametrize("lam", LAMS)
def test_compiled_lift_agrees_with_numpy_and_the_sweep(M, lam):
    rng = np.random.default_rng(zlib.crc32(f"{M!r}{lam}c".encode()))
    y = _walk(M, rng, 11, 0.4, batch=(2,))
    t = np.cumsum(rng.uniform(0.5, 1.5, 11))
    w = rng.uniform(0.5, 2.0, 11)
    for passes in (0, 3):
        c = fit_unrolled(M, t, y, w, lam=lam, passes=passes)
        ref = _numpy_path(fit_unrolled, M, t, y, w, lam=lam, passes=passes)
        sweep = _numpy_path(fit_unrolled, M, t, y, w, lam=lam, passes=passes,
                            _lift="pairwise")
        assert _rel(c._tv, ref._tv) <= 1e-13 and _rel(c._tv, sweep._tv) <= 1e-12
        assert _rel(c.reference_points, ref.reference_points) <= 1e-13


@needs_kernels
def test_compiled_lift_is_for_the_exact_types():
    class MySphere(Sphere):
        pass

    assert compiled_kind(Sphere(2)) == "sphere" and compiled_kind(SO(3)) == "so3"
    assert compiled_kind(MySphere(2)) is None and compiled_kind(SO(4)) is None
    assert compiled_kind(Quaternions()) is None
    assert _numpy_path(compiled_kind, Sphere(2)) is None
