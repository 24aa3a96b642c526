"""What the Inkscape extension costs on top of the nwaymorph command it runs.

Each menu item is timed the way Inkscape runs it (``python SCRIPT --param=... DOCUMENT``, the
new document on standard output) against the bare ``nwaymorph`` command doing the same work, in
the same run: the ratio is the extension's overhead (starting Python with inkex, copying and
parsing the document, embedding or importing the result). Prints JSON; needs inkex.

    python benchmarks/inkscape_extension.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from _common import machine, median_time

ROOT = Path(__file__).resolve().parents[1]
EXT = ROOT / "src" / "nwaymorph_fmt" / "inkscape_extension"
RIGGED = ROOT / "tests" / "inkscape" / "data" / "svg" / "rigged.svg"
WAVE = ROOT / "examples" / "wave" / "wave.svg"


def _run(argv, cwd=None):
    done = subprocess.run(argv, cwd=cwd, capture_output=True, check=False)
    if done.returncode:
        raise SystemExit(f"{' '.join(map(str, argv))} failed: {done.stderr.decode().strip()}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    nwaymorph = str(Path(sys.executable).parent / "nwaymorph")
    tmp = Path(tempfile.mkdtemp())
    py = sys.executable
    cases = {
        "preview_pose": (
            [py, "nwaymorph_preview.py", "--u=0.5", "--v=0", RIGGED],
            [nwaymorph, "pose", RIGGED, "--at", "0.5,0", "-o", tmp / "pose.svg"]),
        "save_as_lottie": (
            [py, "nwaymorph_lottie.py", RIGGED],
            [nwaymorph, "export", RIGGED, "--path", "go", "--format", "lottie", "-o", tmp / "anim.json"]),
        "set_position": ([py, "nwaymorph_position.py", "--u=2", "--v=0", RIGGED], None),
    }
    from nwaymorph_fmt.cli import COMMANDS

    if "build" in COMMANDS:
        cases["build_wave"] = (
            [py, "nwaymorph_build.py", WAVE],
            [nwaymorph, "build", WAVE, "-o", tmp / "wave.json"])
    results = {}
    for name, (extension, command) in cases.items():
        # interleaved, so load from other processes on a shared machine hits both sides alike
        ext_times, cmd_times = [], []
        for _ in range(args.repeat + 1):
            ext_times.append(median_time(lambda e=extension: _run(e, cwd=EXT), 1, warmup=0))
            if command is not None:
                cmd_times.append(median_time(lambda c=command: _run(c), 1, warmup=0))
        ext_s = statistics.median(ext_times[1:])  # the first round warms the file cache
        row = {"extension_median_s": round(ext_s, 4)}
        if command is not None:
            cmd_s = statistics.median(cmd_times[1:])
            row["command_median_s"] = round(cmd_s, 4)
            row["ratio_extension_to_command"] = round(ext_s / cmd_s, 3)
        results[name] = row
    if "build" not in COMMANDS:
        results["build_wave"] = None  # `nwaymorph build` not installed in this checkout
    shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps({"benchmark": "inkscape_extension", "repeat": args.repeat, "machine": machine(),
                      "results": results}, indent=2))


if __name__ == "__main__":
    main()
