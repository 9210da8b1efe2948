# SPDX-License-Identifier: BSD-3-Clause
"""SPHERIC benchmark Test 2 (`spheric-2`): a 3D dam break onto a box, the geometry of Kleefsman et al. (2005) that
DualSPHysics and GPUSPH publish their speeds on, here the performance case of issue 23 (CONTRACT.md).

x from the downstream end wall, flow towards -x; y across; z up. Tank 3.22 x 1.0 x 1.0 m (floor and four walls,
open top); the water x = 1.992 ... 3.22 m, full width, 0.55 m deep, released at t = 0; a box 0.161 (x) x
0.403 (y) x 0.161 (z) m on the floor at x = 0.6635 ... 0.8245 m, y = 0.2985 ... 0.7015 m. Walls every dx/2 by
default (`wall_dx_over_dx`), h = 1.5 dx (`h_over_dx`; DualSPHysics' settings: h_over_dx=2,
density_treatment=delta, c0 46 m/s). Device gauges only (no host copy per sample): water levels H1-H4 at
x = 0.496, 0.992, 1.488, 2.638 m (y = 0.5 m), `level_H<k>_m`; pressures P1-P4 on the box's front face
(x = 0.8245 m, y = 0.5 m; z = 0.021, 0.061, 0.101, 0.141 m) and P5-P8 on its top (z = 0.161 m; x = 0.8035,
0.7635, 0.7235, 0.6835 m), Shepard-interpolated 1.5 dx into the water (0 while dry), `p_P<k>_Pa`. Scalable by dx:
0.02 m gives about 85,000 fluid particles, 0.01 m about 680,000. A force gauge on the box (fx_box_N, ...); the
validation reports the peak of its force along the flow and when; `--set preset=long` runs to 6 s."""

from __future__ import annotations

import numpy as np

from ..model import geometry
from ..model.gauges import ForceGauge, LevelGauge, PointGauge
from ..model.parameters import COMMON, Parameter, intervals, positive
from ..model.scene import Scene

G = 9.81
TANK = (3.22, 1.0, 1.0)
WATER = (1.992, 3.22, 0.55)  # x from, x to, depth
BOX = ((0.6635, 0.2985, 0.0), (0.8245, 0.7015, 0.161))
#: `--set preset=long`: issue 27's run to 6 s (the box's force, the monitors over the whole sloshing)
PRESETS = {"long": {"t_end": 6.0, "output_interval": 0.5}}
LEVEL_X = (0.496, 0.992, 1.488, 2.638)
FRONT_Z = (0.021, 0.061, 0.101, 0.141)
TOP_X = (0.8035, 0.7635, 0.7235, 0.6835)


def parameters(variant: str) -> dict[str, Parameter]:
    p = dict(COMMON)
    p["dx"] = Parameter(0.02, "initial particle spacing (m); 0.02 gives about 85,000 fluid particles", positive)
    p["t_end"] = Parameter(1.0, "simulated time (s); the water reaches the box near t = 0.4 s", positive)
    p["wall_dx_over_dx"] = Parameter(0.5, "wall particle spacing over dx", COMMON["wall_dx_over_dx"].check)
    p.update(intervals(0.1, 0.005))
    return p


