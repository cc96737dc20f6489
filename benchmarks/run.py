"""manifit benchmarks: one table of medians and ratios, measured side by side.

Run ``make bench`` (or ``python benchmarks/run.py [--quick]``).  Every row times
manifit and, where one exists, a peer (SciPy) in the same process, and reports
the median of several repeats and the ratio peer / manifit (> 1: manifit faster).
Peak memory is the largest traced allocation during the timed call (tracemalloc,
which sees NumPy's buffers).  The "numpy ms" column is manifit again with the
compiled kernels switched off (``manifit.set_kernels(False)``), and "x kern" the
speed-up of the kernels over it; the first rows time the kernels' cold start
(compilation into an empty cache) and their first call from the cache.
"""

from __future__ import annotations

import argparse
import gc
import os
import subprocess
import tempfile
import statistics
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import manifit  # noqa: E402
from manifit.manifolds import SO, Euclidean, Sphere  # noqa: E402

ROWS = []


def timeit(fn, repeat=3, memory=False):
    """Median wall time of `fn()` over `repeat` runs (and the peak memory of one)."""
    times = []
    for _ in range(repeat):
        gc.collect()
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    peak = None
    if memory:
        gc.collect()
        tracemalloc.start()
        fn()
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return statistics.median(times), peak


def row(name, ours, peer=None, peer_name="", extra="", memory=None, plain=None):
    """One line: manifit (kernels on), manifit on the NumPy path (`plain`), the peer."""
    ratio = f"{peer / ours:8.2f}" if peer else "        "
    gain = f"{plain / ours:7.2f}" if plain else "       "
    mem = f"{memory / 2**20:9.1f}" if memory is not None else "         "
    line = (f"{name:<52}{ours * 1e3:12.1f}{(plain or 0) * 1e3:12.1f} {gain}"
            f"{(peer or 0) * 1e3:12.1f}  {ratio}  {mem}  {peer_name:<24}{extra}")
    ROWS.append(line)
    print(line, flush=True)


def plain_time(fn, repeat):
    """Median time of `fn()` on the NumPy path (kernels switched off)."""
    old = manifit.set_kernels(False)
    try:
        return timeit(fn, repeat)[0]
    finally:
        manifit.set_kernels(old)


def bench_kernels_cold():
    """Cold start of the kernels, family by family (``benchmarks/cold.py``): the first
    call of each action compiling into an empty numba cache, then loading from it."""
    script = str(Path(__file__).resolve().with_name("cold.py"))
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        runs = []
        for _ in range(2):
            res = subprocess.run([sys.executable, script], env=env, capture_output=True,
                                 text=True)
            if res.returncode:
                print(res.stderr, flush=True)
                return
            runs.append([line.split("\t") for line in res.stdout.splitlines()])
    for (cold, label), (cached, _) in zip(*runs):
        line = (f"kernels: {label:<40} compile {float(cold) * 1e3:9.1f} ms   "
                f"from cache {float(cached) * 1e3:8.1f} ms")
        ROWS.append(line)
        print(line, flush=True)


def _walk(M, n, rng, step=0.02):
    """A smooth-ish random path of n points (random walk in rotation/direction)."""
    if isinstance(M, Sphere):
        a = np.cumsum(rng.normal(0, step, (n, 2)), axis=0)
        return np.stack([np.cos(a[:, 0]) * np.cos(a[:, 1]), np.cos(a[:, 0]) * np.sin(a[:, 1]),
                         np.sin(a[:, 0])], -1)
    from scipy.spatial.transform import Rotation
    return Rotation.from_rotvec(np.cumsum(rng.normal(0, step, (n, 3)), axis=0)).as_matrix()


