"""One hardened XML parser for every SVG the project reads.

No DTD is loaded (a DOCTYPE naming the SVG 1.1 DTD is fine: it is never fetched), no entity is
expanded, nothing is fetched from the network, and documents that declare or use entities are
refused outright (billion laughs, XXE). Huge text nodes and deep
trees are refused by libxml2's default limits (``huge_tree=False``).
"""

from __future__ import annotations

from lxml import etree

from ..errors import ParseError, UnsafeInputError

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
    """
    try:
        tree = etree.fromstring(data, _parser()).getroottree()
    except etree.XMLSyntaxError as exc:
        line, col = (exc.position if exc.position else (None, None))
        msg = str(exc.msg or exc).split(", line ")[0]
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
