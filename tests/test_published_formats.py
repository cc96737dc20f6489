"""Trajectory files in the formats as they are published: the TUM RGB-D ground truth
(``# timestamp tx ty tz qx qy qz qw``, 4 decimals), the EuRoC MAV ground truth
(``state_groundtruth_estimate0/data.csv``: ns stamps, 17 columns, the quaternion w
first), KITTI with a times file, and header-aware CSV with units.  One rule for
rounded rotations in Python and the command line."""

import io
import pathlib

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import manifit
from manifit.apps.cli import main
from manifit.manifolds import SE3, SO

DATA = pathlib.Path(__file__).parent / "data"
TUM = DATA / "tum_fr1_groundtruth.txt"
EUROC = DATA / "euroc_mh_groundtruth.csv"


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _tum_columns():
    a = np.loadtxt(TUM)
    return a[:, 0], a[:, 1:4], a[:, 4:]


def _euroc_columns():
    lines = EUROC.read_text().splitlines()[1:]
    ns = [int(ln.split(",")[0]) for ln in lines]
    a = np.array([[float(c) for c in ln.split(",")[1:]] for ln in lines])
    return ns, a[:, :3], a[:, [4, 5, 6, 3]]          # q written w first


def _angle(r1, r2):
    return np.degrees(np.asarray(SO(3).dist(r1, r2)) / np.sqrt(2))


# ------------------------------------------------------------------- the files
def test_fixtures_are_in_the_published_layouts():
    head = TUM.read_text().splitlines()[:4]
    assert head[2] == "# timestamp tx ty tz qx qy qz qw"
    assert all(len(c.split(".")[1]) == 4 for c in head[3].split())          # 4 decimals
    head = EUROC.read_text().splitlines()[:2]
    names = [c.strip() for c in head[0].split(",")]
    assert len(names) == 17 and names[0] == "#timestamp" and names[4] == "q_RS_w []"
    assert names[8] == "v_RS_R_x [m s^-1]" and names[11] == "b_w_RS_S_x [rad s^-1]"
    assert names[14] == "b_a_RS_S_x [m s^-2]"
    assert len(head[1].split(",")) == 17 and head[1].split(",")[0].isdigit()


def test_read_tum_published_ground_truth():
    t, p, q = _tum_columns()
    traj = manifit.read_tum(TUM)
    np.testing.assert_array_equal(traj.t, t)
    np.testing.assert_array_equal(traj.translation, p)
    norm = np.linalg.norm(q, axis=1)
    assert 1e-5 < np.abs(norm - 1).max() < 1e-3          # as the 4-decimal files are
    np.testing.assert_allclose(traj.rotation.as_quat(), q / norm[:, None], rtol=0, atol=1e-15)
    assert len(traj.notes) == 1 and traj.notes[0].startswith(f"{len(t)} of {len(t)} quaternions "
                                                             "normalised")
    # a file object, text or binary, reads the same
    with open(TUM, "rb") as f:
        np.testing.assert_array_equal(manifit.read_tum(f).poses, traj.poses)
    back = manifit.read_tum(io.StringIO(TUM.read_text()))
    np.testing.assert_array_equal(back.poses, traj.poses)


def test_read_euroc_published_ground_truth():
    ns, p, q = _euroc_columns()
    traj = manifit.read_euroc(EUROC)
    assert traj.t.tolist() == [k / 10 ** 9 for k in ns]      # each stamp rounded once
    np.testing.assert_array_equal(traj.translation, p)
    norm = np.linalg.norm(q, axis=1)
    np.testing.assert_allclose(traj.rotation.as_quat(canonical=False), q / norm[:, None],
                               rtol=0, atol=1e-15)
    assert len(traj.notes) == 1 and "quaternions normalised" in traj.notes[0]
    # the header with its unit, as other EuRoC tools write it; microseconds converted
    text = EUROC.read_text().replace("#timestamp,", "#timestamp [ns],", 1)
    np.testing.assert_array_equal(manifit.read_euroc(io.StringIO(text)).t, traj.t)
    lines = text.splitlines()
    us = "\n".join([lines[0].replace("[ns]", "[us]")] +
                   [f"{int(ln.split(',')[0]) // 1000}," + ln.split(",", 1)[1] for ln in lines[1:]])
    np.testing.assert_allclose(manifit.read_euroc(io.StringIO(us)).t, traj.t, rtol=0,
                               atol=1e-6 + 2.4e-7)       # us truncated; the float spacing


