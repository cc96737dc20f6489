"""``manifit demo``: tables, figures and report.md from embedded data, in seconds."""

import os
import time

import pytest

from manifit.apps.demo import Table, _fmt, rel_diff, run_demo

pytest.importorskip("matplotlib")


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    lines = []
    t0 = time.perf_counter()
    res = run_demo(str(out), out=lines.append)
    return out, res, "\n".join(lines), time.perf_counter() - t0


def test_demo_writes_figures_and_report(demo):
    out, res, text, seconds = demo
    names = {os.path.basename(f) for f in res["files"]}
    assert {"sphere_lam.png", "circle_methods.png", "plane_methods.png", "so3_frames.png",
            "report.md"} <= names
    for f in res["files"]:
        assert os.path.getsize(f) > 2000
        if f.endswith(".png"):
            with open(f, "rb") as fh:
                assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
            assert os.path.getsize(f) > 20000          # a real picture, not an empty canvas
    report = open(os.path.join(out, "report.md")).read()
    for name in names - {"report.md"}:
        assert f"- `{name}`:" in report                # one line per figure
    assert report.count("| method |") == len(res["tables"])
    assert "Wrote" in text and os.path.abspath(out) in text
    assert seconds < 60


def test_demo_tables(demo):
    _, res, text, _ = demo
    circ = {r[0]: r for r in res["tables"]["circle"].rows}
    assert circ["bezier"][2] == "52.23" and circ["blend"][2] == "66.68"
    assert circ["bl2"][2] == "34.24" and circ["unwrap"][2] == "17.74"
    assert circ["blend"][4] == "3 / 1" and circ["tangent"][4] == "1 / 0"
    assert float(circ["bezier-midpoint"][1]) > 3.0              # Example 4.5's failure
    plane = {r[0]: r for r in res["tables"]["plane"].rows}
    for m in ("bezier", "blend", "tangent"):
        assert float(plane[m][5]) < 1e-12
    assert float(plane["bl1"][5]) > 1e-2
    assert "exp / log per eval" in text and "int |B''|^2" in text


def test_demo_without_figures(tmp_path):
    res = run_demo(str(tmp_path), out=lambda s: None, figures=False)
    assert [os.path.basename(f) for f in res["files"]] == ["report.md"]


def test_table_helpers(tmp_path):
    tab = Table("T", ["a", "b"], [["x", 1.5], ["y", 2e-9]], note="n")
    assert "| x | 1.50 |" in tab.markdown() and tab.text().splitlines()[0] == "T"
    tab.csv(tmp_path / "t.csv")
    assert open(tmp_path / "t.csv").read().splitlines() == ["a,b", "x,1.50", "y,2.00e-09"]
    assert rel_diff(52.23, 52.2) == "+0.06%"
    assert _fmt(None) == "-" and _fmt(True) == "yes" and _fmt(3) == "3"
