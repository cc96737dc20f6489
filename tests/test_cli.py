"""The ``manifit`` command line: fit / eval / plot round trips, and one-line errors (exit 2)."""

import os
import subprocess
import sys

import numpy as np
import pytest

import manifit
from manifit.apps.cli import main
from manifit.apps.data import rotation_example, sphere_example
from manifit.apps.io import load
from manifit.manifolds import SO, Sphere


def _write_csv(path, t, y, fmt=repr, header=True):
    k = int(np.prod(y.shape[1:]))
    with open(path, "w") as f:
        if header:
            f.write("time," + ",".join(f"c{j}" for j in range(k)) + "\n")
        for ti, yi in zip(t, y):
            f.write(",".join(fmt(float(v)) for v in [ti, *yi.ravel()]) + "\n")
    return str(path)


@pytest.fixture
def rot_csv(tmp_path):
    t, y, _ = rotation_example()
    return _write_csv(tmp_path / "rot.csv", t, y), t, y


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_fit_eval_round_trip(rot_csv, tmp_path, capsys):
    path, t, y = rot_csv
    curve_path = tmp_path / "curve.npz"
    code, out, err = _run(["fit", path, "--manifold", "so3", "--lam", "1e-3", "--method",
                           "blend", "-o", curve_path], capsys)
    # The attitudes turn by more than pi over the data: the blend's direct logs lift
    # the far data on another branch than the chain (a BranchWarning, nothing else).
    assert code == 0 and all("another branch" in line for line in err.splitlines())
    assert "fitted blend curve on so3 to 10 points" in out and "curve.npz" in out
    ref = manifit.make_smoothing_spline(SO(3), t, y, lam=1e-3, method="blend")
    curve = load(curve_path)
    s = np.linspace(0, 9, 37)
    assert np.array_equal(curve(s), ref(s))
    # eval to stdout: exact numbers (repr), the input's column names, time column
    code, out, err = _run(["eval", curve_path, "--at", "0:9:0.25"], capsys)
    assert code == 0
    lines = out.splitlines()
    assert lines[0] == "time," + ",".join(f"c{j}" for j in range(9))
    table = np.loadtxt(lines[1:], delimiter=",")
    assert table.shape == (37, 10)
    assert np.array_equal(table[:, 0], 0.25 * np.arange(37))
    assert np.array_equal(table[:, 1:].reshape(-1, 3, 3), ref(table[:, 0]))
    # velocities to a file, times from a file
    times = tmp_path / "times.csv"
    times.write_text("t\n0.5\n1.25\n8\n")
    code, out, _ = _run(["eval", curve_path, "--at", times, "--nu", "1", "-o",
                         tmp_path / "v.csv"], capsys)
    assert code == 0 and "wrote 3 velocities" in out
    v = np.loadtxt(tmp_path / "v.csv", delimiter=",", skiprows=1)
    assert open(tmp_path / "v.csv").readline().startswith("time,c0_dot,c1_dot,")
    assert np.array_equal(v[:, 1:].reshape(-1, 3, 3), ref([0.5, 1.25, 8.0], nu=1))
    # the eval output is itself valid input for fit
    code, _, _ = _run(["eval", curve_path, "--at", "0,1,2,3", "-o", tmp_path / "res.csv"],
                      capsys)
    code, out, _ = _run(["fit", tmp_path / "res.csv", "-m", "so3", "--lam", "0"], capsys)
    assert code == 0 and os.path.exists(tmp_path / "res.npz")


def test_fit_npy_and_npz(tmp_path, capsys):
    t, y = sphere_example()
    np.save(tmp_path / "d.npy", np.column_stack([t, y]))
    np.savez(tmp_path / "d.npz", t=t, y=y)
    ref = manifit.make_smoothing_spline(Sphere(2), t, y, lam=0.01, method="bl2")
    for name in ("d.npy", "d.npz"):
        out_path = tmp_path / (name + ".curve")
        code, _, err = _run(["fit", tmp_path / name, "-m", "sphere:2", "--lam", "0.01",
                             "--method", "bl2", "-o", out_path], capsys)
        assert code == 0, err
        assert np.array_equal(load(out_path)(t), ref(t))


