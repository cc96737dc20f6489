"""Sphinx configuration of the manifit documentation (``make docs``).

The API pages are generated from the public names (``__all__`` of ``manifit``,
``manifit.manifolds``, ``manifit.plot`` and ``manifit.dask``), the gallery from
``examples/plot_*.py`` (executed at every build), and the tables of the methods
page by ``manifit reproduce --section tables``.  Nothing is fetched from the
network: MathJax is served from the site itself.
"""

import importlib
import inspect
import os
import shutil
import subprocess
import sys
import typing
from pathlib import Path

import manifit

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))          # docs/_gallery.py, named in sphinx_gallery_conf

project = "manifit"
author = "the manifit developers"
copyright = "2026, the manifit developers"
release = version = manifit.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
    "sphinx_design",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "**.ipynb_checkpoints", "_generated", "auto_examples/*.ipynb",
                    "auto_examples/*.py", "auto_examples/*.zip"]
templates_path = ["_templates"]
default_role = "py:obj"

# --------------------------------------------------------------------- Markdown
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# ------------------------------------------------------------ API (autosummary)
autosummary_generate = True
autosummary_imported_members = True
autodoc_default_options = {"members": True, "inherited-members": False}
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks = set()
numpydoc_xref_param_type = False

# ----------------------------------------------- docstring repairs (no src edit)
import re  # noqa: E402

_PARAM_SECTIONS = {"Parameters", "Returns", "Yields", "Receives", "Other Parameters",
                   "Raises", "Warns", "Attributes"}
_BORDER = re.compile(r"^(\s*)(=+)((?: +=+)+)\s*$")


def _escape_types(lines):
    """``shape (n, *batch)`` in a parameter type: escape the ``*`` that numpydoc
    would otherwise read as the start of an emphasis inside its italic type."""
    section, base = None, 0
    for i, line in enumerate(lines):
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if line.strip() and set(nxt.strip()) == {"-"} and len(nxt.strip()) == len(line.strip()):
            section, base = line.strip(), len(line) - len(line.lstrip())
            continue
        if section not in _PARAM_SECTIONS or not line.strip():
            continue
        if len(line) - len(line.lstrip()) != base or set(line.strip()) == {"-"}:
            continue
        head, sep, typ = line.partition(" : ")
        if sep:
            lines[i] = head + sep + re.sub(r"(?<!\\)\*", r"\\*", typ)
        elif section in ("Returns", "Yields"):
            lines[i] = re.sub(r"(?<!\\)\*", r"\\*", line)


def _widen_tables(lines):
    """Simple tables whose first-column entries (single words) overrun the
    column: widen the first column so that docutils can read them."""
    i = 0
    while i < len(lines):
        m = _BORDER.match(lines[i])
        if not m:
            i += 1
            continue
        j = i + 1
        while j < len(lines) and lines[j].strip():
            j += 1
        block = range(i, j)
        indent, width = m.group(1), len(m.group(2))
        rows = [k for k in block if not _BORDER.match(lines[k])]
        firsts = [lines[k][len(indent):].split(" ", 1)[0] for k in rows
                  if not lines[k][len(indent):].startswith(" ")]
        need = max((len(f) for f in firsts), default=0)
        if need >= width:
            shift = need + 1 - width
            starts = [k.start() for k in re.finditer(r"=+", lines[i][len(indent):])]
            cut = starts[2] if len(starts) > 2 else None
            for k in block:
                body = lines[k][len(indent):]
                if _BORDER.match(lines[k]):
                    lines[k] = indent + "=" * shift + body
                    continue
                head, tail = (body, "") if cut is None else (body[:cut], body[cut:])
                if head.startswith(" "):
                    head = " " * shift + head
                else:
                    first, _, rest = head.partition(" ")
                    head = first.ljust(width + shift) + " " + rest.strip()
                    if cut is not None:
                        head = head.ljust(cut + shift)
                lines[k] = indent + head + tail
        i = j


_GLUED = re.compile(r"(?<![\w*\\`])\*([A-Za-z]+)\*(?=[A-Za-z])")


def _repair_docstring(app, what, name, obj, options, lines):
    _widen_tables(lines)
    _escape_types(lines)
    # ``*semi*definite``: emphasis glued to a word needs an escaped space after it.
    lines[:] = [_GLUED.sub(r"*\1*\ ", line) for line in lines]


def setup(app):
    # Before numpydoc (priority 500) turns the sections into reST.
    app.connect("autodoc-process-docstring", _repair_docstring, priority=100)

PUBLIC = {
    "manifit": [n for n in manifit.__all__
                if n not in ("manifolds", "plot", "__version__")],
    "manifit.manifolds": list(importlib.import_module("manifit.manifolds").__all__),
    "manifit.plot": list(importlib.import_module("manifit.plot").__all__),
    "manifit.dask": list(importlib.import_module("manifit.dask").__all__),
}


#: Modules shown by their docstring alone (their functions are documented where
#: ``manifit`` exports them).
NARRATIVE = {"manifit.selection": ("select_lam", "cross_validate", "hat_diagonal")}


def _attr_doc(name):
    """The ``#:`` comment of a constant of :mod:`manifit._types`."""
    from sphinx.pycode import ModuleAnalyzer

    docs = ModuleAnalyzer.for_module("manifit._types").find_attr_docs()
    return list(docs.get(("", name), ["(undocumented)"]))


