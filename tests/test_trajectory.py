"""TUM and KITTI trajectory files: round trips, the formats as written by others,
errors naming the file and line, atomic writes."""

import os

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import manifit
from manifit.manifolds import SE3


def _poses(n=20, seed=0):
    rng = np.random.default_rng(seed)
    t = 1.3e9 + np.cumsum(rng.uniform(0.01, 0.05, n))           # Unix seconds, as TUM
    r = Rotation.from_rotvec(np.cumsum(rng.normal(scale=0.1, size=(n, 3)), axis=0))
    p = np.cumsum(rng.normal(scale=0.05, size=(n, 3)), axis=0)
    return t, r, p


def test_tum_round_trip(tmp_path):
    t, r, p = _poses()
    path = tmp_path / "traj.txt"
    manifit.write_tum(path, t, r, p)
    traj = manifit.read_tum(path)
    np.testing.assert_array_equal(traj.t, t)
    np.testing.assert_array_equal(traj.translation, p)
    assert traj.rotation.approx_equal(r, atol=1e-15).all()
    np.testing.assert_allclose(traj.rotation.as_matrix(), r.as_matrix(), rtol=0, atol=1e-15)
    lines = path.read_text().splitlines()
    assert lines[0] == "# timestamp tx ty tz qx qy qz qw"
    assert len(lines) == 21 and len(lines[1].split(" ")) == 8
    # the same through (n, 4, 4) poses, quaternions and matrices
    for rot, tr in [(traj.poses, None), (r.as_quat(), p), (r.as_matrix(), p)]:
        manifit.write_tum(tmp_path / "b.txt", t, rot, tr, header="")
        back = manifit.read_tum(tmp_path / "b.txt")
        np.testing.assert_allclose(back.poses, traj.poses, rtol=0, atol=1e-15)
    assert not (tmp_path / "b.txt").read_text().startswith("#")


def test_tum_as_written_elsewhere(tmp_path):
    """Comments, blank lines, tabs and commas; quaternions not quite unit; qw last."""
    path = tmp_path / "groundtruth.txt"
    path.write_text("# ground truth trajectory\n# file: 'rgbd_dataset_freiburg1_xyz.bag'\n"
                    "# timestamp tx ty tz qx qy qz qw\n"
                    "1305031098.6659 1.3563 0.6305 1.6380 0.6132 0.5962 -0.3311 -0.3986\n"
                    "\n"
                    "1305031098.6758\t1.3543 0.6306 1.6360 0.6129 0.5966 -0.3316 -0.3980  \n"
                    "1305031098.6858,1.3524,0.6318,1.6345,0.6126,0.5975,-0.3325,-0.3965\n")
    traj = manifit.read_tum(path)
    assert traj.t.shape == (3,) and traj.translation.shape == (3, 3)
    q = np.array([0.6132, 0.5962, -0.3311, -0.3986])
    assert traj.rotation[0].approx_equal(Rotation.from_quat(q / np.linalg.norm(q)), atol=1e-15)
    np.testing.assert_array_equal(traj.translation[2], [1.3524, 0.6318, 1.6345])
    # fits on SE3 directly and gives rates
    curve = manifit.make_smoothing_spline(SE3(), traj.t - traj.t[0],
                                          (traj.rotation, traj.translation), lam=1e-6)
    assert curve.angular_velocity(0.01).shape == (3,)


def test_tum_datetime_times(tmp_path):
    t, r, p = _poses(5)
    stamps = np.datetime64("2024-01-02T03:04:05", "ns") + \
        (np.arange(5) * 1e8).astype("timedelta64[ns]")
    manifit.write_tum(tmp_path / "d.txt", stamps, r, p)
    back = manifit.read_tum(tmp_path / "d.txt")
    unix = (stamps - np.datetime64(0, "s")) / np.timedelta64(1, "s")
    np.testing.assert_array_equal(back.t, unix)
    assert back.t[0] == 1704164645.0


@pytest.mark.parametrize("text, match", [
    ("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n", r"line 2 has 7: '2 0 0 0 0 0 1'"),
    ("# c\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 x\n", r"TUM trajectory file of numbers; .* line 3"),
    ("1 0 0 0 0 0 0 1\n2 0 nan 0 0 0 0 1\n", r"finite numbers; .* line 2, column 3 holds 'nan'"),
    ("1 0 0 0 0 0 0 1\n\n2 0 0 0 0 0 0 0\n", r"nonzero quaternions; .* line 3 has qx = qy"),
    ("# nothing\n\n", "at least one pose"),
])
def test_tum_errors_name_file_and_line(tmp_path, text, match):
    path = tmp_path / "bad.txt"
    path.write_text(text)
    with pytest.raises(ValueError, match=match) as info:
        manifit.read_tum(path)
    assert "bad.txt" in str(info.value)


