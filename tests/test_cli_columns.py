"""The command line's data layouts: headers select and order columns, rounded
values are projected, standard input and output, names and numbers of the output,
the residual's metric, TUM / KITTI files and ISO-8601 times."""

import io
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import manifit
from manifit.apps.cli import main
from manifit.apps.io import load
from manifit.manifolds import SE3, SO, Quaternions


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def rot():
    rng = np.random.default_rng(3)
    t = np.round(np.arange(0, 9.7, 0.8), 10)
    r = Rotation.from_rotvec(np.outer(t, [0.1, 0.2, 0.3]) + 0.05 * rng.standard_normal((13, 3)))
    return t, r


def _table(path, header, rows, sep=","):
    with open(path, "w") as f:
        if header is not None:
            f.write(sep.join(header) + "\n")
        for row in rows:
            f.write(sep.join(map(str, row)) + "\n")
    return path


def _quat_rows(t, r, order):
    q = dict(zip("xyzw", r.as_quat().T))
    return [[repr(float(ti))] + [repr(float(q[c][i])) for c in order] for i, ti in enumerate(t)]


@pytest.mark.parametrize("spec", ["so3", "quaternions"])
@pytest.mark.parametrize("names", [("qw", "qx", "qy", "qz"), ("w", "x", "y", "z"),
                                   ("qx", "qy", "qz", "qw"), ("q_z", "q_w", "q_x", "q_y")])
def test_quaternion_header_orders_columns(tmp_path, capsys, rot, spec, names):
    """A header `t,qw,qx,qy,qz` is read as such (scalar first), in every order."""
    t, r = rot
    order = [n[-1] for n in names]
    path = _table(tmp_path / "q.csv", ["t", *names], _quat_rows(t, r, order))
    code, out, err = _run(["fit", path, "-m", spec, "--lam", "0", "-o", tmp_path / "c.npz"],
                          capsys)
    assert code == 0, err
    curve = load(tmp_path / "c.npz")
    got = curve(t)
    ref = r.as_matrix() if spec == "so3" else r.as_quat()
    if spec == "quaternions":                 # q and -q are one rotation
        got = got * np.sign(np.sum(got * ref, axis=1))[:, None]
    np.testing.assert_allclose(got, ref, atol=1e-12)
    # eval writes the same columns, same order, same convention
    code, out, err = _run(["eval", tmp_path / "c.npz", "--at", "0,0.8,9.6"], capsys)
    lines = out.splitlines()
    assert lines[0] == ",".join(["t", *names])
    back = np.loadtxt(lines[1:], delimiter=",")
    q = dict(zip(order, back[:, 1:].T))
    rq = Rotation.from_quat(np.column_stack([q[c] for c in "xyzw"]))
    assert np.max((rq.inv() * r[[0, 1, 12]]).magnitude()) < 1e-12
    # and the output is valid input again
    (tmp_path / "back.csv").write_text(out)
    assert main(["fit", str(tmp_path / "back.csv"), "-m", spec, "--lam", "0"]) == 0


def test_rotation_entries_and_12_column_pose(tmp_path, capsys, rot):
    t, r = rot
    m = r.as_matrix()
    p = np.column_stack([t, -t, 0.5 * t])
    # so3 by named entries, transposed order in the file
    names = [f"r{j}{i}" for i in range(3) for j in range(3)]
    rows = [[repr(float(ti))] + [repr(float(mi[j, i])) for i in range(3) for j in range(3)]
            for ti, mi in zip(t, m)]
    path = _table(tmp_path / "r.csv", ["time", *names], rows)
    code, _, err = _run(["fit", path, "-m", "so3", "--lam", "0", "-o", tmp_path / "r.npz"], capsys)
    assert code == 0, err
    np.testing.assert_allclose(load(tmp_path / "r.npz")(t), m, atol=1e-12)
    # se3 from the 12-column [R | t], with and without a header
    top = np.concatenate([m, p[:, :, None]], axis=2).reshape(13, 12)
    rows = [[repr(float(ti))] + [repr(float(v)) for v in row] for ti, row in zip(t, top)]
    names = [f"r{i}{j}" if j < 3 else "t" + "xyz"[i] for i in range(3) for j in range(4)]
    for header in (["t", *names], None):
        path = _table(tmp_path / "p.csv", header, rows)
        code, _, err = _run(["fit", path, "-m", "se3", "--lam", "0", "-o", tmp_path / "p.npz"],
                            capsys)
        assert code == 0, err
        g = load(tmp_path / "p.npz")(t)
        np.testing.assert_allclose(g, SE3.from_rotation_translation(r, p), atol=1e-12)
    # se3 from t tx ty tz qx qy qz qw with a header (TUM's columns in a CSV)
    q = r.as_quat()
    rows = [[repr(float(v)) for v in [ti, *pi, *qi]] for ti, pi, qi in zip(t, p, q)]
    path = _table(tmp_path / "tq.csv", ["timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"],
                  rows)
    code, _, err = _run(["fit", path, "-m", "se3", "--lam", "0", "-o", tmp_path / "tq.npz"], capsys)
    assert code == 0, err
    np.testing.assert_allclose(load(tmp_path / "tq.npz")(t), SE3.from_rotation_translation(r, p),
                               atol=1e-12)


