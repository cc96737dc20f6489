"""docs/architecture.md against the code: every module, name and file it names
exists, and its table of families is the registry's."""

import importlib
import pathlib
import re

import pytest

import manifit
from manifit.methods import FAMILIES

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAGE = (ROOT / "docs" / "architecture.md").read_text()
CODE = re.findall(r"`([^`\n]+)`", PAGE)


def _resolve(dotted):
    """The object `dotted` names: its longest importable module prefix, then
    attributes (ManifoldCurve.__call__ and the like)."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for name in parts[i:]:
            obj = getattr(obj, name)
        return obj
    raise ImportError(dotted)


NAMES = sorted({c for c in CODE if re.fullmatch(r"manifit(\.\w+)+", c)})
FILES = sorted({c for c in CODE if re.fullmatch(r"(tests|docs|benchmarks|src)/[\w/.]+", c)})


def test_the_page_names_modules():
    assert len(NAMES) > 30 and FILES


@pytest.mark.parametrize("dotted", NAMES)
def test_every_name_exists(dotted):
    assert _resolve(dotted) is not None


@pytest.mark.parametrize("path", FILES)
def test_every_file_exists(path):
    assert (ROOT / path).exists(), path


def _family_rows():
    section = PAGE.split("## The method families", 1)[1].split("\n## ", 1)[0]
    return [line for line in section.splitlines() if line.startswith("| `manifit.")]


def test_the_families_are_the_registry():
    rows = _family_rows()
    listed = [re.match(r"\| `([\w.]+)`", row).group(1) for row in rows]
    assert listed == [fam.__name__ for fam in FAMILIES]
    for row, fam in zip(rows, FAMILIES):
        cells = row.split("|")[2]
        assert set(re.findall(r'"([\w-]+)"', cells)) == set(fam.METHODS), fam.__name__
    assert "geodesic_regression" not in "".join(rows) and "variational" in "".join(rows)
    assert set(manifit.METHODS) == {m for fam in FAMILIES for m in fam.METHODS}


def test_resolution_can_fail():
    with pytest.raises(AttributeError):
        _resolve("manifit.methods._lift.no_such_function")
