"""``manifit demo``: the paper's examples fitted by every method, as a table."""

from __future__ import annotations

import numpy as np

from ._diagnostics import acceleration_norm, mean_squared_acceleration
from ._fit import make_smoothing_spline
from .manifolds import Euclidean, Sphere

__all__ = []

_METHODS = ("bezier", "bezier-midpoint", "blend", "bl1", "bl2", "tangent")


def circle_example():
    """Data of Example 4.5 / Figure 5a: angles -120, 179, 0, 181, 120 degrees at t = 0..4."""
    a = np.deg2rad([-120.0, 179.0, 0.0, 181.0, 120.0])
    return np.arange(5.0), np.stack([np.cos(a), np.sin(a)], axis=-1)


def sphere_example(rng=0):
    """Seven points near a wavy path on S^2 (seeded), at t = 0..6."""
    rng = np.random.default_rng(rng)
    t = np.arange(7.0)
    lon = 0.45 * t
    lat = 0.5 * np.sin(0.9 * t)
    x = np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], -1)
    x = x + 0.05 * rng.standard_normal(x.shape)
    return t, x / np.linalg.norm(x, axis=-1, keepdims=True)


def plane_example(rng=0):
    """Section 7.2: six points of R^2 with N(0, 1) coordinates (seeded), at t = 0..5."""
    rng = np.random.default_rng(rng)
    return np.arange(6.0), rng.standard_normal((6, 2))


def _rows(M, t, y, lam, methods):
    rows = []
    for m in methods:
        c = make_smoothing_spline(M, t, y, lam=lam, method=m)
        err = float(np.max(M.dist(c(t), y)))
        rows.append((m, err, float(acceleration_norm(c, 100)),
                     float(mean_squared_acceleration(c, 4001))))
    return rows


def _table(title, rows, extra=None):
    lines = [title, f"  {'method':<16}{'max d(B(t_i), d_i)':>20}{'paper acc.':>12}"
                    f"{'int |B_tt|^2':>14}" + (f"{'max |B - SciPy|':>17}" if extra else "")]
    for i, (m, err, acc, msa) in enumerate(rows):
        line = f"  {m:<16}{err:>20.3e}{acc:>12.3f}{msa:>14.3f}"
        if extra:
            line += f"{extra[i]:>17.2e}"
        lines.append(line)
    return "\n".join(lines)


def run_demo(out=print):
    """Fit the paper's examples and print one table per example."""
    from scipy.interpolate import make_smoothing_spline as scipy_spline

    t, y = circle_example()
    out(_table("Circle S^1, Example 4.5 (lam = 1e-8, i.e. paper lambda = 1e8); paper's "
               "acceleration: Bezier 52.2, Blend 66.7, BL-I 56.3, BL-II 34.2, TS 71.9, Opt 17.8",
               _rows(Sphere(1), t, y, 1e-8, _METHODS + ("unwrap",))))
    out("")
    t, y = sphere_example()
    out(_table("Sphere S^2, seven noisy points (lam = 0.01)",
               _rows(Sphere(2), t, y, 0.01, _METHODS)))
    out("")
    t, y = plane_example()
    rows = _rows(Euclidean(2), t, y, 0.01, _METHODS)
    ref = scipy_spline(t, y, lam=0.01)
    s = np.linspace(t[0], t[-1], 1001)
    extra = [float(np.max(np.abs(make_smoothing_spline(Euclidean(2), t, y, lam=0.01, method=m)(s)
                                 - ref(s)))) for m in _METHODS]
    out(_table("Plane R^2, Section 7.2 (lam = 0.01, i.e. paper lambda = 100)", rows, extra))
