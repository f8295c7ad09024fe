r"""A Griffe extension: the docstrings' Sphinx markup, rendered by mkdocstrings as intended.

The library's docstrings are written for Sphinx (numpydoc sections with RST
roles), but mkdocstrings renders docstrings as Markdown, where
``:func:`train``` stays on the page as text. This extension rewrites every
docstring of the package as it is loaded, before mkdocstrings parses it; the
source files are not touched:

=================================  ===============================================
Sphinx                             Markdown (rendered by mkdocstrings)
=================================  ===============================================
``:func:`~curiousq.agents.train``  a link to the object, shown as ``train``
``:class:`Agent```                 a link (the name resolved where the docstring is)
````code````                       ```code``` (inline code)
``:math:`\tau```                   ``$\tau$`` (inline math, pymdownx.arithmatex)
``.. math:: x = 1``                a ``$$ ... $$`` display block
=================================  ===============================================

A role's target is resolved like Python resolves a name in the docstring's
module (griffe's ``Object.resolve``: members, then imports, then the enclosing
scopes), then as a unique object name anywhere in the package. The link is an
*optional* autorefs reference: a target that the site does not document (a
private helper) is shown as code, not as a broken link.

Used from ``mkdocs.yml``::

    extensions:
      - tools/docstring_markup.py:SphinxMarkup
"""

from __future__ import annotations

import re
from collections.abc import Callable
from html import escape

import griffe

ROLE = re.compile(
    r":(?:py:)?(?P<role>func|class|meth|mod|data|attr|obj|exc|const|math):`(?P<body>[^`]+)`"
)
DOUBLE_BACKTICKS = re.compile(r"``(?P<code>[^`]+?)``")
MATH_DIRECTIVE = re.compile(r"^(?P<indent>[ \t]*)\.\. math::[ \t]*(?P<rest>.*)$")


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip())


def math_blocks(text: str) -> str:
    """Each ``.. math::`` directive (inline or indented body) as a ``$$`` display block."""
    lines = text.split("\n")
    out: list[str] = []
    i = 0
    while i < len(lines):
        match = MATH_DIRECTIVE.match(lines[i])
        if match is None:
            out.append(lines[i])
            i += 1
            continue
        base = len(match["indent"])
        body = [match["rest"].strip()] if match["rest"].strip() else []
        i += 1
        while i < len(lines):
            line = lines[i]
            if line.strip() and _indent(line) > base:
                body.append(line.strip())
                i += 1
            elif not line.strip() and (not body or _next_is_indented(lines, i, base)):
                i += 1  # the blank line between the directive and its indented body
            else:
                break
        if not body:
            raise ValueError(f"docstring: a '.. math::' directive with no formula: {lines!r}")
        pad = match["indent"]
        if out and out[-1].strip():
            out.append("")
        out.extend([f"{pad}$$", *(f"{pad}{b}" for b in body), f"{pad}$$"])
        if i < len(lines) and lines[i].strip():
            out.append("")
    return "\n".join(out)


def _next_is_indented(lines: list[str], i: int, base: int) -> bool:
    for line in lines[i:]:
        if line.strip():
            return _indent(line) > base
    return False


def _reference(body: str, resolve: Callable[[str], str | None]) -> str:
    """A role's ``title <target>``, ``~a.b.c`` or ``a.b.c`` as an optional autorefs link."""
    explicit = re.fullmatch(r"(?P<title>.+?)\s*<(?P<target>[^>]+)>", body)
    if explicit:
        title, target = explicit["title"], explicit["target"]
    else:
        target = body.lstrip("~")
        title = target.split(".")[-1] if body.startswith("~") else target
    target = target.lstrip("~.").removesuffix("()")
    shown = f"<code>{escape(title)}</code>"
    full = resolve(target)
    if full is None:
        return shown
    return f'<autoref identifier="{escape(full)}" optional>{shown}</autoref>'


def sphinx_to_markdown(text: str, resolve: Callable[[str], str | None]) -> str:
    """``text`` (a docstring) with its Sphinx markup turned into Markdown (see the module doc).

    ``resolve(name)`` gives the full path of a role's target, or None when it
    names nothing known (then the name is shown as code, without a link).
    """

    def role(match: re.Match) -> str:
        if match["role"] == "math":
            return f"${match['body'].strip()}$"
        return _reference(match["body"], resolve)

    text = math_blocks(text)
    text = ROLE.sub(role, text)
    return DOUBLE_BACKTICKS.sub(lambda m: f"`{m['code']}`", text)


def _objects(obj: griffe.Object) -> list[griffe.Object]:
    """``obj`` and everything defined in it (aliases, which are imports, left out)."""
    found = [obj]
    for member in obj.members.values():
        if not member.is_alias:
            found.extend(_objects(member))
    return found


class SphinxMarkup(griffe.Extension):
    """Rewrite the Sphinx markup of every docstring of a loaded package (see the module doc)."""

    def on_package(self, *, pkg: griffe.Module, **kwargs) -> None:
        objects = _objects(pkg)
        by_name: dict[str, set[str]] = {}
        for obj in objects:
            by_name.setdefault(obj.name, set()).add(obj.path)
        for obj in objects:
            if obj.docstring is not None:
                obj.docstring.value = sphinx_to_markdown(
                    obj.docstring.value, self._resolver(pkg, obj, by_name)
                )

    @staticmethod
    def _resolver(
        pkg: griffe.Module, obj: griffe.Object, by_name: dict[str, set[str]]
    ) -> Callable[[str], str | None]:
        def resolve(name: str) -> str | None:
            head, _, rest = name.partition(".")
            if head == pkg.name:
                try:
                    return pkg[rest].path if rest else pkg.path
                except (KeyError, griffe.AliasResolutionError):
                    return None
            scope = obj if obj.is_module or obj.is_class else obj.parent
            try:
                path = scope.resolve(head)
            except (griffe.NameResolutionError, AttributeError):
                path = None
            if path is not None:
                return f"{path}.{rest}" if rest else path
            candidates = {p for p in by_name.get(name.split(".")[-1], set()) if p.endswith(name)}
            return candidates.pop() if len(candidates) == 1 else None

        return resolve
