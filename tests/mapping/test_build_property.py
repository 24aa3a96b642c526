"""build_rig on random star-shaped outlines (hypothesis): every invariant, every time."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import nwaymorph_fmt as nwm
from nwaymorph_fmt.mapping import build_rig_with_report

from .checks import check_part


@st.composite
def random_poses(draw):
    """2-4 poses of a random blob with 3-8 bumps at random places, sizes and point counts."""
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    n_poses = int(rng.integers(2, 5))
    bumps = int(rng.integers(3, 9))
    outlines = {}
    for i in range(n_poses):
        t = np.unique(np.sort(rng.uniform(0, 2 * np.pi, int(rng.integers(60, 300)))))
        r = np.ones_like(t)
        for _ in range(bumps):
            d = np.angle(np.exp(1j * (t - rng.uniform(0, 2 * np.pi))))
            r += rng.uniform(0.1, 0.8) * np.exp(-0.5 * (d / rng.uniform(0.1, 0.5)) ** 2)
        outlines[f"p{i}"] = np.c_[r * np.cos(t), r * np.sin(t)] * 60 + [200.0 * i, 0.0]
    return outlines


@settings(max_examples=8, deadline=None)
@given(random_poses())
def test_random_blobs_build_valid_rigs(outlines):
    positions = {p: (float(i), 0.0) for i, p in enumerate(outlines)}
    rig, report = build_rig_with_report(outlines, positions, tolerance=1.0)
    check_part(rig.parts[0], outlines, 1.0)
    assert nwm.validate(rig).ok
    assert report.parts[0].steiner <= 4 * report.parts[0].outline_vertices + 16
