"""The readers and the command line on hostile input: byte-order marks, other
encodings, random bytes, strict numbers, FIFOs, file objects, options that the
format would ignore, Dask messages with global indices; fuzzed with hypothesis
(a clear error or a correct answer, never a leaked exception or a hang)."""

import codecs
import io
import os
import pathlib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import manifit
from manifit.apps.cli import main
from manifit.manifolds import SE3, Sphere

TUM = pathlib.Path(__file__).parent / "data" / "tum_fr1_groundtruth.txt"
_TEXT = TUM.read_text()


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# ------------------------------------------------------------------- encodings
@pytest.mark.parametrize("bom, codec", [(codecs.BOM_UTF8, "utf-8"), (codecs.BOM_UTF16_LE,
                                                                       "utf-16-le"),
                                        (codecs.BOM_UTF16_BE, "utf-16-be")])
def test_byte_order_marks(tmp_path, bom, codec):
    path = tmp_path / "bom.txt"
    path.write_bytes(bom + _TEXT.encode(codec))
    np.testing.assert_array_equal(manifit.read_tum(path).poses, manifit.read_tum(TUM).poses)


def test_other_encodings_and_binary_name_the_file(tmp_path, capsys):
    path = tmp_path / "latin.txt"
    path.write_bytes(("# caméra à l'épaule\n" + _TEXT).encode("latin-1"))
    with pytest.raises(ValueError, match=r"latin.txt: not UTF-8 text \(byte 0xe9 on line 1; "
                                         r"text in another encoding"):
        manifit.read_tum(path)
    code, _, err = _run(["fit", path, "--format", "tum"], capsys)
    assert code == 2 and "latin.txt: not UTF-8 text" in err and err.count("\n") == 1
    path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe")
    with pytest.raises(ValueError, match=r"latin.txt: not UTF-8 text .* a binary file"):
        manifit.read_kitti(path)
    with pytest.raises(ValueError, match=r"latin.txt: not UTF-8 text"):
        manifit.read_euroc(path)


def test_strict_numbers(tmp_path):
    for cell, why in (("1_0", "is not a number"), ("١", "is not a number"),
                      ("nan", "finite numbers"), ("1e999", "finite numbers"),
                      ("0x10", "is not a number")):
        text = "1 0 0 0 0 0 0 1\n2 " + cell + " 0 0 0 0 0 1\n"
        with pytest.raises(ValueError, match=f"line 2, column 2 holds {cell!r}"):
            manifit.read_tum(io.StringIO(text))
    tiny = manifit.read_tum(io.StringIO("1 1e-320 0 0 0 0 0 1\n"))
    assert tiny.translation[0, 0] == 1e-320


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_fifo_does_not_block(tmp_path, capsys):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    for read in (manifit.read_tum, manifit.read_kitti, manifit.read_euroc):
        with pytest.raises(ValueError, match="pipe: the path is a FIFO, not a regular file"):
            read(fifo)
    code, _, err = _run(["fit", fifo, "--format", "tum"], capsys)
    assert code == 2 and "is a FIFO, not a regular file" in err
    code, _, err = _run(["fit", fifo, "-m", "so3"], capsys)
    assert code == 2 and "is a FIFO" in err


def test_reader_argument_types():
    with pytest.raises(TypeError, match=r"`path` must be a file name \(str or os.PathLike\) or "
                                        r"a file object; got int"):
        manifit.read_tum(3)
    with pytest.raises(TypeError, match=r"`project` must be a bool; got str"):
        manifit.read_tum(TUM, project="yes")


# ------------------------------------------------------------------ curve files
def test_load_file_objects_and_max_bytes(tmp_path):
    y = Sphere(2).random_point(0, 6)
    curve = manifit.make_smoothing_spline(Sphere(2), np.arange(6.0), y, lam=0.1)
    buf = io.BytesIO()
    manifit.save(curve, buf)
    s = np.linspace(0, 5, 11)
    np.testing.assert_array_equal(manifit.load(io.BytesIO(buf.getvalue()))(s), curve(s))
    with pytest.raises(manifit.CurveFileError, match=r"'the file object given as `path`' is "
                                                     r"\d+ bytes, more than max_bytes = 10"):
        manifit.load(io.BytesIO(buf.getvalue()), max_bytes=10)
    with pytest.raises(TypeError, match=r"`max_bytes` must be an int \(a number of bytes\) or "
                                        r"None; got str"):
        manifit.load(io.BytesIO(buf.getvalue()), max_bytes="x")
    with pytest.raises(ValueError, match=r"`max_bytes` must be >= 0; got max_bytes = -1"):
        manifit.load(io.BytesIO(buf.getvalue()), max_bytes=-1)
    with pytest.raises(TypeError, match=r"binary file object; its read\(\) gave str"):
        manifit.load(io.StringIO("PK"))