def bench_euclidean(sizes, repeat):
    from scipy.interpolate import CubicSpline, make_smoothing_spline

    rng = np.random.default_rng(0)
    for n in sizes:
        t = np.cumsum(rng.uniform(0.5, 1.5, n))
        y = rng.standard_normal((n, 3))
        ours, mem = timeit(lambda: manifit.make_smoothing_spline(Euclidean(3), t, y, lam=1.0),
                           repeat, memory=True)
        peer, _ = timeit(lambda: make_smoothing_spline(t, y, lam=1.0), repeat)
        plain = plain_time(lambda: manifit.make_smoothing_spline(Euclidean(3), t, y, lam=1.0),
                           repeat)
        row(f"R^3 smoothing fit, n={n:.0e}, lam=1", ours, peer, "make_smoothing_spline", memory=mem,
            plain=plain)
        ours, _ = timeit(lambda: manifit.make_interp_spline(Euclidean(3), t, y), repeat)
        peer, _ = timeit(lambda: CubicSpline(t, y, bc_type="natural"), repeat)
        plain = plain_time(lambda: manifit.make_interp_spline(Euclidean(3), t, y), repeat)
        row(f"R^3 interpolation fit, n={n:.0e}", ours, peer, "CubicSpline(natural)", plain=plain)
    # evaluation of the last interpolant and its derivatives at 10 times per knot
    c = manifit.make_interp_spline(Euclidean(3), t, y)
    ref = CubicSpline(t, y, bc_type="natural")
    s = np.sort(rng.uniform(t[0], t[-1], 10 * n))
    for nu in (0, 1, 2):
        ours, _ = timeit(lambda: c(s, nu), repeat)
        peer, _ = timeit(lambda: ref(s, nu), repeat)
        plain = plain_time(lambda: c(s, nu), repeat)
        row(f"R^3 evaluation nu={nu}, {10 * n:.0e} times", ours, peer, "CubicSpline(s, nu)",
            plain=plain)


def bench_boundary(sizes, repeat):
    """End conditions (``bc_type``): R^3 interpolation against ``CubicSpline`` with
    the same ``bc_type``, and the blend on S^2 with a closed loop (periodic) against
    the same fit with natural ends (the cost of the correction)."""
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(0)
    for n in sizes:
        t = np.cumsum(rng.uniform(0.5, 1.5, n))
        y = rng.standard_normal((n, 3))
        y[-1] = y[0]
        for bc in ("not-a-knot", "periodic"):
            ours, _ = timeit(lambda: manifit.make_interp_spline(Euclidean(3), t, y, bc_type=bc),
                             repeat)
            peer, _ = timeit(lambda: CubicSpline(t, y, bc_type=bc), repeat)
            row(f"R^3 interpolation fit, n={n:.0e}, {bc}", ours, peer, f"CubicSpline({bc})")
    n = sizes[-1] // 10
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    a = 2 * np.pi * 5 * (t - t[0]) / (t[-1] - t[0])
    r = 0.6 + 0.2 * np.sin(2 * a)
    y = np.stack([np.sin(r) * np.cos(a), np.sin(r) * np.sin(a), np.cos(r)], -1)
    y[-1] = y[0]
    S2 = Sphere(2)
    manifit.make_interp_spline(S2, t[:300], y[:300])        # the kernels compiled, not timed
    ours, _ = timeit(lambda: manifit.make_interp_spline(S2, t, y, bc_type="periodic"), repeat)
    peer, _ = timeit(lambda: manifit.make_interp_spline(S2, t, y), repeat)
    row(f"S^2 blend interpolation, n={n:.0e}, periodic", ours, peer, "manifit, natural ends")


def bench_so3(keys, m_eval, repeat):
    from scipy.spatial.transform import Rotation, RotationSpline

    rng = np.random.default_rng(1)
    for n in keys:
        r = Rotation.from_rotvec(np.cumsum(rng.normal(0, 0.15, (n, 3)), axis=0))
        t = np.arange(float(n))
        s = np.linspace(0, n - 1, m_eval)
        ours, _ = timeit(lambda: manifit.make_interp_spline(SO(3), t, r), repeat)
        peer, _ = timeit(lambda: RotationSpline(t, r), repeat)
        plain = plain_time(lambda: manifit.make_interp_spline(SO(3), t, r), repeat)
        row(f"SO(3) interpolation fit ({manifit.DEFAULT_METHOD}), {n} keys", ours, peer,
            "RotationSpline", plain=plain)
        rs = RotationSpline(t, r)
        peer, _ = timeit(lambda: rs(s), repeat)
        for method in ("blend", "unrolled"):
            c = manifit.make_interp_spline(SO(3), t, r, method=method)
            ours, mem = timeit(lambda: c(s), repeat, memory=True)
            plain = plain_time(lambda: c(s), repeat)
            row(f"SO(3) {method} eval, {n} keys, {m_eval:.0e} times", ours, peer,
                "RotationSpline", memory=mem, plain=plain)
        for method in (manifit.DEFAULT_METHOD, "blend"):
            # body angular velocity: one compiled pass, as RotationSpline(t, r)(s, 1)
            c = manifit.make_interp_spline(SO(3), t, r, method=method)
            peer, _ = timeit(lambda: rs(s, 1), repeat)
            ours, mem = timeit(lambda: c.angular_velocity(s), repeat, memory=True)
            plain = plain_time(lambda: c.angular_velocity(s), repeat)
            row(f"SO(3) {method} angular velocity, {n} keys, {m_eval:.0e}", ours, peer,
                "RotationSpline(s, 1)", memory=mem, plain=plain)


