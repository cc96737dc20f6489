"""The numbers that the demo and the reproduction both report, defined once."""

from __future__ import annotations

import numpy as np

__all__ = ["max_distance", "path_distance", "max_speed_difference", "plane_claims"]


def max_distance(curve, ref, s):
    """``max_s |B(s) - B*(s)|``, the Euclidean norm of the difference at the same
    times (not its largest component)."""
    d = np.asarray(curve(s)) - np.asarray(ref(s))
    return float(np.max(np.sqrt(np.sum(d.reshape(len(s), -1) ** 2, axis=1))))


def path_distance(curve, ref, s, num=20001):
    """Largest distance from a point ``B(s)`` to the path of `ref` (sampled at
    `num` times): how far apart the two paths are, whatever their speeds."""
    from scipy.spatial import cKDTree

    lo, hi = float(np.min(s)), float(np.max(s))
    r = np.asarray(ref(np.linspace(lo, hi, num)))
    return float(np.max(cKDTree(r.reshape(num, -1)).query(
        np.asarray(curve(s)).reshape(len(s), -1))[0]))


def max_speed_difference(curve, ref, s):
    """``max_s | |B'(s)| - |B*'(s)| |``."""
    def speed(c):
        v = np.asarray(c(s, nu=1) if c is curve else c(s, 1))
        return np.sqrt(np.sum(v.reshape(len(s), -1) ** 2, axis=1))

    return float(np.max(np.abs(speed(curve) - speed(ref))))


def plane_claims(seed=0, lam=0.01, methods=("bezier", "bezier-midpoint", "blend", "bl1", "bl2",
                                            "tangent")):
    """The numbers behind the R^2 figure (Section 7.2, Fig. 13), per method:
    ``same_times`` (:func:`max_distance` to SciPy's spline), ``path`` (:func:`path_distance`
    to SciPy's path), ``speed`` (:func:`max_speed_difference`) and ``half_times`` (the
    distance at t = k/2)."""
    from scipy.interpolate import make_smoothing_spline as scipy_spline

    from .._api import make_smoothing_spline
    from ..manifolds import Euclidean
    from .data import plane_example

    t, y = plane_example(seed)
    ref = scipy_spline(t, y, lam=lam)
    s = np.linspace(t[0], t[-1], 1001)
    half = np.arange(t[0], t[-1] + 1e-9, 0.5)
    out = {}
    for m in methods:
        c = make_smoothing_spline(Euclidean(2), t, y, lam=lam, method=m)
        out[m] = {"same_times": max_distance(c, ref, s), "path": path_distance(c, ref, s),
                  "speed": max_speed_difference(c, ref, s),
                  "half_times": max_distance(c, ref, half)}
    return out
