"""manifit.dask on a LocalCluster with two worker processes: equal to the in-memory path."""

import numpy as np
import pytest

import manifit
from manifit.manifolds import SO, Sphere

da = pytest.importorskip("dask.array")
distributed = pytest.importorskip("dask.distributed")
import manifit.dask as mdask  # noqa: E402


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


def _data(M, n, B, seed):
    rng = np.random.default_rng(seed)
    p = M.random_point(rng, (B,))
    v = M.random_tangent(p, rng, 0.3)
    tt = np.linspace(0, 1, n)[:, None] * np.ones(B)[None]
    return M.exp(np.broadcast_to(p, (n,) + p.shape),
                 tt.reshape(tt.shape + (1,) * M.point_ndim) * v[None])


@pytest.mark.parametrize("M", [SO(3), Sphere(2)], ids=["SO3", "S2"])
def test_resample_equals_in_memory(client, M):
    t = np.array([0.0, 0.7, 1.5, 2.0, 3.1, 4.0])
    y = _data(M, 6, 40, 1)
    s = np.linspace(0, 4, 33)
    dy = da.from_array(y, chunks=(6, 15) + M.point_shape)
    out = mdask.resample(M, t, dy, s, lam=0.05)
    assert out.shape == (33, 40) + M.point_shape
    got = out.compute()
    ref = manifit.make_smoothing_spline(M, t, y, lam=0.05)(s)
    # Equal to rounding: BLAS may sum a chunk's columns in another order.
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-15)


def test_fit_returns_lazy_curves_and_representation(client):
    M = SO(3)
    t = np.arange(5.0)
    y = _data(M, 5, 12, 2)
    curves = mdask.fit(M, t, da.from_array(y, chunks=(5, 5, 3, 3)), lam=0.1, method="bl2")
    assert curves.chunks == (5, 5, 2)
    ref = manifit.make_smoothing_spline(M, t, y, lam=0.1, method="bl2")
    s = np.array([[0.5, 1.5], [2.5, 3.5]])
    np.testing.assert_allclose(curves(s).compute(), ref(s), rtol=0, atol=1e-15)
    np.testing.assert_allclose(curves.tangent_vectors.compute(), ref.tangent_vectors,
                               rtol=0, atol=1e-15)
    assert len(curves.compute_curves()) == 3


def test_bad_input_fails_eagerly():
    M = Sphere(2)
    y = _data(M, 4, 6, 3)
    with pytest.raises(ValueError, match="`lam` must be >= 0"):
        mdask.resample(M, np.arange(4.0), da.from_array(y), [0.5], lam=-1.0)
    with pytest.raises(ValueError, match="exactly one batch axis"):
        mdask.fit(M, np.arange(4.0), da.from_array(y[:, :, None]), lam=0.1)


@pytest.mark.parametrize("M, method", [(SO(3), "blend"), (Sphere(2), "bl1"),
                                       (manifit.manifolds.Euclidean(2), "blend"),
                                       (Sphere(2), "unrolled")],
                         ids=["SO3-blend", "S2-bl1", "R2-blend", "S2-unrolled"])
def test_lam_none_is_one_lam_for_the_batch(client, M, method):
    """lam=None: the in-memory rule (one lam for the whole batch), not one per chunk.

    The batch score is the sum of the chunks' scores, equal to the in-memory
    score to rounding (1e-16 relative); the bounded Brent refinement amplifies
    that to about 1e-10 in lam, hence the tolerances."""
    rng = np.random.default_rng(7)
    t = np.linspace(0, 5, 9)
    y = _data(M, 9, 30, 4)
    y = M.exp(y, M.random_tangent(y, rng, 0.1))
    dy = da.from_array(y, chunks=(9, 7) + M.point_shape)
    ref = manifit.make_smoothing_spline(M, t, y, method=method)
    curves = mdask.fit(M, t, dy, method=method)
    assert curves.lam == pytest.approx(ref.lam, rel=1e-8)
    assert all(c.lam == curves.lam for c in curves.compute_curves())
    s = np.linspace(0, 5, 41)
    got = curves(s).compute()
    print("max |dask - in memory| =", np.abs(got - ref(s)).max(), "lam rel diff =",
          abs(curves.lam / ref.lam - 1))
    np.testing.assert_allclose(got, ref(s), rtol=0, atol=1e-9)
    out = mdask.resample(M, t, dy, s, method=method).compute()
    np.testing.assert_allclose(out, ref(s), rtol=0, atol=1e-9)
    # Per-chunk choices (the old behaviour) differ from the in-memory fit by far more.
    own = [manifit.make_smoothing_spline(M, t, y[:, i:i + 7], method=method).lam
           for i in range(0, 30, 7)]
    assert max(abs(v / ref.lam - 1) for v in own) > 1e-3


def test_lam_none_refit_rule_matches_in_memory(client):
    """lam_search="refit": the sum of the chunks' refit scores, as in memory."""
    M = Sphere(2)
    rng = np.random.default_rng(8)
    t = np.linspace(0, 5, 9)
    y = _data(M, 9, 12, 5)
    y = M.exp(y, M.random_tangent(y, rng, 0.1))
    dy = da.from_array(y, chunks=(9, 5, 3))
    ref = manifit.make_smoothing_spline(M, t, y, lam_search="refit")
    curves = mdask.fit(M, t, dy, lam_search="refit")
    assert curves.lam == pytest.approx(ref.lam, rel=1e-8)
    s = np.linspace(0, 5, 21)
    np.testing.assert_allclose(curves(s).compute(), ref(s), rtol=0, atol=1e-9)


def test_datetime_times_equal_seconds(client):
    M = Sphere(2)
    sec = np.array([0.0, 0.7, 1.5, 2.0, 3.1, 4.0])
    stamps = np.datetime64("2025-06-01T00:00:00", "ms") + np.round(sec * 1e3).astype(
        "timedelta64[ms]")
    y = _data(M, 6, 8, 3)
    dy = da.from_array(y, chunks=(6, 4, 3))
    s = np.linspace(0, 4, 9)
    when = stamps[0] + np.round(s * 1e3).astype("timedelta64[ms]")
    curves = mdask.fit(M, stamps, dy, lam=0.05)
    assert curves.time_origin == stamps[0]
    ref = manifit.make_smoothing_spline(M, sec, y, lam=0.05)(s)
    np.testing.assert_allclose(curves(when).compute(), ref, rtol=0, atol=1e-12)
    assert all(c.time_origin == stamps[0] for c in curves.compute_curves())
    got = mdask.resample(M, stamps, dy, when, lam=0.05).compute()
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)
    with pytest.raises(TypeError, match="real numbers"):
        mdask.fit(M, sec, dy, lam=0.05)(when)
