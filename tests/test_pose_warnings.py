"""Warnings that mean something on poses: the cut-locus and branch checks of SE3
look at its rotation block only (the translation is Euclidean), so a pose
trajectory warns exactly when its rotations alone would."""

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import manifit
from manifit.manifolds import SE3, SO, Euclidean, Product, Sphere


def _kitti_like(n=150, uturn=False, seed=0):
    """A car at 10 Hz: 4.3-5 m between poses, under 1 degree of yaw per pose
    (optionally a U-turn of 180 degrees over 40 poses)."""
    rng = np.random.default_rng(seed)
    dyaw = np.radians(rng.uniform(-0.9, 0.9, n))
    if uturn:
        dyaw[50:90] += np.radians(4.5)
    yaw = np.cumsum(dyaw)
    steps = rng.uniform(4.3, 5.0, n)
    p = np.cumsum(np.column_stack([steps * np.cos(yaw), steps * np.sin(yaw),
                                   0.01 * rng.normal(size=n)]), axis=0)
    return np.arange(n) * 0.1, Rotation.from_euler("z", yaw[:, None]), p


def _fit(M, t, y, lam, method):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        curve = manifit.make_smoothing_spline(M, t, y, lam=lam, method=method)
    return curve, sorted({w.category.__name__ for w in caught
                          if issubclass(w.category, manifit.ManifitWarning)})


@pytest.mark.parametrize("method", ["blend", "unrolled", "bezier", "bl1"])
@pytest.mark.parametrize("lam", [None, 1e-2, 1.0])
def test_kitti_steps_do_not_warn(method, lam):
    t, r, p = _kitti_like()
    curve, caught = _fit(SE3(), t, (r, p), lam, method)
    assert caught == []
    rot, _ = _fit(SO(3), t, r.as_matrix(), curve.lam, method)
    s = np.linspace(t[0], t[-1], 301)
    np.testing.assert_allclose(curve(s)[:, :3, :3], rot(s), rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", ["blend", "unrolled"])
@pytest.mark.parametrize("lam", [1e-2, 1.0])
def test_pose_warns_as_its_rotations(method, lam):
    t, r, p = _kitti_like(uturn=True)
    _, pose = _fit(SE3(), t, (r, p), lam, method)
    _, rot = _fit(SO(3), t, r.as_matrix(), lam, method)
    assert pose == rot
    if method == "blend" and lam == 1.0:
        assert pose == ["BranchWarning", "CutLocusWarning"]      # the U-turn, truly


def test_huge_translations_do_not_warn():
    rng = np.random.default_rng(0)
    g = SE3().random_point(rng, 6)
    g[:, :3, :3] = np.eye(3)
    g[:, :3, 3] *= 1e6
    _, caught = _fit(SE3(), np.arange(6.0), g, 0.0, "blend")
    assert caught == []
    M = Product(Sphere(2), Euclidean(3))
    y = M.join([np.tile([0.0, 0.0, 1.0], (6, 1)), 1e6 * rng.normal(size=(6, 3))])
    _, caught = _fit(M, np.arange(6.0), y, 1.0, "unrolled")
    assert caught == []


def test_cut_locus_ratio_and_compact_parts():
    v = np.zeros((4, 4))
    v[0, 1], v[1, 0] = -np.pi, np.pi
    v[:3, 3] = 1e9
    assert float(SE3().cut_locus_ratio(np.eye(4), v)) == pytest.approx(1.0, rel=1e-15)
    assert float(Sphere(2).cut_locus_ratio([0, 0, 1.0], [np.pi / 4, 0, 0])) == 0.25
    assert float(Euclidean(3).cut_locus_ratio(np.zeros(3), [1e9, 0, 0])) == 0.0
    assert not hasattr(Euclidean(2), "compact_parts")      # the whole manifold, by default
    parts = Product(SE3(), Euclidean(2), Sphere(1)).compact_parts(
        Product(SE3(), Euclidean(2), Sphere(1)).join([np.eye(4), np.zeros(2), [1.0, 0.0]]))
    assert [type(P).__name__ for P, _ in parts] == ["SO", "Sphere"]
    np.testing.assert_array_equal(parts[0][1], np.eye(3))