def test_read_euroc_errors_name_the_column():
    text = EUROC.read_text()
    bad = text.replace("#timestamp,", "#timestamp [h],", 1)
    with pytest.raises(ValueError, match=r"column 1 \('timestamp \[h\]'\): the time unit \[h\] "
                                         r"is unknown; use \[s\], \[ms\], \[us\] or \[ns\]"):
        manifit.read_euroc(io.StringIO(bad))
    with pytest.raises(ValueError, match=r"lacks the column\(s\) q_RS_w"):
        manifit.read_euroc(io.StringIO(text.replace("q_RS_w []", "quat_w", 1)))
    with pytest.raises(ValueError, match=r"EuRoC CSV with its header line"):
        manifit.read_euroc(io.StringIO("\n".join(text.splitlines()[1:])))


@pytest.mark.parametrize("fmt, path", [("tum", TUM), ("euroc", EUROC)])
def test_cli_fits_published_ground_truth(tmp_path, capsys, fmt, path):
    """The default fit runs; the interpolating fit equals the normalised data at the stamps."""
    code, out, err = _run(["fit", path, "--format", fmt, "-o", tmp_path / "d.npz"], capsys)
    assert code == 0, err
    notes = [ln for ln in err.splitlines() if ln.startswith("manifit: note:")]
    assert len(notes) == 1 and "quaternions normalised" in notes[0]
    code, out, err = _run(["fit", path, "--format", fmt, "--lam", "0", "-o", tmp_path / "c.npz"],
                          capsys)
    assert code == 0, err
    traj = manifit.read_tum(path) if fmt == "tum" else manifit.read_euroc(path)
    assert repr(float(traj.t[0])) in out                  # the span at full precision
    curve = manifit.load(tmp_path / "c.npz")
    g = curve(traj.t)
    assert _angle(g[:, :3, :3], traj.rotation.as_matrix()).max() * np.pi / 180 <= 1e-9
    assert np.abs(g[:, :3, 3] - traj.translation).max() <= 1e-9


def test_euroc_as_header_aware_csv(tmp_path, capsys):
    """-m se3 on the EuRoC file: the names pick the columns, ns stamps, v and b ignored."""
    code, _, err = _run(["fit", EUROC, "-m", "se3", "--lam", "0", "-o", tmp_path / "c.npz"],
                        capsys)
    assert code == 0, err
    assert "EuRoC stamps, read as nanoseconds" in err
    assert "columns ignored: v_RS_R_x [m s^-1]" in err and "b_a_RS_S_z [m s^-2]" in err
    traj = manifit.read_euroc(EUROC)
    np.testing.assert_allclose(manifit.load(tmp_path / "c.npz")(traj.t), traj.poses, atol=1e-9)
    ns, p, q = _euroc_columns()
    # milliseconds by the header's unit; an unknown unit names the column
    rows = [f"{k / 1e6!r},{x},{y},{z}" for k, (x, y, z) in zip(ns, p)]
    (tmp_path / "ms.csv").write_text("time [ms],x [m],y [m],z [m]\n" + "\n".join(rows) + "\n")
    code, _, err = _run(["fit", tmp_path / "ms.csv", "-m", "euclidean:3", "--lam", "0", "-o",
                         tmp_path / "e.npz"], capsys)
    assert code == 0, err
    np.testing.assert_allclose(manifit.load(tmp_path / "e.npz").t, traj.t, rtol=0, atol=1e-6)
    (tmp_path / "d.csv").write_text("time [days],x,y,z\n" + "\n".join(rows) + "\n")
    code, _, err = _run(["fit", tmp_path / "d.csv", "-m", "euclidean:3"], capsys)
    assert code == 2 and "column 1 ('time [days]'): the time unit [days] is unknown" in err


# ----------------------------------------------------------- rounded rotations
def _tum_text(q):
    rows = [f"{i}.5 {i} 0 0 " + " ".join(repr(float(v)) for v in qi) for i, qi in enumerate(q)]
    return "# timestamp tx ty tz qx qy qz qw\n" + "\n".join(rows) + "\n"


