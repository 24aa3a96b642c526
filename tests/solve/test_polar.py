"""Affine maps, polar decomposition and consistent rotation angles."""

import numpy as np
import pytest

from nwaymorph_fmt.errors import DegenerateGeometryError
from nwaymorph_fmt.solve.operators import edge_matrices, triangle_adjacency
from nwaymorph_fmt.solve.polar import affine_maps, polar_decompose, rotation_angles_and_shears, unwrap_angles

from .meshes import blob, curl, rotate, strip

RNG = np.random.default_rng(3)


def _rot(a):
    c, s = np.cos(a), np.sin(a)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def test_polar_recovers_rotation_and_spd_shear():
    n = 500
    angle = RNG.uniform(-np.pi + 1e-6, np.pi, n)
    L = RNG.normal(size=(n, 2, 2))
    S = L @ L.transpose(0, 2, 1) + 0.1 * np.eye(2)
    got_angle, got_S = polar_decompose(_rot(angle) @ S)
    assert np.allclose(got_angle, angle, atol=1e-9)
    assert np.allclose(got_S, S, atol=1e-9)
    assert np.all(np.linalg.eigvalsh(got_S) > 0)


def test_polar_rejects_reflections_with_their_indices():
    A = np.stack([np.eye(2), np.diag([1.0, -1.0]), np.eye(2), np.zeros((2, 2))])
    with pytest.raises(DegenerateGeometryError) as info:
        polar_decompose(A)
    assert info.value.elements == [1, 3]


def test_affine_maps_map_reference_edges_to_deformed_edges():
    v, t = blob(200)
    d = v @ np.array([[1.2, 0.3], [-0.1, 0.8]]).T + 5 + 0.05 * RNG.normal(size=v.shape)
    A = affine_maps(v, d, t)
    assert np.allclose(A @ edge_matrices(v, t), edge_matrices(d, t))


def test_unwrap_makes_neighbours_agree_for_one_and_a_half_turns():
    v, t = strip(120, 3)
    rolled = curl(v, 3 * np.pi)
    angles, _ = rotation_angles_and_shears(v, [v, rolled], t)
    pairs = triangle_adjacency(t)
    assert np.max(np.abs(angles[pairs[:, 0], 1] - angles[pairs[:, 1], 1])) < 0.5
    x = v[t].mean(axis=1)[:, 0]
    twist = angles[x > 9.9, 1].mean() - angles[x < 0.1, 1].mean()
    assert twist == pytest.approx(3 * np.pi, abs=0.1)  # 1.5 turns from base to far end
    assert np.allclose(angles[:, 0], 0.0)
    raw = polar_decompose(affine_maps(v, rolled, t))[0]
    assert np.max(np.abs(raw[pairs[:, 0]] - raw[pairs[:, 1]])) > np.pi  # the raw ones tear


def test_unwrap_is_independent_of_triangle_order():
    v, t = strip(80, 2)
    rolled = curl(v, 1.5 * np.pi)
    a1, _ = rotation_angles_and_shears(v, [rolled], t)
    perm = RNG.permutation(len(t))
    a2, _ = rotation_angles_and_shears(v, [rolled], t[perm])
    assert np.allclose(a1[perm], a2)


def test_unwrap_picks_least_total_rotation_and_handles_components():
    v, t = strip(10, 1)
    t2 = np.concatenate([t, t + len(v)])  # two disjoint copies
    raw = np.concatenate([np.full(len(t), 2 * np.pi + 0.3), np.full(len(t), -4 * np.pi - 0.2)])
    out = unwrap_angles(raw, t2)
    assert np.allclose(out, np.concatenate([np.full(len(t), 0.3), np.full(len(t), -0.2)]))


def test_whole_shape_rotation_gives_one_angle_and_identity_shear():
    v, t = blob(300)
    angles, shears = rotation_angles_and_shears(v, [rotate(v, 2.5)], t)
    assert np.allclose(angles, 2.5)
    assert np.allclose(shears[:, 0], [1.0, 0.0, 1.0])
