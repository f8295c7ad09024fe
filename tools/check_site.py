"""Open every page of the built site in headless Chromium and check it as a reader sees it.

Usage: ``python tools/check_site.py [SITE_DIR] [--screenshots DIR] [--width 1280]``

The site (``site/`` by default, as ``mkdocs build`` writes it) is served on
localhost; every request to another host is blocked, so the check also proves
that the site renders with no network. For each page it waits for MathJax and
for the widgets, then counts:

- console errors, uncaught exceptions and failed requests (any 4xx/5xx or a
  blocked request to another host);
- broken internal links and anchors (the table of contents included);
- raw TeX left in the page text (``$...$``, ``\\(``, ``\\alpha``...), the
  table of contents included, outside code;
- MathJax errors (``mjx-merror``);
- widget outputs that did not render or have zero height;
- on API pages, leftover Sphinx markup (``:func:``, ``:math:``, ``.. math::``,
  RST double backticks) outside code;
- broken images.

It prints a summary, and exits with status 1 when any of these is found.
Chromium is Debian's (``/usr/bin/chromium``, or ``$CHROMIUM``), driven by
Playwright.
"""

from __future__ import annotations

import argparse
import functools
import http.server
import os
import re
import sys
import threading
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import unquote, urldefrag, urljoin, urlparse

CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]

# ---------------------------------------------------------------- what counts as a leftover
# Raw TeX in reader-visible text: a $...$ pair, a \( \) \[ \] delimiter, $$, or a
# control word such as \alpha or \frac (two letters or more: "\n" in prose is not TeX).
RAW_TEX = re.compile(r"\$\$|\$[^$\s][^$\n]*\$|\\[()\[\]]|\\(?:begin|end)\{|\\[A-Za-z]{2,}")
# Sphinx/RST markup a docstring meant for Sphinx leaves in Markdown-rendered text.
SPHINX = re.compile(
    r":(?:py:)?(?:func|class|meth|mod|data|attr|math|obj|exc|ref|const|term):`?"
    r"|^\s*\.\. [a-z-]+::|\.\. math::|``",
    re.MULTILINE,
)


def find_raw_tex(text: str) -> list[str]:
    """The raw-TeX fragments in ``text`` (reader-visible text, code already removed)."""
    return [m.group(0) for m in RAW_TEX.finditer(text)]


def find_sphinx_markup(text: str) -> list[str]:
    """The Sphinx/RST fragments in ``text`` (reader-visible text, code already removed)."""
    return [m.group(0).strip() for m in SPHINX.finditer(text)]


def link_target(href: str, page_url: str, base: str) -> tuple[str, str] | None:
    """``(path, anchor)`` of an internal link relative to the site root, or None for another host.

    ``path`` is normalised the way a static server maps it: a trailing ``/``
    means ``index.html``.
    """
    absolute = urljoin(page_url, href)
    url, anchor = urldefrag(absolute)
    parsed = urlparse(url)
    if parsed.scheme not in ("http", "https") or not absolute.startswith(base):
        return None
    path = unquote(parsed.path)
    if path.endswith("/"):
        path += "index.html"
    return path.lstrip("/"), unquote(anchor)


# ---------------------------------------------------------------- the page, in the browser
_SETTLE = """
async () => {
  const mj = () => window.MathJax && MathJax.startup && MathJax.startup.promise;
  if (mj()) await MathJax.startup.promise;
  // html-manager leaves each view's <script> in place and renders the widget
  // into a div.widget-subarea just before it
  const pending = () => Array.from(document.querySelectorAll(
      'script[type="application/vnd.jupyter.widget-view+json"]'))
    .filter(s => !(s.previousElementSibling && s.previousElementSibling.matches('.widget-subarea')
                   && s.previousElementSibling.childElementCount > 0)).length;
  for (let i = 0; i < 150 && pending(); i++) await new Promise(r => setTimeout(r, 100));
  if (mj()) await MathJax.startup.promise;
  await document.fonts.ready;
  await new Promise(r => setTimeout(r, 50));
}
"""

