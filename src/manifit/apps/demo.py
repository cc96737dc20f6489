"""``manifit demo``: the paper's examples fitted by every method, as tables and figures.

Everything runs on embedded, seeded data (:mod:`manifit.apps.data`) in a few
seconds.  The figures are drawn with :mod:`manifit.plot` on
:class:`matplotlib.figure.Figure` objects (no pyplot state, Agg rendering).
"""

from __future__ import annotations

import logging
import os
import time
import warnings

import numpy as np

from .data import (circle_example, plane_example, rotation_example, sphere_example,
                    spd_example)
from .._diagnostics import CountingManifold, acceleration_norm, mean_squared_acceleration
from .._api import make_smoothing_spline
from .._warnings import BranchWarning
from ..manifolds import SO, SPD, Euclidean, Sphere

__all__ = []

from .demo_figures import _COLORS, _METHODS, _STYLES, DPI, FIGURES, PAPER_NAMES  # noqa: F401


# ------------------------------------------------------------------------ tables
class Table:
    """Rows of strings printed as aligned text or as a Markdown table."""

    def __init__(self, title, headers, rows, note=None):
        self.title, self.headers, self.note = title, list(headers), note
        self.rows = [[_fmt(v) for v in r] for r in rows]

    def text(self):
        cols = [self.headers] + self.rows
        width = [max(len(r[j]) for r in cols) for j in range(len(self.headers))]
        lines = [self.title]
        for r in cols:
            lines.append("  " + "  ".join(c.ljust(width[0]) if j == 0 else c.rjust(width[j])
                                          for j, c in enumerate(r)))
        if self.note:
            lines.append("  " + self.note)
        return "\n".join(lines)

    def markdown(self, level=3):
        esc = lambda c: c.replace("|", "\\|")  # noqa: E731  (a literal | inside a cell)
        lines = [f"{'#' * level} {self.title}", "",
                 "| " + " | ".join(map(esc, self.headers)) + " |",
                 "|" + "|".join(":--" if j == 0 else "--:" for j in range(len(self.headers))) + "|"]
        lines += ["| " + " | ".join(map(esc, r)) + " |" for r in self.rows]
        if self.note:
            lines += ["", self.note]
        return "\n".join(lines) + "\n"

    def csv(self, path):
        import csv

        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(self.headers)
            w.writerows(self.rows)
        return path


def _fmt(v):
    if isinstance(v, str):
        return v
    if v is None:
        return "-"
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    v = float(v)
    if not np.isfinite(v):
        return str(v)
    if v == 0:
        return "0"
    if abs(v) >= 1e4 or abs(v) < 1e-3:
        return f"{v:.2e}"
    return f"{v:.4g}" if abs(v) < 1 else f"{v:.2f}"


def rel_diff(ours, paper):
    """Relative difference ``(ours - paper) / |paper|`` as a signed percentage string."""
    return f"{100.0 * (ours - paper) / abs(paper):+.2f}%"


# ---------------------------------------------------------------- measurements
def eval_counts(curve, num=200):
    """exp and log evaluations per evaluation time of `curve`, measured by rebuilding
    it on a :class:`manifit.CountingManifold` (identical state) and evaluating it at
    `num` times."""
    CM = CountingManifold(curve.manifold)
    counted = type(curve)._from_state(CM, curve._state())
    counted(np.linspace(*curve.domain, num))
    return CM.counts["exp"] / num, CM.counts["log"] / num


def method_rows(M, t, y, lam, methods, ref=None):
    """Per method: max d(B(t_i), y_i), the paper's acceleration metric, the integral
    of |B''|^2, exp and log per evaluation, and (with `ref`) max |B - ref| (the
    Euclidean norm, :func:`manifit.apps.measures.max_distance`, as the reproduction
    reports it)."""
    from .measures import max_distance

    rows = []
    s = np.linspace(t[0], t[-1], 1001)
    for m in methods:
        c = make_smoothing_spline(M, t, y, lam=lam, method=m)
        err = float(np.max(M.dist(c(t), y)))
        ne, nl = eval_counts(c)
        row = [m, err, float(acceleration_norm(c, 100)), float(mean_squared_acceleration(c, 4001)),
               f"{ne:g} / {nl:g}"]
        if ref is not None:
            row.append(max_distance(c, ref, s))
        rows.append(row)
    return rows


_HEAD = ["method", "max d(B(t_i), y_i)", "paper acc. (Sec. 7.1)", "int |B''|^2",
         "exp / log per eval"]


