"""Benchmark: lam=None scored on the developed data (one O(n) hat diagonal per lam,
``lam_search="developed"``, the default) against the refit criterion (one manifit fit
per candidate, ``lam_search="refit"``), by held-out error.

For each of 100 small datasets (S^2 and SO(3); smooth random-walk curves sampled at
n <= 300 uneven times, with noise), every other point is held out; lam is chosen on
the remaining points by each search, and the held-out error is the mean squared
distance from the fitted curve to the held-out data.  Reported: the mean ratio
(developed / refit) of the held-out errors, its median, extremes and geometric mean,
how many sets are worse or better by more than 5 %, and the speed-up (the
developed search includes the fit a decade below its choice that checks it by the
method's own criterion, see :mod:`manifit.selection`).

Usage: ``python benchmarks/lam_fast_vs_refit.py [--quick] [--method blend|unrolled]``.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

import manifit
from manifit.manifolds import SO, Sphere


def dataset(M, rng, n, noise):
    """A smooth curve (random tangent walk with momentum) sampled at n uneven times."""
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    p = M.random_point(rng)
    v = M.random_tangent(p, rng, 0.15)
    pts = [p]
    for _ in range(n - 1):
        acc = M.random_tangent(p, rng, 0.03)
        q = M.exp(p, v + acc)
        v = -M.log(q, p)                  # keep the velocity (transported by the step)
        p = q
        pts.append(p)
    truth = np.array(pts)
    y = M.exp(truth, M.random_tangent(truth, rng, noise))
    return t, y


def heldout(M, t, y, search, method):
    train, test = np.arange(0, len(t), 2), np.arange(1, len(t) - 1, 2)
    t0 = time.perf_counter()
    c = manifit.make_smoothing_spline(M, t[train], y[train], method=method, lam_search=search)
    dt = time.perf_counter() - t0
    err = float(np.mean(np.asarray(M.dist(c(t[test]), y[test])) ** 2))
    return err, c.lam, dt


def run(n_sets=100, method="blend", seed=0, max_n=300):
    rng = np.random.default_rng(seed)
    rows = []
    for k in range(n_sets):
        M = Sphere(2) if k % 2 == 0 else SO(3)
        n = int(rng.integers(20, max_n + 1))
        t, y = dataset(M, rng, n, noise=float(rng.choice([0.01, 0.03, 0.1])))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ef, lf, tf = heldout(M, t, y, "developed", method)
            er, lr, tr = heldout(M, t, y, "refit", method)
        rows.append((repr(M), n, ef, er, lf, lr, tf, tr))
    return rows


def summary(rows):
    ratio = np.array([r[2] / r[3] for r in rows])
    speed = np.array([r[7] / r[6] for r in rows])
    return {"mean_ratio": float(ratio.mean()), "median_ratio": float(np.median(ratio)),
            "worst_ratio": float(ratio.max()), "best_ratio": float(ratio.min()),
            "geomean_ratio": float(np.exp(np.mean(np.log(ratio)))),
            "worse_by_5pct": int(np.sum(ratio > 1.05)), "better_by_5pct": int(np.sum(ratio < 0.95)),
            "median_speedup": float(np.median(speed)), "sets": len(rows)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="10 datasets of at most 80 points")
    ap.add_argument("--method", default="blend", choices=["blend", "unrolled"])
    args = ap.parse_args()
    rows = run(10 if args.quick else 100, args.method, max_n=80 if args.quick else 300)
    s = summary(rows)
    print(f"{s['sets']} datasets, method={args.method}: held-out error developed / refit: "
          f"mean {s['mean_ratio']:.4f}, median {s['median_ratio']:.4f}, "
          f"best {s['best_ratio']:.4f}, worst {s['worst_ratio']:.4f}, geometric mean "
          f"{s['geomean_ratio']:.4f}, {s['worse_by_5pct']} sets worse and "
          f"{s['better_by_5pct']} better by > 5 %; "
          f"median speed-up of the search {s['median_speedup']:.1f}x")


if __name__ == "__main__":
    main()
