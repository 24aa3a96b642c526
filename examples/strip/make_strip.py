"""Generate strip.json: a strip of 8x2 quads in three poses (straight, curled up, curled down).

Run from anywhere: ``python examples/strip/make_strip.py``. The poses are laid out on a line in
the pose space (u = -1, 0, 1), with a path that sweeps from one curl to the other and back.
"""

from pathlib import Path

import numpy as np

import nwaymorph_fmt as nwm

COLS, ROWS, LENGTH, WIDTH = 16, 2, 240.0, 30.0


def grid():
    xs = np.linspace(0.0, 1.0, COLS + 1)
    ys = np.linspace(0.0, 1.0, ROWS + 1)
    s, t = np.meshgrid(xs, ys)
    st = np.stack([s.ravel(), t.ravel()], axis=1)
    tris = []
    for r in range(ROWS):
        for c in range(COLS):
            a = r * (COLS + 1) + c
            b, d = a + 1, a + COLS + 1
            tris += [[a, b, d], [b, d + 1, d]]  # positive signed area in y-down coordinates
    return st, np.array(tris)


def curl(st, turn):
    """Bend the strip's centre line into an arc that turns by ``turn`` radians over its length."""
    s, t = st[:, 0], st[:, 1] - 0.5
    if abs(turn) < 1e-9:
        x, y = s * LENGTH, t * WIDTH
    else:
        radius = LENGTH / turn
        ang = s * turn
        r = radius - t * WIDTH
        x, y = r * np.sin(ang), radius - r * np.cos(ang)
    return np.stack([x + 140.0, y + 200.0], axis=1)


def build():
    st, tris = grid()
    # y is down: a negative turn curls the strip upwards on screen
    shapes = {"straight": curl(st, 0.0), "up": curl(st, -1.5 * np.pi), "down": curl(st, 1.5 * np.pi)}
    rig = nwm.rig_from_meshes(tris, shapes, {"up": (-1.0, 0.0), "straight": (0.0, 0.0), "down": (1.0, 0.0)},
                              part_id="strip", style=nwm.Style(fill=(0.2, 0.5, 0.8, 1.0), stroke=(0.1, 0.2, 0.4, 1.0),
                                                               stroke_width=2.0),
                              reference_pose="straight")
    rig.canvas = nwm.model.Canvas(512.0, 480.0)
    rig.poses[0].name, rig.poses[1].name, rig.poses[2].name = "Straight", "Curled up", "Curled down"
    rig.paths.append(nwm.Path(
        id="sweep", name="Sweep", fps=24.0, loop=True, interpolation="catmull_rom",
        keys=[nwm.PathKey(0.0, (0.0, 0.0), "ease_in_out"), nwm.PathKey(1.0, (-1.0, 0.0), "ease_in_out"),
              nwm.PathKey(2.0, (1.0, 0.0), "ease_in_out"), nwm.PathKey(3.0, (0.0, 0.0))]))
    return rig


if __name__ == "__main__":
    out = Path(__file__).with_name("strip.json")
    nwm.save(build(), out)
    print(f"wrote {out}")
