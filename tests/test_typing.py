"""The package is typed: ``py.typed`` ships with it and mypy is clean on ``src/manifit``.

mypy reads its settings from ``[tool.mypy]`` in pyproject.toml.  The check is
skipped where mypy is not installed (it is part of the ``test`` extra) and takes
about 10-40 s (less with a warm ``.mypy_cache``).
"""

import importlib.util
import inspect
import re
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


def _public_modules():
    import manifit.dask
    import manifit.manifolds
    import manifit.plot

    return (manifit, manifit.manifolds, manifit.plot, manifit.dask)


def _public_callables():
    for mod in _public_modules():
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


# ------------------------------------------------------------- numpydoc sections
_SECTION = re.compile(r"^([A-Z][A-Za-z ]*)\n-{3,}[ \t]*$", re.M)


def _sections(obj):
    return set(_SECTION.findall(inspect.getdoc(obj) or ""))


def _takes_arguments(obj):
    """Whether `obj` (a function, or a class through its constructor) has named
    parameters besides ``self``/``cls``; ``*args``/``**kwargs`` alone (the
    warning classes, whose only argument is the message) do not count."""
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):  # pragma: no cover - builtins without a signature
        return False
    return any(p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
               for p in sig.parameters.values())


def _returns_value(func):
    ann = inspect.signature(func).return_annotation
    return ann not in (None, "None")


def _public_objects():
    """Every public function and class, and the methods (with ``__call__``) that
    the public classes define in their own body, as ``(name, object, kind)``."""
    seen = set()
    for mod in _public_modules():
        for name in mod.__all__:
            obj = getattr(mod, name)
            if id(obj) in seen or not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue
            seen.add(id(obj))
            qual = f"{mod.__name__}.{name}"
            if inspect.isfunction(obj):
                yield qual, obj, "function"
                continue
            yield qual, obj, "class"
            for attr, member in vars(obj).items():
                if attr.startswith("_") and attr != "__call__":
                    continue
                if isinstance(member, (staticmethod, classmethod)):
                    member = member.__func__
                if inspect.isfunction(member):
                    yield f"{qual}.{attr}", member, "method"


def test_public_docstrings_have_numpydoc_sections():
    """Parameters (when there are any), Returns (unless the result is None) and
    Examples on every public function and method; Parameters (when the
    constructor takes any) and Examples on every public class.  Methods without
    a docstring of their own inherit the interface's (``inspect.getdoc``)."""
    missing = []
    for qual, obj, kind in _public_objects():
        have = _sections(obj)
        need = ["Examples"]
        if _takes_arguments(obj):
            need.append("Parameters")
        if kind != "class" and _returns_value(obj):
            need.append("Returns")
        lacking = [sec for sec in need if sec not in have]
        if lacking:
            missing.append(f"{qual}: {', '.join(lacking)}")
    assert not missing, "docstrings lacking numpydoc sections:\n" + "\n".join(missing)
