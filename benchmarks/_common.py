"""Shared helpers of the benchmark scripts: single-threaded BLAS, meshes, timing."""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # single thread, before numpy loads BLAS

import platform  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

__all__ = ["disc_mesh", "deformed_poses", "median_time", "time_stats", "machine"]


def disc_mesh(triangle_count):
    """A quality triangulation of a disc of radius 100 with about ``triangle_count`` triangles."""
    import triangle

    n = max(32, int(4 * np.sqrt(triangle_count)))
    ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = 100 * np.stack([np.cos(ang), np.sin(ang)], 1)
    seg = np.stack([np.arange(n), (np.arange(n) + 1) % n], 1)
    area = np.pi * 100 ** 2 / triangle_count / 0.63  # Triangle: mean area ~ 0.63 max area
    m = triangle.triangulate({"vertices": ring, "segments": seg}, f"pq30a{area}Q")
    v, t = np.asarray(m["vertices"]), np.asarray(m["triangles"], dtype=np.int64)
    e1, e2 = v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]
    neg = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] < 0
    t[neg] = t[neg][:, [0, 2, 1]]
    return v, t


def deformed_poses(v, n):
    """n smooth deformations of a disc: rotations, scalings and a bend (no inversions)."""
    out = []
    for k in range(n):
        a = 0.9 * k
        c, s = np.cos(a), np.sin(a)
        w = v * (1 + 0.1 * k)
        w = w @ np.array([[c, -s], [s, c]]).T
        w[:, 1] += 0.002 * (k + 1) * v[:, 0] ** 2 / 10
        out.append(w + [50.0 * k, 0.0])
    return out


def time_stats(fn, repeat, warmup=2):
    """(median, best) wall time of ``fn()`` in seconds over ``repeat`` runs.

    The best run is the figure least disturbed by other jobs on a shared machine.
    """
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), float(np.min(times))


def median_time(fn, repeat, warmup=2):
    """Median wall time of ``fn()`` in seconds over ``repeat`` runs."""
    return time_stats(fn, repeat, warmup)[0]


def machine():
    import scipy

    return {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
            "cpu_count": os.cpu_count(), "threads": os.environ.get("OPENBLAS_NUM_THREADS"),
            # the machine is shared: a load above the core count means the medians are inflated
            "load_average_1min": round(os.getloadavg()[0], 2), "sparse_backend": _backend()}


def _backend():
    from nwaymorph_fmt.solve.factor import available_backends

    return available_backends()[0]
