"""A raw HTTP client for the studio tests: full control over Host, Origin and body headers."""

from __future__ import annotations

import http.client
import json


def request(server, method, path, body=None, *, headers=None, host=None, json_body=True):
    """Send one request to ``server``; returns ``(status, parsed JSON or bytes, response headers)``."""
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
    try:
        h = {"Host": host if host is not None else f"127.0.0.1:{server.port}"}
        data = None
        if body is not None:
            data = body if isinstance(body, bytes) else json.dumps(body).encode()
            if json_body:
                h["Content-Type"] = "application/json"
        h.update(headers or {})
        conn.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
        for k, v in h.items():
            if v is not None:
                conn.putheader(k, v)
        if data is not None and "Content-Length" not in h:
            conn.putheader("Content-Length", str(len(data)))
        conn.endheaders(data)
        res = conn.getresponse()
        raw = res.read()
        ctype = res.getheader("Content-Type") or ""
        value = json.loads(raw) if ctype.startswith("application/json") and raw else raw
        return res.status, value, dict(res.getheaders())
    finally:
        conn.close()
