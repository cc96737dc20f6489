"""Section 7.1 of the paper: the circle of Example 4.5 and its optimum."""

from __future__ import annotations

import os

import numpy as np

from ..._diagnostics import acceleration_norm, mean_squared_acceleration
from ..._api import make_smoothing_spline
from ...manifolds import Sphere
from ..data import circle_example
from ..demo import PAPER_NAMES, Table, rel_diff
from ._common import PAPER_71, PAPER_OPT_ANGLES, Section

__all__ = []


def section_71(out_dir=None, figures=True):
    """Section 7.1: the circle of Example 4.5 with lam = 1e-8 (paper λ = 1e8)."""
    sec = Section("7.1", "Section 7.1: interpolation as λ → ∞ on the circle (Example 4.5)")
    t, y = circle_example()
    M = Sphere(1)
    rows, acc, integ, err = [], {}, {}, {}
    for m in ("bezier", "blend", "bl1", "bl2", "tangent", "unwrap", "bezier-midpoint"):
        c = make_smoothing_spline(M, t, y, lam=1e-8, method=m)
        acc[m] = float(acceleration_norm(c, 100))
        integ[m] = float(mean_squared_acceleration(c, 4001))
        err[m] = float(np.max(M.dist(c(t), y)))
        p = PAPER_71.get(m)
        rows.append([PAPER_NAMES[m], m, f"{p:g}" if p else "-", acc[m],
                     rel_diff(acc[m], p) if p else "-", integ[m], err[m]])
        if m == "unwrap":
            opt = np.degrees(c.angles)
    sec.numbers.update(acceleration=acc, integral=integ, interpolation_error=err,
                       paper=dict(PAPER_71), opt_angles=opt)
    sec.tables.append(Table(
        "Acceleration on the circle, lam = 1e-8",
        ["paper name", "method", "paper", "ours", "rel. diff.", "int |B''|^2",
         "max d(B(t_i), d_i)"], rows,
        note="'paper' and 'ours': sqrt(sum_k |B''(s_k)|^2) over the 98 interior points of "
             "linspace(0, 4, 100), B'' by the finite differences of Section 7.3 (the paper "
             "calls it the mean squared acceleration; see docs/errata.md). 'int |B''|^2': the "
             "integral, for comparison. Def. 4.1 is not in the paper's list; its 3.14 "
             "interpolation error is Example 4.5's failure (d_2 missed by pi)."))
    shift = np.round((opt[0] - PAPER_OPT_ANGLES[0]) / 360.0) * 360.0
    sec.tables.append(Table(
        "Optimal lift of the data angles (Opt)", ["", *(f"d_{i}" for i in range(5))],
        [["paper (degrees)", *PAPER_OPT_ANGLES], ["ours (degrees)", *(opt - shift)]],
        note="Ours up to a common multiple of 360 degrees."))
    rel = {m: abs(acc[m] - p) / p for m, p in PAPER_71.items()}
    printed = [PAPER_NAMES[m] for m, p in PAPER_71.items() if abs(acc[m] - p) <= 0.05 + 1e-12]
    others = [f"{PAPER_NAMES[m]} ({acc[m]:.2f} against {p:g})" for m, p in PAPER_71.items()
              if abs(acc[m] - p) > 0.05 + 1e-12]
    ok = [m for m in ("bezier", "blend", "bl1", "bl2", "tangent", "unwrap") if err[m] < 1e-6]
    sec.notes.append(
        f"{len(ok)} of the 6 methods of the paper interpolate (largest error "
        f"{max(err[m] for m in ok):.1e} with lam = 1e-8); Def. 4.1 misses d_2 by "
        f"{err['bezier-midpoint']:.2f} rad (Example 4.5). Our acceleration numbers are within "
        f"{100 * max(rel.values()):.2f}% of the paper's; they agree to the printed digit for "
        f"{', '.join(printed)}" + (f", and differ in the last digit for {', '.join(others)}"
                                   if others else "") +
        ". The wind-field half of Section 7.1 (Fig. 12) is in Section 7.4 below.")
    if out_dir is not None:
        sec.files.append(sec.tables[0].csv(os.path.join(out_dir, "7.1_circle.csv")))
        if figures:
            from ..demo_figures import figure_circle

            sec.files.append(figure_circle(os.path.join(out_dir, "7.1_fig11_circle.png")))
    return sec
