# SPDX-License-Identifier: BSD-3-Clause
"""The tutorial's scene (docs/tutorial.md): a chute from a surface mesh, fed by an inlet, drained by an outlet,
with a baffle block on its apron, and every kind of device gauge.

The chute (geometry/chute.stl, written by write_meshes()): a back wall at x = 0, a floor falling from z = 0.25 m
at x = 0 to z = 0 at x = 1 m, then a flat apron to x = 1.4 m, open at its end, between side walls 0.2 m apart
(y = 0 to 0.2 m) and 0.12 m high; its triangles are wound so their normals point into the channel. A baffle
block (geometry/baffle.stl, 4 x 8 x 4 cm, a closed box) stands on the apron at x = 1.2 m. A rectangular inlet
0.16 x 0.04 m, 3 cm off the back wall, shoots Q = 6.4 l/s at 1 m/s along +x; the water runs down the chute,
meets the baffle and leaves through the outlet plane x = 1.4 m + 2 dx.

Gauges: q_chute_m3s through the chute's cross-section at x = 0.5 m; level_chute_m on the chute (x = 0.3 m) and
level_apron_m on the apron (x = 1.1 m); the velocity and pressure 1 cm above the apron at x = 1.1 m; the force on
the baffle. Plots (run folder): discharge.png and levels.png.

    sphcore run examples/tutorial_chute.py --out runs/chute                # dx = 1 cm, a few minutes on 2 cores
    sphcore run examples/tutorial_chute.py --set dx=0.02 --out runs/quick  # a coarse look
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sphcore import SceneBuilder

LENGTH, APRON, WIDTH, DROP, WALL = 1.0, 0.4, 0.2, 0.25, 0.12
BAFFLE_LO, BAFFLE_HI = (1.18, 0.06, 0.0), (1.22, 0.14, 0.04)
Q = 6.4e-3  # m^3/s


def floor_z(x):
    return np.where(np.asarray(x) < LENGTH, DROP * (1.0 - np.asarray(x) / LENGTH), 0.0)


def chute_quads():
    """The chute's quads, each (p0, p1, p2, p3) counter-clockwise seen from inside the channel."""
    x_end = LENGTH + APRON
    pts = lambda x, y, dz=0.0: (float(x), float(y), float(floor_z(x)) + dz)  # noqa: E731
    q = []
    for x0, x1 in ((0.0, LENGTH), (LENGTH, x_end)):
        q.append((pts(x0, 0), pts(x1, 0), pts(x1, WIDTH), pts(x0, WIDTH)))  # floor, normal up
        q.append((pts(x0, 0), pts(x0, 0, WALL), pts(x1, 0, WALL), pts(x1, 0)))  # side y = 0, normal +y
        q.append((pts(x0, WIDTH), pts(x1, WIDTH), pts(x1, WIDTH, WALL), pts(x0, WIDTH, WALL)))  # side y = W, -y
    q.append((pts(0, 0), pts(0, WIDTH), pts(0, WIDTH, WALL), pts(0, 0, WALL)))  # back wall x = 0, normal +x
    return q


def box_quads(lo, hi):
    """A closed box's six faces, counter-clockwise seen from outside."""
    c = [[(lo, hi)[(k >> d) & 1][d] for d in range(3)] for k in range(8)]  # corner k: bit d picks lo/hi on axis d
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    return [tuple(tuple(c[i]) for i in f) for f in faces]


def write_mesh(path: Path, quads) -> Path:
    import meshio

    points, triangles = [], []
    for quad in quads:
        k = len(points)
        points += quad
        triangles += [(k, k + 1, k + 2), (k, k + 2, k + 3)]
    path.parent.mkdir(parents=True, exist_ok=True)
    meshio.write(path, meshio.Mesh(np.array(points, dtype=float), [("triangle", np.array(triangles))]))
    return path


def write_meshes(folder: Path) -> tuple[Path, Path]:
    return (
        write_mesh(folder / "chute.stl", chute_quads()),
        write_mesh(folder / "baffle.stl", box_quads(BAFFLE_LO, BAFFLE_HI)),
    )


def build(overrides: dict):
    dx = float(overrides.get("dx", 0.01))
    chute, baffle = write_meshes(Path("geometry"))
    m = 4 * dx
    b = SceneBuilder(
        3,
        dx,
        lo=(-m, -m, -m),
        hi=(LENGTH + APRON + m, WIDTH + m, DROP + WALL + m),
        case="tutorial-chute",
        t_end=2.0,
        output_interval=0.1,
        gauge_interval=0.01,
        overrides=overrides,
    )
    b.wall_mesh(chute, resample=True, fluid_side=None)  # normals by the triangles' winding: into the channel
    b.wall_mesh(baffle, resample=True, fluid_side="outside")
    b.inlet((0.03, 0.5 * WIDTH, float(floor_z(0.03)) + 0.05), (1, 0, 0), discharge=Q, width=0.16, height=0.04)
    b.outlet((LENGTH + APRON + 2 * dx, 0.0, 0.0), (1, 0, 0), name="end")
    x_q, z_q = 0.5 * LENGTH, float(floor_z(0.5 * LENGTH))
    b.discharge_gauge(
        "chute",
        [(x_q, 0.0, z_q), (x_q, WIDTH, z_q), (x_q, WIDTH, z_q + WALL), (x_q, 0.0, z_q + WALL)],
        direction=(1, 0, 0),
    )
    b.level_gauge("chute", (0.3, 0.5 * WIDTH), bottom=float(floor_z(0.3)) - dx, top=DROP + WALL)
    b.level_gauge("apron", (1.1, 0.5 * WIDTH), bottom=-dx, top=WALL)
    b.point_gauge("apron", (1.1, 0.5 * WIDTH, 0.01))
    b.force_gauge("baffle", tuple(v - 0.5 * dx for v in BAFFLE_LO), tuple(v + 0.5 * dx for v in BAFFLE_HI))
    scene = b.build()
    scene.reports.append(report)
    return scene


def report(scene, run_dir: Path, gauges: dict) -> list[str]:
    """discharge.png: the chute's discharge gauge against the inlet's Q; levels.png: the two levels."""
    from sphcore import pyplot, save_png

    plt = pyplot()
    t = gauges["t_s"]
    fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=110)
    ax.plot(t, 1e3 * gauges["q_chute_m3s"], lw=1, label="q_chute (section x = 0.5 m)")
    ax.axhline(1e3 * Q, color="k", ls="--", lw=1, label=f"inlet Q = {1e3 * Q:g} l/s")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("discharge (l/s)")
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    names = [save_png(fig, run_dir / "discharge.png")]
    fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=110)
    ax.plot(t, 1e3 * (gauges["level_chute_m"] - float(floor_z(0.3))), lw=1, label="on the chute, x = 0.3 m")
    ax.plot(t, 1e3 * gauges["level_apron_m"], lw=1, label="on the apron, x = 1.1 m")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("depth above the floor (mm)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    names.append(save_png(fig, run_dir / "levels.png"))
    return names
