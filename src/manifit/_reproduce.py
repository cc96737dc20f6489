r"""``manifit reproduce``: the paper's Section 7 and Tables 1-3, regenerated from the code.

Each section is a function returning a :class:`Section` (tables, figures,
CSV files, notes and the raw numbers); :func:`run_reproduce` runs the chosen
ones and writes ``report.md`` with every paper number beside ours and the
relative difference.  Conventions (see ``ERRATA.md`` of the project):

* ``lam`` is SciPy's smoothing parameter; the paper's λ with unit-spaced times
  is ``1 / lam`` (λ = 1e8 is ``lam = 1e-8``, λ = 100 is ``lam = 0.01``).
* "Bézier" in Section 7 and Table 2 is Definition 4.7 (``method="bezier"``);
  Definition 4.1 is ``method="bezier-midpoint"``.
* The "mean squared accelerations" of Section 7.1 are
  :func:`manifit.acceleration_norm` with 100 points.
* Section 7.3 averages :math:`\|\ddot B(t)\|` (a norm) over data sets drawn as
  described in :func:`manifit._data.geodesic_datasets`.
"""

from __future__ import annotations

import os
import sys
import time
import warnings

import numpy as np

from ._data import circle_example, geodesic_datasets, plane_example, wind_field_factors
from ._demo import (PAPER_NAMES, Table, _COLORS, _STYLES, eval_counts, matplotlib_available,
                    rel_diff)
from ._diagnostics import (CountingManifold, acceleration_norm,
                           finite_difference_acceleration, mean_squared_acceleration,
                           objective)
from ._api import make_interp_spline, make_smoothing_spline
from ._warnings import CutLocusWarning
from .manifolds import SO, Euclidean, Sphere

__all__ = []

SECTIONS = ("7.1", "7.2", "7.3", "7.4", "tables", "8")

#: Section 7.1 of the paper: "mean squared accelerations" on the circle.
PAPER_71 = {"bezier": 52.2, "blend": 66.7, "bl1": 56.3, "bl2": 34.2, "tangent": 71.9,
            "unwrap": 17.8}
#: The optimal lift of Section 7.1 (degrees).
PAPER_OPT_ANGLES = (-120.0, 179.0, 360.0, 541.0, 840.0)
#: Table 2: exp and log per evaluation time.
PAPER_TABLE2 = {"bezier": (10, 6), "blend": (3, 1), "bl1": (8, 4), "bl2": (5, 3),
                "tangent": (1, 0)}
#: Table 3: stored tangent vectors as a function of n (n + 1 data points).
PAPER_TABLE3 = {"bezier": lambda n: 2 * (n + 1), "blend": lambda n: 6 * (n - 1) + 8,
                "bl1": lambda n: 2 * (n + 1), "bl2": lambda n: 2 * (n + 1),
                "tangent": lambda n: 2 * (n + 1)}
_TABLE1_METHODS = ("bezier-midpoint", "bezier", "blend", "bl1", "bl2", "tangent")
#: Table 1 as the text states it (the printed table's columns are misaligned):
#: (i) interpolation, (ii) C^1, (iii) natural spline in R^m, (iv) only exp/log,
#: (v) O(n) tangent vectors, (vi) O(1) exp/log per evaluation.
PAPER_TABLE1 = {
    "bezier-midpoint": (False, True, True, True, True, True),
    "bezier": (True, False, True, True, True, True),
    "blend": (True, True, True, True, True, True),
    "bl1": (True, True, False, True, True, True),
    "bl2": (True, True, False, True, True, True),
    "tangent": (True, True, True, True, True, True),
}
_FIVE = ("bezier", "blend", "bl1", "bl2", "tangent")


class Section:
    """The result of one section: tables, notes (Markdown), files and numbers."""

    def __init__(self, key, title):
        self.key, self.title = key, title
        self.tables, self.notes, self.files, self.numbers = [], [], [], {}

    def markdown(self):
        md = [f"## {self.title}", ""]
        for n in self.notes:
            md += [n, ""]
        for t in self.tables:
            md.append(t.markdown(level=3))
        if self.files:
            md += ["Files: " + ", ".join(f"`{os.path.basename(f)}`" for f in self.files), ""]
        return "\n".join(md)

    def text(self):
        parts = [f"== {self.title} =="]
        parts += [t.text() for t in self.tables]
        return "\n\n".join(parts)


class _Progress:
    """tqdm when installed, else a counter on stderr."""

    def __init__(self, total, desc, enabled=True):
        self.total, self.desc, self.n, self.enabled = total, desc, 0, enabled
        self.bar = None
        if enabled:
            try:
                from tqdm import tqdm

                self.bar = tqdm(total=total, desc=desc, leave=False)
            except ImportError:
                self._write()

    def _write(self):
        sys.stderr.write(f"\r{self.desc}: {self.n}/{self.total}")
        sys.stderr.flush()

    def update(self, k=1):
        self.n += k
        if self.bar is not None:
            self.bar.update(k)
        elif self.enabled:
            self._write()

    def close(self):
        if self.bar is not None:
            self.bar.close()
        elif self.enabled:
            sys.stderr.write("\r" + " " * (len(self.desc) + 24) + "\r")
            sys.stderr.flush()


def _figure(w, h):
    from matplotlib.figure import Figure

    return Figure(figsize=(w, h), layout="constrained")


def _save(fig, path):
    fig.savefig(path, dpi=110)
    return path


# ------------------------------------------------------------------ 7.1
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
             "calls it the mean squared acceleration; see ERRATA.md). 'int |B''|^2': the "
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
            from ._demo import figure_circle

            sec.files.append(figure_circle(os.path.join(out_dir, "7.1_fig11_circle.png")))
    return sec


