"""Benchmark: choosing lam by GCV (manifit.select_lam) against SciPy's
make_smoothing_spline(lam=None).

Rows (medians of a few repeats, wall-clock seconds):

* R^3, n = 1e5: manifit's GCV search (O(n) per score: banded Cholesky, the
  Hutchinson-de Hoog selected inverse by one LAPACK dtbtrs call, residuals y - g
  from the engine) against SciPy's lam=None on the same data.  SciPy chooses one
  lam per column (three searches for R^3) with Python loops over n in every
  score; if its extrapolated time at n = 1e5 exceeds 60 s it is timed at
  n = 1e4 and extrapolated linearly (its cost is linear in n), and the row says so.
* S^2: the manifold GCV search, each score a full fit (O(n^2) today), at sizes
  that run in reasonable time.

Times are jittered-uniform (spacings within a factor 4): the Reinsch engine is
ill-conditioned for times with nearly coincident pairs (see the report).

Usage: ``python benchmarks/bench_gcv.py [--quick]``.
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np
from scipy.interpolate import make_smoothing_spline as scipy_spline

from manifit import select_lam
from manifit.manifolds import Euclidean, Sphere

SCIPY_LIMIT_S = 60.0


def _median_time(fn, repeats):
    """Median wall-clock seconds of `repeats` calls (and the median CPU seconds of
    this process, which stay meaningful on a loaded machine), and the last result."""
    wall, cpu = [], []
    out = None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    _median_time.cpu = statistics.median(cpu)
    return statistics.median(wall), out


def _r3_data(n, seed=0):
    rng = np.random.default_rng(seed)
    t = (np.arange(n) + rng.uniform(-0.3, 0.3, n)) * (100.0 / n)
    y = np.stack([np.sin(t), np.cos(0.5 * t), 0.1 * t], axis=-1)
    return t, y + 0.1 * rng.standard_normal((n, 3))


def _s2_data(n, seed=0):
    rng = np.random.default_rng(seed)
    t = (np.arange(n) + rng.uniform(-0.3, 0.3, n)) * (4.0 / n)
    ph = t + 0.3 * np.sin(t)
    p = np.stack([np.sin(1.0) * np.cos(ph), np.sin(1.0) * np.sin(ph), np.cos(1.0) + 0 * t], -1)
    M = Sphere(2)
    return t, M.exp(p, M.random_tangent(p, rng, 0.07))


def run(quick=False):
    """Time the rows; returns a list of dicts with keys case, n, manifit_s,
    manifit_cpu_s, scipy_s, scipy_cpu_s, ratio (scipy_s / manifit_s) and note."""
    rows = []
    n = 2000 if quick else 100_000
    repeats = 3
    t, y = _r3_data(n)
    sec, (lam, lams, scores) = _median_time(lambda: select_lam(Euclidean(3), t, y), repeats)
    cpu = _median_time.cpu

    # SciPy: probe at n_probe, extrapolate linearly, run at n only if it fits the limit.
    n_probe = min(n, 2000 if quick else 10_000)
    tp, yp = _r3_data(n_probe)
    sec_probe, _ = _median_time(lambda: scipy_spline(tp, yp), 1)
    cpu_probe = _median_time.cpu
    if n_probe == n or sec_probe * n / n_probe <= SCIPY_LIMIT_S:
        sci, _ = _median_time(lambda: scipy_spline(t, y), 1 if n > n_probe else repeats)
        sci_cpu = _median_time.cpu
        note = "SciPy timed at this n (3 columns, one lam each)"
    else:
        sci, sci_cpu = sec_probe * n / n_probe, cpu_probe * n / n_probe
        note = (f"SciPy timed at n = {n_probe} ({sec_probe:.1f} s, 3 columns) and "
                f"extrapolated linearly")
    rows.append(dict(case="R^3 GCV, lam=None", n=n, manifit_s=sec, scipy_s=sci,
                     ratio=sci / sec, manifit_cpu_s=cpu, scipy_cpu_s=sci_cpu,
                     note=note + f"; manifit lam = {lam:.4g}, {len(lams)} grid values"))

    for m in ((60, 200) if quick else (200, 500)):
        ts, ys = _s2_data(m)
        sec_s2, (lam_s2, lams_s2, _) = _median_time(
            lambda: select_lam(Sphere(2), ts, ys), 1 if m >= 500 else repeats)
        rows.append(dict(case="S^2 GCV, lam=None (blend)", n=m, manifit_s=sec_s2, scipy_s=None,
                         ratio=None, manifit_cpu_s=_median_time.cpu, scipy_cpu_s=None,
                         note=f"each score a fit, O(n^2); lam = {lam_s2:.4g}"))
    return rows


def _print(rows):
    print(f"{'case':<28}{'n':>8}{'manifit s':>11}{'(cpu)':>8}{'scipy s':>10}{'(cpu)':>8}"
          f"{'ratio':>8}  note")
    for r in rows:
        sci = "-" if r["scipy_s"] is None else f"{r['scipy_s']:.2f}"
        sci_cpu = "-" if r["scipy_cpu_s"] is None else f"{r['scipy_cpu_s']:.2f}"
        ratio = "-" if r["ratio"] is None else f"{r['ratio']:.0f}x"
        print(f"{r['case']:<28}{r['n']:>8}{r['manifit_s']:>11.3f}{r['manifit_cpu_s']:>8.3f}"
              f"{sci:>10}{sci_cpu:>8}{ratio:>8}  {r['note']}")


if __name__ == "__main__":
    _print(run(quick="--quick" in sys.argv[1:]))
