"""One hardened XML parser for every SVG the project reads.

No DTD is loaded (a DOCTYPE naming the SVG 1.1 DTD is fine: it is never fetched), no entity is
expanded, nothing is fetched from the network, and documents that declare or use entities are
refused outright (billion laughs, XXE). Huge text nodes and deep
trees are refused by libxml2's default limits (``huge_tree=False``).
"""

from __future__ import annotations

from lxml import etree

from ..errors import LimitError, ParseError, UnsafeInputError

__all__ = ["parse_xml"]


def _parser():
    return etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, dtd_validation=False,
                           huge_tree=False, remove_blank_text=False)


def parse_xml(data: bytes, name: str):
    """Parse untrusted XML bytes into an lxml tree.

    Raises
    ------
    ParseError
        Not well-formed XML (``XML_SYNTAX``, with line and column).
    UnsafeInputError
        The document declares or uses entities (``XML_ENTITY``).
    LimitError
        Elements nested deeper than 256 levels (``DOCUMENT_TOO_DEEP``) or an attribute value or
        text node over 10 MB (``XML_NODE_TOO_LARGE``).
    """
    try:
        tree = etree.fromstring(data, _parser()).getroottree()
    except etree.XMLSyntaxError as exc:
        line, col = (exc.position if exc.position else (None, None))
        msg = str(exc.msg or exc).split(", line ")[0]
        # libxml2's own resource limits (huge_tree=False): nesting over 256 levels, a text node
        # or attribute value over 10 MB; each has its own limit code
        if "Excessive depth" in msg:
            raise LimitError(f"elements nested deeper than libxml2's limit of 256 levels ({msg})", source=name,
                             line=line, column=col, code="DOCUMENT_TOO_DEEP") from None
        if "Resource limit exceeded" in msg or "Huge input lookup" in msg or "section too big" in msg:
            raise LimitError(f"an attribute value or text node is over libxml2's 10 MB limit ({msg})",
                             source=name, line=line, column=col, code="XML_NODE_TOO_LARGE") from None
        raise ParseError(f"not well-formed XML: {msg}", source=name, line=line, column=col,
                         code="XML_SYNTAX") from None
    dtd = tree.docinfo.internalDTD
    if dtd is not None and any(True for _ in dtd.iterentities()):
        raise UnsafeInputError("the document declares XML entities, which are never expanded; remove the DOCTYPE",
                               source=name, code="XML_ENTITY")
    for node in tree.iter(etree.Entity):
        raise UnsafeInputError(f"entity reference &{node.name}; is not allowed", source=name,
                               line=node.sourceline, code="XML_ENTITY")
    return tree
