"""Pictures of fitted curves (needs matplotlib: ``pip install manifit[plot]``).

Every function draws into `ax` (a new figure when ``ax is None``) and returns
the Axes, so that pictures compose: call :func:`sphere` three times on one Axes
to compare three values of ``lam``.  matplotlib is imported only when a
function is called, never at ``import manifit``.

=============== ================================================================
:func:`sphere`  a curve on ``Sphere(2)`` on a 3-D sphere, with data and control points
:func:`circle`  a curve on ``Sphere(1)`` as its angle against time (or in the plane)
:func:`frames`  rotations (``SO(3)``, quaternions) or poses (``SE(3)``) as moving
                body frames
:func:`ellipses` ``SPD(2)`` / ``SPD(3)`` matrices as ellipses (ellipsoids) along time
:func:`components` any manifold: each coordinate against time
:func:`auto`    the picture above that suits the curve's manifold
=============== ================================================================

In every function `data` is either the data points ``y`` (at the curve's knots)
or a pair ``(t, y)``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["sphere", "circle", "frames", "ellipses", "components", "auto"]

_CURVE = "#1f5fa8"
_DATA = "#d62728"
_CTRL = "#2ca02c"


def _mpl():
    try:
        import matplotlib
    except ImportError:  # pragma: no cover - depends on the installation
        raise ImportError("manifit.plot needs matplotlib: pip install 'manifit[plot]'") from None
    return matplotlib


def _axes(ax, projection=None):
    if ax is not None:
        return ax
    _mpl()
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6.4, 4.8))
    return fig.add_subplot(projection=projection)


def _check_curve(curve):
    from ..methods._curve import ManifoldCurve

    if not isinstance(curve, ManifoldCurve):
        raise TypeError(f"`curve` must be a manifit curve; got {type(curve).__name__}.")


def _data(curve, data):
    """``(t, y)`` with y flattened to (n, batch, *point_shape) or ``(None, None)``."""
    if data is None:
        return None, None
    if isinstance(data, tuple) and len(data) == 2:
        t, y = np.asarray(data[0], dtype=float), np.asarray(data[1], dtype=float)
    else:
        t, y = None, np.asarray(data, dtype=float)
    if t is None:
        if len(y) != len(curve.t):
            raise ValueError(f"`data` must be (t, y) or y at the {len(curve.t)} knots of the "
                             f"curve; got {len(y)} points without times.")
        t = np.asarray(curve.t)
    ps = tuple(curve.manifold.point_shape)
    if y.shape[y.ndim - len(ps):] != ps or len(t) != len(y):
        raise ValueError(f"`data` must hold {len(t)} points of shape {ps}; got y.shape = "
                         f"{y.shape}.")
    return t, y.reshape((len(y), -1) + ps)


def _samples(curve, num, nu=0):
    s = np.linspace(*curve.domain, int(num))
    b = curve(s, nu=nu)
    return s, b.reshape((len(s), -1) + tuple(curve.manifold.point_shape))


def _require(curve, ok, what, func):
    if not ok:
        raise ValueError(f"`curve` must lie on {what} for manifit.plot.{func}; "
                         f"got a curve on {curve.manifold!r}.")


def _base(M):
    return getattr(M, "base", M) if type(M).__name__ == "CountingManifold" else M


def sphere(curve, data=None, ax=None, *, num=400, control_points=True, wireframe=True,
           color=_CURVE, label=None):
    """Draw a curve on the 2-sphere, as in the paper's Fig. 3b.

    Parameters
    ----------
    curve : ManifoldCurve
        A curve on ``Sphere(2)`` (each curve of a batch is drawn).
    data : array_like or (t, y), optional
        Data points, drawn as red dots.
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D, optional
        3-D Axes to draw into; a new figure if omitted.
    num : int
        Number of evaluation times.
    control_points : bool
        Draw the control points of every segment (green circles) and their
        polygon (dotted).
    wireframe : bool
        Draw a faint unit sphere.
    color, label : optional
        Colour and legend label of the curve.

    Returns
    -------
    Axes3D
    """
    _check_curve(curve)
    M = _base(curve.manifold)
    _require(curve, tuple(M.point_shape) == (3,), "Sphere(2)", "sphere")
    if ax is None:
        ax = _axes(None, "3d")
        ax.figure.subplots_adjust(left=0, right=1, bottom=0, top=1)
    if wireframe and not getattr(ax, "_manifit_sphere", False):
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 37), np.linspace(0, np.pi, 19))
        ax.plot_wireframe(np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v),
                          color="0.8", linewidth=0.4)
        ax._manifit_sphere = True
    _, b = _samples(curve, num)
    for j in range(b.shape[1]):
        ax.plot(*b[:, j].T, color=color, linewidth=2, label=label if j == 0 else None)
    if control_points:
        for i in range(curve.n_segments):
            c = curve.control_points(i).reshape(4, -1, 3)
            for j in range(c.shape[1]):
                ax.plot(*c[:, j].T, linestyle=":", color=_CTRL, linewidth=0.8)
                ax.scatter(*c[:, j].T, facecolors="none", edgecolors=_CTRL, s=30)
    _, y = _data(curve, data)
    if y is not None:
        ax.scatter(*y.reshape(-1, 3).T, color=_DATA, s=25, depthshade=False, zorder=5)
    centre = b.reshape(-1, 3).mean(axis=0)
    if np.linalg.norm(centre) > 1e-9:
        centre = centre / np.linalg.norm(centre)
        ax.view_init(elev=float(np.degrees(np.arcsin(np.clip(centre[2], -1, 1)))),
                     azim=float(np.degrees(np.arctan2(centre[1], centre[0]))))
    ax.set_box_aspect((1, 1, 1))
    ax.set(xlim=(-1, 1), ylim=(-1, 1), zlim=(-1, 1))
    ax.set_axis_off()
    return ax


def circle(curve, data=None, ax=None, *, num=800, kind="angle", color=None, label=None,
           **plot_kw):
    """Draw a curve on the circle ``Sphere(1)`` (the paper's Figs. 5 and 11).

    Parameters
    ----------
    curve : ManifoldCurve
        A curve on ``Sphere(1)``.
    data : array_like or (t, y), optional
        Data points, drawn as red dots.
    ax : matplotlib.axes.Axes, optional
    num : int
        Number of evaluation times.
    kind : {"angle", "plane"}
        ``"angle"``: the continuous angle ξ(t) in degrees against t (the
        curve's angle unwrapped, started in (-180, 180]; a data point is drawn
        at the copy of its angle nearest the curve).  ``"plane"``: the curve in
        the plane, drawn at radius 1 + 0.15 t / t_n so that overlapping turns
        stay visible.
    color, label, **plot_kw
        Passed to ``Axes.plot`` for the curve.

    Returns
    -------
    matplotlib.axes.Axes
    """
    _check_curve(curve)
    M = _base(curve.manifold)
    _require(curve, tuple(M.point_shape) == (2,), "Sphere(1)", "circle")
    if kind not in ("angle", "plane"):
        raise ValueError(f"`kind` must be 'angle' or 'plane'; got kind = {kind!r}.")
    ax = _axes(ax)
    s, b = _samples(curve, num)
    td, y = _data(curve, data)
    if kind == "angle":
        a = np.degrees(np.unwrap(np.arctan2(b[..., 1], b[..., 0]), axis=0))
        for j in range(a.shape[1]):
            ax.plot(s, a[:, j], color=color, label=label if j == 0 else None, **plot_kw)
        if y is not None:
            ad = np.degrees(np.arctan2(y[..., 1], y[..., 0]))
            ref = np.stack([np.interp(td, s, a[:, j]) for j in range(a.shape[1])], -1)
            ad = ad + 360.0 * np.round((ref - ad) / 360.0)
            ax.plot(td, ad, "o", color=_DATA, zorder=5)
        ax.set(xlabel="t", ylabel="angle ξ (degrees)")
    else:
        r = 1.0 + 0.15 * (s - s[0]) / (s[-1] - s[0])
        th = np.linspace(0, 2 * np.pi, 361)
        ax.plot(np.cos(th), np.sin(th), color="0.8", linewidth=0.8)
        for j in range(b.shape[1]):
            ax.plot(r * b[:, j, 0], r * b[:, j, 1], color=color,
                    label=label if j == 0 else None, **plot_kw)
        if y is not None:
            ax.plot(y[..., 0].ravel(), y[..., 1].ravel(), "o", color=_DATA, zorder=5)
        ax.set_aspect("equal")
        ax.set(xlabel="x", ylabel="y")
    return ax


def _rotations(M, p):
    """(rotations (m, 3, 3), origins (m, 3) or None) for points of SO(3), SE(3) or quaternions."""
    ps = tuple(M.point_shape)
    name = type(M).__name__
    if ps == (3, 3):
        return p.reshape(-1, 3, 3), None
    if ps == (4, 4):
        p = p.reshape(-1, 4, 4)
        return p[:, :3, :3], p[:, :3, 3]
    if ps == (4,) and "quat" in name.lower():
        from scipy.spatial.transform import Rotation

        q = p.reshape(-1, 4)                     # (x, y, z, w), SciPy's scalar-last order
        return Rotation.from_quat(q).as_matrix(), None
    return None, None


def frames(curve, data=None, ax=None, *, num=None, scale=None, path=True):
    """Draw rotations or poses as moving body frames (x red, y green, z blue).

    For ``SO(3)`` (and unit quaternions) the frame at time ``s`` is drawn in a
    2-D Axes with its origin at ``(s, 0)``, its three axes seen from a fixed
    oblique camera (elevation 20, azimuth -60 degrees): the rotation is read off
    the orientation of the arrows.  For ``SE(3)`` the frames are drawn in a
    3-D Axes at the poses' translations, with the path of the origin.

    Parameters
    ----------
    curve : ManifoldCurve
        A curve on ``SO(3)``, ``SE(3)`` or the unit quaternions (batch: first curve).
    data : array_like or (t, y), optional
        Data frames, drawn thin and dashed at their times.
    ax : Axes (SO(3), quaternions) or Axes3D (SE(3)), optional
    num : int, optional
        Number of frames along the curve, equally spaced in time (default: one
        at every knot when there are at most 20, else 12).
    scale : float, optional
        Length of the arrows (default: a fraction of the spacing of the frames).
    path : bool
        For ``SE(3)``, draw the path of the origin.

    Returns
    -------
    Axes or Axes3D
    """
    _check_curve(curve)
    M = _base(curve.manifold)
    if num is None:
        s = np.asarray(curve.t, dtype=float) if len(curve.t) <= 20 else \
            np.linspace(*curve.domain, 12)
    else:
        s = np.linspace(*curve.domain, int(num))
    num = len(s)
    R, o = _rotations(M, curve(s).reshape((num, -1) + tuple(M.point_shape))[:, 0])
    _require(curve, R is not None, "SO(3), SE(3) or the unit quaternions", "frames")
    along_t = o is None
    cols = ("#d62728", "#2ca02c", "#1f77b4")
    if along_t:
        return _frames_along_t(ax, s, R, curve, data, M, scale, cols)
    ax = _axes(ax, "3d")
    ext = float(np.ptp(o, axis=0).max()) if num > 1 else 1.0
    scale = 0.6 * (ext if ext > 0 else 1.0) / max(num - 1, 1) if scale is None else float(scale)
    if path:
        _, b = _samples(curve, 400)
        _, oo = _rotations(M, b[:, 0])
        ax.plot(*oo.T, color="0.5", linewidth=1)
    for k in range(num):
        for a in range(3):
            ax.quiver(*o[k], *(scale * R[k][:, a]), color=cols[a], linewidth=1.8,
                      arrow_length_ratio=0.2)
    td, y = _data(curve, data)
    od = np.empty((0, 3))
    if y is not None:
        Rd, od = _rotations(M, y[:, 0])
        if od is None:
            od = np.stack([td - s[0], np.zeros(len(td)), np.zeros(len(td))], -1)
        for k in range(len(td)):
            for a in range(3):
                ax.quiver(*od[k], *(scale * Rd[k][:, a]), color=cols[a], linewidth=0.9,
                          linestyle="--", alpha=0.5, arrow_length_ratio=0.1)
    allp = np.concatenate([o, od])
    lo, hi = allp.min(0) - scale, allp.max(0) + scale
    half = 0.5 * (hi - lo).max()
    mid = 0.5 * (hi + lo)
    ax.set(xlim=(mid[0] - half, mid[0] + half), ylim=(mid[1] - half, mid[1] + half),
           zlim=(mid[2] - half, mid[2] + half), xlabel="x", ylabel="y", zlabel="z")
    ax.set_box_aspect((1, 1, 1))
    return ax


def _screen(elev=20.0, azim=-60.0):
    """Rows: screen x and y directions of a camera at (elev, azim) degrees."""
    e, a = np.radians(elev), np.radians(azim)
    right = np.array([-np.sin(a), np.cos(a), 0.0])
    view = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    up = np.cross(view, right)
    return np.stack([right, up])


def _frames_along_t(ax, s, R, curve, data, M, scale, cols):
    """Rotations as frames at (s, 0) in a 2-D Axes, in a fixed oblique view."""
    if ax is None:
        ax = _axes(None)
        ax.figure.set_size_inches(10.0, 3.2)
    num = len(s)
    step = float(np.min(np.diff(s))) if num > 1 else 1.0
    scale = 0.42 * step if scale is None else float(scale)
    V = _screen()
    names = ("x", "y", "z")
    ax.axhline(0.0, color="0.85", linewidth=0.8, zorder=0)
    for k in range(num):
        ends = scale * (V @ R[k])                      # (2, 3): screen coords of the axes
        depth = np.cross(V[0], V[1]) @ R[k]            # towards the viewer: drawn last
        for a in np.argsort(depth):
            ax.annotate("", xy=(s[k] + ends[0, a], ends[1, a]), xytext=(s[k], 0.0),
                        arrowprops=dict(arrowstyle="-|>", color=cols[a], lw=2.0,
                                        shrinkA=0, shrinkB=0))
    td, y = _data(curve, data)
    if y is not None:
        Rd, _ = _rotations(M, y[:, 0])
        for k in range(len(td)):
            ends = scale * (V @ Rd[k])
            for a in range(3):
                ax.plot([td[k], td[k] + ends[0, a]], [0.0, ends[1, a]], "--", color="k",
                        linewidth=1.0, alpha=0.8, zorder=4)
            ax.plot(td[k], 0.0, "o", color=_DATA, markersize=4, zorder=5)
    for a in range(3):
        ax.plot([], [], color=cols[a], label=f"body {names[a]} axis")
    if y is not None:
        ax.plot([], [], "--", color="k", label="data frames")
    ax.legend(loc="upper center", fontsize="small", ncol=4, frameon=False,
              bbox_to_anchor=(0.5, -0.32))
    ax.set_aspect("equal")
    ax.set(xlim=(s[0] - 1.3 * scale, s[-1] + 1.3 * scale), ylim=(-1.3 * scale, 1.3 * scale),
           xlabel="t", yticks=[])
    for side in ("left", "right", "top"):
        ax.spines[side].set_visible(False)
    return ax


def _ellipse_xy(P, n=64):
    lam, U = np.linalg.eigh(P)
    th = np.linspace(0, 2 * np.pi, n)
    circ = np.stack([np.cos(th), np.sin(th)])
    return U @ (np.sqrt(np.maximum(lam, 0))[:, None] * circ)


def ellipses(curve, data=None, ax=None, *, num=None, size=0.8):
    """Draw ``SPD(2)`` / ``SPD(3)`` matrices as ellipses (ellipsoids) along time.

    The matrix ``P`` at time ``s`` is drawn as ``{x : x^T P^{-1} x = 1}`` (semi-axes
    the square roots of the eigenvalues, as for a covariance), centred at
    ``(s, 0)``, all scaled by one factor so that neighbours do not overlap.

    Parameters
    ----------
    curve : ManifoldCurve
        A curve on ``SPD(2)`` or ``SPD(3)`` (batch: first curve).
    data : array_like or (t, y), optional
        Data matrices, drawn as red dashed outlines at their times.
    ax : Axes (2-D for SPD(2), 3-D for SPD(3)), optional
    num : int, optional
        Number of ellipses along the curve (default ``2 n + 1``: every knot and
        every segment midpoint).
    size : float
        Largest ellipse width as a fraction of the spacing between ellipses.

    Returns
    -------
    Axes or Axes3D
    """
    _check_curve(curve)
    M = _base(curve.manifold)
    ps = tuple(M.point_shape)
    _require(curve, ps in ((2, 2), (3, 3)) and "spd" in type(M).__name__.lower(),
             "SPD(2) or SPD(3)", "ellipses")
    k = ps[0]
    num = 2 * curve.n_segments + 1 if num is None else int(num)
    s = np.linspace(*curve.domain, num)
    P = curve(s).reshape((num, -1) + ps)[:, 0]
    td, y = _data(curve, data)
    Y = None if y is None else y[:, 0]
    allP = P if Y is None else np.concatenate([P, Y])
    rmax = np.sqrt(np.linalg.eigvalsh(allP).max())
    step = (s[-1] - s[0]) / max(num - 1, 1)
    f = 0.5 * size * step / rmax
    if k == 2:
        if ax is None:
            ax = _axes(None)
            ax.figure.set_size_inches(10.0, 2.8)
        cmap = _mpl().colormaps["viridis"]
        for i in range(num):
            e = f * _ellipse_xy(P[i])
            ax.fill(s[i] + e[0], e[1], color=cmap(i / max(num - 1, 1)), alpha=0.55,
                    linewidth=1.2)
        if Y is not None:
            for i in range(len(Y)):
                e = f * _ellipse_xy(Y[i])
                ax.plot(td[i] + e[0], e[1], "--", color=_DATA, linewidth=1.2)
        ax.set_aspect("equal")
        ax.set(xlim=(s[0] - step, s[-1] + step), ylim=(-0.6 * step, 0.6 * step), xlabel="t",
               yticks=[])
        return ax
    if ax is None:
        ax = _axes(None, "3d")
        ax.figure.set_size_inches(10.0, 3.6)
        ax.figure.subplots_adjust(left=0, right=1, bottom=0, top=1)
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 25), np.linspace(0, np.pi, 13))
    sph = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)])
    cmap = _mpl().colormaps["viridis"]
    for i in range(num):
        lam, U = np.linalg.eigh(P[i])
        e = f * np.einsum("ij,jkl->ikl", U * np.sqrt(np.maximum(lam, 0)), sph)
        ax.plot_surface(s[i] + e[0], e[1], e[2], color=cmap(i / max(num - 1, 1)),
                        alpha=0.6, linewidth=0)
    if Y is not None:
        for i in range(len(Y)):
            lam, U = np.linalg.eigh(Y[i])
            e = f * np.einsum("ij,jkl->ikl", U * np.sqrt(np.maximum(lam, 0)), sph)
            ax.plot_wireframe(td[i] + e[0], e[1], e[2], color=_DATA, linewidth=0.4)
    lo, hi, r = s[0] - 0.6 * step, s[-1] + 0.6 * step, 0.6 * step
    ax.set(xlim=(lo, hi), ylim=(-r, r), zlim=(-r, r), xlabel="t", yticks=[], zticks=[])
    ax.set_box_aspect((hi - lo, 2 * r, 2 * r))
    ax.set_proj_type("ortho")
    ax.view_init(elev=20, azim=-75)
    return ax


def components(curve, data=None, ax=None, *, num=500, nu=0, max_components=16):
    """Draw every coordinate of the curve against time (any manifold).

    Parameters
    ----------
    curve : ManifoldCurve
        Any curve (batch: first curve).
    data : array_like or (t, y), optional
        Data points, drawn as dots in the colour of their coordinate.
    ax : matplotlib.axes.Axes, optional
    num : int
        Number of evaluation times.
    nu : {0, 1, 2}
        Draw the curve (0), its velocity (1) or its acceleration (2), in
        ambient coordinates.
    max_components : int
        Draw at most this many coordinates (the first ones, row-major).

    Returns
    -------
    matplotlib.axes.Axes
    """
    _check_curve(curve)
    ax = _axes(ax)
    s, b = _samples(curve, num, nu=nu)
    ps = tuple(_base(curve.manifold).point_shape)
    flat = b[:, 0].reshape(len(s), -1)
    m = min(flat.shape[1], int(max_components))
    names = [",".join(map(str, idx)) for idx in np.ndindex(*ps)][:m]
    td, y = _data(curve, data)
    for c in range(m):
        line, = ax.plot(s, flat[:, c], label=f"[{names[c]}]")
        if y is not None and nu == 0:
            ax.plot(td, y[:, 0].reshape(len(td), -1)[:, c], "o", color=line.get_color(),
                    markersize=4)
    ax.set(xlabel="t", ylabel=("coordinate", "velocity", "acceleration")[nu])
    if m <= 12:
        ax.legend(fontsize="small", ncol=2 if m > 6 else 1)
    return ax


def auto(curve, data=None, ax=None, **kwargs):
    """Draw `curve` with the picture that suits its manifold.

    ``Sphere(2)`` -> :func:`sphere`, ``Sphere(1)`` -> :func:`circle`,
    ``SO(3)``/``SE(3)``/quaternions -> :func:`frames`, ``SPD(2)``/``SPD(3)`` ->
    :func:`ellipses`, anything else -> :func:`components`.

    Returns
    -------
    Axes
    """
    _check_curve(curve)
    return _PICK(curve)(curve, data, ax, **kwargs)


def _PICK(curve):
    M = _base(curve.manifold)
    ps = tuple(M.point_shape)
    name = type(M).__name__.lower()
    if name == "sphere" and ps == (3,):
        return sphere
    if name == "sphere" and ps == (2,):
        return circle
    if "spd" in name and ps in ((2, 2), (3, 3)):
        return ellipses
    if (name == "so" and ps == (3, 3)) or name in ("se3", "se") or "quat" in name:
        return frames
    return components
