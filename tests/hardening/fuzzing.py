"""Mutation strategies for fuzzing the importers (hypothesis), shared by the tests and
``benchmarks/fuzz.py``.

A *target* runs one reader on mutated bytes and classifies the outcome: ``"ok"`` (read), or
``"refused"`` (one of our located :class:`~nwaymorph_fmt.errors.NwaymorphError` s). Anything
else is a bug and propagates. Mutations start from valid fixtures so that most inputs get deep
into the reader: attribute values replaced by hostile numbers and strings, elements removed or
duplicated, bytes overwritten, and PNG chunk payloads changed with their CRC fixed up (so the
decoder, not the checksum, sees the damage).

Needs ``hypothesis`` (the ``test`` extra).
"""

from __future__ import annotations

import struct
import zlib

from hypothesis import strategies as st
from lxml import etree

from nwaymorph_fmt.errors import NwaymorphError

__all__ = ["HOSTILE_VALUES", "svg_mutations", "png_mutations", "run_svg", "run_bitmap"]

HOSTILE_VALUES = [
    "", " ", "0", "-0", "-1", "nan", "NaN", "inf", "-inf", "1e400", "-1e400", "1e308", "1e-320", "9" * 400,
    "1e15", "M", "Z", "M0 0", "M0 0 Z", "M 0,0 L 1e300,0 L 0,1e300 Z", "M0 0 C1e300 0 0 1e300 1 1 Z",
    "M0 0 A1e30 1e30 0 1 1 1 0 Z", "M0 0 L10 10 L10 0 L0 10 Z", "matrix(1 2)", "scale(0)", "scale(1e200)",
    "rotate(nan)", "translate(1e400)", "url(#x)", "url(#)", "url(http://127.0.0.1:9/x)", "#", "#missing",
    "file:///etc/passwd", "rgb(1e400,0,0)", "hsl(nan,1,1)", "currentColor", "none", "inherit", "100%",
    "1em", "-5", "0 0 0 0", "0 0 -1 -1", "0 0 1e400 1", "0,0 1,1", "display:none", "visibility:hidden",
    "fill:url(#a);stroke-width:1e400", "layer", "\ufffd", "é/~", "a" * 2000,
]


# any text an XML attribute can hold (no control characters, no lone surrogates)
_XML_TEXT = st.text(st.characters(blacklist_categories=("Cs", "Cc")), max_size=20)


def _attribute_slots(root):
    slots = []
    for el in root.iter():
        if not isinstance(el.tag, str):
            continue
        for name in el.attrib:
            slots.append((el, name))
        slots.append((el, "d" if el.tag.endswith("path") else "transform"))
    return slots


@st.composite
def svg_mutations(draw, data: bytes):
    """Bytes of ``data`` (a valid SVG) with a few structural or byte-level mutations."""
    kind = draw(st.sampled_from(["attributes", "elements", "bytes"]))
    if kind == "bytes":
        out = bytearray(data)
        for _ in range(draw(st.integers(1, 4))):
            pos = draw(st.integers(0, len(out)))
            junk = draw(st.binary(max_size=12) | st.sampled_from([b"<g>", b"</g>", b"&amp;", b"<!--", b"]]>",
                                                                  b'"', b"<use xlink:href=\"#\"/>", b"\x00"]))
            out[pos: pos + draw(st.integers(0, 12))] = junk
        return bytes(out)
    root = etree.fromstring(data)
    if kind == "attributes":
        slots = _attribute_slots(root)
        for _ in range(draw(st.integers(1, 5))):
            el, name = slots[draw(st.integers(0, len(slots) - 1))]
            el.set(name, draw(st.sampled_from(HOSTILE_VALUES) | _XML_TEXT))
    else:
        elements = [el for el in root.iter() if isinstance(el.tag, str) and el is not root]
        for _ in range(draw(st.integers(1, 3))):
            el = elements[draw(st.integers(0, len(elements) - 1))]
            parent = el.getparent()
            if parent is None:
                continue
            action = draw(st.sampled_from(["remove", "duplicate", "nest", "move_to_root"]))
            if action == "remove":
                parent.remove(el)
            elif action == "duplicate":
                parent.append(etree.fromstring(etree.tostring(el)))
            elif action == "nest":
                wrapper = etree.SubElement(parent, "{http://www.w3.org/2000/svg}g")
                wrapper.append(el)
            else:
                root.append(el)
            elements = [e for e in root.iter() if isinstance(e.tag, str) and e is not root]
            if not elements:
                break
    return etree.tostring(root)


