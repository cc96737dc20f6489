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
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bench.bench_euclidean([300], 1)
        bench.bench_so3([30], 1000, 1)
        bench.bench_sphere_fit([200, 400], 1)
        bench.bench_eval_floor(2000, 1)
        bench.bench_batch(50, 1)
    out = capsys.readouterr().out
    assert "make_smoothing_spline" in out and "RotationSpline" in out
    assert "fitted exponent" in out and "x exp/log floor" in out
