# SPDX-License-Identifier: BSD-3-Clause
"""A scene from STL geometry (issue 10, docs/scenes.md): a dam break in an open tank with a box obstacle.

The example writes its own STL files (tank.stl: an open box 0.8 x 0.3 x 0.4 m; obstacle.stl: a closed box
0.06 x 0.1 x 0.12 m in the middle of the tank's width at x = 0.45 m) next to this file's working folder
(./geometry/), then builds the scene with sphcore.SceneBuilder: a water column 0.24 x 0.3 x 0.24 m
against the back wall, the tank walls from tank.stl resampled at dx/2 with normals into the tank, the obstacle's
walls from obstacle.stl with normals out of it. dx = 0.02 m (coarse: 2,160 fluid and about 11,700 wall particles, about 2 s
per 0.05 s on one core).

    sphcore run examples/tank_with_obstacle.py --set t_end=0.05 --out runs/obstacle
    python examples/tank_with_obstacle.py [t_end]        # the same, writing runs/tank_with_obstacle
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from sphcore import HostGauge, SceneBuilder

TANK = np.array([0.8, 0.3, 0.4])
COLUMN = np.array([0.24, 0.3, 0.24])
OBSTACLE_LO = np.array([0.45, 0.10, 0.0])
OBSTACLE_HI = np.array([0.51, 0.20, 0.12])


def box_mesh(lo, hi, top: bool = True):
    """A meshio mesh of the box [lo, hi], triangles wound outward; top=False leaves the lid out (a tank)."""
    import meshio

    corners = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float)  # index x + 2y + 4z
    quads = [(0, 2, 3, 1), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)] + ([(4, 5, 7, 6)] if top else [])
    tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return meshio.Mesh(np.asarray(lo) + corners * (np.asarray(hi) - np.asarray(lo)), [("triangle", np.array(tris))])


def write_geometry(folder: Path) -> tuple[Path, Path]:
    import meshio

    folder.mkdir(parents=True, exist_ok=True)
    tank, obstacle = folder / "tank.stl", folder / "obstacle.stl"
    meshio.write(tank, box_mesh((0, 0, 0), TANK, top=False))
    meshio.write(obstacle, box_mesh(OBSTACLE_LO, OBSTACLE_HI))
    return tank, obstacle


def build(overrides: dict):
    tank, obstacle = write_geometry(Path("geometry"))
    dx = 0.02
    margin = 4 * dx
    b = SceneBuilder(
        3,
        dx,
        lo=-margin * np.ones(3),
        hi=TANK + margin,
        case="tank-with-obstacle",
        t_end=0.5,
        output_interval=0.05,
        gauge_interval=0.005,
        overrides=overrides,
    )
    b.fluid_box((0, 0, 0), COLUMN)
    b.wall_mesh(tank, resample=True, fluid_side="inside")
    b.wall_mesh(obstacle, resample=True, fluid_side="outside")
    scene = b.build()
    support = 2 * scene.h

    def front(state) -> dict:
        from sphcore import surge_front

        return {"front_x_m": surge_front(state["fluid_pos"][:, 0], 0.0, scene.dx, support)}

    scene.gauges.append(HostGauge(front, fields=("pos",)))
    return scene


if __name__ == "__main__":
    from sphcore import run_scene

    over = {"t_end": sys.argv[1]} if len(sys.argv) > 1 else {"t_end": "0.05"}
    scene = build(over)
    scene.validate()
    record = run_scene(scene, Path("runs") / "tank_with_obstacle", source=__file__)
    print(
        f"{record['status']}: {len(scene.fluid)} fluid, {len(scene.walls)} wall particles, "
        f"t = {scene.params['t_end']} s"
    )