def test_kitti_round_trip(tmp_path):
    t, r, p = _poses()
    path = tmp_path / "00.txt"
    manifit.write_kitti(path, r, p)
    lines = path.read_text().splitlines()
    assert len(lines) == 20 and len(lines[0].split(" ")) == 12
    np.testing.assert_array_equal(np.loadtxt(path).reshape(-1, 3, 4),
                                  np.concatenate([r.as_matrix(), p[:, :, None]], axis=2))
    traj = manifit.read_kitti(path, t=t)
    np.testing.assert_array_equal(traj.t, t)
    np.testing.assert_array_equal(traj.translation, p)
    np.testing.assert_allclose(traj.rotation.as_matrix(), r.as_matrix(), rtol=0, atol=1e-15)
    assert manifit.read_kitti(path).t is None
    manifit.write_kitti(tmp_path / "b.txt", traj.poses)
    np.testing.assert_allclose(manifit.read_kitti(tmp_path / "b.txt").poses, traj.poses,
                               rtol=0, atol=1e-15)


def test_kitti_six_digits_and_tum_kitti_agree(tmp_path):
    """KITTI ground truth is printed with about 6 digits: accepted, orthonormalised."""
    t, r, p = _poses(4)
    m = np.concatenate([r.as_matrix(), p[:, :, None]], axis=2).reshape(4, 12)
    path = tmp_path / "gt.txt"
    np.savetxt(path, m, fmt="%e")
    traj = manifit.read_kitti(path)
    assert np.abs(traj.rotation.as_matrix() - r.as_matrix()).max() < 1e-5
    manifit.write_tum(tmp_path / "gt_tum.txt", t, traj.rotation, traj.translation)
    np.testing.assert_allclose(manifit.read_tum(tmp_path / "gt_tum.txt").poses, traj.poses,
                               atol=1e-15)


def test_kitti_errors(tmp_path):
    path = tmp_path / "k.txt"
    path.write_text("1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 2 0\n")
    with pytest.raises(ValueError, match=r"rotation matrices .*k.txt' line 2 has an R off by 3"):
        manifit.read_kitti(path)
    path.write_text("1 0 0 0 0 1 0 0 0 0 1\n")
    with pytest.raises(ValueError, match=r"12 columns a line; .* line 1 has 11"):
        manifit.read_kitti(path)
    path.write_text("1 0 0 0 0 1 0 0 0 0 1 0\n")
    with pytest.raises(ValueError, match=r"`t` must have shape \(1,\), one time per pose"):
        manifit.read_kitti(path, t=[0.0, 1.0])


def test_write_errors_leave_files_alone(tmp_path):
    t, r, p = _poses(3)
    path = tmp_path / "keep.txt"
    path.write_text("old\n")
    cases = [
        (lambda: manifit.write_tum(path, t, r, p[:2]), r"`translation` must have shape \(3, 3\)"),
        (lambda: manifit.write_tum(path, t[:2], r, p), r"`t` must have shape \(3,\)"),
        (lambda: manifit.write_tum(path, t, r), "`translation` must be given"),
        (lambda: manifit.write_tum(path, t, SE3.from_rotation_translation(r, p), p),
         "`translation` must be None"),
        (lambda: manifit.write_tum(path, t, np.zeros((3, 5)), p), "`rotation` must be a Rotation"),
        (lambda: manifit.write_tum(path, t, r[0], p[:1]), "one rotation per pose"),
        (lambda: manifit.write_tum(path, [1.0, np.nan, 2.0], r, p), r"`t` must be finite; t\[1\]"),
        (lambda: manifit.write_kitti(path, r, np.where(np.eye(3, dtype=bool), np.inf, p)),
         r"`translation` must be finite; translation\[0\]"),
    ]
    for call, match in cases:
        with pytest.raises(ValueError, match=match):
            call()
    assert path.read_text() == "old\n"
    assert os.listdir(tmp_path) == ["keep.txt"]


def test_write_is_atomic_on_failure(tmp_path, monkeypatch):
    t, r, p = _poses(3)
    path = tmp_path / "keep.txt"
    path.write_text("old\n")

    def boom(*args, **kwargs):
        raise OSError("disk full")
    monkeypatch.setattr(np, "savetxt", boom)
    with pytest.raises(OSError, match="disk full"):
        manifit.write_kitti(path, r, p)
    assert path.read_text() == "old\n"
    assert os.listdir(tmp_path) == ["keep.txt"]