def _chunks(png: bytes):
    pos, out = 8, []
    while pos + 8 <= len(png):
        (length,) = struct.unpack(">I", png[pos: pos + 4])
        out.append([png[pos + 4: pos + 8], bytearray(png[pos + 8: pos + 8 + length])])
        pos += 12 + length
    return out


def _assemble(chunks):
    out = b"\x89PNG\r\n\x1a\n"
    for kind, payload in chunks:
        payload = bytes(payload)
        out += struct.pack(">I", len(payload)) + kind + payload + struct.pack(">I", zlib.crc32(kind + payload))
    return out


@st.composite
def png_mutations(draw, data: bytes):
    """Bytes of ``data`` (a valid PNG) with chunk payloads, IHDR fields or raw bytes changed."""
    kind = draw(st.sampled_from(["ihdr", "chunk", "pixels", "bytes", "truncate"]))
    if kind == "truncate":
        return data[: draw(st.integers(0, len(data) - 1))]
    if kind == "bytes":
        out = bytearray(data)
        for _ in range(draw(st.integers(1, 6))):
            pos = draw(st.integers(0, len(out) - 1))
            out[pos] = draw(st.integers(0, 255))
        return bytes(out)
    chunks = _chunks(data)
    if kind == "ihdr":
        ihdr = chunks[0][1]
        field = draw(st.sampled_from([(0, ">I"), (4, ">I"), (8, "B"), (9, "B"), (10, "B"), (11, "B"), (12, "B")]))
        limit = 2 ** 32 - 1 if field[1] == ">I" else 255
        struct.pack_into(field[1], ihdr, field[0], draw(st.sampled_from([0, 1, 2, 3, 4, 6, 7, 8, 16, 255, limit])
                                                        | st.integers(0, limit)))
    elif kind == "pixels":
        idat = next(c for c in chunks if c[0] == b"IDAT")
        raw = bytearray(zlib.decompress(bytes(idat[1])))
        for _ in range(draw(st.integers(1, 20))):
            raw[draw(st.integers(0, len(raw) - 1))] = draw(st.integers(0, 255))
        idat[1] = bytearray(zlib.compress(bytes(raw)))
    else:
        extra = draw(st.sampled_from([b"tRNS", b"PLTE", b"gAMA", b"iCCP", b"zTXt", b"sBIT", b"IDAT", b"acTL", b"fcTL"]))
        chunks.insert(draw(st.integers(1, len(chunks) - 1)), [extra, bytearray(draw(st.binary(max_size=40)))])
    return _assemble(chunks)


def _classify(read, data):
    try:
        read(data)
    except NwaymorphError as exc:
        if exc.source is None:  # every refusal must say which input it is about
            raise AssertionError(f"unlocated error {exc.code}: {exc}") from exc
        return "refused"
    return "ok"


def run_svg(data: bytes) -> str:
    """Read ``data`` with the SVG importer: ``"ok"`` or ``"refused"``; anything else raises."""
    from nwaymorph_fmt.formats.svg_import import read_svg

    return _classify(read_svg, data)


def run_bitmap(data: bytes) -> str:
    """Read ``data`` with the bitmap importer: ``"ok"`` or ``"refused"``; anything else raises."""
    from nwaymorph_fmt.formats.bitmap_import import read_bitmap

    return _classify(read_bitmap, data)
