"""``nwaymorph studio``: serves until interrupted, prints its URL, refuses bad input with exit 2."""

import json
import signal
import subprocess
import sys
import urllib.request

import pytest

from nwaymorph_fmt.cli import main


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM])
def test_studio_serves_the_rig_and_stops_on_ctrl_c_or_term(rig_file, stop):
    proc = subprocess.Popen([sys.executable, "-m", "nwaymorph_fmt", "studio", str(rig_file), "--no-browser"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert "strip.json at http://127.0.0.1:" in line
        url = line.split(" at ")[1].split()[0]
        with urllib.request.urlopen(url + "api/info", timeout=10) as res:
            assert json.load(res)["file"] == "strip.json"
        with urllib.request.urlopen(url, timeout=10) as res:
            assert b"studio.js" in res.read()
    finally:
        proc.send_signal(stop)
        out, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    assert "Traceback" not in err


def test_bad_rig_is_exit_2_without_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    assert main(["studio", str(bad), "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.json" in err and "Traceback" not in err
    assert main(["studio", str(tmp_path / "missing.json"), "--no-browser"]) == 2


def test_bad_port_is_exit_2(rig_file, capsys):
    assert main(["studio", str(rig_file), "--no-browser", "--port", "70000"]) == 2
    assert "--port" in capsys.readouterr().err
