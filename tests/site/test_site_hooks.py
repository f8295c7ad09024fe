"""tools/site_hooks.py: what it changes on a notebook page's HTML and table of contents."""

from types import SimpleNamespace

from mkdocs.structure.files import File, Files
from mkdocs.structure.toc import AnchorLink


def _page(src_uri):
    url = src_uri.removesuffix(".ipynb").removesuffix(".md") + "/"
    return SimpleNamespace(file=SimpleNamespace(src_uri=src_uri), url=url)


class NotebookPage(File):
    """A notebook as mkdocs-jupyter makes it: a page of its own (``notebooks/02_x/``)."""

    def is_documentation_page(self):
        return True


def _files(*paths):
    return Files(
        [
            (NotebookPage if p.endswith(".ipynb") else File)(
                p, "/docs", "/site", use_directory_urls=True
            )
            for p in paths
        ]
    )


def test_links_relative_to_the_notebook_file_point_at_the_rendered_pages(site_hooks):
    files = _files("guide/planners.md", "notebooks/02_double_q.ipynb", "index.md")
    page = _page("notebooks/10_metaheuristics.ipynb")
    html = (
        '<a href="../guide/planners.md#a-star">A*</a> <a href="02_double_q.ipynb">next</a> '
        '<a href="../guide/missing.md">gone</a> <a href="https://example.org/x.md">far</a>'
    )
    assert site_hooks.fix_links(html, page, files) == (
        '<a href="../../guide/planners/#a-star">A*</a> <a href="../02_double_q/">next</a> '
        '<a href="../guide/missing.md">gone</a> <a href="https://example.org/x.md">far</a>'
    )


def test_the_toc_takes_the_headings_ids_and_its_math_is_typeset(site_hooks):
    html = (
        '<h1 id="notebook-08">Notebook 08<a class="anchor-link" href="#notebook-08">¶</a></h1>'
        '<h2 id="1-the-improvedagent-class">1. The <code>ImprovedAgent</code> class</h2>'
        '<h3 id="a-detail">a detail</h3><h2 id="5-try-it-alpha">5. Try it: $\\alpha$</h2>'
    )
    top = AnchorLink("Notebook 08", "notebook-08", 1)
    first = AnchorLink("1. The  class", "1-the-class", 2)  # mkdocs-jupyter dropped the code span
    first.children = [AnchorLink("a detail", "a-detail", 3)]
    second = AnchorLink(r"5. Try it: $\alpha$", "5-try-it", 2)
    top.children = [first, second]
    site_hooks.fix_toc(html, [top])
    assert [first.id, first.children[0].id, second.id] == [
        "1-the-improvedagent-class",
        "a-detail",
        "5-try-it-alpha",
    ]
    assert first.title == "1. The ImprovedAgent class" and top.title == "Notebook 08"
    assert second.title == r'5. Try it: <span class="arithmatex">\(\alpha\)</span>'


def test_widgets_get_the_sites_renderer_a_snapshot_note_and_lose_the_cdn_loaders(site_hooks):
    page = _page("notebooks/01_q_learning.ipynb")
    html = (
        "<script>\n(function() {\n  function addWidgetsRenderer() { var s = "
        "'https://unpkg.com/x/embed-amd.js'; }\n}());\n</script>"
        '<!-- Load mathjax -->\n    <script src=""> </script>\n    <!-- MathJax configuration -->\n'
        '    <script type="text/x-mathjax-config">MathJax.Hub.Config({});</script>'
        '<div class="jp-OutputArea-output">'
        + site_hooks.WIDGET_VIEW
        + '{"model_id": "a"}</script></div>'
        + site_hooks.WIDGET_STATE
        + "{}</script>"
    )
    out = site_hooks.widget_html(html, page, "01_q_learning.ipynb")
    assert "unpkg.com" not in out and "x-mathjax-config" not in out and 'src=""' not in out
    assert out.count('class="widget-snapshot-note"') == 1
    assert out.index("widget-snapshot-note") < out.index(site_hooks.WIDGET_VIEW)
    assert "jupyter lab nb/01_q_learning.ipynb" in out
    assert out.rstrip().endswith(
        '<script src="../../javascripts/vendor/html-manager/embed.js" defer></script>'
    )
    plain = "<p>no widgets here</p>"
    assert site_hooks.widget_html(plain, page, "01_q_learning.ipynb") == plain


def test_every_notebook_page_links_its_download(site_hooks):
    page = _page("notebooks/solutions/01_q_learning.ipynb")
    link = site_hooks.download_link("01_q_learning.ipynb", site_hooks._guide(page))
    assert '<a href="01_q_learning.ipynb" download>' in link
    assert 'href="../../../getting-started/#the-notebooks"' in link