def test_se3_to_rotation_refuses_non_rotations():
    T = np.eye(4)
    T[:3, :3] *= 2
    with pytest.raises(ValueError, match=r"`T` must hold rotation blocks .*; T\[:3, :3\] is not "
                                         r"one \(project it first"):
        SE3.to_rotation_translation(T, as_rotation=True)
    batch = np.stack([np.eye(4), T])
    with pytest.raises(ValueError, match=r"T\[1\]\[:3, :3\] is not one"):
        SE3.to_rotation_translation(batch, as_rotation=True)
    r, p = SE3.to_rotation_translation(T)              # matrices: returned as given
    assert r[0, 0] == 2


# ------------------------------------------------------------------ CLI options
def test_options_the_format_would_ignore(tmp_path, capsys):
    code, _, err = _run(["fit", TUM, "--format", "tum", "--columns", "t,x,y,z"], capsys)
    assert code == 2 and "--columns: --format tum has fixed columns; drop --columns" in err
    code, _, err = _run(["fit", TUM, "--format", "tum", "--times", TUM], capsys)
    assert code == 2 and "--times: only --format kitti reads its times" in err
    csv = tmp_path / "d.csv"
    csv.write_text("t,x,y,z\n0,1,0,0\n1,0,1,0\n2,0,0,1\n")
    code, _, err = _run(["fit", csv, "-m", "sphere:2", "--times", csv], capsys)
    assert code == 2 and "--format csv has a time column, drop --times" in err
    code, _, err = _run(["fit", csv, "-m", "sphere:2", "--columns", ""], capsys)
    assert code == 2 and "--columns: no names given" in err
    code, _, err = _run(["fit", csv, "-m", "sphere:2", "--columns", " , "], capsys)
    assert code == 2 and "--columns: no names given" in err


# ------------------------------------------------------------------------- Dask
@pytest.mark.parametrize("lam", [None, 0.1])
def test_dask_names_the_global_index(lam):
    da = pytest.importorskip("dask.array")
    import manifit.dask

    y = Sphere(2).random_point(0, (8, 6))
    y[3, 4] = np.nan
    Y = da.from_array(y, chunks=(8, 3, 3))
    with pytest.raises(ValueError, match=r"`y` must be finite; y\[3, 4\] contains NaN"):
        manifit.dask.fit(Sphere(2), np.arange(8.0), Y, lam=lam)(np.arange(3.0)).compute()
    with pytest.raises(ValueError, match=r"`y` must be finite; y\[3, 4\] contains NaN"):
        manifit.dask.resample(Sphere(2), np.arange(8.0), Y, [1.0], lam=lam).compute()


# ------------------------------------------------------------------------- fuzz
_CELLS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["1_0", "0x1", "١٢", "1e-320", "1e308", "-0", "+.5", "1.", "nan", "",
                     "1e", "--1", "1,5"]),
    st.text(max_size=4))
_SEPS = st.sampled_from([" ", "\t", ",", "\u2003", "  "])


def _check(call):
    """A clear error (ValueError/TypeError with one line naming the cause) or a result."""
    try:
        return call()
    except (ValueError, TypeError) as exc:
        msg = str(exc)
        assert msg and "Traceback" not in msg
        assert not isinstance(exc, UnicodeDecodeError)
        return None


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.binary(max_size=300), bom=st.sampled_from([b"", codecs.BOM_UTF8,
                                                          codecs.BOM_UTF16_LE]))
def test_fuzz_random_bytes(data, bom):
    for read in (manifit.read_tum, manifit.read_kitti, manifit.read_euroc):
        _check(lambda: read(io.BytesIO(bom + data)))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(rows=st.lists(st.lists(_CELLS, min_size=7, max_size=9), min_size=1, max_size=5),
       sep=_SEPS)
def test_fuzz_tum_cells(rows, sep):
    text = "\n".join(sep.join(r) for r in rows) + "\n"
    traj = _check(lambda: manifit.read_tum(io.StringIO(text)))
    if traj is not None:
        assert np.all(np.isfinite(traj.poses))
        np.testing.assert_allclose(np.linalg.norm(traj.rotation.as_quat(), axis=1), 1, atol=1e-15)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2 ** 32 - 1), gap=st.sampled_from([1e-9, 1e-3, 0.01]),
       scale=st.sampled_from([1e-300, 1e-3, 1.0, 1e6, 1e300]),
       noise=st.sampled_from([0.0, 5e-5, 5e-3]))
