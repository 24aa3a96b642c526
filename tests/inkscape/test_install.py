"""`nwaymorph inkscape install`: copies the packaged extension and records the interpreter."""

import json
import os
import shutil
import subprocess
import sys

from nwaymorph_fmt.cli import main
from nwaymorph_fmt.cli.inkscape import default_extensions_dir

from ._ext import EXT_DIR

SHIPPED = sorted(p.name for p in EXT_DIR.iterdir() if p.suffix in (".inx", ".py"))


def test_install_into_a_folder(tmp_path, capsys):
    assert main(["inkscape", "install", "--dir", str(tmp_path)]) == 0
    target = tmp_path / "nwaymorph"
    assert f"installed {len(SHIPPED) + 1} files into {target}" in capsys.readouterr().out
    assert sorted(p.name for p in target.iterdir()) == sorted(SHIPPED + ["nwaymorph_command.json"])
    for name in SHIPPED:
        assert (target / name).read_bytes() == (EXT_DIR / name).read_bytes()
    command = json.loads((target / "nwaymorph_command.json").read_text())["command"]
    assert command == [sys.executable, "-m", "nwaymorph_fmt"]
    # the recorded command really is nwaymorph
    done = subprocess.run(command + ["--version"], capture_output=True, text=True, check=True)
    assert done.stdout.startswith("nwaymorph ")


def test_reinstall_removes_what_this_version_no_longer_ships(tmp_path):
    target = tmp_path / "nwaymorph"
    target.mkdir()
    (target / "nwaymorph_old_effect.inx").write_text("<old/>")
    (target / "notes.txt").write_text("mine")
    assert main(["inkscape", "install", "--dir", str(tmp_path)]) == 0
    assert not (target / "nwaymorph_old_effect.inx").exists()
    assert (target / "notes.txt").read_text() == "mine"


def test_an_unwritable_folder_is_one_line_exit_two(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["inkscape", "install", "--dir", str(blocker)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nwaymorph inkscape: ") and "cannot install" in err[0]


def test_default_folder_asks_inkscape(tmp_path, monkeypatch):
    # Debian's inkscape, with its profile moved by INKSCAPE_PROFILE_DIR, reports the folder
    assert shutil.which("inkscape"), "inkscape is needed (apt-get install inkscape)"
    monkeypatch.setenv("INKSCAPE_PROFILE_DIR", str(tmp_path / "profile"))
    assert default_extensions_dir() == tmp_path / "profile" / "extensions"


def test_default_folder_without_inkscape(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.delenv("XDG_CONFIG_HOME", raising=False)
    assert default_extensions_dir() == tmp_path / ".config" / "inkscape" / "extensions"  # Linux


def test_the_installed_package_ships_the_extension():
    # the install command reads package data, not the source tree's plugins/inkscape
    from importlib import resources

    shipped = resources.files("nwaymorph_fmt").joinpath("inkscape_extension")
    assert sorted(f.name for f in shipped.iterdir() if f.name.endswith((".inx", ".py"))) == SHIPPED
    assert os.path.realpath(EXT_DIR.parents[2] / "plugins" / "inkscape") == str(EXT_DIR)
