"""Rotations and poses as moving body frames: :func:`manifit.plot.frames`."""

from __future__ import annotations

from typing import Any

import numpy as np

from ._plot_base import _axes, _base, _check_curve, _data, _legend, _require, _samples
from ..methods._curve import ManifoldCurve

__all__ = ["frames"]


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


_AXES = ("#d62728", "#2ca02c", "#1f77b4")       # body x, y, z
_FADED = dict(linestyle=(0, (4, 1.5)), alpha=0.6)  # data frames: dashed and faded


def _frame_legend(ax, has_data, path=False, own=False):
    """Legend of the frames: fitted axes solid, data axes dashed (placed by
    :func:`._plot_base._legend`; `own`: `ax` is in a figure of its own)."""
    from matplotlib.legend_handler import HandlerTuple
    from matplotlib.lines import Line2D

    fit = tuple(Line2D([], [], color=c, linewidth=2.0) for c in _AXES)
    handles, labels = [fit], ["fit: body x, y, z axes"]
    if has_data:
        handles.append(tuple(Line2D([], [], color=c, linewidth=1.6, **_FADED) for c in _AXES))
        labels.append("data: x, y, z (dashed)")
    if path:
        handles.append(Line2D([], [], color="0.5", linewidth=1))
        labels.append("path of the fitted origin")
    _legend(ax, handles, labels, own, handlelength=4.0,
            handler_map={tuple: HandlerTuple(ndivide=None, pad=0.4)})


def frames(curve: ManifoldCurve, data: Any = None, ax: Any = None, *, num: int | None = None,
           scale: float | None = None, path: bool = True, legend: bool = True) -> Any:
    """Draw rotations or poses as moving body frames (x red, y green, z blue).

    For ``SO(3)`` (and unit quaternions) the frame at time ``s`` is drawn in a
    2-D Axes with its origin at ``(s, 0)``, its three axes seen from a fixed
    oblique camera (elevation 20, azimuth -60 degrees): the rotation is read off
    the orientation of the arrows; the data frames are drawn in a second row
    under the fitted ones, at their times.  For ``SE(3)`` the frames are drawn in a
    3-D Axes at the poses' translations, with the path of the origin.  Fitted
    axes are solid arrows, data axes dashed and faded lines in the same colours.

    Parameters
    ----------
    curve : ManifoldCurve
        A curve on ``SO(3)``, ``SE(3)`` or the unit quaternions (batch: first curve).
    data : array_like or (t, y), optional
        Data frames, drawn dashed and faded at their times.
    ax : Axes (SO(3), quaternions) or Axes3D (SE(3)), optional
    num : int, optional
        Number of fitted frames, equally spaced in time.  Default: one at every
        data time when `data` is given (fit and datum side by side), else one
        at every knot when there are at most 20, else 12.
    scale : float, optional
        Length of the arrows (default: a fraction of the spacing of the frames).
    path : bool
        For ``SE(3)``, draw the path of the origin.
    legend : bool
        Draw a legend (fit and data, the colours of the axes) on the right of the
        Axes (outside it where the figure's layout engine makes room for it, as in
        the figure drawn when `ax` is omitted).

    Returns
    -------
    Axes or Axes3D

    Examples
    --------
    Rotations as frames of three axes:

    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> import manifit, manifit.plot
    >>> from manifit.manifolds import SO
    >>> from scipy.spatial.transform import Rotation
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> y = Rotation.from_rotvec(np.outer(t, [0.0, 0.0, 1.5])).as_matrix()   # SO(3) data
    >>> curve = manifit.make_smoothing_spline(SO(3), t, y, lam=1e-3)
    >>> ax = manifit.plot.frames(curve, data=y)
    >>> plt.close("all")
    """
    _check_curve(curve)
    M = _base(curve.manifold)
    td, y = _data(curve, data)
    lo, hi = curve.domain
    if num is not None:
        s = np.linspace(lo, hi, int(num))
    elif td is not None:
        s = np.clip(td, *curve.domain)
    elif len(curve.t) <= 20:
        s = np.asarray(curve.t, dtype=float)
    else:
        s = np.linspace(lo, hi, 12)
    num = len(s)
    R, o = _rotations(M, curve(s).reshape((num, -1) + tuple(M.point_shape))[:, 0])
    _require(curve, R is not None, "SO(3), SE(3) or the unit quaternions", "frames")
    if o is None:
        ax = _frames_along_t(ax, s, R, td, y, M, scale)
        if legend:
            _frame_legend(ax, y is not None)
        return ax
    own = ax is None
    ax = _axes(ax, "3d", (7.5, 5.0))
    ext = float(np.ptp(o, axis=0).max()) if num > 1 else 1.0
    scale = 0.6 * (ext if ext > 0 else 1.0) / max(num - 1, 1) if scale is None else float(scale)
    if path:
        _, b = _samples(curve, 400)
        _, oo = _rotations(M, b[:, 0])
        ax.plot(*oo.T, color="0.5", linewidth=1)
    for k in range(num):
        for a in range(3):
            ax.quiver(*o[k], *(scale * R[k][:, a]), color=_AXES[a], linewidth=1.8,
                      arrow_length_ratio=0.2)
    od = np.empty((0, 3))
    if y is not None:
        Rd, od = _rotations(M, y[:, 0])
        for k in range(len(td)):
            for a in range(3):
                ax.plot(*np.stack([od[k], od[k] + scale * Rd[k][:, a]], -1), color=_AXES[a],
                        linewidth=1.4, **_FADED)
    allp = np.concatenate([o, od])
    lo, hi = allp.min(0) - scale, allp.max(0) + scale
    half = 0.5 * (hi - lo).max()
    mid = 0.5 * (hi + lo)
    ax.set(xlim=(mid[0] - half, mid[0] + half), ylim=(mid[1] - half, mid[1] + half),
           zlim=(mid[2] - half, mid[2] + half), xlabel="x", ylabel="y", zlabel="z")
    ax.set_box_aspect((1, 1, 1))
    from matplotlib.ticker import MaxNLocator

    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    if legend:
        _frame_legend(ax, y is not None, path, own)
    return ax