# ------------------------------------------------------------------ 7.2
def section_72(out_dir=None, figures=True, n_sets=100):
    """Section 7.2: R^2, lam = 0.01 (paper λ = 100), against SciPy's smoothing spline."""
    from scipy.interpolate import make_smoothing_spline as scipy_spline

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
        r, rs, rh = ref(s), np.linalg.norm(ref(s, nu=1), axis=-1), ref(half)
        for m in methods:
            c = make_smoothing_spline(Euclidean(2), t, y, lam=lam, method=m)
            d = float(np.max(np.linalg.norm(c(s) - r, axis=-1)))
            sp = float(np.max(np.abs(np.linalg.norm(c(s, nu=1), axis=-1) - rs)))
            hd = float(np.max(np.linalg.norm(c(half) - rh, axis=-1)))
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
            from ._demo import figure_plane

            sec.files.append(figure_plane(os.path.join(out_dir, "7.2_fig13_plane.png")))
    return sec


# ------------------------------------------------------------------ 7.3
def _mean_acceleration(M, y, method, lam, num, chunk, progress):
    """E||B''(t)|| over the data sets (axis 1 of y), by chunks; and #cut-locus warnings."""
    t = np.arange(y.shape[0], dtype=float)
    total, nwarn, count = None, 0, 0
    for a in range(0, y.shape[1], chunk):
        with warnings.catch_warnings(record=True) as rec:
            warnings.simplefilter("always", CutLocusWarning)
            c = make_smoothing_spline(M, t, y[:, a:a + chunk], lam=lam, method=method)
        nwarn += sum(issubclass(w.category, CutLocusWarning) for w in rec)
        s, acc = finite_difference_acceleration(c, num)
        nrm = M.norm(c(s), acc)                           # (num - 2, chunk)
        part = nrm.sum(axis=1)
        total = part if total is None else total + part
        count += nrm.shape[1]
        progress.update()
    return s, total / count, nwarn


def _claims_73(curves, manifolds, lengths):
    """The measured verdict on the paper's Section 7.3 claims, in words."""
    avg = {k: float(v.mean()) for k, v in curves.items()}
    ratio = {(mn, L): avg[(mn, L, "tangent")] / avg[(mn, L, "blend")]
             for mn, _ in manifolds for L in lengths}
    bl = [avg[(mn, L, m)] / avg[(mn, L, "blend")] for mn, _ in manifolds for L in lengths
          for m in ("bl1", "bl2")]
    bez = [abs(avg[(mn, L, "bezier")] / avg[(mn, L, "blend")] - 1) for mn, _ in manifolds
           for L in lengths]
    name = {"S2": "S²", "SO3": "SO(3)"}
    ts_text = "; ".join(f"{name[mn]}: " + ", ".join(f"L = {L:g}: {ratio[(mn, L)]:.3f}"
                                                     for L in lengths) for mn, _ in manifolds)
    wins = [f"{name[mn]} L = {L:g}" for (mn, L), r in ratio.items() if r > 1.01]
    loses = [f"{name[mn]} L = {L:g}" for (mn, L), r in ratio.items() if r < 1.0]
    text = (f"What we measure: BL-I and BL-II have larger mean accelerations than Blend in "
            f"every case ({min(bl):.2f} to {max(bl):.2f} times Blend's; they peak at the "
            f"knots), and Bézier (Def. 4.7) is within {100 * max(bez):.1f}% of Blend. TS / Blend "
            f"(time-averaged E||B''||): {ts_text}. ")
    if wins:
        text += ("TS is above Blend by more than 1% only for " + ", ".join(wins) +
                 ", i.e. for long geodesics, where one tangent space distorts the data; ")
    else:
        text += "TS is never above Blend by more than 1%; "
    if loses:
        text += "it is (slightly) below Blend for " + ", ".join(loses) + ". "
    much = [f"{name[mn]} L = {L:g}" for mn, _ in manifolds for L in lengths
            if avg[(mn, L, "tangent")] > 1.05 * max(avg[(mn, L, m)] for m in _FIVE
                                                    if m != "tangent")]
    text += ("So the paper's caption ('Blend outperforms BL-I, BL-II and TS') holds against "
             "BL-I and BL-II everywhere but against TS only for " +
             (", ".join(wins) if wins else "none of the lengths tried") +
             "; its text ('TS considerably larger than the four other methods', counted as "
             "more than 5% above each) holds for " + (", ".join(much) if much else "none") +
             " of the cases measured, since BL-I and BL-II are above TS (see ERRATA.md: the "
             "paper does not say how its geodesics were drawn, and the verdict depends on "
             "their length).")
    return text


