"""The documentation tells one story: every method everywhere methods are listed,
one statement of the dependencies, the data shape and the truncation tolerance,
and no private names in what a user reads.

What a user reads: the docstrings of the public modules (``manifit``,
``manifit.manifolds``, ``manifit.plot``, ``manifit.dask``, and ``manifit.selection``,
whose docstring the site shows), of their public names and of those names' public
methods; the README; the pages of ``docs/`` except ``architecture.md``, which
describes the internals by design.
"""

import importlib
import inspect
import re
from pathlib import Path

import pytest

import manifit

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = ["README.md"] + [f"docs/{p.name}" for p in sorted(DOCS.glob("*.md"))
                         if p.name != "architecture.md"]
#: The modules of the API reference (``docs/conf.py``: PUBLIC and NARRATIVE).
API = ("manifit", "manifit.manifolds", "manifit.plot", "manifit.dask", "manifit.selection")


def _public_docstrings():
    """(name, docstring) of every public module, name and public method."""
    seen = set()
    for modname in API:
        mod = importlib.import_module(modname)
        yield modname, inspect.getdoc(mod) or ""
        for name in getattr(mod, "__all__", ()):
            obj = getattr(mod, name)
            if id(obj) in seen or not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue
            seen.add(id(obj))
            yield f"{modname}.{name}", inspect.getdoc(obj) or ""
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    if attr.startswith("_") and attr not in ("__call__", "__init__"):
                        continue
                    member = getattr(member, "__func__", getattr(member, "fget", member))
                    if inspect.isfunction(member) and member.__doc__:
                        yield f"{modname}.{name}.{attr}", inspect.getdoc(member)


def _text(page):
    return (ROOT / page).read_text(encoding="utf-8")


_REF = re.compile(r"manifit(?:\.[A-Za-z_]\w*)+")


def _private(ref, modules_too):
    """Whether the dotted reference `ref` names something private: a component
    with a leading underscore, or (`modules_too`) a module outside the API."""
    parts = ref.split(".")
    if any(p.startswith("_") for p in parts[1:]):
        return True
    if not modules_too:
        return False
    for k in range(len(parts), 0, -1):
        try:
            importlib.import_module(".".join(parts[:k]))
        except ImportError:
            continue
        return ".".join(parts[:k]) not in API
    return True


def test_no_private_names_in_public_docstrings():
    bad = sorted({f"{name}: {ref}" for name, doc in _public_docstrings()
                  for ref in _REF.findall(doc) if _private(ref, modules_too=True)})
    assert not bad, "public docstrings name private modules or names:\n" + "\n".join(bad)


def test_no_private_names_in_the_pages():
    bad = sorted({f"{page}: {ref}" for page in PAGES for ref in _REF.findall(_text(page))
                  if _private(ref, modules_too=False)})
    assert not bad, "\n".join(bad)


def test_the_private_name_check_can_fail():
    assert _private("manifit.selection._developed", True)
    assert _private("manifit.engine.WindowedWeights", True)
    assert not _private("manifit.make_smoothing_spline", True)
    assert not _private("manifit.manifolds.SO", True)


_N1 = re.compile(r"shape \(n ?\+ ?1[,)]|\(n ?\+ ?1, ?\*")


def test_one_data_shape_convention():
    """Shapes count the data: ``(n, *batch, *point_shape)`` with ``n = len(t)``,
    as the README writes them, never ``(n+1, ...)``."""
    bad = [f"{name}: {line.strip()}" for name, doc in _public_docstrings()
           for line in doc.splitlines() if _N1.search(line)]
    bad += [f"{page}: {line.strip()}" for page in PAGES for line in _text(page).splitlines()
            if _N1.search(line)]
    assert not bad, "\n".join(bad)
    assert "`(n, *batch, *M.point_shape)`" in _text("README.md")


