"""Section 7.2 of the paper: the Euclidean limit against SciPy."""

from __future__ import annotations

import os

import numpy as np

from ..._api import make_smoothing_spline
from ...manifolds import Euclidean
from ..data import plane_example
from ..demo import PAPER_NAMES, Table
from ._common import Section

__all__ = []


def section_72(out_dir=None, figures=True, n_sets=100):
    """Section 7.2: R^2, lam = 0.01 (paper λ = 100), against SciPy's smoothing spline."""
    from scipy.interpolate import make_smoothing_spline as scipy_spline

    from ..measures import max_distance, max_speed_difference

    sec = Section("7.2", "Section 7.2: natural cubic splines in R² (Fig. 13)")
    methods = ("bezier", "bezier-midpoint", "blend", "bl1", "bl2", "tangent")
    lam = 0.01
    worst = {m: 0.0 for m in methods}
    worst_speed = {m: 0.0 for m in methods}
    worst_half = {m: 0.0 for m in methods}
    seed0 = {}
    for seed in range(n_sets):
        t, y = plane_example(seed)
        ref = scipy_spline(t, y, lam=lam)
        s = np.linspace(t[0], t[-1], 1001)
        half = np.arange(0.0, 5.01, 0.5)
        for m in methods:
            c = make_smoothing_spline(Euclidean(2), t, y, lam=lam, method=m)
            d = max_distance(c, ref, s)
            sp = max_speed_difference(c, ref, s)
            hd = max_distance(c, ref, half)
            worst[m], worst_speed[m] = max(worst[m], d), max(worst_speed[m], sp)
            worst_half[m] = max(worst_half[m], hd)
            if seed == 0:
                seed0[m] = d
    claim = {"bezier": True, "bezier-midpoint": True, "blend": True, "bl1": False,
             "bl2": False, "tangent": True}
    rows = []
    for m in methods:
        ours = worst[m] < 1e-10
        rows.append([PAPER_NAMES[m], m, "yes" if claim[m] else "no", seed0[m], worst[m],
                     worst_speed[m], worst_half[m],
                     "agrees" if ours == claim[m] else "DISAGREES"])
    sec.numbers.update(max_distance=worst, max_distance_seed0=seed0, max_speed=worst_speed,
                       max_distance_half=worst_half)
    sec.tables.append(Table(
        f"Distance to scipy.interpolate.make_smoothing_spline (lam = {lam}, {n_sets} data sets)",
        ["paper name", "method", "paper: is B*", "max |B - B*| (seed 0)",
         "max |B - B*| (all)", "max ||B'| - |B*'||", "max |B - B*| at t = k/2", "verdict"],
        rows,
        note="Data: six points of R² with N(0, 1) coordinates at t = 0..5 "
             "(np.random.default_rng(seed), seeds 0..{}); distances on 1001 points. "
             "'is B*' is counted as reproduced when the distance is below 1e-10.".format(
                 n_sets - 1)))
    sec.notes.append(
        "Blend, TS and both Bézier curves are SciPy's natural smoothing spline to rounding "
        "(Theorem 5.7, Proposition 4.2); BL-I and BL-II are not (Remark 6.17), with visibly "
        "different speeds. The paper's remark that all methods coincide at t = k/2 holds: "
        "see the last distance column.")
    if out_dir is not None:
        sec.files.append(sec.tables[0].csv(os.path.join(out_dir, "7.2_plane.csv")))
        if figures:
            from ..demo_figures import figure_plane

            sec.files.append(figure_plane(os.path.join(out_dir, "7.2_fig13_plane.png")))
    return sec
