"""Compatible mesh improvement: edge flips, smoothing and refinement in all N poses at once.

After Surazhsky and Gotsman, "High quality compatible triangulations" (2004), as the N-way paper
uses it: the N meshes share one connectivity and each pose has its own vertex positions.

* :func:`flip_edges` flips an interior edge when the two new triangles are positive in **every**
  pose and the smallest angle of the pair, over all poses, grows.
* :func:`smooth_vertices` moves interior vertices, pose by pose, towards the centroid of their
  neighbours; a move is kept only if no incident triangle inverts and the smallest incident angle
  in that pose does not shrink. Vertices are moved by colour classes (no two neighbours move
  together), so each check is exact, all classes vectorised.
* :func:`refine_to_area` splits triangles whose area exceeds ``max_area`` in some pose: at the
  midpoint of their longest interior edge, or at their centroid when that edge is on the
  boundary. Both split points lie inside their triangles in every pose, so nothing inverts and
  the boundary is unchanged; flips and smoothing follow each pass.

Boundary vertices never move. None of the operations can invert a triangle.
"""

from __future__ import annotations

import numpy as np

from .geometry import triangle_min_angles, triangle_signed_areas

__all__ = ["flip_edges", "smooth_vertices", "refine_to_area", "improve_mesh", "boundary_mask"]


def boundary_mask(triangles, vertex_count):
    """Boolean (V,) mask of vertices on a boundary edge (an edge of exactly one triangle)."""
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    e = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    uniq, counts = np.unique(e, axis=0, return_counts=True)
    mask = np.zeros(vertex_count, dtype=bool)
    mask[uniq[counts == 1].ravel()] = True
    return mask


def _pair_quality(vertices, tris):
    """Smallest angle over all poses of triangles ``tris`` (k, 3); -1 if one is not positive."""
    area = triangle_signed_areas(vertices, tris)
    if not (area > 0).all():
        return -1.0
    return float(triangle_min_angles(vertices, tris).min())


def flip_edges(vertices, triangles, max_sweeps=8, min_gain=1e-9):
    """Flip interior edges to raise the smallest angle in all poses at once.

    Parameters
    ----------
    vertices : (N, V, 2) array_like
    triangles : (T, 3) int array_like
        Shared triangles, positive in every pose.
    max_sweeps : int
    min_gain : float
        Smallest improvement (radians) for a flip.

    Returns
    -------
    triangles : (T, 3) int64 ndarray
    flips : int
    """
    v = np.asarray(vertices, dtype=np.float64)
    tri = [list(map(int, t)) for t in np.asarray(triangles, dtype=np.int64).reshape(-1, 3)]
    edge_tris: dict[tuple[int, int], list[int]] = {}
    for k, t in enumerate(tri):
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            edge_tris.setdefault((min(a, b), max(a, b)), []).append(k)
    flips = 0
    for _ in range(max_sweeps):
        changed = 0
        for key in list(edge_tris):
            owners = edge_tris.get(key)
            if owners is None or len(owners) != 2:
                continue
            k1, k2 = owners
            t1, t2 = tri[k1], tri[k2]
            a, b = _directed_edge(t1, key)            # t1 has a -> b
            c = _third(t1, a, b)
            d = _third(t2, a, b)
            old = _pair_quality(v, np.array([t1, t2]))
            new_tris = np.array([[a, d, c], [d, b, c]])
            new = _pair_quality(v, new_tris)
            if new <= old + min_gain:
                continue
            tri[k1], tri[k2] = [a, d, c], [d, b, c]
            del edge_tris[key]
            edge_tris[(min(c, d), max(c, d))] = [k1, k2]
            # edges (b, c) moved from t1 to t2, and (a, d) from t2 to t1
            _replace(edge_tris, (b, c), k1, k2)
            _replace(edge_tris, (a, d), k2, k1)
            changed += 1
        flips += changed
        if not changed:
            break
    return np.array(tri, dtype=np.int64).reshape(-1, 3), flips