def test_every_method_wherever_methods_are_listed():
    methods_page, readme = _text("docs/methods.md"), _text("README.md")
    fit = inspect.getdoc(manifit.make_smoothing_spline)
    param = fit.split("method : str")[1].split("\ntol :")[0]
    notes = fit.split("Notes\n-----")[1]
    interp = inspect.getdoc(manifit.make_interp_spline).split("method : str")[1]
    for m in manifit.METHODS:
        assert re.search(rf'^`"{re.escape(m)}"` — ', methods_page, re.M), f"{m}: methods.md"
        assert re.search(rf'^\| `"{re.escape(m)}"`', methods_page, re.M), f"{m}: methods table"
        assert re.search(rf'^\| `"{re.escape(m)}"`', readme, re.M), f"{m}: README table"
        assert f'``"{m}"``' in param and f'``"{m}"``' in interp, f"{m}: `method` parameter"
        assert re.search(rf"^{re.escape(m)} ", notes, re.M), f"{m}: the Notes table"


def test_the_default_method_is_stated_once_per_place():
    """The docstring of make_smoothing_spline and the README table name the
    default; the other places defer to them."""
    default = inspect.signature(manifit.make_smoothing_spline).parameters["method"].default
    assert f'the\n    default is ``"{default}"``' in inspect.getdoc(manifit.make_smoothing_spline) \
        or f'default is ``"{default}"``' in inspect.getdoc(manifit.make_smoothing_spline)
    assert f'| `"{default}"` (default) |' in _text("README.md")
    for page in PAGES:
        assert "(default) |" not in _text(page) or page == "README.md", page
    for func in (manifit.select_lam, manifit.cross_validate, manifit.make_interp_spline):
        assert inspect.signature(func).parameters["method"].default == default


def test_one_statement_of_the_dependencies():
    deps = re.search(r"^dependencies = \[(.*?)\]", _text("pyproject.toml"), re.M | re.S).group(1)
    names = re.findall(r'"([A-Za-z0-9_.-]+)', deps)
    assert names
    for page in ("README.md", "docs/getting_started.md"):
        sentence = re.search(r"[^.]*run-time\s+dependenc[^.]*\.", _text(page))
        assert sentence, page
        for name in names:
            assert name in sentence.group(0), f"{page} leaves {name} out: {sentence.group(0)}"


def test_one_statement_of_the_truncation_tolerance():
    said = {page: re.findall(r"within\s+about\s+(1e-\d+)\s+of\s+the\s+full\s+construction",
                             _text(page)) for page in ("README.md", "docs/methods.md")}
    said["make_smoothing_spline"] = re.findall(
        r"within\s+about\s+(1e-\d+)\s+of\s+the\s+full\s+construction",
        inspect.getdoc(manifit.make_smoothing_spline))
    assert all(len(v) == 1 for v in said.values()), said
    assert len({v[0] for v in said.values()}) == 1, said
    default = inspect.signature(manifit.make_smoothing_spline).parameters["tol"].default
    assert f"(default {default:g})" in inspect.getdoc(manifit.make_smoothing_spline)


def test_the_batch_rule_of_lam_is_stated_where_lam_is():
    doc = inspect.getdoc(manifit.make_smoothing_spline)
    lam = doc.split("\nlam : float")[1].split("method : str")[0]
    assert "one number for every\n        curve of a batch" in lam or "for the whole batch" in lam
    assert "**one** ``lam`` for the whole batch" in lam


@pytest.mark.skipif(not (DOCS / "_generated" / "tables.md").exists(),
                    reason="the tables are generated by `make docs`")
def test_generated_tables_are_not_top_level_sections():
    heads = [line for line in (DOCS / "_generated" / "tables.md").read_text().splitlines()
             if line.startswith("#")]
    assert heads and all(line.startswith("### ") for line in heads), heads


def test_package_metadata_names_licence_and_authors():
    """``pip show manifit`` has a licence with every pip: the `License:` field
    (``license = {text = ...}``), not only ``License-Expression:``, which older
    pips do not show; the authors are the LICENSE's copyright holders."""
    text = _text("pyproject.toml")
    licence = _text("LICENSE")
    assert re.search(r'^license = \{text = "BSD-3-Clause"\}$', text, re.M)
    assert licence.startswith("BSD 3-Clause License")
    holder = re.search(r"Copyright \(c\) \d{4}, (.+)", licence).group(1).strip()
    assert f'authors = [{{name = "{holder}"}}]' in text
    assert '"Typing :: Typed"' in text and "license-files" not in text
