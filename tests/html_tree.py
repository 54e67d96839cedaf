"""A strict little HTML tree for the tests, built with the standard library's html.parser.

:func:`parse` fails on a closing tag that does not match the open element
and on elements left open, so a page that parses here is well nested
(void elements such as ``<br>`` and ``<meta>`` need no closing tag; SVG
elements may close themselves).  Entities are decoded, so ``text()`` is
what a reader sees.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from html.parser import HTMLParser

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source",
        "track", "wbr"}


@dataclass
class Node:
    tag: str
    attrs: dict = field(default_factory=dict)
    children: list = field(default_factory=list)    # Node or str

    def text(self) -> str:
        return "".join(c if isinstance(c, str) else c.text() for c in self.children)

    def iter(self):
        yield self
        for c in self.children:
            if isinstance(c, Node):
                yield from c.iter()

    def find_all(self, tag: str | None = None, *, cls: str | None = None,
                 id: str | None = None) -> list["Node"]:
        return [n for n in self.iter()
                if (tag is None or n.tag == tag)
                and (cls is None or cls in n.attrs.get("class", "").split())
                and (id is None or n.attrs.get("id") == id)]

    def find(self, tag: str | None = None, **kw) -> "Node":
        found = self.find_all(tag, **kw)
        assert found, f"no <{tag}> {kw}"
        return found[0]

    def rows(self) -> list[list[str]]:
        """The text of the cells of each body row of this table."""
        body = self.find("tbody")
        return [[c.text() for c in tr.children if isinstance(c, Node) and c.tag in ("td", "th")]
                for tr in body.children if isinstance(tr, Node) and tr.tag == "tr"]


class _Builder(HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.root = Node("#document")
        self.stack = [self.root]
        self.decl = None

    def handle_decl(self, decl):
        self.decl = decl

    def handle_starttag(self, tag, attrs):
        node = Node(tag, dict(attrs))
        self.stack[-1].children.append(node)
        if tag not in VOID:
            self.stack.append(node)

    def handle_startendtag(self, tag, attrs):
        self.stack[-1].children.append(Node(tag, dict(attrs)))

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        top = self.stack[-1]
        assert top.tag == tag, f"</{tag}> closes <{top.tag}> at line {self.getpos()[0]}"
        self.stack.pop()

    def handle_data(self, data):
        self.stack[-1].children.append(data)


def parse(text: str) -> Node:
    """The tree of ``text``; AssertionError when it is not well nested."""
    b = _Builder()
    b.feed(text)
    b.close()
    assert len(b.stack) == 1, f"unclosed: {[n.tag for n in b.stack[1:]]}"
    b.root.attrs["doctype"] = b.decl
    return b.root
