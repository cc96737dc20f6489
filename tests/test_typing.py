"""The package is typed: ``py.typed`` ships with it and mypy is clean on ``src/manifit``.

mypy reads its settings from ``[tool.mypy]`` in pyproject.toml.  The check is
skipped where mypy is not installed (it is part of the ``test`` extra) and takes
about 10-40 s (less with a warm ``.mypy_cache``).
"""

import importlib.util
import inspect
import subprocess
import sys
from pathlib import Path

import pytest

import manifit

ROOT = Path(__file__).resolve().parents[1]


def test_py_typed_marker_ships():
    assert (Path(manifit.__file__).parent / "py.typed").is_file()
    text = (ROOT / "pyproject.toml").read_text()
    assert '[tool.setuptools.package-data]' in text and '"py.typed"' in text


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy is not installed")
def test_mypy_clean():
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"),
         "--cache-dir", str(ROOT / ".mypy_cache"), str(ROOT / "src" / "manifit")],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, proc.stdout[-6000:] + proc.stderr[-2000:]
    assert "Success: no issues found" in proc.stdout


def _public_callables():
    import manifit.manifolds

    for mod in (manifit, manifit.manifolds):
        for name in mod.__all__:
            obj = getattr(mod, name)
            if inspect.isfunction(obj):
                yield f"{mod.__name__}.{name}", obj


@pytest.mark.parametrize("name, func", list(_public_callables()), ids=lambda x: x if isinstance(x, str) else "")
def test_public_functions_are_annotated(name, func):
    sig = inspect.signature(func)
    missing = [p.name for p in sig.parameters.values()
               if p.annotation is inspect.Parameter.empty and not p.name.startswith("_")
               and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    assert not missing, f"{name}: parameters without annotations: {missing}"
    assert sig.return_annotation is not inspect.Parameter.empty, f"{name}: no return annotation"
