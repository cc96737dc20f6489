"""The built documentation site says only what its examples computed.

Run after ``make docs`` (skipped while ``docs/_build/html`` is not built; no
browser needed, unlike ``tests/test_docs.py``): the gallery pages show no
warning, no stray repr (``Text(0.5, 1.0, ...)``) and no path of the machine
that built them; every thumbnail has content; the claims of the SPD page's text
hold in the numbers the page printed.
"""

import html
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SITE = ROOT / "docs" / "_build" / "html"
GALLERY = SITE / "auto_examples"
EXAMPLES = sorted(p.stem for p in (ROOT / "examples").glob("plot_*.py"))

pytestmark = pytest.mark.skipif(not (GALLERY / "index.html").exists(),
                                reason="docs/_build/html is not built (run `make docs`)")

_OUT = re.compile(r'<div class="sphx-glr-script-out[^"]*"[^>]*>(.*?)</pre>', re.S)
_BAD = [
    # as Python prints them: "path:line: SomeWarning: message", "Traceback (most ..."
    (re.compile(r"\w*Warning: |:\d+: |warnings\.warn|Traceback \("), "a warning or traceback"),
    (re.compile(r"^\s*\[?<?(Text|Line2D|Legend|matplotlib\.\w+|Axes\w*)[(<. ]", re.M),
     "a repr of an expression's value"),
    (re.compile(r"(?<![\w.])/(home|tmp|usr|work|Users|opt)/|site-packages|[A-Z]:\\\\"),
     "an absolute path"),
]


def _outputs(name):
    page = (GALLERY / f"{name}.html").read_text(encoding="utf-8")
    return [html.unescape(re.sub(r"<[^>]+>", "", m.group(1))) for m in _OUT.finditer(page)]


def test_every_example_has_a_page():
    assert EXAMPLES and all((GALLERY / f"{name}.html").exists() for name in EXAMPLES)


@pytest.mark.parametrize("name", EXAMPLES)
def test_gallery_page_prints_no_warning_repr_or_path(name):
    bad = [f"{what}: {text.strip()[:200]!r}" for text in _outputs(name)
           for pattern, what in _BAD if pattern.search(text)]
    assert not bad, f"{name}.html shows " + "; ".join(bad)
    page = (GALLERY / f"{name}.html").read_text(encoding="utf-8")
    assert str(ROOT) not in page and "Text(0.5" not in page


def test_the_check_sees_what_it_looks_for():
    """The patterns find a printed warning, a repr and a path."""
    found = {what for text in ("/work/x/_api.py:241: BranchWarning: data lifted",
                               "Text(0.5, 1.0, 'SO(3): smoothed')",
                               "[<matplotlib.lines.Line2D object at 0x7f>]")
             for pattern, what in _BAD if pattern.search(text)}
    assert len(found) == 3
    for fine in ("lam = 0.1 max distance 0.046, (at most 2.73 x)",
                 "the blend on them raises 1 BranchWarning"):
        assert not any(p.search(fine) for p, _ in _BAD), fine


@pytest.mark.parametrize("name", EXAMPLES)
def test_gallery_thumbnail_has_content(name):
    """No thumbnail is a near-blank strip: ink spans most of its height."""
    image = pytest.importorskip("matplotlib.image")
    import numpy as np

    a = image.imread(SITE / "_images" / f"sphx_glr_{name}_thumb.png")
    alpha = a[..., 3] if a.shape[-1] == 4 else np.ones(a.shape[:2])
    ink = (alpha > 0.1) & (a[..., :3].min(-1) < 0.9)
    rows = np.flatnonzero(ink.any(axis=1))
    assert ink.mean() > 0.015 and (rows[-1] - rows[0] + 1) / a.shape[0] > 0.5, name


def test_spd_page_shows_swelling_and_definiteness_in_its_numbers():
    """The text says that the componentwise spline swells (its determinant far above
    every datum's) and the SPD fits do not, and that a fit on SPD(2) stays positive
    definite; the page's printed numbers must say so too."""
    text = "\n".join(_outputs("plot_03_spd"))
    ratio = {m.group(1).strip(): float(m.group(2)) for m in
             re.finditer(r"^(.*): det from .* \(at most ([\d.]+) x", text, re.M)}
    assert ratio["Euclidean(2, 2) (componentwise)"] > 1.5
    assert ratio["SPD(2), affine"] <= 1.05 and ratio["SPD(2), log-Euclidean"] <= 1.05
    verdict = dict(re.findall(r"^\s*(.*?): smallest eigenvalue [-+.\d]+ -> (.*)$", text, re.M))
    assert verdict["SPD(2), affine"] == verdict["SPD(2), log-Euclidean"] == "positive definite"
    assert set(verdict) == set(ratio)