_INSPECT = """
() => {
  const skip = 'pre, code, script, style, textarea, svg, template, mjx-container, '
             + 'mjx-assistive-mml, .highlight, .jp-InputArea, .jp-RenderedText, '
             + '.md-search, .md-source, .doc-signature';
  function visibleText(root) {
    if (!root) return '';
    const out = [];
    const walker = document.createTreeWalker(root, NodeFilter.SHOW_TEXT);
    for (let n = walker.nextNode(); n; n = walker.nextNode()) {
      const el = n.parentElement;
      if (el && !el.closest(skip) && n.textContent.trim()) out.push(n.textContent);
    }
    return out.join('\\n');
  }
  const toc = document.querySelector('.md-sidebar--secondary');
  const article = document.querySelector('article') || document.body;
  const views = Array.from(document.querySelectorAll(
      'script[type="application/vnd.jupyter.widget-view+json"]'));
  const rendered = views.map(s => s.previousElementSibling)
    .filter(el => el && el.matches('.widget-subarea') && el.childElementCount > 0);
  const widgets = rendered.map(el => Math.round(el.getBoundingClientRect().height));
  const images = Array.from(document.querySelectorAll('article img')).map(img => ({
    src: img.currentSrc.slice(0, 80),
    broken: img.complete && img.naturalWidth === 0,
    natural: img.naturalWidth,
    shown: Math.round(img.getBoundingClientRect().width),
  }));
  return {
    text: visibleText(article),
    toc: visibleText(toc),
    links: Array.from(document.querySelectorAll('a[href]')).map(a => a.getAttribute('href')),
    ids: Array.from(document.querySelectorAll('[id], a[name]')).map(e => e.id || e.name),
    formulas: document.querySelectorAll('mjx-container').length,
    mathErrors: Array.from(document.querySelectorAll('mjx-merror'))
      .map(e => e.getAttribute('data-mjx-error') || e.textContent).slice(0, 5),
    unrenderedWidgets: views.length - rendered.length,
    widgetHeights: widgets,
    snapshotNotes: document.querySelectorAll('.widget-snapshot-note').length,
    images: images,
  };
}
"""


@dataclass
class PageReport:
    path: str
    errors: dict[str, list[str]] = field(default_factory=lambda: defaultdict(list))
    formulas: int = 0
    widgets: int = 0
    images: int = 0
    smallest_image_scale: float | None = None
    ids: set[str] = field(default_factory=set)
    links: list[tuple[str, str, str]] = field(default_factory=list)  # href, path, anchor


