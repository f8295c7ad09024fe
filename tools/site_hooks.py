"""mkdocs hooks for the notebook pages, as a reader of the site sees them.

mkdocs-jupyter renders each notebook to HTML on its own, outside Markdown, so
a few things the Markdown pages get for free need fixing here, page by page
(``on_page_content``), without touching the notebooks:

1. **Widgets** render from their saved state with the site's own copy of
   ``@jupyter-widgets/html-manager`` (``javascripts/vendor/html-manager/embed.js``,
   the bundle that needs no RequireJS), instead of nbconvert's loader, which
   fetched ``embed-amd.js`` from a CDN and failed without RequireJS. The
   MathJax 2 loader and configuration nbconvert adds are dropped: the site's
   MathJax 3 (``javascripts/mathjax.js``) typesets notebook cells too. Each
   widget gets a note above it: it is a snapshot, and how to run it live.
2. **Links** to ``.md`` files and other notebooks, written relative to the
   notebook's file (as they work in Jupyter), point at the rendered pages.
3. **The table of contents** uses the ids the rendered headings really have
   (mkdocs-jupyter computes them twice, two ways, and they differ when a
   heading has a code span), and its ``$...$`` is typeset as math.
4. The page **width** goes to the notebook: no left navigation column
   (``on_page_markdown``), and its figures enlarge on a click
   (``javascripts/figures.js``) rather than through glightbox.
5. A **download link** for the ``.ipynb`` on top of each notebook page; after
   the build, the file served is the notebook as in the repository (no
   outputs), not the executed copy that was rendered.
"""

from __future__ import annotations

import html as html_lib
import posixpath
import re
import shutil
from pathlib import Path

from mkdocs.utils import get_relative_url

EMBED = "javascripts/vendor/html-manager/embed.js"
WIDGET_LOADER = re.compile(
    r"<script>\s*\(function\(\) \{\s*function addWidgetsRenderer\(\).*?</script>", re.DOTALL
)
MATHJAX2 = re.compile(
    r'<!-- Load mathjax -->\s*<script src="[^"]*">\s*</script>\s*'
    r"<!-- MathJax configuration -->\s*<script type=\"text/x-mathjax-config\">.*?</script>",
    re.DOTALL,
)
WIDGET_VIEW = '<script type="application/vnd.jupyter.widget-view+json">'
WIDGET_STATE = '<script type="application/vnd.jupyter.widget-state+json">'
LOCAL_LINK = re.compile(r'href="(?P<path>[^"#:?]+\.(?:md|ipynb))(?P<anchor>#[^"]*)?"')
HEADING = re.compile(
    r'<h(?P<level>[1-6])\b[^>]*\bid="(?P<id>[^"]+)"[^>]*>(?P<inner>.*?)</h(?P=level)>', re.DOTALL
)
ANCHOR_LINK = re.compile(r'<a class="anchor-link"[^>]*>.*?</a>', re.DOTALL)
TAG = re.compile(r"<[^>]+>")
INLINE_MATH = re.compile(r"\$(?P<tex>[^$]+)\$")


def is_notebook(page) -> bool:
    return page.file.src_uri.endswith(".ipynb")


def snapshot_note(notebook: str, guide: str) -> str:
    """The note above each widget: a snapshot, and the one line that runs it live.

    ``notebook`` is the notebook's path in the notebooks folder (``01_q_learning.ipynb``,
    ``solutions/01_q_learning.ipynb``).
    """
    return (
        '<p class="widget-snapshot-note"><strong>Snapshot</strong>: this widget shows the '
        "state it was saved in when the site was built; nothing is computed here. "
        "To run it live: "
        f"<code>curiousq notebooks nb &amp;&amp; jupyter lab nb/{html_lib.escape(notebook)}</code> "
        f'(see <a href="{guide}">Getting started</a>).</p>'
    )


def download_link(notebook: str, guide: str) -> str:
    """The link on top of a notebook page to the ``.ipynb`` served next to it."""
    return (
        f'<p class="notebook-download"><a href="{html_lib.escape(notebook)}" download>'
        f"Download this notebook (<code>{html_lib.escape(notebook)}</code>)</a> and open it "
        f'in Jupyter to run it, widgets included (<a href="{guide}">how</a>).</p>'
    )


