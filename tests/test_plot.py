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
    assert ax.name == ("3d" if n == 3 else "rectilinear")
    _png(ax.figure, tmp_path / f"spd{n}.png")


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
    with pytest.raises(TypeError, match="`curve` must be a manifit curve"):
        plot.sphere(y)
    with pytest.raises(ValueError, match="`data` must be"):
        plot.sphere(c, y[:3])
    with pytest.raises(ValueError, match="`kind` must be"):
        plot.circle(manifit.make_smoothing_spline(Sphere(1), *circle_example(), lam=1),
                    kind="polar")
