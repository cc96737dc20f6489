"""``manifit demo``: the paper's examples fitted by every method, as tables and figures.

Everything runs on embedded, seeded data (:mod:`manifit.apps.data`) in a few
seconds.  The figures are drawn with :mod:`manifit.plot` on
:class:`matplotlib.figure.Figure` objects (no pyplot state, Agg rendering).
"""

from __future__ import annotations

import os
import time

import numpy as np

from .data import (circle_example, plane_example, rotation_example, sphere_example,
                    spd_example)
from .._diagnostics import CountingManifold, acceleration_norm, mean_squared_acceleration
from .._api import make_smoothing_spline
from ..manifolds import SO, Euclidean, Sphere

__all__ = []

_METHODS = ("bezier", "bezier-midpoint", "blend", "bl1", "bl2", "tangent")
#: The paper's names of the methods (Section 7).
PAPER_NAMES = {"bezier": "Bezier (Def. 4.7)", "bezier-midpoint": "Bezier (Def. 4.1)",
               "blend": "Blend", "bl1": "BL-I", "bl2": "BL-II", "tangent": "TS",
               "unwrap": "Opt"}
_COLORS = {"bezier": "C0", "bezier-midpoint": "C7", "blend": "C1", "bl1": "C2", "bl2": "C4",
           "tangent": "C6", "unwrap": "k"}
_STYLES = {"bezier": "-", "bezier-midpoint": ":", "blend": "-", "bl1": "--", "bl2": "-.",
           "tangent": "--", "unwrap": "-"}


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


# ------------------------------------------------------------------- figures
#: Resolution of every saved figure (dots per inch).
DPI = 150


def _figure(w=6.4, h=4.8):
    from matplotlib.figure import Figure

    return Figure(figsize=(w, h), layout="constrained")


def _save(fig, path):
    fig.savefig(path, dpi=DPI)
    return path


def figure_sphere_lams(path, lams=(1e-4, 1e-2, 1.0)):
    """Fig. 3b: composite Bezier fits of the S^2 example for several lam."""
    from . import plot

    t, y = sphere_example()
    fig = _figure(12.0, 4.4)
    for i, lam in enumerate(lams):
        ax = fig.add_subplot(1, len(lams), i + 1, projection="3d")
        c = make_smoothing_spline(Sphere(2), t, y, lam=lam, method="bezier")
        plot.sphere(c, y, ax=ax)
        ax.set_title(f"lam = {lam:g} (paper λ = {1 / lam:g})")
    fig.suptitle("S²: data (red), composite Bézier curve (blue), control points (green)")
    return _save(fig, path)


def blend_halves(curve, s):
    """The two curves L(s), R(s) whose geodesic average is the blended spline (Fig. 11b)."""
    from ._core import _bezier_tangent

    M = curve.manifold
    _, k, tau = curve._locate(s, False)
    L = M.exp(curve._d[k], _bezier_tangent(curve._left, k, tau))
    R = M.exp(curve._d[k + 1], _bezier_tangent(curve._right, k, tau))
    return L, R