def test_fit_project_rounded_rotations(tmp_path, capsys):
    t, y, _ = rotation_example()
    path = _write_csv(tmp_path / "r4.csv", t, y, fmt=lambda v: f"{v:.4f}")
    code, _, err = _run(["fit", path, "-m", "so3", "--lam", "0.1"], capsys)
    assert code == 2
    assert err.count("\n") == 1 and "r4.csv, row 2, columns 2-10" in err
    assert "--project" in err
    code, out, err = _run(["fit", path, "-m", "so3", "--lam", "0.1", "--project"], capsys)
    assert code == 0, err


def test_plot_command(rot_csv, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    path, _, _ = rot_csv
    _run(["fit", path, "-m", "so3", "--lam", "0.1", "-o", tmp_path / "c.npz"], capsys)
    code, out, err = _run(["plot", tmp_path / "c.npz", "--data", path, "-o",
                           tmp_path / "fig.png"], capsys)
    assert code == 0, err
    assert "frames picture" in out
    with open(tmp_path / "fig.png", "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    assert os.path.getsize(tmp_path / "fig.png") > 10000
    code, out, _ = _run(["plot", tmp_path / "c.npz", "--kind", "components"], capsys)
    assert code == 0 and os.path.exists(tmp_path / "c.png")


def _bad(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


HEADER = "t,x,y,z\n"


@pytest.mark.parametrize("case, expect", [
    ("letters", "bad.csv, row 3, column 3: 'abc' is not a number"),
    ("columns", "bad.csv, row 3: expected 4 columns (t, x, y, z), got 3"),
    ("order", "bad.csv, row 4, column 1: time 1.0 is not after the previous time 1.0"),
    ("offsphere", "bad.csv, row 3, columns 2-4: the point is not on sphere:2"),
    ("nan", "bad.csv, row 2, column 2: 'nan' is not a finite number"),
    ("empty", "bad.csv: no data rows"),
    ("one", "bad.csv: at least two data points are needed, got 1"),
])
def test_bad_csv_exits_2_with_one_line(tmp_path, capsys, case, expect):
    rows = {"letters": HEADER + "0,1,0,0\n1,0,abc,0\n",
            "columns": HEADER + "0,1,0,0\n1,0,1\n",
            "order": HEADER + "0,1,0,0\n1,0,1,0\n1,0,0,1\n",
            "offsphere": HEADER + "0,1,0,0\n1,0,2,0\n",
            "nan": HEADER + "0,nan,0,0\n1,0,1,0\n",
            "empty": HEADER,
            "one": HEADER + "0,1,0,0\n"}[case]
    path = _bad(tmp_path, "bad.csv", rows)
    code, out, err = _run(["fit", path, "-m", "sphere:2", "--lam", "1"], capsys)
    assert code == 2 and out == ""
    assert err.startswith("manifit: error: ") and err.count("\n") == 1
    assert expect in err
    assert "Traceback" not in err


@pytest.mark.parametrize("argv, expect", [
    (["fit", "{d}", "-m", "torus:2", "--lam", "1"], "--manifold 'torus:2': `spec` must name"),
    (["fit", "{d}", "-m", "sphere:2", "--lam", "-1"], "`lam` must be >= 0"),
    (["fit", "{tmp}/missing.csv", "-m", "sphere:2", "--lam", "1"], "missing.csv: no such file"),
    (["fit", "{d}", "-m", "sphere:2", "--lam", "1", "-o", "{d}"], "would overwrite"),
    (["eval", "{d}", "--at", "0:1:0.1"], "is not an .npz archive"),
    (["eval", "{c}", "--at", "0:1:0"], "the step must be > 0"),
    (["eval", "{c}", "--at", "0:9"], "expected start:stop:step"),
    (["eval", "{c}", "--at", "0:100:1"], "is outside the curve's domain [0.0, 6.0]"),
    (["eval", "{c}", "--at", "a,b"], "'a' is not a number"),
    (["eval", "{tmp}/none.npz", "--at", "0:1:1"], "none.npz: No such file"),
    (["plot", "{c}", "--data", "{tmp}/nope.csv"], "nope.csv: no such file"),
])
def test_bad_arguments_exit_2(tmp_path, capsys, argv, expect):
    t, y = sphere_example()
    d = _write_csv(tmp_path / "d.csv", t, y)
    c = tmp_path / "c.npz"
    assert main(["fit", d, "-m", "sphere:2", "--lam", "0.1", "-o", str(c)]) == 0
    capsys.readouterr()
    argv = [a.format(d=d, c=c, tmp=tmp_path) for a in argv]
    code, out, err = _run(argv, capsys)
    assert code == 2
    assert expect in err and err.count("\n") == 1 and "Traceback" not in err


def test_fit_without_lam(tmp_path, capsys):
    """Without --lam: a clear error, or (once lam=None selects lam automatically) a fit."""
    t, y = sphere_example()
    d = _write_csv(tmp_path / "d.csv", t, y)
    code, out, err = _run(["fit", d, "-m", "sphere:2"], capsys)
    if code == 2:
        assert "--lam is required" in err and err.count("\n") == 1
    else:
        assert code == 0 and "fitted variational curve" in out


def test_eval_extrapolate(tmp_path, capsys):
    t, y = sphere_example()
    d = _write_csv(tmp_path / "d.csv", t, y)
    _run(["fit", d, "-m", "sphere:2", "--lam", "0.1"], capsys)
    code, out, _ = _run(["eval", tmp_path / "d.npz", "--at=-1,7", "--extrapolate"], capsys)
    assert code == 0 and len(out.splitlines()) == 3


def test_help_lists_manifolds_and_methods(capsys):
    code = main(["fit", "--help"])
    out = capsys.readouterr().out
    assert code == 0
    for s in ("so:N", "sphere:N", "spd:N", "grassmann:N,P", "fixedrankpsd:P,Q", "se3",
              "quaternions", "blend", "bezier-midpoint"):
        assert s in out
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().err
    assert main(["--version"]) == 0
    assert manifit.__version__ in capsys.readouterr().out


def test_demo_and_reproduce_commands(tmp_path, capsys):
    code = main(["demo", "--out", str(tmp_path / "d"), "--no-figures"])
    assert code == 0 and os.path.exists(tmp_path / "d" / "report.md")
    code = main(["reproduce", "--section", "7.1", "--quick", "--no-progress", "--no-figures",
                 "--out", str(tmp_path / "r")])
    out = capsys.readouterr().out
    assert code == 0 and "52.23" in out and os.path.exists(tmp_path / "r" / "report.md")


def test_console_entry_point_no_traceback(tmp_path):
    bad = _bad(tmp_path, "bad.csv", HEADER + "0,1,0,0\n1,0,abc,0\n")
    proc = subprocess.run([sys.executable, "-m", "manifit", "fit", bad, "-m", "sphere:2",
                           "--lam", "1"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().endswith("bad.csv, row 3, column 3: 'abc' is not a number")
    assert "Traceback" not in proc.stderr


def test_fit_with_end_conditions(tmp_path, capsys):
    """--bc-type passes SciPy's end conditions; the message names the method that
    fitted (the default hands other ends than natural to the blend)."""
    a = np.linspace(0.0, 2 * np.pi, 9)
    y = np.stack([np.cos(a), np.sin(a), 0.2 + 0 * a], -1)
    y /= np.linalg.norm(y, axis=-1, keepdims=True)
    y[-1] = y[0]                                             # a closed loop
    t = np.arange(9.0)
    d = _write_csv(tmp_path / "loop.csv", t, y)
    code, out, err = _run(["fit", d, "-m", "sphere:2", "--lam", "0", "--bc-type", "periodic",
                           "-o", str(tmp_path / "c.npz")], capsys)
    assert code == 0 and "fitted blend curve" in out, (out, err)
    curve = load(tmp_path / "c.npz")
    assert curve.bc_type in ("periodic", ("periodic", "periodic"))
    np.testing.assert_allclose(curve(8.0, nu=1), curve(0.0, nu=1), atol=1e-10)
    ref = manifit.make_interp_spline(Sphere(2), t, y, bc_type="periodic")
    np.testing.assert_allclose(curve(np.linspace(0, 8, 17)), ref(np.linspace(0, 8, 17)),
                               atol=1e-14)
    code, out, err = _run(["fit", d, "-m", "sphere:2", "--lam", "0", "--bc-type", "loose",
                           "-o", str(tmp_path / "d.npz")], capsys)
    assert code == 2 and "--bc-type" in err