def bench_sphere_fit(sizes, repeat):
    rng = np.random.default_rng(2)
    M = Sphere(2)
    for lam in (0.0, 1.0):
        times = []
        for n in sizes:
            y = _walk(M, n, rng)
            t = np.arange(float(n))
            def fit(y=y, t=t):
                return manifit.make_smoothing_spline(M, t, y, lam=lam, method="blend")

            ours, mem = timeit(fit, repeat, memory=n == sizes[-1])
            times.append(ours)
            plain = plain_time(fit, repeat)
            row(f"S^2 blend fit, n={n:.0e}, lam={lam:g}", ours, memory=mem, plain=plain)
        if len(sizes) > 1:
            slope = np.polyfit(np.log(sizes), np.log(times), 1)[0]
            ROWS.append(f"    fitted exponent of time against n (lam={lam:g}): {slope:.2f}")
            print(ROWS[-1], flush=True)


def bench_eval_floor(m_eval, repeat):
    """Evaluation throughput per method, and its ratio to the exp/log calls alone."""
    rng = np.random.default_rng(3)
    for M in (Sphere(2), SO(3)):
        n = 50
        y = _walk(M, n, rng, 0.1)
        t = np.arange(float(n))
        s = np.linspace(0, n - 1, m_eval)
        ref = y[np.minimum(s.astype(int), n - 1)]
        v = M.log(ref, y[np.minimum(s.astype(int) + 1, n - 1)]) * 0.3
        q = M.exp(ref, v)
        t_exp = plain_time(lambda: M.exp(ref, v), repeat)
        t_log = plain_time(lambda: M.log(ref, q), repeat)
        for method, (ne, nl) in {"blend": (3, 1), "unrolled": (3, 1), "bezier": (6, 6),
                                 "bl1": (6, 4), "bl2": (3, 1), "tangent": (1, 0)}.items():
            c = manifit.make_smoothing_spline(M, t, y, lam=0.1, method=method)
            ours, _ = timeit(lambda: c(s), repeat)
            plain = plain_time(lambda: c(s), repeat)
            floor = ne * t_exp + nl * t_log
            row(f"{M!r} eval {method}, {m_eval:.0e} times", ours, plain=plain,
                extra=f"{m_eval / ours / 1e6:.2f} M points/s; NumPy path at {plain / floor:.2f} "
                      "x exp/log floor")


def bench_batch(B, repeat):
    rng = np.random.default_rng(4)
    M = SO(3)
    n = 20
    from scipy.spatial.transform import Rotation
    base = Rotation.random(B, random_state=5)
    steps = Rotation.from_rotvec(rng.normal(0, 0.1, (n, B, 3)).reshape(-1, 3))
    y = np.empty((n, B, 3, 3))
    cur = base
    for i in range(n):
        cur = cur * Rotation.from_rotvec(rng.normal(0, 0.1, (B, 3)))
        y[i] = cur.as_matrix()
    del steps
    t = np.arange(float(n))
    for method in ("blend", manifit.DEFAULT_METHOD):
        def fit(method=method):
            return manifit.make_smoothing_spline(M, t, y, lam=0.1, method=method)

        ours, mem = timeit(fit, repeat, memory=True)
        # (the default's NumPy path on 1e5 curves takes many minutes: not timed)
        plain = plain_time(fit, repeat) if method == "blend" else None
        row(f"SO(3) batch fit ({method}), {B:.0e} curves of {n} points", ours, memory=mem,
            plain=plain, extra=f"{B / ours:.0f} curves/s")


def bench_variational(n, repeat):
    """The variational minimiser against the unrolled spline of the same data (S^2)."""
    import warnings

    from manifit.methods.variational import objective_value

    rng = np.random.default_rng(6)
    M = Sphere(2)
    y = _walk(M, n, rng)
    t = np.arange(float(n))
    fit = lambda method: manifit.make_smoothing_spline(M, t, y, lam=1.0, method=method)  # noqa: E731
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", manifit.ManifitWarning)
        fit("variational")                    # the kernels loaded: not the first call
        ours, mem = timeit(lambda: fit("variational"), repeat, memory=True)
        peer, _ = timeit(lambda: fit("unrolled"), repeat)
        c, u = fit("variational"), fit("unrolled")
    gap = float(objective_value(u, t, y) / objective_value(c, t, y) - 1)
    row(f"S^2 variational fit, n={n:.0e}, lam=1", ours, peer, "unrolled (same data)",
        extra=f"E_unrolled / E_variational - 1 = {gap:.2e}; gradient {float(c.gradient):.1e}",
        memory=mem)


