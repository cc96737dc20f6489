"""Helpers shared by the pictures of :mod:`manifit.apps.plot`: the curve and data
checks, samples along a curve, new Axes and their legends, the house colours.

Every figure these functions create uses matplotlib's constrained layout, which
runs at every draw: a title, a legend outside the Axes or a colour bar added later
is given room on the canvas."""

from __future__ import annotations

import numpy as np

__all__ = []

_CURVE = "#1f5fa8"
_DATA = "#d62728"
_CTRL = "#2ca02c"


def _mpl():
    try:
        import matplotlib
    except ImportError:  # pragma: no cover - depends on the installation
        raise ImportError("manifit.plot needs matplotlib: pip install 'manifit[plot]'") from None
    return matplotlib


def _axes(ax, projection=None, size=(6.4, 4.8)):
    """`ax`, or the Axes of a new figure of `size` inches with constrained layout."""
    if ax is not None:
        return ax
    _mpl()
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=size, layout="constrained")
    return fig.add_subplot(projection=projection)


def _room_outside(ax):
    """Whether the figure of `ax` makes room for a legend outside the Axes: it has a
    layout engine (constrained or tight layout, as every figure of these functions)."""
    return ax.figure.get_layout_engine() is not None


def _legend(ax, handles=None, labels=None, own=False, **kw):
    """A legend on the right of `ax`: outside it where the figure's layout engine
    makes room for it, else inside the Axes where it covers least (``loc="best"``).

    A 3-D Axes shrinks to its box aspect inside the room the layout gives it, which
    would carry a legend anchored to it off the canvas: in a figure of its own
    (`own`) the legend is the figure's, outside on the right; else inside the Axes,
    in its upper left corner."""
    args = () if handles is None else (handles, labels)
    if ax.name == "3d":
        if own and _room_outside(ax):
            return ax.figure.legend(*args, loc="outside right center", frameon=False,
                                    fontsize="small", **kw)
        kw.update(loc="upper left")
    elif _room_outside(ax):
        kw.update(loc="center left", bbox_to_anchor=(1.02, 0.5), frameon=False)
    else:
        kw.update(loc="best")
    return ax.legend(*args, fontsize="small", **kw)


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
