"""First use: `manifit warmup`, one compilation per kernel whatever the arrays'
flags, small fits on the NumPy path (SO(3) through its quaternion view), and the
Newton Hessian in one pass."""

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
print("numba" in sys.modules, np.abs(c(np.arange(5.0)) - y).max())
big = c(np.linspace(0, 4, 100000))            # large work loads the kernels
print("numba" in sys.modules, big.shape)
"""


def test_small_work_in_a_fresh_process_never_loads_numba():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _SMALL_SCRIPT], capture_output=True,
                         text=True, check=True).stdout.split("\n")
    loaded, err = out[0].split()
    assert loaded == "False" and float(err) <= 1e-14
    assert out[1].split()[0] == ("True" if kernels_enabled() else "False")


def test_load_reports_whether_the_kernels_are_available():
    from manifit import kernels

    assert kernels.load() is kernels_enabled()


def test_small_on_numpy_gate():
    from manifit import kernels

    assert kernels.work_size(np.zeros((5, 3))) == 15
    assert kernels.work_size((np.zeros((4, 3, 3)), np.zeros((4, 3)))) == 48
    assert kernels.work_size([1, 2, 3]) == 48
    assert kernels.work_size(object()) > kernels.LAZY_MAX
