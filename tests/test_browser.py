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


# The report page's first screen, sorting and sticky heads, in a 1280 x 800 viewport: on a page
# this revision writes (a short run of three configurations on one scene, charts and all), on
# the committed report's page (`SKELBENCH_REPORT_PAGE=PATH` checks another report's page in its
# place, such as one rewritten by `cargo run -p skelbench-report --example rerender`), and on a
# synthetic page carrying the generated page's own style sheet and script around a table of
# known cells.
VIEWPORT = {"width": 1280, "height": 800}
DEFAULT_PAGE = Path(os.environ.get("SKELBENCH_REPORT_PAGE") or REPO / "reports" / "default-suite" / "index.html").resolve()


@pytest.fixture(scope="module")
def generated_page(skelbench, tmp_path_factory) -> Path:
    """`index.html` of `skelbench run` of `zero`, `frame/corrected` and `halfspace/hertz` on `box`
    (1,000 timed updates, charts written), in a temporary folder."""
    import subprocess

    out = tmp_path_factory.mktemp("generated") / "report"
    cmd = [str(skelbench), "run", "--scene", "box", "--method", "zero", "--method", "frame/corrected", "--method", "halfspace/hertz"]
    cmd += ["--updates", "1000", "--warmup", "0", "--no-vertices", "--quiet", "--out", str(out)]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=1800)
    assert done.returncode == 0, f"{' '.join(cmd)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return out / "index.html"


def _open(context, page_file: Path):
    """`page_file` served and loaded in a new 1280 x 800 tab: `(tab, server)`, both to close."""
    server = Server(serving_root(page_file))
    tab = context.new_page()
    tab.set_viewport_size(VIEWPORT)
    tab.goto(server.url(page_file), wait_until="load", timeout=LOAD_TIMEOUT_MS)
    return tab, server


# Runs in the page: the boxes (viewport coordinates, px) of the verdict's sentences, of the
# headline figure's image (once it has loaded) and of the contents list.
_FIRST_SCREEN = """
async () => {
  const img = document.querySelector('#fig-headline img');
  if (img && !img.complete) await new Promise(done => { img.addEventListener('load', done); img.addEventListener('error', done); });
  const box = e => { const r = e.getBoundingClientRect(); return {top: r.top, bottom: r.bottom, left: r.left, right: r.right}; };
  const nav = document.querySelector('nav.contents');
  return {
    height: window.innerHeight, width: window.innerWidth,
    sentences: Array.from(document.querySelectorAll('#verdict-words li')).map(li => ({text: li.textContent, box: box(li)})),
    image: img ? {box: box(img), natural: img.naturalWidth, src: img.getAttribute('src')} : null,
    contents: nav ? box(nav) : null,
  };
}
"""


def first_screen_problems(seen: dict) -> list[str]:
    """What keeps the verdict's sentences or the headline figure's image out of the first
    screen (`seen` as `_FIRST_SCREEN` returns it); empty if both are wholly inside it."""
    h, w = seen["height"], seen["width"]
    inside = lambda b: b["top"] >= 0 and b["bottom"] <= h and b["left"] >= 0 and b["right"] <= w  # noqa: E731
    problems = []
    if not seen["sentences"]:
        problems.append("no verdict sentence (#verdict-words li)")
    for s in seen["sentences"]:
        if not inside(s["box"]):
            problems.append(f"sentence outside the {w}x{h} screen: {s['box']} {s['text'][:60]!r}")
    img = seen["image"]
    if img is None:
        problems.append("no headline figure (#fig-headline img)")
    else:
        if img["natural"] == 0:
            problems.append(f"headline image {img['src']!r} did not load")
        if not inside(img["box"]) or img["box"]["bottom"] - img["box"]["top"] < 200:
            problems.append(f"headline image not wholly inside the screen at 200 px tall or more: {img['box']}")
        if seen["contents"] is not None and seen["contents"]["top"] < img["box"]["bottom"]:
            problems.append("the contents list starts above the headline figure's end")
    return problems


