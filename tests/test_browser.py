"""The report pages in a real browser: the distribution's Chromium driven by Playwright.

Each page is served over a local HTTP server (a thread of this module, bound to 127.0.0.1) and
loaded in headless Chromium with a fresh user-data folder. A page fails on any of:

- a console error or an uncaught script error;
- a failed request (a network error, or an HTTP status of 400 or more, such as 404);
- an `<img>` whose `naturalWidth` is 0 once loading has settled (missing or undecodable);
- a relative link (`href` or `src`) to a file that does not exist, or an `#anchor` (on the
  page itself or on another local HTML page) that no element's `id` names;
- no `<h1>`, an empty body, a literal backtick in the rendered text (unrendered Markdown);
- no contents list: no `<nav>` and no element with id `contents`.

Pages checked: `reports/default-suite/index.html`, `reports/sweeps/index.html` and every page
named in `SKELBENCH_PAGES` (colon-separated paths). `SKELBENCH_SCREENSHOTS=DIR` saves a
full-page PNG of each. The checks themselves are tested on small synthetic pages, one defect
each, served the same way: each must fail for its defect, and the clean page must pass.

Needs `chromium` on the PATH (Debian: `apt-get install chromium`; another binary with
`SKELBENCH_CHROMIUM=PATH`) and Playwright for Python (`pip install -r tests/requirements.txt`);
Playwright's own browser download is never used. Without either, the module skips with one line
naming what to install.
"""

from __future__ import annotations

import functools
import html.parser
import http.server
import os
import shutil
import tempfile
import threading
import urllib.parse
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
COMMITTED_PAGES = [REPO / "reports" / "default-suite" / "index.html", REPO / "reports" / "sweeps" / "index.html"]
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
LOAD_TIMEOUT_MS = 120_000
# How long the checks wait for the page's images to load or fail once the page has loaded.
IMAGE_WAIT_MS = 60_000
# Schemes of links that are not files of the report (never fetched by the checks).
EXTERNAL_SCHEMES = ("http:", "https:", "mailto:", "data:", "javascript:", "blob:", "about:")
# How many problems of one page the failure message lists.
SHOWN_PROBLEMS = 40

