"""First use: `manifit warmup`, one compilation per kernel whatever the arrays'
flags, small fits on the NumPy path (SO(3) through its quaternion view) without
numba, scipy.linalg or scipy.optimize, and the Newton Hessian in one pass."""

import numpy as np
import pytest

import manifit
from manifit.apps import warmup
from manifit.apps.cli import main
from manifit.kernels import kernels_enabled, numpy_path, writable
from manifit.manifolds import SO, Sphere
from manifit.methods import _variational_solver


def test_writable_copies_read_only_arrays_only():
    a = np.arange(6.0)
    assert writable(a) is a
    ro = np.broadcast_to(np.arange(3.0), (2, 3))
    out = writable(ro)
    assert out.flags.writeable and out.flags.c_contiguous
    np.testing.assert_array_equal(out, ro)
    assert writable(np.arange(4), float).dtype == np.float64


@pytest.mark.skipif(not kernels_enabled(), reason="compiled kernels off")
def test_read_only_data_compile_no_second_kernel():
    from manifit.kernels import _variational

    M = Sphere(2)
    rng = np.random.default_rng(3)
    n = 300                                           # above NUMPY_MAX: the kernels
    t = np.arange(float(n))
    base = np.broadcast_to(M.random_point(rng), (n, 3))
    y = M.exp(base, M.random_tangent(base, rng, 0.05))
    y.setflags(write=False)
    w = np.broadcast_to(1.0, (n,))                    # read-only too
    manifit.make_smoothing_spline(M, t, y, w, lam=1.0)
    manifit.make_smoothing_spline(M, t, np.array(y), lam=1.0)
    for kern in _variational.kernels_for(3, False):
        assert len(kern.signatures) == 1, kern.signatures


def test_so3_small_fit_on_numpy_path_keeps_controls_on_the_group():
    # data rounded to 7 decimals (as a text file has them): off the group by 1e-7
    M = SO(3)
    rng = np.random.default_rng(0)
    t = np.arange(6.0)
    y = np.round(M.random_point(rng, size=6), 7)
    s = np.linspace(0, 5, 41)
    with numpy_path():
        c = manifit.make_smoothing_spline(M, t, y, lam=1.0)
    R = c(s)
    err = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max()
    assert err <= 1e-14
    assert abs(np.linalg.det(R) - 1).max() <= 1e-14
    ref = manifit.make_smoothing_spline(M, t, y, lam=1.0)
    assert np.abs(ref(s) - R).max() <= 1e-9


def test_newton_hessian_in_one_pass_equals_one_perturbation_at_a_time(monkeypatch):
    M = Sphere(2)
    rng = np.random.default_rng(5)
    t = np.arange(7.0)
    y = M.random_point(rng, size=7)             # spread data: the Newton phase runs
    s = np.linspace(0, 6, 61)
    with numpy_path():
        one = manifit.make_smoothing_spline(M, t, y, lam=1e3)
        monkeypatch.setattr(_variational_solver, "_NEWTON_POINTS", 1)
        each = manifit.make_smoothing_spline(M, t, y, lam=1e3)
    assert one.converged and each.converged
    assert np.abs(one(s) - each(s)).max() <= 1e-12


def test_warmup_refuses_an_unknown_space():
    with pytest.raises(ValueError, match="unknown space 'S\\^9' for warmup"):
        warmup.run_warmup(1, ("S^9",))


def test_warmup_with_kernels_off_compiles_nothing(capsys):
    old = manifit.set_kernels(False)
    try:
        assert warmup.run_warmup(1) == 0
    finally:
        manifit.set_kernels(old)
    assert "nothing to compile" in capsys.readouterr().out


@pytest.mark.skipif(not kernels_enabled(), reason="compiled kernels off")
def test_cli_warmup_of_one_space(capsys):
    assert main(["warmup", "--space", "R^3", "--jobs", "1"]) == 0
    out = capsys.readouterr().out
    assert "R^3" in out and "1 of 1 spaces" in out