def figure_circle(path):
    """Figs. 5 and 11: the circle counterexample with every method, and blend's L, R."""
    from . import plot

    t, y = circle_example()
    M = Sphere(1)
    fig = _figure(12.0, 5.4)
    ax = fig.add_subplot(1, 2, 1)
    for m in _METHODS + ("unwrap",):
        c = make_smoothing_spline(M, t, y, lam=1e-8, method=m)
        plot.circle(c, ax=ax, color=_COLORS[m], linestyle=_STYLES[m], label=PAPER_NAMES[m],
                    linewidth=2.4 if m in ("blend", "unwrap") else 1.5)
    lo, hi = ax.get_ylim()
    lo, hi = lo - 0.06 * (hi - lo), hi + 0.06 * (hi - lo)     # room for the end markers
    ad = np.degrees(np.arctan2(y[:, 1], y[:, 0]))
    for k in range(int(np.floor((lo - 180) / 360)), int(np.ceil((hi + 180) / 360)) + 1):
        a = ad + 360.0 * k
        keep = (a >= lo) & (a <= hi)
        ax.plot(t[keep], a[keep], "o", color="#d62728", mfc="none", markersize=7,
                label="data (every copy ξ_i + 360 k)" if k == 0 else None, zorder=5)
    ax.set_ylim(lo, hi)
    ax.set_title("Example 4.5, lam = 1e-8: angle ξ(t) of every method")
    ax.set(xlabel="t", ylabel="angle (degrees)")
    ax.legend(fontsize="small", ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.13))
    ax = fig.add_subplot(1, 2, 2)
    c = make_smoothing_spline(M, t, y, lam=1e-8, method="blend")
    s = np.linspace(0, 4, 801)
    L, R = blend_halves(c, s)
    for arr, name, st in ((c(s), "B(t) (blend)", "-"), (L, r"L(t), in $T_{d_i}M$", "--"),
                          (R, r"R(t), in $T_{d_{i+1}}M$", ":")):
        ax.plot(s, np.degrees(np.unwrap(np.arctan2(arr[:, 1], arr[:, 0]))), st, label=name,
                linewidth=2)
    a = np.degrees(np.unwrap(np.arctan2(c(s)[:, 1], c(s)[:, 0])))
    ad = np.degrees(np.arctan2(y[:, 1], y[:, 0]))
    ax.plot(t, ad + 360 * np.round((np.interp(t, s, a) - ad) / 360), "o", color="#d62728",
            label="data")
    ax.set(xlabel="t", ylabel="angle (degrees)",
           title="Fig. 11b: blend = geodesic average of L and R")
    ax.legend(fontsize="small")
    return _save(fig, path)


def figure_plane(path):
    """Fig. 13: R^2 curves and speeds of the six methods against SciPy's spline, with
    marks at t = k/2 where every method meets SciPy's spline."""
    from scipy.interpolate import make_smoothing_spline as scipy_spline

    t, y = plane_example()
    lam = 0.01
    ref = scipy_spline(t, y, lam=lam)
    s = np.linspace(t[0], t[-1], 801)
    half = np.arange(t[0], t[-1] + 1e-9, 0.5)
    fig = _figure(9.6, 4.4)
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for m in _METHODS:
        c = make_smoothing_spline(Euclidean(2), t, y, lam=lam, method=m)
        b, v = c(s), c(s, nu=1)
        kw = dict(color=_COLORS[m], linestyle=_STYLES[m], label=PAPER_NAMES[m],
                  linewidth=1.6)
        ax1.plot(b[:, 0], b[:, 1], **kw)
        ax2.plot(s, np.linalg.norm(v, axis=-1), **kw)
        if m in ("bl1", "bl2"):          # the same path at another speed: mark equal times
            q = c(np.arange(t[0], t[-1] + 1e-9, 0.25))
            ax1.plot(q[:, 0], q[:, 1], "|", color=_COLORS[m], markersize=9, mew=1.5)
    r = ref(np.arange(t[0], t[-1] + 1e-9, 0.25))
    ax1.plot(*ref(s).T, color="k", linewidth=4, alpha=0.25, label="SciPy B*", zorder=0)
    ax1.plot(r[:, 0], r[:, 1], "_", color="k", markersize=9, mew=1.5, label="t = k/4 marks")
    ax1.plot(*ref(half).T, "s", color="k", mfc="none", markersize=8, label="t = k/2: all meet")
    ax2.plot(s, np.linalg.norm(ref(s, nu=1), axis=-1), color="k", linewidth=4, alpha=0.25,
             label="SciPy |B*'(t)|", zorder=0)
    for x in half:
        ax2.axvline(x, color="0.85", linewidth=0.8, zorder=-1)
    ax1.plot(*y.T, "o", color="#d62728", label="data")
    ax1.set(title="R², lam = 0.01 (paper λ = 100): curves", xlabel="x", ylabel="y")
    ax1.set_aspect("equal", adjustable="datalim")
    ax2.set(title="speeds |B'(t)| (grey lines: t = k/2)", xlabel="t", ylabel="speed")
    handles, labels = ax1.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=5, fontsize="small")
    return _save(fig, path)


