"""Atomic writes leave the previous file intact and no temporary files behind."""

import os
from pathlib import Path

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


def test_kill_9_during_saves_leaves_a_complete_file_and_no_temporaries(tmp_path):
    """A real SIGKILL at random moments while a process saves a large rig over and over."""
    import random
    import signal
    import subprocess
    import sys
    import time

    import nwaymorph_fmt as nwm

    target = tmp_path / "rig.json"
    script = f"""
import numpy as np, nwaymorph_fmt as nwm, sys
sys.path.insert(0, {str(Path(__file__).resolve().parents[2] / 'benchmarks')!r})
from validate import make_rig
rig = make_rig(10000, 4)
nwm.save(rig, {str(target)!r})
print("ready", flush=True)
k = 0
while True:
    k += 1
    rig.poses[0].name = "save %d" % k
    nwm.save(rig, {str(target)!r})
"""
    rng = random.Random(7)
    for _ in range(4):
        proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE)
        assert proc.stdout.readline().strip() == b"ready"
        time.sleep(rng.uniform(0.05, 0.6))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        rig = nwm.load(target)  # complete and valid: the previous or the new version
        assert rig.poses[0].name.startswith("save ") or rig.poses[0].name == "pose0"
        leftovers = [p.name for p in tmp_path.iterdir() if p.name != "rig.json"]
        assert leftovers == []


def test_stale_named_temporaries_of_dead_writers_are_swept(tmp_path):
    target = tmp_path / "out.json"
    stale = tmp_path / ".out.json.nwm-999999999-abcd.tmp"  # no such process
    stale.write_bytes(b"half")
    write_bytes_atomic(target, b"new")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]