def _guide(page) -> str:
    return get_relative_url("getting-started/", page.url) + "#the-notebooks"


def widget_html(html: str, page, notebook: str) -> str:
    """Static widgets from the site's own html-manager; no MathJax 2; a note on each widget.

    ``notebook`` is named in the notes (see :func:`snapshot_note`).
    """
    html = WIDGET_LOADER.sub("", html)
    html = MATHJAX2.sub("", html)
    if WIDGET_STATE not in html:
        return html
    html = html.replace(WIDGET_VIEW, snapshot_note(notebook, _guide(page)) + WIDGET_VIEW)
    src = get_relative_url(EMBED, page.url)
    return html + f'\n<script src="{src}" defer></script>\n'


def fix_links(html: str, page, files) -> str:
    """Links relative to the notebook's file (``../guide/planners.md``) to the rendered pages."""
    folder = posixpath.dirname(page.file.src_uri)

    def repoint(match: re.Match) -> str:
        target = posixpath.normpath(posixpath.join(folder, match["path"]))
        file = files.get_file_from_path(target)
        if file is None or file.url is None:
            return match.group(0)  # left as it is: the site check reports it
        return f'href="{get_relative_url(file.url, page.url)}{match["anchor"] or ""}"'

    return LOCAL_LINK.sub(repoint, html)


def _flat(items) -> list:
    out = []
    for item in items:
        out.append(item)
        out.extend(_flat(item.children))
    return out


def heading_text(inner: str) -> str:
    """A heading's text (HTML-escaped, as a TOC title is) without its tags and its pilcrow link."""
    return TAG.sub("", ANCHOR_LINK.sub("", inner)).strip()


def fix_toc(html: str, toc) -> None:
    """Each TOC entry gets the id and the text of its heading in ``html`` (in order, by level).

    mkdocs-jupyter's TOC drops a heading's code spans (``The `AgentConfig` and
    presets`` became "The and presets", and its id lost the word too); its
    ``$...$`` becomes MathJax-processed math.
    """
    headings = [
        (int(m["level"]), m["id"], heading_text(m["inner"])) for m in HEADING.finditer(html)
    ]
    start = 0
    for item in _flat(toc):
        for k in range(start, len(headings)):
            if headings[k][0] == item.level:
                _, item.id, text = headings[k]
                item.title = text or item.title
                start = k + 1
                break
        item.title = INLINE_MATH.sub(
            lambda m: f'<span class="arithmatex">\\({m["tex"]}\\)</span>', item.title
        )


def on_page_markdown(markdown: str, page, config, files) -> str:
    """Notebook pages: the width for the notebook (no left navigation), their own lightbox.

    The figures of a notebook are wide and multi-panel: without the navigation
    column the content gains about 240 px at 1280 px. glightbox would copy each
    base64 figure into a link (twice the page's weight) and miss the figures
    widgets draw; ``javascripts/figures.js`` enlarges notebook figures instead.
    """
    if is_notebook(page):
        hide = page.meta.setdefault("hide", [])
        if "navigation" not in hide:
            hide.append("navigation")
        page.meta["glightbox"] = False
    return markdown


_DOWNLOADS: dict[Path, Path] = {}  # notebook in docs/ -> where the site serves it


def on_page_content(html: str, page, config, files) -> str:
    if not is_notebook(page):
        return html
    notebook = posixpath.basename(page.file.src_uri)
    in_folder = page.file.src_uri.removeprefix("notebooks/")
    html = widget_html(html, page, in_folder)
    html = fix_links(html, page, files)
    fix_toc(html, page.toc)
    source = Path(config["docs_dir"]) / page.file.src_uri
    _DOWNLOADS[source] = Path(page.file.abs_dest_path).parent / notebook
    return download_link(notebook, _guide(page)) + html


def on_post_build(config) -> None:
    """Serve each notebook as it is in the repository (no outputs) next to its page.

    mkdocs-jupyter copies the file it rendered, the executed copy; this runs after it.
    """
    for source, target in _DOWNLOADS.items():
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, target)
    _DOWNLOADS.clear()
