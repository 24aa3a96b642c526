"""No reference in an SVG is ever followed: XInclude, xlink:href/href to files, file: and http: URLs.

Both SVG readers are checked (the drawing importer and the rig reader of SVG-embedded rigs),
with spies that see every open of the secret files at kernel level (inotify, so libxml2's own
I/O counts too), every connection to a loopback listener and every Python open/connect.
"""

import pytest

import nwaymorph_fmt as nwm
from nwaymorph_fmt.errors import NwaymorphError
from nwaymorph_fmt.formats.svg_import import read_svg
from nwaymorph_fmt.io.svg_embed import embed_rig


NS = ('xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
      'xmlns:xi="http://www.w3.org/2001/XInclude"')
SHAPE = '<rect id="body" width="20" height="10"/>'


def references(secrets, url):
    """Documents (name -> bytes) whose references point at the secret files and the listener."""
    s = secrets
    bodies = {
        "xinclude_text": f'<xi:include href="{s}/secret.txt" parse="text"/>',
        "xinclude_xml": f'<xi:include href="file://{s}/other.svg"/>',
        "xinclude_http": f'<xi:include href="{url}/x.svg"/>',
        "use_file": f'<use xlink:href="{s}/other.svg#a"/><use href="file://{s}/other.svg#a"/>',
        "use_http": f'<use xlink:href="{url}/other.svg#a"/>',
        "image_file": f'<image xlink:href="{s}/secret.txt" width="5" height="5"/><image href="file://{s}/secret.txt"/>',
        "image_http": f'<image href="{url}/x.png" width="5" height="5"/>',
        "fill_url": f'<rect width="5" height="5" x="30" fill="url({url}/g.svg#grad)"/>',
        "css_import": f'<style>@import url("{url}/a.css"); @import url("file://{s}/secret.txt");</style>',
        "gradient_href": f'<defs><linearGradient id="g" xlink:href="{url}/g.svg#h"/></defs>'
                         '<rect x="40" width="5" height="5" fill="url(#g)"/>',
        "script": f'<script xlink:href="{url}/x.js"/>',
        "feimage": f'<filter id="f"><feImage href="file://{s}/secret.txt"/></filter>',
    }
    docs = {k: f'<svg {NS} width="100" height="50">{SHAPE}{b}</svg>'.encode() for k, b in bodies.items()}
    docs["doctype_file"] = (f'<?xml version="1.0"?><!DOCTYPE svg SYSTEM "file://{s}/evil.dtd">'
                            f'<svg {NS}>{SHAPE}</svg>').encode()
    docs["doctype_http"] = (f'<?xml version="1.0"?><!DOCTYPE svg SYSTEM "{url}/evil.dtd">'
                            f'<svg {NS}>{SHAPE}</svg>').encode()
    docs["xxe"] = (f'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY x SYSTEM "file://{s}/secret.txt">]>'
                   f'<svg {NS}>{SHAPE}<text>&x;</text></svg>').encode()
    return docs


CASES = sorted(references("/s", "http://h"))


def _assert_nothing_touched(spies, allowed=()):
    assert spies["files"].events() == []
    assert spies["net"].connections() == 0
    touched = [e for e in spies["events"] if e[0] != "open" or not any(a in e[1] for a in allowed)]
    assert touched == []


@pytest.mark.parametrize("case", CASES)
def test_drawing_importer_never_follows_a_reference(spies, case, tmp_path):
    data = references(spies["dir"], spies["net"].url)[case]
    path = tmp_path / f"{case}.svg"
    path.write_bytes(data)
    spies["files"].events()
    try:
        drawing = read_svg(path)
    except NwaymorphError as exc:  # refused: entities, external DTDs
        assert exc.code in ("XML_ENTITY", "UNSAFE_INPUT") and exc.source == str(path)
        assert "top secret" not in str(exc) and "pwned" not in str(exc)
    else:
        assert [p.source for p in drawing.poses[0].parts][0] == "body"
        assert "top secret" not in repr(drawing)
    _assert_nothing_touched(spies, allowed=[str(path)])


@pytest.mark.parametrize("case", CASES)
def test_rig_reader_never_follows_a_reference(spies, case, tmp_path, square_path):
    data = references(spies["dir"], spies["net"].url)[case]
    rig_json, expected = square_path.read_text(), nwm.load(square_path)
    path = tmp_path / f"{case}.svg"
    try:
        path.write_bytes(embed_rig(data, rig_json, str(path)))
    except NwaymorphError as exc:  # embedding refuses what reading would refuse
        assert exc.code == "XML_ENTITY"
        path.write_bytes(data)
    spies["files"].events()
    spies["events"].clear()
    try:
        rig = nwm.load(path)
    except NwaymorphError as exc:
        assert exc.code in ("XML_ENTITY", "NO_EMBEDDED_RIG")
    else:
        assert rig == expected
    report = nwm.validate(path)
    assert "top secret" not in str(report.as_dict())
    _assert_nothing_touched(spies, allowed=[str(path), "schemas", "rig-1.schema.json"])


def test_the_spies_see_what_libxml2_opens_and_what_connects(spies):
    """Negative control: a parser that does follow XInclude and a client that connects are seen."""
    import socket

    from lxml import etree

    tree = etree.fromstring(f'<r {NS}><xi:include href="{spies["dir"]}/secret.txt" parse="text"/></r>'.encode())
    tree.getroottree().xinclude()  # what our readers never call
    assert "top secret" in etree.tostring(tree).decode()
    assert "secret.txt" in spies["files"].events()
    with socket.create_connection(("127.0.0.1", spies["net"].port)):
        pass
    assert spies["net"].connections() == 1
    assert any(e[0] == "socket.connect" for e in spies["events"])