@pytest.mark.parametrize("header, expect", [
    (["t", "a", "b", "c", "d"], "unknown columns 'a', 'b', 'c', 'd'; header: t, a, b, c, d"),
    (["t", "qw", "qx", "qy", "qx"], "column 5 ('qx') repeats column 3"),
    (["t", "qw", "qx", "qy", "foo"], "unknown column 'foo'"),
    (["t", "qw", "qx", "qy", "r00"], "unknown column 'r00'"),
    (["a", "qw", "qx", "qy", "qz"], "no time column (t, time or timestamp)"),
    (["t", "time", "qx", "qy", "qz"], "2 time columns (t, time)"),
])
def test_unknown_or_contradictory_header_is_an_error(tmp_path, capsys, rot, header, expect):
    t, r = rot
    path = _table(tmp_path / "h.csv", header, _quat_rows(t, r, "wxyz"))
    code, out, err = _run(["fit", path, "-m", "quaternions", "--lam", "0"], capsys)
    assert code == 2 and err.count("\n") == 1, err
    assert expect in err and "h.csv, header" in err


def test_columns_option_overrides_the_header(tmp_path, capsys, rot):
    t, r = rot
    path = _table(tmp_path / "h.csv", ["a", "b", "c", "d", "e"], _quat_rows(t, r, "wxyz"))
    code, _, err = _run(["fit", path, "-m", "so3", "--lam", "0", "--columns", "t,qw,qx,qy,qz",
                         "-o", tmp_path / "c.npz"], capsys)
    assert code == 0, err
    np.testing.assert_allclose(load(tmp_path / "c.npz")(t), r.as_matrix(), atol=1e-12)
    # --columns on a headerless file
    path = _table(tmp_path / "n.csv", None, _quat_rows(t, r, "wxyz"))
    code, _, err = _run(["fit", path, "-m", "quaternions", "--lam", "0", "--columns",
                         "t,w,x,y,z", "-o", tmp_path / "d.npz"], capsys)
    assert code == 0, err
    code, _, err = _run(["fit", path, "-m", "so3", "--lam", "0", "--columns", "t,w,x,y"], capsys)
    assert code == 2 and "--columns" in err and "expected 4 columns (--columns t, w, x, y), got 5" in err


def test_six_decimal_rotations_are_projected_with_a_note(tmp_path, capsys, rot):
    t, r = rot
    m = r.as_matrix()
    names = [f"r{i}{j}" for i in range(3) for j in range(3)]
    rows = [[repr(float(ti))] + [f"{v:.6f}" for v in mi.ravel()] for ti, mi in zip(t, m)]
    path = _table(tmp_path / "m6.csv", ["t", *names], rows)
    code, out, err = _run(["fit", path, "-m", "so3", "--lam", "0", "-o", tmp_path / "c.npz"],
                          capsys)
    assert code == 0
    # One note; the attitudes turn by more than pi, so the blend also warns that
    # it lifts far data on another branch (nothing else may be printed).
    lines = err.splitlines()
    notes = [ln for ln in lines if ln.startswith("manifit: note: ")]
    assert len(notes) == 1 and "projected" in notes[0]
    assert all(ln in notes or "another branch" in ln for ln in lines)
    moved = float(notes[0].split("at most ")[1].split()[0])
    assert 1e-8 < moved < 1e-5
    np.testing.assert_allclose(load(tmp_path / "c.npz")(t), m, atol=3e-6)
    # 3 decimals: further than 1e-5 -> still an error naming --project
    rows = [[repr(float(ti))] + [f"{v:.3f}" for v in mi.ravel()] for ti, mi in zip(t, m)]
    path = _table(tmp_path / "m3.csv", ["t", *names], rows)
    code, out, err = _run(["fit", path, "-m", "so3", "--lam", "0"], capsys)
    assert code == 2 and "not on so3 (to within 1e-05)" in err and "--project" in err