def bench_gcv(quick):
    path = Path(__file__).with_name("bench_gcv.py")
    if not path.exists():
        return
    import importlib.util
    spec = importlib.util.spec_from_file_location("bench_gcv", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    if hasattr(mod, "run"):
        for r in mod.run(quick=quick):
            line = ("  ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                              for k, v in r.items()) if isinstance(r, dict) else str(r))
            ROWS.append(line)
            print(line, flush=True)


def bench_unrolled(sizes, repeat):
    """Unrolled fits (developed lift) against the blend's lam=0 fit of the same
    data (peer column: ratio > 1/3 meets the "<= 3x" target), and lam=None
    against a fixed-lam fit of the same method (unrolled and blend); fitted
    exponent across sizes."""
    rng = np.random.default_rng(7)
    for M in (Sphere(2), SO(3)):
        times = {}
        for n in sizes:
            t = np.arange(float(n))
            y = _walk(M, n, rng)
            base, _ = timeit(lambda: manifit.make_smoothing_spline(M, t, y, lam=0.0,
                                                                   method="blend"), repeat)
            for lam in (0.0, 1.0, 1e4, np.inf):
                ours, _ = timeit(lambda: manifit.make_smoothing_spline(
                    M, t, y, lam=lam, method="unrolled"), repeat)
                times.setdefault(lam, []).append(ours)
                row(f"unrolled {M!r} n={n} lam={lam:g}", ours, base, "blend lam=0")
            none, _ = timeit(lambda: manifit.make_smoothing_spline(
                M, t, y, method="unrolled", progress=False), 1)
            lam_c = manifit.make_smoothing_spline(M, t, y, method="unrolled", progress=False).lam
            fixed, _ = timeit(lambda: manifit.make_smoothing_spline(
                M, t, y, lam=lam_c, method="unrolled"), repeat)
            row(f"unrolled {M!r} n={n} lam=None", none, fixed, "unrolled fixed lam",
                extra=f"(target ratio >= 0.2)")
            none, _ = timeit(lambda: manifit.make_smoothing_spline(M, t, y, progress=False), 1)
            lam_c = manifit.make_smoothing_spline(M, t, y, progress=False).lam
            fixed, _ = timeit(lambda: manifit.make_smoothing_spline(M, t, y, lam=lam_c), repeat)
            row(f"blend {M!r} n={n} lam=None", none, fixed, "blend fixed lam",
                extra=f"(target ratio >= 0.2)")
        if len(sizes) > 1:
            for lam, ts in times.items():
                k = np.log(ts[-1] / ts[0]) / np.log(sizes[-1] / sizes[0])
                print(f"  exponent unrolled {M!r} lam={lam:g}: {k:.2f}")


def main(argv=None):
    # throughput on the compiled path: the kernels loaded before the first row (a
    # process that has not loaded them takes the NumPy path for small work)
    manifit.kernels.load()
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes (a smoke run)")
    args = ap.parse_args(argv)
    q = args.quick
    repeat = 1 if q else 3
    print(f"{'case':<52}{'manifit ms':>12}{'numpy ms':>12} {'x kern':>7}{'peer ms':>12}  "
          f"{'ratio':>8}  {'peak MiB':>9}  peer")
    bench_kernels_cold()
    bench_euclidean([1000, 3000] if q else [1000, 10000, 100000], repeat)
    bench_boundary([1000, 3000] if q else [1000, 100000], repeat)
    bench_so3([100] if q else [100, 10000], 10**4 if q else 10**6, repeat)
    bench_sphere_fit([500, 1000] if q else [1000, 10000, 100000], repeat)
    bench_eval_floor(10**4 if q else 10**6, repeat)
    bench_batch(10**3 if q else 10**5, 1)
    bench_variational(1000, 1)
    bench_gcv(q)
    bench_unrolled([2000, 10000] if q else [20000, 100000], repeat)
    return ROWS


if __name__ == "__main__":
    main()