def _directed_edge(t, key):
    for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
        if (min(a, b), max(a, b)) == key:
            return a, b
    raise KeyError(key)


def _third(t, a, b):
    for x in t:
        if x != a and x != b:
            return x
    raise ValueError("degenerate triangle")


def _replace(edge_tris, edge, old, new):
    owners = edge_tris[(min(edge), max(edge))]
    owners[owners.index(old)] = new


def _vertex_triangles(triangles, vertex_count):
    """CSR incidence: for vertex v, triangles ``order[start[v]:start[v + 1]]``."""
    t = np.asarray(triangles, dtype=np.int64)
    flat = t.ravel()
    order = np.argsort(flat, kind="stable") // 3
    start = np.concatenate([[0], np.cumsum(np.bincount(flat, minlength=vertex_count))])
    return order, start


def _colour_classes(triangles, movable):
    """Greedy colouring of the movable vertices so no two of a class share an edge."""
    t = np.asarray(triangles, dtype=np.int64)
    nbrs: dict[int, set[int]] = {}
    for a, b in np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]).tolist():
        nbrs.setdefault(a, set()).add(b)
        nbrs.setdefault(b, set()).add(a)
    colour: dict[int, int] = {}
    for vtx in np.flatnonzero(movable).tolist():
        used = {colour[n] for n in nbrs.get(vtx, ()) if n in colour}
        c = 0
        while c in used:
            c += 1
        colour[vtx] = c
    classes: dict[int, list[int]] = {}
    for vtx, c in colour.items():
        classes.setdefault(c, []).append(vtx)
    return [np.array(vs, dtype=np.int64) for _, vs in sorted(classes.items())]