def test_warmup_of_a_space_runs_on_the_kernels():
    """A warmup process loads the kernels before its (small) fits: else they would
    take the NumPy path and compile nothing."""
    import subprocess
    import sys

    if not kernels_enabled():
        pytest.skip("no kernels")
    code = ("import manifit\n"
            "from manifit.apps.warmup import warm_space\n"
            "seen, fit = [], manifit.make_smoothing_spline\n"
            "def spy(*a, **k):\n"
            "    seen.append(manifit.kernels.loaded())\n"
            "    return fit(*a, **k)\n"
            "manifit.make_smoothing_spline = spy\n"
            "warm_space('R^3')\n"
            "print(all(seen), len(seen))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out[0] == "True" and int(out[1]) >= 4          # loaded before the first fit


def test_cli_warmup_usage_error():
    assert main(["warmup", "--space", "nowhere"]) == 2


_SMALL_SCRIPT = """
import sys
import numpy as np
import manifit
from manifit.manifolds import SO, Sphere
rng = np.random.default_rng(0)
M = SO(3)
y = M.random_point(rng, size=5)
c = manifit.make_interp_spline(M, np.arange(5.0), y)
c(np.linspace(0, 4, 50)); c(np.linspace(0, 4, 50), 1)
manifit.angular_velocity(c, np.linspace(0, 4, 50))
S = Sphere(2)
c2 = manifit.make_smoothing_spline(S, np.arange(8.0), S.random_point(rng, size=8), lam=1.0)
c2(np.linspace(0, 7, 20), 2)
S.log(S.exp(y2 := S.random_point(rng, size=10), 0 * y2), y2)      # the user's own maps
t = np.arange(20.0)
c3 = manifit.make_smoothing_spline(S, t, S.exp(np.array([0, 0, 1.0]), 0.1 * np.stack(
    [np.cos(t), np.sin(t), 0 * t], -1)), progress=False)          # a small lam search
heavy = [m for m in ("numba", "scipy.linalg", "scipy.optimize") if m in sys.modules]
print(not heavy, np.abs(c(np.arange(5.0)) - y).max(), ",".join(heavy) or "-")
mid = c(np.linspace(0, 4, 100000))            # 9e5 values: the NumPy path still
print("numba" in sys.modules, mid.shape)
big = c(np.linspace(0, 4, 300000))            # large work loads the kernels
print("numba" in sys.modules, big.shape)
"""

_BUDGET_SCRIPT = """
import sys
import numpy as np
import manifit
from manifit import kernels
from manifit.manifolds import Sphere
S = Sphere(2)
rng = np.random.default_rng(0)
c = manifit.make_smoothing_spline(S, np.arange(8.0), S.random_point(rng, size=8), lam=1.0,
                                  method="blend")
s = np.linspace(0, 7, 100000)
calls = 0
while "numba" not in sys.modules and calls < 10000:
    c(s)
    calls += 1
print(calls, kernels.LAZY_BUDGET // (3 * len(s)))
"""


def test_small_work_in_a_fresh_process_never_loads_numba():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _SMALL_SCRIPT], capture_output=True,
                         text=True, check=True).stdout.split("\n")
    light, err, heavy = out[0].split()
    assert light == "True", heavy          # neither numba nor scipy.linalg / optimize
    assert float(err) <= 1e-14
    assert out[1].split()[0] == "False"
    assert out[2].split()[0] == ("True" if kernels_enabled() else "False")


def test_many_small_calls_end_on_the_kernels():
    """Small work before the kernels are loaded is counted: a loop of small
    evaluations loads them once :data:`~manifit.kernels.LAZY_BUDGET` values are
    spent (a long session is not left on the NumPy path)."""
    import subprocess
    import sys

    if not kernels_enabled():
        pytest.skip("no kernels")
    out = subprocess.run([sys.executable, "-c", _BUDGET_SCRIPT], capture_output=True,
                         text=True, check=True).stdout.split()
    assert int(out[1]) <= int(out[0]) <= int(out[1]) + 1


def test_load_reports_whether_the_kernels_are_available():
    from manifit import kernels

    assert kernels.load() is kernels_enabled()


def test_small_on_numpy_gate():
    from manifit import kernels

    assert kernels.work_size(np.zeros((5, 3))) == 15
    assert kernels.work_size((np.zeros((4, 3, 3)), np.zeros((4, 3)))) == 48
    assert kernels.work_size([1, 2, 3]) == 48
    assert kernels.work_size(object()) > kernels.LAZY_MAX


def test_bounded_brent_visits_scipys_values():
    """The search of lam minimises by the algorithm of SciPy's bounded Brent: the
    same points visited, the same result, for smooth, kinked, monotone and partly
    infinite functions and the tolerances the search uses."""
    from scipy.optimize import minimize_scalar

    from manifit.selection._brent import bounded_min

    fns = [lambda x: (x - 0.3) ** 2, lambda x: np.cos(3 * x) + 0.1 * x,
           lambda x: abs(x - 0.1), np.exp, lambda x: -x,
           lambda x: np.inf if x > 1 else (x - 2) ** 2, lambda x: np.floor(5 * x) ** 2]
    for f in fns:
        for lo, hi, xatol, most in [(-1, 2, 1e-5, 500), (-3, 3, 0.03, 8), (0, 20, 1e-4, 500)]:
            ours, theirs = [], []
            res = minimize_scalar(lambda x: (theirs.append(x), f(x))[1], bounds=(lo, hi),
                                  method="bounded", options={"xatol": xatol, "maxiter": most})
            x, fx, nfev = bounded_min(lambda x: (ours.append(x), f(x))[1], lo, hi, xatol, most)
            assert ours == theirs and x == res.x and nfev == len(ours)
            assert fx == res.fun or (np.isinf(fx) and np.isinf(res.fun))


