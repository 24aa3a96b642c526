"""Validate a generated ~10 MB rig (50k vertices x 8 poses) and print throughput as JSON.

    python benchmarks/validate.py [--vertices 50000] [--poses 8] [--repeat 5]

Prints the median over repeats of: JSON parse alone (the baseline every validator pays), full
validation (parse + schema + semantics), and their ratio, with MB/s. Target: under 2 s.
"""

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

import nwaymorph_fmt as nwm


def make_rig(n_vertices, n_poses, seed=0):
    rng = np.random.default_rng(seed)
    side = int(np.sqrt(n_vertices))
    xs, ys = np.meshgrid(np.arange(side, dtype=float), np.arange(side, dtype=float))
    base = np.stack([xs.ravel(), ys.ravel()], axis=1) * 4.0
    tris = []
    idx = np.arange(side * side).reshape(side, side)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    tris = np.concatenate([np.stack([a, b, c], 1), np.stack([b, d, c], 1)])
    shapes = {f"pose{k}": base * (1 + 0.05 * k) + rng.normal(0, 0.1, base.shape) for k in range(n_poses)}
    ang = np.linspace(0, 2 * np.pi, n_poses, endpoint=False)
    positions = {f"pose{k}": (float(np.cos(t)), float(np.sin(t))) for k, t in enumerate(ang)}
    return nwm.rig_from_meshes(tris, shapes, positions)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--vertices", type=int, default=50_000)
    ap.add_argument("--poses", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big.json"
        nwm.save(make_rig(args.vertices, args.poses), path)
        size_mb = path.stat().st_size / 1e6
        parse, full = [], []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            json.loads(path.read_bytes())
            parse.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            report = nwm.validate(path)
            full.append(time.perf_counter() - t0)
            assert report.ok, report.issues[:3]
    med_parse, med_full = statistics.median(parse), statistics.median(full)
    print(json.dumps({
        "file_mb": round(size_mb, 2), "vertices": args.vertices, "poses": args.poses, "repeat": args.repeat,
        "json_parse_s_median": round(med_parse, 4), "validate_s_median": round(med_full, 4),
        "validate_over_parse_ratio": round(med_full / med_parse, 2),
        "validate_mb_per_s": round(size_mb / med_full, 1), "target_s": 2.0, "meets_target": med_full < 2.0,
    }, indent=2))


if __name__ == "__main__":
    main()
