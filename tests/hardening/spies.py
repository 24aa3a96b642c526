"""Spies that see every file open and network connection, C libraries (libxml2) included.

- :class:`FileSpy` watches a folder with Linux inotify (through ctypes), so an ``open`` of a file
  in it by any code of this process (Python or C) is reported by the kernel.
- :class:`NetSpy` listens on a loopback port; any connection attempt to it is seen by
  ``accept``. A Python audit hook also records ``socket.connect`` and ``open`` calls.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import socket
import struct
import sys

__all__ = ["FileSpy", "NetSpy", "python_events"]

_IN_ACCESS, _IN_OPEN = 0x1, 0x20
_IN_NONBLOCK = os.O_NONBLOCK
_libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)

_EVENTS: list | None = None


def _audit(event, args):
    if _EVENTS is not None and event in ("open", "socket.connect", "socket.getaddrinfo", "urllib.Request"):
        _EVENTS.append((event, str(args[0])[:200]))


sys.addaudithook(_audit)


@contextlib.contextmanager
def python_events():
    """Record Python-level ``open``/``socket.connect``/``getaddrinfo`` audit events in the block."""
    global _EVENTS
    _EVENTS = events = []
    try:
        yield events
    finally:
        _EVENTS = None


class FileSpy:
    """Kernel-level record of opens and reads of the files in ``folder``."""

    def __init__(self, folder):
        self.fd = _libc.inotify_init1(_IN_NONBLOCK)
        if self.fd < 0:
            raise OSError(ctypes.get_errno(), "inotify_init1 failed")
        wd = _libc.inotify_add_watch(self.fd, os.fsencode(folder), _IN_OPEN | _IN_ACCESS)
        if wd < 0:
            raise OSError(ctypes.get_errno(), "inotify_add_watch failed")

    def events(self) -> list[str]:
        """Names of the files opened or read since the last call."""
        out = []
        while True:
            try:
                buf = os.read(self.fd, 65536)
            except BlockingIOError:
                return out
            pos = 0
            while pos < len(buf):
                _, mask, _, length = struct.unpack_from("iIII", buf, pos)
                name = buf[pos + 16: pos + 16 + length].rstrip(b"\0").decode()
                out.append(name or ".")
                pos += 16 + length

    def close(self):
        os.close(self.fd)


class NetSpy:
    """A loopback listener: ``url`` to put in documents, ``connections()`` to see if anyone came."""

    def __init__(self):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(16)
        self.sock.setblocking(False)
        self.port = self.sock.getsockname()[1]
        self.url = f"http://127.0.0.1:{self.port}"

    def connections(self) -> int:
        n = 0
        while True:
            try:
                conn, _ = self.sock.accept()
            except BlockingIOError:
                return n
            conn.close()
            n += 1

    def close(self):
        self.sock.close()