def smooth_vertices(vertices, triangles, movable, iterations=10):
    """Move interior vertices towards their neighbours' centroid without inverting anything.

    Parameters
    ----------
    vertices : (N, V, 2) array_like
    triangles : (T, 3) int array_like
    movable : (V,) bool array_like
        Vertices allowed to move (interior ones).
    iterations : int

    Returns
    -------
    (N, V, 2) float ndarray
        New positions (a copy).
    """
    v = np.array(vertices, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    nv = v.shape[1]
    movable = np.asarray(movable, dtype=bool)
    if not movable.any() or not len(t):
        return v
    classes = _colour_classes(t, movable)
    # neighbour sums through the edge list (each undirected edge once per direction)
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    e = np.unique(np.sort(e, axis=1), axis=0)
    src = np.concatenate([e[:, 0], e[:, 1]])
    dst = np.concatenate([e[:, 1], e[:, 0]])
    degree = np.bincount(src, minlength=nv).astype(np.float64)
    order, start = _vertex_triangles(t, nv)
    tri_of = np.repeat(np.arange(nv), np.diff(start))          # vertex of each incidence
    for _ in range(iterations):
        moved = 0
        for cls in classes:
            for p in range(v.shape[0]):
                pos = v[p]
                sums = np.zeros((nv, 2))
                np.add.at(sums, src, pos[dst])
                target = sums[cls] / degree[cls, None]
                inc = order                                     # incident triangles per vertex
                before = _incident_quality(pos, t, inc, start, tri_of, nv)
                trial = pos.copy()
                trial[cls] = target
                after = _incident_quality(trial, t, inc, start, tri_of, nv)
                accept = after[cls] >= before[cls]
                pos[cls[accept]] = target[accept]
                moved += int(accept.sum())
        if not moved:
            break
    return v


def _incident_quality(pos, t, inc, start, tri_of, nv):
    """Per vertex: smallest angle of its incident triangles, or -1 if one is not positive."""
    area = triangle_signed_areas(pos, t)
    ang = np.where(area > 0, triangle_min_angles(pos, t), -1.0)
    q = np.full(nv, np.inf)
    np.minimum.at(q, tri_of, ang[inc])
    return q


def refine_to_area(vertices, triangles, max_area, boundary):
    """One pass of compatible splits of the triangles larger than ``max_area`` in some pose.

    Parameters
    ----------
    vertices : (N, V, 2) array_like
    triangles : (T, 3) int array_like
    max_area : float
    boundary : (V,) bool array_like
        Boundary vertices (their edges are never split).

    Returns
    -------
    vertices : (N, V', 2) float ndarray
    triangles : (T', 3) int64 ndarray
    added : int
        Vertices added in this pass (0 when every triangle is small enough).
    """
    v = np.asarray(vertices, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    area = 0.5 * triangle_signed_areas(v, t).max(axis=0)
    big = np.flatnonzero(area > max_area)
    if not len(big):
        return v, t, 0
    big = big[np.argsort(-area[big], kind="stable")]
    edge_owner: dict[tuple[int, int], list[int]] = {}
    for k, tr in enumerate(t.tolist()):
        for a, b in ((tr[0], tr[1]), (tr[1], tr[2]), (tr[2], tr[0])):
            edge_owner.setdefault((min(a, b), max(a, b)), []).append(k)
    used = np.zeros(len(t), dtype=bool)
    tri = t.tolist()
    new_pts = []
    for k in big.tolist():
        if used[k]:
            continue
        a, b, c = tri[k]
        edges = [(a, b, c), (b, c, a), (c, a, b)]
        lengths = [np.hypot(*(v[:, y] - v[:, x]).T).max() for x, y, _ in edges]
        x, y, z = edges[int(np.argmax(lengths))]
        owners = edge_owner[(min(x, y), max(x, y))]
        nid = v.shape[1] + len(new_pts)
        if len(owners) == 2 and not used[owners[0]] and not used[owners[1]]:
            other = owners[0] if owners[1] == k else owners[1]
            w = _third(tri[other], x, y)
            new_pts.append(0.5 * (v[:, x] + v[:, y]))
            # triangle k = (x, y, z) and other = (y, x, w)
            tri[k] = [x, nid, z]
            tri[other] = [nid, x, w]
            tri.append([nid, y, z])
            tri.append([y, nid, w])
            used[[k, other]] = True
        else:
            new_pts.append((v[:, a] + v[:, b] + v[:, c]) / 3.0)
            tri[k] = [a, b, nid]
            tri.append([b, c, nid])
            tri.append([c, a, nid])
            used[k] = True
        used = np.concatenate([used, np.ones(len(tri) - len(used), dtype=bool)])
    if not new_pts:
        return v, t, 0
    v = np.concatenate([v, np.stack(new_pts, axis=1)], axis=1)
    return v, np.array(tri, dtype=np.int64), len(new_pts)


def improve_mesh(vertices, triangles, *, max_area=None, iterations=10, max_vertices=200_000):
    """Flips and smoothing, then optional refinement to ``max_area`` with flips and smoothing.

    Parameters
    ----------
    vertices : (N, V, 2) array_like
    triangles : (T, 3) int array_like
    max_area : float, optional
        Largest triangle area wanted in every pose (``None``: no refinement).
    iterations : int
        Smoothing iterations per pass.
    max_vertices : int
        Stop refining beyond this many vertices.

    Returns
    -------
    vertices : (N, V', 2) float ndarray
    triangles : (T', 3) int64 ndarray
    stats : dict
        ``flips``, ``refined`` (vertices added), ``passes``.
    """
    v = np.asarray(vertices, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64)
    stats = {"flips": 0, "refined": 0, "passes": 0}

    def polish(v, t):
        t, f = flip_edges(v, t)
        stats["flips"] += f
        interior = ~boundary_mask(t, v.shape[1])
        v = smooth_vertices(v, t, interior, iterations)
        t, f = flip_edges(v, t)
        stats["flips"] += f
        return v, t

    v, t = polish(v, t)
    if max_area is not None:
        boundary = boundary_mask(t, v.shape[1])
        while v.shape[1] < max_vertices:
            v, t, added = refine_to_area(v, t, max_area, boundary)
            if not added:
                break
            boundary = np.concatenate([boundary, np.zeros(added, dtype=bool)])
            stats["refined"] += added
            stats["passes"] += 1
            v, t = polish(v, t)
    return v, t, stats
