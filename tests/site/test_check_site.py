"""tools/check_site.py: what it counts as a problem, on text and on a small site in Chromium."""

import pytest


@pytest.mark.parametrize(
    ("text", "found"),
    [
        (r"the rate $\alpha$ here", [r"$\alpha$"]),
        (r"inline \(x\) math", [r"\(", r"\)"]),
        (r"5. Try it: $\alpha$, $\gamma$", [r"$\alpha$", r"$\gamma$"]),
        (r"a control word \frac{1}{2}", [r"\frac"]),
        ("$$\nx\n$$", ["$$", "$$"]),
        (r"\begin{aligned}", [r"\begin{"]),
        ("costs 5 dollars, a newline is \\n", []),
        ("plain text, no math", []),
    ],
)
def test_raw_tex_is_found_in_text(check_site, text, found):
    assert check_site.find_raw_tex(text) == found


@pytest.mark.parametrize(
    ("text", "found"),
    [
        ("see :func:`train` and :class:", [":func:`", ":class:"]),
        ("the rate :math:`\\alpha`", [":math:`"]),
        ("text\n.. math:: x = 1\n", [".. math::"]),
        ("a ``literal`` left", ["``", "``"]),
        ("plain: a colon, then func", []),
    ],
)
def test_sphinx_markup_is_found_in_text(check_site, text, found):
    assert check_site.find_sphinx_markup(text) == found


def test_link_target_resolves_pages_anchors_and_skips_other_hosts(check_site):
    check = check_site
    base = "http://127.0.0.1:8000/"
    page = base + "guide/agents/"
    assert check.link_target("../planners/#a-star", page, base) == (
        "guide/planners/index.html",
        "a-star",
    )
    assert check.link_target("#top", page, base) == ("guide/agents/index.html", "top")
    assert check.link_target("../../x.ipynb", page, base) == ("x.ipynb", "")
    assert check.link_target("https://example.org/", page, base) is None
    assert check.link_target("mailto:a@b.c", page, base) is None


def _write(path, html):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(html, encoding="utf-8")


def test_check_site_reports_each_kind_of_problem_and_passes_a_clean_page(
    check_site, chromium, tmp_path
):
    check = check_site
    site = tmp_path / "site"
    _write(
        site / "index.html",
        "<html><body><article><h1 id='top'>Home</h1><p>fine text</p>"
        "<a href='good/'>good</a> <a href='good/#there'>anchor</a></article></body></html>",
    )
    _write(
        site / "good" / "index.html",
        "<html><body><article><p id='there'>ok</p></article></body></html>",
    )
    _write(
        site / "bad" / "index.html",
        "<html><body><article><p>left raw: $\\alpha$</p>"
        "<a href='../missing/'>gone</a> <a href='../good/#nowhere'>no anchor</a>"
        "<img src='../nope.png'></article>"
        "<script>console.error('boom')</script>"
        "<script src='https://cdn.example.org/x.js'></script></body></html>",
    )
    _write(
        site / "api" / "index.html",
        "<html><body><article><p>see :func:<code>train</code></p>"
        "<pre>:func:`in code is fine` $x$</pre></article></body></html>",
    )
    reports = check.check_site(site)
    assert set(reports) == {"index.html", "good/index.html", "bad/index.html", "api/index.html"}
    for clean in ("index.html", "good/index.html"):
        assert not any(reports[clean].errors.values()), reports[clean].errors
    bad = reports["bad/index.html"].errors
    assert bad["raw TeX (page)"] == ["$\\alpha$"]
    assert bad["broken link"] == ["../missing/"]
    assert bad["broken anchor"] == ["../good/#nowhere"]
    assert any("boom" in e for e in bad["console error"])
    assert bad["request to another host"] == ["https://cdn.example.org/x.js"]
    assert any("404" in e and "nope.png" in e for e in bad["failed request"])
    assert bad["broken image"]
    api = reports["api/index.html"].errors
    assert api["Sphinx markup (page)"] == [":func:"]
    assert not api["raw TeX (page)"]  # code is not page text
    text, problems = check.summary(reports)
    assert problems == sum(len(v) for r in reports.values() for v in r.errors.values())
    assert text.startswith("pages: 4") and "broken anchor" in text
    with pytest.raises(ValueError, match=r"no index\.html"):
        check.check_site(tmp_path / "nothing")
