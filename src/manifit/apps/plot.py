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

from typing import Any

import numpy as np

from ..methods._curve import ManifoldCurve
from ._plot_base import (_CTRL, _CURVE, _DATA, _axes, _base, _check_curve, _data, _mpl,
                         _require, _samples)
from ._plot_frames import frames

__all__ = ["sphere", "circle", "frames", "ellipses", "components", "auto"]


def sphere(curve: ManifoldCurve, data: Any = None, ax: Any = None, *, num: int = 400,
           control_points: bool = True, wireframe: bool = True, color: Any = _CURVE,
           label: str | None = None) -> Any:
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

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("agg")
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> import manifit, manifit.plot
    >>> from manifit.manifolds import Sphere
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> y = np.stack([np.cos(t), np.sin(t), 0.3 * t], axis=-1)
    >>> y /= np.linalg.norm(y, axis=-1, keepdims=True)
    >>> curve = manifit.make_smoothing_spline(Sphere(2), t, y, lam=1e-3)
    >>> ax = manifit.plot.sphere(curve, data=y, num=50)
    >>> ax.name
    '3d'
    >>> plt.close("all")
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


def circle(curve: ManifoldCurve, data: Any = None, ax: Any = None, *, num: int = 800,
           kind: str = "angle", color: Any = None, label: str | None = None,
           **plot_kw: Any) -> Any:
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

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("agg")
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> import manifit, manifit.plot
    >>> from manifit.manifolds import Sphere
    >>> t = np.linspace(0.0, 1.0, 6)
    >>> theta = np.array([0.0, 1.0, 2.5, 4.0, 5.5, 7.0])
    >>> y = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    >>> curve = manifit.make_smoothing_spline(Sphere(1), t, y, lam=1e-3, method="unwrap")
    >>> ax = manifit.plot.circle(curve, data=y, num=100)                 # angle against time
    >>> ax2 = manifit.plot.circle(curve, data=y, num=100, kind="plane")  # in the plane
    >>> plt.close("all")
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


def _ellipse_xy(P, n=64):
    lam, U = np.linalg.eigh(P)
    th = np.linspace(0, 2 * np.pi, n)
    circ = np.stack([np.cos(th), np.sin(th)])
    return U @ (np.sqrt(np.maximum(lam, 0))[:, None] * circ)


def _time_bar(ax, s, cmap, colorbar, legend, has_data, patch):
    """Colour bar of the time under the Axes; legend (fit, data) on its right."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if colorbar:
        ax.figure.colorbar(ScalarMappable(Normalize(s[0], s[-1]), cmap), ax=ax,
                           location="bottom", shrink=0.6, aspect=40, pad=0.02,
                           label="t (colour of the fitted tensors)")
    if legend:
        h = [Patch(color=cmap(0.5), alpha=0.6)]
        if has_data:
            h.append(Line2D([], [], linestyle="--", color=_DATA) if patch else
                     Line2D([], [], color=_DATA, linewidth=0.6))
        ax.legend(h, [f"fit ({len(s)} times)", "data"][:len(h)], loc="center left",
                  bbox_to_anchor=(1.01, 0.5), frameon=False, fontsize="small")


def ellipses(curve: ManifoldCurve, data: Any = None, ax: Any = None, *, num: int | None = None,
             size: float = 0.8, colorbar: bool = True, legend: bool = True) -> Any:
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
    colorbar : bool
        Draw a colour bar of the time (the fill colour of the fitted tensors)
        under the Axes.
    legend : bool
        Draw a legend (fit, data) outside the Axes, on its right.

    Returns
    -------
    Axes or Axes3D

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("agg")
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> import manifit, manifit.plot
    >>> from manifit.manifolds import SPD
    >>> t = np.linspace(0.0, 1.0, 4)
    >>> y = np.array([np.diag([1.0 + s, 1.0 - 0.5 * s]) for s in t])   # SPD(2) data
    >>> curve = manifit.make_smoothing_spline(SPD(2), t, y, lam=1e-3)
    >>> ax = manifit.plot.ellipses(curve, data=y, colorbar=False)
    >>> len(ax.patches) > 0
    True
    >>> plt.close("all")
    """
    _check_curve(curve)
    M = _base(curve.manifold)
    ps = tuple(M.point_shape)
    _require(curve, ps in ((2, 2), (3, 3)) and "spd" in type(M).__name__.lower(),
             "SPD(2) or SPD(3)", "ellipses")
    k = ps[0]
    num = 2 * curve.n_segments + 1 if num is None else int(num)
    lo, hi = curve.domain
    s = np.linspace(lo, hi, num)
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
        _time_bar(ax, s, cmap, colorbar, legend, Y is not None, True)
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
    _time_bar(ax, s, cmap, colorbar, legend, Y is not None, False)
    return ax


def components(curve: ManifoldCurve, data: Any = None, ax: Any = None, *, num: int = 500,
               nu: int = 0, max_components: int = 16) -> Any:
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

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("agg")
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> import manifit, manifit.plot
    >>> from manifit.manifolds import Sphere
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> y = np.stack([np.cos(t), np.sin(t), 0.3 * t], axis=-1)
    >>> y /= np.linalg.norm(y, axis=-1, keepdims=True)
    >>> curve = manifit.make_smoothing_spline(Sphere(2), t, y, lam=1e-3)
    >>> ax = manifit.plot.components(curve, data=y, num=50)
    >>> len(ax.lines) >= 3                                  # one line per coordinate
    True
    >>> ax = manifit.plot.components(curve, num=50, nu=1)   # the velocity
    >>> plt.close("all")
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


def auto(curve: ManifoldCurve, data: Any = None, ax: Any = None, **kwargs: Any) -> Any:
    """Draw `curve` with the picture that suits its manifold.

    ``Sphere(2)`` -> :func:`sphere`, ``Sphere(1)`` -> :func:`circle`,
    ``SO(3)``/``SE(3)``/quaternions -> :func:`frames`, ``SPD(2)``/``SPD(3)`` ->
    :func:`ellipses`, anything else -> :func:`components`.

    Parameters
    ----------
    curve : ManifoldCurve
        A fitted curve.
    data : array_like or (t, y), optional
        Data to draw with the curve (as for the function chosen).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (a new figure when omitted).
    **kwargs
        Passed to the function chosen.

    Returns
    -------
    Axes
        The axes drawn into.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("agg")
    >>> import numpy as np
    >>> import manifit, manifit.plot
    >>> from manifit.manifolds import Sphere
    >>> t = np.arange(5.0)
    >>> y = np.stack([np.cos(t / 2), np.sin(t / 2)], axis=-1)
    >>> curve = manifit.make_smoothing_spline(Sphere(1), t, y, lam=0.1)
    >>> ax = manifit.plot.auto(curve, data=(t, y))
    >>> import matplotlib.pyplot as plt; plt.close("all")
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