def _serve(site: Path) -> tuple[http.server.ThreadingHTTPServer, str]:
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    handler = functools.partial(Quiet, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, f"http://127.0.0.1:{server.server_address[1]}/"


def site_pages(site: Path) -> list[str]:
    """The HTML pages of the built site, relative to it (the 404 page and assets excluded)."""
    return sorted(
        p.relative_to(site).as_posix()
        for p in site.rglob("*.html")
        if p.name != "404.html" and "assets" not in p.relative_to(site).parts
    )


def check_page(page, base: str, path: str, api: bool) -> PageReport:
    report = PageReport(path)
    errors = report.errors

    def on_console(msg):
        if msg.type == "error":
            errors["console error"].append(msg.text[:200])

    def on_response(response):
        if response.status >= 400:
            errors["failed request"].append(f"{response.status} {response.url[:120]}")

    def on_failed(request):
        # ERR_ABORTED: cancelled by the browser (the next navigation), not missing; a missing
        # file is a 404 response, and a request to another host is recorded by the route
        if "ERR_ABORTED" not in (request.failure or "") and request.url.startswith(base):
            errors["failed request"].append(f"{request.failure} {request.url[:120]}")

    page.on("console", on_console)
    page.on("pageerror", lambda exc: errors["uncaught exception"].append(str(exc)[:200]))
    page.on("response", on_response)
    page.on("requestfailed", on_failed)
    try:
        page.goto(base + path, wait_until="load", timeout=60_000)
        page.evaluate(_SETTLE)
        seen = page.evaluate(_INSPECT)
    finally:
        page.remove_listener("console", on_console)
        page.remove_listener("response", on_response)
        page.remove_listener("requestfailed", on_failed)

    for where, text in (("page", seen["text"]), ("table of contents", seen["toc"])):
        for fragment in find_raw_tex(text):
            errors[f"raw TeX ({where})"].append(fragment)
        if api:
            for fragment in find_sphinx_markup(text):
                errors[f"Sphinx markup ({where})"].append(fragment)
    errors["MathJax error"].extend(seen["mathErrors"])
    if seen["unrenderedWidgets"]:
        errors["widget not rendered"].append(f"{seen['unrenderedWidgets']} widget view(s)")
    zero = [h for h in seen["widgetHeights"] if h <= 0]
    if zero:
        errors["widget of zero height"].append(f"{len(zero)} of {len(seen['widgetHeights'])}")
    widgets = len(seen["widgetHeights"]) + seen["unrenderedWidgets"]
    if widgets and seen["snapshotNotes"] < len(seen["widgetHeights"]):
        errors["widget without a snapshot note"].append(
            f"{seen['snapshotNotes']} notes for {len(seen['widgetHeights'])} widgets"
        )
    report.formulas = seen["formulas"]
    report.widgets = len(seen["widgetHeights"])
    report.images = len(seen["images"])
    scales = []
    for img in seen["images"]:
        if img["broken"]:
            errors["broken image"].append(img["src"])
        elif img["natural"] > 0 and img["shown"] > 0:
            scales.append(min(1.0, img["shown"] / img["natural"]))
    report.smallest_image_scale = min(scales) if scales else None
    report.ids = set(seen["ids"])
    page_url = base + path
    for href in seen["links"]:
        target = link_target(href, page_url, base)
        if target is not None:
            report.links.append((href, *target))
    return report


def check_links(site: Path, reports: dict[str, PageReport]) -> None:
    """Record, on each page, the internal links whose file or anchor does not exist."""
    for report in reports.values():
        for href, path, anchor in report.links:
            if not (site / path).is_file():
                report.errors["broken link"].append(href)
            elif anchor and path in reports and anchor not in reports[path].ids:
                report.errors["broken anchor"].append(href)


def check_site(
    site: Path, width: int = 1280, screenshots: Path | None = None, only: list[str] | None = None
) -> dict[str, PageReport]:
    """Check every page of ``site``; return a report per page (see the module docstring)."""
    from playwright.sync_api import sync_playwright

    if not (site / "index.html").is_file():
        raise ValueError(f"site: no index.html in {site} (run mkdocs build first)")
    pages = site_pages(site)
    if only:
        pages = [p for p in pages if any(o in p for o in only)]
    server, base = _serve(site)
    reports: dict[str, PageReport] = {}
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            context = browser.new_context(viewport={"width": width, "height": 900})
            blocked: list[str] = []

            def offline(route):  # the site must render with no network
                if route.request.url.startswith(base) or route.request.url.startswith("data:"):
                    route.continue_()
                else:
                    blocked.append(route.request.url)
                    route.abort()

            context.route("**/*", offline)
            page = context.new_page()
            for path in pages:
                blocked.clear()
                report = check_page(page, base, path, api=path.startswith("api/"))
                report.errors["request to another host"].extend(u[:120] for u in blocked)
                reports[path] = report
                if screenshots is not None:
                    screenshots.mkdir(parents=True, exist_ok=True)
                    name = path.removesuffix("index.html").strip("/").replace("/", "_") or "home"
                    page.screenshot(path=str(screenshots / f"{name}.png"), full_page=False)
            browser.close()
    finally:
        server.shutdown()
    check_links(site, reports)
    return reports


def summary(reports: dict[str, PageReport]) -> tuple[str, int]:
    """A printable summary and the number of problems found."""
    totals: dict[str, int] = defaultdict(int)
    lines = []
    for path, report in reports.items():
        found = {kind: items for kind, items in report.errors.items() if items}
        for kind, items in found.items():
            totals[kind] += len(items)
            shown = "; ".join(dict.fromkeys(items))[:300]
            lines.append(f"  {path}: {len(items)} {kind}: {shown}")
    scales = [r.smallest_image_scale for r in reports.values() if r.smallest_image_scale]
    head = [
        f"pages: {len(reports)}",
        f"formulas rendered: {sum(r.formulas for r in reports.values())}",
        f"widgets rendered: {sum(r.widgets for r in reports.values())}",
        f"images: {sum(r.images for r in reports.values())}"
        + (f" (smallest shown at {min(scales):.0%} of its width)" if scales else ""),
        f"internal links checked: {sum(len(r.links) for r in reports.values())}",
    ]
    problems = sum(totals.values())
    if problems:
        head.append("problems: " + ", ".join(f"{n} {kind}" for kind, n in sorted(totals.items())))
    else:
        head.append(
            "problems: none (0 console errors, 0 raw TeX, 0 broken links or anchors, "
            "0 MathJax errors, 0 empty widgets, 0 Sphinx leftovers)"
        )
    return "\n".join(head + lines), problems


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("site", nargs="?", default="site", type=Path)
    parser.add_argument("--width", type=int, default=1280, help="viewport width in px")
    parser.add_argument("--screenshots", type=Path, help="save a screenshot of each page here")
    parser.add_argument("--only", nargs="*", help="check only pages whose path contains these")
    args = parser.parse_args(argv)
    reports = check_site(args.site, args.width, args.screenshots, args.only)
    text, problems = summary(reports)
    print(text)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