@pytest.mark.parametrize("which", ["generated", "committed"])
def test_first_screen_shows_the_verdict_and_the_headline_figure(browser, generated_page, which):
    page_file = generated_page if which == "generated" else DEFAULT_PAGE
    tab, server = _open(browser, page_file)
    try:
        seen = tab.evaluate(_FIRST_SCREEN)
    finally:
        tab.close()
        server.close()
    print(f"\n{which}: {len(seen['sentences'])} sentences, last ends at {max((s['box']['bottom'] for s in seen['sentences']), default=None)} px;"
          f" headline image {seen['image'] and seen['image']['box']} in a {seen['width']}x{seen['height']} screen")
    problems = first_screen_problems(seen)
    assert not problems, f"{_page_id(page_file)}: " + "; ".join(problems)
    assert len(seen["sentences"]) == 3, [s["text"][:40] for s in seen["sentences"]]
    for s, u in zip(seen["sentences"], ["hand (", "eye (", "both ("]):
        assert s["text"].startswith(u), s["text"][:60]


def test_first_screen_check_fails_when_the_figure_is_below(browser, tmp_path):
    """The first-screen check itself: a sentence and an image pushed below 800 px fail it."""
    site = tmp_path / "site"
    site.mkdir()
    (site / "chart.svg").write_text(_SVG)
    body = ('<h1>t</h1><div style="height:700px"></div><ul id="verdict-words"><li>hand (x): y.</li></ul>'
            '<figure id="fig-headline"><img src="chart.svg" style="height:300px"></figure><nav class="contents">c</nav>')
    (site / "low.html").write_text(_page(body))
    tab, server = _open(browser, site / "low.html")
    try:
        problems = first_screen_problems(tab.evaluate(_FIRST_SCREEN))
    finally:
        tab.close()
        server.close()
    print(f"\n{problems}")
    assert any(p.startswith("headline image not wholly inside") for p in problems), problems


def sort_key(cell: str):
    """A cell's key as the page's sorting promises it (README: "The page"): a number, possibly
    after `FAIL` and before `*` or `%`; `within ref. res. (≤ X %)` as X; `None` for `-`,
    `n/a` and empty cells (last either way); otherwise the text itself."""
    import re

    t = cell.strip()
    m = re.fullmatch(r"within ref\. res\. \(≤ ([-+0-9.e]+) ?%\)", t)
    if m:
        return float(m.group(1))
    t = re.sub(r"^FAIL\s*", "", t)
    t = re.sub(r"\s*[*%]$", "", t)
    if t in ("", "-", "n/a"):
        return None
    try:
        return float(t)
    except ValueError:
        return t


# Runs in the page: clicks the head of column `j` of the `k`-th table and returns its rows'
# cells, as text, in their new order.
_CLICK_AND_READ = """
([k, j]) => {
  const table = document.querySelectorAll('table')[k];
  const d = table.closest('details'); if (d) d.open = true;
  table.tHead.rows[0].cells[j].click();
  return Array.from(table.tBodies[0].rows).map(r => Array.from(r.cells).map(c => c.textContent.trim()));
}
"""


# Runs in the page: the index among the page's tables of the first one after the heading
# `#headline` (the table may sit in a `<details>`), -1 if none.
_HEADLINE_TABLE = """
() => {
  let e = document.getElementById('headline');
  while (e && (e = e.nextElementSibling)) {
    const t = e.tagName === 'TABLE' ? e : e.querySelector('table');
    if (t) return Array.from(document.querySelectorAll('table')).indexOf(t);
  }
  return -1;
}
"""


def check_sorted(rows: list[list[str]], j: int, descending: bool) -> list[str]:
    """What is out of order in column `j` of `rows`: the keys present ascending (or descending),
    the missing ones (`None`) after all of them."""
    keys = [sort_key(r[j]) for r in rows]
    present = [k for k in keys if k is not None]
    problems = []
    if keys[: len(present)] != present:
        problems.append(f"a missing cell ('-') before a value: {[r[j] for r in rows]}")
    if present != sorted(present, reverse=descending):
        problems.append(f"not {'descending' if descending else 'ascending'}: {[r[j] for r in rows][:40]}")
    return problems


def _sort_both_ways(tab, k: int, j: int) -> tuple[list, list, list]:
    before = tab.evaluate("k => Array.from(document.querySelectorAll('table')[k].tBodies[0].rows).map(r => Array.from(r.cells).map(c => c.textContent.trim()))", k)
    up = tab.evaluate(_CLICK_AND_READ, [k, j])
    down = tab.evaluate(_CLICK_AND_READ, [k, j])
    return before, up, down


