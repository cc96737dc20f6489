"""Property-based fuzzing of the curve files and the command line: whatever the
bytes or the table, `manifit.load` gives a valid curve or a `CurveFileError`, and
`manifit fit` / `eval` exit 0 or 2 with one line, never a traceback.

The default run is bounded (fixed derandomized profile, few examples); the
``slow`` marker runs many more."""

import contextlib
import io

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import manifit
from manifit.apps.cli import main
from manifit.apps.io import CurveFileError, load, save
from manifit.manifolds import Sphere

FAST = settings(max_examples=25, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])
LONG = settings(max_examples=400, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def good_bytes(tmp_path_factory):
    d = tmp_path_factory.mktemp("fuzz")
    M = Sphere(2)
    t = np.arange(6.0)
    y = M.projection([0, 0, 1.0] + 0.3 * np.random.default_rng(5).standard_normal((6, 3)))
    save(manifit.make_smoothing_spline(M, t, y, lam=0.1, method="blend"), d / "c.npz")
    return (d / "c.npz").read_bytes()


edits = st.lists(st.tuples(st.floats(0, 1), st.integers(0, 255)), min_size=1, max_size=8)


def _damaged(data, flips, cut):
    b = bytearray(data)
    for where, value in flips:
        b[min(int(where * len(b)), len(b) - 1)] = value
    return bytes(b[:max(1, int(cut * len(b)))])


def _check_file(tmp_path, data):
    path = tmp_path / "f.npz"
    path.write_bytes(data)
    try:
        curve = load(path)
    except CurveFileError as exc:
        assert str(path) in str(exc) or "f.npz" in str(exc)
        return
    out = curve(np.linspace(*curve.domain, 7))           # a file that loads is a valid curve
    assert np.all(np.isfinite(out))


@FAST
@given(flips=edits, cut=st.floats(0.05, 1.0))
def test_damaged_curve_files_load_or_raise_one_error(tmp_path, good_bytes, flips, cut):
    _check_file(tmp_path, _damaged(good_bytes, flips, cut))


@pytest.mark.slow
@LONG
@given(flips=edits, cut=st.floats(0.05, 1.0))
def test_damaged_curve_files_long(tmp_path, good_bytes, flips, cut):
    _check_file(tmp_path, _damaged(good_bytes, flips, cut))


cells = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64).map(repr),
    st.integers(-10, 10).map(str),
    st.sampled_from(["", " ", "x", "nan", "1e400", "-0", "t", "qw", "#", "1,2", '"3"']),
)
tables = st.lists(st.lists(cells, min_size=0, max_size=6), min_size=0, max_size=12)


def _run(argv):
    err = io.StringIO()
    out = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


def _check_cli(tmp_path, rows, manifold, lam, sep):
    path = tmp_path / "d.csv"
    path.write_text("\n".join(sep.join(r) for r in rows) + "\n", encoding="utf-8")
    (tmp_path / "c.npz").unlink(missing_ok=True)          # from an earlier example
    code, _, err = _run(["fit", path, "--manifold", manifold, "--lam", lam,
                         "-o", tmp_path / "c.npz"])
    assert code in (0, 2), (code, err)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    if code == 2:
        assert len(lines) == 1 and lines[0].startswith("manifit: "), err
        assert not (tmp_path / "c.npz").exists()
        return
    assert "Traceback" not in err
    curve = load(tmp_path / "c.npz")
    assert np.all(np.isfinite(curve(np.linspace(*curve.domain, 5))))
    code, out, err = _run(["eval", tmp_path / "c.npz", "--at", "0:1:0.5", "--extrapolate"])
    assert code in (0, 2) and "Traceback" not in err


@FAST
@given(rows=tables, manifold=st.sampled_from(["euclidean:2", "sphere:2", "so3", "quaternions"]),
       lam=st.sampled_from(["0", "0.1", "inf", "1e300", "5e-324"]), sep=st.sampled_from([",", "\t"]))
def test_cli_fit_on_random_tables_exits_0_or_2(tmp_path, rows, manifold, lam, sep):
    _check_cli(tmp_path, rows, manifold, lam, sep)


@pytest.mark.slow
@LONG
@given(rows=tables, manifold=st.sampled_from(["euclidean:2", "sphere:2", "so3", "quaternions",
                                              "spd:2", "se3"]),
       lam=st.sampled_from(["0", "0.1", "inf", "1e300", "5e-324", "1e-9"]),
       sep=st.sampled_from([",", "\t"]))
def test_cli_fit_on_random_tables_long(tmp_path, rows, manifold, lam, sep):
    _check_cli(tmp_path, rows, manifold, lam, sep)


_TIMES = dict(ts=st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=2, max_size=8,
                          unique=True), noise=st.floats(0, 1))


@settings(FAST, max_examples=10)
@given(**_TIMES)
def test_cli_fit_on_valid_sphere_data_with_random_times(tmp_path, ts, noise):
    """Valid data at arbitrary increasing times (gaps down to rounding): exit 0 with
    a finite curve, or exit 2 with one line (e.g. times too close to fit)."""
    _check_random_times(tmp_path, ts, noise)


@pytest.mark.slow
@FAST
@given(**_TIMES)
def test_cli_fit_on_valid_sphere_data_with_random_times_25(tmp_path, ts, noise):
    _check_random_times(tmp_path, ts, noise)


def _check_random_times(tmp_path, ts, noise):
    ts = sorted(ts)
    rng = np.random.default_rng(len(ts))
    y = Sphere(2).projection(np.array([0, 0, 1.0]) + noise * rng.standard_normal((len(ts), 3)))
    rows = [[repr(t)] + [repr(float(v)) for v in p] for t, p in zip(ts, y)]
    _check_cli(tmp_path, [["t", "x", "y", "z"]] + rows, "sphere:2", "0.1", ",")
