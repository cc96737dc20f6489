"""Fits on SO(n), n = 4 and 5 (NumPy path, no kernels): 10 points 0.5 rad from
a random rotation, lam = 0.1, the default method and ``method="blend"``, the
median of repeated fits after a first call; against the reference through
SciPy's ``expm`` / ``logm`` one matrix at a time with finite-difference
differentials (the implementation before the batched closed forms), side by
side in the same process.  Run::

    PYTHONPATH=src python benchmarks/so_n.py [--reference]

(``--reference`` times the SciPy path too: minutes for the default method).
"""

import sys
import time

import numpy as np
import scipy.linalg

import manifit
from manifit.manifolds import SO


class ScipySO(SO):
    """SO(n) through SciPy's matrix functions, finite-difference differentials."""

    def _expm(self, omega):
        return scipy.linalg.expm(omega)

    def _logm(self, r):
        flat = r.reshape((-1,) + self.point_shape)
        out = np.array([np.real(scipy.linalg.logm(m)) for m in flat])
        return (0.5 * (out - np.swapaxes(out, -1, -2))).reshape(r.shape)

    def jacobi(self):
        return None


def _median_fit(M, t, y, method, repeats):
    kw = {} if method is None else {"method": method}
    manifit.make_smoothing_spline(M, t, y, lam=0.1, **kw)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        manifit.make_smoothing_spline(M, t, y, lam=0.1, **kw)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main(reference=False, repeats=7):
    for n in (4, 5):
        rng = np.random.default_rng(0)
        M = SO(n)
        p = M.random_point(rng)
        y = np.array([M.exp(p, M.random_tangent(p, rng, 0.5)) for _ in range(10)])
        t = np.arange(10.0)
        for method in (None, "blend"):
            now = _median_fit(M, t, y, method, repeats)
            line = f"SO({n}) {method or manifit.DEFAULT_METHOD:12s} {now * 1e3:9.1f} ms"
            if reference:
                ref = _median_fit(ScipySO(n), t, y, method, 1)
                line += f"   SciPy reference {ref:8.2f} s   ratio {ref / now:7.0f}x"
            print(line, flush=True)


if __name__ == "__main__":
    main(reference="--reference" in sys.argv)