def _screen(elev=20.0, azim=-60.0):
    """Rows: screen x and y directions of a camera at (elev, azim) degrees."""
    e, a = np.radians(elev), np.radians(azim)
    right = np.array([-np.sin(a), np.cos(a), 0.0])
    view = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    up = np.cross(view, right)
    return np.stack([right, up])


def _frames_along_t(ax, s, R, td, y, M, scale):
    """Rotations as frames at (s, 0) in a 2-D Axes, in a fixed oblique view."""
    num = len(s)
    step = float(np.min(np.diff(s))) if num > 1 else 1.0
    scale = 0.42 * step if scale is None else float(scale)
    off = -2.5 * scale if y is not None else 0.0       # the data frames: a row below
    if ax is None:
        # An Axes about 7.4 inches wide, as high as its equal aspect asks.
        aspect = (2.4 * scale - off) / (s[-1] - s[0] + 2.6 * scale)
        ax = _axes(None, size=(10.0, 7.4 * aspect + 0.7))
    V = _screen()
    for row in {0.0, off}:
        ax.axhline(row, color="0.85", linewidth=0.8, zorder=0)
    if y is not None:
        Rd, _ = _rotations(M, y[:, 0])
        for k in range(len(td)):
            ends = scale * (V @ Rd[k])
            for a in range(3):
                ax.plot([td[k], td[k] + ends[0, a]], [off, off + ends[1, a]], color=_AXES[a],
                        linewidth=1.8, zorder=2, **_FADED)
    for k in range(num):
        ends = scale * (V @ R[k])                      # (2, 3): screen coords of the axes
        depth = np.cross(V[0], V[1]) @ R[k]            # towards the viewer: drawn last
        for a in np.argsort(depth):
            ax.annotate("", xy=(s[k] + ends[0, a], ends[1, a]), xytext=(s[k], 0.0),
                        arrowprops=dict(arrowstyle="-|>", color=_AXES[a], lw=2.0,
                                        shrinkA=0, shrinkB=0), zorder=3)
    ax.set_aspect("equal")
    ax.set(xlim=(s[0] - 1.3 * scale, s[-1] + 1.3 * scale),
           ylim=(off - 1.2 * scale, 1.2 * scale), xlabel="t")
    ax.set_yticks([0.0, off] if y is not None else [], ["fit", "data"] if y is not None else [])
    ax.tick_params(axis="y", length=0)
    if num <= 25:
        from matplotlib.ticker import FormatStrFormatter

        ax.set_xticks(s if td is None else td)
        ax.xaxis.set_major_formatter(FormatStrFormatter("%g"))
    for side in ("left", "right", "top"):
        ax.spines[side].set_visible(False)
    return ax
