"""RFC 6901 JSON pointers."""

from __future__ import annotations

__all__ = ["escape", "join", "resolve", "PointerError"]


class PointerError(LookupError):
    """A pointer does not resolve in a document."""


def escape(token) -> str:
    """Escape one reference token (``~`` -> ``~0``, ``/`` -> ``~1``)."""
    return str(token).replace("~", "~0").replace("/", "~1")


def join(*tokens) -> str:
    """The pointer made of ``tokens``: ``join("parts", 0, "id") == "/parts/0/id"``; ``join() == ""``."""
    return "".join("/" + escape(t) for t in tokens)


def resolve(document, pointer: str):
    """The value ``pointer`` designates in ``document`` (parsed JSON).

    Raises
    ------
    PointerError
        If a token does not exist or the pointer is malformed.
    """
    if pointer == "":
        return document
    if not pointer.startswith("/"):
        raise PointerError(f"pointer {pointer!r} does not start with '/'")
    node = document
    for raw in pointer[1:].split("/"):
        token = raw.replace("~1", "/").replace("~0", "~")
        if isinstance(node, dict):
            if token not in node:
                raise PointerError(f"no member {token!r} at {pointer!r}")
            node = node[token]
        elif isinstance(node, list):
            if not token.isdigit() or (len(token) > 1 and token[0] == "0") or int(token) >= len(node):
                raise PointerError(f"no index {token!r} at {pointer!r}")
            node = node[int(token)]
        else:
            raise PointerError(f"cannot descend into a scalar at {pointer!r}")
    return node