def section_73(out_dir=None, figures=True, n_sets=1000, lengths=(1.0, 2.0, 4.0), num=1000,
               progress=True, seed=0):
    """Section 7.3 / Fig. 14: mean acceleration on S^2 and SO(3), lam = 0.01 (λ = 100)."""
    sec = Section("7.3", "Section 7.3: mean acceleration of the curves (Fig. 14)")
    lam = 0.01
    manifolds = (("S2", Sphere(2)), ("SO3", SO(3)))
    chunk = min(250, n_sets)
    nchunks = -(-n_sets // chunk)
    bar = _Progress(len(manifolds) * len(lengths) * len(_FIVE) * nchunks,
                    "7.3 mean acceleration", progress)
    curves, rows, claims = {}, [], []
    try:
        for i, (mname, M) in enumerate(manifolds):
            for j, L in enumerate(lengths):
                y = geodesic_datasets(M, n_sets, L, rng=np.random.default_rng([seed, i, j]))
                res, warn = {}, 0
                for m in _FIVE:
                    s, mean, nw = _mean_acceleration(M, y, m, lam, num, chunk, bar)
                    res[m], warn = mean, warn + nw
                    curves[(mname, L, m)] = mean
                avg = {m: float(res[m].mean()) for m in _FIVE}
                for m in _FIVE:
                    rows.append([mname, f"{L:g}", PAPER_NAMES[m], f"{avg[m]:.4f}",
                                 f"{float(res[m].max()):.4f}", f"{avg[m] / avg['blend']:.4f}"])
                others = [avg[m] for m in _FIVE if m != "tangent"]
                ts_larger = avg["tangent"] > 1.05 * max(others)
                blend_best = all(avg["blend"] < avg[m] for m in ("bl1", "bl2", "tangent"))
                ts_vs = f"{100 * (avg['tangent'] / avg['blend'] - 1):+.1f}%"
                claims.append([mname, f"{L:g}", ts_vs,
                               "holds" if ts_larger else "does not hold",
                               "holds" if blend_best else "does not hold",
                               "holds" if avg["blend"] < min(avg["bl1"], avg["bl2"]) else
                               "does not hold", warn])
    finally:
        bar.close()
    sec.numbers.update(mean_acceleration={k: float(v.mean()) for k, v in curves.items()},
                       n_sets=n_sets, lengths=tuple(lengths))
    sec.tables.append(Table(
        f"Time average of E||B''(t)|| ({n_sets} data sets per row, lam = {lam})",
        ["manifold", "geodesic length L", "method", "mean over t", "max over t",
         "ratio to Blend"], rows))
    sec.tables.append(Table(
        "The paper's claims against the measurement",
        ["manifold", "L", "TS vs Blend", "text: 'TS considerably larger than the four others'",
         "caption: 'Blend outperforms BL-I, BL-II and TS'", "Blend below BL-I and BL-II",
         "cut-locus warnings"], claims,
        note="'considerably larger' is counted as holding when TS exceeds every other method "
             "by more than 5%."))
    sec.notes.append(
        "Data (the paper does not say how it drew its geodesics): for each data set a base "
        "point uniform on the manifold, a Gaussian tangent direction rescaled to geodesic "
        "length L, six points at s = p/5 on that geodesic, each moved by exp of a Gaussian "
        "tangent vector with N(0, 0.1²) coordinates in an orthonormal basis "
        "(`manifit._data.geodesic_datasets`, seed `np.random.default_rng([{}, manifold, "
        "length index])`). On SO(3) lengths use the Frobenius metric (sqrt 2 times the "
        "rotation angle). Curves fitted on t = 0..5 with lam = 0.01 (paper λ = 100); "
        "||B''|| by the second-order finite differences of Section 7.3 on 1000 equispaced "
        "times, averaged over the data sets.".format(seed))
    sec.notes.append(_claims_73(curves, manifolds, lengths))
    if out_dir is not None:
        import csv

        path = os.path.join(out_dir, "7.3_mean_acceleration.csv")
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            keys = list(curves)
            w.writerow(["t"] + [f"{a}_L{b:g}_{c}" for a, b, c in keys])
            for k in range(len(s)):
                w.writerow([repr(float(s[k]))] + [repr(float(curves[key][k])) for key in keys])
        sec.files += [path, sec.tables[0].csv(os.path.join(out_dir, "7.3_summary.csv"))]
        if figures:
            fig = _figure(4.0 * len(lengths), 7.0)
            for i, (mname, _) in enumerate(manifolds):
                for j, L in enumerate(lengths):
                    ax = fig.add_subplot(2, len(lengths), i * len(lengths) + j + 1)
                    for m in _FIVE:
                        ax.plot(s, curves[(mname, L, m)], color=_COLORS[m],
                                linestyle=_STYLES[m], label=PAPER_NAMES[m],
                                linewidth=2.2 if m in ("blend", "tangent") else 1.3)
                    ax.set_yscale("log")
                    ax.set(title=f"{'S²' if mname == 'S2' else 'SO(3)'}, L = {L:g}",
                           xlabel="t", ylabel="E ||B''(t)||" if j == 0 else None)
                    if i == 0 and j == 0:
                        ax.legend(fontsize="small")
            fig.suptitle(f"Fig. 14: mean acceleration over {n_sets} random data sets, "
                         f"lam = {lam} (paper λ = 100)")
            sec.files.append(_save(fig, os.path.join(out_dir, "7.3_fig14_acceleration.png")))
    return sec


# ------------------------------------------------------------------ 7.4
def _psd_sq_diff(Y, Z):
    """||Y Y^T - Z Z^T||_F^2 for factors (..., p, q), without forming p x p matrices
    and without cancellation: with W = Z Q (Q the orthogonal Procrustes factor, so
    W W^T = Z Z^T), D = Y - W and S = Y + W,
    Y Y^T - W W^T = (D S^T + S D^T) / 2, whose squared norm is
    (tr(D^T D S^T S) + tr((S^T D)^2)) / 2."""
    mT = lambda a: np.swapaxes(a, -1, -2)  # noqa: E731
    u, _, vt = np.linalg.svd(mT(Z) @ Y)
    W = Z @ (u @ vt)
    D, S = Y - W, Y + W
    StD = mT(S) @ D
    return 0.5 * (np.sum((mT(D) @ D) * (mT(S) @ S), axis=(-2, -1))
                  + np.sum(StD * mT(StD), axis=(-2, -1)))


def _psd_sq_norm(Y):
    G = np.swapaxes(Y, -1, -2) @ Y
    return np.sum(G * G, axis=(-2, -1))


def _mse_db(C, B):
    num = float(np.sum(_psd_sq_diff(C, B)))
    den = float(np.sum(_psd_sq_norm(C)))
    return 10.0 * np.log10(max(num / den, 1e-300))


def _noisy_factor(Y, sigma, rng, rank):
    """Rank-`rank` PSD factor nearest to ``Y Y^T + sigma (N + N^T)/sqrt 2``, and the
    squared Frobenius norm of the noise before the projection."""
    p = Y.shape[0]
    N = rng.standard_normal((p, p))
    E = (sigma / np.sqrt(2.0)) * (N + N.T)
    S = Y @ Y.T + E
    if p <= 600:
        w, U = np.linalg.eigh(S)
        w, U = w[-rank:], U[:, -rank:]
    else:
        from scipy.sparse.linalg import eigsh

        w, U = eigsh(S, k=rank, which="LA", v0=np.ones(p))
    return U * np.sqrt(np.maximum(w, 0.0)), float(np.sum(E * E))


def _claims_74(mse, lams):
    """The measured verdict on the paper's Fig. 15 claims, in words."""
    tr_c = {m: mse[("clean", m)][0] for m in _FIVE}
    va_c = {m: mse[("clean", m)][1] for m in _FIVE}
    va_n = {m: mse[("noisy", m)][1] for m in _FIVE}
    tr_n = {m: mse[("noisy", m)][0] for m in _FIVE}
    falls = all(np.all(np.diff(v) <= 1e-6) for v in tr_c.values())
    best = {m: lams[int(np.argmin(v))] for m, v in va_n.items()}
    best_db = {m: float(v.min()) for m, v in va_n.items()}
    order = sorted(_FIVE, key=lambda m: best_db[m])
    level = float(np.mean([v[-1] for v in tr_n.values()]))
    gain = {m: float(v[-1] - v.min()) for m, v in va_n.items()}
    return (
        "Fig. 15 claims against the stand-in: (a) without noise the training error "
        + ("falls monotonically" if falls else "does not fall monotonically")
        + f" as λ grows (to {min(v[-1] for v in tr_c.values()):.0f} dB: interpolation) and the "
        f"validation error levels off at {min(v[-1] for v in va_c.values()):.1f} to "
        f"{max(v[-1] for v in va_c.values()):.1f} dB (the left-out data cannot be recovered "
        f"exactly); (b) with noise the training error levels off at {level:.1f} dB (the noise "
        "left after the rank projection) and the validation error is smallest at λ = "
        + ", ".join(f"{best[m]:g} ({PAPER_NAMES[m]})" for m in _FIVE)
        + f" (paper: λ ≈ 100), {min(gain.values()):.1f} to {max(gain.values()):.1f} dB below "
        "its value at the largest λ; (c) ranking by best validation error: "
        + " < ".join(f"{PAPER_NAMES[m]} ({best_db[m]:.1f} dB)" for m in order)
        + " (paper: all similar, BL-I and TS slightly less accurate).")


def section_74(out_dir=None, figures=True, quick=False, progress=True, seed=0,
               manifold_cls=None):
    """Section 7.4 (and Figs. 4, 12, 15): the synthetic wind field on FixedRankPSD."""
    from . import manifolds

    sec = Section("7.4", "Section 7.4 and Figs. 4, 12, 15: wind-field covariances (synthetic "
                         "stand-in)")
    cls = manifold_cls or getattr(manifolds, "FixedRankPSD", None)
    if cls is None:
        sec.notes.append(
            "**Skipped**: this installation's `manifit.manifolds` has no `FixedRankPSD` (the "
            "manifold S₊(p, q) of the paper's Section 4.3), so the wind-field example cannot "
            "run. It runs as soon as that manifold is available.")
        sec.numbers["skipped"] = True
        return sec
    grid, rank = ((12, 10), 20) if quick else ((42, 36), 20)
    p = 2 * grid[0] * grid[1]
    theta, G = wind_field_factors(33, grid, rank, rng=seed)
    M = cls(p, rank)
    train = np.arange(0, 31, 3)                        # theta_1, theta_4, ..., theta_31
    valid = np.setdiff1d(np.arange(31), train)         # the 20 others inside [theta_1, theta_31]
    sigma = 0.05
    # One common scale so that the noise 0.05 N is -9 dB on the training set, as in the paper.
    target = len(train) * sigma ** 2 * (p * p + p) / 10 ** -0.9
    G = G * (target / float(np.sum(_psd_sq_norm(G[train])))) ** 0.25
    sec.notes.append(
        f"Data: `manifit._data.wind_field_factors` (seed {seed}): a divergence-free Gaussian "
        f"random wind field on a {grid[0]} x {grid[1]} grid (p = {p} values: u then v at every "
        f"grid point) made of {rank} Fourier modes whose wave vectors rotate with the "
        "prevailing wind θ_i = (i-1)π/64, i = 1..33, with a turbulent amplitude spectrum; its "
        f"covariance C(θ) = G Gᵀ has rank {rank}. The original data of [13] are not public. "
        "The factors are scaled by one common constant so that the paper's noise 0.05 N "
        "amounts to -9 dB on the training set, as the paper reports." +
        (" (--quick: a smaller grid than the paper's 3024 values.)" if quick else ""))
    sv = np.linalg.svd(G, compute_uv=False)
    radius = np.asarray(M.injectivity_radius(G))

    # Figs. 4 and 12: interpolation of C_1, C_3, ..., C_33 with lam = 1e-8.
    odd = np.arange(0, 33, 2)
    t = np.arange(len(odd), dtype=float)
    methods = ("bezier-midpoint",) + _FIVE
    errs, margin = {}, None
    nsteps = len(methods) + 2 * len(_FIVE) * (6 if quick else 11)
    bar = _Progress(nsteps, "7.4 wind field", progress)
    try:
        for m in methods:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", CutLocusWarning)
                c = make_smoothing_spline(M, t, G[odd], lam=1e-8, method=m)
            b = c(t)
            errs[m] = np.sqrt(_psd_sq_diff(G[odd], b) / _psd_sq_norm(G[odd]))
            if m == "bezier-midpoint":
                tv, ref = c.tangent_vectors, c.reference_index
                nrm = np.asarray(M.norm(G[odd][ref], tv))
                margin = np.array([nrm[ref == i].max() for i in range(len(odd))]) / (
                    radius[odd] / 2)
            bar.update()
        failed = errs["bezier-midpoint"] > 1e3 * np.median(
            np.concatenate([errs[m] for m in _FIVE])) + 1e-6
        rows = []
        for k, i in enumerate(odd):
            rows.append([f"C_{i + 1}", float(sv[i, -1]), float(margin[k])] +
                        [float(errs[m][k]) for m in methods])
        sec.tables.append(Table(
            "Figs. 4 and 12: relative interpolation error ||C_i - B(θ_i)||_F / ||C_i||_F, "
            "lam = 1e-8",
            ["point", "inj. radius σ_min(Y_i)", "max ||x̃_i|| / (r_i/2)"] +
            [PAPER_NAMES[m] for m in methods], rows,
            note="Theorem 4.3 guarantees interpolation for Def. 4.1 when ||x̃_i|| < r/2 "
                 "(column 3 < 1); r_i = M.injectivity_radius(d_i) = σ_min of the factor."))
        if failed.any():
            sec.notes.append(
                "Def. 4.1 fails to interpolate at " + ", ".join(
                    f"C_{odd[k] + 1}" for k in np.flatnonzero(failed)) +
                " (error several orders of magnitude above the others), as in the paper's "
                "Fig. 4 (C_13 there).")
        else:
            sec.notes.append(
                "Def. 4.1's interpolation failure is **not triggered** by this stand-in: every "
                "method, Def. 4.1 included, interpolates C_1, C_3, ..., C_33 to about "
                f"{max(float(e.max()) for e in errs.values()):.1e}. The sufficient condition of "
                "Theorem 4.3 is nevertheless violated by a factor "
                f"{float(margin.min()):.0f}-{float(margin.max()):.0f} (column 3): the data are "
                "close to the boundary of S₊(p, q) (σ_min ≈ "
                f"{float(sv[odd, -1].min()):.1e}), but the condition is far from necessary. "
                "The paper's failure at C_13 depends on its data, which we cannot reproduce.")
        sec.numbers.update(interp_error={m: float(e.max()) for m, e in errs.items()},
                           failed=bool(failed.any()), margin=(float(margin.min()),
                                                              float(margin.max())))

        # Fig. 15: training / validation MSE (dB) against lambda.
        lams_paper = np.logspace(-2, 8, 6 if quick else 11)
        rng = np.random.default_rng([seed, 74])
        noisy, noise_sq = [], 0.0
        for i in train:
            z, e = _noisy_factor(G[i], sigma, rng, rank)
            noisy.append(z)
            noise_sq += e
        noisy = np.array(noisy)
        raw_db = 10 * np.log10(noise_sq / float(np.sum(_psd_sq_norm(G[train]))))
        proj_db = _mse_db(G[train], noisy)
        tt = np.arange(len(train), dtype=float)
        tv_ = valid / 3.0
        mse = {}
        for noise, data in (("clean", G[train]), ("noisy", noisy)):
            for m in _FIVE:
                tr, va = [], []
                for lp in lams_paper:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore", CutLocusWarning)
                        c = make_smoothing_spline(M, tt, data, lam=1.0 / lp, method=m)
                    tr.append(_mse_db(G[train], c(tt)))
                    va.append(_mse_db(G[valid], c(tv_)))
                mse[(noise, m)] = (np.array(tr), np.array(va))
                bar.update()
    finally:
        bar.close()
    rows = []
    for noise in ("clean", "noisy"):
        for m in _FIVE:
            tr, va = mse[(noise, m)]
            k = int(np.argmin(va))
            rows.append([noise, PAPER_NAMES[m], tr[0], tr[-1], va[0], va[-1], float(va[k]),
                         f"{lams_paper[k]:g}"])
    sec.tables.append(Table(
        "Fig. 15: MSE (dB) on the training and validation sets against the paper's λ "
        f"(lam = 1/λ), λ from {lams_paper[0]:g} to {lams_paper[-1]:g}",
        ["data", "method", "train, smallest λ", "train, largest λ", "valid., smallest λ",
         "valid., largest λ", "best valid.", "best λ"], rows,
        note=f"Training set: θ_1, θ_4, ..., θ_31 (11 points, fitted at t = 0..10); validation: "
             f"the 20 other angles inside [θ_1, θ_31]. Noise: C + 0.05 (N + Nᵀ)/√2 with "
             f"N_lm ~ N(0, 1) (symmetrised to stay in the PSD cone), then the nearest rank-{rank} "
             f"PSD matrix; the noise is {raw_db:.1f} dB before that projection (paper: about "
             f"-9 dB) and {proj_db:.1f} dB after it."))
    sec.notes.append(_claims_74(mse, lams_paper))
    sec.numbers.update(mse={f"{k[0]}:{k[1]}": (v[0].tolist(), v[1].tolist())
                            for k, v in mse.items()},
                       lams_paper=lams_paper.tolist(), noise_db=(raw_db, proj_db))
    if out_dir is not None:
        import csv

        path = os.path.join(out_dir, "7.4_mse.csv")
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["data", "method", "paper_lambda", "train_mse_db", "valid_mse_db"])
            for (noise, m), (tr, va) in mse.items():
                for k, lp in enumerate(lams_paper):
                    w.writerow([noise, m, repr(float(lp)), repr(float(tr[k])),
                                repr(float(va[k]))])
        sec.files += [path, sec.tables[0].csv(os.path.join(out_dir, "7.4_interpolation.csv"))]
        if figures:
            fig = _figure(12.0, 4.2)
            ax = fig.add_subplot(1, 3, 1)
            for m in methods:
                ax.semilogy(odd + 1, np.maximum(errs[m], 1e-17), marker="o", color=_COLORS[m],
                            linestyle=_STYLES[m], label=PAPER_NAMES[m], markersize=3)
            ax.set(xlabel="data point i (C_i)", ylabel="relative interpolation error",
                   title="Figs. 4/12: lam = 1e-8")
            ax.legend(fontsize="x-small")
            for k, noise in enumerate(("clean", "noisy")):
                ax = fig.add_subplot(1, 3, 2 + k)
                for m in _FIVE:
                    tr, va = mse[(noise, m)]
                    ax.semilogx(lams_paper, tr, color=_COLORS[m], linestyle="-",
                                label=f"{PAPER_NAMES[m]} train")
                    ax.semilogx(lams_paper, va, color=_COLORS[m], linestyle="--",
                                label=f"{PAPER_NAMES[m]} valid.")
                ax.set(xlabel="paper's λ (= 1/lam)", ylabel="MSE (dB)",
                       title=f"Fig. 15{'ab'[k]}: {'without' if k == 0 else 'with'} noise")
                if k == 0:
                    ax.legend(fontsize="xx-small", ncol=2)
            sec.files.append(_save(fig, os.path.join(out_dir, "7.4_fig4_12_15_wind.png")))
    return sec


