"""Curve files, the command line and writes under attack: crafted files, damaged
inputs, concurrent saves; every failure one clear ValueError (CLI: one line, exit 2)."""

import os
import threading

import numpy as np
import pytest

import manifit
from manifit.apps.cli import main
from manifit.apps.io import CurveFileError, load, save
from manifit.manifolds import SO, Sphere

from _crafted import CASES, LOADABLE, MAYBE


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    d = tmp_path_factory.mktemp("good")
    M = Sphere(2)
    t = np.arange(6.0)
    y = M.projection(np.random.default_rng(3).standard_normal((6, 3)))
    save(manifit.make_smoothing_spline(M, t, y, lam=0.1, method="blend"), d / "good.npz")
    return d / "good.npz"


@pytest.mark.parametrize("case", sorted(CASES))
def test_crafted_file_is_one_clear_error(good, tmp_path, case, capsys):
    out = tmp_path / f"{case}.npz"
    CASES[case](good, out)
    s = np.linspace(0, 5, 9)
    if case in LOADABLE:
        assert np.array_equal(load(out)(s), load(good)(s))
        return
    if case in MAYBE:
        try:
            assert np.array_equal(load(out)(s), load(good)(s))
            return
        except CurveFileError:
            pass
    with pytest.raises(CurveFileError) as info:
        load(out)
    assert str(out) in str(info.value)
    assert isinstance(info.value, ValueError)
    code = main(["eval", str(out), "--at", "0:5:1"])
    _, err = capsys.readouterr()
    assert code == 2 and err.count("\n") == 1 and err.startswith("manifit: error: ")


@pytest.mark.parametrize("case", ["zip_bomb", "zip_bomb_listed"])
def test_zip_bomb_is_refused_before_inflating(good, tmp_path, case):
    import resource

    out = tmp_path / "bomb.npz"
    CASES[case](good, out)
    assert os.path.getsize(out) < 2 << 20
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    with pytest.raises(CurveFileError, match="unexpected member|declares"):
        load(out)
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 100_000   # < 100 MB


def test_max_bytes_is_settable(good):
    with pytest.raises(CurveFileError, match="more than max_bytes = 100"):
        load(good, max_bytes=100)
    assert load(good, max_bytes=1 << 20) is not None


def test_manifold_override_must_match_point_shape(good):
    with pytest.raises(CurveFileError, match=r"point shape \(3,\).*point shape \(3, 3\)"):
        load(good, manifold=SO(3))


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_fifo_and_directory_are_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe.npz"
    os.mkfifo(fifo)
    with pytest.raises(CurveFileError, match="is a FIFO, not a regular file"):
        load(fifo)
    with pytest.raises(CurveFileError, match="is a directory"):
        load(tmp_path)
    assert main(["fit", str(fifo), "-m", "sphere:2", "--lam", "1"]) == 2


def test_save_refuses_nan_curves_and_bad_targets(good, tmp_path):
    curve = load(good)
    bad = type(curve)._from_state(curve.manifold, {**curve._state(),
                                                   "_d": np.full_like(curve._d, np.nan)})
    with pytest.raises(ValueError, match="`curve` must be a valid curve.*non-finite"):
        save(bad, tmp_path / "nan.npz")
    with pytest.raises(ValueError, match="is a directory"):
        save(curve, tmp_path)
    if os.path.exists("/dev/null"):
        with pytest.raises(ValueError, match="is a character device"):
            save(curve, "/dev/null")
    assert sorted(os.listdir(tmp_path)) == []


def test_failed_write_leaves_no_file(good, tmp_path, monkeypatch):
    curve = load(good)
    target = tmp_path / "c.npz"
    save(curve, target)
    before = target.read_bytes()

    def full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError, match="No space left"):
        save(curve, target)
    assert main(["eval", str(target), "--at", "0:5:0.5", "-o", str(tmp_path / "o.csv")]) == 2
    assert sorted(os.listdir(tmp_path)) == ["c.npz"] and target.read_bytes() == before


def test_concurrent_saves_to_one_path(good, tmp_path):
    curve = load(good)
    target = tmp_path / "c.npz"
    errors = []

    def work():
        try:
            save(curve, target)
        except Exception as exc:  # pragma: no cover - the failure this test guards
            errors.append(exc)

    threads = [threading.Thread(target=work) for _ in range(30)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert errors == []
    assert os.listdir(tmp_path) == ["c.npz"]
    assert np.array_equal(load(target)(np.arange(6.0)), curve(np.arange(6.0)))


def _csv(path, rows, newline="\n", bom=False, header=True):
    text = ("t,x,y,z" + newline if header else "") + newline.join(
        ",".join(repr(float(v)) for v in r) for r in rows) + newline
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.encode())
    return str(path)


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"], ids=["LF", "CRLF", "CR"])
@pytest.mark.parametrize("bom", [False, True], ids=["plain", "bom"])
@pytest.mark.parametrize("header", [False, True], ids=["noheader", "header"])
def test_csv_line_endings_and_bom_keep_every_row(tmp_path, capsys, newline, bom, header):
    M = Sphere(2)
    y = M.projection(np.random.default_rng(1).standard_normal((6, 3)))
    rows = np.column_stack([np.arange(6.0), y])
    d = _csv(tmp_path / "d.csv", rows, newline, bom, header)
    assert main(["fit", d, "-m", "sphere:2", "--lam", "0.1", "-o", str(tmp_path / "c.npz")]) == 0
    assert "to 6 points" in capsys.readouterr().out
    ref = manifit.make_smoothing_spline(M, rows[:, 0], rows[:, 1:], lam=0.1)
    assert np.array_equal(load(tmp_path / "c.npz")(np.arange(6.0)), ref(np.arange(6.0)))


