"""SECURITY.md stays true: every test it cites exists, every limit code it lists is raised somewhere."""

import re

from ..conftest import ROOT

DOC = (ROOT / "SECURITY.md").read_text()


def test_every_cited_test_exists():
    cited = set(re.findall(r"`([\w/]+\.py)::(test_\w+)`", DOC))
    assert len(cited) > 50
    missing = [f"{f}::{t}" for f, t in sorted(cited)
               if not (ROOT / "tests" / f).is_file() or f"def {t}(" not in (ROOT / "tests" / f).read_text()]
    assert missing == []


def test_every_limit_code_in_the_table_is_raised_by_the_code():
    table = DOC.split("## Limits", 1)[1].split("## Fuzzing", 1)[0]
    codes = set(re.findall(r"`([A-Z][A-Z_]+)`", table))
    source = "\n".join(p.read_text() for p in (ROOT / "src").rglob("*.py"))
    assert {"FILE_TOO_LARGE", "TOO_MANY_VERTICES", "IMAGE_TOO_LARGE", "DOCUMENT_TOO_DEEP"} <= codes
    assert [c for c in sorted(codes) if f'"{c}"' not in source] == []