# ------------------------------------------------------------------ tables
class _OnlyExpLog:
    """A manifold given as nothing but exp, log and point_shape (property (iv))."""

    def __init__(self, base):
        self._base = base
        self.point_shape = base.point_shape

    def exp(self, p, v):
        return self._base.exp(p, v)

    def log(self, p, q):
        return self._base.log(p, q)


def _c1_jump(curve, delta=1e-4):
    """Largest relative jump of the velocity across the inner knots, by one-sided
    second-order finite differences in normal coordinates at B(t_i)."""
    M = curve.manifold
    ti = curve.t[1:-1]
    b = curve(ti)
    u = {k: M.log(b, curve(ti + k * delta)) for k in (-2, -1, 1, 2)}
    left = (u[-2] - 4.0 * u[-1]) / (2.0 * delta)
    right = (4.0 * u[1] - u[2]) / (2.0 * delta)
    jump = np.asarray(M.norm(b, right - left))
    scale = np.maximum(np.asarray(M.norm(b, right)), np.asarray(M.norm(b, left)))
    return float(np.max(jump / np.maximum(scale, 1e-300)))


def section_tables(out_dir=None, rng=0):
    """Tables 1-3 regenerated from the code: properties checked numerically, exp/log
    counted with CountingManifold, stored tangent vectors counted."""
    from scipy.interpolate import make_smoothing_spline as scipy_spline

    sec = Section("tables", "Tables 1-3: properties, costs and storage, measured")
    S2 = Sphere(2)
    g = np.random.default_rng(rng)
    n = 5
    t = np.arange(n + 1.0)
    # Moderately spread data on S^2 (a noisy great-circle arc of length ~2.5).
    arc = np.stack([np.cos(0.5 * t), np.sin(0.5 * t), 0.3 * np.sin(t)], -1)
    y = S2.projection(arc + 0.05 * g.standard_normal(arc.shape))
    tc, yc = circle_example()
    tp, yp = plane_example(rng)
    marks, detail = {}, {}
    for m in _TABLE1_METHODS:
        c0 = make_interp_spline(S2, t, y, method=m)
        e_s2 = float(np.max(S2.dist(c0(t), y)))
        cc = make_interp_spline(Sphere(1), tc, yc, method=m)
        e_circ = float(np.max(Sphere(1).dist(cc(tc), yc)))
        interp = max(e_s2, e_circ) < 1e-8
        jump = _c1_jump(make_smoothing_spline(S2, t, y, lam=0.01, method=m))
        c1 = jump < 1e-5
        ref = scipy_spline(tp, yp, lam=0.01)
        s = np.linspace(0, 5, 1001)
        eucl = float(np.max(np.abs(make_smoothing_spline(Euclidean(2), tp, yp, lam=0.01,
                                                         method=m)(s) - ref(s))))
        natural = eucl < 1e-10
        ce = make_smoothing_spline(S2, t, y, lam=0.01, method=m)
        cu = make_smoothing_spline(_OnlyExpLog(S2), t, y, lam=0.01, method=m)
        only = float(np.max(np.abs(ce(s) - cu(s)))) < 1e-12
        counts, per = [], []
        for k in (5, 10, 20):
            tk = np.arange(k + 1.0)
            yk = S2.projection(np.stack([np.cos(0.3 * tk), np.sin(0.3 * tk),
                                         0.2 * np.sin(tk)], -1))
            ck = make_smoothing_spline(S2, tk, yk, lam=0.01, method=m)
            counts.append(len(ck.tangent_vectors))
            per.append(eval_counts(ck))
        linear = (counts[1] - counts[0]) * 2 == counts[2] - counts[1]
        const = per[0] == per[1] == per[2]
        marks[m] = (interp, c1, natural, only, linear, const)
        detail[m] = dict(interp_s2=e_s2, interp_circle=e_circ, c1_jump=jump, scipy=eucl,
                         tangent_counts=counts, eval_counts=per)
    props = ["(i) interpolation as lam -> 0", "(ii) C¹ (differentiable)",
             "(iii) natural spline when M = R^m", "(iv) only exp and log",
             "(v) O(n) tangent vectors", "(vi) O(1) exp/log per evaluation"]
    rows = []
    for k, prop in enumerate(props):
        row = [prop]
        for m in _TABLE1_METHODS:
            ours, paper = marks[m][k], PAPER_TABLE1[m][k]
            row.append(f"{'✓' if ours else '✗'} ({'✓' if paper else '✗'})"
                       + ("" if ours == paper else " !"))
        rows.append(row)
    sec.tables.append(Table(
        "Table 1: properties, ours (paper, from the text)", ["property"] +
        [PAPER_NAMES[m] for m in _TABLE1_METHODS], rows,
        note="Checks: (i) make_interp_spline (lam = 0) on six spread points of S² and on the "
             "circle of Example 4.5, max distance < 1e-8; (ii) relative velocity jump across "
             "the inner knots < 1e-5, one-sided finite differences (step 1e-4) on S², "
             "lam = 0.01; (iii) equal to scipy.interpolate.make_smoothing_spline to 1e-10 on "
             "R²; (iv) the same curve when the manifold is given only by exp, log and "
             "point_shape; (v) stored tangent vectors grow linearly for n = 5, 10, 20; (vi) "
             "exp/log per evaluation the same for n = 5, 10, 20. '!' marks a disagreement "
             "with the paper."))
    sec.tables.append(Table(
        "Table 1, the measurements", ["method", "interp. err. S²", "interp. err. circle",
                                      "C¹ jump", "|B - SciPy|", "tangent vectors n=5/10/20"],
        [[PAPER_NAMES[m], detail[m]["interp_s2"], detail[m]["interp_circle"],
          detail[m]["c1_jump"], detail[m]["scipy"],
          "/".join(map(str, detail[m]["tangent_counts"]))] for m in _TABLE1_METHODS]))
    # Table 2: exp/log at construction and per evaluation.
    rows2, t2 = [], {}
    for m in _FIVE:
        CM = CountingManifold(S2)
        c = make_smoothing_spline(CM, t, y, lam=0.01, method=m)
        built = dict(CM.counts)
        ne, nl = eval_counts(c.__class__._from_state(S2, c._state()))
        pe, pl = PAPER_TABLE2[m]
        t2[m] = dict(build=built, eval=(ne, nl))
        rows2.append([PAPER_NAMES[m], 0, built["exp"], n * (n + 1), built["log"], pe, ne,
                      rel_diff(ne, pe), pl, nl, rel_diff(nl, pl) if pl else
                      ("0" if nl == 0 else "-")])
    sec.tables.append(Table(
        f"Table 2: exp and log evaluations, n + 1 = {n + 1} points on S²",
        ["method", "build exp (paper)", "build exp (ours)", "build log (paper n(n+1))",
         "build log (ours)", "eval exp (paper)", "eval exp (ours)", "rel. diff.",
         "eval log (paper)", "eval log (ours)", "rel. diff."], rows2,
        note="Counted with manifit.CountingManifold (points passed through exp and log). "
             "Build: our logs are (n+1)² because log(d_i, d_i) = 0 is computed too; our build "
             "exps map the control vectors to control points (and BL-II's transfers) once, "
             "which is why our per-evaluation counts are lower than the paper's for Bézier "
             "(6 vs 10 exp), BL-I (6 vs 8) and BL-II (3/1 vs 5/3): the paper recomputes "
             "those points at every evaluation from the tangent vectors."))
    # Table 3: stored tangent vectors.
    rows3, t3 = [], {}
    for m in _FIVE:
        c = make_smoothing_spline(S2, t, y, lam=0.01, method=m)
        ours, paper = len(c.tangent_vectors), PAPER_TABLE3[m](n)
        t3[m] = ours
        rows3.append([PAPER_NAMES[m], paper, ours, rel_diff(ours, paper)])
    sec.tables.append(Table(
        f"Table 3: stored tangent vectors, n + 1 = {n + 1} points (uniform times)",
        ["method", "paper", "ours = len(curve.tangent_vectors)", "rel. diff."], rows3,
        note="Paper: 2(n+1) for every method but Blend, 6(n-1)+8 for Blend. TS stores its "
             "2(n+1) control vectors in the single tangent space at d_mid."))
    sec.numbers.update(table1=marks, table1_detail=detail, table2=t2, table3=t3)
    if out_dir is not None:
        for k, name in enumerate(("tables_1.csv", "tables_1_detail.csv", "tables_2.csv",
                                  "tables_3.csv")):
            sec.files.append(sec.tables[k].csv(os.path.join(out_dir, name)))
    return sec


