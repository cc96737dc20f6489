"""Fitting and evaluating from several threads gives the serial result bit for
bit: no module-level mutable state, no shared scratch arrays, inputs never
written to.  Every method on S^2, SO(3) and SPD(3), shared ``t``, ``y``, ``w``
and shared curves, eight threads (concurrent.futures); the variational method
on SPD(3) (10 s) in the slow run."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import manifit
from manifit.manifolds import SO, SPD, Sphere

METHODS = ["blend", "unrolled", "bezier", "bezier-midpoint", "bl1", "bl2", "tangent",
           "variational"]
THREADS = 8


def _data(M, n=12, seed=7):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 4, n)) + np.arange(n) * 1e-3
    p = M.random_point(rng)
    # a smooth path plus noise
    v = M.random_tangent(p, rng, 0.4)
    y = np.array([M.exp(M.exp(p, (s - 2) * v), M.random_tangent(M.exp(p, (s - 2) * v), rng, 0.05))
                  for s in t])
    w = rng.uniform(0.5, 2.0, n)
    return t, M.projection(y), w


def _job(M, method, t, y, w, lam, s, curve=None):
    """A fit (unless `curve` is given) and its values and derivatives at `s`."""
    if curve is None:
        curve = manifit.make_smoothing_spline(M, t, y, w=w, lam=lam, method=method)
    inside = s[(s >= t[0]) & (s <= t[-1])]
    out = [curve(inside, nu=nu) for nu in (0, 1, 2)]
    out += [curve(s, nu=nu, extrapolate="geodesic") for nu in (0, 1)]
    return out


@pytest.mark.parametrize("M, methods", [
    (Sphere(2), METHODS), (SO(3), METHODS), (SPD(3), METHODS[:-1]),
    pytest.param(SPD(3), ["variational"], marks=pytest.mark.slow)], ids=repr)
def test_threads_reproduce_serial_bit_for_bit(M, methods):
    t, y, w = _data(M)
    s = np.linspace(t[0] - 0.5, t[-1] + 0.5, 57)
    frozen = [a.copy() for a in (t, y, w, s)]
    for a in (t, y, w, s):
        a.flags.writeable = False             # a write to a shared input raises
    jobs = [(m, lam) for m in methods for lam in (1e-3, 0.5)
            if m != "variational" or lam == 0.5]       # the slow one: one lam
    serial = {job: _job(M, job[0], t, y, w, job[1], s) for job in jobs}
    curves = {job: manifit.make_smoothing_spline(M, t, y, w=w, lam=job[1], method=job[0])
              for job in jobs}

    # every thread evaluates every shared curve; each job is also fitted anew
    # (twice, the variational method once) in threads, all in a random order
    tasks = [(job, True) for job in jobs for _ in range(THREADS)]
    tasks += [(job, False) for job in jobs for _ in range(1 if job[0] == "variational" else 2)]
    order = np.random.default_rng(0).permutation(len(tasks))
    tasks = [tasks[i] for i in order]

    def run(task):
        job, shared = task
        return job, _job(M, job[0], t, y, w, job[1], s, curves[job] if shared else None)

    with ThreadPoolExecutor(max_workers=THREADS) as ex:
        results = list(ex.map(run, tasks))
    assert len(results) == len(tasks)
    for job, got in results:
        for ref, val in zip(serial[job], got):
            np.testing.assert_array_equal(val, ref, err_msg=f"{job}")
    for a, b in zip((t, y, w, s), frozen):
        np.testing.assert_array_equal(a, b)


def test_threads_select_lam_bit_for_bit():
    """``lam=None`` (GCV search) from eight threads, on shared data."""
    M = Sphere(2)
    t, y, w = _data(M, n=20)
    for a in (t, y, w):
        a.flags.writeable = False
    ref = manifit.select_lam(M, t, y, w)
    with ThreadPoolExecutor(max_workers=THREADS) as ex:
        got = list(ex.map(lambda _: manifit.select_lam(M, t, y, w), range(THREADS)))
    for lam, lams, scores in got:
        assert lam == ref[0]
        np.testing.assert_array_equal(lams, ref[1])
        np.testing.assert_array_equal(scores, ref[2])
