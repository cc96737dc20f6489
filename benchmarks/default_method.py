"""The benchmark that justifies the default: ``"variational"`` (the default),
``"unrolled"`` and ``"blend"`` side by side (issue 22).

Sections
--------
1. **Objective set** (540 datasets): S^2, SO(3), SPD(3); dense (step 0.1) and
   spread (step 0.8) random walks of 8 to 30 points with uneven times; exact and
   noisy (0.05); lam in {0, 1e-2, 1, 1e2, inf} times lam_u = mean(h)^3; 9 seeds
   each.  Every curve is scored by the same yardstick, objective (1),
   ``sum w d^2(B(t_i), y_i) + lam int |D^2 B|^2`` with the integral by finite
   differences on 400 points (``mean_squared_acceleration``); at lam = 0 (all
   interpolate) the energy alone; at lam = inf the objective with lam = 1e4 lam_u.
   The variational objective is the reference (the minimum): per method the share
   within 1e-3 relative of it, the share <= 1.05x, the worst ratio; the
   variational convergence (``curve.converged``, ``curve.iterations``), the
   unrolled fits not settled (``curve.reference_steps[-1] > 1e-6``), the median
   fit time.
2. **Wrapping sets**: uniform rotations (3 axes; 0.3, 0.8, 1.6, 2.5 rad per key;
   even and uneven times; lam in {0, 1, inf}), the max error in rad from the
   exact curve on a fine grid; a great circle of S^2 traversed three times (lam
   in {0, 1, inf}); small-circle loops at latitude -23 deg with 40 and 80 deg of
   longitude per sample, 80 samples, noise 1e-4 rad, lam=None, the median and max
   error in degrees from the true point at the same time on a fine grid, against
   SciPy's ``make_smoothing_spline(t, y[:, j])`` (lam=None) per coordinate,
   renormalised.
3. **lam=None held out** (216 datasets): S^2 and SO(3), random walks and smooth
   spinning curves (small circles with a nodding latitude; rotations with a
   nutation), 0.1, 0.8 and 2.0 rad between the fitted points, noise 0.01 and
   0.05; fit on the even-indexed points with lam=None, scored by the mean squared
   distance at the odd-indexed ones (all interior); against the best lam of the
   grid lam_u 10^k, k = -6, -5.5, ..., 6, fitted the same way; and whether
   ``curve.lam`` is the argmin of the scores in ``curve.lam_search``.
4. **Speed**: n = 1e5 on S^2 and SO(3) (random walk, step 0.05), lam in
   {0, 1, 1e4} lam_u against the blend's lam = 0 fit of the same data; lam = inf
   at a reduced size (see the report); lam=None against a fixed-lam fit at the
   lam it chose; a batch of 1e5 SO(3) curves x 20 points at 0.05 and 0.2 rad
   steps, lam = 0.1, default against blend, time and peak memory (ru_maxrss of a
   fresh process for each).

Writes ``benchmarks/results/default_method.md``.  Run::

    PYTHONPATH=src python benchmarks/default_method.py           # about 15-20 min on 2 cores
    PYTHONPATH=src python benchmarks/default_method.py --quick   # a subset, under a minute

The exit status is 0 (a report); the targets of issue 22 met are printed.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import resource
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import manifit  # noqa: E402
from manifit._diagnostics import mean_squared_acceleration  # noqa: E402
from manifit.manifolds import SO, SPD, Sphere  # noqa: E402

METHODS = ("variational", "unrolled", "blend")
RESULTS = Path(__file__).resolve().parent / "results" / "default_method.md"


# --------------------------------------------------------------------------- helpers

def _walk(M, rng, n, step):
    """Random walk: each step a random tangent with coordinates of std `step`."""
    p = M.random_point(rng)
    out = [p]
    for _ in range(n - 1):
        p = M.exp(p, M.random_tangent(p, rng, step))
        out.append(p)
    return np.array(out)


def _walk_norm(M, rng, n, step):
    """Random walk whose steps are `step` rad long (random directions)."""
    p = M.random_point(rng)
    out = [p]
    for _ in range(n - 1):
        v = M.random_tangent(p, rng, 1.0)
        v = v / M.norm(p, v)
        unit = M.dist(p, M.exp(p, 0.1 * v)) / 0.1
        p = M.exp(p, v * (step / unit))
        out.append(p)
    return np.array(out)


def _objective(M, c, t, y, lam, unit):
    fit = float(np.sum(M.dist(c(t), y) ** 2))
    acc = float(mean_squared_acceleration(c, 400))
    if lam == 0:
        return acc
    return fit + (1e4 * unit if np.isinf(lam) else lam) * acc


def _fit(M, t, y, lam, method=None, **kw):
    """One fit, timed; ``method=None`` is the default call (no method= argument)."""
    if method is not None:
        kw["method"] = method
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = manifit.make_smoothing_spline(M, t, y, lam=lam, **kw)
    return c, time.perf_counter() - t0


def _lam_txt(lam_rel):
    return "inf" if np.isinf(lam_rel) else f"{lam_rel:g}"


def _warm():
    """One small fit of each kind, so that compile/cache-load time is not counted."""
    rng = np.random.default_rng(12345)
    for M in (Sphere(2), SO(3), SPD(3)):
        t = np.cumsum(rng.uniform(0.5, 1.5, 12))
        y = _walk(M, rng, 12, 0.3)
        for method in METHODS:
            for lam in (0.0, 1.0, np.inf, None):
                _fit(M, t, y, lam, method)
    yb = _batch_walk(np.random.default_rng(1), 20, 50, 0.1)
    for method in ("variational", "blend"):
        _fit(SO(3), np.arange(20.0), yb, 0.1, method)


# --------------------------------------------------------------------------- 1. objective

def objective_set(quick):
    seeds = 1 if quick else 9
    lam_rels = (0.0, 1.0, np.inf) if quick else (0.0, 1e-2, 1.0, 1e2, np.inf)
    recs = []
    for M in (Sphere(2), SO(3), SPD(3)):
        for step in (0.1, 0.8):
            for noise in (0.0, 0.05):
                for lam_rel in lam_rels:
                    for seed in range(seeds):
                        rs = seed + 100 * len(recs)
                        rng = np.random.default_rng(rs)
                        n = int(rng.integers(8, 31))
                        t = np.cumsum(rng.uniform(0.5, 1.5, n))
                        y = _walk(M, rng, n, step)
                        if noise:
                            y = M.exp(y, M.random_tangent(y, rng, noise))
                        unit = np.mean(np.diff(t)) ** 3
                        lam = lam_rel * unit
                        rec = {"M": repr(M), "step": step, "noise": noise, "lam_rel": lam_rel,
                               "seed": seed, "rng": rs, "n": n}
                        for method in METHODS:
                            c, dt = _fit(M, t, y, lam, method)
                            rec[method] = _objective(M, c, t, y, lam, unit)
                            rec[method + "_time"] = dt
                            if method == "variational":
                                rec["converged"] = bool(np.all(c.converged))
                                rec["iterations"] = int(np.max(c.iterations))
                            if method == "unrolled":
                                steps = np.asarray(c.reference_steps)
                                rec["unsettled"] = bool(len(steps) and steps[-1] > 1e-6)
                                rec["ref_steps"] = int(len(steps))
                        recs.append(rec)
    return recs


def summarize_objective(recs):
    out = {}
    ref = np.array([r["variational"] for r in recs])
    for method in METHODS:
        o = np.array([r[method] for r in recs])
        ratio = o / np.maximum(ref, 1e-300)
        rel = (o - ref) / np.maximum(np.abs(ref), 1e-300)
        w = int(np.argmax(ratio))
        out[method] = {
            "within_1e3": float(np.mean(rel <= 1e-3)),
            "within_105": float(np.mean(ratio <= 1.05)),
            "below_ref": int(np.sum(rel < -1e-6)),
            "worst": float(ratio[w]), "worst_rec": recs[w],
            "best": float(np.min(ratio)), "best_rec": recs[int(np.argmin(ratio))],
            "time": float(np.median([r[method + "_time"] for r in recs])),
        }
    it = np.array([r["iterations"] for r in recs])
    out["converged"] = float(np.mean([r["converged"] for r in recs]))
    out["not_converged"] = [r for r in recs if not r["converged"]]
    out["it_median"], out["it_max"] = float(np.median(it)), int(np.max(it))
    out["it_max_rec"] = recs[int(np.argmax(it))]
    out["unsettled"] = sum(r["unsettled"] for r in recs)
    out["n"] = len(recs)
    out["lam_rels"] = sorted({r["lam_rel"] for r in recs})
    out["by_lam"] = {}
    for method in METHODS:
        out["by_lam"][method] = {}
        for x in out["lam_rels"]:
            g = [r for r in recs if r["lam_rel"] == x]
            rel = [(r[method] - r["variational"]) / max(abs(r["variational"]), 1e-300) for r in g]
            out["by_lam"][method][x] = float(np.mean(np.array(rel) <= 1e-3))
    # worst ratios per lam for the default, and the cases where another method is lower
    out["lower_than_ref"] = sorted(
        [(min(r["unrolled"], r["blend"]) / max(r["variational"], 1e-300), r) for r in recs
         if min(r["unrolled"], r["blend"]) < r["variational"] * (1 - 1e-6)],
        key=lambda x: x[0])
    return out


# --------------------------------------------------------------------------- 2. wrapping

def wrapping_sets(quick):
    from scipy.spatial.transform import Rotation
    axes = [np.array([0.0, 0.6, 0.8]), np.array([1.0, 0.0, 0.0]), np.array([1.0, -2.0, 0.5])]
    axes = [a / np.linalg.norm(a) for a in axes]
    if quick:
        axes = axes[:1]
    steps = (0.8, 2.5) if quick else (0.3, 0.8, 1.6, 2.5)
    timings = ("even",) if quick else ("even", "uneven")
    rot = {}      # (method, step) -> max error over axes, timings, lams
    rot_worst = {}
    rng = np.random.default_rng(22)
    for step in steps:
        for ai, axis in enumerate(axes):
            for timing in timings:
                t = np.arange(20.0) if timing == "even" else \
                    np.concatenate([[0.0], np.cumsum(rng.uniform(0.8, 1.2, 19))])
                R = Rotation.from_rotvec(np.outer(t * step, axis)).as_matrix()
                s = np.linspace(t[0], t[-1], 1901)
                ref = Rotation.from_rotvec(np.outer(s * step, axis)).as_matrix()
                for lam in (0.0, 1.0, np.inf):
                    for method in (None,) + METHODS[1:]:
                        c, _ = _fit(SO(3), t, R, lam, method)
                        e = float(np.max(SO(3).dist(c(s), ref)))
                        key = (method or "default", step)
                        if e >= rot.get(key, -1.0):
                            rot[key] = e
                            rot_worst[key] = (ai, timing, lam)
    # the great circle traversed three times
    circle = {}
    nc = 40
    a = np.linspace(0, 6 * np.pi, nc)
    y = np.stack([np.cos(a), np.sin(a), 0 * a], -1)
    s = np.linspace(0, nc - 1, 2000)
    aa = s * 6 * np.pi / (nc - 1)
    ref = np.stack([np.cos(aa), np.sin(aa), 0 * aa], -1)
    for lam in (0.0, 1.0, np.inf):
        for method in (None,) + METHODS[1:]:
            c, _ = _fit(Sphere(2), np.arange(float(nc)), y, lam, method)
            e = float(np.max(Sphere(2).dist(c(s), ref)))
            circle[(method or "default", lam)] = e
    # small-circle loops, lam=None, against SciPy per coordinate
    from scipy.interpolate import make_smoothing_spline
    small = {}
    lat = np.deg2rad(-23.0)
    for deg in ((40.0,) if quick else (40.0, 80.0)):
        rng = np.random.default_rng(int(deg))
        n = 80
        t = np.arange(float(n))
        om = np.deg2rad(deg)

        def truth(tt):
            return np.stack([np.cos(lat) * np.cos(om * tt), np.cos(lat) * np.sin(om * tt),
                             np.sin(lat) + 0 * tt], -1)
        y = truth(t)
        y = Sphere(2).exp(y, Sphere(2).random_tangent(y, rng, 1e-4))
        s = np.linspace(0, n - 1, 20 * (n - 1) + 1)
        ref = truth(s)
        for method in (None,) + METHODS[1:]:
            c, dt = _fit(Sphere(2), t, y, None, method)
            e = np.rad2deg(Sphere(2).dist(c(s), ref))
            small[(method or "default", deg)] = (float(np.median(e)), float(np.max(e)),
                                                 float(c.lam), dt)
        t0 = time.perf_counter()
        z = np.stack([make_smoothing_spline(t, y[:, j])(s) for j in range(3)], -1)
        dt = time.perf_counter() - t0
        z /= np.linalg.norm(z, axis=-1, keepdims=True)
        e = np.rad2deg(Sphere(2).dist(z, ref))
        small[("scipy", deg)] = (float(np.median(e)), float(np.max(e)), float("nan"), dt)
    return {"rot": rot, "rot_worst": rot_worst, "circle": circle, "small": small,
            "steps": steps, "axes": axes, "timings": timings}


# --------------------------------------------------------------------------- 3. held out

def _spin(M, rng, t, step_rate):
    """A smooth curve turning at `step_rate` rad per unit time."""
    if M.dim == 2:
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        e1 = np.cross(axis, rng.normal(size=3))
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(axis, e1)
        lat0 = rng.uniform(-0.6, 0.6)
        lat = lat0 + 0.3 * np.sin(0.3 * step_rate * t + rng.uniform(0, 6.3))
        ph = step_rate * t
        return (np.cos(lat)[:, None] * (np.cos(ph)[:, None] * e1 + np.sin(ph)[:, None] * e2)
                + np.sin(lat)[:, None] * axis)
    from scipy.spatial.transform import Rotation
    a1 = rng.normal(size=3)
    a1 /= np.linalg.norm(a1)
    a2 = np.cross(a1, rng.normal(size=3))
    a2 /= np.linalg.norm(a2)
    R0 = Rotation.random(random_state=int(rng.integers(2 ** 31)))
    main = Rotation.from_rotvec(np.outer(step_rate * t, a1))
    nut = Rotation.from_rotvec(np.outer(0.3 * np.sin(0.5 * step_rate * t), a2))
    return (R0 * main * nut).as_matrix()


def held_out(quick):
    seeds = 1 if quick else 9
    combos = [(M, kind, step, noise)
              for M in (Sphere(2), SO(3)) for kind in ("walk", "spin")
              for step in (0.1, 0.8, 2.0) for noise in (0.01, 0.05)]
    if quick:
        combos = combos[::6]
    ks = np.arange(-6.0, 6.01, 0.5)
    recs = []
    for ci, (M, kind, step, noise) in enumerate(combos):
        for seed in range(seeds):
            rs = 7000 + 100 * ci + seed
            rng = np.random.default_rng(rs)
            m = int(rng.integers(8, 21))             # fitted points
            n = 2 * m - 1                            # odd: every odd index is interior
            t = np.cumsum(rng.uniform(0.25, 0.75, n))
            if kind == "walk":
                y = _walk_norm(M, rng, n, step / 2)  # step/2 between samples: step between fitted ones
            else:
                y = _spin(M, rng, t, step)           # mean spacing of fitted points is 1
            y = M.exp(y, M.random_tangent(y, rng, noise))
            tf, yf, to, yo = t[0::2], y[0::2], t[1::2], y[1::2]
            unit = np.mean(np.diff(tf)) ** 3
            c, dt_none = _fit(M, tf, yf, None)
            score = float(np.mean(M.dist(c(to), yo) ** 2))
            lams, scores = np.asarray(c.lam_search.lams), np.asarray(c.lam_search.scores)
            j = int(np.nanargmin(scores))
            argmin_exact = bool(c.lam == lams[j])
            argmin_close = bool(np.isclose(c.lam, lams[j], rtol=1e-12, atol=0))
            grid, conv = [], [bool(np.all(c.converged))]
            for k in ks:
                cg, _ = _fit(M, tf, yf, unit * 10.0 ** k)
                grid.append(float(np.mean(M.dist(cg(to), yo) ** 2)))
                conv.append(bool(np.all(cg.converged)))
            best = int(np.argmin(grid))
            recs.append({"M": repr(M), "kind": kind, "step": step, "noise": noise, "seed": seed,
                         "rng": rs, "m": m, "score": score, "best": grid[best],
                         "best_k": float(ks[best]), "ratio": score / max(grid[best], 1e-300),
                         "lam": float(c.lam), "lam_rel": float(c.lam / unit),
                         "argmin_exact": argmin_exact, "argmin_close": argmin_close,
                         "argmin_lam": float(lams[j]), "conv": all(conv), "time": dt_none,
                         "criterion": c.lam_search.criterion})
    return recs


# --------------------------------------------------------------------------- 4. speed

def _batch_walk(rng, n, batch, step):
    M = SO(3)
    p = M.random_point(rng, size=batch)
    out = [p]
    for _ in range(n - 1):
        p = M.exp(p, M.random_tangent(p, rng, step))
        out.append(p)
    return np.array(out)


def _rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def batch_case(method, step, batch):
    """One batch fit in this process (run in a fresh process for the peak memory)."""
    yb = _batch_walk(np.random.default_rng(3), 20, 50, step)
    _fit(SO(3), np.arange(20.0), yb, 0.1, method)             # warm
    y = _batch_walk(np.random.default_rng(4), 20, batch, step)
    base = _rss_mb()
    c, dt = _fit(SO(3), np.arange(20.0), y, 0.1, method)
    peak = _rss_mb()
    extra = {}
    if method == "variational":
        extra = {"converged": float(np.mean(c.converged)), "it_max": int(np.max(c.iterations))}
    return {"method": method, "step": step, "batch": batch, "time": dt,
            "rss_before": base, "rss_peak": peak, **extra}


def speed(quick, n_long, n_inf, batches):
    out = {"n": n_long, "n_inf": n_inf, "batches": batches, "long": {}, "batch_rows": []}
    for M in (Sphere(2), SO(3)):
        rng = np.random.default_rng(5)
        y = _walk(M, rng, n_long, 0.05)
        t = np.cumsum(rng.uniform(0.5, 1.5, n_long))
        unit = np.mean(np.diff(t)) ** 3
        row = {}
        _, b0 = _fit(M, t, y, 0.0, "blend")
        for lam_rel in (0.0, 1.0, 1e4):
            c, dt = _fit(M, t, y, lam_rel * unit)
            row[lam_rel] = (dt, bool(np.all(c.converged)), int(np.max(c.iterations)))
        c, dt_none = _fit(M, t, y, None)
        chosen = float(c.lam)
        _, dt_fixed = _fit(M, t, y, chosen)
        _, b1 = _fit(M, t, y, 0.0, "blend")
        row["blend0"] = (b0, b1)
        row["none"] = (dt_none, dt_fixed, chosen / unit)
        # lam = inf (geodesic regression) at the reduced size n_inf
        yi, ti = y[:n_inf], t[:n_inf]
        _, bi = _fit(M, ti, yi, 0.0, "blend")
        c, dti = _fit(M, ti, yi, np.inf)
        row["inf"] = (dti, bi, bool(np.all(c.converged)))
        out["long"][repr(M)] = row
        print(f"  speed {M!r}: done", flush=True)
    for step in (0.05, 0.2):
        for method, batch in batches:
            if quick:
                r = batch_case(method, step, batch)
                r["rss_peak"] = r["rss_before"] = float("nan")
            else:
                cmd = [sys.executable, __file__, "--batch-case", method, str(step), str(batch)]
                try:
                    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600,
                                       env={**os.environ})
                    r = json.loads(p.stdout.strip().splitlines()[-1])
                except Exception as exc:  # a report: record the failure and go on
                    r = {"method": method, "step": step, "batch": batch, "time": float("nan"),
                         "rss_before": float("nan"), "rss_peak": float("nan"),
                         "error": repr(exc)[:200]}
            out["batch_rows"].append(r)
            print(f"  batch {method} {step} {batch}: {r['time']:.2f} s", flush=True)
    return out


# --------------------------------------------------------------------------- report

def _fmt_rec(r):
    keys = ("M", "step", "noise", "lam_rel", "seed", "rng", "n")
    return ", ".join(f"{k}={_lam_txt(r[k]) if k == 'lam_rel' else r[k]}" for k in keys)


def report(args, obj, wrap, ho, sp, elapsed, now):
    L = []
    L += ["# Default method: variational against unrolled and blend", "",
          f"Run {now}; `{args.command}`{' (quick subset)' if args.quick else ''}; "
          f"{elapsed / 60:.1f} min in all.  Machine: a 2-core box shared with other work "
          f"({platform.processor() or platform.machine()}, Python {platform.python_version()}, "
          f"numpy {np.__version__}); timings are noisy, so times are medians or ratios measured "
          "side by side in the same run.  The default call is `make_smoothing_spline(M, t, y, lam)` "
          f"with no `method=` (default: `{manifit.DEFAULT_METHOD}`).", ""]
    targets = []

    # 1.
    s = obj
    L += [f"## 1. Objective (1) on {s['n']} random datasets", "",
          "Reference: the objective of the variational fit (the minimum).  Ratio = objective of "
          "the method / that of the variational fit; scored on 400 points by finite differences; "
          "lam = 0: energy only; lam = inf: scored with 1e4 lam_u.", "",
          "| method | within 1e-3 rel. | <= 1.05x | below the reference (>1e-6 rel.) | worst ratio | "
          "worst dataset | median fit time (ms) |", "|---|---|---|---|---|---|---|"]
    for m in METHODS:
        d = s[m]
        L.append(f"| {m} | {100 * d['within_1e3']:.1f} % | {100 * d['within_105']:.1f} % | "
                 f"{d['below_ref']} | {d['worst']:.4g} | {_fmt_rec(d['worst_rec'])} | "
                 f"{1e3 * d['time']:.1f} |")
    L += ["", "Share within 1e-3 relative of the variational objective, by lam / lam_u:", "",
          "| method | " + " | ".join(_lam_txt(x) for x in s["lam_rels"]) + " |",
          "|---|" + "---|" * len(s["lam_rels"])]
    for m in METHODS:
        L.append(f"| {m} | " + " | ".join(f"{100 * s['by_lam'][m][x]:.1f} %" for x in s["lam_rels"])
                 + " |")
    L += ["", f"- variational: converged (`curve.converged`) on {100 * s['converged']:.1f} %; "
          f"iterations median {s['it_median']:g}, max {s['it_max']} ({_fmt_rec(s['it_max_rec'])}).",
          f"- unrolled: {s['unsettled']} of {s['n']} fits not settled "
          "(`reference_steps[-1] > 1e-6`).",
          f"- datasets where unrolled or blend is lower than the variational objective by more "
          f"than 1e-6 relative: {len(s['lower_than_ref'])}."]
    for ratio, r in s["lower_than_ref"][:8]:
        L.append(f"  - min(unrolled, blend) / variational = {ratio:.6g}: {_fmt_rec(r)}")
    L.append(f"- variational fits not converged: {len(s['not_converged'])}"
             + (" (objective ratio of min(unrolled, blend) / variational given)" if s["not_converged"] else ""))
    for r in s["not_converged"][:12]:
        L.append(f"  - {_fmt_rec(r)}, iterations {r['iterations']}, "
                 f"min(unrolled, blend) / variational {min(r['unrolled'], r['blend']) / r['variational']:.6g}")
    L.append("")
    d = s["variational"]
    targets.append(("objective of the default within 1e-3 of the minimum on >= 99 % of >= 540",
                    s["n"] >= 540 and d["within_1e3"] >= 0.99))
    targets.append(("objective of the default never above 1.05x the minimum", d["worst"] <= 1.05))
    targets.append(("no unsettled default fit (variational converged on every dataset)",
                    s["converged"] == 1.0))

    # 2.
    w = wrap
    L += ["## 2. Wrapping sets", "",
          "Uniform rotations `Rotation.from_rotvec(t step axis)`, 20 keys, axes "
          + ", ".join(np.array2string(a, precision=3) for a in w["axes"])
          + f", times {' and '.join(w['timings'])} (uneven: steps uniform in [0.8, 1.2]), "
          "lam in {0, 1, inf}: max error in rad from the exact curve on 1901 points "
          "(max over axes, times and lam).", "",
          "| rad per key | default | unrolled | blend |", "|---|---|---|---|"]
    for step in w["steps"]:
        L.append(f"| {step} | " + " | ".join(f"{w['rot'][(m, step)]:.2e}"
                                              for m in ("default", "unrolled", "blend")) + " |")
    worst_default = {k: v for k, v in w["rot_worst"].items() if k[0] == "default"}
    L += ["", "Where the default's max is reached (axis index, times, lam): "
          + "; ".join(f"{k[1]} rad: {v}" for k, v in worst_default.items()), ""]
    L += ["Great circle of S^2 traversed three times (40 samples, 0.48 rad apart): max error in rad "
          "on 2000 points.", "", "| lam | default | unrolled | blend |", "|---|---|---|---|"]
    for lam in (0.0, 1.0, np.inf):
        L.append(f"| {_lam_txt(lam)} | " + " | ".join(f"{w['circle'][(m, lam)]:.2e}"
                                                    for m in ("default", "unrolled", "blend")) + " |")
    L += ["", "Small-circle loops at latitude -23 deg, 80 samples at unit times, noise 1e-4 rad, "
          "lam=None: error in degrees from the true point at the same time on a grid 20x finer "
          "than the samples; SciPy = `scipy.interpolate.make_smoothing_spline(t, y[:, j])` per "
          "coordinate, renormalised.", "",
          "| deg per sample | method | median error (deg) | max error (deg) | lam chosen | time (s) |",
          "|---|---|---|---|---|---|"]
    degs = sorted({k[1] for k in w["small"]})
    for deg in degs:
        for m in ("default", "unrolled", "blend", "scipy"):
            med, mx, lam, dt = w["small"][(m, deg)]
            L.append(f"| {deg:g} | {m} | {med:.3g} | {mx:.3g} | "
                     f"{'-' if np.isnan(lam) else f'{lam:.3g}'} | {dt:.2f} |")
    L.append("")
    rot_ok = max(v for k, v in w["rot"].items() if k[0] == "default") <= 1e-9
    circ_ok = max(v for k, v in w["circle"].items() if k[0] == "default") <= 1e-9
    small_ok = all(w["small"][("default", d)][0] <= w["small"][("scipy", d)][0]
                   and w["small"][("default", d)][1] <= w["small"][("scipy", d)][1] for d in degs)
    targets += [("uniform rotations, default call <= 1e-9 rad", rot_ok),
                ("great circle three times, default call <= 1e-9", circ_ok),
                ("small circles lam=None no worse than SciPy (median and max)", small_ok)]

    # 3.
    r = np.array([h["ratio"] for h in ho])
    share = float(np.mean(r <= 1.10))
    wi = int(np.argmax(r))
    L += [f"## 3. lam=None held out ({len(ho)} datasets)", "",
          "Fit on the even-indexed points (lam=None, default method and criterion), scored by the "
          "mean squared distance at the odd-indexed ones; ratio to the best of the 25 fits "
          "lam = lam_u 10^k, k = -6 ... 6 step 0.5, lam_u = mean(h)^3 of the fitted times.  Step = "
          "rad between fitted points (walks: random directions, fixed length; spin: a small circle "
          "with a nodding latitude on S^2, a rotation with a nutation on SO(3)).", "",
          "| subset | datasets | within 1.10x of the best lam | worst ratio | median ratio |",
          "|---|---|---|---|---|"]
    groups = [("all", ho)] + [
        (f"{Mn} {kind} step {st}", [h for h in ho if h["M"] == Mn and h["kind"] == kind
                                    and h["step"] == st])
        for Mn in ("Sphere(2)", "SO(3)") for kind in ("walk", "spin") for st in (0.1, 0.8, 2.0)]
    for name, g in groups:
        if not g:
            continue
        rr = np.array([h["ratio"] for h in g])
        L.append(f"| {name} | {len(g)} | {100 * np.mean(rr <= 1.10):.1f} % | {rr.max():.3g} | "
                 f"{np.median(rr):.3g} |")
    n_exact = sum(h["argmin_exact"] for h in ho)
    n_close = sum(h["argmin_close"] for h in ho)
    L += ["", f"- worst: ratio {r[wi]:.4g} ({', '.join(f'{k}={ho[wi][k]}' for k in ('M', 'kind', 'step', 'noise', 'seed', 'rng', 'm'))}; "
          f"chosen lam = {ho[wi]['lam_rel']:.3g} lam_u, best grid k = {ho[wi]['best_k']:g}).",
          f"- `curve.lam == lams[nanargmin(scores)]` of `curve.lam_search`: {n_exact} of {len(ho)} "
          f"exactly, {n_close} of {len(ho)} to 1e-12 relative.",
          f"- all fits of this section converged: {all(h['conv'] for h in ho)}; median lam=None fit "
          f"time {1e3 * np.median([h['time'] for h in ho]):.0f} ms."]
    for h in [h for h in ho if not h["argmin_close"]][:8]:
        L.append(f"  - lam {h['lam']:.6g} vs argmin {h['argmin_lam']:.6g}: "
                 + ", ".join(f"{k}={h[k]}" for k in ("M", "kind", "step", "noise", "seed", "rng", "m")))
    bad = sorted([h for h in ho if h["ratio"] > 1.10], key=lambda h: -h["ratio"])
    for h in bad[:10]:
        L.append(f"  - ratio {h['ratio']:.3g}: " + ", ".join(
            f"{k}={h[k]}" for k in ("M", "kind", "step", "noise", "seed", "rng", "m"))
            + f"; chosen {h['lam_rel']:.3g} lam_u, best 10^{h['best_k']:g} lam_u")
    L.append("")
    targets += [("lam=None held out within 1.10x of the best grid lam on >= 95 % of >= 200",
                 len(ho) >= 200 and share >= 0.95),
                ("lam=None returns the argmin of its own scores on every dataset", n_close == len(ho))]

    # 4.
    L += [f"## 4. Speed (n = {sp['n']}, random walk step 0.05, uneven times)", "",
          "Ratio = default fit / the blend's lam = 0 fit of the same data (the blend timed before "
          "and after the default fits, the mean of the two).  One fit each.", "",
          "| manifold | lam / lam_u | n | default (s) | blend lam=0 (s) | ratio | converged |",
          "|---|---|---|---|---|---|---|"]
    speed_ok, none_ok = True, True
    for Mn, row in sp["long"].items():
        b = float(np.mean(row["blend0"]))
        for lam_rel in (0.0, 1.0, 1e4):
            dt, conv, _ = row[lam_rel]
            speed_ok &= dt <= 3 * b
            L.append(f"| {Mn} | {lam_rel:g} | {sp['n']} | {dt:.2f} | {b:.2f} | {dt / b:.2f} | {conv} |")
        dti, bi, conv = row["inf"]
        speed_ok &= dti <= 3 * bi and sp["n_inf"] == sp["n"]
        L.append(f"| {Mn} | inf | {sp['n_inf']} | {dti:.2f} | {bi:.2f} | {dti / bi:.2f} | {conv} |")
    L += ["", "lam=None against a fixed-lam default fit at the lam it chose:", "",
          "| manifold | n | lam=None (s) | fixed (s) | ratio | lam chosen / lam_u |",
          "|---|---|---|---|---|---|"]
    for Mn, row in sp["long"].items():
        dn, df, lr = row["none"]
        none_ok &= dn <= 5 * df
        L.append(f"| {Mn} | {sp['n']} | {dn:.2f} | {df:.2f} | {dn / df:.2f} | {lr:.3g} |")
    L += ["", "Batches of SO(3) curves x 20 points (y of shape (20, batch, 3, 3)), random walks, "
          "lam = 0.1, each fit in a fresh process: time of the fit, peak resident memory of the "
          "process (ru_maxrss, imports and data included) and its rise over the fit.  The default "
          "is measured at reduced batch sizes (a batch of 1e5 takes far more than 3 minutes, see the "
          "scaling between the two sizes); the blend also at 1e5.", "",
          "| step | method | batch | time (s) | us per curve | peak RSS (MB) | rise during the fit (MB) | note |",
          "|---|---|---|---|---|---|---|---|"]
    batch_ok = any(b["method"] == "variational" and b["batch"] >= 100000 for b in sp["batch_rows"])
    for b in sp["batch_rows"]:
        note = b.get("error", "")
        if "converged" in b:
            note = f"converged {100 * b['converged']:.1f} %, max iterations {b['it_max']}"
        L.append(f"| {b['step']} | {b['method']} | {b['batch']} | {b['time']:.2f} | "
                 f"{1e6 * b['time'] / b['batch']:.0f} | {b['rss_peak']:.0f} | "
                 f"{b['rss_peak'] - b['rss_before']:.0f} | {note} |")
        if b["method"] == "variational":
            batch_ok &= b["time"] <= 3 and b["rss_peak"] <= 1024
    L.append("")
    targets += [(f"default fit <= 3x the blend's lam = 0 fit at n = 1e5, lam in {{0, 1, 1e4, inf}} "
                 f"(inf measured at n = {sp['n_inf']})", speed_ok),
                ("lam=None <= 5x a fixed-lam fit", none_ok),
                ("batch 1e5 x 20 SO(3) at 0.05 and 0.2: <= 3 s and <= 1 GB", batch_ok)]

    L += ["## Targets of issue 22", "", "| target | met |", "|---|---|"]
    for name, ok in targets:
        L.append(f"| {name} | {'yes' if ok else 'no'}{' (quick subset)' if args.quick else ''} |")
    L.append("")
    return "\n".join(L)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a small subset (under a minute)")
    ap.add_argument("--no-write", action="store_true", help="do not write the results file")
    ap.add_argument("--save-raw", metavar="PATH", help="also pickle the raw results to PATH")
    ap.add_argument("--from-raw", metavar="PATH", help="only rewrite the report from a pickle")
    ap.add_argument("--batch-case", nargs=3, metavar=("METHOD", "STEP", "BATCH"),
                    help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.batch_case:
        m, st, b = args.batch_case
        print(json.dumps(batch_case(m, float(st), int(b))))
        return 0
    args.command = "PYTHONPATH=src python benchmarks/default_method.py" + (" --quick" if args.quick else "")
    if args.from_raw:
        import pickle
        raw = pickle.loads(Path(args.from_raw).read_bytes())
        args.quick = raw["quick"]
        args.command = raw["command"]
        text = report(args, raw["obj"], raw["wrap"], raw["ho"], raw["sp"], raw["elapsed"],
                      raw["date"])
        print(text)
        if not args.quick and not args.no_write:
            RESULTS.parent.mkdir(parents=True, exist_ok=True)
            RESULTS.write_text(text)
        return 0
    t0 = time.perf_counter()
    _warm()
    print(f"warm-up {time.perf_counter() - t0:.1f} s", flush=True)
    t1 = time.perf_counter()
    obj = summarize_objective(objective_set(args.quick))
    print(f"objective set {time.perf_counter() - t1:.1f} s", flush=True)
    t1 = time.perf_counter()
    wrap = wrapping_sets(args.quick)
    print(f"wrapping sets {time.perf_counter() - t1:.1f} s", flush=True)
    t1 = time.perf_counter()
    ho = held_out(args.quick)
    print(f"held out {time.perf_counter() - t1:.1f} s", flush=True)
    t1 = time.perf_counter()
    if args.quick:
        sp = speed(True, 1000, 500, [("variational", 100), ("blend", 100)])
    else:
        sp = speed(False, 100000, 10000, [("variational", 2000), ("variational", 5000),
                                          ("blend", 5000), ("blend", 100000)])
    print(f"speed {time.perf_counter() - t1:.1f} s", flush=True)
    elapsed = time.perf_counter() - t0
    date = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    if args.save_raw:
        import pickle
        Path(args.save_raw).write_bytes(pickle.dumps(
            {"quick": args.quick, "command": args.command, "obj": obj, "wrap": wrap, "ho": ho,
             "sp": sp, "elapsed": elapsed, "date": date}))
    text = report(args, obj, wrap, ho, sp, elapsed, date)
    print(text)
    if not args.quick and not args.no_write:
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        RESULTS.write_text(text)
        print(f"written {RESULTS}")
    return 0


if __name__ == "__main__":
    try:
        main()
    except Exception as exc:  # a report: never a failing exit status
        import traceback
        traceback.print_exc()
        print(f"benchmark stopped: {exc!r}")
    sys.exit(0)
