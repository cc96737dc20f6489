"""The pictures of :mod:`manifit.plot` (described there)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..methods._curve import ManifoldCurve
from ._plot_base import (_CTRL, _CURVE, _DATA, _axes, _base, _check_curve, _data, _legend,
                         _mpl, _require, _samples)
from ._plot_frames import frames

__all__ = ["sphere", "circle", "frames", "ellipses", "components", "auto"]


def sphere(curve: ManifoldCurve, data: Any = None, ax: Any = None, *, num: int = 400,
           control_points: bool = False, wireframe: bool = True, color: Any = _CURVE,
           label: str | None = None, legend: bool | None = None) -> Any:
    """Draw a curve on the 2-sphere, as in the paper's Fig. 3b.

    Parameters
    ----------
    curve : ManifoldCurve
        A curve on ``Sphere(2)`` (each curve of a batch is drawn).
    data : array_like or (t, y), optional
        Data points, drawn as red dots (legend label ``"data"``).
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D, optional
        3-D Axes to draw into; a new figure if omitted.
    num : int
        Number of evaluation times.
    control_points : bool
        Draw the control points of every segment (green circles) and their
        polygon (dotted), labelled ``"control points"`` (default False).
    wireframe : bool
        Draw a faint unit sphere.
    color, label : optional
        Colour and legend label of the curve (``"fit"`` when a legend is drawn
        and no label is given).
    legend : bool, optional
        Draw a legend of the labelled curves, data and control points in the
        upper left corner (default: when the control points are drawn).

    Returns
    -------
    Axes3D

    Examples
    --------
    A curve on S^2 with its data, drawn on the sphere:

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
    >>> ax = manifit.plot.sphere(curve, data=y, num=50, control_points=True)
    >>> [text.get_text() for text in ax.get_legend().get_texts()]
    ['fit', 'control points', 'data']
    >>> plt.close("all")
    """
    _check_curve(curve)
    M = _base(curve.manifold)
    _require(curve, tuple(M.point_shape) == (3,), "Sphere(2)", "sphere")
    legend = control_points if legend is None else bool(legend)
    if label is None and legend:
        label = "fit"
    own = ax is None
    ax = _axes(ax, "3d", (5.6, 5.2))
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
                ax.plot(*c[:, j].T, linestyle=":", color=_CTRL, linewidth=0.8, marker="o",
                        markersize=5, markerfacecolor="none",
                        label="control points" if i == j == 0 else None)
    _, y = _data(curve, data)
    if y is not None:
        ax.scatter(*y.reshape(-1, 3).T, color=_DATA, s=25, depthshade=False, zorder=5,
                   label="data")
    centre = b.reshape(-1, 3).mean(axis=0)
    if np.linalg.norm(centre) > 1e-9:
        centre = centre / np.linalg.norm(centre)
        ax.view_init(elev=float(np.degrees(np.arcsin(np.clip(centre[2], -1, 1)))),
                     azim=float(np.degrees(np.arctan2(centre[1], centre[0]))))
    ax.set_box_aspect((1, 1, 1), zoom=1.25 if own else 1.0)
    ax.set(xlim=(-1, 1), ylim=(-1, 1), zlim=(-1, 1))
    ax.set_axis_off()
    if legend:
        ax.legend(loc="upper left", fontsize="small")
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
    The angle of a curve on the circle against time, and the curve in the plane:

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
            ax.plot(td, ad, "o", color=_DATA, zorder=5, label="data")
        ax.set(xlabel="t", ylabel="angle ξ (degrees)")
    else:
        r = 1.0 + 0.15 * (s - s[0]) / (s[-1] - s[0])
        th = np.linspace(0, 2 * np.pi, 361)
        ax.plot(np.cos(th), np.sin(th), color="0.8", linewidth=0.8)
        for j in range(b.shape[1]):
            ax.plot(r * b[:, j, 0], r * b[:, j, 1], color=color,
                    label=label if j == 0 else None, **plot_kw)
        if y is not None:
            ax.plot(y[..., 0].ravel(), y[..., 1].ravel(), "o", color=_DATA, zorder=5,
                    label="data")
        ax.set_aspect("equal")
        ax.set(xlabel="x", ylabel="y")
    return ax


#: The coordinate planes of the rows of :func:`ellipses` on SPD(3).
_PLANES = ((0, 1), (0, 2), (1, 2))


def _axes_of(P, f):
    """Full axis lengths (major, minor) and the major axis' angle (degrees) of the
    ellipses ``{x : x^T P^{-1} x = f^2}`` of 2 x 2 matrices P (m, 2, 2)."""
    lam, U = np.linalg.eigh(P)
    r = 2.0 * f * np.sqrt(np.maximum(lam, 0.0))
    return r[:, 1], r[:, 0], np.degrees(np.arctan2(U[:, 1, 1], U[:, 0, 1]))


def _time_bar(ax, s, cmap, colorbar, legend, num, has_data):
    """Colour bar of the time under the Axes; legend (fit, data) on its right."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from ._plot_base import _room_outside

    if colorbar:
        # Without a layout engine the bar keeps clear of the tick labels and the
        # x label by its pad: about 0.65 inch, as a fraction of the Axes' height.
        pad = 0.02 if _room_outside(ax) else 0.65 / max(
            ax.get_position().height * ax.figure.get_figheight(), 0.1)
        ax.figure.colorbar(ScalarMappable(Normalize(s[0], s[-1]), cmap), ax=ax,
                           location="bottom", shrink=0.6, aspect=40, pad=pad,
                           label="t (colour of the fitted tensors)")
    if legend:
        h = [Patch(color=cmap(0.5), alpha=0.6)]
        if has_data:
            h.append(Line2D([], [], linestyle="--", color=_DATA))
        _legend(ax, h, [f"fit ({num} times)", "data"][:len(h)])


