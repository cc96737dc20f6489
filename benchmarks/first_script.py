"""A user's first script: each action in a fresh process, as a new user meets it.

``python benchmarks/first_script.py`` runs every script below twice in a new Python
process: first with an empty numba cache (a fresh install), then with the cache
that run left (every later session).  Each prints the seconds of ``import
manifit`` and of the action after it; the table gives both runs side by side.
``benchmarks/cold.py`` times the kernels family by family in one process; this
times what a script waits for (each script with its own empty cache), imports and compilation included.
``python benchmarks/first_script.py NAME ...`` runs only the named scripts.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

_HEAD = """
import time
t0 = time.perf_counter()
import numpy as np
import manifit
from manifit.manifolds import SO, Euclidean, Sphere, SE3
t1 = time.perf_counter()
t = np.arange({n}.0)
a = 0.3 * t
S2 = Sphere(2)
y_s2 = S2.exp(np.array([0, 0, 1.0]), 0.4 * np.stack([np.cos(a), np.sin(a), 0 * a], -1))
gen = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 0.0]])
y_so3 = SO(3).exp(np.eye(3), a[:, None, None] * gen)
"""

_TAIL = """
print(f"{t1 - t0:.4f} {time.perf_counter() - t1:.4f}")
"""

#: name: (number of data, the action)
SCRIPTS = {
    "SO(3) interpolation, 5 rotations": (5, "manifit.make_interp_spline(SO(3), t, y_so3)"),
    "SO(3) fit + 100 values + rates": (5, (
        "c = manifit.make_smoothing_spline(SO(3), t, y_so3, lam=1.0)\n"
        "c(np.linspace(0, 4, 100)); manifit.angular_velocity(c, np.linspace(0, 4, 100))")),
    "S^2 fit, lam = 1, 20 points": (20, "manifit.make_smoothing_spline(S2, t, y_s2, lam=1.0)"),
    "S^2 fit, lam = None, 20 points": (20, (
        "manifit.make_smoothing_spline(S2, t, y_s2, progress=False)")),
    "S^2 blend fit, 20 points": (20, (
        "manifit.make_smoothing_spline(S2, t, y_s2, lam=1.0, method='blend')")),
    "R^3 fit, lam = None, 20 points": (20, (
        "manifit.make_smoothing_spline(Euclidean(3), t, np.c_[t, t ** 2, np.sin(t)])")),
    "SE(3) fit, 10 poses": (10, (
        "p = np.zeros((10, 4, 4)); p[:, :3, :3] = y_so3; p[:, :3, 3] = np.c_[t, t, t]; "
        "p[:, 3, 3] = 1\nmanifit.make_smoothing_spline(SE3(), t, p, lam=1.0)")),
    "SO(3) evaluation of 1e5 times": (5, (
        "c = manifit.make_interp_spline(SO(3), t, y_so3, method='blend')\n"
        "c(np.linspace(0, 4, 100000))")),
}


def run(names=None):
    """``{name: ((import, action) empty cache, (import, action) warm cache)}``."""
    out = {}
    for name in names or list(SCRIPTS):
        n, action = SCRIPTS[name]
        code = _HEAD.format(n=n) + action + _TAIL
        pair = []
        with tempfile.TemporaryDirectory() as cache:      # one empty cache a script
            env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONWARNINGS="ignore")
            for _ in range(2):
                res = subprocess.run([sys.executable, "-c", code], env=env, text=True,
                                     capture_output=True, cwd=Path(__file__).parents[1])
                if res.returncode:
                    raise RuntimeError(f"{name}: {res.stderr}")
                pair.append(tuple(float(x) for x in res.stdout.split()[-2:]))
        out[name] = pair
    return out


def main(argv=None):
    names = sys.argv[1:] if argv is None else argv
    print(f"{'first script':<36} {'empty cache: import, action':>28} "
          f"{'warm cache: import, action':>28}")
    for name, ((i0, a0), (i1, a1)) in run(names or None).items():
        print(f"{name:<36} {i0:13.2f} s {a0:10.2f} s {i1:13.2f} s {a1:10.2f} s", flush=True)


if __name__ == "__main__":
    main()