def test_standard_input_and_output(tmp_path, capsys, monkeypatch, rot):
    t, r = rot
    text = "t,qw,qx,qy,qz\n" + "\n".join(",".join(row) for row in _quat_rows(t, r, "wxyz"))

    class _In(io.StringIO):
        buffer = property(lambda self: io.BytesIO(self.getvalue().encode()))

    monkeypatch.setattr(sys, "stdin", _In(text))
    code, _, err = _run(["fit", "-", "-m", "so3", "--lam", "0", "-o", tmp_path / "c.npz"], capsys)
    assert code == 0, err
    np.testing.assert_allclose(load(tmp_path / "c.npz")(t), r.as_matrix(), atol=1e-12)
    monkeypatch.setattr(sys, "stdin", _In("t\n0.1\n2.5\n"))
    code, out, err = _run(["eval", tmp_path / "c.npz", "--at", "-", "-o", "-"], capsys)
    assert code == 0, err
    assert out.splitlines()[0] == "t,qw,qx,qy,qz" and len(out.splitlines()) == 3
    assert out.splitlines()[1].startswith("0.1,") and out.splitlines()[2].startswith("2.5,")


def test_times_written_shortest(tmp_path, capsys, rot):
    t, r = rot
    path = _table(tmp_path / "q.csv", ["t", "qw", "qx", "qy", "qz"], _quat_rows(t, r, "wxyz"))
    _run(["fit", path, "-m", "so3", "--lam", "0.01", "-o", tmp_path / "c.npz"], capsys)
    code, out, _ = _run(["eval", tmp_path / "c.npz", "--at", "0:9.6:0.1"], capsys)
    times = [line.split(",")[0] for line in out.splitlines()[1:]]
    assert len(times) == 97 and times[3] == "0.3" and times[-1] == "9.6"
    assert all(len(s) <= 4 for s in times)            # never 9.5999999999999996
    values = out.splitlines()[5].split(",")[1:]
    assert all(repr(float(v)) == v for v in values)   # shortest round-trip digits


def test_summary_names_metric_and_unit_and_agrees_across_rotation_manifolds(tmp_path, capsys,
                                                                            rot):
    t, r = rot
    path = _table(tmp_path / "q.csv", ["t", "qw", "qx", "qy", "qz"], _quat_rows(t, r, "wxyz"))
    angles = {}
    for spec in ("so3", "quaternions"):
        code, out, _ = _run(["fit", path, "-m", spec, "--lam", "0.3", "-o", tmp_path / "c.npz"],
                            capsys)
        assert code == 0
        assert ("Frobenius metric, sqrt(2) x the rotation angle in rad" in out) == (spec == "so3")
        assert ("half the rotation angle in rad" in out) == (spec == "quaternions")
        angles[spec] = float(out.split("a rotation of ")[1].split()[0])
        d = float(out.split("largest distance to the data ")[1].split()[0])
        curve = load(tmp_path / "c.npz")
        M = SO(3) if spec == "so3" else Quaternions()
        y = r.as_matrix() if spec == "so3" else r.as_quat()
        assert d == pytest.approx(float(np.max(M.dist(curve(t), y))), rel=5e-3)
    # the same data, the same rotation angle in degrees (blend on so3 and on S^3 differ a little)
    assert angles["so3"] == pytest.approx(angles["quaternions"], rel=0.1)


