"""Helpers shared by the pictures of :mod:`manifit.apps.plot`: the curve and data
checks, samples along a curve, new Axes, the house colours."""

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