def plane_caption(claims):
    """The caption of the R^2 figure, stating the numbers of
    :func:`manifit.apps.measures.plane_claims`."""
    same = max(claims[m]["same_times"] for m in ("bezier", "blend", "tangent"))
    path = max(claims[m]["path"] for m in ("bl1", "bl2"))
    b1, b2 = claims["bl1"], claims["bl2"]
    half = max(c["half_times"] for c in claims.values())
    return (f"R² (Fig. 13): Bezier, Blend and TS are SciPy's spline (thick grey; within "
            f"{same:.1e} at the same times) and share its speed. BL-I and BL-II follow the "
            f"same path (at most {path:.4f} from SciPy's path) at other speeds (largest speed "
            f"difference {b1['speed']:.2f} for BL-I, {b2['speed']:.2f} for BL-II), so at "
            f"equal times they are up to {b1['same_times']:.3f} and {b2['same_times']:.3f} "
            f"apart (ticks every t = 1/4); every method meets SciPy's spline at "
            f"t = k/2 (squares; within {half:.1e}).")


def figure_frames(path):
    """An SO(3) trajectory (the blended spline of noisy attitudes) as moving body frames."""
    from . import plot

    t, y, _ = rotation_example()
    c = make_smoothing_spline(SO(3), t, y, lam=0.3, method="blend")
    fig = _figure(12.0, 2.8)
    ax = fig.add_subplot()
    plot.frames(c, y, ax=ax)
    ax.set_title("SO(3): blended spline (solid frames) through noisy attitudes (dashed), "
                 "lam = 0.3")
    return _save(fig, path)


def figure_ellipses(path):
    """An SPD(2) series (diffusion-tensor-like) as ellipses, data and fit."""
    from .. import manifolds
    from . import plot

    SPD = getattr(manifolds, "SPD", None)
    t, y, _ = spd_example()
    c = make_smoothing_spline(SPD(2), t, y, lam=0.1, method="blend")
    fig = _figure(12.0, 2.3)
    ax = fig.add_subplot()
    plot.ellipses(c, y, ax=ax, num=17, size=0.95)
    ax.set_title("SPD(2): blended spline (filled, colour = time) and data tensors "
                 "(red dashed), lam = 0.1")
    return _save(fig, path)


# ---------------------------------------------------------------------- demo
def _examples():
    """(key, title, manifold, t, y, lam, methods, reference) of every demo table."""
    from scipy.interpolate import make_smoothing_spline as scipy_spline

    from .. import manifolds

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
    SPD = getattr(manifolds, "SPD", None)
    if SPD is not None:
        t, y, _ = spd_example()
        ex.append(("spd", "SPD(2), nine noisy diffusion tensors (lam = 0.1)", SPD(2), t, y,
                   0.1, _METHODS, None))
    return ex


_FIGURES = [
    ("sphere_lam.png", figure_sphere_lams,
     "S² fits for three values of lam (paper Fig. 3b): small lam passes through the red data, "
     "large lam flattens the curve towards a geodesic; the green control points follow."),
    ("circle_methods.png", figure_circle,
     "Circle counterexample (Figs. 5 and 11): every method but Def. 4.1 ('Bezier (Def. 4.1)', "
     "grey dotted) passes through the data angles; Def. 4.1 misses d_2 by 180°; TS turns back "
     "and forth; Opt winds the other way round with the smallest acceleration. Right: the "
     "blend is the average of two curves L and R that disagree strongly between t = 0 and 1."),
    ("plane_methods.png", figure_plane, None),          # caption: plane_caption
    ("so3_frames.png", figure_frames,
     "SO(3) as moving body frames: at every t = 0..9 the fitted frame (solid arrows) sits on "
     "the noisy data frame (dashed); the gap between them is the smoothing, and the fitted "
     "frames turn steadily from one time to the next."),
    ("spd_ellipses.png", figure_ellipses,
     "SPD(2) as ellipses: the fitted tensors (filled) stretch and turn smoothly and pass near "
     "the noisy data tensors (red dashed)."),
]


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
        have_spd = "spd" in tables
        for name, func, what in _FIGURES if figures else []:
            if name == "spd_ellipses.png" and not have_spd:
                continue
            files.append(func(os.path.join(out_dir, name)))
            if what is None:
                from .measures import plane_claims

                claims = plane_claims()
                what = plane_caption(claims)
            fig_lines.append(f"- `{name}`: {what}")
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
