"""How the extension finds and runs the nwaymorph command, and turns its failures into one line."""

import json
import os
import sys

import inkex
import pytest

from ._ext import SVG_DATA, assert_aborts, nwaymorph_bin

import nwaymorph_common as nwc  # noqa: E402  (found through _ext's sys.path entry)
import nwaymorph_preview  # noqa: E402


def test_the_dialog_option_wins(tmp_path):
    assert nwc.find_command(nwaymorph_bin(), here=str(tmp_path)) == [nwaymorph_bin()]


def test_the_option_may_be_a_command_line():
    assert nwc.find_command(f"{sys.executable} -m nwaymorph_fmt") == [sys.executable, "-m", "nwaymorph_fmt"]


def test_a_file_that_is_not_a_program_is_named(tmp_path):
    (tmp_path / "nwaymorph").write_text("not a program")
    with pytest.raises(inkex.AbortExtension, match="is not an executable program"):
        nwc.find_command(str(tmp_path / "nwaymorph"))


def test_unbalanced_quotes_are_one_line():
    with pytest.raises(inkex.AbortExtension, match="No closing quotation"):
        nwc.find_command('"/opt/nwaymorph')


def test_the_install_record_comes_next(tmp_path, monkeypatch):
    (tmp_path / nwc.CONFIG_FILE).write_text(json.dumps({"command": [sys.executable, "-m", "nwaymorph_fmt"]}))
    monkeypatch.setenv("PATH", str(tmp_path))  # nothing on PATH
    assert nwc.find_command("", here=str(tmp_path)) == [sys.executable, "-m", "nwaymorph_fmt"]


def test_a_stale_install_record_falls_back_to_path(tmp_path, monkeypatch):
    (tmp_path / nwc.CONFIG_FILE).write_text(json.dumps({"command": [str(tmp_path / "gone" / "python")]}))
    monkeypatch.setenv("PATH", os.path.dirname(nwaymorph_bin()))
    assert nwc.find_command("", here=str(tmp_path)) == [nwaymorph_bin()]


def test_nothing_found_says_how_to_install(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(inkex.AbortExtension, match="nwaymorph inkscape install"):
        nwc.find_command("", here=str(tmp_path))


def test_a_wrong_dialog_path_is_named():
    with pytest.raises(inkex.AbortExtension, match="'/no/such/nwaymorph' not found"):
        nwc.find_command("/no/such/nwaymorph")


def test_a_failing_command_gives_its_own_error_line():
    # the real nwaymorph on a file that is not there: its one-line error, no traceback
    with pytest.raises(inkex.AbortExtension) as err:
        nwc.run_nwaymorph([nwaymorph_bin()], "pose", "/no/such/rig.json", "--at", "0,0", "-o", "/tmp/x.svg")
    assert "/no/such/rig.json" in str(err.value) and "\n" not in str(err.value)


def test_a_crash_is_reduced_to_its_last_error_line():
    code = "import sys; sys.stderr.write('Traceback (most recent call last):\\n  x\\nValueError: boom\\n'); sys.exit(1)"
    with pytest.raises(inkex.AbortExtension, match="^ValueError: boom$"):
        nwc.run_nwaymorph([sys.executable, "-c", code])


def test_notes_are_not_the_error():
    code = ("import sys; sys.stderr.write('nwaymorph build: note: hidden layer x skipped\\n"
            "nwaymorph build: a.svg:3: layer y has no closed shapes\\n'); sys.exit(2)")
    with pytest.raises(inkex.AbortExtension, match="^nwaymorph build: a.svg:3: layer y has no closed shapes$"):
        nwc.run_nwaymorph([sys.executable, "-c", code])


def test_a_listed_problem_is_kept_with_the_summary():
    code = ("import sys; sys.stderr.write('nwaymorph build: /parts/0: INVERTED_TRIANGLE triangle 3\\n"
            "nwaymorph build: /parts/0: INVERTED_TRIANGLE triangle 4\\n"
            "nwaymorph build: the built rig does not validate; nothing written\\n'); sys.exit(1)")
    with pytest.raises(inkex.AbortExtension) as err:
        nwc.run_nwaymorph([sys.executable, "-c", code])
    assert str(err.value) == ("nwaymorph build: the built rig does not validate; nothing written "
                              "(first problem: /parts/0: INVERTED_TRIANGLE triangle 3)")


def test_a_silent_failure_names_the_exit_status():
    with pytest.raises(inkex.AbortExtension, match="failed with exit status 3"):
        nwc.run_nwaymorph([sys.executable, "-c", "raise SystemExit(3)"])


def test_a_hung_command_times_out():
    with pytest.raises(inkex.AbortExtension, match="did not finish within 1 s"):
        nwc.run_nwaymorph([sys.executable, "-c", "import time; time.sleep(30)"], timeout=1)


def test_inkscapes_pythonpath_is_not_passed_on(monkeypatch):
    monkeypatch.setenv("PYTHONPATH", "/usr/share/inkscape/extensions")
    out = nwc.run_nwaymorph([sys.executable, "-c", "import os; print(os.environ.get('PYTHONPATH'))"])
    assert out.strip() == "None"


def test_the_extension_reports_a_bad_command_option_in_one_line():
    assert_aborts(nwaymorph_preview.NwaymorphPreview, SVG_DATA / "rigged.svg", "--nwaymorph=/no/such/nwaymorph",
                  says="'/no/such/nwaymorph' not found")
