"""``manifit eval`` with Unix stamps: ranges that keep their stop, full-precision
times, help and errors that say what times mean and how to fix each; rates
(``--rates body|space``) and resampling (``--rate HZ``)."""

import pathlib

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import manifit
from manifit.apps.cli import main

TUM = pathlib.Path(__file__).parent / "data" / "tum_fr1_groundtruth.txt"


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def tum_curve(tmp_path_factory):
    path = tmp_path_factory.mktemp("tum") / "c.npz"
    assert main(["fit", str(TUM), "--format", "tum", "--lam", "0", "-o", str(path)]) == 0
    return path


def _table(out):
    lines = out.strip().splitlines()
    return lines[0].split(","), [ln.split(",") for ln in lines[1:]]


def test_range_keeps_its_stop_at_unix_stamps(tum_curve, capsys):
    code, out, err = _run(["eval", tum_curve, "--at", "1305031098.6659:1305031098.7159:0.01"],
                          capsys)
    assert code == 0, err
    head, rows = _table(out)
    assert head[0] == "timestamp"
    assert [r[0] for r in rows] == ["1305031098.6659", "1305031098.6759", "1305031098.6859",
                                    "1305031098.6959", "1305031098.7059", "1305031098.7159"]
    # off the grid, the stop is not a time
    code, out, _ = _run(["eval", tum_curve, "--at", "1305031098.6659:1305031098.7158:0.01"],
                        capsys)
    assert [r[0] for r in _table(out)[1]][-1] == "1305031098.7059"


def test_help_says_what_times_mean(capsys):
    assert main(["eval", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "Numeric times are on the curve's own clock: the times of its data file as written " \
           "(Unix seconds" in out
    assert "seconds from the first time" not in out.split("ISO-8601")[0]


def test_outside_the_domain_says_the_right_fix(tum_curve, capsys):
    traj = manifit.read_tum(TUM)
    lo, hi = float(traj.t[0]), float(traj.t[-1])
    code, _, err = _run(["eval", tum_curve, "--at", "0:1:0.5"], capsys)
    assert code == 2 and "not seconds from the first time; for 0.0 s after the first time " \
                         f"write {lo!r}" in err and "--extrapolate" not in err
    code, _, err = _run(["eval", tum_curve, "--at", f"{hi + 0.01!r}"], capsys)
    assert code == 2 and "pass --extrapolate to continue the end segments" in err
    code, _, err = _run(["eval", tum_curve, "--at", f"{hi + 100!r}"], capsys)
    assert code == 2 and "give times inside the domain" in err
    code, _, err = _run(["eval", tum_curve], capsys)
    assert code == 2 and "--at" in err and "--rate HZ" in err


def test_rate_resamples_the_span(tum_curve, capsys):
    traj = manifit.read_tum(TUM)
    lo, hi = float(traj.t[0]), float(traj.t[-1])
    code, out, err = _run(["eval", tum_curve, "--rate", "50"], capsys)
    assert code == 0, err
    rows = _table(out)[1]
    s = np.array([float(r[0]) for r in rows])
    assert len(s) == int(np.floor((hi - lo) * 50 + 1e-9)) + 1 and s[0] == lo
    np.testing.assert_allclose(np.diff(s), 0.02, rtol=0, atol=1e-6)
    for bad in ("0", "-5", "inf"):
        code, _, err = _run(["eval", tum_curve, f"--rate={bad}"], capsys)
        assert code == 2 and "the rate must be a positive number" in err


@pytest.mark.parametrize("frame", ["body", "space"])
def test_rates_of_a_uniform_screw(tmp_path, capsys, frame):
    """A rotation at 0.5 rad/s about z with a constant world velocity: the rates in
    closed form (the interpolating curve of geodesic data is that motion)."""
    t = 1.7e9 + np.arange(8) * 0.1
    w = np.array([0.0, 0.0, 0.5])
    v = np.array([1.0, -2.0, 0.25])
    r = Rotation.from_rotvec(np.outer(t - t[0], w))
    p = np.outer(t - t[0], v)
    path = tmp_path / "screw.txt"
    manifit.write_tum(path, t, r, p)
    code, _, err = _run(["fit", path, "--format", "tum", "--lam", "0", "-o",
                         tmp_path / "c.npz"], capsys)
    assert code == 0, err
    code, out, err = _run(["eval", tmp_path / "c.npz", "--at", f"{float(t[1])!r},{float(t[4]) + 0.05!r}",
                           "--rates", frame], capsys)
    assert code == 0, err
    head, rows = _table(out)
    assert head == ["timestamp", "wx", "wy", "wz", "vx", "vy", "vz"]
    a = np.array(rows, dtype=float)
    np.testing.assert_allclose(a[:, 1:4], [w, w], rtol=0, atol=1e-9)
    rs = Rotation.from_rotvec(np.outer(a[:, 0] - t[0], w))
    expect = v if frame == "space" else rs.inv().apply(v)
    np.testing.assert_allclose(a[:, 4:], np.broadcast_to(expect, (2, 3)), rtol=0, atol=1e-9)


def test_rates_refused_where_they_do_not_apply(tmp_path, capsys, tum_curve):
    code, _, err = _run(["eval", tum_curve, "--rate", "10", "--rates", "body", "--nu", "1"],
                        capsys)
    assert code == 2 and "--rates writes a CSV of angular" in err
    path = tmp_path / "s.csv"
    path.write_text("t,x,y,z\n0,1,0,0\n1,0,1,0\n2,0,0,1\n")
    assert main(["fit", str(path), "-m", "sphere:2", "--lam", "0", "-o",
                 str(tmp_path / "s.npz")]) == 0
    capsys.readouterr()
    code, _, err = _run(["eval", tmp_path / "s.npz", "--at", "1", "--rates", "body"], capsys)
    assert code == 2 and "need a curve on so3, quaternions or se3; this curve is on sphere:2" \
        in err