# ------------------------------------------------------------------ driver
# ------------------------------------------------------------------ beyond the paper
def section_unrolled(out_dir=None, n_sets=200, seed=73):
    """Section 8's open problems: the unrolled blended spline against the blend."""
    from .methods.geodesic_regression import geodesic_regression
    from .methods.blended import fit_unrolled

    sec = Section("8", "Beyond the paper (Section 8): the unrolled blended spline")
    t, y = circle_example()
    rows = []
    for M, pts, name in ((Sphere(1), y, "circle S^1"),
                         (Sphere(2), np.concatenate([y, np.zeros((5, 1))], -1), "equator of S^2")):
        for m in ("blend", "unrolled") + (("unwrap",) if M == Sphere(1) else ()):
            c = make_smoothing_spline(M, t, pts, lam=1e-8, method=m)
            sec.numbers.setdefault("circle", {})[(name, m)] = float(acceleration_norm(c, 100))
            rows.append([name, m, float(acceleration_norm(c, 100)),
                         float(mean_squared_acceleration(c, 20001)),
                         float(np.max(M.dist(c(t), pts)))])
    sec.tables.append(Table(
        "(b) The reference-point artefact: the circle example of Section 7.1, lam = 1e-8",
        ["data", "method", "paper's metric", "int |B''|^2", "max d(B(t_i), d_i)"], rows,
        note="The exact optimum ('unwrap', the paper's Opt) is 17.74 / 12.72; the blend's "
             "66.7 comes from its reference points (Fig. 11b)."))
    # (a) lam = inf: an exact geodesic, close to least-squares geodesic regression.
    rows = []
    rng = np.random.default_rng(seed)
    for M in (Sphere(2), SO(3)):
        for length, noise, n in ((1.0, 0.05, 7), (2.0, 0.1, 15), (3.0, 0.2, 31)):
            ys = geodesic_datasets(M, 4, length, rng=rng, noise=noise, n_points=n)
            tt = np.arange(float(n))
            ratios, accs = [], []
            for b in range(ys.shape[1]):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    u = fit_unrolled(M, tt, ys[:, b], lam=np.inf, passes=None)
                    bl = make_smoothing_spline(M, tt, ys[:, b], lam=np.inf)
                    g = geodesic_regression(M, tt, ys[:, b])
                s = np.linspace(0, n - 1, 200)
                ratios.append(float(np.max(M.dist(u(s), g(s))) / np.max(M.dist(bl(s), g(s)))))
                _, acc = finite_difference_acceleration(u, 400)
                accs.append(float(np.max(M.norm(u(np.linspace(0, n - 1, 400)[1:-1]), acc))))
            rows.append([repr(M), length, noise, n, max(ratios), float(np.median(ratios)),
                         max(accs)])
            sec.numbers.setdefault("regression", []).append((max(ratios), max(accs)))
    sec.tables.append(Table(
        "(a) lam = inf: distance to geodesic regression, unrolled / blend (4 data sets each)",
        ["manifold", "geodesic length", "noise", "points", "max ratio", "median ratio",
         "max |D^2 B| (unrolled)"], rows,
        note="A ratio below 1: the unrolled curve is closer to the least-squares geodesic "
             "than the blend's lam = inf limit; its finite-difference acceleration is zero to "
             "rounding (an exact geodesic)."))
    # Section 7.3 data, geodesic length 4 on S^2.
    ys = geodesic_datasets(Sphere(2), n_sets, 4.0, rng=seed, noise=0.1)
    tt = np.arange(6.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = fit_unrolled(Sphere(2), tt, ys, lam=0.01, passes=None)
        bl = make_smoothing_spline(Sphere(2), tt, ys, lam=0.01)
    ou, ob = objective(u, tt, ys, lam=0.01), objective(bl, tt, ys, lam=0.01)
    sec.tables.append(Table(
        f"Section 7.3 data on S^2, geodesic length 4, lam = 0.01, {n_sets} data sets",
        ["mean objective, unrolled", "mean objective, blend", "ratio", "unrolled lower on"],
        [[float(ou.mean()), float(ob.mean()), float(ou.mean() / ob.mean()),
          f"{100 * np.mean(ou < ob):.1f} %"]],
        note="Objective (1) in SciPy's convention: sum d^2(B(t_i), d_i) + lam int |D^2 B|^2."))
    sec.numbers.update(ratio_73=float(ou.mean() / ob.mean()), lower_73=float(np.mean(ou < ob)))
    if out_dir is not None:
        for k, tab in enumerate(sec.tables):
            sec.files.append(tab.csv(os.path.join(out_dir, f"8_unrolled_{k}.csv")))
    return sec


def run_reproduce(section="all", quick=False, out_dir="manifit-reproduce", out=print,
                  progress=True, figures=True, _fixedrank=None):
    """Reproduce the paper's Section 7 and Tables 1-3.

    Parameters
    ----------
    section : {"7.1", "7.2", "7.3", "7.4", "tables", "8", "all"}
        "8" is beyond the paper: the unrolled blended spline of Section 8's open
        problems against the blend.
    quick : bool
        Fewer random data sets (7.2: 10, 7.3: 50) and a smaller wind-field grid:
        under two minutes in all.
    out_dir : str or None
        Folder for ``report.md``, the CSV files and the PNG figures.
    out : callable
        Receives the printed text.
    progress : bool
        Show progress bars on stderr (tqdm when installed).
    figures : bool
        Draw the figures (matplotlib); skipped with a note without matplotlib.

    Returns
    -------
    dict
        ``sections`` (key -> :class:`Section`), ``files`` and ``seconds``.
    """
    if section not in SECTIONS + ("all",):
        raise ValueError(f"`section` must be one of {', '.join(SECTIONS)} or 'all'; "
                         f"got section = {section!r}.")
    start = time.perf_counter()
    if out_dir is not None:
        os.makedirs(out_dir, exist_ok=True)
    figures = figures and matplotlib_available(out)
    todo = SECTIONS if section == "all" else (section,)
    results = {}
    for key in todo:
        t0 = time.perf_counter()
        if key == "7.1":
            sec = section_71(out_dir, figures)
        elif key == "7.2":
            sec = section_72(out_dir, figures, n_sets=10 if quick else 100)
        elif key == "7.3":
            sec = section_73(out_dir, figures, n_sets=50 if quick else 1000, progress=progress)
        elif key == "7.4":
            sec = section_74(out_dir, figures, quick=quick, progress=progress,
                             manifold_cls=_fixedrank)
        elif key == "8":
            sec = section_unrolled(out_dir, n_sets=50 if quick else 1000)
        else:
            sec = section_tables(out_dir)
        sec.numbers["seconds"] = time.perf_counter() - t0
        results[key] = sec
        out(sec.text())
        for n in sec.notes:
            if n.startswith("**Skipped**"):
                out("  " + n.replace("**", ""))
        out("")
    files = [f for s in results.values() for f in s.files]
    if out_dir is not None:
        md = ["# manifit reproduce: Gousenbourger, Massart & Absil (2018), Section 7", "",
              f"Mode: {'quick' if quick else 'full'}; sections: {', '.join(todo)}. "
              "`lam` is SciPy's smoothing parameter, the paper's λ = 1/lam for unit-spaced "
              "times. Paper values stand beside ours with the relative difference "
              "(ours - paper)/|paper|. Conventions: ERRATA.md of the project.", ""]
        md += [s.markdown() for s in results.values()]
        path = os.path.join(out_dir, "report.md")
        with open(path, "w") as f:
            f.write("\n".join(md))
        files.append(path)
        out(f"Wrote {len(files)} files to {os.path.abspath(out_dir)}{os.sep} "
            f"(report.md, CSV tables, PNG figures).")
    seconds = time.perf_counter() - start
    out(f"Done in {seconds:.1f} s.")
    return {"sections": results, "files": files, "seconds": seconds}