@pytest.mark.parametrize("which", ["generated", "committed"])
def test_a_numeric_column_sorts_ascending_then_descending(browser, generated_page, which):
    page_file = generated_page if which == "generated" else DEFAULT_PAGE
    tab, server = _open(browser, page_file)
    try:
        k = tab.evaluate(_HEADLINE_TABLE)
        assert k >= 0, "no Headline table (the first table after h3#headline)"
        head = tab.evaluate("k => Array.from(document.querySelectorAll('table')[k].tHead.rows[0].cells).map(c => c.textContent.trim())", k)
        j = head.index("rel. L2, mean (%)")
        before, up, down = _sort_both_ways(tab, k, j)
        sort_state = tab.evaluate("([k, j]) => document.querySelectorAll('table')[k].tHead.rows[0].cells[j].getAttribute('aria-sort')", [k, j])
    finally:
        tab.close()
        server.close()
    print(f"\n{which}: {len(up)} rows by {head[j]!r}; ascending {[r[j] for r in up][:6]}...; descending {[r[j] for r in down][:6]}...")
    assert len(up) >= 3
    assert not check_sorted(up, j, descending=False), check_sorted(up, j, descending=False)
    assert not check_sorted(down, j, descending=True), check_sorted(down, j, descending=True)
    # Whole rows move: the same rows, each with its own cells.
    assert sorted(map(tuple, up)) == sorted(map(tuple, before)) == sorted(map(tuple, down))
    assert sort_state == "descending"


# A long synthetic table: its cells in the page's order, and the order that sorting promises
# (by `sort_key`, `-` last, equal keys in the page's order), written out by hand.
_CELLS = ["10", "9.5", "-", "FAIL 120", "1e-3", "within ref. res. (≤ 2.5 %)", "100 *", "-3", "n/a", "25%"]
_ASCENDING = ["-3", "1e-3", "within ref. res. (≤ 2.5 %)", "9.5", "10", "25%", "100 *", "FAIL 120", "-", "n/a"]
_DESCENDING = ["FAIL 120", "100 *", "25%", "10", "9.5", "within ref. res. (≤ 2.5 %)", "1e-3", "-3", "-", "n/a"]
_LONG_ROWS = 120


def _style_and_script(page_file: Path) -> tuple[str, str]:
    import re

    text = page_file.read_text(encoding="utf-8")
    style = re.search(r"<style>\n(.*?)</style>", text, re.S)
    script = re.search(r"<script>\n(.*?)</script>", text, re.S)
    assert style and script, f"{page_file}: no <style> or no <script>"
    return style.group(1), script.group(1)


def _synthetic_table_page(style: str, script: str, sticky: bool = True) -> str:
    rows = "".join(f"<tr><td>m{i:03d}</td><td class=\"num\">{_CELLS[i % len(_CELLS)] if i < len(_CELLS) else i}</td></tr>\n" for i in range(_LONG_ROWS))
    if not sticky:
        style = style.replace("position: sticky", "position: static")
    body = (f"<h1>t</h1><nav id=\"contents\">c</nav><table>\n<thead><tr><th>name</th><th class=\"num\">x (%)</th></tr></thead>\n"
            f"<tbody>\n{rows}</tbody>\n</table>\n<div style=\"height:2000px\"></div>\n<script>\n{script}</script>\n")
    return _page(body, f"<style>\n{style}</style>")


@pytest.fixture(scope="module")
def synthetic_tables(generated_page, tmp_path_factory):
    """The synthetic long-table page with the generated page's style and script, and the same
    without `position: sticky` (which the sticky check must fail)."""
    style, script = _style_and_script(generated_page)
    site = tmp_path_factory.mktemp("tables")
    (site / "long.html").write_text(_synthetic_table_page(style, script))
    (site / "not_sticky.html").write_text(_synthetic_table_page(style, script, sticky=False))
    return site


