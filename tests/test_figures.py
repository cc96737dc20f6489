"""The demo's figures say what their captions say: the numbers behind each claim,
the caption built from them, and the saved PNGs' resolution."""

import struct

import numpy as np
import pytest

from manifit.apps.measures import max_distance, plane_claims


def _png_dpi(path):
    """(width, height, dpi) from a PNG's IHDR and pHYs chunks."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = struct.unpack(">II", data[16:24])
    i = data.index(b"pHYs")
    ppm = struct.unpack(">I", data[i + 4:i + 8])[0]
    return w, h, ppm * 0.0254


def test_plane_claims_hold():
    c = plane_claims()
    for m in ("bezier", "bezier-midpoint", "blend", "tangent"):     # SciPy's spline itself
        assert c[m]["same_times"] < 1e-12 and c[m]["speed"] < 1e-9
    for m in ("bl1", "bl2"):        # the same path, other speeds: far at equal times
        assert c[m]["path"] < 0.005 and c[m]["same_times"] > 0.05 and c[m]["speed"] > 0.5
    assert all(v["half_times"] < 1e-12 for v in c.values())         # all meet at t = k/2
    assert c["bl1"]["path"] == pytest.approx(0.0035, abs=1e-4)


def test_demo_and_reproduce_report_the_same_number():
    """One definition (the Euclidean norm) for max |B - SciPy|: 0.1733 for BL-I."""
    from scipy.interpolate import make_smoothing_spline as scipy_spline

    from manifit.apps.data import plane_example
    from manifit.apps.demo import method_rows
    from manifit.apps.reproduce.section72 import section_72
    from manifit.manifolds import Euclidean

    t, y = plane_example()
    rows = method_rows(Euclidean(2), t, y, 0.01, ("bl1",), scipy_spline(t, y, lam=0.01))
    sec = section_72(None, figures=False, n_sets=1)
    text = sec.text()
    assert rows[0][-1] == pytest.approx(0.1732, abs=1e-4)
    assert f"{rows[0][-1]:.4g}" in text
    assert plane_claims()["bl1"]["same_times"] == rows[0][-1]


def test_demo_figures_captions_and_resolution(tmp_path):
    pytest.importorskip("matplotlib")
    from manifit.apps.demo import plane_caption, run_demo

    r = run_demo(str(tmp_path), out=lambda *a: None)
    caption = next(c for c in r["captions"] if "plane_methods.png" in c)
    assert caption.endswith(plane_caption(plane_claims()))
    assert "take other paths" not in caption and "same path" in caption
    assert f"{plane_claims()['bl1']['path']:.4f}" in caption
    for p in r["files"]:
        if p.endswith(".png"):
            w, h, dpi = _png_dpi(p)
            assert dpi == pytest.approx(150, abs=1), p
            assert 900 <= w <= 2000 and h >= 300, (p, w, h)
    text = open(tmp_path / "report.md").read()
    assert "SciPy(t)" in text and "(Euclidean norm)" in text


def test_progress_silent_when_redirected(tmp_path):
    import io

    from manifit.apps.reproduce._common import _Progress

    buf = io.StringIO()
    bar = _Progress(5, "x", stream=buf)
    for _ in range(5):
        bar.update()
    bar.close()
    assert buf.getvalue() == ""

    class _Tty(io.StringIO):
        def isatty(self):
            return True

    tty = _Tty()
    bar = _Progress(2, "x", stream=tty)
    bar.update()
    bar.close()
    assert tty.getvalue() != ""
    assert np.isfinite(max_distance(lambda s: np.zeros((len(s), 2)),
                                    lambda s: np.ones((len(s), 2)), np.arange(3.0)))
