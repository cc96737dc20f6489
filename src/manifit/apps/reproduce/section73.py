"""Section 7.3 of the paper: mean accelerations on random geodesic data (Fig. 14)."""

from __future__ import annotations

import os
import warnings

import numpy as np

from ..._diagnostics import finite_difference_acceleration
from ..._api import make_smoothing_spline
from ..._warnings import CutLocusWarning
from ...manifolds import SO, Sphere
from ..data import geodesic_datasets
from ..demo import PAPER_NAMES, Table, _COLORS, _STYLES
from ._common import _FIVE, Section, _Progress, _figure, _save

__all__ = []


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
             " of the cases measured, since BL-I and BL-II are above TS (see docs/errata.md: the "
             "paper does not say how its geodesics were drawn, and the verdict depends on "
             "their length).")
    return text


def _write_73(sec, out_dir, s, curves):
    import csv

    path = os.path.join(out_dir, "7.3_mean_acceleration.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        keys = list(curves)
        w.writerow(["t"] + [f"{a}_L{b:g}_{c}" for a, b, c in keys])
        for k in range(len(s)):
            w.writerow([repr(float(s[k]))] + [repr(float(curves[key][k])) for key in keys])
    sec.files += [path, sec.tables[0].csv(os.path.join(out_dir, "7.3_summary.csv"))]


def _figure_73(sec, out_dir, s, curves, manifolds, lengths, n_sets, lam):
    """Fig. 14: the mean acceleration over time, one panel per manifold and length."""
    fig = _figure(10.0, 6.4)
    for i, (mname, _) in enumerate(manifolds):
        for j, L in enumerate(lengths):
            ax = fig.add_subplot(2, len(lengths), i * len(lengths) + j + 1)
            for m in _FIVE:
                ax.plot(s, curves[(mname, L, m)], color=_COLORS[m],
                        linestyle=_STYLES[m], label=PAPER_NAMES[m],
                        linewidth=2.2 if m in ("blend", "tangent") else 1.3)
            ax.set_yscale("log")
            ax.set(title=f"{'$S^2$' if mname == 'S2' else 'SO(3)'}, $L$ = {L:g}",
                   xlabel="$t$", ylabel=r"$E\,\|B''(t)\|$" if j == 0 else None)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center",
               ncol=len(_FIVE), fontsize="small")
    fig.suptitle(f"Fig. 14: mean acceleration over {n_sets} random data sets, "
                 f"lam = {lam} (paper $\\lambda$ = 100)")
    sec.files.append(_save(fig, os.path.join(out_dir, "7.3_fig14_acceleration.png")))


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
        "(`manifit.apps.data.geodesic_datasets`, seed `np.random.default_rng([{}, manifold, "
        "length index])`). On SO(3) lengths use the Frobenius metric (sqrt 2 times the "
        "rotation angle). Curves fitted on t = 0..5 with lam = 0.01 (paper λ = 100); "
        "||B''|| by the second-order finite differences of Section 7.3 on 1000 equispaced "
        "times, averaged over the data sets.".format(seed))
    sec.notes.append(_claims_73(curves, manifolds, lengths))
    if out_dir is not None:
        _write_73(sec, out_dir, s, curves)
        if figures:
            _figure_73(sec, out_dir, s, curves, manifolds, lengths, n_sets, lam)
    return sec
