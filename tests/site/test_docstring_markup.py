"""tools/docstring_markup.py: Sphinx markup in docstrings to the Markdown mkdocstrings renders."""

import pytest

KNOWN = {
    "train": "curiousq.agents.train",
    "curiousq.agents.train": "curiousq.agents.train",
    "Agent.act": "curiousq.agents.Agent.act",
}


@pytest.fixture
def convert(markup):
    return lambda text: markup.sphinx_to_markdown(text, KNOWN.get)


def test_roles_become_optional_autorefs_links_with_the_short_name_for_a_tilde(convert):
    assert convert(":func:`~curiousq.agents.train`") == (
        '<autoref identifier="curiousq.agents.train" optional><code>train</code></autoref>'
    )
    assert convert(":func:`train`") == (
        '<autoref identifier="curiousq.agents.train" optional><code>train</code></autoref>'
    )
    assert convert(":meth:`Agent.act`") == (
        '<autoref identifier="curiousq.agents.Agent.act" optional><code>Agent.act</code></autoref>'
    )
    assert convert(":func:`the loop <train>`").endswith("<code>the loop</code></autoref>")


def test_an_unknown_target_is_code_without_a_link(convert):
    assert convert(":data:`_PRIVATE` and :class:`numpy.ndarray`") == (
        "<code>_PRIVATE</code> and <code>numpy.ndarray</code>"
    )


def test_inline_code_and_inline_math(convert):
    assert convert("``tau -> inf`` is uniform") == "`tau -> inf` is uniform"
    assert convert(r"temperature :math:`\tau` explores") == r"temperature $\tau$ explores"


def test_a_math_directive_on_one_line_with_continuations_becomes_a_display_block(convert):
    text = (
        "Summary.\n\n"
        ".. math:: U(a) = \\sqrt{x}, \\qquad\n"
        "          a_t = \\arg\\max_a U(a)\n\n"
        "After."
    )
    assert convert(text) == (
        "Summary.\n\n$$\nU(a) = \\sqrt{x}, \\qquad\na_t = \\arg\\max_a U(a)\n$$\n\nAfter."
    )


def test_an_indented_math_directive_with_a_body_after_a_blank_line_keeps_its_indent(convert):
    text = "    Text:\n    .. math::\n\n        y = r + \\gamma\n    Next line."
    assert convert(text) == "    Text:\n\n    $$\n    y = r + \\gamma\n    $$\n\n    Next line."


def test_a_math_directive_without_a_formula_is_an_error(convert):
    with pytest.raises(ValueError, match="no formula"):
        convert(".. math::\n\nNot indented.")


def test_the_extension_resolves_names_where_the_docstring_is(markup, tmp_path):
    import griffe

    pkg = tmp_path / "demo"
    pkg.mkdir()
    (pkg / "__init__.py").write_text(
        '"""The package: see :func:`helper` and :class:`~demo.core.Thing`."""\n'
        "from demo.core import Thing, helper\n",
        encoding="utf-8",
    )
    (pkg / "core.py").write_text(
        '"""Core."""\n\n'
        "def helper():\n"
        '    """Return :math:`x`; see :meth:`Thing.run` and :func:`_hidden`."""\n\n'
        "class Thing:\n"
        '    """A thing."""\n\n'
        "    def run(self):\n"
        '        """Run ``it``."""\n',
        encoding="utf-8",
    )
    loaded = griffe.load(
        "demo", search_paths=[tmp_path], extensions=griffe.load_extensions(markup.SphinxMarkup)
    )
    top = loaded.docstring.value
    assert '<autoref identifier="demo.core.helper" optional><code>helper</code>' in top
    assert '<autoref identifier="demo.core.Thing" optional><code>Thing</code>' in top
    helper = loaded["core.helper"].docstring.value
    assert helper.startswith("Return $x$; see ")
    assert '<autoref identifier="demo.core.Thing.run" optional>' in helper
    assert "<code>_hidden</code>" in helper and "demo.core._hidden" not in helper
    assert loaded["core.Thing.run"].docstring.value == "Run `it`."