# ---------------------------------------------------------------------- demo
def _examples():
    """(key, title, manifold, t, y, lam, methods, reference) of every demo table."""
    from scipy.interpolate import make_smoothing_spline as scipy_spline

    ex = []
    t, y = circle_example()
    ex.append(("circle", "Circle S^1, Example 4.5 (lam = 1e-8, i.e. paper λ = 1e8); paper's "
               "acceleration: Bezier 52.2, Blend 66.7, BL-I 56.3, BL-II 34.2, TS 71.9, Opt 17.8",
               Sphere(1), t, y, 1e-8, _METHODS + ("unwrap",), None))
    t, y = sphere_example()
    ex.append(("sphere", "Sphere S^2, seven noisy points (lam = 0.01)", Sphere(2), t, y, 0.01,
               _METHODS, None))
    t, y = plane_example()
    ex.append(("plane", "Plane R^2, Section 7.2 (lam = 0.01, i.e. paper λ = 100); last "
               "column: distance to scipy.interpolate.make_smoothing_spline",
               Euclidean(2), t, y, 0.01, _METHODS, scipy_spline(t, y, lam=0.01)))
    t, y, _ = rotation_example()
    ex.append(("so3", "SO(3), ten noisy attitudes of a tumbling body (lam = 0.3)", SO(3), t, y,
               0.3, _METHODS, None))
    t, y, _ = spd_example()
    ex.append(("spd", "SPD(2), nine noisy diffusion tensors (lam = 0.1)", SPD(2), t, y,
               0.1, _METHODS, None))
    return ex


def matplotlib_available(out=print):
    """True when matplotlib imports; otherwise say that figures are skipped."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        out("matplotlib is not installed: figures skipped (pip install 'manifit[plot]').")
        return False
    return True


def run_demo(out_dir="manifit-demo", out=print, figures=True):
    """Fit the paper's examples, print one table per example, write figures and report.md.

    Parameters
    ----------
    out_dir : str or os.PathLike or None
        Folder for the PNG figures and ``report.md`` (created); ``None`` writes
        nothing.
    out : callable
        Receives the printed lines.
    figures : bool
        Draw the figures (needs matplotlib; skipped with a message without it).

    Returns
    -------
    dict
        ``tables`` (key -> :class:`Table`), ``files`` (paths written) and
        ``seconds``.
    """
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        # The paper's examples go round closed geodesics on purpose (the circle,
        # the tumbling body): the direct-log methods' BranchWarning is the
        # artefact the tables and figures show, so it is reported once below.
        warnings.simplefilter("always", BranchWarning)
        result = _run(out_dir, out, figures)
    branch = sorted({str(w.message).split(":")[0] for w in caught
                     if issubclass(w.category, BranchWarning)})
    for w in caught:
        if not issubclass(w.category, BranchWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    if branch:
        out("note: the direct-log methods lift far data of the circle and rotation examples "
            "on another branch than the chain (the reference-point artefact of Section 7.1); "
            'method="unrolled" carries them along the chain.')
    result["seconds"] = time.perf_counter() - start
    return result


def _run(out_dir, out, figures):
    start = time.perf_counter()
    tables = {}
    for key, title, M, t, y, lam, methods, ref in _examples():
        head = _HEAD + (["max |B(t) - SciPy(t)| (Euclidean norm)"] if ref is not None else [])
        tables[key] = Table(title, head, method_rows(M, t, y, lam, methods, ref))
        out(tables[key].text())
        out("")
    files, fig_lines = [], []
    if out_dir is not None:
        os.makedirs(out_dir, exist_ok=True)
        figures = figures and matplotlib_available(out)
        # matplotlib logs a note whenever an equal-aspect frame plot moves its limits.
        log = logging.getLogger("matplotlib.axes._base")
        level = log.level
        log.setLevel(logging.ERROR)
        try:
            for name, draw, claims, caption in FIGURES if figures else []:
                files.append(draw(os.path.join(out_dir, name)))
                fig_lines.append(f"- `{name}`: {caption(claims())}")
        finally:
            log.setLevel(level)
        md = ["# manifit demo", "",
              "Every method of Gousenbourger, Massart & Absil (2018) on embedded, seeded data. "
              "`lam` is SciPy's smoothing parameter (the paper's λ is 1/lam for unit-spaced "
              "times). Columns: the largest distance between the curve at the data times and "
              "the data (interpolation error for lam → 0, fit error otherwise); the paper's "
              "Section 7.1 acceleration metric (2-norm of the finite-difference accelerations "
              "at the 98 interior points of 100); the integral of |B''|²; exp and log "
              "evaluations per evaluation time, counted with `manifit.CountingManifold`.", ""]
        for tab in tables.values():
            md.append(tab.markdown())
        if fig_lines:
            md += ["## Figures", ""] + fig_lines + [""]
        path = os.path.join(out_dir, "report.md")
        with open(path, "w") as f:
            f.write("\n".join(md))
        files.append(path)
        out(f"Wrote {len(files)} files to {os.path.abspath(out_dir)}{os.sep}:")
        for p in files:
            out(f"  {os.path.basename(p)}")
    seconds = time.perf_counter() - start
    out(f"Done in {seconds:.1f} s.")
    return {"tables": tables, "files": files, "seconds": seconds, "captions": fig_lines}