def test_tum_and_kitti_round_trips(tmp_path, capsys, rot):
    t, r = rot
    p = np.column_stack([np.sin(t), t, 0.1 * t ** 2])
    g = SE3.from_rotation_translation(r, p)
    tum = tmp_path / "traj.txt"
    manifit.write_tum(tum, 1.7e9 + t, r, p)
    code, out, err = _run(["fit", tum, "--format", "tum", "--lam", "0", "-o", tmp_path / "c.npz"],
                          capsys)
    assert code == 0, err
    curve = load(tmp_path / "c.npz")
    np.testing.assert_allclose(curve(1.7e9 + t), g, atol=1e-9)
    code, _, err = _run(["eval", tmp_path / "c.npz", "--at", ",".join(repr(float(1.7e9 + v)) for v in t),
                         "--format", "tum", "-o", tmp_path / "out.txt"], capsys)
    assert code == 0, err
    back = manifit.read_tum(tmp_path / "out.txt")
    np.testing.assert_array_equal(back.t, 1.7e9 + t)
    np.testing.assert_allclose(back.poses, g, atol=1e-9)
    assert open(tmp_path / "out.txt").readline() == "# timestamp tx ty tz qx qy qz qw\n"
    # KITTI: 12 columns, times apart
    kitti = tmp_path / "00.txt"
    manifit.write_kitti(kitti, r, p)
    times = tmp_path / "times.txt"
    np.savetxt(times, t)
    code, _, err = _run(["fit", kitti, "--format", "kitti", "--times", times, "--lam", "0",
                         "-o", tmp_path / "k.npz"], capsys)
    assert code == 0, err
    np.testing.assert_allclose(load(tmp_path / "k.npz")(t), g, atol=1e-12)
    code, out, _ = _run(["eval", tmp_path / "k.npz", "--at", "0,0.8", "--format", "kitti"],
                        capsys)
    assert len(out.splitlines()) == 2 and len(out.split("\n")[0].split()) == 12
    np.testing.assert_allclose(np.loadtxt(out.splitlines()).reshape(2, 3, 4), g[:2, :3],
                               atol=1e-12)
    # without --times: frame numbers, with a note
    code, _, err = _run(["fit", kitti, "--format", "kitti", "--lam", "0", "-o",
                         tmp_path / "k2.npz"], capsys)
    assert code == 0 and "frame numbers" in err
    assert load(tmp_path / "k2.npz").domain == (0.0, 12.0)
    # 6-decimal KITTI (as distributed) is projected with a note
    top = g[:, :3].reshape(13, 12)
    (tmp_path / "k6.txt").write_text("\n".join(" ".join(f"{v:.6e}" for v in row) for row in top))
    code, _, err = _run(["fit", tmp_path / "k6.txt", "--format", "kitti", "--lam", "0", "-o",
                         tmp_path / "k6.npz"], capsys)
    assert code == 0 and "projected onto SO(3)" in err
    # wrong manifold, wrong columns: one line, exit 2
    code, _, err = _run(["fit", tum, "--format", "tum", "-m", "so3"], capsys)
    assert code == 2 and "se3, not on so3" in err
    code, _, err = _run(["fit", kitti, "--format", "tum"], capsys)
    assert code == 2 and "a TUM trajectory file of 8 columns a line;" in err
    assert "00.txt' line 1 has 12" in err
    # a TUM file with its comment header reads as a table too; without one, a hint
    code, _, err = _run(["fit", tum, "-m", "se3", "--lam", "0", "-o", tmp_path / "h.npz"], capsys)
    assert code == 0, err
    np.testing.assert_allclose(load(tmp_path / "h.npz")(1.7e9 + t), g, atol=1e-9)
    bare = tmp_path / "bare.txt"
    bare.write_text("".join(ln for ln in open(tum) if not ln.startswith("#")))
    code, _, err = _run(["fit", bare, "-m", "se3", "--lam", "0"], capsys)
    assert code == 2 and "--format tum" in err


def test_iso_times(tmp_path, capsys, rot):
    t, r = rot
    t0 = np.datetime64("2024-05-01T12:00:00", "ns")
    stamps = t0 + (t * 1e9).astype("timedelta64[ns]")
    rows = [[str(s) + "Z"] + row[1:] for s, row in zip(stamps, _quat_rows(t, r, "wxyz"))]
    path = _table(tmp_path / "iso.csv", ["timestamp", "qw", "qx", "qy", "qz"], rows)
    code, out, err = _run(["fit", path, "-m", "so3", "--lam", "0", "-o", tmp_path / "c.npz"],
                          capsys)
    assert code == 0, err
    assert "t in [2024-05-01T12:00:00.000000000, 2024-05-01T12:00:09.600000000]" in out
    curve = load(tmp_path / "c.npz")
    assert curve.time_origin == t0
    np.testing.assert_allclose(curve(stamps), r.as_matrix(), atol=1e-12)
    np.testing.assert_allclose(curve(t), r.as_matrix(), atol=1e-12)
    code, out, err = _run(["eval", tmp_path / "c.npz", "--at",
                           "2024-05-01T12:00:00.8,2024-05-01T14:00:05+02:00"], capsys)
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0] == "timestamp,qw,qx,qy,qz"
    assert lines[1].startswith("2024-05-01T12:00:00.8,")
    assert lines[2].startswith("2024-05-01T12:00:05,")      # +02:00 is 12:00:05 UTC
    q = np.loadtxt([ln.split(",", 1)[1] for ln in lines[1:]], delimiter=",")
    ref = curve([0.8, 5.0])
    np.testing.assert_allclose(Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix(), ref,
                               atol=1e-12)
    code, out, _ = _run(["eval", tmp_path / "c.npz", "--at", "0:1:0.5"], capsys)  # seconds
    assert [ln.split(",")[0] for ln in out.splitlines()[1:]] == [
        "2024-05-01T12:00:00", "2024-05-01T12:00:00.5", "2024-05-01T12:00:01"]
    code, _, err = _run(["eval", tmp_path / "c.npz", "--at", "2024-05-01T99:00"], capsys)
    assert code == 2 and "is not a number or an ISO-8601 time" in err
    # ISO times on a curve fitted to seconds: refused with one line
    path = _table(tmp_path / "s.csv", ["t", "qw", "qx", "qy", "qz"], _quat_rows(t, r, "wxyz"))
    _run(["fit", path, "-m", "so3", "--lam", "0", "-o", tmp_path / "s.npz"], capsys)
    code, _, err = _run(["eval", tmp_path / "s.npz", "--at", "2024-05-01T12:00:00"], capsys)
    assert code == 2 and "fitted to times in seconds" in err
