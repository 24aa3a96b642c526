"""Pose-space weights: biharmonic solve time for a ~2k-vertex pose mesh, and lookup cost.

Prints JSON. Baselines measured in the same run:
* solve: one ``scipy.sparse.linalg.spsolve`` per pose column on the same eliminated system
  (no shared factorisation), against our one factorisation with N right-hand sides;
* lookup: brute-force point location (barycentrics against every triangle, vectorised), against
  the grid locator, both per point in a batch of 10,000 and for a single point per call.
Targets: solve (build + factor + solve) < 50 ms; lookup < 20 µs per point.

Usage: python benchmarks/weights.py
"""

from __future__ import annotations

import _common  # noqa: F401  (single-threaded BLAS first)

import json
import sys
import time

import numpy as np
import scipy.sparse.linalg as spla

from _common import machine, median_time
from nwaymorph_fmt.solve.weights import BiharmonicWeights, ThinPlateSplineWeights


def brute_force_lookup(f, q):
    pts, tri = f.mesh_points, f.mesh_triangles
    a, b, c = pts[tri[:, 0]], pts[tri[:, 1]], pts[tri[:, 2]]
    E = np.stack([b - a, c - a], axis=-1)
    inv = np.linalg.inv(E)
    out = np.empty((len(q), f.pose_count))
    q = np.clip(q, pts.min(axis=0), pts.max(axis=0))  # the same clamping to the domain
    for k, p in enumerate(q):  # one point at a time against all triangles
        st = np.einsum("tij,tj->ti", inv, p - a)
        bary = np.concatenate([1 - st.sum(1, keepdims=True), st], axis=1)
        t = int(np.argmax(bary.min(axis=1)))
        out[k] = bary[t] @ f.vertex_weights[tri[t]]
    return out


def main():
    rng = np.random.default_rng(0)
    N = 6
    positions = rng.uniform(0, 1, size=(N, 2))
    domain = ((-0.5, -0.5), (1.5, 1.5))
    t0 = time.perf_counter()
    f = BiharmonicWeights(positions, domain, tessellation=2000)
    first = time.perf_counter() - t0
    build = median_time(lambda: BiharmonicWeights(positions, domain, tessellation=2000), 7, warmup=1)

    # solve only: our factorisation + N RHS vs spsolve per column, same matrix
    from nwaymorph_fmt.solve.factor import SpdFactor
    from nwaymorph_fmt.solve.weights import biharmonic_matrix

    pts, tri = f.mesh_points, f.mesh_triangles
    T = len(tri)
    Q = biharmonic_matrix(pts, tri, 1e-3)
    free = np.arange(N, len(pts))
    Qff = Q[free][:, free]
    rhs = -Q[free][:, :N].toarray()
    ours = median_time(lambda: SpdFactor(Qff).solve(rhs), 9)
    naive = median_time(lambda: np.stack([spla.spsolve(Qff, rhs[:, k]) for k in range(N)], 1), 5)

    q = rng.uniform(-0.7, 1.7, size=(10000, 2))
    batch = median_time(lambda: f(q), 9) / len(q)
    one = q[:1]
    single = median_time(lambda: f(one), 2000)
    qb = q[:200]
    brute = median_time(lambda: brute_force_lookup(f, qb), 3) / len(qb)
    err = float(np.abs(brute_force_lookup(f, qb) - f(qb)).max())
    tps = ThinPlateSplineWeights(positions)
    tps_single = median_time(lambda: tps(one), 2000)

    out = {
        "benchmark": "weights", "machine": machine(), "poses": N,
        "mesh_vertices": int(len(pts)), "mesh_triangles": int(T),
        "first_build_ms": round(first * 1e3, 2),
        "build_factor_solve_ms": round(build * 1e3, 2), "target_build_ms": 50.0,
        "meets_build_target": build * 1e3 < 50.0,
        "solve_only_ms": round(ours * 1e3, 3), "naive_spsolve_per_column_ms": round(naive * 1e3, 3),
        "solve_speedup_vs_naive": round(naive / ours, 1),
        "lookup_batch_us_per_point": round(batch * 1e6, 3),
        "lookup_single_point_us": round(single * 1e6, 2), "target_lookup_us": 20.0,
        "meets_lookup_target_batch": batch * 1e6 < 20.0, "meets_lookup_target_single": single * 1e6 < 20.0,
        "naive_lookup_us_per_point": round(brute * 1e6, 2),
        "lookup_speedup_vs_naive": round(brute / batch, 1),
        "lookup_max_abs_diff_vs_naive": err,
        "tps_single_point_us": round(tps_single * 1e6, 2),
    }
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
