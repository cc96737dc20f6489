"""The benchmark suite stays runnable (tiny sizes; timings are not asserted)."""

import importlib.util
from pathlib import Path

import pytest

PATH = Path(__file__).resolve().parents[1] / "benchmarks" / "run.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("manifit_bench", PATH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_benchmark_functions_run(bench, capsys):
    """The batch fit (default method) with 10 curves; `slow` runs 50."""
    _check_benchmarks(bench, capsys, batch=10)


@pytest.mark.slow
def test_benchmark_functions_run_batch_50(bench, capsys):
    _check_benchmarks(bench, capsys, batch=50)


def _check_benchmarks(bench, capsys, batch):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bench.bench_euclidean([300], 1)
        bench.bench_boundary([300], 1)
        bench.bench_so3([30], 1000, 1)
        bench.bench_sphere_fit([200, 400], 1)
        bench.bench_eval_floor(2000, 1)
        bench.bench_batch(batch, 1)
    out = capsys.readouterr().out
    assert "make_smoothing_spline" in out and "RotationSpline" in out
    assert "angular velocity" in out and "RotationSpline(s, 1)" in out
    assert "CubicSpline(periodic)" in out
    assert "fitted exponent" in out and "x exp/log floor" in out


def test_cold_start_script_runs(capsys):
    """benchmarks/cold.py times every family's first call (here from the cache)."""
    spec = importlib.util.spec_from_file_location("manifit_cold", PATH.with_name("cold.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.main([])
    lines = capsys.readouterr().out.splitlines()
    labels = [line.split("\t")[1] for line in lines]
    assert labels[0].startswith("numba start") and len(labels) == 1 + len(mod.actions())
    assert "SO(3) blend derivative" in labels and "R^3 evaluation" in labels
    assert all(float(line.split("\t")[0]) >= 0 for line in lines)