def test_one_rule_for_quaternions_in_python_and_cli(tmp_path, capsys):
    q = np.tile([0.0, 0.0, 0.0, 1.0], (6, 1))
    q[3] *= 1 + 9e-4                                  # within 1e-3: normalised
    traj = manifit.read_tum(io.StringIO(_tum_text(q)))
    assert traj.notes == ("1 of 6 quaternions normalised (largest |norm - 1| = 0.0009)",)
    q[3] = [0, 0, 0, 1 + 2e-3]                        # beyond: the error names the fix
    with pytest.raises(ValueError, match=r"norm within 0.001 of 1\); 'the file object given as "
                                         r"`path`' line 5 has norm 1.002: fix the file, or pass "
                                         r"project=True"):
        manifit.read_tum(io.StringIO(_tum_text(q)))
    assert manifit.read_tum(io.StringIO(_tum_text(q)), project=True).rotation[3].magnitude() == 0
    path = tmp_path / "q.txt"
    path.write_text(_tum_text(q))
    code, _, err = _run(["fit", path, "--format", "tum", "--lam", "0"], capsys)
    assert code == 2 and "q.txt' line 5 has norm 1.002: fix the file, or pass --project" in err
    code, _, err = _run(["fit", path, "--format", "tum", "--lam", "0", "--project", "-o",
                         tmp_path / "c.npz"], capsys)
    assert code == 0 and err.count("manifit: note:") == 1
    # the same rule on a CSV of quaternions (so3 and quaternions)
    csv = tmp_path / "q.csv"
    csv.write_text("t,qx,qy,qz,qw\n" + "\n".join(
        f"{i},{','.join(map(repr, qi.tolist()))}" for i, qi in enumerate(q)) + "\n")
    for spec in ("so3", "quaternions"):
        code, _, err = _run(["fit", csv, "-m", spec, "--lam", "0"], capsys)
        assert code == 2 and "q.csv, row 5 has norm 1.002: fix the file, or pass --project" in err
        code, _, err = _run(["fit", csv, "-m", spec, "--lam", "0", "--project", "-o",
                             tmp_path / "s.npz"], capsys)
        assert code == 0, err


@pytest.mark.parametrize("scale", [1e-300, 1e300])
def test_quaternions_of_extreme_scale(scale):
    text = _tum_text(np.array([[0, 0, 0, 1.0], [scale, 0, 0, scale]]))
    shown = r"1.41421356e-300" if scale < 1 else r"1.41421356e\+300"
    with pytest.raises(ValueError, match=f"line 3 has norm {shown}: fix the file"):
        manifit.read_tum(io.StringIO(text))
    r = manifit.read_tum(io.StringIO(text), project=True).rotation[1]
    np.testing.assert_allclose(r.as_rotvec(), [np.pi / 2, 0, 0], rtol=0, atol=1e-15)


def test_kitti_project_and_atol(tmp_path, capsys):
    path = tmp_path / "k.txt"
    path.write_text("1 0 0 0 0 1 0 0 0 0 1 0\n1.1 0 0 1 0 1 0 0 0 0 1 0\n")
    with pytest.raises(ValueError, match=r"line 2 has an R off by 0.21: fix the file, or pass "
                                         r"project=True"):
        manifit.read_kitti(path)
    traj = manifit.read_kitti(path, project=True)
    np.testing.assert_allclose(traj.rotation.as_matrix()[1], np.eye(3), atol=1e-15)
    assert manifit.read_kitti(path, atol=0.3).translation[1, 0] == 1
    with pytest.raises(ValueError, match=r"`atol` must be a finite number >= 0; got atol = nan"):
        manifit.read_kitti(path, atol=np.nan)
    with pytest.raises(TypeError, match=r"`atol` must be a real number; got str"):
        manifit.read_kitti(path, atol="x")
    (tmp_path / "times.txt").write_text("0.0\n0.5\n")
    code, _, err = _run(["fit", path, "--format", "kitti", "--times", tmp_path / "times.txt",
                         "--lam", "0"], capsys)
    assert code == 2 and "fix the file, or pass --project" in err
    code, _, err = _run(["fit", path, "--format", "kitti", "--times", tmp_path / "times.txt",
                         "--lam", "0", "--project", "-o", tmp_path / "c.npz"], capsys)
    assert code == 0, err
    assert manifit.load(tmp_path / "c.npz").t.tolist() == [0.0, 0.5]
    np.testing.assert_allclose(manifit.load(tmp_path / "c.npz")(0.5)[:3, :3], np.eye(3),
                               atol=1e-12)


def test_repeated_stamp_named_by_file_line(tmp_path, capsys):
    lines = TUM.read_text().splitlines()
    lines[10] = lines[9].split()[0] + " " + lines[10].split(" ", 1)[1]
    path = tmp_path / "rep.txt"
    path.write_text("\n".join(lines) + "\n")
    code, _, err = _run(["fit", path, "--format", "tum"], capsys)
    assert code == 2
    assert f"rep.txt, line 11: time {float(lines[9].split()[0])!r} is not after the previous " \
           "time" in err and "(repeats it)" in err and "remove or merge the repeated" in err
