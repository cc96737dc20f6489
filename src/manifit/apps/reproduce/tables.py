"""Tables 1-3 of the paper, regenerated from the code."""

from __future__ import annotations

import os

import numpy as np

from ..._diagnostics import CountingManifold
from ..._api import make_interp_spline, make_smoothing_spline
from ...manifolds import Euclidean, Sphere
from ..data import circle_example, plane_example
from ..demo import PAPER_NAMES, Table, eval_counts, rel_diff
from ._common import PAPER_TABLE1, PAPER_TABLE2, PAPER_TABLE3, _FIVE, _TABLE1_METHODS, Section

__all__ = []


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


def _table1_marks(m, S2, t, y, rng):
    """The six properties of Table 1 measured for method `m`, and the measurements."""
    from scipy.interpolate import make_smoothing_spline as scipy_spline

    tc, yc = circle_example()
    tp, yp = plane_example(rng)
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
    return ((interp, c1, natural, only, linear, const),
            dict(interp_s2=e_s2, interp_circle=e_circ, c1_jump=jump, scipy=eucl,
                 tangent_counts=counts, eval_counts=per))


def _table1(sec, S2, t, y, rng):
    marks, detail = {}, {}
    for m in _TABLE1_METHODS:
        marks[m], detail[m] = _table1_marks(m, S2, t, y, rng)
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
    return marks, detail


def _table2(sec, S2, t, y, n):
    """Table 2: exp/log at construction and per evaluation."""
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
    return t2


def _table3(sec, S2, t, y, n):
    """Table 3: stored tangent vectors."""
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
    return t3


def section_tables(out_dir=None, rng=0):
    """Tables 1-3 regenerated from the code: properties checked numerically, exp/log
    counted with CountingManifold, stored tangent vectors counted."""
    sec = Section("tables", "Tables 1-3: properties, costs and storage, measured")
    S2 = Sphere(2)
    g = np.random.default_rng(rng)
    n = 5
    t = np.arange(n + 1.0)
    # Moderately spread data on S^2 (a noisy great-circle arc of length ~2.5).
    arc = np.stack([np.cos(0.5 * t), np.sin(0.5 * t), 0.3 * np.sin(t)], -1)
    y = S2.projection(arc + 0.05 * g.standard_normal(arc.shape))
    marks, detail = _table1(sec, S2, t, y, rng)
    t2 = _table2(sec, S2, t, y, n)
    t3 = _table3(sec, S2, t, y, n)
    sec.numbers.update(table1=marks, table1_detail=detail, table2=t2, table3=t3)
    if out_dir is not None:
        for k, name in enumerate(("tables_1.csv", "tables_1_detail.csv", "tables_2.csv",
                                  "tables_3.csv")):
            sec.files.append(sec.tables[k].csv(os.path.join(out_dir, name)))
    return sec