def test_fuzz_cli_tum(tmp_path, capsys, seed, gap, scale, noise):
    """Stamps 1e-9 s apart at 1.3e9 collapse: an error naming the line; translations
    of any size and quaternions off unit norm: a fit or a clear error."""
    rng = np.random.default_rng(seed)
    n = 6
    t = 1.3e9 + gap * np.arange(n)
    q = rng.normal(size=(n, 4))
    q = q / np.linalg.norm(q, axis=1, keepdims=True) * (1 + noise * rng.uniform(-1, 1, (n, 1)))
    p = scale * rng.normal(size=(n, 3))
    lines = ["# timestamp tx ty tz qx qy qz qw"] + [
        " ".join(repr(float(v)) for v in (ti, *pi, *qi)) for ti, pi, qi in zip(t, p, q)]
    path = tmp_path / "f.txt"
    path.write_text("\n".join(lines) + "\n")
    code, out, err = _run(["fit", path, "--format", "tum", "--lam", "0", "-o",
                           tmp_path / "f.npz"], capsys)
    errors = [ln for ln in err.splitlines() if ln.startswith("manifit: error:")]
    assert code in (0, 2) and "Traceback" not in err
    if np.abs(np.linalg.norm(q, axis=1) - 1).max() > 1e-3:      # read first: the rule
        assert code == 2 and "fix the file, or pass --project" in err
    elif gap == 1e-9:
        assert code == 2 and "f.txt, line 3: time" in err and "(repeats it)" in err
    elif code == 2:
        assert len(errors) == 1
    else:
        curve = manifit.load(tmp_path / "f.npz")
        g = curve(t)
        np.testing.assert_allclose(g[:, :3, 3], p, rtol=1e-9, atol=1e-9 * scale)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(unit=st.sampled_from(["", " [ns]", " [us]", " [ms]", " [s]", " [h]", " []", " [µs]"]),
       cells=st.lists(st.sampled_from(["0.5", "1e308", "1e-300", "nan", "-0", "1_0", "x",
                                       "1e400", "7"]), min_size=0, max_size=3),
       start=st.sampled_from([0, 1403636580838555648, 1.3e9]), seed=st.integers(0, 99))
def test_fuzz_cli_csv_units(tmp_path, capsys, unit, cells, start, seed):
    """A header with a time unit and EuRoC's names; cells of any kind: a fit whose
    times are the stamps in seconds, or one clear error line."""
    rng = np.random.default_rng(seed)
    n = 6
    per = {"": 1, " []": 1, " [ns]": 10 ** 9, " [us]": 10 ** 6, " [ms]": 10 ** 3, " [s]": 1,
           " [µs]": 10 ** 6}.get(unit)
    if isinstance(start, int) and (per or 1) >= 10:
        stamps = [start + k * per // 10 for k in range(n)]          # integer counts
    else:
        stamps = [float(start) + k * 0.1 for k in range(n)]
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    rows = [[repr(s) if isinstance(s, float) else str(s), *map(repr, rng.normal(size=3).tolist()),
             *map(repr, q[k].tolist())] for k, s in enumerate(stamps)]
    for j, c in enumerate(cells):
        rows[1 + j % (n - 1)][1 + j] = c
    head = f"time{unit},tx,ty,tz,qw,qx,qy,qz"
    path = tmp_path / "u.csv"
    path.write_text(head + "\n" + "\n".join(",".join(r) for r in rows) + "\n")
    code, _, err = _run(["fit", path, "-m", "se3", "--lam", "0", "-o", tmp_path / "u.npz"],
                        capsys)
    errors = [ln for ln in err.splitlines() if ln.startswith("manifit: error:")]
    assert code in (0, 2) and "Traceback" not in err
    if per is None:
        assert code == 2 and "the time unit" in err and "is unknown" in err
    elif code == 2:
        assert len(errors) == 1 and ("u.csv" in errors[0] or "curve" in errors[0])
    else:
        assert not cells or all(c in ("0.5", "-0", "7", "1e-300") for c in cells)
        curve = manifit.load(tmp_path / "u.npz")
        expect = np.array([s / per for s in stamps])
        np.testing.assert_allclose(curve.t, expect, rtol=1e-15, atol=0)


def test_dask_refuses_per_factor_lams():
    da = pytest.importorskip("dask.array")
    import manifit.dask

    y = da.from_array(SE3().random_point(0, (6, 2)), chunks=(6, 1, 4, 4))
    for call in (manifit.dask.fit, lambda *a, **k: manifit.dask.resample(*a[:3], [1.0], **k)):
        with pytest.raises(TypeError, match=r"`lam` must be one number or None for manifit.dask"):
            call(SE3(), np.arange(6.0), y, lam=[None, None])
