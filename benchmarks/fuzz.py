"""Long fuzz run of the readers: mutated SVG drawings, PNG images and rig JSON documents.

Each target draws inputs from the hypothesis strategies of ``tests/hardening/fuzzing.py`` (and
the rig mutations of ``tests/validate/test_fuzz.py``) and records every input whose outcome is
not "read" or "refused with a located NwaymorphError", or that takes longer than the time
bound. Prints JSON: inputs tried, outcomes, failures (with the exception and a saved input
file) and time per target.

Usage:
  python benchmarks/fuzz.py [--examples 2000] [--targets svg,bitmap,rig] [--out /tmp/fuzz-failures]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from tests.hardening.fuzzing import png_mutations, run_bitmap, run_svg, svg_mutations  # noqa: E402

DATA = ROOT / "tests" / "data"
TIME_BOUND = 5.0


def _run_rig(data: bytes) -> str:
    import nwaymorph_fmt as nwm

    report = nwm.validate(data_path(data))
    try:
        rig = nwm.load(data_path(data))
    except nwm.RigFormatError as exc:
        if report.ok or exc.source is None:
            raise AssertionError(f"load refused ({exc.code}) what validate accepted, or unlocated") from exc
        return "refused"
    if not report.ok:
        raise AssertionError("load accepted what validate refused")
    if nwm.loads(nwm.dumps(rig)) != rig:
        raise AssertionError("a valid rig changed through save and load")
    return "ok"


_SCRATCH = Path("/tmp") / f"nwaymorph-fuzz-{int(time.time())}"


def data_path(data: bytes) -> Path:
    _SCRATCH.mkdir(exist_ok=True)
    path = _SCRATCH / "rig.json"
    path.write_bytes(data)
    return path


def _rig_strategy():
    text = (DATA / "rigs" / "valid" / "square.json").read_bytes()

    @st.composite
    def mutate(draw):
        out = bytearray(text)
        for _ in range(draw(st.integers(1, 4))):
            pos = draw(st.integers(0, len(out)))
            out[pos: pos + draw(st.integers(0, 8))] = draw(
                st.binary(max_size=8) | st.sampled_from([b"NaN", b"1e400", b"[", b"{", b'"', b"-", b"null", b"[[[["]))
        return bytes(out)

    return mutate()


TARGETS = {
    "svg": (lambda: svg_mutations((DATA / "svg" / "waving.svg").read_bytes()), run_svg, ".svg"),
    "bitmap": (lambda: png_mutations((DATA / "images" / "ring.png").read_bytes()), run_bitmap, ".png"),
    "rig": (_rig_strategy, _run_rig, ".json"),
}


def fuzz(name, examples, out_dir):
    strategy, run, ext = TARGETS[name]
    stats = {"inputs": 0, "ok": 0, "refused": 0, "failures": [], "slowest_s": 0.0}
    start = time.perf_counter()

    @settings(max_examples=examples, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(strategy())
    def one(data):
        stats["inputs"] += 1
        t = time.perf_counter()
        try:
            outcome = run(data)
        except Exception as exc:  # noqa: BLE001 - the point is to catch what escapes
            outcome = None
            failure = f"{type(exc).__name__}: {str(exc)[:200]}"
            where = traceback.extract_tb(exc.__traceback__)[-1]
            failure += f" at {Path(where.filename).name}:{where.lineno}"
        elapsed = time.perf_counter() - t
        stats["slowest_s"] = max(stats["slowest_s"], elapsed)
        if outcome is not None and elapsed > TIME_BOUND:
            outcome, failure = None, f"took {elapsed:.1f} s (bound {TIME_BOUND} s)"
        if outcome is None:
            digest = hashlib.sha256(data).hexdigest()[:16]
            out_dir.mkdir(parents=True, exist_ok=True)
            (out_dir / f"{name}-{digest}{ext}").write_bytes(data)
            stats["failures"].append({"error": failure, "input": str(out_dir / f"{name}-{digest}{ext}")})
        else:
            stats[outcome] += 1

    one()
    stats["time_s"] = round(time.perf_counter() - start, 2)
    stats["slowest_s"] = round(stats["slowest_s"], 3)
    return stats


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--examples", type=int, default=2000, help="inputs per target (default: 2000)")
    parser.add_argument("--targets", default=",".join(TARGETS), help="comma-separated: " + ", ".join(TARGETS))
    parser.add_argument("--out", default="/tmp/nwaymorph-fuzz-failures", help="folder for failing inputs")
    args = parser.parse_args(argv)
    results = {name: fuzz(name, args.examples, Path(args.out)) for name in args.targets.split(",")}
    json.dump({"examples_per_target": args.examples, "time_bound_s": TIME_BOUND, "targets": results},
              sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 1 if any(r["failures"] for r in results.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
