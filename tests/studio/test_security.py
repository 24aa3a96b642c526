"""Server security: loopback only, same Host/Origin only, package-only static files, body limits,
bad JSON answered with 400, the rig written only where allowed; and the server survives it all."""

import json
import socket

import pytest

from nwaymorph_fmt.studio import StudioServer, StudioSession
from nwaymorph_fmt.studio.server import static_files

from .httpclient import request


def test_binds_loopback_only(server):
    assert server.server_address[0] == "127.0.0.1"
    assert server.socket.getsockname()[0] == "127.0.0.1"
    # not reachable through another local address of the machine (if it has one)
    others = {a[4][0] for a in socket.getaddrinfo(socket.gethostname(), None, socket.AF_INET)} - {"127.0.0.1"}
    for addr in others:
        with pytest.raises(OSError):
            socket.create_connection((addr, server.port), timeout=1).close()


@pytest.mark.parametrize("host", ["evil.example", "evil.example:{port}", "127.0.0.1:1", "localhost.evil:{port}", ""])
def test_foreign_host_is_refused_dns_rebinding(server, host):
    status, body, _ = request(server, "GET", "/api/rig", host=host.format(port=server.port))
    assert status == 403 and body["error"]["code"] == "FORBIDDEN"


def test_own_host_names_are_accepted(server):
    for host in (f"127.0.0.1:{server.port}", f"localhost:{server.port}", f"LOCALHOST:{server.port}"):
        status, body, headers = request(server, "GET", "/api/rig", host=host)
        assert status == 200 and body["poses"]
        assert headers["X-Content-Type-Options"] == "nosniff"
        assert "frame-ancestors 'none'" in headers["Content-Security-Policy"]


@pytest.mark.parametrize("method,path", [("PUT", "/api/rig"), ("POST", "/api/poses"), ("POST", "/api/simplify")])
@pytest.mark.parametrize("origin", ["http://evil.example", "null", "http://127.0.0.1:1", "https://127.0.0.1:{port}"])
def test_cross_origin_writes_are_refused(server, session, rig_file, method, path, origin):
    before = rig_file.read_bytes()
    body = session.rig_document() if path == "/api/rig" else {"positions": {"up": [-1.5, 0.5]}}
    status, out, _ = request(server, method, path, body, headers={"Origin": origin.format(port=server.port)})
    assert status == 403
    assert rig_file.read_bytes() == before
    assert session.rig.pose("up").position == (-1.0, 0.0)


def test_cross_origin_reads_are_refused(server):
    status, _, _ = request(server, "GET", "/api/rig", headers={"Origin": "http://evil.example"})
    assert status == 403


def test_same_origin_write_passes(server, session):
    status, out, _ = request(server, "POST", "/api/poses", {"positions": {"up": [-1.5, 0.5]}},
                             headers={"Origin": f"http://127.0.0.1:{server.port}", "Sec-Fetch-Site": "same-origin"})
    assert status == 200 and out["positions"]["up"] == [-1.5, 0.5]


def test_cross_site_fetch_metadata_and_form_posts_are_refused(server, session):
    body = {"positions": {"up": [-1.5, 0.5]}}
    assert request(server, "POST", "/api/poses", body, headers={"Sec-Fetch-Site": "cross-site"})[0] == 403
    for ctype in ("text/plain", "application/x-www-form-urlencoded", "multipart/form-data; boundary=x", None):
        status, _, _ = request(server, "POST", "/api/poses", body, json_body=False, headers={"Content-Type": ctype})
        assert status == 403
    assert session.rig.pose("up").position == (-1.0, 0.0)


def test_preflight_and_other_methods_are_never_granted(server):
    for method in ("OPTIONS", "DELETE", "PATCH"):
        status, _, headers = request(server, method, "/api/rig", headers={"Origin": f"http://127.0.0.1:{server.port}"})
        assert status == 405
        assert "Access-Control-Allow-Origin" not in headers


@pytest.mark.parametrize("path", ["/static/../api.py", "/static/..%2fapi.py", "/static/%2e%2e/server.py",
                                  "/static//etc/passwd", "/static/", "/../../etc/passwd", "/static/studio.js/..",
                                  "/static/__init__.py", "/etc/passwd", "/static/.%2e/.%2e/pyproject.toml"])
