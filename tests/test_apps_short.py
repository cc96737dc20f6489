"""Short functions in the applications: none over 80 lines of code (docstrings
excluded), so that a reader finds what a command, a reader or a section does by
its parts' names."""

import ast
import pathlib

import manifit

APPS = pathlib.Path(manifit.__file__).parent / "apps"
MAX_LINES = 80


def _docstring_lines(node):
    body = getattr(node, "body", [])
    if isinstance(body, list) and body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
            and isinstance(body[0].value.value, str):
        return set(range(body[0].lineno, body[0].end_lineno + 1))
    return set()


def _long_functions():
    out = {}
    for path in sorted(APPS.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = set(range(node.lineno, node.end_lineno + 1))
                for sub in ast.walk(node):
                    lines -= _docstring_lines(sub)
                if len(lines) > MAX_LINES:
                    out[f"{path.relative_to(APPS)}:{node.name}"] = len(lines)
    return out


def test_no_long_function_in_apps():
    assert _long_functions() == {}
