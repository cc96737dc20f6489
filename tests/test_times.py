"""Times of every numpy unit (manifit/_times.py): datetime64 from years to
attoseconds without the wrap of int64 unit conversions, the same instant in any
unit at the same seconds, timedelta64 times as durations in seconds, and clear
errors where seconds cannot count them."""

import numpy as np
import pytest

import manifit
from manifit.manifolds import Euclidean, Sphere

DAY = 86400.0


def _on_circle(n):
    a = np.linspace(0.0, 2.0, n)
    return np.stack([np.cos(a), np.sin(a), 0.2 + 0.0 * a], axis=-1) / np.sqrt(1.04)


def test_a_fit_on_days_evaluates_at_the_same_dates_in_nanoseconds():
    # 1600 .. 2250: the span is 2e19 ns, beyond int64 counts of nanoseconds
    days = np.array(["1600-01-01", "1700-03-01", "1850-07-14", "1969-12-31", "2000-02-29",
                     "2120-10-10", "2250-12-31"], dtype="datetime64[D]")
    seconds = (days.astype(np.int64) - days[0].astype(np.int64)) * DAY        # reference
    y = _on_circle(len(days))
    curve = manifit.make_smoothing_spline(Sphere(2), days, y, lam=1e-3 * DAY ** 3)
    np.testing.assert_array_equal(curve.t, seconds)
    assert curve.time_origin == days[0]
    inside = days[1:]                                # the dates nanoseconds can hold
    ns = inside.astype("datetime64[ns]")
    assert (ns.astype("datetime64[D]") == inside).all()
    np.testing.assert_array_equal(curve(ns), curve(seconds[1:]))
    np.testing.assert_array_equal(curve(ns), curve(inside))
    # between the days: an hour before each date, in seconds and in ns
    hour = ns - np.timedelta64(3600, "s")
    np.testing.assert_array_equal(curve(hour), curve(seconds[1:] - 3600.0))


@pytest.mark.parametrize("unit,text,seconds", [
    ("M", ["2020-01", "2020-02", "2020-03", "2020-05"], [0.0, 31 * DAY, 60 * DAY, 121 * DAY]),
    ("Y", ["2019", "2020", "2021", "2024"], [0.0, 365 * DAY, 731 * DAY, 1826 * DAY]),
    ("W", ["2024-01-04", "2024-01-11", "2024-02-01"], [0.0, 7 * DAY, 28 * DAY]),
])
def test_months_years_and_weeks_count_from_their_first_day(unit, text, seconds):
    t = np.array(text, dtype=f"datetime64[{unit}]")
    y = np.arange(2.0 * len(t)).reshape(len(t), 2) ** 2
    curve = manifit.make_interp_spline(Euclidean(2), t, y)
    np.testing.assert_array_equal(curve.t, seconds)
    assert curve.time_origin == t[0] and curve.time_origin.dtype == t.dtype
    np.testing.assert_allclose(curve(t), y, atol=1e-9)
    # the second knot as a date of another unit
    day = t[1].astype("datetime64[D]")
    np.testing.assert_array_equal(curve(day), curve(seconds[1]))


def test_attoseconds_and_their_mix_with_nanoseconds():
    t = np.array([0, 10 ** 18, 25 * 10 ** 17, 4 * 10 ** 18], dtype="datetime64[as]")
    y = np.array([[0.0], [1.0], [0.5], [2.0]])
    curve = manifit.make_smoothing_spline(Euclidean(1), t, y, lam=0.1)
    np.testing.assert_array_equal(curve.t, [0.0, 1.0, 2.5, 4.0])
    s = np.array([1_500_000_000, 3_000_000_001], dtype="datetime64[ns]")
    np.testing.assert_allclose(curve(s), curve(np.array([1.5, 3.000000001])), rtol=0, atol=1e-15)
    back = np.array([1, 999], dtype="datetime64[as]")          # below a nanosecond
    np.testing.assert_array_equal(curve(back), curve(np.array([1e-18, 999e-18])))


def test_timedelta_times_are_durations_in_seconds():
    t = np.array([0, 1500, 4000, 4250, 9000], dtype="timedelta64[ms]")
    y = _on_circle(5)
    a = manifit.make_smoothing_spline(Sphere(2), t, y, lam=0.05)
    b = manifit.make_smoothing_spline(Sphere(2), [0.0, 1.5, 4.0, 4.25, 9.0], y, lam=0.05)
    np.testing.assert_array_equal(a.t, [0.0, 1.5, 4.0, 4.25, 9.0])
    assert a.time_origin is None and a.lam == b.lam
    s = np.array([250, 3_333_000], dtype="timedelta64[us]")
    np.testing.assert_array_equal(a(s), b(np.array([0.00025, 3.333])))
    np.testing.assert_array_equal(a(s), a(np.array([0.00025, 3.333])))
    c = manifit.fit_unrolled(Sphere(2), t.astype("timedelta64[ns]"), y, lam=0.05)
    np.testing.assert_array_equal(c.t, [0.0, 1.5, 4.0, 4.25, 9.0])


def test_every_entry_point_takes_the_units():
    t = np.array(["2024-01", "2024-02", "2024-03", "2024-04", "2024-05", "2024-06"],
                 dtype="datetime64[M]")
    y = _on_circle(6)
    lam, lams, _ = manifit.select_lam(Sphere(2), t, y)
    assert lams[0] < lam < lams[-1] * 1.01
    assert manifit.cross_validate(Sphere(2), t, y, lams=[lam]).shape == (1,)
    g = manifit.geodesic_regression(Sphere(2), t, y)
    assert g.time_origin == t[0]
    np.testing.assert_allclose(g.t[-1], 152 * DAY)
    c = manifit.make_smoothing_spline(Sphere(2), t, y, lam=lam)
    assert float(manifit.objective(c, t, y)) == pytest.approx(float(manifit.objective(c, c.t, y)))
    assert float(manifit.objective_value(c, t, y)) == pytest.approx(
        float(manifit.objective_value(c, c.t, y)))
    with pytest.raises(TypeError, match="`t` must be real numbers for a curve fitted to float"):
        manifit.objective(manifit.make_smoothing_spline(Sphere(2), c.t, y, lam=lam), t, y)


def test_clear_errors():
    y = _on_circle(3)
    with pytest.raises(ValueError, match=r"`t` must be timedelta64 of a unit of fixed length.*"
                                         r"timedelta64\[M\]"):
        manifit.make_interp_spline(Sphere(2), np.array([0, 1, 2], dtype="timedelta64[M]"), y)
    with pytest.raises(ValueError, match=r"`t` must lie within about 1e11 years of 1970.*t\[2\]"):
        manifit.make_interp_spline(Sphere(2), np.array([0, 1, 2 ** 62], dtype="datetime64[s]"), y)
    with pytest.raises(ValueError, match=r"`t` must not contain NaT; t\[1\] = NaT"):
        manifit.make_interp_spline(Sphere(2), np.array([0, "NaT", 2], dtype="timedelta64[s]"), y)
    curve = manifit.make_interp_spline(Sphere(2), np.array([0, 1, 2], dtype="datetime64[D]"), y)
    with pytest.raises(ValueError, match=r"`s` must lie within about 1e11 years"):
        curve(np.array([2 ** 62], dtype="datetime64[D]"))
    with pytest.raises(ValueError, match=r"`s` must be timedelta64 of a unit of fixed length"):
        curve(np.array([1], dtype="timedelta64[Y]"))
    with pytest.raises(ValueError, match=r"`s` must not contain NaT; s.flat\[0\] = NaT"):
        curve(np.array(["NaT"], dtype="timedelta64[s]"))
