"""The package's shape: no import circle, modules of bounded size, one Euclidean
engine, the applications apart from the core, every public name importable, and
no code outside the manifolds (and their kernels) that asks for a manifold's class."""

import ast
import importlib
import pathlib

import pytest

import manifit
import manifit.manifolds

SRC = pathlib.Path(manifit.__file__).parent
# Modules allowed beyond the size limit, with the reason.
LONG = {}
MAX_LINES = 560
# The applications: the core never imports them.
APPS = ("manifit.apps", "manifit._cli", "manifit._demo", "manifit._reproduce", "manifit._io",
        "manifit._data", "manifit._specs", "manifit.plot", "manifit.dask")
CORE = ("manifit.engine", "manifit.methods", "manifit.selection", "manifit.manifolds",
        "manifit._api", "manifit._validation", "manifit._warnings", "manifit._diagnostics")


def _modules():
    out = {}
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC.parent).with_suffix("")
        parts = list(rel.parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out[".".join(parts)] = (path, is_pkg)
    return out


MODULES = _modules()


def _imports(name):
    """Modules of manifit imported by `name` anywhere in its source (lazy ones too)."""
    path, is_pkg = MODULES[name]
    tree = ast.parse(path.read_text())
    package = name if is_pkg else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("manifit"):
                    found.add(a.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if not mod.startswith("manifit"):
                continue
            for a in node.names:
                sub = f"{mod}.{a.name}"
                found.add(sub if sub in MODULES else mod)
    return {m for m in found if m in MODULES and m != name}


GRAPH = {name: _imports(name) for name in MODULES}


def _cycle():
    colour, stack = {}, []

    def visit(u):
        colour[u] = 1
        stack.append(u)
        for v in sorted(GRAPH[u]):
            if colour.get(v) == 1:
                return stack[stack.index(v):] + [v]
            if v not in colour:
                found = visit(v)
                if found:
                    return found
        colour[u] = 2
        stack.pop()
        return None

    for u in sorted(GRAPH):
        if u not in colour:
            found = visit(u)
            if found:
                return found
    return None


def test_no_import_circle():
    cycle = _cycle()
    assert cycle is None, "import circle: " + " -> ".join(cycle)


def test_cycle_detection_can_fail():
    GRAPH["manifit._warnings"].add("manifit._api")
    try:
        assert _cycle() is not None
    finally:
        GRAPH["manifit._warnings"].discard("manifit._api")


def test_modules_are_short():
    long = {name: len(path.read_text().splitlines()) for name, (path, _) in MODULES.items()}
    too_long = {k: v for k, v in long.items() if v > MAX_LINES and k not in LONG}
    assert not too_long, too_long


def test_core_never_imports_the_applications():
    bad = [(m, d) for m in GRAPH if m.startswith(CORE) for d in GRAPH[m] if d.startswith(APPS)]
    assert not bad, bad


def test_only_the_engine_factors_banded_matrices():
    names = ("cholesky_banded", "cho_solve_banded", "solve_banded", "dgbtrf", "dgbtrs",
             "dpbtrf", "solveh_banded", "dtbtrs")
    def used(path):
        tree = ast.parse(path.read_text())
        ids = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
        ids |= {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
        ids |= {a.name for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) for a in n.names}
        return ids

    bad = [name for name, (path, _) in MODULES.items()
           if not name.startswith("manifit.engine") and used(path) & set(names)]
    assert not bad, bad


@pytest.mark.parametrize("module", ["manifit", "manifit.manifolds"])
def test_every_public_name_imports(module):
    mod = importlib.import_module(module)
    for name in mod.__all__:
        assert getattr(mod, name) is not None, name


def test_every_method_has_a_family():
    from manifit.methods import FAMILIES, REGISTRY

    assert set(REGISTRY) == set(manifit.METHODS)
    for name, fam in REGISTRY.items():
        assert fam in FAMILIES and name in fam.FITTERS and name in fam.METHODS


# ------------------------------------------------------------ one home per manifold
#: The concrete manifold classes (what the core must not ask for).
CONCRETE = {name for name in manifit.manifolds.__all__
            if isinstance(getattr(manifit.manifolds, name), type)
            and issubclass(getattr(manifit.manifolds, name), manifit.manifolds.Manifold)
            and name != "Manifold"}
# Where a manifold's class may be asked for: its own home, its compiled kernels,
# and the applications (kept apart, with their own owners).
_TYPE_HOMES = ("manifit.manifolds", "manifit.kernels", "manifit.apps")


def _names(node):
    if isinstance(node, ast.Tuple):
        return [x for e in node.elts for x in _names(e)]
    if isinstance(node, ast.Name):
        return [node.id]
    if isinstance(node, ast.Attribute):
        return [node.attr]
    return []


def _is_type_call(node):
    return (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
            and node.func.id == "type")


def type_checks(tree):
    """``isinstance(x, C)``, ``issubclass``, ``type(x) is C`` and ``type(x).__name__``
    comparisons in `tree` for a concrete manifold class C, as (line, source)."""
    out = []
    for node in ast.walk(tree):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                and node.func.id in ("isinstance", "issubclass") and len(node.args) == 2
                and set(_names(node.args[1])) & CONCRETE):
            out.append((node.lineno, ast.unparse(node)))
        elif isinstance(node, ast.Compare):
            parts = [node.left, *node.comparators]
            by_name = any(isinstance(p, ast.Attribute) and p.attr == "__name__"
                          and _is_type_call(p.value) for p in parts)
            by_type = (any(_is_type_call(p) for p in parts)
                       and any(set(_names(p)) & CONCRETE for p in parts))
            if by_name or by_type:
                out.append((node.lineno, ast.unparse(node)))
    return out


def test_no_concrete_manifold_type_checks_in_the_core():
    found = {name: type_checks(ast.parse(path.read_text()))
             for name, (path, _) in MODULES.items() if not name.startswith(_TYPE_HOMES)}
    found = {k: v for k, v in found.items() if v}
    assert not found, found


def test_type_check_detection_can_fail():
    src = ("isinstance(M, (Euclidean, Sphere))\ntype(M) is SO\n"
           "type(M).__name__ == 'Euclidean'\nisinstance(M, Manifold)\n")
    assert [line for line, _ in type_checks(ast.parse(src))] == [1, 2, 3]


# ---------------------------------------------------------- one home per method
#: Method-name literals of the compiled kernels: the kernel factory reads the
#: curve classes' declarations (``kernel_family``, ``_kernel_arrays``); what is
#: left are the keys of its family table, named after the methods they were
#: written for.  The counts may only fall.
KERNEL_METHOD_LITERALS = {"manifit.kernels._families": 5}
#: Method names written outside the families (methods/), the applications and
#: the ``Method`` literal of ``manifit._types`` (a test keeps it the registry's).
MAX_METHOD_LITERALS = 5


def _docstrings(tree):
    """The docstring nodes of `tree` (module, classes, functions)."""
    holders = (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)
    return {id(node.body[0].value) for node in ast.walk(tree)
            if isinstance(node, holders) and node.body and isinstance(node.body[0], ast.Expr)
            and isinstance(node.body[0].value, ast.Constant)}


def method_literals(tree):
    """Lines of the string constants of `tree` that are a registered method name,
    its docstrings left out (comments are not in the tree)."""
    docs = _docstrings(tree)
    return [node.lineno for node in ast.walk(tree)
            if isinstance(node, ast.Constant) and isinstance(node.value, str)
            and node.value in manifit.METHODS and id(node) not in docs]


def test_a_method_is_named_in_its_family():
    counts = {name: len(method_literals(ast.parse(path.read_text())))
              for name, (path, _) in MODULES.items()
              if not name.startswith(("manifit.methods", "manifit.apps", "manifit._types"))}
    grown = {m: c for m, c in counts.items() if c > KERNEL_METHOD_LITERALS.get(m, c)}
    assert not grown, grown
    beyond = sum(c - KERNEL_METHOD_LITERALS.get(m, 0) for m, c in counts.items())
    assert beyond <= MAX_METHOD_LITERALS, {m: c for m, c in counts.items() if c}


def test_method_literal_detection_can_fail():
    assert method_literals(ast.parse('x = "blend"\ny = "blender"\nz = ("bl1", "bl2")')) == [1, 3, 3]
    src = 'def f():\n    """tangent"""\n    return "tangent"  # "bezier"\n'
    assert method_literals(ast.parse(src)) == [3]


def test_every_method_has_its_curve_class():
    from manifit.methods import REGISTRY, curve_class
    from manifit.methods._curve import ManifoldCurve

    for name, fam in REGISTRY.items():
        cls = curve_class(name)
        assert issubclass(cls, ManifoldCurve) and name in fam.CURVES
        assert cls.method in (name, None)          # None: the instance says which


# ------------------------------------------------------------------ short functions
MAX_FUNCTION_LINES = 80
#: Functions allowed beyond that, with the reason (none today).  An entry that
#: is no longer too long must leave the list.
LONG_FUNCTIONS: dict[str, set[str]] = {}


def function_lines(tree, lines):
    """``{name: lines of code}`` of the functions of `tree` (nested ones too): their
    lines less the docstring and the blank lines."""
    out = {}
    for node in ast.walk(tree):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        doc = range(0)
        first = node.body[0]
        if (isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
                and isinstance(first.value.value, str)):
            doc = range(first.lineno, first.end_lineno + 1)
        count = sum(1 for i in range(node.lineno, node.end_lineno + 1)
                    if i not in doc and lines[i - 1].strip())
        out[node.name] = max(count, out.get(node.name, 0))
    return out


def test_functions_are_short():
    too_long, stale = {}, {}
    for name, (path, _) in MODULES.items():
        src = path.read_text()
        long = {f for f, n in function_lines(ast.parse(src), src.splitlines()).items()
                if n > MAX_FUNCTION_LINES}
        allowed = LONG_FUNCTIONS.get(name, set())
        if long - allowed:
            too_long[name] = sorted(long - allowed)
        if allowed - long:
            stale[name] = sorted(allowed - long)
    assert not too_long, too_long
    assert not stale, f"no longer too long, remove from LONG_FUNCTIONS: {stale}"


def test_function_length_can_fail():
    body = "\n".join(f"    x{i} = {i}" for i in range(81))
    src = f'def f():\n    """Doc.\n\n    More."""\n\n{body}\n\ndef g():\n    return 1\n'
    assert function_lines(ast.parse(src), src.splitlines()) == {"f": 82, "g": 2}
