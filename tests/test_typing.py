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


# ------------------------------------------------------- what a user's checker sees
def test_method_and_criterion_literals_are_the_options():
    from typing import get_args

    from manifit.selection import CRITERIA

    assert set(get_args(manifit.Method)) == set(manifit.METHODS)
    assert set(get_args(manifit.Criterion)) == set(CRITERIA)
    for func in (manifit.make_smoothing_spline, manifit.make_interp_spline, manifit.select_lam,
                 manifit.cross_validate):
        hints = __import__("typing").get_type_hints(func)
        assert hints["method"] == manifit.Method, func.__name__


def test_lam_search_is_a_typed_named_tuple():
    import numpy as np

    from manifit.manifolds import Sphere

    t = np.arange(8.0)
    y = np.stack([np.cos(t / 3), np.sin(t / 3), 0.1 * np.cos(t)], axis=-1)
    y /= np.linalg.norm(y, axis=-1, keepdims=True)
    curve = manifit.make_smoothing_spline(Sphere(2), t, y, criterion="loo")
    search = curve.lam_search
    assert isinstance(search, manifit.LamSearch) and isinstance(search, tuple)
    lams, scores, criterion = search                      # unpacks as before
    assert criterion == search.criterion == "loo"
    assert lams is search.lams and scores is search.scores and len(lams) == len(scores)
    with pytest.raises(AttributeError):
        search.criterion = "gcv"
    assert manifit.make_smoothing_spline(Sphere(2), t, y, lam=0.1).lam_search is None
    hints = __import__("typing").get_type_hints(type(curve).lam_search.fget)
    assert hints["return"] == manifit.LamSearch | None


def test_manifold_constructors_are_annotated():
    import manifit.manifolds as mm

    missing = []
    for name in mm.__all__:
        cls = getattr(mm, name)
        if not (inspect.isclass(cls) and issubclass(cls, mm.Manifold)) or cls is mm.Manifold:
            continue
        sig = inspect.signature(cls.__init__)
        missing += [f"{name}({p.name})" for p in list(sig.parameters.values())[1:]
                    if p.annotation is inspect.Parameter.empty]
        if sig.return_annotation is inspect.Parameter.empty:
            missing.append(f"{name}.__init__ -> None")
    assert not missing, missing


def test_plot_and_dask_export_their_names():
    import manifit.apps.dask
    import manifit.apps.plot
    import manifit.dask
    import manifit.plot

    assert manifit.plot.__all__ == manifit.apps.plot.__all__
    assert set(manifit.dask.__all__) == set(manifit.apps.dask.__all__)


_USER_CONFIG = """[mypy]
strict = True
# A user's view of an installed manifit: its own code is analysed, not reported.
follow_imports = silent
# SciPy and Dask do not type everything they export.
untyped_calls_exclude = dask,distributed
[mypy-scipy.*]
ignore_missing_imports = True
[mypy-dask.*]
ignore_missing_imports = True
[mypy-distributed.*]
ignore_missing_imports = True
"""

_TYPOS = '''import numpy as np
import manifit
from manifit.manifolds import SO, SPD

t = np.linspace(0.0, 1.0, 5)
y = np.stack([np.eye(3)] * 5)
curve = manifit.make_smoothing_spline(SO(3), t, y, lam=0.1, method="blendd")
best = manifit.select_lam(SO(3), t, y, criterion="gvc")
tensors = SPD(3, metric="affin")
reveal_type(curve.lam_search)
'''


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy is not installed")
def test_readme_examples_pass_mypy_strict(tmp_path):
    """The README's Python blocks, saved as a user's scripts, are clean under
    ``mypy --strict``; and the same checker catches a mistyped ``method``,
    ``criterion`` or SPD ``metric`` and sees ``curve.lam_search`` as a LamSearch."""
    import os

    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    assert len(blocks) >= 2
    files = []
    for i, block in enumerate(blocks):
        files.append(tmp_path / f"readme_example_{i}.py")
        files[-1].write_text(block)
    (tmp_path / "typos.py").write_text(_TYPOS)
    (tmp_path / "mypy.ini").write_text(_USER_CONFIG)
    env = dict(os.environ, MYPYPATH=str(ROOT / "src"))
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "--config-file", str(tmp_path / "mypy.ini"),
         "--cache-dir", str(ROOT / ".mypy_cache" / "user"), "--no-error-summary",
         *map(str, files), str(tmp_path / "typos.py")],
        cwd=tmp_path, capture_output=True, text=True, timeout=300, env=env)
    out = proc.stdout + proc.stderr
    readme = [line for line in out.splitlines() if line.startswith("readme_example")]
    assert not readme, "\n".join(readme)
    typos = [line for line in out.splitlines() if line.startswith("typos.py")]
    lines = {int(line.split(":")[1]) for line in typos if ": error:" in line}
    assert lines == {7, 8, 9}, out
    assert any("'blendd'" in line for line in typos) and any("'gvc'" in line for line in typos)
    assert any("LamSearch] | None" in line and "Revealed type" in line for line in typos), out
