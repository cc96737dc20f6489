"""datetime64 times: fitting, evaluation, the origin on the curve and in curve files."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import manifit
from manifit.manifolds import SO, Sphere


def _data(n=10, seed=0):
    rng = np.random.default_rng(seed)
    sec = np.concatenate([[0.0], np.cumsum(rng.uniform(0.2, 0.9, n - 1))])
    y = Sphere(2).projection(np.array([1.0, 0.0, 0.0]) + 0.3 * rng.normal(size=(n, 3)))
    origin = np.datetime64("2024-03-01T12:00:00.250", "ns")
    stamps = origin + np.round(sec * 1e9).astype("timedelta64[ns]")
    return stamps, (stamps - origin) / np.timedelta64(1, "s"), y


@pytest.mark.parametrize("method", ["blend", "bezier", "unrolled"])
def test_datetime_fit_equals_seconds_fit(method):
    stamps, sec, y = _data()
    a = manifit.make_smoothing_spline(Sphere(2), stamps, y, lam=0.1, method=method)
    b = manifit.make_smoothing_spline(Sphere(2), sec, y, lam=0.1, method=method)
    np.testing.assert_array_equal(a.t, b.t)
    assert a.time_origin == stamps[0] and a.time_origin.dtype == stamps.dtype
    assert b.time_origin is None
    s = np.linspace(sec[0], sec[-1], 13)
    np.testing.assert_array_equal(a(s), b(s))               # floats: seconds from the origin
    when = stamps[0] + np.round(s * 1e9).astype("timedelta64[ns]")
    np.testing.assert_allclose(a(when), b(s), atol=1e-12)
    np.testing.assert_allclose(a(when, 1), b(s, 1), atol=1e-9)
    assert a(when.reshape(1, 13)).shape == (1, 13, 3)
    assert a(stamps[3]).shape == (3,)                       # a datetime64 scalar


def test_datetime_units_mix_and_lam_none():
    stamps, sec, y = _data(12)
    ms = stamps.astype("datetime64[ms]")
    curve = manifit.make_smoothing_spline(Sphere(2), ms, y)            # lam chosen by GCV
    assert curve.lam_search is not None and curve.time_origin == ms[0]
    np.testing.assert_allclose(curve(stamps[2]), curve((stamps[2] - ms[0]) / np.timedelta64(1, "s")),
                               rtol=0, atol=1e-15)
    # evaluation in another unit than the fit
    s = np.datetime64("2024-03-01T12:00:01", "s")
    np.testing.assert_allclose(curve(s), curve(0.75), atol=1e-15)


def test_datetime_fit_unrolled_and_interp():
    stamps, sec, y = _data()
    a = manifit.fit_unrolled(Sphere(2), stamps, y, lam=0.1)
    assert a.time_origin == stamps[0]
    np.testing.assert_array_equal(a(sec), manifit.fit_unrolled(Sphere(2), sec, y, lam=0.1)(sec))
    r = Rotation.from_rotvec(np.outer(sec, [0, 0, 0.3]))
    c = manifit.make_interp_spline(SO(3), stamps, r)
    np.testing.assert_allclose(c.angular_velocity(stamps), np.tile([0, 0, 0.3], (10, 1)),
                               atol=1e-9)


def test_datetime_origin_survives_curve_files(tmp_path):
    stamps, sec, y = _data()
    for method in ["blend", "unrolled"]:
        curve = manifit.make_smoothing_spline(Sphere(2), stamps, y, lam=0.1, method=method)
        curve.save(tmp_path / "c.npz")
        back = manifit.load(tmp_path / "c.npz")
        assert back.time_origin == curve.time_origin
        assert back.time_origin.dtype == np.dtype("datetime64[ns]")
        np.testing.assert_array_equal(back(stamps), curve(stamps))
    plain = manifit.make_smoothing_spline(Sphere(2), sec, y, lam=0.1, method="blend")
    plain.save(tmp_path / "p.npz")
    assert manifit.load(tmp_path / "p.npz").time_origin is None


def test_datetime_errors():
    stamps, sec, y = _data()
    bad = stamps.copy()
    bad[4] = np.datetime64("NaT")
    with pytest.raises(ValueError, match=r"`t` must not contain NaT; t\[4\] = NaT"):
        manifit.make_smoothing_spline(Sphere(2), bad, y, lam=0.1)
    with pytest.raises(ValueError, match=r"`t` must not contain NaT; t\[4\] = NaT"):
        manifit.fit_unrolled(Sphere(2), bad, y, lam=0.1)
    swapped = stamps.copy()
    swapped[[2, 3]] = swapped[[3, 2]]
    with pytest.raises(ValueError, match=r"`t` must be strictly increasing; t\[2\]"):
        manifit.make_smoothing_spline(Sphere(2), swapped, y, lam=0.1)
    with pytest.raises(ValueError, match="`t` must be 1-D"):
        manifit.make_smoothing_spline(Sphere(2), stamps.reshape(2, 5), y, lam=0.1)
    curve = manifit.make_smoothing_spline(Sphere(2), stamps, y, lam=0.1)
    with pytest.raises(ValueError, match="`s` must lie in the domain"):
        curve(stamps[0] - np.timedelta64(1, "s"))
    with pytest.raises(ValueError, match=r"`s` must not contain NaT; s.flat\[1\]"):
        curve(np.array([stamps[0], np.datetime64("NaT")]))
    plain = manifit.make_smoothing_spline(Sphere(2), sec, y, lam=0.1)
    with pytest.raises(TypeError, match="`s` must be real numbers for a curve fitted to float"):
        plain(stamps[:2])
    with pytest.raises(TypeError, match="`s` must be array_like of real numbers"):
        curve("2024-03-01")


def test_datetime_geodesic_regression_equals_seconds_fit():
    stamps, sec, y = _data(9, seed=3)
    a = manifit.geodesic_regression(Sphere(2), stamps, y)
    b = manifit.geodesic_regression(Sphere(2), sec, y)
    assert a.time_origin == stamps[0] and b.time_origin is None
    assert a.t_ref == b.t_ref
    np.testing.assert_array_equal(a.velocity, b.velocity)
    np.testing.assert_allclose(a(stamps), b(sec), atol=1e-12)
    with pytest.raises(ValueError, match=r"t\[2\] = NaT"):
        manifit.geodesic_regression(Sphere(2), np.where(np.arange(9) == 2, np.datetime64("NaT"),
                                                        stamps), y)


def test_datetime_select_lam_and_cross_validate_equal_seconds():
    stamps, sec, y = _data(14, seed=4)
    a = manifit.select_lam(Sphere(2), stamps, y)
    b = manifit.select_lam(Sphere(2), sec, y)
    assert a[0] == b[0]
    np.testing.assert_array_equal(a[2], b[2])
    lams = np.array([1e-3, 1e-1, 10.0])
    np.testing.assert_array_equal(manifit.cross_validate(Sphere(2), stamps, y, lams=lams),
                                  manifit.cross_validate(Sphere(2), sec, y, lams=lams))
