"""The Python examples in the docs run as written, in order, in a scratch folder."""

import os
import re

import pytest

from .conftest import ROOT

DOCS = ["docs/guide.md", "README.md"]


@pytest.mark.parametrize("doc", DOCS)
def test_python_blocks_run(doc, tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / doc).read_text(), re.S)
    assert blocks
    monkeypatch.chdir(tmp_path)
    os.symlink(ROOT / "examples", tmp_path / "examples")
    namespace = {}
    for i, code in enumerate(blocks):  # later blocks may use what earlier ones defined
        exec(compile(code, f"{doc}[{i}]", "exec"), namespace)
    if doc == "docs/guide.md":
        w = namespace["interp"].weights((0.5, 0))
        assert w == pytest.approx({"rest": 0.5, "lean": 0.5}, abs=0.01)
        assert namespace["frame"].parts["body"].vertices.shape == (5, 2)
        assert (tmp_path / "square.lottie.json").exists()
