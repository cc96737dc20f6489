"""The demo's figures say what their captions say: the numbers behind each claim,
the caption built from them, and the saved PNGs' resolution."""

import struct

import numpy as np
import pytest

from manifit.apps import measures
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
    from manifit.apps.demo import run_demo
    from manifit.apps.demo_figures import plane_caption

    r = run_demo(str(tmp_path), out=lambda *a: None)
    caption = next(c for c in r["captions"] if "plane_methods.png" in c)
    assert caption.endswith(plane_caption(plane_claims()))
    assert "take other paths" not in caption and "same path" in caption
    assert f"{plane_claims()['bl1']['path']:.4f}" in caption
    for p in r["files"]:
        if p.endswith(".png"):
            w, h, dpi = _png_dpi(p)
            assert dpi == pytest.approx(150, abs=1), p
            assert 1200 <= w <= 1600 and h >= 250, (p, w, h)   # tight, not 1800 px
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


# ----------------------------------------------- the claims of every caption
def test_circle_claims_hold():
    from manifit.apps.demo_figures import circle_caption

    c = measures.circle_claims()
    for m in ("bezier", "blend", "bl1", "bl2", "tangent", "unwrap"):   # through the data
        assert np.max(c[m]["miss"]) < 1e-4
    miss = c["bezier-midpoint"]["miss"]                               # Def. 4.1 misses d_2
    assert np.argmax(miss) == 2 and miss[2] == pytest.approx(180, abs=1e-3)
    for m in ("bezier", "blend", "bl1", "bl2"):
        assert c[m]["winding"] == pytest.approx(-480, abs=1e-3)
    assert c["unwrap"]["winding"] == pytest.approx(960, abs=1e-3)     # the other way round
    assert c["tangent"]["reversals"] >= 2                             # back and forth
    assert c["unwrap"]["acc"] < min(v["acc"] for k, v in c.items() if k not in ("LR", "unwrap"))
    assert c["LR"].max() > 45 and c["LR"][0] > 45                     # L, R disagree strongly
    text = circle_caption(c)
    assert "misses d_2 (t = 2) by 180°" in text and "+960°" in text
    assert f"{c['LR'].max():.0f}°" in text and f"{c['unwrap']['acc']:.1f}" in text


def test_so3_claims_hold():
    from manifit.apps.demo_figures import so3_caption

    c = measures.so3_claims()
    assert np.all(c["fit_data"] < 10) and np.all(c["fit_data"] > 0.5)  # on the data, smoothed
    assert c["fit_truth"].mean() < c["data_truth"].mean()                # towards the truth
    lo, hi = c["speed"]
    assert 10 < lo and hi < 2 * lo                                       # turns steadily
    text = so3_caption(c)
    assert "10 data times t = 0..9" in text and f"{c['fit_data'].max():.1f}°" in text


def test_se3_claims_hold():
    from manifit.apps.demo_figures import se3_caption

    c = measures.se3_claims()
    assert c["pos_data"].max() < 0.05 and c["rot_data"].max() < 5
    assert c["pos_truth"].mean() < c["pos_data_truth"].mean()
    assert c["look"] < 10                                  # keeps looking at the object
    assert f"{c['look']:.1f}°" in se3_caption(c)


def test_spd_claims_hold():
    from manifit.apps.demo_figures import spd_caption

    c = measures.spd_claims()
    assert c["fit_data"].max() < 0.15                      # near the data tensors
    assert c["fit_truth"].mean() < c["data_truth"].mean()
    assert c["ratio"][0] < 1.05 and c["ratio"][1] > 3      # stretches
    assert c["turn"] > 45                                  # and turns
    assert f"{c['fit_data'].max():.2f}" in spd_caption(c)


def test_sphere_claims_hold():
    c = measures.sphere_claims()
    fits = [v["fit"] for v in c.values()]
    energies = [v["energy"] for v in c.values()]
    assert fits[0] < 1e-2 < fits[-1] and energies[-1] < energies[0] / 3


def test_rotation_angle_is_scipys():
    from scipy.spatial.transform import Rotation

    r = Rotation.from_rotvec([[0.3, -0.2, 0.1], [0.0, 0.0, 2.5]])
    a = measures.rotation_angle(np.eye(3), r.as_matrix())
    np.testing.assert_allclose(a, r.magnitude(), rtol=1e-12)


def test_frames_figure_draws_fit_at_the_data_times():
    """The SO(3) picture puts one fitted frame at each data time (not 12 against 10),
    the data frames coloured per axis in a row of their own, and a legend outside."""
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from manifit import make_smoothing_spline, plot
    from manifit.apps.data import rotation_example
    from manifit.manifolds import SO

    t, y, _ = rotation_example()
    c = make_smoothing_spline(SO(3), t, y, lam=0.3)
    ax = plot.frames(c, y)
    origins = sorted({a.xyann[0] for a in ax.texts})
    np.testing.assert_allclose(origins, t)
    data_lines = [ln for ln in ax.get_lines() if ln.get_alpha() is not None]
    assert len(data_lines) == 3 * len(t)
    assert len({ln.get_color() for ln in data_lines}) == 3          # one colour per axis
    assert all(ln.get_linestyle() != "-" for ln in data_lines)
    leg = ax.get_legend()
    assert leg is not None and leg.get_bbox_to_anchor().x0 >= ax.bbox.x1 - 1
    plt.close(ax.figure)


def test_ellipses_colour_bar_and_se3_legend():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from manifit import make_smoothing_spline, plot
    from manifit.apps.data import spd_example
    from manifit.manifolds import SE3, SPD

    t, y, _ = spd_example()
    ax = plot.ellipses(make_smoothing_spline(SPD(2), t, y, lam=0.1), y)
    bars = [a for a in ax.figure.axes if a is not ax]
    assert len(bars) == 1 and bars[0].get_xlim() == pytest.approx((t[0], t[-1]))
    assert ax.get_legend() is not None
    plt.close(ax.figure)
    t, y, _ = measures.se3_example()
    ax = plot.frames(make_smoothing_spline(SE3(), t, y, lam=0.05), y)
    assert ax.get_legend() is None and len(ax.figure.legends) == 1   # the figure's, outside
    texts = [x.get_text() for x in ax.figure.legends[0].get_texts()]
    assert texts[0].startswith("fit") and texts[1].startswith("data")
    plt.close(ax.figure)