def walls(spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """The tank's floor and four walls, and the box's four sides and top (its bottom is the floor), with their
    normals into the water: the tank's inwards, the box's outwards. Given, not estimated: at the start the water
    lies on one side of the box only, and normals estimated from it would point the wrong way on the box's faces
    (the penetration monitor reads them)."""
    L, W, H = TANK
    (x0, y0, _), (x1, y1, z1) = BOX
    panels = [  # (corner, edge a, edge b, normal into the water)
        ((0, 0, 0), (L, 0, 0), (0, W, 0), (0, 0, 1)),  # floor
        ((0, 0, 0), (L, 0, 0), (0, 0, H), (0, 1, 0)),  # y = 0
        ((0, W, 0), (L, 0, 0), (0, 0, H), (0, -1, 0)),  # y = W
        ((0, 0, 0), (0, W, 0), (0, 0, H), (1, 0, 0)),  # x = 0, downstream
        ((L, 0, 0), (0, W, 0), (0, 0, H), (-1, 0, 0)),  # x = L, behind the water
        ((x0, y0, 0), (x1 - x0, 0, 0), (0, 0, z1), (0, -1, 0)),  # box, y = y0
        ((x0, y1, 0), (x1 - x0, 0, 0), (0, 0, z1), (0, 1, 0)),  # box, y = y1
        ((x0, y0, 0), (0, y1 - y0, 0), (0, 0, z1), (-1, 0, 0)),  # box, back face
        ((x1, y0, 0), (0, y1 - y0, 0), (0, 0, z1), (1, 0, 0)),  # box, front face (towards the water)
        ((x0, y0, z1), (x1 - x0, 0, 0), (0, y1 - y0, 0), (0, 0, 1)),  # box, top
    ]
    points, normals = [], []
    for corner, a, b, n in panels:
        pts = geometry.wall_rectangle(corner, a, b, spacing)
        points.append(pts)
        normals.append(np.tile(np.asarray(n, dtype=float), (len(pts), 1)))
    # one particle per site where panels meet, its normal the mean of theirs
    points, normals = geometry.merge_walls(np.concatenate(points), np.concatenate(normals), 0.25 * spacing)
    # the floor under the box is inside it, where no water goes
    under = (points[:, 2] < 0.25 * spacing) & (points[:, 0] > x0 + 1e-9) & (points[:, 0] < x1 - 1e-9)
    under &= (points[:, 1] > y0 + 1e-9) & (points[:, 1] < y1 - 1e-9)
    return points[~under], normals[~under]


def build(params: dict, variant: str = "kleefsman") -> Scene:
    dx = params["dx"]
    L, W, H = TANK
    xa, xb, depth = WATER
    r0 = params["lj_r0_over_dx"] * dx
    fluid = geometry.lattice_box([xa, 0.0, 0.0], [xb, W, depth], dx)
    # clear of the walls by the Lennard-Jones reach (the lattice starts on the walls' planes)
    fluid[:, 0] = np.clip(fluid[:, 0], xa + 0.5 * dx, L - r0)
    fluid[:, 1] = np.clip(fluid[:, 1], r0, W - r0)
    fluid[:, 2] = np.maximum(fluid[:, 2], r0)
    wall_points, wall_normals = walls(params["wall_dx_over_dx"] * dx)
    lo = np.array([-4 * dx, -4 * dx, -4 * dx])
    hi = np.array([L + 4 * dx, W + 4 * dx, H + 4 * dx])
    scene = Scene(
        case="spheric-2",
        dim=3,
        params=params,
        lo=lo,
        hi=hi,
        fluid=fluid,
        walls=wall_points,
        wall_normals=wall_normals,
        gravity=np.array([0.0, 0.0, -G]),
        depth_max=depth,
    )
    scene.fluid_rho = geometry.hydrostatic_density(fluid[:, 2], depth, params["rho0"], scene.sound_speed, G)
    x1, z1 = BOX[1][0], BOX[1][2]
    inset = 1.5 * dx
    front = [PointGauge(f"P{i + 1}", (x1 + inset, 0.5, z), dry=0.0) for i, z in enumerate(FRONT_Z)]
    top = [PointGauge(f"P{i + 5}", (x, 0.5, z1 + inset), dry=0.0) for i, x in enumerate(TOP_X)]
    levels = [LevelGauge(f"H{i + 1}", (x, 0.5), bottom=0.0, top=H) for i, x in enumerate(LEVEL_X)]
    # the water's force on the box (its wall particles above the floor's row)
    ws = params["wall_dx_over_dx"] * dx
    (bx0, by0, _), (bx1, by1, bz1) = BOX
    force = ForceGauge(
        "box", (bx0 - 0.5 * ws, by0 - 0.5 * ws, 0.5 * ws), (bx1 + 0.5 * ws, by1 + 0.5 * ws, bz1 + 0.5 * ws)
    )
    scene.device_gauges = front + top + levels + [force]
    scene.validation = lambda g: box_force(scene, g)
    return scene


def box_force(scene: Scene, g: dict) -> dict:
    """The peak of the water's force on the box along the flow (-x: the water comes from +x) and when."""
    t = np.asarray(g["t_s"], dtype=float)
    if "fx_box_N" not in g or not len(t):
        return {}
    fx = -np.asarray(g["fx_box_N"], dtype=float)
    k = int(np.nanargmax(fx))
    return {"box_force": {"peak_N": float(fx[k]), "peak_t_s": float(t[k]), "dx_m": scene.dx}}
