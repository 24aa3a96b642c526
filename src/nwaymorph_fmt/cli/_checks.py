"""Checks the writing commands share."""

from __future__ import annotations

import sys

__all__ = ["refuse_invalid"]


def refuse_invalid(rig, command: str, what: str = "the rig") -> bool:
    """Validate ``rig``; print its errors (and warnings) for ``nwaymorph COMMAND``.

    Returns
    -------
    bool
        True when the rig has errors and nothing may be written (the caller exits 1).
    """
    from ..validate import validate

    report = validate(rig)
    for issue in report.errors:
        print(f"nwaymorph {command}: {issue.pointer}: {issue.code} {issue.message}", file=sys.stderr)
    if not report.ok:
        print(f"nwaymorph {command}: {what} does not validate; nothing written", file=sys.stderr)
        return True
    for issue in report.warnings:
        print(f"nwaymorph {command}: warning: {issue.pointer}: {issue.code} {issue.message}", file=sys.stderr)
    return False
