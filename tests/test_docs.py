"""The built documentation site in a real browser (headless Chromium).

Run after ``make docs``: ``python -m pytest tests/test_docs.py -m docs``.  Skipped
unless ``docs/_build/html`` exists, Playwright is installed (the ``docs`` extra)
and a Chromium executable is found (``MANIFIT_CHROMIUM`` or ``chromium`` /
``chromium-browser`` / ``google-chrome`` on the PATH).  The site is served on
localhost; each page must load without a console error, a failed request, a
broken image or a broken internal link.
"""

import functools
import http.server
import os
import shutil
import threading
from pathlib import Path
from urllib.parse import urldefrag, urljoin, urlparse

import pytest

pytestmark = pytest.mark.docs

SITE = Path(__file__).resolve().parents[1] / "docs" / "_build" / "html"
PAGES = [
    "index.html",
    "auto_examples/index.html",
    "auto_examples/plot_08_circle_unrolled.html",
    "api/generated/manifit.make_smoothing_spline.html",
    "errata.html",
    "methods.html",
]


def _chromium():
    env = os.environ.get("MANIFIT_CHROMIUM")
    if env:
        return env
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.fixture(scope="module")
def server():
    if not (SITE / "index.html").exists():
        pytest.skip("docs/_build/html is not built (run `make docs`)")
    handler = functools.partial(_QuietHandler, directory=str(SITE))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}/"
    httpd.shutdown()
    httpd.server_close()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def browser():
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright not installed")
    exe = _chromium()
    if exe is None:
        pytest.skip("no Chromium executable found")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, headless=True,
                              args=["--no-sandbox", "--disable-gpu"])
        yield b
        b.close()


def _load(browser, url):
    """Open `url`; return the page and the problems seen while loading it."""
    page = browser.new_page()
    problems = []
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}")
            if m.type == "error" else None)
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url}"))
    page.on("response", lambda r: problems.append(f"HTTP {r.status}: {r.url}")
            if r.status >= 400 else None)
    page.goto(url, wait_until="networkidle")
    return page, problems


@pytest.mark.parametrize("path", PAGES)
def test_page_loads_cleanly(server, browser, path):
    page, problems = _load(browser, urljoin(server, path))
    try:
        broken = page.evaluate(
            "() => Array.from(document.images)"
            ".filter(i => !i.complete || i.naturalWidth === 0).map(i => i.src)")
        assert not broken, f"{path}: images that did not load: {broken}"
        assert not problems, f"{path}: " + "; ".join(problems)
        assert page.title(), f"{path}: no title"
    finally:
        page.close()


@pytest.mark.parametrize("path", PAGES)
def test_internal_links_resolve(server, browser, path):
    page, _ = _load(browser, urljoin(server, path))
    try:
        hrefs = page.evaluate("() => Array.from(document.querySelectorAll('a[href]'))"
                              ".map(a => a.href)")
        ids = set(page.evaluate("() => Array.from(document.querySelectorAll('[id]'))"
                                ".map(e => e.id)"))
    finally:
        page.close()
    host = urlparse(server).netloc
    bad = []
    for href in hrefs:
        u = urlparse(href)
        if u.scheme not in ("http", "https") or u.netloc != host:
            continue
        base, frag = urldefrag(href)
        target = SITE / u.path.lstrip("/")
        if target.is_dir():
            target = target / "index.html"
        if not target.exists():
            bad.append(href)
        elif frag and base == urldefrag(urljoin(server, path))[0] and frag not in ids:
            bad.append(href)
        elif frag and target.suffix == ".html" and base != urldefrag(urljoin(server, path))[0]:
            text = target.read_text(encoding="utf-8", errors="replace")
            if f'id="{frag}"' not in text:
                bad.append(href)
    assert not bad, f"{path}: broken internal links: {sorted(set(bad))}"


def test_gallery_has_figures(server, browser):
    page, problems = _load(browser, urljoin(server, "auto_examples/index.html"))
    try:
        thumbs = page.evaluate("() => document.querySelectorAll('.sphx-glr-thumbcontainer').length")
        assert thumbs >= 8, f"the gallery has {thumbs} examples"
    finally:
        page.close()
    for name in sorted(p.name for p in (SITE / "auto_examples").glob("plot_*.html")):
        page, problems = _load(browser, urljoin(server, f"auto_examples/{name}"))
        try:
            n = page.evaluate("() => Array.from(document.querySelectorAll('img.sphx-glr-single-img,"
                              " img.sphx-glr-multi-img')).filter(i => i.naturalWidth > 0).length")
            assert n >= 1, f"{name}: no rendered figure"
            assert not problems, f"{name}: " + "; ".join(problems)
        finally:
            page.close()


def test_math_is_rendered(server, browser):
    page, problems = _load(browser, urljoin(server, "api/generated/manifit.make_smoothing_spline.html"))
    try:
        page.wait_for_selector("mjx-container", timeout=15000)
        raw = page.evaluate("() => document.querySelectorAll('div.math').length")
        done = page.evaluate("() => document.querySelectorAll('mjx-container').length")
        assert done >= raw >= 1, f"{done} rendered formulas for {raw} math blocks"
        assert not problems, "; ".join(problems)
    finally:
        page.close()