def test_static_files_only_from_the_package(server, path):
    status, _, _ = request(server, "GET", path)
    assert status == 404


def test_static_files_are_served_with_their_types(server):
    files = static_files()
    assert {"index.html", "studio.js", "studio.css"} <= set(files)
    for name, (data, ctype) in files.items():
        status, body, headers = request(server, "GET", f"/static/{name}")
        assert status == 200 and body == data and headers["Content-Type"] == ctype
    assert request(server, "GET", "/")[1] == files["index.html"][0]


def test_request_bodies_are_size_limited(server, rig_file):
    before = rig_file.read_bytes()
    # refused from the Content-Length, before anything is read (the connection is closed)
    for length in (server.max_body + 1, 10 ** 12):
        status, out, _ = request(server, "PUT", "/api/rig", b"{}", headers={"Content-Length": str(length)})
        assert status == 413 and out["error"]["code"] == "BODY_TOO_LARGE"
    status, _, _ = request(server, "PUT", "/api/rig", b"{}", headers={"Content-Length": "-1"})
    assert status == 400
    status, _, _ = request(server, "POST", "/api/poses", b"{}", headers={"Content-Length": None,
                                                                        "Transfer-Encoding": "chunked"})
    assert status == 411
    assert rig_file.read_bytes() == before


@pytest.mark.parametrize("body", [b"{", b"not json", b"\xff\xfe", b'{"positions": ', b"[" * 100000])
def test_bad_json_is_400_and_the_server_lives_on(server, body):
    status, out, _ = request(server, "POST", "/api/poses", body)
    assert status == 400 and out["error"]["code"] == "BAD_JSON"
    status, out, _ = request(server, "PUT", "/api/rig", body)
    assert status == 400
    assert request(server, "GET", "/api/info")[0] == 200


def test_invalid_rig_over_http_gets_issues(server, session, rig_file):
    before = rig_file.read_bytes()
    doc = session.rig_document()
    doc["poses"][1]["position"] = doc["poses"][0]["position"]
    status, out, _ = request(server, "PUT", "/api/rig", doc)
    assert status == 422
    assert "POSE_POSITIONS_COINCIDENT" in {i["code"] for i in out["error"]["issues"]}
    assert rig_file.read_bytes() == before


def test_save_as_outside_the_folder_is_refused_over_http(server, session, rig_file, tmp_path):
    doc = session.rig_document()
    for name in ("..%2Fout.json", "%2Ftmp%2Fout.json", "sub%2Fout.json"):
        status, _, _ = request(server, "PUT", f"/api/rig?save_as={name}", doc)
        assert status == 400
    assert sorted(p.name for p in tmp_path.iterdir()) == ["strip.json"]


def test_unexpected_errors_are_500_not_a_crash(rig_file):
    def broken(rig, mode, shear):
        raise RuntimeError("solver exploded")

    srv = StudioServer(StudioSession(rig_file, interpolator_factory=broken)).start()
    try:
        status, out, _ = request(srv, "GET", "/api/frame?u=0&v=0")
        assert status == 500 and "solver exploded" in out["error"]["message"]
        assert request(srv, "GET", "/api/rig")[0] == 200
    finally:
        srv.stop()


def test_solver_errors_are_422_with_their_code(rig_file):
    from nwaymorph_fmt.errors import DegenerateGeometryError

    def refusing(rig, mode, shear):
        raise DegenerateGeometryError("triangle 3 collapses", pointer="/parts/0/shapes/up")

    srv = StudioServer(StudioSession(rig_file, interpolator_factory=refusing)).start()
    try:
        status, out, _ = request(srv, "GET", "/api/frame?u=0&v=0")
        assert status == 422 and out["error"]["pointer"] == "/parts/0/shapes/up"
        assert "collapses" in out["error"]["message"]
    finally:
        srv.stop()


def test_unknown_routes_are_404_json(server):
    status, out, _ = request(server, "GET", "/api/nothing")
    assert status == 404 and json.dumps(out)
    assert request(server, "POST", "/api/rig", {})[0] == 405
    assert request(server, "PUT", "/api/poses", {})[0] == 405
