"""Which method should be the default: ``"unrolled"`` against ``"blend"`` on random data.

Datasets: S^2, SO(3), SPD(3); dense (step 0.1) and spread (step 0.8) random
walks of 8 to 30 points with uneven times; exact and noisy (0.05); lam in
{0, 1e-2, 1, 1e2, inf} times lam_u; 9 seeds each (540), plus the uniform spin
(20 keys 0.3 / 0.6 / 1.0 rad apart) and the great circle traversed twice.

Score: the objective (1), ``sum w d^2(B(t_i), y_i) + lam int |D^2 B|^2`` with
the integral by finite differences on 400 points; at lam = 0 (both interpolate)
the energy alone; at lam = inf the objective with lam = 1e4 lam_u.  Reports the
share of datasets where the unrolled objective is <= the blend's (1e-9
relative slack), the unsettled fits (last reference step > 1e-6 after the
default 3 updates), and the spin and circle errors.

Run: ``python benchmarks/default_method.py`` (a few minutes on 2 cores).
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import manifit  # noqa: E402
from manifit._diagnostics import mean_squared_acceleration  # noqa: E402
from manifit.manifolds import SO, SPD, Sphere  # noqa: E402


def _walk(M, rng, n, step):
    p = M.random_point(rng)
    out = [p]
    for _ in range(n - 1):
        p = M.exp(p, M.random_tangent(p, rng, step))
        out.append(p)
    return np.array(out)


def _objective(M, c, t, y, lam, unit):
    fit = float(np.sum(M.dist(c(t), y) ** 2))
    acc = float(mean_squared_acceleration(c, 400))
    if lam == 0:
        return acc
    return fit + (1e4 * unit if np.isinf(lam) else lam) * acc


def main():
    rows = []
    unsettled = 0
    worst = []
    for M in (Sphere(2), SO(3), SPD(3)):
        for step in (0.1, 0.8):
            for noise in (0.0, 0.05):
                for lam_rel in (0.0, 1e-2, 1.0, 1e2, np.inf):
                    for seed in range(9):
                        rng = np.random.default_rng(seed + 100 * len(rows))
                        n = int(rng.integers(8, 31))
                        t = np.cumsum(rng.uniform(0.5, 1.5, n))
                        y = _walk(M, rng, n, step)
                        if noise:
                            y = M.exp(y, M.random_tangent(y, rng, noise))
                        unit = np.mean(np.diff(t)) ** 3
                        lam = lam_rel * unit
                        with warnings.catch_warnings():
                            warnings.simplefilter("ignore")
                            cu = manifit.make_smoothing_spline(M, t, y, lam=lam, method="unrolled")
                            cb = manifit.make_smoothing_spline(M, t, y, lam=lam, method="blend")
                        ou, ob = _objective(M, cu, t, y, lam, unit), _objective(M, cb, t, y, lam, unit)
                        steps = cu.reference_steps
                        if len(steps) and steps[-1] > 1e-6:
                            unsettled += 1
                        rows.append(ou <= ob * (1 + 1e-9) + 1e-14)
                        worst.append((ou / max(ob, 1e-300), repr(M), step, noise, lam_rel, seed))
    from scipy.spatial.transform import Rotation
    spin = []
    for step in (0.3, 0.6, 1.0):
        axis = np.array([0.0, 0.6, 0.8])
        R = Rotation.from_rotvec(np.outer(np.arange(20) * step, axis)).as_matrix()
        s = np.linspace(0, 19, 381)
        ref = Rotation.from_rotvec(np.outer(s * step, axis)).as_matrix()
        for lam in (0.0, 1.0, np.inf):
            c = manifit.make_smoothing_spline(SO(3), np.arange(20.0), R, lam=lam, method="unrolled")
            spin.append(float(np.max(SO(3).dist(c(s), ref))))
    a = np.linspace(0, 4 * np.pi, 30)
    y = np.stack([np.cos(a), np.sin(a), 0 * a], -1)
    s = np.linspace(0, 29, 300)
    aa = s * 4 * np.pi / 29
    circle = []
    for lam in (0.0, 1.0, np.inf):
        c = manifit.make_smoothing_spline(Sphere(2), np.arange(30.0), y, lam=lam, method="unrolled")
        circle.append(float(np.max(Sphere(2).dist(c(s), np.stack([np.cos(aa), np.sin(aa), 0 * aa], -1)))))
    share = float(np.mean(rows))
    print(f"datasets: {len(rows)}; unrolled objective <= blend's on {100 * share:.1f} %")
    print(f"unsettled unrolled fits (last step > 1e-6 after 3 updates): {unsettled}")
    worst.sort(reverse=True)
    print("worst ratios unrolled / blend:", [(f"{w[0]:.3g}",) + w[1:] for w in worst[:5]])
    print(f"uniform spin, max error over lam in (0, 1, inf): {max(spin):.2e}")
    print(f"great circle twice, max error over lam in (0, 1, inf): {max(circle):.2e}")
    ok = share >= 0.95 and unsettled == 0 and max(spin) <= 1e-10 and max(circle) <= 1e-10
    print("default 'unrolled' criterion met:", ok)
    return ok


if __name__ == "__main__":
    main()