def ellipses(curve: ManifoldCurve, data: Any = None, ax: Any = None, *, num: int | None = None,
             size: float = 0.8, colorbar: bool = True, legend: bool = True) -> Any:
    """Draw ``SPD(2)`` / ``SPD(3)`` matrices as ellipses along time.

    The matrix ``P`` at time ``s`` is drawn as the ellipse ``{x : x^T P^{-1} x = 1}``
    (semi-axes the square roots of the eigenvalues, as for a covariance), centred
    at ``(s, row)``, all scaled by one factor so that neighbours do not overlap;
    their shapes are true whatever the aspect of the Axes.  On ``SPD(3)`` each
    matrix is drawn by its shadows on the three coordinate planes, one row each
    (``x-y``, ``x-z``, ``y-z``: the ellipses of the 2 x 2 principal submatrices, the
    marginal covariances of the pairs of coordinates).

    Parameters
    ----------
    curve : ManifoldCurve
        A curve on ``SPD(2)`` or ``SPD(3)`` (batch: first curve), or, to compare
        with the componentwise spline, a curve on ``Euclidean(2, 2)`` or
        ``Euclidean(3, 3)`` fitted to symmetric matrices (where its values are not
        positive definite, the eigenvalues below zero are drawn as zero).
    data : array_like or (t, y), optional
        Data matrices, drawn as red dashed outlines at their times.
    ax : matplotlib.axes.Axes, optional
        A 2-D Axes; a new figure, sized for the rows, if omitted.
    num : int, optional
        Number of ellipses along the curve (default ``2 n - 1`` for ``n`` knots:
        every knot and every segment midpoint).
    size : float
        Largest ellipse width as a fraction of the spacing between ellipses.
    colorbar : bool
        Draw a colour bar of the time (the fill colour of the fitted tensors)
        under the Axes.
    legend : bool
        Draw a legend (fit, data) on the right of the Axes.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    SPD(2) matrices as ellipses along the time axis:

    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> import manifit, manifit.plot
    >>> from manifit.manifolds import SPD
    >>> t = np.linspace(0.0, 1.0, 4)
    >>> y = np.array([np.diag([1.0 + s, 1.0 - 0.5 * s]) for s in t])   # SPD(2) data
    >>> curve = manifit.make_smoothing_spline(SPD(2), t, y, lam=1e-3)
    >>> ax = manifit.plot.ellipses(curve, data=y, colorbar=False)
    >>> [len(c.get_offsets()) for c in ax.collections]          # 7 fitted, 4 data
    [7, 4]
    >>> plt.close("all")
    """
    _check_curve(curve)
    M = _base(curve.manifold)
    ps = tuple(M.point_shape)
    name = type(M).__name__.lower()
    _require(curve, ps in ((2, 2), (3, 3)) and ("spd" in name or name == "euclidean"),
             "SPD(2) or SPD(3) (or Euclidean(2, 2) / Euclidean(3, 3), symmetric)", "ellipses")
    if ax is not None and getattr(ax, "name", None) == "3d":
        raise ValueError("`ax` must be a 2-D Axes for manifit.plot.ellipses (SPD(3) is "
                         "drawn by its three coordinate planes); got a 3-D Axes.")
    planes = _PLANES[:1] if ps == (2, 2) else _PLANES
    num = 2 * curve.n_segments + 1 if num is None else int(num)
    lo, hi = curve.domain
    s = np.linspace(lo, hi, num)
    P = curve(s).reshape((num, -1) + ps)[:, 0]
    asym = np.abs(P - np.swapaxes(P, -1, -2)).max(axis=(1, 2))
    bad = asym > 1e-9 * np.abs(P).max(axis=(1, 2))
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"`curve` must have symmetric values for manifit.plot.ellipses; at "
                         f"s = {s[i]:g} |P - P^T| = {asym[i]:.3g}.")
    td, y = _data(curve, data)
    Y = None if y is None else y[:, 0]
    allP = P if Y is None else np.concatenate([P, Y])
    rmax = max(np.sqrt(np.linalg.eigvalsh(allP[:, a][:, :, a]).max()) for a in planes)
    step = (s[-1] - s[0]) / max(num - 1, 1)
    f = 0.5 * size * step / rmax
    rows = len(planes)
    if ax is None:
        # Rows 1.35 ellipse widths apart, in an Axes about w - 2.2 inches wide.
        w = float(np.clip(2.5 + 0.45 * num, 7.0, 12.0))
        pitch = 1.35 * size * (w - 2.2) / (num + 0.2)
        ax = _axes(None, size=(w, rows * pitch + (1.4 if colorbar else 0.75)))
    from matplotlib.collections import EllipseCollection

    cmap = _mpl().colormaps["viridis"]
    colours = cmap(np.linspace(0.0, 1.0, num))
    for r, a in enumerate(planes):
        wd, ht, ang = _axes_of(P[:, a][:, :, a], f)
        ax.add_collection(EllipseCollection(
            wd, ht, ang, units="x", offsets=np.stack([s, np.full(num, -r)], -1),
            offset_transform=ax.transData, facecolors=colours, edgecolors=colours,
            alpha=0.6, linewidths=1.0))
    if Y is not None:
        for r, a in enumerate(planes):
            wd, ht, ang = _axes_of(Y[:, a][:, :, a], f)
            ax.add_collection(EllipseCollection(
                wd, ht, ang, units="x", offsets=np.stack([td, np.full(len(td), -r)], -1),
                offset_transform=ax.transData, facecolors="none", edgecolors=_DATA,
                linestyles="--", linewidths=1.2))
    ax.set(xlim=(s[0] - 0.6 * step, s[-1] + 0.6 * step), ylim=(0.6 - rows, 0.6), xlabel="t")
    if rows > 1:
        ax.set_yticks(-np.arange(rows), ["x-y", "x-z", "y-z"])
        ax.tick_params(axis="y", length=0)
    else:
        ax.set_yticks([])
    for side in ("left", "right", "top"):
        ax.spines[side].set_visible(False)
    _time_bar(ax, s, cmap, colorbar, legend, num, Y is not None)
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
    Every ambient coordinate against time:

    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> import manifit, manifit.plot
    >>> from manifit.manifolds import Sphere
    >>> t = np.arange(5.0)
    >>> y = Sphere(2).projection(np.stack([np.ones(5), t, 0.2 * t ** 2], axis=-1))
    >>> curve = manifit.make_interp_spline(Sphere(2), t, y)
    >>> ax = manifit.plot.components(curve, data=y, num=50)
    >>> len(ax.lines) >= 3                                  # one line per coordinate
    True
    >>> ax = manifit.plot.components(curve, num=50, nu=1)   # the velocity
    >>> plt.close("all")
    """
    _check_curve(curve)
    ax = _axes(ax, size=(7.2, 4.8))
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
        _legend(ax, ncol=2 if m > 9 else 1)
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
    The plot that suits the manifold:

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
