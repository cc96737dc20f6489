"""manifit.plot: every picture renders with Agg into a non-trivial PNG and returns its Axes."""

import os
import subprocess
import sys

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

import manifit  # noqa: E402
from manifit import manifolds, plot  # noqa: E402
from manifit.apps.data import (circle_example, rotation_example, sphere_example,  # noqa: E402
                               spd_example)
from manifit.apps.plot import _PICK  # noqa: E402
from manifit.manifolds import SO, Euclidean, Sphere  # noqa: E402

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(autouse=True)
def _numpy_path():
    """The pictures are under test, not the kernels (tested on their own): the NumPy
    path spares the compilation of the default method's kernels on four manifolds."""
    old = manifit.set_kernels(False)
    yield
    manifit.set_kernels(old)


def _png(fig, path, min_bytes=8000):
    fig.savefig(path, dpi=60)
    with open(path, "rb") as f:
        head = f.read(8)
    assert head == PNG
    assert os.path.getsize(path) > min_bytes
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_matplotlib_is_not_imported_with_manifit():
    code = ("import sys, manifit, manifit.plot, manifit.apps.cli, manifit.apps.demo, "
            "manifit.apps.reproduce; print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_import_manifit_leaves_the_applications_unloaded():
    code = ("import sys, manifit; print(sorted(m for m in sys.modules if m.startswith("
            "('manifit.apps', 'manifit.plot', 'matplotlib')))); "
            "print(manifit.plot.sphere.__module__, manifit.load.__module__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split("\n")[:2] == ["[]", "manifit.apps.plot manifit.apps.io"]


def test_sphere(tmp_path):
    t, y = sphere_example()
    ax = None
    for lam in (1e-4, 1.0):
        c = manifit.make_smoothing_spline(Sphere(2), t, y, lam=lam)
        out = plot.sphere(c, y, ax=ax, label=str(lam))
        assert ax is None or out is ax
        ax = out
    assert ax.name == "3d"
    _png(ax.figure, tmp_path / "sphere.png")


@pytest.mark.parametrize("kind", ["angle", "plane"])
def test_circle(tmp_path, kind):
    t, y = circle_example()
    c = manifit.make_smoothing_spline(Sphere(1), t, y, lam=1e-8, method="unwrap")
    ax = plot.circle(c, (t, y), kind=kind)
    lines = ax.get_lines()
    if kind == "angle":
        xi = lines[0].get_ydata()
        assert xi[0] == pytest.approx(-120.0, abs=1e-3) and xi[-1] == pytest.approx(840, abs=1e-3)
        np.testing.assert_allclose(lines[1].get_ydata(), [-120, 179, 360, 541, 840], atol=1e-3)
    _png(ax.figure, tmp_path / f"circle_{kind}.png")


def test_frames_so3_and_quaternions(tmp_path):
    t, y, _ = rotation_example()
    c = manifit.make_smoothing_spline(SO(3), t, y, lam=0.3)
    ax = plot.frames(c, y)
    assert ax.name == "rectilinear"
    _png(ax.figure, tmp_path / "frames.png")
    Q = getattr(manifolds, "Quaternions", None)
    if Q is None:
        pytest.skip("no Quaternions manifold")
    from scipy.spatial.transform import Rotation

    q = Rotation.from_matrix(y).as_quat()
    cq = manifit.make_smoothing_spline(Q(), t, q, lam=0.3)
    axq = plot.frames(cq)
    # the same rotations give the same arrows (x axis of the first frame)
    a0 = [a for a in ax.texts + ax.get_children() if hasattr(a, "xy")][0]
    b0 = [a for a in axq.texts + axq.get_children() if hasattr(a, "xy")][0]
    assert np.allclose(a0.xy, b0.xy, atol=1e-6)
    _png(axq.figure, tmp_path / "frames_q.png")


def test_frames_se3(tmp_path):
    SE3 = getattr(manifolds, "SE3", None)
    if SE3 is None:
        pytest.skip("no SE3 manifold")
    t, R, _ = rotation_example()
    t, R = t[:5], R[:5]
    P = np.zeros((len(t), 4, 4))
    P[:, :3, :3] = R
    P[:, :3, 3] = np.stack([np.cos(0.5 * t), np.sin(0.5 * t), 0.2 * t], -1)
    P[:, 3, 3] = 1
    c = manifit.make_smoothing_spline(SE3(), t, P, lam=0.1)
    ax = plot.frames(c, P)
    assert ax.name == "3d"
    _png(ax.figure, tmp_path / "se3.png")


@pytest.mark.parametrize("n", [2, 3])
def test_ellipses(tmp_path, n):
    SPD = getattr(manifolds, "SPD", None)
    if SPD is None:
        pytest.skip("no SPD manifold")
    t, y, _ = spd_example()
    if n == 3:
        y3 = np.zeros((len(t), 3, 3))
        y3[:, :2, :2] = y
        y3[:, 2, 2] = np.exp(0.1 * t)
        y = y3
    c = manifit.make_smoothing_spline(SPD(n), t, y, lam=0.1)
    ax = plot.ellipses(c, y, num=9)
    assert ax.name == "rectilinear"
    fits, data = ax.collections[:3 if n == 3 else 1], ax.collections[3 if n == 3 else 1:]
    assert [len(col.get_offsets()) for col in data] == [len(t)] * len(fits)
    s = np.linspace(t[0], t[-1], 9)
    planes = [(0, 1), (0, 2), (1, 2)][:len(fits)]
    for col, (i, j) in zip(fits, planes):       # each ellipse is its 2 x 2 block's
        lam, U = np.linalg.eigh(c(s)[:, [i, j]][:, :, [i, j]])
        np.testing.assert_allclose(col.get_offsets()[:, 0], s)
        np.testing.assert_allclose(col.get_widths() / col.get_heights(),
                                   np.sqrt(lam[:, 1] / lam[:, 0]), rtol=1e-12)
        ang = np.radians(col.get_angles())
        np.testing.assert_allclose(np.abs(np.cos(ang) * U[:, 0, 1] + np.sin(ang) * U[:, 1, 1]),
                                   1.0, rtol=1e-12)
    if n == 3:
        assert [x.get_text() for x in ax.get_yticklabels()] == ["x-y", "x-z", "y-z"]
        fig3d = plt_figure_3d()
        with pytest.raises(ValueError, match="`ax` must be a 2-D Axes"):
            plot.ellipses(c, ax=fig3d.add_subplot(projection="3d"))
    _png(ax.figure, tmp_path / f"spd{n}.png")


def plt_figure_3d():
    import matplotlib.pyplot as plt

    return plt.figure()


@pytest.mark.parametrize("nu", [0, 1, 2])
def test_components(tmp_path, nu):
    t, y, _ = rotation_example()
    c = manifit.make_smoothing_spline(SO(3), t, y, lam=0.3)
    ax = plot.components(c, y, nu=nu)
    assert len([ln for ln in ax.get_lines() if len(ln.get_xdata()) > 100]) == 9
    _png(ax.figure, tmp_path / f"components{nu}.png")


def test_auto_picks_by_manifold():
    t, y = sphere_example()
    tc, yc = circle_example()
    tr, yr, _ = rotation_example()
    cases = [(Sphere(2), t, y, plot.sphere), (Sphere(1), tc, yc, plot.circle),
             (SO(3), tr, yr, plot.frames), (Euclidean(3), t, y, plot.components)]
    if getattr(manifolds, "SPD", None) is not None:
        ts, ys, _ = spd_example()
        cases.append((manifolds.SPD(2), ts, ys, plot.ellipses))
    for M, tt, yy, func in cases:
        c = manifit.make_smoothing_spline(M, tt, yy, lam=0.1)
        assert _PICK(c) is func
    ax = plot.auto(manifit.make_smoothing_spline(Euclidean(3), t, y, lam=0.1), y)
    import matplotlib.pyplot as plt

    plt.close(ax.figure)


def test_errors():
    t, y = sphere_example()
    c = manifit.make_smoothing_spline(Sphere(2), t, y, lam=0.1)
    with pytest.raises(ValueError, match=r"`curve` must lie on Sphere\(1\).*circle"):
        plot.circle(c)
    with pytest.raises(ValueError, match="SO\\(3\\), SE\\(3\\) or the unit quaternions"):
        plot.frames(c)
    with pytest.raises(ValueError, match="SPD\\(2\\) or SPD\\(3\\)"):
        plot.ellipses(c)
    ts, ys, _ = spd_example()
    skew = ys + np.array([[0.0, 0.1], [-0.1, 0.0]])
    with pytest.raises(ValueError, match=f"`curve` must have symmetric values.*at s = {ts[0]:g} "):
        plot.ellipses(manifit.make_smoothing_spline(Euclidean(2, 2), ts, skew, lam=0.1))
    with pytest.raises(TypeError, match="`curve` must be a manifit curve"):
        plot.sphere(y)
    with pytest.raises(ValueError, match="`data` must be"):
        plot.sphere(c, y[:3])
    with pytest.raises(ValueError, match="`kind` must be"):
        plot.circle(manifit.make_smoothing_spline(Sphere(1), *circle_example(), lam=1),
                    kind="polar")


# ------------------------------------------------------- figures fit their canvas
def _se3_data():
    from manifit.apps.measures import se3_example

    return se3_example()[:2]


def _spd3_data():
    t, y, _ = spd_example()
    y3 = np.zeros((len(t), 3, 3))
    y3[:, :2, :2] = y
    y3[:, 2, 2] = np.exp(0.3 * np.sin(t))
    y3[:, 0, 2] = y3[:, 2, 0] = 0.2 * np.cos(t)
    return t, y3


def _grassmann_data():
    rng = np.random.default_rng(0)
    t = np.arange(6.0)
    y, _ = np.linalg.qr(rng.standard_normal((6, 4, 2)) + 3 * np.eye(4, 2))
    return t, y


def _quat_data():
    from scipy.spatial.transform import Rotation

    t, y, _ = rotation_example()
    return t, Rotation.from_matrix(y).as_quat()


# (helper, manifold, data, keyword arguments): every helper on every manifold it draws
_PICTURES = {
    "sphere": (plot.sphere, lambda: Sphere(2), sphere_example, {}),
    "sphere-controls": (plot.sphere, lambda: Sphere(2), sphere_example,
                        {"control_points": True}),
    "circle-angle": (plot.circle, lambda: Sphere(1), circle_example, {}),
    "circle-plane": (plot.circle, lambda: Sphere(1), circle_example, {"kind": "plane"}),
    "frames-so3": (plot.frames, lambda: SO(3), lambda: rotation_example()[:2], {}),
    "frames-so3-no-data": (plot.frames, lambda: SO(3), lambda: rotation_example()[:2],
                           {"data": None}),
    "frames-quaternions": (plot.frames, lambda: manifolds.Quaternions(), _quat_data, {}),
    "frames-se3": (plot.frames, lambda: manifolds.SE3(), _se3_data, {}),
    "ellipses-spd2": (plot.ellipses, lambda: manifolds.SPD(2), lambda: spd_example()[:2], {}),
    "ellipses-spd3": (plot.ellipses, lambda: manifolds.SPD(3), _spd3_data, {}),
    "ellipses-spd3-log": (plot.ellipses, lambda: manifolds.SPD(3, metric="log-euclidean"),
                          _spd3_data, {"num": 30}),
    "ellipses-componentwise": (plot.ellipses, lambda: Euclidean(2, 2),
                               lambda: spd_example()[:2], {}),
    "components-so3": (plot.components, lambda: SO(3), lambda: rotation_example()[:2], {}),
    "components-velocity": (plot.components, lambda: SO(3), lambda: rotation_example()[:2],
                            {"nu": 1}),
    "components-grassmann": (plot.components, lambda: manifolds.Grassmann(4, 2),
                             _grassmann_data, {}),
    "auto-euclidean": (plot.auto, lambda: Euclidean(3), sphere_example, {}),
}


def _escapes(fig, tol=1.0):
    """The visible artists of `fig` whose drawn extent (clipped where they clip)
    leaves the canvas by more than `tol` pixels, as text."""
    from matplotlib.axis import Axis
    from matplotlib.text import Text

    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    W, H = fig.bbox.width, fig.bbox.height
    out = []

    def check(a, where):
        if not a.get_visible() or (isinstance(a, Text) and not a.get_text()):
            return
        bb = a.get_tightbbox(r)
        if bb is None or not np.all(np.isfinite(bb.extents)) or bb.width == bb.height == 0:
            return
        if bb.x0 < -tol or bb.y0 < -tol or bb.x1 > W + tol or bb.y1 > H + tol:
            out.append(f"{where}{type(a).__name__} {getattr(a, 'get_text', str)()!r} at "
                       f"{np.round(bb.extents, 1)} (canvas {W:g} x {H:g})")

    for a in fig.legends + fig.texts:
        check(a, "figure: ")
    for ax in fig.axes:
        where = f"{ax.name} Axes {fig.axes.index(ax)}: "
        for a in (ax.title, ax._left_title, ax._right_title, *ax.get_children()):
            if isinstance(a, Axis):        # its drawn ticks, tick labels and label
                check(a, where)
            elif a is not ax.patch:
                check(a, where)
    return out


def _overlaps(fig):
    """Pairs of text-bearing elements that overlap: each title, legend and colour
    bar against every other Axes' tick labels and axis labels (and each other)."""
    from matplotlib.axis import Axis

    r = fig.canvas.get_renderer()
    items = []
    for k, ax in enumerate(fig.axes):
        shown = getattr(ax, "_axis3don", ax.axison)          # set_axis_off hides them
        axes_of = [a for a in ax.get_children() if isinstance(a, Axis) and a.get_visible()
                   and shown]
        for axis in axes_of:
            bb = axis.get_tightbbox(r)
            if bb is not None and bb.width > 0 and bb.height > 0:
                items.append((f"Axes {k} {axis.axis_name} axis", k, bb))
        if ax.title.get_text():
            items.append((f"Axes {k} title", k, ax.title.get_window_extent(r)))
        if ax.get_legend() is not None:
            items.append((f"Axes {k} legend", None, ax.get_legend().get_window_extent(r)))
    for leg in fig.legends:
        items.append(("figure legend", None, leg.get_window_extent(r)))
    bad = []
    for i, (na, ka, a) in enumerate(items):
        for nb, kb, b in items[i + 1:]:
            if ka is not None and ka == kb:
                continue                    # one Axes' own axes meet at its corner
            if a.overlaps(b) and (min(a.x1, b.x1) - max(a.x0, b.x0) > 1
                                  and min(a.y1, b.y1) - max(a.y0, b.y0) > 1):
                bad.append(f"{na} / {nb}")
    return bad


@pytest.mark.parametrize("name", sorted(_PICTURES))
def test_every_picture_fits_its_canvas(name):
    """Every helper, on every manifold it draws, in the figure it makes: no artist
    off the canvas, no title, legend or colour bar over another Axes' labels, and
    a title the user sets afterwards is drawn on the canvas."""
    import matplotlib.pyplot as plt

    func, manifold, example, kw = _PICTURES[name]
    t, y = example()
    kw = dict(kw)
    data = kw.pop("data", y)
    curve = manifit.make_smoothing_spline(manifold(), t, y, lam=0.1)
    ax = func(curve, data, **kw)
    title = ax.set_title(f"A title set by the user after manifit.plot.{func.__name__}")
    fig = ax.figure
    try:
        assert _escapes(fig) == []
        assert _overlaps(fig) == []
        assert ax.title is title and title.get_visible() and title.get_text().startswith("A title")
        bb = title.get_window_extent(fig.canvas.get_renderer())
        assert bb.width > 100 and 0 <= bb.x0 and bb.x1 <= fig.bbox.width
        assert 0 <= bb.y0 and bb.y1 <= fig.bbox.height
    finally:
        plt.close(fig)


@pytest.mark.parametrize("layout", [None, "constrained"])
def test_pictures_in_the_users_axes_fit(layout):
    """In an Axes of the user's figure, with or without a layout engine, the legends
    and the colour bar stay on the canvas and off the tick labels."""
    import matplotlib.pyplot as plt

    ts, ys, _ = spd_example()
    tr, yr, _ = rotation_example()
    for draw in (lambda ax: plot.ellipses(manifit.make_smoothing_spline(
                     manifolds.SPD(2), ts, ys, lam=0.1), ys, ax=ax),
                 lambda ax: plot.frames(manifit.make_smoothing_spline(SO(3), tr, yr, lam=0.3),
                                        yr, ax=ax),
                 lambda ax: plot.components(manifit.make_smoothing_spline(
                     SO(3), tr, yr, lam=0.3), yr, ax=ax)):
        fig = plt.figure(layout=layout)   # matplotlib's default size, at which its
        ax = draw(fig.add_subplot())       # default margins hold the tick labels
        ax.set_title("user title")
        try:
            assert _escapes(fig) == [] and _overlaps(fig) == []
        finally:
            plt.close(fig)


def test_escapes_finds_what_leaves_the_canvas():
    """The check above can fail: a legend anchored beyond the Axes of a figure
    without a layout engine, and a title pushed above the canvas, are reported."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, 1], [0, 1], label="a line")
    ax.legend(loc="center left", bbox_to_anchor=(1.05, 0.5))
    fig.subplots_adjust(top=1.0)
    ax.set_title("lost")
    found = _escapes(fig)
    plt.close(fig)
    assert any("Legend" in f for f in found) and any("'lost'" in f for f in found)
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.set_xlabel("time")
    fig.colorbar(matplotlib.cm.ScalarMappable(), ax=ax, location="bottom", pad=0.0)
    fig.canvas.draw()
    assert any("axis" in f for f in _overlaps(fig))
    plt.close(fig)
