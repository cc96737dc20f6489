"""Beyond the paper (Section 8): the unrolled blended spline against the blend."""

from __future__ import annotations

import os
import warnings

import numpy as np

from ..._diagnostics import acceleration_norm, finite_difference_acceleration, mean_squared_acceleration, objective
from ...methods.blended import fit_unrolled
from ...methods.geodesic_regression import geodesic_regression
from ...methods.variational import variational_gap_table
from ..._api import make_smoothing_spline
from ...manifolds import SE3, SO, SPD, Hyperbolic, Sphere
from ..data import circle_example, geodesic_datasets
from ..demo import Table
from ._common import Section

__all__ = []


def section_unrolled(out_dir=None, n_sets=200, seed=73):
    """Section 8's open problems: the unrolled blended spline against the blend."""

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
                    bl = make_smoothing_spline(M, tt, ys[:, b], lam=np.inf, method="blend")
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
        bl = make_smoothing_spline(Sphere(2), tt, ys, lam=0.01, method="blend")
    ou, ob = objective(u, tt, ys, lam=0.01), objective(bl, tt, ys, lam=0.01)
    sec.tables.append(Table(
        f"Section 7.3 data on S^2, geodesic length 4, lam = 0.01, {n_sets} data sets",
        ["mean objective, unrolled", "mean objective, blend", "ratio", "unrolled lower on"],
        [[float(ou.mean()), float(ob.mean()), float(ou.mean() / ob.mean()),
          f"{100 * np.mean(ou < ob):.1f} %"]],
        note="Objective (1) in SciPy's convention: sum d^2(B(t_i), d_i) + lam int |D^2 B|^2."))
    sec.numbers.update(ratio_73=float(ou.mean() / ob.mean()), lower_73=float(np.mean(ou < ob)))
    sec.tables.append(_variational_table(n_sets, seed))
    if out_dir is not None:
        for k, tab in enumerate(sec.tables):
            sec.files.append(tab.csv(os.path.join(out_dir, f"8_unrolled_{k}.csv")))
    return sec


def _variational_table(n_sets, seed):
    """(c) Every method's objective (1) against its minimiser (method="variational")."""
    t, y = circle_example()
    sets = [("circle S^1 (Section 7.1), lam = 1e-8", Sphere(1), t, y, None, 1e-8)]
    m = max(4, min(n_sets, 50) // 2)
    rng = np.random.default_rng(seed)
    tt = np.arange(6.0)
    for M, name in ((Sphere(2), "S^2"), (SO(3), "SO(3)")):
        for length in (1.0, 2.0, 4.0):
            ys = geodesic_datasets(M, m, length, rng=rng, noise=0.1)
            sets.append((f"Section 7.3 {name}, L = {length:g}, lam = 0.01", M, tt, ys, None, 0.01))
    # the other manifolds with closed-form differentials (SE(3) as SO(3) x R^3)
    # (SPD(3) has no compiled kernel: its minimiser runs in NumPy, about 1 s a curve)
    for M, name, k in ((SE3(), "SE(3)", max(4, m // 2)), (SPD(3), "SPD(3)", 2),
                       (Hyperbolic(2), "H^2", max(4, m // 2))):
        ys = geodesic_datasets(M, k, 2.0, rng=rng, noise=0.1)
        sets.append((f"Section 7.3 {name}, L = 2, lam = 0.01", M, tt, ys, None, 0.01))
    spread = Sphere(2).random_point(rng, (12, max(4, m // 4)))
    sets.append(("spread S^2 (uniform), lam = 1", Sphere(2), np.arange(12.0), spread, None, 1.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rows = variational_gap_table(sets, methods=("blend", "unrolled", "bezier-midpoint",
                                                    "bl1", "bl2", "tangent"))
    return Table(
        "(c) Objective (1) relative to its minimiser: E_method / E_variational - 1",
        ["data", "method", "median", "worst", "seconds"],
        [[r["dataset"], r["method"], r["median"], r["worst"], r["seconds"]] for r in rows],
        note="The variational curve (C^1 composite cubic Bezier whose control points minimise "
             "(1), relative gradient <= 1e-8) is the reference; 'bezier' (Def. 4.7) is not "
             "C^1, so its objective is infinite and it is left out. On the circle at lam = 1e-8 "
             "the minimum is about lam x 12.7, so a method that misses a datum (Def. 4.1 at "
             "d_2) is 1e7 times above it. Times: the fit of the whole group.")