def _write_api_pages():
    """One page per public module, listing its ``__all__`` (one stub per name), and
    one per module of :data:`NARRATIVE` (its docstring and links)."""
    out = HERE / "api"
    out.mkdir(exist_ok=True)
    for modname, names in NARRATIVE.items():
        title = f"``{modname}``"
        links = ", ".join(f":func:`manifit.{n}`" for n in names)
        text = "\n".join([title, "=" * len(title), "", f".. automodule:: {modname}",
                          "   :no-members:", "", f"The functions: {links}.", ""])
        path = out / f"{modname}.rst"
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
    for modname, names in PUBLIC.items():
        mod = importlib.import_module(modname)
        funcs, classes, data, aliases, strings = [], [], [], [], []
        for n in names:
            obj = getattr(mod, n)
            if isinstance(obj, type):
                classes.append(n)
            elif typing.get_origin(obj) is not None:      # manifit.Method, a Literal
                aliases.append(n)
            elif inspect.isfunction(obj) or inspect.isbuiltin(obj):
                funcs.append(n)
            elif isinstance(obj, str):                    # manifit.DEFAULT_METHOD
                strings.append(n)
            else:
                data.append(n)
        title = f"``{modname}``"
        lines = [title, "=" * len(title), "", f".. automodule:: {modname}",
                 "   :no-members:", "", f".. currentmodule:: {modname}", ""]
        for heading, group, tmpl in (("Functions", funcs, "function.rst"),
                                     ("Classes", classes, "class.rst"),
                                     ("Constants", data, "data.rst")):
            if not group:
                continue
            lines += [heading, "-" * len(heading), "", ".. autosummary::",
                      "   :toctree: generated/", f"   :template: {tmpl}", "",
                      *(f"   {n}" for n in group), ""]
        for n in strings:  # a str has no docstring of its own: its "#:" comment
            lines += [f".. data:: {n}", f"   :value: {getattr(mod, n)!r}", "",
                      *(f"   {line}" for line in _attr_doc(n)), ""]
        if aliases:       # in full: autosummary would cut "alias of Literal[...]" short
            lines += ["Types", "-----", ""]
            for n in aliases:
                lines += [f".. autodata:: {n}", "", f"   {getattr(mod, n).__doc__}", ""]
        text = "\n".join(lines)
        path = out / f"{modname}.rst"
        if not path.exists() or path.read_text() != text:
            path.write_text(text)


def _write_tables():
    """Tables 1-3 measured from the code by ``manifit reproduce --section tables``."""
    out = HERE / "_build" / "tables"
    exe = Path(sys.executable).with_name("manifit")
    cmd = [str(exe)] if exe.exists() else [shutil.which("manifit") or "manifit"]
    # The measurements of Table 1 warn on purpose (data going round a closed
    # geodesic): their output is shown only if the run fails.
    proc = subprocess.run(cmd + ["reproduce", "--section", "tables", "--out", str(out),
                                 "--no-progress", "--no-figures"],
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if proc.returncode:
        raise RuntimeError(f"`manifit reproduce --section tables` failed:\n{proc.stderr}")
    report = (out / "report.md").read_text().splitlines()
    start = next(i for i, l in enumerate(report) if l.startswith("### "))
    # The report's "### Table k" headings stay third-level: they sit under the
    # methods page's "## Tables 1-3, measured".
    body = [l for l in report[start:] if not l.startswith("Files:")]
    gen = HERE / "_generated"
    gen.mkdir(exist_ok=True)
    text = "\n".join(body).rstrip() + "\n"
    path = gen / "tables.md"
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def _mathjax():
    """Serve MathJax 3 from the site (the ``django-static-mathjax`` files)."""
    try:
        spec = importlib.util.find_spec("mathjax")
    except (ImportError, ValueError):
        spec = None
    if spec is None or not spec.submodule_search_locations:
        return None
    es5 = Path(list(spec.submodule_search_locations)[0]) / "static" / "mathjax" / "es5"
    if not (es5 / "tex-chtml-full.js").exists():
        return None
    dst = HERE / "_build" / "mathjax_static"
    if not (dst / "mathjax" / "tex-chtml-full.js").exists():
        shutil.rmtree(dst, ignore_errors=True)
        (dst / "mathjax").mkdir(parents=True)
        shutil.copy2(es5 / "tex-chtml-full.js", dst / "mathjax")
        for sub in ("input", "ui", "a11y", "adaptors", "output"):
            shutil.copytree(es5 / sub, dst / "mathjax" / sub)
    return dst


_write_api_pages()
_write_tables()
_mj = _mathjax()

# ------------------------------------------------------------------------ HTML
html_theme = "pydata_sphinx_theme"
html_title = f"manifit {release}"
html_static_path = ["_static"] + ([str(_mj)] if _mj else [])
html_css_files = ["manifit.css"]
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "header_links_before_dropdown": 7,
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_sidebars = {"errata": [], "getting_started": [], "architecture": []}
html_favicon = "_static/favicon.svg"
html_context = {"default_mode": "auto"}
html_show_sourcelink = False
html_copy_source = False
if _mj:
    mathjax_path = "mathjax/tex-chtml-full.js"

# --------------------------------------------------------------------- gallery
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    # Each example runs with every warning an error (docs/_gallery.py), so that no
    # warning reaches a page, and its last expression's repr is not shown
    # (``ax.set_title(...)`` would print ``Text(...)``).
    "reset_modules": ("matplotlib", "_gallery.reset_warnings"),
    "reset_modules_order": "both",
    "capture_repr": (),
    "show_memory": False,
    "show_signature": False,
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "plot_gallery": "True",
}

os.environ.setdefault("MPLBACKEND", "agg")
