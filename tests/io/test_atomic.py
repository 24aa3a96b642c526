"""Atomic writes leave the previous file intact and no temporary files behind."""

import os

import pytest

from nwaymorph_fmt.io.atomic import atomic_write, write_bytes_atomic


def test_failed_write_keeps_previous_file(tmp_path):
    target = tmp_path / "out.json"
    target.write_bytes(b"previous")
    with pytest.raises(RuntimeError):
        with atomic_write(target) as fh:
            fh.write(b"half")
            raise RuntimeError("boom")
    assert target.read_bytes() == b"previous"
    assert os.listdir(tmp_path) == ["out.json"]


def test_write_replaces_and_keeps_mode(tmp_path):
    target = tmp_path / "out.json"
    target.write_bytes(b"old")
    target.chmod(0o640)
    write_bytes_atomic(target, b"new")
    assert target.read_bytes() == b"new"
    assert (target.stat().st_mode & 0o777) == 0o640
    assert os.listdir(tmp_path) == ["out.json"]
