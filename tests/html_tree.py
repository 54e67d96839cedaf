"""A strict little HTML tree for the tests, built with the standard library's html.parser.

:func:`parse` fails on a closing tag that does not match the open element
and on elements left open, so a page that parses here is well nested
(void elements such as ``<br>`` and ``<meta>`` need no closing tag; SVG
elements may close themselves), that lists and tables hold only the
children they may hold, and that no text stands loose in a list, table or
container (``NO_TEXT``).  Entities are decoded, so ``text()`` is
what a reader sees.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from html.parser import HTMLParser

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source",
        "track", "wbr"}
# Elements that hold no text of their own: lists and tables by HTML's rules, the
# containers by synth's (every piece of text sits in a paragraph, heading, list
# item, cell or caption).
NO_TEXT = {"ul", "ol", "table", "thead", "tbody", "tr", "#document", "html", "body", "main",
           "header", "footer", "section", "figure", "details", "div", "nav"}
PARENTS = {"li": {"ul", "ol"}, "tr": {"table", "thead", "tbody"}, "td": {"tr"}, "th": {"tr"},
           "thead": {"table"}, "tbody": {"table"}}


@dataclass
class Node:
    tag: str
    attrs: dict = field(default_factory=dict)
    children: list = field(default_factory=list)    # Node or str

    def text(self) -> str:
        """The text inside, with a line break for each ``<br>``."""
        if self.tag == "br":
            return "\n"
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
    """The tree of ``text``; AssertionError when it is not well nested, or when
    lists and tables hold stray text or misplaced children."""
    b = _Builder()
    b.feed(text)
    b.close()
    assert len(b.stack) == 1, f"unclosed: {[n.tag for n in b.stack[1:]]}"
    b.root.attrs["doctype"] = b.decl
    for node in b.root.iter():
        for c in node.children:
            if isinstance(c, str):
                assert node.tag not in NO_TEXT or not c.strip(), f"text {c!r} in <{node.tag}>"
            elif c.tag in PARENTS:
                assert node.tag in PARENTS[c.tag], f"<{c.tag}> in <{node.tag}>"
    return b.root


BLOCKS = {"p", "h1", "h2", "h3", "li", "summary", "figcaption", "title"}


def outline(node: Node) -> list[str]:
    """What a reader sees, one line per block: a paragraph, heading or list
    item as its text; a table row as its cells joined by `` | ``; stray text
    between blocks as itself.  Whitespace is collapsed; ``<style>`` is left out."""
    out: list[str] = []

    def norm(text: str) -> str:
        return " ".join(text.split())

    def walk(n: Node) -> None:
        for c in n.children:
            if isinstance(c, str):
                if norm(c):
                    out.append(norm(c))
            elif c.tag == "style":
                continue
            elif c.tag in BLOCKS and not any(isinstance(g, Node) and g.tag in BLOCKS | {"ul"}
                                               for g in c.iter() if g is not c):
                out.append(norm(c.text()))
            elif c.tag == "tr":
                out.append(" | ".join(norm(d.text()) for d in c.children
                                      if isinstance(d, Node)))
            else:
                walk(c)
    walk(node)
    return out