def _bad_inputs(tmp, good):
    np.save(tmp / "empty.npy", np.zeros((0, 4)))
    open(tmp / "zero.npy", "wb").close()
    np.savez(tmp / "zerod.npz", t=np.arange(3.0), y=np.array(1.0))
    np.savez(tmp / "ok.npz", t=np.arange(6.0), y=Sphere(2).random_point(0, (6,)))
    raw = (tmp / "ok.npz").read_bytes()
    (tmp / "trunc.npz").write_bytes(raw[:len(raw) // 2])
    b = bytearray(raw)
    b[len(b) // 3] ^= 0xFF
    (tmp / "flip.npz").write_bytes(bytes(b))
    (tmp / "nan.csv").write_text("t,x,y,z\n0,1,0,0\n1,nan,0,0\n")
    os.mkdir(tmp / "adir")
    g = str(good)
    return [
        ["fit", str(tmp / "empty.npy"), "-m", "sphere:2", "--lam", "1"],
        ["fit", str(tmp / "zero.npy"), "-m", "sphere:2", "--lam", "1"],
        ["fit", str(tmp / "zerod.npz"), "-m", "sphere:2", "--lam", "1"],
        ["fit", str(tmp / "trunc.npz"), "-m", "sphere:2", "--lam", "1"],
        ["fit", str(tmp / "flip.npz"), "-m", "sphere:2", "--lam", "1"],
        ["fit", str(tmp / "nan.csv"), "-m", "sphere:2", "--lam", "1"],
        ["fit", str(tmp / "ok.npz"), "-m", "product(" * 5000 + "sphere:2" + ")" * 5000],
        ["fit", str(tmp / "ok.npz"), "-m", "sphere:2", "--lam", "-inf"],
        ["fit", str(tmp / "ok.npz"), "-m", "sphere:2", "--lam", "nan"],
        ["fit", str(tmp / "ok.npz"), "-m", "sphere:2", "--lam", "1", "-o", str(tmp / "adir")],
        ["fit", str(tmp / "ok.npz"), "-m", "sphere:2", "--lam", "1", "-o", str(tmp / "ok.npz")],
        ["fit", str(tmp / "ok.npz"), "-m", "sphere:2", "--method", "nope"],
        ["fit", str(tmp / "ok.npz")],
        ["eval", g, "--at", "0:1e300:1e-300"],
        ["eval", g, "--at", "0:5:1e-12"],
        ["eval", g, "--at", "0:1:0.5", "-o", g],
        ["eval", g, "--at", "0:1:0.5", "-o", str(tmp / "adir")],
        ["eval", g, "--at", str(tmp / "zero.npy")],
        ["eval", g],
        ["nonsense"],
        ["eval", g, "--at", "0:1:0.5", "--nu", "7"],
    ]


def test_every_bad_input_is_one_line_exit_2(tmp_path, good, capsys):
    argvs = _bad_inputs(tmp_path, good)
    before = sorted(os.listdir(tmp_path))
    for argv in argvs:
        code = main(argv)
        out, err = capsys.readouterr()
        assert code == 2, (argv[:4], err)
        assert err.count("\n") == 1 and err.startswith("manifit: error: "), (argv[:4], err)
        assert "Traceback" not in err
    assert sorted(os.listdir(tmp_path)) == before          # no leftover or partial file


def test_fit_to_stdout_and_lam_with_a_minus(tmp_path, capfdbinary):
    y = Sphere(2).random_point(0, (6,))
    np.savez(tmp_path / "d.npz", t=np.arange(6.0), y=y)
    assert main(["fit", str(tmp_path / "d.npz"), "-m", "sphere:2", "--lam", "0.1",
                 "-o", "-"]) == 0
    out, err = capfdbinary.readouterr()
    assert out[:4] == b"PK\x03\x04" and b"wrote standard output" in err
    assert not os.path.exists("-")
    (tmp_path / "c.npz").write_bytes(out)
    ref = manifit.make_smoothing_spline(Sphere(2), np.arange(6.0), y, lam=0.1)
    assert np.array_equal(load(tmp_path / "c.npz")(np.arange(6.0)), ref(np.arange(6.0)))


def test_eval_output_size_limit_and_force(good, tmp_path, capsys, monkeypatch):
    import manifit.apps.cli as cli
    import manifit.apps.tables as tables

    monkeypatch.setattr(cli, "MAX_OUTPUT_BYTES", 10_000)
    monkeypatch.setattr(tables, "_CHUNK", 7)            # many chunks of 7 rows
    o = tmp_path / "o.csv"
    assert main(["eval", str(good), "--at", "0:5:0.01", "-o", str(o)]) == 2
    assert "pass --force" in capsys.readouterr().err and not o.exists()
    assert main(["eval", str(good), "--at", "0:5:0.01", "-o", str(o), "--force"]) == 0
    table = np.loadtxt(o, delimiter=",", skiprows=1)
    assert table.shape == (501, 4)
    assert np.array_equal(table[:, 1:], load(good)(table[:, 0]))