CHROMIUM = os.environ.get("SKELBENCH_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
try:
    from playwright.sync_api import sync_playwright
except ImportError:
    sync_playwright = None

_missing = []
if not CHROMIUM:
    _missing.append("Chromium (apt-get install chromium, or SKELBENCH_CHROMIUM=PATH)")
if sync_playwright is None:
    _missing.append("Playwright for Python (pip install -r tests/requirements.txt)")
if _missing:
    pytest.skip("browser test skipped: install " + " and ".join(_missing), allow_module_level=True)


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # noqa: A002 (the base class's name)
        pass


class Server:
    """A static HTTP server of the folder `root` on 127.0.0.1 (a free port), in a thread."""

    def __init__(self, root: Path):
        self.root = root.resolve()
        handler = functools.partial(_QuietHandler, directory=str(self.root))
        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()

    def url(self, path: Path) -> str:
        rel = path.resolve().relative_to(self.root).as_posix()
        return f"http://127.0.0.1:{self.httpd.server_address[1]}/{urllib.parse.quote(rel)}"

    def close(self):
        self.httpd.shutdown()
        self.httpd.server_close()


def serving_root(page: Path) -> Path:
    """The folder served for `page`: the repository if the page lies in it (so that links
    between report folders resolve), else the folder above the page's own."""
    page = page.resolve()
    return REPO if page.is_relative_to(REPO) else page.parent.parent


class _Ids(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        for name, value in attrs:
            if name == "id" and value is not None:
                self.ids.add(value)


@functools.lru_cache(maxsize=None)
def static_ids(path: Path) -> frozenset[str]:
    """The `id` attributes of a local HTML file (for links to an anchor on another page)."""
    parser = _Ids()
    parser.feed(path.read_text(encoding="utf-8", errors="replace"))
    return frozenset(parser.ids)


def link_problems(page: Path, root: Path, links: list[str], ids: set[str]) -> list[str]:
    """The broken relative links of `page`: `links` are its `href`/`src` values as written,
    `ids` the ids of its rendered DOM; a link starting with `/` is taken from the served
    folder `root`."""
    problems = []
    for link in sorted(set(links)):
        target = link.strip()
        if not target or target.lower().startswith(EXTERNAL_SCHEMES) or target.startswith("//"):
            continue
        parsed = urllib.parse.urlsplit(target)
        fragment = urllib.parse.unquote(parsed.fragment)
        if parsed.path:
            path = urllib.parse.unquote(parsed.path)
            file = (root / path.lstrip("/") if path.startswith("/") else page.parent / path).resolve()
            if parsed.path.endswith("/"):
                file = file / "index.html"
            if not file.exists():
                problems.append(f"missing file: {link!r} ({file} does not exist)")
                continue
            if fragment and file.suffix in (".html", ".htm") and fragment not in static_ids(file):
                problems.append(f"missing anchor: {link!r} (no element of id {fragment!r} in {file.name})")
        elif fragment and fragment not in ids:
            problems.append(f"missing anchor: {link!r} (no element of id {fragment!r})")
    return problems


# Runs in the page: makes every image load now (a lazy one would wait for scrolling), waits
# until each has loaded or failed, and returns what the checks read.
_INSPECT = """
async (IMAGE_WAIT_MS) => {
  const imgs = Array.from(document.images);
  for (const img of imgs) { if (img.loading === 'lazy') img.loading = 'eager'; }
  const settled = Promise.all(imgs.map(img => img.complete ? null :
    new Promise(done => { img.addEventListener('load', done); img.addEventListener('error', done); })));
  // An image still loading after the bound counts as broken (its naturalWidth is still 0).
  await Promise.race([settled, new Promise(done => setTimeout(done, IMAGE_WAIT_MS))]);
  const text = document.body ? document.body.innerText : '';
  return {
    images: imgs.map(img => ({src: img.getAttribute('src'), width: img.naturalWidth})),
    links: Array.from(document.querySelectorAll('[href], [src]'))
      .map(e => e.getAttribute('href') ?? e.getAttribute('src')),
    ids: Array.from(document.querySelectorAll('[id]')).map(e => e.id),
    h1: document.querySelectorAll('h1').length,
    text: text,
    contents: document.querySelector('nav, #contents') !== null,
  };
}
"""


def page_problems(context, server: Server, page_file: Path, screenshots: Path | None = None) -> list[str]:
    """Loads `page_file` from `server` in the browser `context`; returns every problem found
    (empty: the page passes). Each problem starts with its kind (`console error:`, ...)."""
    problems: list[str] = []
    # Chromium asks every site for /favicon.ico unasked and logs its 404 as a console error; that
    # one request is not the page's (a favicon the page links is checked as any other link).
    favicon = server.url(server.root / "favicon.ico")

    def console(m):
        if m.type == "error" and not (m.location.get("url") == favicon and m.text.startswith("Failed to load resource")):
            problems.append(f"console error: {m.text} ({m.location.get('url')})")

    page = context.new_page()
    page.on("console", console)
    page.on("pageerror", lambda e: problems.append(f"console error: uncaught {e}"))
    page.on("requestfailed", lambda r: problems.append(f"failed request: {r.url} ({r.failure})"))
    page.on("response", lambda r: problems.append(f"failed request: {r.url} (HTTP {r.status})") if r.status >= 400 else None)
    try:
        try:
            page.goto(server.url(page_file), wait_until="load", timeout=LOAD_TIMEOUT_MS)
        except Exception as e:  # the page did not load at all: nothing else to check
            return problems + [f"load failed: {str(e).splitlines()[0]}"]
        seen = page.evaluate(_INSPECT, IMAGE_WAIT_MS)
        for img in seen["images"]:
            if img["width"] == 0:
                problems.append(f"broken image: {img['src']!r} (naturalWidth 0)")
        problems += link_problems(page_file, server.root, seen["links"], set(seen["ids"]))
        if seen["h1"] == 0:
            problems.append("no h1: the page has no <h1>")
        text = seen["text"]
        if not text.strip():
            problems.append("empty body: the page renders no text")
        if "`" in text:
            lines = [line.strip() for line in text.splitlines() if "`" in line]
            problems.append(f"backtick: {len(lines)} rendered lines hold a literal backtick, first: {lines[0][:120]!r}")
        if not seen["contents"]:
            problems.append("no contents list: no <nav> and no element with id 'contents'")
        if screenshots is not None:
            screenshots.mkdir(parents=True, exist_ok=True)
            name = "_".join(page_file.resolve().relative_to(server.root).with_suffix("").parts) + ".png"
            page.screenshot(path=str(screenshots / name), full_page=True, timeout=LOAD_TIMEOUT_MS)
    finally:
        page.close()
    return problems


@pytest.fixture(scope="module")
def browser():
    """A headless Chromium context with a fresh user-data folder, for this module."""
    with tempfile.TemporaryDirectory(prefix="skelbench-chromium-") as profile, sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            profile, executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS
        )
        try:
            yield context
        finally:
            context.close()


def pages_to_check() -> list[Path]:
    extra = [Path(p) for p in os.environ.get("SKELBENCH_PAGES", "").split(":") if p]
    return COMMITTED_PAGES + [p if p.is_absolute() else Path.cwd() / p for p in extra]


def _page_id(page: Path) -> str:
    page = page.resolve()
    return page.relative_to(REPO).as_posix() if page.is_relative_to(REPO) else str(page)


@pytest.mark.parametrize("page_file", pages_to_check(), ids=_page_id)
def test_page_renders_cleanly(browser, page_file: Path):
    assert page_file.is_file(), f"{page_file}: no such page"
    server = Server(serving_root(page_file))
    try:
        shots = os.environ.get("SKELBENCH_SCREENSHOTS")
        problems = page_problems(browser, server, page_file, Path(shots) if shots else None)
    finally:
        server.close()
    print(f"\n{_page_id(page_file)}: {len(problems)} problems")
    for p in problems[:SHOWN_PROBLEMS]:
        print(f"  {p}")
    assert not problems, (
        f"{_page_id(page_file)}: {len(problems)} problems: "
        + "; ".join(problems[:SHOWN_PROBLEMS])
        + ("; ..." if len(problems) > SHOWN_PROBLEMS else "")
    )


# The synthetic pages: a clean page and one defect each. `{body}` is the clean page's body.
_SVG = '<svg xmlns="http://www.w3.org/2000/svg" width="12" height="8"><rect width="12" height="8" fill="#0072B2"/></svg>'
_CLEAN_BODY = """<h1>Synthetic report</h1>
<nav id="contents"><ul><li><a href="#results">Results</a></li><li><a href="other.html#top">Other page</a></li></ul></nav>
<h2 id="results">Results</h2>
<p>A figure and its data: <a href="chart.csv">CSV</a>, <code>rel_l2</code> in percent.</p>
<img src="chart.svg" alt="chart" width="120">
"""


def _page(body: str, head: str = "") -> str:
    return f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>t</title>{head}</head>\n<body>\n{body}</body></html>\n'


SYNTHETIC = {
    # name: (page text, the kind of problem it must raise)
    "clean": (_page(_CLEAN_BODY), None),
    # A good image inside a closed <details> (long tables are folded so) must not count as broken.
    "clean_folded_image": (_page(_CLEAN_BODY + '<details><summary>more</summary><img src="chart.svg" alt="c" loading="lazy"></details>'), None),
    "folded_missing_image": (_page(_CLEAN_BODY + '<details><summary>more</summary><img src="nowhere.svg" alt="c"></details>'), "broken image"),
    "missing_image": (_page(_CLEAN_BODY + '<img src="nowhere.png" alt="x">'), "broken image"),
    "undecodable_image": (_page(_CLEAN_BODY + '<img src="corrupt.png" alt="x">'), "broken image"),
    "lazy_missing_image": (_page(_CLEAN_BODY + '<div style="height:30000px"></div><img loading="lazy" src="nowhere.png" alt="x">'), "broken image"),
    "console_error": (_page(_CLEAN_BODY + "<script>console.error('synthetic failure');</script>"), "console error"),
    "uncaught_error": (_page(_CLEAN_BODY + "<script>throw new Error('synthetic');</script>"), "console error"),
    "missing_stylesheet": (_page(_CLEAN_BODY, '<link rel="stylesheet" href="missing.css">'), "failed request"),
    "missing_anchor": (_page(_CLEAN_BODY + '<p><a href="#nowhere">see</a></p>'), "missing anchor"),
    "missing_anchor_elsewhere": (_page(_CLEAN_BODY + '<p><a href="other.html#nowhere">see</a></p>'), "missing anchor"),
    "missing_linked_favicon": (_page(_CLEAN_BODY, '<link rel="icon" href="favicon.ico">'), "missing file"),
    "missing_root_relative_file": (_page(_CLEAN_BODY + '<p><a href="/site/nowhere.csv">data</a></p>'), "missing file"),
    "missing_linked_file": (_page(_CLEAN_BODY + '<p><a href="../sweeps/index.html">sweeps</a></p>'), "missing file"),
    "no_h1": (_page(_CLEAN_BODY.replace("<h1>Synthetic report</h1>", "<h2>Synthetic report</h2>")), "no h1"),
    "empty_body": (_page("<h1></h1><nav></nav>"), "empty body"),
    "literal_backtick": (_page(_CLEAN_BODY + "<p>Run `skelbench run`.</p>"), "backtick"),
    "no_contents": (_page(_CLEAN_BODY.replace('<nav id="contents">', "<div>").replace("</nav>", "</div>")), "no contents list"),
}


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """The synthetic pages in `site/` of a temporary folder, beside the files they link."""
    site = tmp_path_factory.mktemp("synthetic") / "site"
    site.mkdir()
    (site / "chart.svg").write_text(_SVG)
    (site / "chart.csv").write_text("x,y\n1,2\n")
    (site / "corrupt.png").write_bytes(b"\x89PNG\r\n\x1a\n not an image")
    (site / "other.html").write_text(_page('<h1 id="top">Other</h1><nav>none</nav><p>text</p>'))
    for name, (text, _) in SYNTHETIC.items():
        (site / f"{name}.html").write_text(text)
    server = Server(site.parent)
    yield site, server
    server.close()


@pytest.mark.parametrize("name", list(SYNTHETIC))
def test_checks_catch_each_synthetic_defect(browser, synthetic, name: str):
    site, server = synthetic
    expected = SYNTHETIC[name][1]
    problems = page_problems(browser, server, site / f"{name}.html")
    print(f"\nsynthetic {name}: {problems}")
    if expected is None:
        assert problems == [], f"the clean synthetic page must pass: {problems}"
    else:
        assert any(p.startswith(expected + ":") for p in problems), f"{name}: expected a {expected!r} problem, got {problems}"


def test_screenshot_is_written(browser, synthetic, tmp_path):
    site, server = synthetic
    assert page_problems(browser, server, site / "clean.html", tmp_path / "shots") == []
    shot = tmp_path / "shots" / "site_clean.png"
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