def test_small_banded_systems_dense_equal_lapack(monkeypatch):
    """Before the kernels are loaded, the engine's small systems (at most ``SMALL``
    unknowns) are solved densely in NumPy: equal to LAPACK's banded solvers to
    rounding."""
    import scipy.linalg as sl
    from scipy.linalg import lapack

    from manifit.engine import _lapack as L

    monkeypatch.setattr(L, "_dense", lambda n: n <= L.SMALL)

    rng = np.random.default_rng(1)
    for n in (1, 2, 5, 20, L.SMALL):
        for u in (1, 2):
            A = rng.normal(size=(n, n))
            A = A @ A.T + n * np.eye(n)
            ab = np.zeros((u + 1, n))
            for k in range(u + 1):
                ab[u - k, k:] = A[np.arange(n - k), np.arange(k, n)]
            c1, c2 = sl.cholesky_banded(ab), L.cholesky_banded(ab)
            np.testing.assert_allclose(c2, c1, rtol=1e-13, atol=1e-13 * np.abs(c1).max())
            b = rng.normal(size=(n, 3))
            np.testing.assert_allclose(L.cho_solve_banded((c2, False), b),
                                       sl.cho_solve_banded((c1, False), b), rtol=1e-12)
        ab = np.zeros((10, n))
        for i in range(n):
            for j in range(max(0, i - 3), min(n, i + 4)):
                ab[6 + i - j, j] = rng.normal()
        b = rng.normal(size=n)
        lu1, piv1, _ = lapack.dgbtrf(ab, 3, 3)
        x1 = lapack.dgbtrs(lu1, 3, 3, b, piv1)[0]
        lu, piv, info = L.dgbtrf(ab, 3, 3)
        assert info == 0
        np.testing.assert_allclose(L.dgbtrs(lu, 3, 3, b, piv)[0], x1, rtol=1e-10)
        tb = rng.normal(size=(5, n))
        tb[4] = 1.0
        np.testing.assert_allclose(L.dtbtrs(tb, b[:, None], "U", "N", "U")[0],
                                   lapack.dtbtrs(tb, b[:, None], uplo="U", trans="N",
                                                 diag="U")[0], rtol=1e-10, atol=1e-10)
    assert L.dgbtrf(np.zeros((10, 5)), 3, 3)[2] != 0            # singular, as LAPACK says
    with pytest.raises(np.linalg.LinAlgError):
        L.cholesky_banded(np.array([[0.0, 1.0], [1.0, -1.0]]))   # not positive definite


def test_small_fits_with_dense_systems_equal_the_lapack_ones(monkeypatch):
    """A whole small fit (the default method, a blend, a lam search) with the dense
    systems of a process that has not loaded the kernels equals the LAPACK one."""
    from manifit.engine import _lapack as L

    S = Sphere(2)
    t = np.arange(20.0)
    a = 0.3 * t
    y = S.exp(np.array([0, 0, 1.0]), 0.4 * np.stack([np.cos(a), np.sin(a), 0 * a], -1))
    s = np.linspace(0, 19, 77)
    fits = [lambda: manifit.make_smoothing_spline(S, t, y, lam=1.0),
            lambda: manifit.make_smoothing_spline(S, t, y, lam=1.0, method="blend"),
            lambda: manifit.make_smoothing_spline(S, t, y, progress=False)]
    with numpy_path():
        ref = [f() for f in fits]
        monkeypatch.setattr(L, "_dense", lambda n: n <= L.SMALL)
        new = [f() for f in fits]
    # the default method's minimiser stops within its tolerance of the minimum (a
    # relative gradient of about 1e-10 here): rounding moves it that much
    for c0, c1, tol in zip(ref, new, (1e-9, 1e-14, 1e-9)):
        assert abs(c1.lam - c0.lam) <= 1e-6 * c0.lam
        np.testing.assert_allclose(c1(s), c0(s), rtol=0, atol=tol)
