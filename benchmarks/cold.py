"""Cold start of the compiled kernels, one family at a time.

``python benchmarks/cold.py`` runs, in this process, the first call of each
user action that brings in a family of kernels (the maps of a manifold, a fit's
lift and engine, one method's evaluation, its derivative, the development of
the unrolled fit and of ``lam=None``) and prints one line per action: its wall
time in seconds.  Run it with an empty ``NUMBA_CACHE_DIR`` to time the
compilation, and again with the same directory to time the loading from the
cache (``benchmarks/run.py`` does both).  The first line is numba's own start
(its first compilation of a trivial function, and the import of the kernel
modules: ``manifit.kernels.load()``, so that every action takes the kernels however
small), which any first kernel pays once.
``python benchmarks/cold.py S^2 R^3`` runs only the actions of those spaces (the
families share helpers: a space timed alone pays for its own).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))


def actions():
    """(label, callable) pairs, in the order a session meets them."""
    import manifit
    from manifit.manifolds import SO, Euclidean, Quaternions, Sphere

    rng = np.random.default_rng(0)
    out = []
    t = np.arange(10.0)
    s = np.linspace(0, 9, 1000)
    for name, M in (("SO(3)", SO(3)), ("S^2", Sphere(2)), ("Quaternions", Quaternions())):
        p = M.random_point(rng, size=10)
        v = M.random_tangent(p, rng, 0.3)
        a = np.linspace(0, 1, 10).reshape((10,) + (1,) * M.point_ndim)
        box = {"M": M, "p": p, "v": v, "a": a}     # the data "y" are made by the maps

        def maps(b=box):
            M = b["M"]
            M.exp(b["p"], b["v"]), M.log(b["p"], b["p"]), M.dist(b["p"], b["p"])
            b["y"] = M.exp(b["p"][0], b["a"] * b["v"][0])

        out += [
            (f"{name} exp + log + dist", maps),
            (f"{name} transport", lambda b=box: b["M"].transport(b["p"], b["p"], b["v"])),
            (f"{name} interpolating fit (blend)", lambda b=box: b.setdefault(
                "c", manifit.make_interp_spline(b["M"], t, b["y"], method="blend"))),
            (f"{name} blend evaluation", lambda b=box: b["c"](s)),
            (f"{name} blend derivative", lambda b=box: b["c"](s, 1)),
            (f"{name} lam=None fit (blend)", lambda b=box: manifit.make_smoothing_spline(
                b["M"], t, b["y"], progress=False, method="blend")),
            (f"{name} unrolled fit", lambda b=box: b.setdefault(
                "u", manifit.make_smoothing_spline(b["M"], t, b["y"], lam=0.1,
                                                   method="unrolled"))),
        ]
        out += [
            (f"{name} default fit ({manifit.DEFAULT_METHOD})", lambda b=box: b.setdefault(
                "d", manifit.make_smoothing_spline(b["M"], t, b["y"], lam=0.1))),
            (f"{name} default evaluation", lambda b=box: b["d"](s)),
        ]
        for meth in ("bezier", "bl1", "bl2", "tangent"):
            out.append((f"{name} {meth} fit + evaluation",
                        lambda b=box, m=meth: manifit.make_smoothing_spline(
                            b["M"], t, b["y"], lam=0.1, method=m)(s)))
    E = Euclidean(3)
    box = {"y": rng.normal(size=(10, 3))}
    out += [
        ("R^3 interpolating fit", lambda b=box: b.setdefault(
            "c", manifit.make_interp_spline(E, t, b["y"]))),
        ("R^3 evaluation", lambda b=box: b["c"](s)),
        ("R^3 smoothing fit lam=None", lambda b=box: manifit.make_smoothing_spline(
            E, t, b["y"])),
    ]
    return out


def main(argv=None):
    import warnings

    spaces = sys.argv[1:] if argv is None else argv

    warnings.simplefilter("ignore")
    t0 = time.perf_counter()
    from numba import njit

    njit(lambda x: x + 1)(1.0)
    import manifit

    manifit.kernels.load()      # every action on the kernels, however small
    print(f"{time.perf_counter() - t0:.4f}\tnumba start (first compilation of anything)")
    for label, fn in actions():
        if spaces and not any(label.startswith(x + " ") for x in spaces):
            continue
        t0 = time.perf_counter()
        fn()
        print(f"{time.perf_counter() - t0:.4f}\t{label}", flush=True)


if __name__ == "__main__":
    main()