def test_synthetic_column_sorts_as_promised(browser, synthetic_tables):
    tab, server = _open(browser, synthetic_tables / "long.html")
    try:
        before, up, down = _sort_both_ways(tab, 0, 1)
        by_name = tab.evaluate("() => { const t = document.querySelector('table'); t.tHead.rows[0].cells[0].click(); return Array.from(t.tBodies[0].rows).map(r => r.cells[0].textContent); }")
    finally:
        tab.close()
        server.close()
    # The first rows carry the mixed cells (m000 ...), the others their own index (10 ... 119).
    mixed = lambda rows: [r[1] for r in rows if int(r[0][1:]) < len(_CELLS)]  # noqa: E731
    print(f"\nascending: {[r[1] for r in up][:14]} ...; descending: {[r[1] for r in down][:14]} ...")
    assert mixed(up) == _ASCENDING, mixed(up)
    assert mixed(down) == _DESCENDING, mixed(down)
    assert check_sorted(up, 1, descending=False) == [] and check_sorted(down, 1, descending=True) == []
    assert [r[1] for r in up][-2:] == ["-", "n/a"] and [r[1] for r in down][:2] == ["FAIL 120", "119"]
    # Equal keys keep the page's order: row 0's 10 before row 10's, both ways.
    assert [r[0] for r in up if sort_key(r[1]) == 10] == ["m000", "m010"] == [r[0] for r in down if sort_key(r[1]) == 10]
    # A text column sorts as text, numbers inside names numerically (m002 before m010).
    assert by_name == sorted(by_name), by_name[:5]


# Runs in the page: opens the `k`-th table's `<details>`, scrolls to half-way down it (but at
# least two head rows before its end) and returns the boxes of the table and of its head row's
# cells (what is seen: a sticky cell moves, its row's own box does not), from the top of the
# highest cell to the bottom of the lowest.
_SCROLL_INTO_TABLE = """
async (k) => {
  const table = document.querySelectorAll('table')[k];
  const d = table.closest('details'); if (d) d.open = true;
  const head = table.tHead.rows[0];
  const top = table.getBoundingClientRect().top + window.scrollY;
  const h = table.offsetHeight, hh = head.offsetHeight;
  window.scrollTo(0, top + Math.min(h / 2, h - 2 * hh));
  await new Promise(done => requestAnimationFrame(() => requestAnimationFrame(done)));
  const b = e => { const r = e.getBoundingClientRect(); return {top: r.top, bottom: r.bottom}; };
  const cells = Array.from(head.cells).map(b);
  const seen = {top: Math.min(...cells.map(c => c.top)), bottom: Math.max(...cells.map(c => c.bottom))};
  return {table: b(table), head: seen, height: window.innerHeight, rows: table.tBodies[0].rows.length};
}
"""


def sticky_problems(seen: dict) -> list[str]:
    """What shows that the head row left the screen once the table was scrolled into."""
    problems = []
    if seen["table"]["top"] >= 0:
        problems.append(f"the table's start is still on screen ({seen['table']}): not scrolled into it")
    if not (0 <= seen["head"]["top"] and seen["head"]["bottom"] <= seen["height"]):
        problems.append(f"head row outside the screen: {seen['head']} (table {seen['table']}, screen height {seen['height']})")
    return problems


def _longest_table(tab) -> int:
    return tab.evaluate("() => { const ts = Array.from(document.querySelectorAll('table')); let k = 0; ts.forEach((t, i) => { if (t.tBodies[0].rows.length > ts[k].tBodies[0].rows.length) k = i; }); return k; }")


@pytest.mark.parametrize("which", ["synthetic", "generated", "committed"])
def test_a_long_tables_head_stays_in_view(browser, generated_page, synthetic_tables, which):
    page_file = {"synthetic": synthetic_tables / "long.html", "generated": generated_page, "committed": DEFAULT_PAGE}[which]
    tab, server = _open(browser, page_file)
    try:
        k = _longest_table(tab)
        seen = tab.evaluate(_SCROLL_INTO_TABLE, k)
    finally:
        tab.close()
        server.close()
    print(f"\n{which}: table {k} of {seen['rows']} rows, scrolled to its box {seen['table']}; head row at {seen['head']}")
    problems = sticky_problems(seen)
    assert not problems, problems


def test_sticky_check_fails_without_sticky_heads(browser, synthetic_tables):
    tab, server = _open(browser, synthetic_tables / "not_sticky.html")
    try:
        seen = tab.evaluate(_SCROLL_INTO_TABLE, 0)
    finally:
        tab.close()
        server.close()
    print(f"\nwithout sticky heads: head row at {seen['head']}")
    assert any(p.startswith("head row outside") for p in sticky_problems(seen))


def test_generated_page_renders_cleanly(browser, generated_page):
    server = Server(serving_root(generated_page))
    try:
        problems = page_problems(browser, server, generated_page)
    finally:
        server.close()
    print(f"\ngenerated page: {len(problems)} problems")
    assert not problems, "; ".join(problems[:SHOWN_PROBLEMS])
